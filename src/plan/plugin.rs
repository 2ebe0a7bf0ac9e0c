//! The planner in the ECS: stop-and-go decisions, interrupts, actions sent, hot reload.
//!
//! `Decide`: each of our robots decides when its delay has run out (the
//! first decision after `first_decision`), or at once on an interrupt (the
//! ball in its catch zone, the ball heading to our goal in our half, the
//! ball within `follow_distance`), at most once per `replan_limit`. `Act`:
//! the decision's instructions go out as a `SendInstructions` message and
//! the believed grabber state follows them. `Ingest`: the plan file is
//! watched; a change that compiles is swapped in, one that does not keeps
//! the old plan and logs the error with its position.

use std::path::PathBuf;
use std::time::SystemTime;

use bevy_app::{App, Plugin, PreUpdate, Update};
use bevy_ecs::prelude::*;
use bevy_time::Time;

use super::compile::Plan;
use super::decide::{self, Explanation, Memory, Role};
use super::facts::{BallFacts, Facts, RobotFacts};
use super::spec::GameStateSpec;
use crate::comms::SendInstructions;
use crate::protocol::{Address, Instruction};
use crate::schedule::ControlSystems;
use crate::world::{
    Ball, Controlled, Freshness, GameState, Heading, Pitch, Pose, Robot, Team, Tracking, Velocity,
};

/// The plan in use, and where it came from.
#[derive(Resource)]
pub struct ActivePlan {
    /// The compiled plan.
    pub plan: Plan,
    /// Its file, watched for changes (none for a plan built in memory).
    pub path: Option<PathBuf>,
    /// The file's modification time when it was last read.
    pub modified: Option<SystemTime>,
    /// The last reload's error, if the last change did not compile.
    pub last_error: Option<String>,
    next_check: f64,
}

impl ActivePlan {
    /// A plan from `path` (watched), or built in memory.
    pub fn new(plan: Plan, path: Option<PathBuf>) -> ActivePlan {
        let modified = path
            .as_ref()
            .and_then(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok());
        ActivePlan {
            plan,
            path,
            modified,
            last_error: None,
            next_check: 0.0,
        }
    }
}

/// One of our robots' planner state.
#[derive(Debug, Clone, Component)]
pub struct Planner {
    /// What the planner keeps between decisions.
    pub memory: Memory,
    /// When the next decision is due, seconds on the `Time` clock.
    pub next_decision_at: f64,
    /// When the last decision was made.
    pub last_decision_at: Option<f64>,
    /// The last decision's explanation.
    pub explanation: Option<Explanation>,
    /// Instructions decided but not yet sent.
    pub pending: Option<Vec<Instruction>>,
    /// While the robot is not seen: when to brake again.
    pub braked_until: f64,
}

/// What a robot believes about its grabbers (it does not sense them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Component)]
pub struct Grabbers {
    /// Open (the state at start-up).
    pub open: bool,
}

/// Adds the planner; needs an [`ActivePlan`] resource.
#[derive(Debug, Clone, Copy, Default)]
pub struct PlanPlugin;

impl Plugin for PlanPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(PreUpdate, reload_plan.in_set(ControlSystems::Ingest))
            .add_systems(
                Update,
                (attach_planners, decide_actions)
                    .chain()
                    .in_set(ControlSystems::Decide),
            )
            .add_systems(Update, send_actions.in_set(ControlSystems::Act));
    }
}

/// Every robot we control gets a planner, first due after `first_decision`.
pub fn attach_planners(
    mut commands: Commands,
    time: Res<Time>,
    plan: Res<ActivePlan>,
    new: Query<Entity, (With<Controlled>, Without<Planner>)>,
) {
    for entity in &new {
        commands.entity(entity).insert((
            Planner {
                memory: Memory::new(&plan.plan),
                next_decision_at: time.elapsed_secs_f64() + plan.plan.param("first_decision"),
                last_decision_at: None,
                explanation: None,
                pending: None,
                braked_until: f64::INFINITY,
            },
            Grabbers { open: true },
        ));
    }
}

fn state_spec(state: GameState) -> GameStateSpec {
    match state {
        GameState::Stopped => GameStateSpec::Stopped,
        GameState::Normal => GameStateSpec::Normal,
        GameState::Kickoff(Team::Us) => GameStateSpec::KickoffUs,
        GameState::Kickoff(Team::Them) => GameStateSpec::KickoffThem,
        GameState::Penalty(Team::Us) => GameStateSpec::PenaltyUs,
        GameState::Penalty(Team::Them) => GameStateSpec::PenaltyThem,
    }
}

fn seen(t: &Tracking) -> bool {
    matches!(t.freshness, Freshness::Fresh | Freshness::Stale)
}

