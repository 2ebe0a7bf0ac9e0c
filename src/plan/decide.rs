//! One decision: the goal by the role's rules, the first applicable action,
//! and the instructions and delay that action produces, with its explanation.
//!
//! Pure: the ECS systems and `crab explain` both call [`decide`]. The robot's
//! [`Memory`] carries what section 7 keeps between decisions: the catch-point
//! (so an overshoot moves back to it), the rotation threshold, the wiggle side.

use glam::DVec2;
use serde::Serialize;

use super::compile::Plan;
use super::facts::{self, Facts, turn_to_side};
use super::geometry::{self, RotationThreshold};
use super::spec::ActionSpec;
use crate::protocol::{Instruction, text};
use crate::world::geometry::wrap_angle;

/// Which rules a robot follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Role {
    /// Robot 1.
    Defender,
    /// Robot 2.
    Attacker,
}

/// What a robot's planner keeps between decisions.
#[derive(Debug, Clone, PartialEq)]
pub struct Memory {
    /// The catch-point being approached, and the ball position it was for.
    pub catch_point: Option<(DVec2, DVec2)>,
    /// The rotation acceptance threshold.
    pub threshold: RotationThreshold,
    /// Which side the next wiggle swings to.
    pub wiggle_right: bool,
}

impl Memory {
    /// A fresh memory for a plan.
    pub fn new(plan: &Plan) -> Memory {
        Memory {
            catch_point: None,
            threshold: RotationThreshold::new(
                plan.param("rotation_threshold"),
                plan.param("rotation_threshold_step"),
                plan.param("rotation_threshold_max"),
            ),
            wiggle_right: true,
        }
    }
}

/// One action that was considered.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Considered {
    /// The action.
    pub action: String,
    /// The precondition that failed, or `None` for the one taken.
    pub failed: Option<String>,
}

/// Why a robot does what it does.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Explanation {
    /// The role.
    pub role: Role,
    /// The rule that chose the goal (from 1) and its line in the plan file.
    pub rule: usize,
    /// Its line.
    pub rule_line: usize,
    /// The goal.
    pub goal: String,
    /// The actions considered, in order, up to the one taken.
    pub considered: Vec<Considered>,
    /// The action taken, if any applied.
    pub action: Option<String>,
    /// The instructions sent, in the text syntax.
    pub instructions: String,
    /// Seconds until the next decision.
    pub delay: f64,
}

/// The decision's outcome: the explanation and the instructions to send.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// Why.
    pub explanation: Explanation,
    /// What to send (empty: send nothing).
    pub instructions: Vec<Instruction>,
}

/// Decide for one robot.
pub fn decide(plan: &Plan, role: Role, f: &Facts, memory: &mut Memory) -> Decision {
    let rules = match role {
        Role::Defender => &plan.defender,
        Role::Attacker => &plan.attacker,
    };
    // The compiler guarantees some rule applies in every game state, but a
    // plan is data: fall back to the last rule rather than panic.
    let (index, rule) = rules
        .iter()
        .enumerate()
        .find(|(_, r)| facts::check(&r.when, f, plan))
        .unwrap_or((
            rules.len().saturating_sub(1),
            &rules[rules.len().saturating_sub(1)],
        ));
    let goal = &plan.goals[rule.goal];
    let mut considered = Vec::new();
    let mut chosen = None;
    for step in &goal.steps {
        let failed = facts::why_not(&step.when, f, plan);
        let taken = failed.is_none();
        considered.push(Considered {
            action: format!("{:?}", step.action),
            failed,
        });
        if taken {
            chosen = Some(step.action);
            break;
        }
    }
    let (instructions, delay) = match chosen {
        Some(action) => act(action, plan, f, memory),
        None => (Vec::new(), plan.param("default_delay")),
    };
    Decision {
        explanation: Explanation {
            role,
            rule: index + 1,
            rule_line: rule.line,
            goal: goal.name.clone(),
            considered,
            action: chosen.map(|a| format!("{a:?}")),
            instructions: if instructions.is_empty() {
                "(nothing)".into()
            } else {
                text::format(&instructions)
            },
            delay,
        },
        instructions,
    }
}

/// ABI SPIN for a team-frame turn (counter-clockwise positive): clockwise
/// arc-minutes, so the sign flips.
pub fn spin(turn: f64) -> Instruction {
    Instruction::Spin((-turn.to_degrees() * 60.0).round().clamp(-32768.0, 32767.0) as i16)
}

/// ABI STRAIT for a sideways move, mm to the right.
pub fn strait(mm: f64) -> Instruction {
    Instruction::Strait(mm.round().clamp(-32768.0, 32767.0) as i16)
}

/// The original's turn delay: 0.25 s plus 0.5 s for every started 45 degrees.
pub fn turn_delay(turn: f64) -> f64 {
    0.25 + 0.5 * (turn.abs().to_degrees() / 45.0).ceil()
}

/// The original's move delay: 2 s beyond 750 mm, 1.5 s beyond 500 mm, else 1 s.
pub fn move_delay(mm: f64) -> f64 {
    match mm.abs() {
        d if d > 750.0 => 2.0,
        d if d > 500.0 => 1.5,
        _ => 1.0,
    }
}

