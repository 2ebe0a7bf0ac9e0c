//! The planner in the ECS: Assess writes each robot's situation, Decide picks goal and action, Act runs the action's system.
//!
//! | stage | set | system | what it does |
//! |---|---|---|---|
//! | Ingest | `Reload` | [`super::reload::reload_plan`] | a changed plan compiled off thread, swapped in |
//! | (observer) | | [`attach_planner`] | a robot that becomes ours gets its planner components |
//! | Assess | `Assess` | [`assess_situations`] | the `Situation` of each robot we control |
//! | Decide | `Due` | [`decision_due`] | delay run out or an interrupt; a stale robot braked |
//! | Decide | `SelectGoal` | [`select_goals`] | the role's rules → `CurrentGoal` |
//! | Decide | `SelectAction` | [`select_actions`] | the goal's steps → `ChosenAction` |
//! | Act | `Actions` | `run_action::<A>`, one per action | instructions and delay → `Decided` |
//! | Act | `Record` | [`record_decisions`] | next decision time, `LastDecision` with its explanation |
//! | Act | `Send` | [`send_actions`] | `SendInstructions` out; believed grabbers follow |

use std::sync::Arc;

use bevy_app::{App, Plugin, PreUpdate, Update};
use bevy_ecs::prelude::*;
use bevy_time::Time;

use super::decision::{
    ChosenAction, Considered, CurrentGoal, Decided, Deciding, DecisionClock, Explanation, Grabbers,
    LastDecision, Memory, Order, PlanSystems, SentText, anyone_deciding,
};
use super::hold::HoldMemory;
use super::reload::{ActivePlan, reload_plan};
use super::situation::{BallFacts, GoalFacts, RobotFacts, Seen, Situation};
use super::spec::GameStateSpec;
use crate::comms::SendInstructions;
use crate::protocol::Instruction;
use crate::schedule::ControlSystems;
use crate::world::{
    Ball, Controlled, Freshness, GameState, Goal, Heading, Pose, Robot, Sides, Team, Tracking,
    Velocity, WorldSystems,
};

/// Adds the planner; needs an [`ActivePlan`] resource.
#[derive(Debug, Clone, Copy, Default)]
pub struct PlanPlugin;

impl Plugin for PlanPlugin {
    fn build(&self, app: &mut App) {
        app.add_message::<SendInstructions>()
            .init_resource::<Deciding>()
            .configure_sets(
                PreUpdate,
                PlanSystems::Reload.in_set(ControlSystems::Ingest),
            )
            .configure_sets(
                Update,
                PlanSystems::Assess
                    .in_set(ControlSystems::Assess)
                    .after(WorldSystems::GameState),
            )
            .configure_sets(
                Update,
                (
                    PlanSystems::Due,
                    PlanSystems::SelectGoal.run_if(anyone_deciding),
                    PlanSystems::SelectAction.run_if(anyone_deciding),
                )
                    .chain()
                    .in_set(ControlSystems::Decide),
            )
            .configure_sets(
                Update,
                (
                    PlanSystems::Actions.run_if(anyone_deciding),
                    PlanSystems::Sweep.run_if(anyone_deciding),
                    PlanSystems::Walls.run_if(anyone_deciding),
                    PlanSystems::Record.run_if(anyone_deciding),
                    PlanSystems::Send,
                )
                    .chain()
                    .in_set(ControlSystems::Act),
            )
            .add_systems(PreUpdate, reload_plan.in_set(PlanSystems::Reload))
            .add_systems(
                Update,
                (
                    assess_situations.in_set(PlanSystems::Assess),
                    decision_due.in_set(PlanSystems::Due),
                    select_goals.in_set(PlanSystems::SelectGoal),
                    select_actions.in_set(PlanSystems::SelectAction),
                    super::sweep::clear_turns_of_orders.in_set(PlanSystems::Sweep),
                    super::walls::keep_orders_on_pitch.in_set(PlanSystems::Walls),
                    record_decisions.in_set(PlanSystems::Record),
                    send_actions.in_set(PlanSystems::Send),
                ),
            );
        app.add_observer(attach_planner);
        super::actions::add_built_in(app);
    }
}

