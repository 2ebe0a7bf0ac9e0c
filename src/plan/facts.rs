//! What a decision knows about the world, and whether each precondition holds.
//!
//! [`Facts`] is gathered from the ECS (or a scene file) for one of our
//! robots, in the team frame (our goal at -x). [`holds`] judges an atom;
//! [`why_not`] names the first part of a condition that fails, for
//! explanations.

use glam::DVec2;

use super::compile::Plan;
use super::geometry::{self, right_of, unit};
use super::logic::{Atom, Cond};
use super::spec::GameStateSpec;
use crate::world::geometry::wrap_angle;

/// One robot as a decision sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotFacts {
    /// Team-frame position, mm.
    pub at: DVec2,
    /// Team-frame heading, radians.
    pub heading: f64,
}

/// The ball as a decision sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallFacts {
    /// Team-frame position, mm.
    pub at: DVec2,
    /// Team-frame velocity, mm/s.
    pub velocity: DVec2,
}

/// Everything one decision for one robot needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Facts {
    /// The game state.
    pub state: GameStateSpec,
    /// The robot deciding.
    pub me: RobotFacts,
    /// Whether it believes its grabbers open.
    pub grabbers_open: bool,
    /// Whether it holds the ball.
    pub has_ball: bool,
    /// Its teammate, if seen.
    pub mate: Option<RobotFacts>,
    /// The opponents seen.
    pub opponents: Vec<RobotFacts>,
    /// The ball, if seen.
    pub ball: Option<BallFacts>,
    /// Goal line to goal line, mm.
    pub pitch_length: f64,
}

impl Facts {
    /// Our goal's centre.
    pub fn our_goal(&self) -> DVec2 {
        geometry::our_goal(self.pitch_length)
    }

    /// Their goal's centre.
    pub fn their_goal(&self) -> DVec2 {
        -self.our_goal()
    }

    /// The defending point for the plan's radius.
    pub fn defend_point(&self, plan: &Plan) -> DVec2 {
        defend_point(plan, self.our_goal(), self.ball.map(|b| (b.at, b.velocity)))
    }

    /// Whether the ball is in the robot's catch zone: in front of it, within
    /// the zone's length and half its width of the robot's forward axis.
    pub fn ball_in_catch_zone(&self, plan: &Plan) -> bool {
        self.ball.is_some_and(|b| {
            let d = b.at - self.me.at;
            let ahead = d.dot(unit(self.me.heading));
            let aside = d.dot(right_of(self.me.heading)).abs();
            (0.0..=plan.param("catch_zone_length")).contains(&ahead)
                && aside <= plan.param("catch_zone_width") / 2.0
        })
    }
}

/// The smaller turn that puts `target` on the robot's sideways axis.
pub fn turn_to_side(me: RobotFacts, target: DVec2) -> f64 {
    let d = target - me.at;
    let towards = d.y.atan2(d.x);
    let a = wrap_angle(towards - std::f64::consts::FRAC_PI_2 - me.heading);
    let b = wrap_angle(towards + std::f64::consts::FRAC_PI_2 - me.heading);
    if a.abs() <= b.abs() { a } else { b }
}

