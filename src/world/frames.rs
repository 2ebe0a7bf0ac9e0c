//! The team frame: the pitch frame turned so that our goal is always at -x.
//!
//! With our goal on the left the team frame is the pitch frame; with it on
//! the right the team frame is the pitch frame turned half a turn (x and y
//! negated, headings plus pi). A half turn rather than a mirror image, so
//! that clockwise stays clockwise and SPIN needs no sign change. A plan works
//! only in the team frame; `--goal` and the half-time switch change the
//! mapping, nothing else.

use bevy_ecs::prelude::*;
use glam::DVec2;

use super::Side;
use super::geometry::wrap_angle;

/// Which side our goal is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Resource)]
pub struct Sides {
    /// The side of the camera image our goal is on.
    pub our_goal: Side,
}

/// Half time: the teams change ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Message)]
pub struct SwitchSides;

impl Sides {
    fn turned(&self) -> bool {
        self.our_goal == Side::Right
    }

    /// A pitch-frame point in the team frame (also its inverse).
    pub fn to_team(&self, p: DVec2) -> DVec2 {
        if self.turned() { -p } else { p }
    }

    /// A pitch-frame heading in the team frame.
    pub fn heading_to_team(&self, h: f64) -> f64 {
        if self.turned() {
            wrap_angle(h + std::f64::consts::PI)
        } else {
            wrap_angle(h)
        }
    }

    /// A team-frame point in the pitch frame.
    pub fn to_pitch(&self, p: DVec2) -> DVec2 {
        self.to_team(p)
    }

    /// A team-frame heading in the pitch frame.
    pub fn heading_to_pitch(&self, h: f64) -> f64 {
        self.heading_to_team(h)
    }

    /// After a switch.
    pub fn switched(self) -> Sides {
        Sides {
            our_goal: self.our_goal.other(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn our_goal_is_at_minus_x_either_way() {
        let left_goal = DVec2::new(-1455.0, 0.0);
        let right_goal = DVec2::new(1455.0, 0.0);
        let left = Sides {
            our_goal: Side::Left,
        };
        let right = Sides {
            our_goal: Side::Right,
        };
        assert_eq!(left.to_team(left_goal), left_goal);
        assert_eq!(right.to_team(right_goal), DVec2::new(-1455.0, 0.0));
        assert_eq!(
            right.to_team(DVec2::new(100.0, 200.0)),
            DVec2::new(-100.0, -200.0)
        );
        assert_eq!(
            right.to_pitch(right.to_team(DVec2::new(3.0, 4.0))),
            DVec2::new(3.0, 4.0)
        );
    }

    #[test]
    fn headings_turn_with_the_frame() {
        let right = Sides {
            our_goal: Side::Right,
        };
        assert!((right.heading_to_team(0.0) - PI).abs() < 1e-12);
        assert!((right.heading_to_team(PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((right.heading_to_pitch(right.heading_to_team(2.5)) - 2.5).abs() < 1e-12);
        let left = Sides {
            our_goal: Side::Left,
        };
        assert!((left.heading_to_team(-PI) - PI).abs() < 1e-12);
    }

    #[test]
    fn a_switch_changes_ends() {
        let s = Sides {
            our_goal: Side::Left,
        }
        .switched();
        assert_eq!(s.our_goal, Side::Right);
        assert_eq!(s.switched().our_goal, Side::Left);
    }
}
