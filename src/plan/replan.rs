//! Replanning: whether the world has departed from what a robot's last decision assumed, as a pure function.
//!
//! The 2016 planner decided on a clock: an action set the delay to its next
//! decision from a model of how long its motion takes, and only the
//! interrupts of section 2.1 cut a delay short. A delay long enough for the
//! slowest case wastes the rest whenever the motion ends early, and one
//! decision stands while the ball rolls away from the point it aimed at.
//!
//! So each decision records what it assumed ([`Assumed`]): where the ball
//! was, where the robot was and the target its action moves it to, and
//! whether another robot already stood in that path, and the path its
//! instructions trace. [`departed`] then
//! compares every tick's [`Situation`] with it; the first departure that
//! holds is the reason to decide again:
//!
//! - the ball is more than `replan_ball_moved` from where the decision
//!   expected it: where it was seen, carried on at the velocity it had
//!   (a ball rolling on as it did is no news, a ball that stops, bounces or
//!   is kicked is; so is a ball first seen);
//! - a robot came within `replan_path_clearance` of the path to the target,
//!   where none was at the decision (one already there was planned around);
//! - the robot got within `replan_arrived` of its target: the action is
//!   done early;
//! - a packet that only turns the robot has turned it to within
//!   `replan_turned` of the heading it aims at, and the heading is still
//!   (the heading is read off the instructions, as the path is);
//! - the robot has stood still for `replan_still` since its motion had
//!   time to start: the motion is over, whatever its delay says;
//! - the robot is more than `replan_off_course` from the [`Path`] its
//!   instructions trace. The firmware runs its moves by dead reckoning: a
//!   turn stopped short against a robot or a wall counts as done while the
//!   wheels slip, and the move after it goes off at a slant, into whatever
//!   lies that way (the ball by our goal, often); a robot shoved off its
//!   way is the same news.
//!
//! The caller lets none of these fire sooner than `replan_limit` after the
//! last decision, which bounds each robot's packet rate (the link sends a
//! packet per decision at most, and supersedes an unacked one, so the
//! exactly-once rule holds at any rate). Each trigger is off at a length
//! that cannot occur, which keeps `seed.ron` to the 2016 behaviour.

use glam::DVec2;

pub use super::geometry::distance_to_segment;
use super::params::Replanning;
use super::path::{Path, turned_to, works_grabbers};
use super::situation::Situation;
use crate::protocol::Instruction;

/// What a decision assumed about the world.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Assumed {
    /// Where the ball was, if seen.
    pub ball: Option<DVec2>,
    /// Its velocity then, mm/s: a ball rolling on as it did is no news.
    pub ball_velocity: DVec2,
    /// Where the robot was.
    pub from: DVec2,
    /// Where its action moves it, if anywhere.
    pub target: Option<DVec2>,
    /// Whether a robot already stood within the clearance of that path.
    pub blocked: bool,
    /// The heading its action turns it to, if it only turns.
    pub face: Option<f64>,
    /// Whether its action closes the grabbers, or only opens them: the
    /// ball moving near the robot is then the grab or the release itself,
    /// not news (and the firmware finishes either before anything else).
    pub grabbing: bool,
    /// The path its instructions trace, by the robot's own reckoning.
    pub path: Path,
}

/// Why a robot decides before its delay ran out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Departure {
    /// The ball moved, or appeared.
    BallMoved,
    /// A robot came into the path.
    PathBlocked,
    /// The robot reached its target.
    Arrived,
    /// The robot finished turning to the heading its action turned it to.
    Turned,
    /// The robot has stood still long enough: its action is over.
    Stopped,
    /// The robot is off the path its instructions trace: a turn stopped
    /// short, or it was pushed.
    OffCourse,
}

impl Departure {
    /// A few words for logs and explanations.
    pub fn describe(self) -> &'static str {
        match self {
            Departure::BallMoved => "the ball moved",
            Departure::PathBlocked => "a robot came into the path",
            Departure::Arrived => "the target was reached early",
            Departure::Turned => "the turn is done",
            Departure::Stopped => "the robot stopped",
            Departure::OffCourse => "the robot went off its path",
        }
    }
}

/// Whether another robot stands within `clearance` of the path from `from`
/// to `target` (its last 10% excepted: a target by a robot is no block).
pub fn path_blocked(s: &Situation, from: DVec2, target: DVec2, clearance: f64) -> bool {
    if clearance <= 0.0 {
        return false;
    }
    let end = from + (target - from) * 0.9;
    s.mate
        .iter()
        .chain(&s.opponents)
        .any(|r| distance_to_segment(r.at, from, end) < clearance)
}