/// A turn unless the rotation threshold accepts the current heading.
fn turn(turn: f64, memory: &mut Memory) -> Option<f64> {
    (!memory.threshold.accept(turn)).then_some(turn)
}

fn kick_ms(plan: &Plan) -> u16 {
    (plan.param("kick_time") * 1000.0)
        .round()
        .clamp(1.0, 65535.0) as u16
}

/// Aim at `target`, then kick.
fn aim_and_kick(plan: &Plan, f: &Facts, target: DVec2) -> (Vec<Instruction>, f64) {
    let d = target - f.me.at;
    let t = wrap_angle(d.y.atan2(d.x) - f.me.heading);
    (
        vec![spin(t), Instruction::Kick(kick_ms(plan))],
        turn_delay(t) + 0.5,
    )
}

/// Turn (unless the threshold accepts the heading) and move sideways onto
/// the catch-point. After an overshoot the same catch-point is kept while
/// the ball stays where it was; otherwise a new one is chosen.
fn approach(plan: &Plan, f: &Facts, memory: &mut Memory, ball: DVec2) -> (Vec<Instruction>, f64) {
    let distance = plan.param("catch_distance");
    let (point, face) = match memory.catch_point {
        Some((point, for_ball)) if (for_ball - ball).length() < distance / 2.0 => {
            let d = ball - point;
            (point, d.y.atan2(d.x))
        }
        _ => match geometry::choose_catch(f.me.at, f.me.heading, ball, distance) {
            Some(c) => {
                memory.catch_point = Some((c.point, ball));
                (c.point, c.heading)
            }
            // Inside the catch circle: step away sideways first.
            None => return (vec![strait(-distance)], move_delay(distance)),
        },
    };
    let mut out = Vec::new();
    let mut delay = 0.0;
    let mut heading = f.me.heading;
    if let Some(t) = turn(wrap_angle(face - f.me.heading), memory) {
        out.push(spin(t));
        delay += turn_delay(t);
        heading = face;
    }
    let s = geometry::strait_towards(f.me.at, heading, point);
    out.push(strait(s));
    (out, delay + move_delay(s))
}

/// The instructions and delay of an action.
pub fn act(
    action: ActionSpec,
    plan: &Plan,
    f: &Facts,
    memory: &mut Memory,
) -> (Vec<Instruction>, f64) {
    let default = plan.param("default_delay");
    let ball = f.ball.map_or(f.their_goal(), |b| b.at);
    let velocity = f.ball.map_or(DVec2::ZERO, |b| b.velocity);
    let moving = |mm: f64| (vec![strait(mm)], move_delay(mm));
    let turning = |t: Option<f64>| match t {
        Some(t) => (vec![spin(t)], turn_delay(t)),
        None => (Vec::new(), 0.25),
    };
    match action {
        ActionSpec::GrabBall => {
            memory.catch_point = None;
            (vec![Instruction::GrabberClose], default)
        }
        ActionSpec::OpenGrabbers => (vec![Instruction::GrabberOpen], 0.5),
        ActionSpec::Hold => (Vec::new(), default),
        ActionSpec::Brake => (vec![Instruction::Brake((default * 1000.0) as u16)], default),
        ActionSpec::FaceBall => {
            let d = ball - f.me.at;
            turning(turn(wrap_angle(d.y.atan2(d.x) - f.me.heading), memory))
        }
        ActionSpec::RotateToDefendPoint => {
            turning(turn(turn_to_side(f.me, f.defend_point(plan)), memory))
        }
        ActionSpec::GoToDefendPoint => moving(geometry::strait_towards(
            f.me.at,
            f.me.heading,
            f.defend_point(plan),
        )),
        ActionSpec::Wiggle => {
            let s = geometry::wiggle(
                f.me.at,
                f.me.heading,
                f.defend_point(plan),
                plan.param("wiggle_amplitude"),
                memory.wiggle_right,
            );
            memory.wiggle_right = !memory.wiggle_right;
            moving(s)
        }
        ActionSpec::FollowBall => {
            moving(geometry::intercept(f.me.at, f.me.heading, ball, velocity))
        }
        ActionSpec::FollowBallOnGoalLine => {
            let goal = f.our_goal();
            let target = DVec2::new(goal.x + plan.param("follow_distance").min(200.0), ball.y);
            moving(geometry::strait_towards(f.me.at, f.me.heading, target))
        }
        // Both approach the catch-point: turn if the threshold asks for it,
        // then move sideways onto it.
        ActionSpec::GoToStaticBall | ActionSpec::TurnToCatchPoint => {
            approach(plan, f, memory, ball)
        }
        ActionSpec::PassAction => {
            let dir = f.mate.and_then(|m| {
                let opponents: Vec<DVec2> = f.opponents.iter().map(|o| o.at).collect();
                geometry::pass_direction(
                    f.me.at,
                    m.at,
                    &opponents,
                    plan.param("pass_ray_length"),
                    plan.param("pass_clearance"),
                    plan.param("pass_margin"),
                )
            });
            let target = dir.map_or(f.their_goal(), |a| f.me.at + geometry::unit(a) * 1000.0);
            aim_and_kick(plan, f, target)
        }
        ActionSpec::Shoot => aim_and_kick(plan, f, f.their_goal()),
        ActionSpec::KickForward => aim_and_kick(plan, f, f.me.at + DVec2::new(1000.0, 0.0)),
    }
}
