//! The has-ball belief's memory between ticks: a held ball is lost only once it has been seen outside the grabbers for `has_ball_lost`.
//!
//! [`Situation::assess`](super::situation::Situation::assess) judges one
//! frame: closed grabbers hold the ball when it is unseen or seen where a
//! held ball sits. The world model's held ball jumps beside the arms for
//! a frame or two (its filters and the robot's follow a start, a stop or a
//! push differently; a real camera's view of a ball half under the arms
//! can only add to that), and until issue 15's
//! twentieth pass each jump that fell outside the held zone read as a miss
//! on the next decision: the robot opened its grabbers on the ball it held
//! and caught it again, over and over while it carried the ball or stepped
//! aside to shoot. [`HoldMemory`] keeps the belief through such a jump: a
//! ball once seen held stays held until it has been seen outside for the
//! plan's `has_ball_lost`, or the grabbers are believed open. A ball never
//! seen held after a close is still a miss at once, so a retry is not
//! delayed; 0 s is the 2016 belief, lost the first frame.

use bevy_ecs::prelude::Component;

/// What the has-ball belief keeps between ticks: whether it held the
/// ball, and since when the ball has been seen outside the held zone.
#[derive(Debug, Clone, Copy, PartialEq, Default, Component)]
pub struct HoldMemory {
    held: bool,
    outside_since: Option<f64>,
}

impl HoldMemory {
    /// Whether the robot holds the ball at `now`, s, given whether this
    /// tick's view says so (`seen_holding`, from
    /// [`Situation::assess`](super::situation::Situation::assess)) and
    /// whether its grabbers are believed open: a held ball is lost once it
    /// has been seen outside the held zone for `lost_after`, s, and at once
    /// when the grabbers open. A ball never seen held is not held.
    pub fn holds(
        &mut self,
        grabbers_open: bool,
        seen_holding: bool,
        now: f64,
        lost_after: f64,
    ) -> bool {
        if grabbers_open || !(seen_holding || self.held) {
            *self = HoldMemory::default();
            return false;
        }
        if seen_holding {
            *self = HoldMemory {
                held: true,
                outside_since: None,
            };
            return true;
        }
        let since = *self.outside_since.get_or_insert(now);
        if now - since < lost_after {
            return true;
        }
        *self = HoldMemory::default();
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_ball_seen_outside_for_a_moment_stays_held() {
        let mut m = HoldMemory::default();
        // Closed on a miss: never seen held, so not held, at once.
        assert!(!m.holds(false, false, 0.0, 0.2));
        // Held, then seen outside for 0.15 s: still held.
        assert!(m.holds(false, true, 1.0, 0.2));
        assert!(m.holds(false, false, 1.05, 0.2));
        assert!(m.holds(false, false, 1.2, 0.2));
        // Back in the zone: the count starts again.
        assert!(m.holds(false, true, 1.25, 0.2));
        assert!(m.holds(false, false, 1.3, 0.2));
        assert!(m.holds(false, false, 1.45, 0.2));
        // Outside for over 0.2 s: lost, and it stays lost until seen held.
        assert!(!m.holds(false, false, 1.55, 0.2));
        assert!(!m.holds(false, false, 1.6, 0.2));
        // Opening the grabbers lets it go at once.
        assert!(m.holds(false, true, 2.0, 0.2));
        assert!(!m.holds(true, true, 2.03, 0.2));
        assert!(!m.holds(false, false, 2.06, 0.2));
        // 0 s, the 2016 belief: lost the first tick it is seen outside.
        assert!(m.holds(false, true, 3.0, 0.0));
        assert!(!m.holds(false, false, 3.03, 0.0));
    }
}