/// Every robot we control gets its planner when it becomes ours, first
/// due after `first_decision` (an observer: no system runs each tick for it).
pub fn attach_planner(
    add: On<Add<Controlled>>,
    mut commands: Commands,
    time: Res<Time>,
    plan: Res<ActivePlan>,
) {
    let timing = &plan.plan.timing;
    commands
        .entity(add.entity)
        .insert((
            DecisionClock {
                next_at: time.elapsed_secs_f64() + timing.first_decision,
                last_at: None,
                braked_until: f64::INFINITY,
                due: false,
                assumed: Default::default(),
                departure: None,
                heading_before: 0.0,
                still_since: (glam::DVec2::ZERO, 0.0, 0.0),
            },
            Memory {
                catch_point: None,
                threshold: timing.threshold(),
                wiggle_right: true,
                target: None,
                slowed: false,
            },
            Situation::default(),
            HoldMemory::default(),
            CurrentGoal::default(),
            ChosenAction::default(),
            Decided::default(),
            LastDecision::default(),
        ))
        .insert_if_new(Grabbers { open: true });
}

/// The game state as plans name it.
pub fn state_spec(state: GameState) -> GameStateSpec {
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

/// What Assess reads besides the world: our side of the pitch (the team
/// frame), the links (does a robot run the extensions?) and the pitch
/// (where are the walls?), the last two perhaps absent, and the clock
/// (how long a held ball has been seen outside the grabbers).
#[derive(bevy_ecs::system::SystemParam)]
pub struct Setting<'w> {
    sides: Res<'w, Sides>,
    radios: Option<Res<'w, crate::comms::Radios>>,
    pitch: Option<Res<'w, crate::world::Pitch>>,
    time: Res<'w, Time>,
}

/// Each robot we control: what it sees, and what the plan's beliefs make of it.
#[allow(clippy::type_complexity)]
pub fn assess_situations(
    plan: Res<ActivePlan>,
    state: Res<GameState>,
    goals: Query<&Goal>,
    balls: Query<(&Pose, &Velocity, &Tracking), With<Ball>>,
    robots: Query<
        (
            Entity,
            &Pose,
            &Heading,
            &Tracking,
            Has<Controlled>,
            Option<&Grabbers>,
        ),
        With<Robot>,
    >,
    setting: Setting,
    mut ours: Query<(
        Entity,
        &Controlled,
        &Grabbers,
        &mut HoldMemory,
        &mut Situation,
    )>,
) {
    let Setting {
        sides,
        radios,
        pitch,
        time,
    } = setting;
    let now = time.elapsed_secs_f64();
    let field_half = pitch.as_ref().map_or(glam::DVec2::ZERO, |p| {
        glam::DVec2::new(p.spec.length, p.spec.width) / 2.0
    });
    let ball = balls
        .iter()
        .find(|(.., t)| seen(t))
        .map(|(p, v, _)| BallFacts {
            at: p.team,
            velocity: v.team,
        });
    let goal = |ours: bool| {
        goals
            .iter()
            .find(|g| g.ours == ours)
            .map(|g| GoalFacts {
                centre: sides.to_team(g.centre),
                mouth: g.mouth,
            })
            .unwrap_or_default()
    };
    let (our_goal, their_goal) = (goal(true), goal(false));
    let facts = |p: &Pose, h: &Heading| RobotFacts {
        at: p.team,
        heading: h.team,
    };
    for (entity, controlled, grabbers, mut held, mut situation) in &mut ours {
        let Ok((_, pose, heading, tracking, ..)) = robots.get(entity) else {
            continue;
        };
        let others = robots
            .iter()
            .filter(|(e, .., t, _, _)| *e != entity && seen(t));
        let mate = others.clone().find(|(.., ours, _)| *ours);
        // Our own belief about the teammate's grabbers (open without one).
        let mate_grabbers_open = mate.and_then(|(.., g)| g).is_none_or(|g| g.open);
        let mate = mate.map(|(_, p, h, ..)| facts(p, h));
        // The last tick's list, refilled: no allocation once it has room.
        let mut opponents = std::mem::take(&mut situation.opponents);
        opponents.clear();
        opponents.extend(
            others
                .filter(|(.., ours, _)| !*ours)
                .map(|(_, p, h, ..)| facts(p, h)),
        );
        *situation = Situation::assess(
            Seen {
                state: state_spec(*state),
                me: facts(pose, heading),
                freshness: tracking.freshness,
                grabbers_open: grabbers.open,
                mate,
                mate_grabbers_open,
                ball,
                our_goal,
                their_goal,
            },
            opponents,
            &plan.plan.beliefs,
        );
        situation.has_ball = held.holds(
            grabbers.open,
            situation.has_ball,
            now,
            plan.plan.beliefs.has_ball_lost,
        );
        situation.extensions = radios
            .as_ref()
            .and_then(|r| r.0.get(&controlled.link))
            .is_some_and(|r| r.link().extensions());
        situation.field_half = field_half;
    }
    // The teammate holds the ball when its own belief says so, memory and
    // all: judged from this frame alone, its ball jumping beside the arms
    // for a frame would read as loose to us while it reads as held to it.
    let mut pairs = ours.iter_combinations_mut();
    while let Some([(.., mut a), (.., mut b)]) = pairs.fetch_next() {
        a.mate_has_ball |= a.mate.is_some() && b.has_ball;
        b.mate_has_ball |= b.mate.is_some() && a.has_ball;
    }
}