/// Decide for each robot that is due, or interrupted.
#[allow(clippy::type_complexity)]
pub fn decide_actions(
    time: Res<Time>,
    plan: Res<ActivePlan>,
    state: Res<GameState>,
    pitch: Res<Pitch>,
    balls: Query<(&Pose, &Velocity, &Tracking), With<Ball>>,
    robots: Query<(
        Entity,
        &Robot,
        &Pose,
        &Heading,
        &Tracking,
        Option<&Controlled>,
    )>,
    mut planners: Query<(Entity, &Controlled, &mut Planner, &Grabbers)>,
) {
    let now = time.elapsed_secs_f64();
    let plan = &plan.plan;
    let ball = balls
        .iter()
        .find(|(.., t)| seen(t))
        .map(|(p, v, _)| BallFacts {
            at: p.team,
            velocity: v.team,
        });
    for (entity, controlled, mut planner, grabbers) in &mut planners {
        let Ok((_, _, pose, heading, tracking, _)) = robots.get(entity) else {
            continue;
        };
        // The world went stale for this robot (camera stopped, robot out of
        // sight): brake, and keep braking every second until it is seen again.
        if tracking.freshness != Freshness::Fresh {
            let first = planner.braked_until == f64::INFINITY;
            if tracking.freshness != Freshness::Unseen && (first || now >= planner.braked_until) {
                tracing::debug!("{}: not seen; braking", controlled.link.name());
                planner.pending = Some(vec![Instruction::Brake(1000)]);
                planner.braked_until = now + 1.0;
                planner.next_decision_at = now;
            }
            continue;
        }
        planner.braked_until = f64::INFINITY;
        let me = RobotFacts {
            at: pose.team,
            heading: heading.team,
        };
        let others = robots
            .iter()
            .filter(|(e, .., t, _)| *e != entity && seen(t));
        let mate = others
            .clone()
            .find(|(.., c)| c.is_some())
            .map(|(_, _, p, h, ..)| RobotFacts {
                at: p.team,
                heading: h.team,
            });
        let opponents = others
            .filter(|(.., c)| c.is_none())
            .map(|(_, _, p, h, ..)| RobotFacts {
                at: p.team,
                heading: h.team,
            })
            .collect();
        let has_ball = !grabbers.open
            && ball
                .is_none_or(|b| (b.at - me.at).length() <= plan.param("catch_zone_length") + 100.0);
        let facts = Facts {
            state: state_spec(*state),
            me,
            grabbers_open: grabbers.open,
            has_ball,
            mate,
            opponents,
            ball,
            pitch_length: pitch.spec.length,
        };
        let due = now >= planner.next_decision_at;
        let may_replan = planner
            .last_decision_at
            .is_none_or(|t| now - t >= plan.param("replan_limit"));
        let started = planner.last_decision_at.is_some() || due;
        if !(due || (started && may_replan && interrupted(plan, &facts))) {
            continue;
        }
        let role = if controlled.link == Address::Attacker {
            Role::Attacker
        } else {
            Role::Defender
        };
        let decision = decide::decide(plan, role, &facts, &mut planner.memory);
        tracing::debug!(
            "{}: goal {} (rule {}), action {:?}, sends {}, next in {:.2} s",
            controlled.link.name(),
            decision.explanation.goal,
            decision.explanation.rule,
            decision.explanation.action,
            decision.explanation.instructions,
            decision.explanation.delay
        );
        planner.next_decision_at = now + decision.explanation.delay;
        planner.last_decision_at = Some(now);
        planner.pending = Some(decision.instructions);
        planner.explanation = Some(decision.explanation);
    }
}

/// The interrupts of section 2.1: the ball in the catch zone, heading to
/// our goal in our half, or close by.
pub fn interrupted(plan: &Plan, f: &Facts) -> bool {
    use super::logic::Atom;
    let Some(ball) = f.ball else {
        return false;
    };
    let heading_in = ball.at.x < 0.0
        && super::facts::holds(
            &Atom::BallHeadingToOurGoal(plan.param("heading_to_goal")),
            f,
            plan,
        );
    f.ball_in_catch_zone(plan)
        || heading_in
        || (ball.at - f.me.at).length() <= plan.param("follow_distance")
}

/// Send what was decided; the believed grabber state follows the instructions.
pub fn send_actions(
    mut planners: Query<(&Controlled, &mut Planner, &mut Grabbers)>,
    mut out: MessageWriter<SendInstructions>,
) {
    for (controlled, mut planner, mut grabbers) in &mut planners {
        let Some(instructions) = planner.pending.take() else {
            continue;
        };
        for i in &instructions {
            match i {
                Instruction::GrabberClose => grabbers.open = false,
                Instruction::GrabberOpen | Instruction::Kick(_) => grabbers.open = true,
                _ => {}
            }
        }
        if !instructions.is_empty() {
            out.write(SendInstructions {
                robot: controlled.link,
                instructions,
            });
        }
    }
}

/// How often the plan file is looked at, seconds.
const RELOAD_EVERY: f64 = 0.5;

/// Swap in a changed plan file that compiles; keep the old one otherwise.
pub fn reload_plan(time: Res<Time>, mut active: ResMut<ActivePlan>) {
    let now = time.elapsed_secs_f64();
    if now < active.next_check {
        return;
    }
    active.next_check = now + RELOAD_EVERY;
    let Some(path) = active.path.clone() else {
        return;
    };
    let modified = std::fs::metadata(&path).and_then(|m| m.modified()).ok();
    if modified.is_none() || modified == active.modified {
        return;
    }
    active.modified = modified;
    match super::load(&path) {
        Ok((plan, warnings)) => {
            for w in warnings {
                tracing::warn!("{}:{}:{}: {}", path.display(), w.line, w.column, w.message);
            }
            tracing::info!("plan {} reloaded", path.display());
            active.plan = plan;
            active.last_error = None;
        }
        Err(e) => {
            tracing::error!("plan not reloaded, the old one stays: {e}");
            active.last_error = Some(e.to_string());
        }
    }
}