/// Whether `atom` holds.
pub fn holds(atom: &Atom, f: &Facts, plan: &Plan) -> bool {
    let ball = f.ball;
    let speed = ball.map_or(0.0, |b| b.velocity.length());
    let moving = speed >= plan.param("ball_static").max(1.0);
    match *atom {
        Atom::CanCatchBall => f.ball_in_catch_zone(plan),
        Atom::GrabbersOpen => f.grabbers_open,
        Atom::HasBall => f.has_ball,
        Atom::NearKickedBall(d) => moving && ball.is_some_and(|b| (b.at - f.me.at).length() <= d),
        Atom::FacingDefendPoint(a) => turn_to_side(f.me, f.defend_point(plan)).abs() <= a,
        Atom::FarFromDefendPoint(d) => (f.defend_point(plan) - f.me.at).length() > d,
        Atom::FacingBall(a) => ball.is_some_and(|b| {
            let d = b.at - f.me.at;
            wrap_angle(d.y.atan2(d.x) - f.me.heading).abs() <= a
        }),
        Atom::BallStatic(v) => ball.is_some() && speed < v,
        Atom::BallNearOurGoal(d) => ball.is_some_and(|b| (b.at - f.our_goal()).length() < d),
        Atom::BallHeadingToOurGoal(a) => {
            // Within `a` of straight at our goal line (-x).
            moving
                && ball.is_some_and(|b| {
                    wrap_angle(b.velocity.y.atan2(b.velocity.x) - std::f64::consts::PI).abs() <= a
                })
        }
        Atom::FastestToBall => ball.is_some_and(|b| {
            let mine = (b.at - f.me.at).length();
            f.mate
                .iter()
                .chain(&f.opponents)
                .all(|r| (b.at - r.at).length() >= mine)
        }),
        Atom::BallInOurHalf => ball.is_some_and(|b| b.at.x < 0.0),
        Atom::BallSeen => ball.is_some(),
    }
}

/// Whether `cond` holds.
pub fn check(cond: &Cond, f: &Facts, plan: &Plan) -> bool {
    cond.eval(f.state, &mut |a| holds(a, f, plan))
}

/// The first part of `cond` that makes it false, for explanations.
pub fn why_not(cond: &Cond, f: &Facts, plan: &Plan) -> Option<String> {
    if check(cond, f, plan) {
        return None;
    }
    Some(match cond {
        Cond::Always => "never".into(),
        Cond::Not(inner) => format!("not {}", describe(inner)),
        Cond::All(list) => return list.iter().find_map(|c| why_not(c, f, plan)),
        Cond::Any(_) => format!("none of {}", describe(cond)),
        Cond::GameState(s) => format!("GameState({s:?}) (it is {:?})", f.state),
        Cond::Atom(a) => describe_atom(a),
    })
}

fn describe_atom(a: &Atom) -> String {
    let deg = |r: f64| format!("{:.1} deg", r.to_degrees());
    match *a {
        Atom::NearKickedBall(d) => format!("NearKickedBall({d} mm)"),
        Atom::FacingDefendPoint(r) => format!("FacingDefendPoint({})", deg(r)),
        Atom::FarFromDefendPoint(d) => format!("FarFromDefendPoint({d} mm)"),
        Atom::FacingBall(r) => format!("FacingBall({})", deg(r)),
        Atom::BallStatic(v) => format!("BallStatic({v} mm/s)"),
        Atom::BallNearOurGoal(d) => format!("BallNearOurGoal({d} mm)"),
        Atom::BallHeadingToOurGoal(r) => format!("BallHeadingToOurGoal({})", deg(r)),
        other => format!("{other:?}"),
    }
}

/// A condition in words.
pub fn describe(cond: &Cond) -> String {
    match cond {
        Cond::Always => "Always".into(),
        Cond::Not(c) => format!("Not({})", describe(c)),
        Cond::All(l) => format!(
            "All([{}])",
            l.iter().map(describe).collect::<Vec<_>>().join(", ")
        ),
        Cond::Any(l) => format!(
            "Any([{}])",
            l.iter().map(describe).collect::<Vec<_>>().join(", ")
        ),
        Cond::GameState(s) => format!("GameState({s:?})"),
        Cond::Atom(a) => describe_atom(a),
    }
}

/// The defending point of `plan` before the goal at `our_goal` (team
/// frame), given the ball's position and velocity if it is seen; with no
/// ball, in line with the other goal.
pub fn defend_point(plan: &Plan, our_goal: DVec2, ball: Option<(DVec2, DVec2)>) -> DVec2 {
    let (at, v) = ball.unwrap_or((-our_goal, DVec2::ZERO));
    geometry::defend_point(
        our_goal,
        plan.param("defend_radius"),
        at,
        v,
        20f64.to_radians(),
        160f64.to_radians(),
    )
}