/// Which robots decide now: the delay ran out, or an interrupt of the
/// plan holds (no sooner than its `at_most_every`). A robot that is not
/// seen is braked, again every `stale_every`, until it is seen.
pub fn decision_due(
    time: Res<Time>,
    plan: Res<ActivePlan>,
    mut deciding: ResMut<Deciding>,
    mut robots: Query<(&Controlled, &Situation, &mut DecisionClock, &mut Decided)>,
) {
    let now = time.elapsed_secs_f64();
    let plan = &plan.plan;
    let mut any = false;
    for (controlled, situation, mut clock, mut decided) in &mut robots {
        clock.due = false;
        if situation.freshness != Freshness::Fresh {
            let first = clock.braked_until == f64::INFINITY;
            if situation.freshness != Freshness::Unseen && (first || now >= clock.braked_until) {
                tracing::debug!("{}: not seen; braking", controlled.link.name());
                let ms = (plan.timing.stale_brake * 1000.0)
                    .round()
                    .clamp(0.0, 65535.0) as u16;
                decided.pending = Some(vec![Instruction::Brake(ms)]);
                clock.braked_until = now + plan.timing.stale_every;
                clock.next_at = now;
            }
            continue;
        }
        clock.braked_until = f64::INFINITY;
        let Some(role) = plan.role_of(controlled.link) else {
            continue;
        };
        // No robot decides sooner than `replan_limit` after its last decision.
        let r = &plan.replanning;
        let rested = clock.last_at.is_none_or(|t| now - t >= r.replan_limit);
        let due = now >= clock.next_at && rested;
        let started = clock.last_at.is_some() || due;
        let interrupted = started
            && plan.interrupts.iter().any(|i| {
                i.applies_to(role)
                    && clock.last_at.is_none_or(|t| now - t >= i.at_most_every)
                    && situation.check(&i.when)
            });
        let turning =
            crate::world::geometry::wrap_angle(situation.me.heading - clock.heading_before);
        clock.heading_before = situation.me.heading;
        let (was, facing, _) = clock.still_since;
        let turned = crate::world::geometry::wrap_angle(situation.me.heading - facing);
        if situation.me.at.distance(was) > super::replan::STILL_MM
            || turned.abs() >= 3.0 * super::replan::STILL
        {
            clock.still_since = (situation.me.at, situation.me.heading, now);
        }
        let still = now - clock.still_since.2;
        let decided_ago = clock.last_at.map_or(0.0, |t| now - t);
        clock.departure = (clock.last_at.is_some() && rested && !due && !interrupted)
            .then(|| {
                super::replan::departed(&clock.assumed, situation, turning, still, decided_ago, r)
            })
            .flatten();
        clock.due = due || interrupted || clock.departure.is_some();
        any |= clock.due;
    }
    deciding.set_if_neq(Deciding(any));
}

