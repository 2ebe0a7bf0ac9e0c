//! The automatic referee: goals when the ball crosses a goal line inside
//! the mouth, halves and the final whistle.

use glam::DVec2;

use crate::world::{Pitch, Side, TeamColor};

/// What the referee calls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Call {
    /// A goal for `scorer`, into the goal on `into`.
    Goal {
        /// The team the goal counts for.
        scorer: TeamColor,
        /// The side of the goal the ball went into.
        into: Side,
    },
    /// The first half is over; the teams switch sides.
    HalfTime,
    /// The match is over.
    FullTime,
    /// The ball sat still too long: the referee puts it back at a spot
    /// closer to the centre.
    BallReplaced {
        /// Where it goes.
        to: DVec2,
    },
}

/// Seconds the ball may sit within [`STUCK_MM`] of one spot before the
/// referee moves it.
pub const STUCK_S: f64 = 10.0;
/// How far the ball must move to count as moving, mm.
pub const STUCK_MM: f64 = 30.0;

/// The other team.
pub fn other(t: TeamColor) -> TeamColor {
    match t {
        TeamColor::Blue => TeamColor::Yellow,
        TeamColor::Yellow => TeamColor::Blue,
    }
}

/// The referee's view of the match.
#[derive(Debug, Clone)]
pub struct Referee {
    /// Goals of blue and of yellow.
    pub score: [u32; 2],
    /// 1 or 2.
    pub half: u8,
    /// Seconds played in this half.
    pub clock: f64,
    /// The team defending the left goal.
    pub left: TeamColor,
    half_s: f64,
    goal_line: f64,
    mouth: f64,
    over: bool,
    still: (DVec2, f64),
}

/// A team's index into [`Referee::score`].
pub fn index(t: TeamColor) -> usize {
    match t {
        TeamColor::Blue => 0,
        TeamColor::Yellow => 1,
    }
}

/// The goal a ball at `at` moving at `vel` (mm, mm/s) is heading into,
/// on a pitch `half_length` long each side of the centre with mouths
/// `half_mouth` each side of the axis: its line meets that goal's mouth
/// ahead, and it moves along the pitch faster than 300 mm/s.
pub fn heading_into_goal(at: DVec2, vel: DVec2, half_length: f64, half_mouth: f64) -> Option<Side> {
    if vel.x.abs() <= 300.0 {
        return None;
    }
    let (side, goal_x) = if vel.x < 0.0 {
        (Side::Left, -half_length)
    } else {
        (Side::Right, half_length)
    };
    crossing(at, vel, goal_x)
        .filter(|y| y.abs() < half_mouth)
        .map(|_| side)
}

/// Where the line of a ball at `at` moving at `vel` (mm, mm/s) meets the
/// end line at `goal_x`, ahead of it; `None` when it moves away from that
/// line or along it.
pub fn crossing(at: DVec2, vel: DVec2, goal_x: f64) -> Option<f64> {
    let t = (goal_x - at.x) / vel.x;
    (t > 0.0 && t.is_finite()).then_some(at.y + vel.y * t)
}

impl Referee {
    /// A referee for halves of `half_s` seconds, `left` defending the left goal.
    pub fn new(pitch: &Pitch, half_s: f64, left: TeamColor) -> Referee {
        Referee {
            score: [0, 0],
            half: 1,
            clock: 0.0,
            left,
            half_s,
            goal_line: pitch.spec.length / 2.0,
            mouth: pitch.spec.goal_mouth / 2.0,
            over: false,
            still: (DVec2::ZERO, 0.0),
        }
    }

    /// The team defending the goal on `side`.
    pub fn defender_of(&self, side: Side) -> TeamColor {
        match side {
            Side::Left => self.left,
            Side::Right => other(self.left),
        }
    }

    /// Whether the match is over.
    pub fn over(&self) -> bool {
        self.over
    }