/// What a decision made now assumes, its action moving the robot to
/// `target` by `instructions` (or only turning it, when they only turn).
pub fn assume(
    s: &Situation,
    target: Option<DVec2>,
    instructions: &[Instruction],
    r: &Replanning,
) -> Assumed {
    let path = Path::trace(s.me.at, s.me.heading, instructions);
    Assumed {
        ball: s.ball.map(|b| b.at),
        // A ball below `ball_static` is taken to stay put (its speed then is noise).
        ball_velocity: s
            .ball
            .filter(|_| s.ball_moving)
            .map_or(DVec2::ZERO, |b| b.velocity),
        from: s.me.at,
        target,
        blocked: target.is_some_and(|t| path_blocked(s, s.me.at, t, r.replan_path_clearance)),
        face: turned_to(&path, instructions),
        grabbing: works_grabbers(instructions),
        path,
    }
}

/// A heading that moved less than this since the last tick has stopped
/// turning, radians.
pub const STILL: f64 = 0.01;

/// A robot within this of where it stood still started is still, mm (the
/// camera's noise is about 3 mm).
pub const STILL_MM: f64 = 8.0;

/// The first way the world departed from `assumed`, if any; `turning` is
/// how far the robot's heading moved since the last tick, `still` how long
/// it has stood still and `since` how long ago the decision was.
pub fn departed(
    assumed: &Assumed,
    s: &Situation,
    turning: f64,
    still: f64,
    since: f64,
    r: &Replanning,
) -> Option<Departure> {
    let ball = s.ball.map(|b| b.at);
    if assumed.grabbing && ball.is_none_or(|b| b.distance(s.me.at) < r.replan_grab_reach) {
        return None;
    }
    let moved = match (assumed.ball, ball) {
        (Some(was), Some(now)) => {
            (was + assumed.ball_velocity * since).distance(now) > r.replan_ball_moved
        }
        // A ball that appears is news; one that disappears may be held.
        (None, Some(_)) => r.replan_ball_moved < 10_000.0,
        _ => false,
    };
    if moved {
        return Some(Departure::BallMoved);
    }
    if let Some(face) = assumed.face {
        let off = crate::world::geometry::wrap_angle(s.me.heading - face).abs();
        if r.replan_turned > 0.0 && off <= r.replan_turned && turning.abs() < STILL {
            return Some(Departure::Turned);
        }
    }
    // Standing still after the motion had time to start: it is over. (Not
    // a turn's: a robot turning on the spot stands still throughout.)
    if assumed.target.is_some()
        && r.replan_still > 0.0
        && still >= r.replan_still
        && since >= 2.0 * r.replan_still
    {
        return Some(Departure::Stopped);
    }
    let off = r.replan_off_course > 0.0
        && assumed
            .path
            .distance(s.me.at)
            .is_some_and(|d| d > r.replan_off_course);
    if off {
        return Some(Departure::OffCourse);
    }
    let target = assumed.target?;
    if !assumed.blocked && path_blocked(s, s.me.at, target, r.replan_path_clearance) {
        return Some(Departure::PathBlocked);
    }
    let arrived = r.replan_arrived > 0.0
        && s.me.at.distance(target) <= r.replan_arrived
        && assumed.from.distance(target) > r.replan_arrived;
    arrived.then_some(Departure::Arrived)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::situation::{BallFacts, RobotFacts};

    fn replanning() -> Replanning {
        Replanning {
            replan_limit: 0.2,
            replan_ball_moved: 100.0,
            replan_path_clearance: 200.0,
            replan_arrived: 60.0,
            replan_turned: 0.1,
            replan_still: 0.25,
            replan_off_course: 100.0,
            replan_grab_reach: 400.0,
        }
    }

    fn at(me: DVec2, ball: Option<DVec2>) -> Situation {
        Situation {
            me: RobotFacts {
                at: me,
                heading: 0.0,
            },
            ball: ball.map(|at| BallFacts {
                at,
                velocity: DVec2::ZERO,
            }),
            ..Situation::default()
        }
    }

    #[test]
    fn a_ball_that_moves_past_the_param_is_a_departure() {
        let r = replanning();
        let s = at(DVec2::ZERO, Some(DVec2::new(500.0, 0.0)));
        let a = assume(&s, None, &[], &r);
        assert_eq!(departed(&a, &s, 0.0, 0.0, 0.0, &r), None);
        let s2 = at(DVec2::ZERO, Some(DVec2::new(590.0, 0.0)));
        assert_eq!(
            departed(&a, &s2, 0.0, 0.0, 0.0, &r),
            None,
            "90 mm is within 100"
        );
        let s3 = at(DVec2::ZERO, Some(DVec2::new(620.0, 0.0)));
        assert_eq!(
            departed(&a, &s3, 0.0, 0.0, 0.0, &r),
            Some(Departure::BallMoved)
        );
        let unseen = assume(&at(DVec2::ZERO, None), None, &[], &r);
        assert_eq!(
            departed(&unseen, &s, 0.0, 0.0, 0.0, &r),
            Some(Departure::BallMoved)
        );
        assert_eq!(
            departed(&a, &at(DVec2::ZERO, None), 0.0, 0.0, 0.0, &r),
            None,
            "hidden, maybe held"
        );
    }

    #[test]
    fn a_ball_rolling_on_as_it_did_is_no_news_but_one_that_stops_is() {
        let r = replanning();
        let mut s = at(DVec2::ZERO, Some(DVec2::new(500.0, 0.0)));
        s.ball.as_mut().expect("ball").velocity = DVec2::new(-1000.0, 0.0);
        s.ball_moving = true;
        let a = assume(&s, None, &[], &r);
        // Half a second later it is 500 mm on, where it was expected.
        let on = at(DVec2::ZERO, Some(DVec2::new(10.0, 20.0)));
        assert_eq!(departed(&a, &on, 0.0, 0.0, 0.5, &r), None);
        // It stopped where it was: 500 mm from where it was expected.
        let stopped = at(DVec2::ZERO, Some(DVec2::new(500.0, 0.0)));
        assert_eq!(
            departed(&a, &stopped, 0.0, 0.0, 0.5, &r),
            Some(Departure::BallMoved)
        );
    }

    #[test]
    fn a_robot_entering_the_path_is_a_departure_but_one_already_there_is_not() {
        let r = replanning();
        let target = DVec2::new(1000.0, 0.0);
        let s = at(DVec2::ZERO, None);
        let a = assume(&s, Some(target), &[], &r);
        assert!(!a.blocked);
        let mut s2 = s.clone();
        s2.opponents.push(RobotFacts {
            at: DVec2::new(500.0, 150.0),
            heading: 0.0,
        });
        assert_eq!(
            departed(&a, &s2, 0.0, 0.0, 0.0, &r),
            Some(Departure::PathBlocked)
        );
        // Planned with the robot there already: not news.
        let a2 = assume(&s2, Some(target), &[], &r);
        assert!(a2.blocked);
        assert_eq!(departed(&a2, &s2, 0.0, 0.0, 0.0, &r), None);
        // Beside the target is not in the way.
        let mut s3 = s.clone();
        s3.mate = Some(RobotFacts {
            at: DVec2::new(1100.0, 150.0),
            heading: 0.0,
        });
        assert_eq!(departed(&a, &s3, 0.0, 0.0, 0.0, &r), None);
    }

    #[test]
    fn a_robot_off_its_path_is_a_departure() {
        let r = replanning();
        let s = at(DVec2::ZERO, None);
        let slide = [Instruction::Strait(500)];
        let a = assume(&s, Some(DVec2::new(0.0, -500.0)), &slide, &r);
        let on = at(DVec2::new(60.0, -300.0), None);
        assert_eq!(departed(&a, &on, 0.0, 0.0, 0.3, &r), None);
        // A turn stopped short: the slide goes off at a slant.
        let off = at(DVec2::new(150.0, -300.0), None);
        assert_eq!(
            departed(&a, &off, 0.0, 0.0, 0.3, &r),
            Some(Departure::OffCourse)
        );
        let r0 = Replanning {
            replan_off_course: 0.0,
            ..r
        };
        assert_eq!(departed(&a, &off, 0.0, 0.0, 0.3, &r0), None);
    }

    #[test]
    fn reaching_the_target_early_is_a_departure_once() {
        let r = replanning();
        let target = DVec2::new(400.0, 0.0);
        let a = assume(&at(DVec2::ZERO, None), Some(target), &[], &r);
        assert_eq!(
            departed(&a, &at(DVec2::new(300.0, 0.0), None), 0.0, 0.0, 0.0, &r),
            None
        );
        assert_eq!(
            departed(&a, &at(DVec2::new(350.0, 10.0), None), 0.0, 0.0, 0.0, &r),
            Some(Departure::Arrived)
        );
        // A decision made at its target does not count arriving there.
        let there = assume(&at(DVec2::new(390.0, 0.0), None), Some(target), &[], &r);
        assert_eq!(
            departed(&there, &at(DVec2::new(395.0, 0.0), None), 0.0, 0.0, 0.0, &r),
            None
        );
    }

    #[test]
    fn a_turn_is_done_once_the_heading_is_near_and_still() {
        let r = replanning();
        // SPIN -3438 arc-minutes: a turn of 1.0 rad anticlockwise.
        let a = assume(
            &at(DVec2::ZERO, None),
            None,
            &[Instruction::Spin(-3438)],
            &r,
        );
        assert!((a.face.expect("a turn-only packet") - 1.0).abs() < 1e-3);
        let mut s = at(DVec2::ZERO, None);
        s.me.heading = 0.5;
        assert_eq!(departed(&a, &s, 0.0, 0.0, 0.0, &r), None, "not there yet");
        s.me.heading = 0.95;
        assert_eq!(departed(&a, &s, 0.05, 0.0, 0.0, &r), None, "still turning");
        assert_eq!(departed(&a, &s, 0.0, 0.0, 0.0, &r), Some(Departure::Turned));
    }

    #[test]
    fn a_ball_moving_into_the_closing_grabbers_is_the_grab_not_news() {
        let r = replanning();
        let a = assume(
            &at(DVec2::ZERO, Some(DVec2::new(200.0, 0.0))),
            None,
            &[Instruction::GrabberClose],
            &r,
        );
        assert!(a.grabbing);
        let pulled_in = at(DVec2::ZERO, Some(DVec2::new(130.0, 60.0)));
        assert_eq!(departed(&a, &pulled_in, 0.0, 0.0, 0.0, &r), None);
        // A ball 130 mm off where it was and 192 mm from the robot: the
        // grab within the 400 mm reach, news within a 100 mm one.
        let aside = at(DVec2::ZERO, Some(DVec2::new(150.0, 120.0)));
        assert_eq!(departed(&a, &aside, 0.0, 0.0, 0.0, &r), None);
        let short = Replanning {
            replan_grab_reach: 100.0,
            ..r
        };
        assert_eq!(
            departed(&a, &aside, 0.0, 0.0, 0.0, &short),
            Some(Departure::BallMoved)
        );
        let missed = at(DVec2::ZERO, Some(DVec2::new(600.0, 0.0)));
        assert_eq!(
            departed(&a, &missed, 0.0, 0.0, 0.0, &r),
            Some(Departure::BallMoved)
        );
    }

    #[test]
    fn a_robot_standing_still_after_moving_has_done_its_action() {
        let r = replanning();
        let a = assume(
            &at(DVec2::ZERO, None),
            Some(DVec2::new(500.0, 0.0)),
            &[],
            &r,
        );
        let s = at(DVec2::new(300.0, 0.0), None);
        assert_eq!(departed(&a, &s, 0.0, 0.1, 1.0, &r), None, "a pause");
        assert_eq!(departed(&a, &s, 0.0, 0.3, 0.3, &r), None, "not started");
        assert_eq!(
            departed(&a, &s, 0.0, 0.3, 1.0, &r),
            Some(Departure::Stopped)
        );
        // An order that moves nothing is not ended by stillness.
        let brake = assume(&at(DVec2::ZERO, None), None, &[], &r);
        assert_eq!(departed(&brake, &s, 0.0, 5.0, 5.0, &r), None);
    }

    #[test]
    fn the_2016_settings_never_depart() {
        let off = Replanning {
            replan_limit: 0.2,
            replan_ball_moved: 100_000.0,
            replan_path_clearance: 0.0,
            replan_arrived: 0.0,
            replan_turned: 0.0,
            replan_still: 0.0,
            replan_off_course: 0.0,
            replan_grab_reach: 400.0,
        };
        let a = assume(
            &at(DVec2::ZERO, None),
            Some(DVec2::new(400.0, 0.0)),
            &[],
            &off,
        );
        let mut s = at(DVec2::new(400.0, 0.0), Some(DVec2::new(2000.0, 900.0)));
        s.opponents.push(RobotFacts {
            at: DVec2::new(200.0, 0.0),
            heading: 0.0,
        });
        assert_eq!(departed(&a, &s, 0.0, 0.0, 0.0, &off), None);
    }

    #[test]
    fn segment_distance() {
        let (a, b) = (DVec2::ZERO, DVec2::new(10.0, 0.0));
        assert_eq!(distance_to_segment(DVec2::new(5.0, 3.0), a, b), 3.0);
        assert_eq!(distance_to_segment(DVec2::new(-4.0, 3.0), a, b), 5.0);
        assert_eq!(distance_to_segment(DVec2::new(3.0, 4.0), a, a), 5.0);
    }
}