/// The goal of each robot that decides: the first of its role's rules that holds.
pub fn select_goals(
    plan: Res<ActivePlan>,
    mut robots: Query<(&Controlled, &DecisionClock, &Situation, &mut CurrentGoal)>,
) {
    let plan = &plan.plan;
    for (controlled, clock, situation, mut current) in &mut robots {
        let Some(role) = plan.role_of(controlled.link).map(|r| &plan.roles[r]) else {
            continue;
        };
        if !clock.due || role.rules.is_empty() {
            continue;
        }
        // The compiler guarantees some rule applies in every game state, but
        // a plan is data: fall back to the last rule rather than panic.
        let last = role.rules.len() - 1;
        let (index, rule) = role
            .rules
            .iter()
            .enumerate()
            .find(|(_, r)| situation.check(&r.when))
            .unwrap_or((last, &role.rules[last]));
        *current = CurrentGoal {
            goal: rule.goal,
            rule: index + 1,
            line: rule.line,
            file: rule.file,
        };
    }
}

/// The action of each robot that decides: the first step of its goal whose
/// preconditions hold, with why each earlier one did not.
pub fn select_actions(
    plan: Res<ActivePlan>,
    mut robots: Query<(&DecisionClock, &Situation, &CurrentGoal, &mut ChosenAction)>,
) {
    let plan = &plan.plan;
    for (clock, situation, current, mut chosen) in &mut robots {
        if !clock.due {
            continue;
        }
        let Some(goal) = plan.goals.get(current.goal) else {
            continue;
        };
        chosen.action = None;
        chosen.considered.clear();
        for step in &goal.steps {
            let failed = situation
                .failing(&step.when)
                .map(|i| step.reasons[i].clone());
            let taken = failed.is_none();
            chosen.considered.push(Considered {
                action: step.action,
                failed,
            });
            if taken {
                chosen.action = Some((step.action, step.kind));
                chosen.args = step.args;
                break;
            }
        }
    }
}

/// Each decision made this tick: its next time, its explanation, and its
/// instructions queued to send.
#[allow(clippy::type_complexity)]
pub fn record_decisions(
    time: Res<Time>,
    plan: Res<ActivePlan>,
    mut robots: Query<(
        &Controlled,
        &mut DecisionClock,
        &CurrentGoal,
        &ChosenAction,
        &Situation,
        &mut Memory,
        &mut Decided,
        &mut LastDecision,
    )>,
) {
    let now = time.elapsed_secs_f64();
    let plan = &plan.plan;
    for (controlled, mut clock, current, chosen, situation, mut memory, mut decided, mut last) in
        &mut robots
    {
        if !clock.due {
            continue;
        }
        let order = decided.order.take().unwrap_or(Order {
            instructions: Vec::new(),
            delay: plan.timing.default_delay,
        });
        clock.assumed = super::replan::assume(
            situation,
            memory.target.take(),
            &order.instructions,
            &plan.replanning,
        );
        let none = || Arc::<str>::from("");
        let role = plan
            .role_of(controlled.link)
            .map_or_else(none, |r| plan.roles[r].name.clone());
        let explanation = Explanation {
            role,
            rule: current.rule,
            rule_line: current.line,
            rule_file: plan
                .file_names
                .get(current.file)
                .cloned()
                .unwrap_or_else(none),
            goal: plan
                .goals
                .get(current.goal)
                .map_or_else(none, |g| g.name.clone()),
            considered: chosen.considered.clone(),
            action: chosen.action.map(|(name, _)| name),
            instructions: SentText(order.instructions.clone()),
            delay: order.delay,
        };
        tracing::debug!(
            "{}{}: goal {} (rule {}), action {:?}, sends {}, next in {:.2} s",
            controlled.link.name(),
            clock
                .departure
                .map_or(String::new(), |d| format!(" ({})", d.describe())),
            explanation.goal,
            explanation.rule,
            explanation.action,
            explanation.instructions,
            explanation.delay
        );
        let (instructions, slowed) =
            super::actions::full_speed_first(&order.instructions, memory.slowed);
        memory.slowed = slowed;
        clock.next_at = now + order.delay;
        clock.last_at = Some(now);
        decided.pending = Some(instructions);
        *last = LastDecision {
            at: Some(now),
            explanation: Some(explanation),
            instructions: order.instructions,
        };
    }
}

/// Send what was decided; the believed grabber state follows the instructions.
pub fn send_actions(
    mut robots: Query<(&Controlled, &mut Decided, &mut Grabbers)>,
    mut out: MessageWriter<SendInstructions>,
) {
    for (controlled, mut decided, mut grabbers) in &mut robots {
        let Some(instructions) = decided.pending.take() else {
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