    /// `dt` seconds of play with the ball at `ball`.
    pub fn observe(&mut self, dt: f64, ball: DVec2) -> Option<Call> {
        if self.over {
            return None;
        }
        self.clock += dt;
        if ball.y.abs() < self.mouth && ball.x.abs() > self.goal_line {
            let into = if ball.x < 0.0 {
                Side::Left
            } else {
                Side::Right
            };
            let scorer = other(self.defender_of(into));
            self.score[index(scorer)] += 1;
            self.still = (DVec2::ZERO, 0.0);
            return Some(Call::Goal { scorer, into });
        }
        if (ball - self.still.0).length() > STUCK_MM {
            self.still = (ball, 0.0);
        } else {
            self.still.1 += dt;
            if self.still.1 + 1e-9 >= STUCK_S {
                // Halfway to the centre, on the same side of the pitch.
                let to = ball * 0.5;
                self.still = (to, 0.0);
                return Some(Call::BallReplaced { to });
            }
        }
        if self.clock + 1e-9 >= self.half_s {
            if self.half == 1 {
                self.half = 2;
                self.clock = 0.0;
                self.left = other(self.left);
                return Some(Call::HalfTime);
            }
            self.over = true;
            return Some(Call::FullTime);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ball_heads_into_the_goal_its_line_meets() {
        let at = DVec2::new(0.0, 0.0);
        let go = |vel: DVec2| heading_into_goal(at, vel, 1455.0, 325.0);
        assert_eq!(go(DVec2::new(2500.0, 0.0)), Some(Side::Right));
        assert_eq!(go(DVec2::new(-2500.0, 400.0)), Some(Side::Left));
        // Wide of the post, too slow, or across the pitch: none.
        assert_eq!(go(DVec2::new(2500.0, 700.0)), None);
        assert_eq!(go(DVec2::new(250.0, 0.0)), None);
        assert_eq!(go(DVec2::new(100.0, 2500.0)), None);
        // Past the goal line already, moving on: not ahead.
        let past = heading_into_goal(
            DVec2::new(1500.0, 0.0),
            DVec2::new(2500.0, 0.0),
            1455.0,
            325.0,
        );
        assert_eq!(past, None);
    }

    #[test]
    fn goals_count_for_the_team_not_defending_that_goal_and_halves_switch() {
        let pitch = Pitch::built_in(0).unwrap();
        let l = pitch.spec.length / 2.0;
        let mut r = Referee::new(&pitch, 10.0, TeamColor::Blue);
        assert_eq!(r.observe(0.1, DVec2::new(l - 1.0, 0.0)), None);
        assert_eq!(
            r.observe(0.1, DVec2::new(-l - 5.0, 0.0)),
            Some(Call::Goal {
                scorer: TeamColor::Yellow,
                into: Side::Left
            })
        );
        assert_eq!(r.observe(0.1, DVec2::new(l + 5.0, 900.0)), None, "wide");
        assert_eq!(r.score, [0, 1]);
        let calls: Vec<Call> = (0..97)
            .filter_map(|k| r.observe(0.1, DVec2::new(f64::from(k % 2) * 100.0, 0.0)))
            .collect();
        assert_eq!(calls, vec![Call::HalfTime], "after 10 s of play");
        assert_eq!(r.left, TeamColor::Yellow, "sides switched");
        assert_eq!(
            r.observe(0.1, DVec2::new(-l - 5.0, 0.0)),
            Some(Call::Goal {
                scorer: TeamColor::Blue,
                into: Side::Left
            })
        );
        let calls: Vec<Call> = (0..200)
            .filter_map(|k| r.observe(0.1, DVec2::new(f64::from(k % 2) * 100.0, 0.0)))
            .collect();
        assert_eq!(calls, vec![Call::FullTime]);
        assert!(r.over());
        assert_eq!(r.score, [1, 1]);
    }

    #[test]
    fn a_ball_that_sits_still_for_10_s_is_put_back_nearer_the_centre() {
        let pitch = Pitch::built_in(0).unwrap();
        let mut r = Referee::new(&pitch, 60.0, TeamColor::Blue);
        let calls: Vec<(usize, Call)> = (0..250)
            .filter_map(|k| r.observe(0.1, DVec2::new(800.0, -400.0)).map(|c| (k, c)))
            .collect();
        let replaced = Call::BallReplaced {
            to: DVec2::new(400.0, -200.0),
        };
        // Still from the first step: 10 s later; the test leaves the ball
        // where it was, which is a move, and 10 s after that again.
        assert_eq!(calls, vec![(100, replaced), (201, replaced)]);
    }
}
