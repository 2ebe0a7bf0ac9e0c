//! A decision's parts as components, and the planner's public system sets.
//!
//! Each robot we control carries, besides its `Situation`:
//! a [`DecisionClock`] (when it decides), its [`CurrentGoal`] and
//! [`ChosenAction`], the [`Decided`] instructions and delay the action's
//! system wrote, its [`Memory`] and [`Grabbers`], and the last decision's
//! [`Explanation`]. The stages fill them in the order of [`PlanSystems`].

use std::any::TypeId;
use std::sync::Arc;

use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::Serialize;

use super::compile::Args;
use super::geometry::RotationThreshold;
use crate::protocol::Instruction;

/// The planner's systems, in their order within the control stages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, SystemSet)]
pub enum PlanSystems {
    /// Ingest: a changed plan file compiled off the control thread and swapped in.
    Reload,
    /// Assess: planners attached, and every robot's `Situation` written.
    Assess,
    /// Decide: which robots decide now (timing, interrupts, stale braking).
    Due,
    /// Decide: the role's rules give the goal.
    SelectGoal,
    /// Decide: the goal's steps give the action.
    SelectAction,
    /// Act: one system per action kind writes instructions and a delay.
    Actions,
    /// Act: a turn that would bat a loose ball towards our goal goes the long way round.
    Sweep,
    /// Act: a move that would drive into a wall stops short, and one too long for the firmware goes in parts.
    Walls,
    /// Act: the decision recorded, with its explanation and next time.
    Record,
    /// Act: the instructions out as messages.
    Send,
}

/// Whether any robot decides this tick (written by `decision_due`): the
/// later Decide and Act sets run only then, so a tick with no decision
/// costs a few checks, not a system per action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Resource)]
pub struct Deciding(pub bool);

/// The run condition of the sets after `Due`.
pub fn anyone_deciding(deciding: Res<Deciding>) -> bool {
    deciding.0
}

/// When a robot decides.
#[derive(Debug, Clone, Copy, PartialEq, Component)]
pub struct DecisionClock {
    /// When the next decision is due, seconds on the `Time` clock.
    pub next_at: f64,
    /// When the last decision was made.
    pub last_at: Option<f64>,
    /// While the robot is not seen: when to brake again.
    pub braked_until: f64,
    /// Whether it decides this tick.
    pub due: bool,
    /// What the last decision assumed, to replan when the world departs.
    pub assumed: super::replan::Assumed,
    /// Why it decides before its delay ran out, this tick.
    pub departure: Option<super::replan::Departure>,
    /// Its heading on the last tick, to tell a finished turn.
    pub heading_before: f64,
    /// Where and facing where it stood still, and since when.
    pub still_since: (glam::DVec2, f64, f64),
}

/// The goal the role's rules chose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Component, Default)]
pub struct CurrentGoal {
    /// Its index in the plan's goals.
    pub goal: usize,
    /// The rule that chose it, from 1.
    pub rule: usize,
    /// That rule's line in its file.
    pub line: usize,
    /// That file (index into the plan's files).
    pub file: usize,
}

/// One action that was considered.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Considered {
    /// The action.
    pub action: &'static str,
    /// The precondition that failed, or `None` for the one taken.
    pub failed: Option<Arc<str>>,
}

/// The action the goal's steps chose, with its arguments.
#[derive(Debug, Clone, PartialEq, Component, Default)]
pub struct ChosenAction {
    /// The action's name and the type whose system runs it (`None`: no step applied).
    pub action: Option<(&'static str, TypeId)>,
    /// Its arguments.
    pub args: Args,
    /// The steps considered, in order, up to the one taken.
    pub considered: Vec<Considered>,
}

impl ChosenAction {
    /// Whether the action of type `A` was chosen.
    pub fn is<A: 'static>(&self) -> bool {
        self.action.is_some_and(|(_, t)| t == TypeId::of::<A>())
    }
}

/// What an action's system decided: instructions and the delay until the next decision.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Order {
    /// What to send (empty: nothing).
    pub instructions: Vec<Instruction>,
    /// Seconds until the next decision.
    pub delay: f64,
}

/// The order of this tick's decision, and instructions waiting to be sent.
#[derive(Debug, Clone, PartialEq, Component, Default)]
pub struct Decided {
    /// Written by the action's system for this tick's decision.
    pub order: Option<Order>,
    /// To send in `Send` (a decision's, or a stale robot's BRAKE).
    pub pending: Option<Vec<Instruction>>,
}

/// What a robot's planner keeps between decisions (section 7): the
/// catch-point (so an overshoot moves back to it), the rotation threshold,
/// the wiggle side.
#[derive(Debug, Clone, Copy, PartialEq, Component)]
pub struct Memory {
    /// The catch-point being approached, and the ball position it was for.
    pub catch_point: Option<(DVec2, DVec2)>,
    /// The rotation acceptance threshold.
    pub threshold: RotationThreshold,
    /// Which side the next wiggle swings to.
    pub wiggle_right: bool,
    /// Where this decision's action moves the robot (set by the action,
    /// taken when the decision is recorded): the replanning target.
    pub target: Option<DVec2>,
    /// Whether the wheels may be slowed: a packet has set SPD_SET below
    /// 255. From then on every packet starts at full power, since the one
    /// that restored it may have been superseded before it ran
    /// (`full_speed_first` in the actions).
    pub slowed: bool,
}

/// What a robot believes about its grabbers (it does not sense them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Component)]
pub struct Grabbers {
    /// Open (the state at start-up).
    pub open: bool,
}

/// Why a robot does what it does: the last decision.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Explanation {
    /// The role.
    pub role: Arc<str>,
    /// The rule that chose the goal, from 1.
    pub rule: usize,
    /// Its line.
    pub rule_line: usize,
    /// Its file.
    pub rule_file: Arc<str>,
    /// The goal.
    pub goal: Arc<str>,
    /// The actions considered, in order, up to the one taken.
    pub considered: Vec<Considered>,
    /// The action taken, if any applied.
    pub action: Option<&'static str>,
    /// The instructions sent (in the text syntax when shown).
    pub instructions: SentText,
    /// Seconds until the next decision.
    pub delay: f64,
}

/// Instructions shown in the text syntax (`(nothing)` for none), formatted
/// only when shown.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct SentText(pub Vec<Instruction>);

impl std::fmt::Display for SentText {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0.is_empty() {
            f.write_str("(nothing)")
        } else {
            f.write_str(&crate::protocol::text::format(&self.0))
        }
    }
}

impl Serialize for SentText {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// The last decision of a robot, and when it was made.
#[derive(Debug, Clone, PartialEq, Component, Default)]
pub struct LastDecision {
    /// When, seconds on the `Time` clock.
    pub at: Option<f64>,
    /// Why.
    pub explanation: Option<Explanation>,
    /// What it sent.
    pub instructions: Vec<Instruction>,
}
