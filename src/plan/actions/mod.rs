//! The action vocabulary's systems: one file and one system per action, and how to add one.
//!
//! An action is a type implementing [`Action`]: its vocabulary entry
//! ([`Action::DEF`]: name, typed arguments) and a pure [`Action::act`] that
//! turns the robot's `Situation` and arguments into instructions and the
//! delay until its next decision. [`run_action`] is its system in Act: it
//! takes the robots that chose that action this tick and writes their
//! [`Decided`] order. Adding an action is one file here, one line in
//! `built_in!`'s list (or [`AddAction::add_action`] from outside), and
//! its `DEF`.

use std::any::TypeId;

use bevy_app::{App, Update};
use bevy_ecs::prelude::*;

use super::compile::Args;
use super::decision::{ChosenAction, Decided, DecisionClock, Memory, Order, PlanSystems};
use super::params::Timing;
use super::reload::ActivePlan;
use super::situation::Situation;
use super::vocabulary::{ActionDef, ArgDef, Kind, Vocabulary};
use crate::protocol::Instruction;
use crate::world::geometry::wrap_angle;

mod approach_catch_point;
mod approach_from_goal_side;
mod brake;
mod carry_forward;
mod face_ball;
mod follow_ball;
mod follow_ball_on_goal_line;
mod go_to_defend_point;
mod go_to_static_ball;
mod grab_ball;
mod hold;
mod intercept_ball;
mod kick_forward;
mod motion;
mod move_to_catch_point;
mod open_grabbers;
mod pass_action;
mod reposition;
mod rotate_to_defend_point;
mod shoot;
mod shoot_open;
mod turn_to_catch_point;
mod wiggle;

pub use approach_catch_point::ApproachCatchPoint;
pub use approach_from_goal_side::ApproachFromGoalSide;
pub use brake::Brake;
pub use carry_forward::CarryForward;
pub use face_ball::FaceBall;
pub use follow_ball::FollowBall;
pub use follow_ball_on_goal_line::FollowBallOnGoalLine;
pub use go_to_defend_point::GoToDefendPoint;
pub use go_to_static_ball::GoToStaticBall;
pub use grab_ball::GrabBall;
pub use hold::Hold;
pub use intercept_ball::InterceptBall;
pub use kick_forward::KickForward;
pub use move_to_catch_point::MoveToCatchPoint;
pub use open_grabbers::OpenGrabbers;
pub use pass_action::PassAction;
pub use reposition::Reposition;
pub use rotate_to_defend_point::RotateToDefendPoint;
pub use shoot::Shoot;
pub use shoot_open::ShootOpen;
pub use turn_to_catch_point::TurnToCatchPoint;
pub use wiggle::Wiggle;

/// An action of the vocabulary.
pub trait Action: Send + Sync + 'static {
    /// Its vocabulary entry.
    const DEF: ActionDef;

    /// What the robot is sent and when it decides next.
    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order;
}

/// The catch-point actions' argument.
pub const CATCH_DISTANCE_ARG: ArgDef = ArgDef::new(
    "catch_distance",
    Kind::Length,
    "How far from the ball the catch-point is.",
);

/// The kicking actions' argument.
pub const KICK_TIME_ARG: ArgDef =
    ArgDef::new("kick_time", Kind::Time, "How long the kicker fires.");

/// The system of action `A`: each robot that decides now and chose `A`
/// gets its order.
pub fn run_action<A: Action>(
    plan: Res<ActivePlan>,
    mut robots: Query<(
        &DecisionClock,
        &ChosenAction,
        &Situation,
        &mut Memory,
        &mut Decided,
    )>,
) {
    let timing = &plan.plan.timing;
    for (clock, chosen, situation, mut memory, mut decided) in &mut robots {
        if clock.due && chosen.is::<A>() {
            decided.order = Some(A::act(situation, &chosen.args, timing, &mut memory));
        }
    }
}

/// Adding actions to an app with the planner.
pub trait AddAction {
    /// Add action `A`: its vocabulary entry and its system in
    /// [`PlanSystems::Actions`] (which the planner's plugin puts in Act).
    /// Plans compiled with the app's [`Vocabulary`] may then use it.
    fn add_action<A: Action>(&mut self) -> &mut Self;
}

impl AddAction for App {
    fn add_action<A: Action>(&mut self) -> &mut Self {
        self.world_mut()
            .get_resource_or_init::<Vocabulary>()
            .add(A::DEF, TypeId::of::<A>());
        // Action systems touch disjoint robots: each robot chose one action.
        self.add_systems(
            Update,
            run_action::<A>
                .in_set(PlanSystems::Actions)
                .ambiguous_with(PlanSystems::Actions),
        )
    }
}

/// The built-in actions, listed once: the vocabulary and the systems.
macro_rules! built_in {
    ($($action:ident),* $(,)?) => {
        /// The built-in vocabulary.
        pub fn built_in_vocabulary() -> Vocabulary {
            let mut v = Vocabulary::default();
            $(v.add($action::DEF, TypeId::of::<$action>());)*
            v
        }

        /// Add every built-in action to an app.
        pub fn add_built_in(app: &mut App) {
            $(app.add_action::<$action>();)*
        }
    };
}

built_in!(
    GrabBall,
    FollowBall,
    GoToDefendPoint,
    RotateToDefendPoint,
    FaceBall,
    Wiggle,
    OpenGrabbers,
    GoToStaticBall,
    TurnToCatchPoint,
    PassAction,
    Shoot,
    Hold,
    Brake,
    KickForward,
    FollowBallOnGoalLine,
    ApproachCatchPoint,
    MoveToCatchPoint,
    ApproachFromGoalSide,
    InterceptBall,
    ShootOpen,
    Reposition,
    CarryForward,
);

/// ABI SPIN for a team-frame turn (counter-clockwise positive): clockwise
/// arc-minutes, so the sign flips.
pub fn spin(turn: f64) -> Instruction {
    Instruction::Spin((-turn.to_degrees() * 60.0).round().clamp(-32768.0, 32767.0) as i16)
}

pub use super::geometry::turn_of;

/// ABI STRAIT for a sideways move, mm to the right.
pub fn strait(mm: f64) -> Instruction {
    Instruction::Strait(mm.round().clamp(-32768.0, 32767.0) as i16)
}

/// How long `instructions` take by the plan's timing: each turn's delay
/// and each sideways move's, added up (the checks after the actions grow
/// an order's delay to this when they lengthen it).
pub fn delay_of(instructions: &[Instruction], timing: &Timing) -> f64 {
    instructions
        .iter()
        .map(|i| match *i {
            Instruction::Spin(a) | Instruction::HoldSpin(a) => timing.turn_delay(turn_of(a)),
            Instruction::Strait(d) => timing.move_delay(f64::from(d)),
            _ => 0.0,
        })
        .sum()
}

/// `order` with `instructions` in place of its own, its delay grown to
/// cover them ([`delay_of`]): what a check after the actions does when it
/// changes an order.
pub fn amend(order: &mut Order, instructions: Vec<Instruction>, timing: &Timing) {
    order.delay = order.delay.max(delay_of(&instructions, timing));
    order.instructions = instructions;
}

/// A sideways move and its delay.
pub fn moving(mm: f64, timing: &Timing) -> Order {
    Order {
        instructions: vec![strait(mm)],
        delay: timing.move_delay(mm),
    }
}

/// A turn unless the rotation threshold accepts the heading error.
pub fn turn_unless_accepted(error: f64, memory: &mut Memory) -> Option<f64> {
    (!memory.threshold.accept(error)).then_some(error)
}

/// A turn (or none, when the threshold accepted) and its delay.
pub fn turning(turn: Option<f64>, timing: &Timing) -> Order {
    match turn {
        Some(t) => Order {
            instructions: vec![spin(t)],
            delay: timing.turn_delay(t),
        },
        None => Order {
            instructions: Vec::new(),
            delay: timing.no_turn,
        },
    }
}

/// The heading from the robot towards a point.
pub fn heading_to(s: &Situation, target: glam::DVec2) -> f64 {
    let d = target - s.me.at;
    d.y.atan2(d.x)
}

/// ABI KICK firing for `kick_time` seconds (1 ms to 65.535 s).
pub fn kick(kick_time: f64) -> Instruction {
    Instruction::Kick((kick_time * 1000.0).round().clamp(1.0, 65535.0) as u16)
}

/// Aim at `target`, then kick for `kick_time` seconds.
pub fn aim_and_kick(s: &Situation, target: glam::DVec2, kick_time: f64, timing: &Timing) -> Order {
    let t = wrap_angle(heading_to(s, target) - s.me.heading);
    Order {
        instructions: vec![spin(t), kick(kick_time)],
        delay: timing.turn_delay(t) + timing.kick_wait,
    }
}

/// The catch-point to approach and the heading that faces the ball from
/// it. After an overshoot the same point is kept while the ball stays
/// within half the catch distance of where it was; otherwise the point
/// needing the smaller turn is chosen (and remembered). Inside the catch
/// circle there is none: the order steps away sideways first.
pub fn catch_point(
    s: &Situation,
    distance: f64,
    timing: &Timing,
    memory: &mut Memory,
) -> Result<(glam::DVec2, f64), Order> {
    let ball = s.ball_or_their_goal();
    match memory.catch_point {
        Some((point, for_ball)) if (for_ball - ball).length() < distance / 2.0 => {
            let d = ball - point;
            Ok((point, d.y.atan2(d.x)))
        }
        _ => match super::geometry::choose_catch(s.me.at, s.me.heading, ball, distance) {
            Some(c) => {
                memory.catch_point = Some((c.point, ball));
                Ok((c.point, c.heading))
            }
            None => Err(moving(-distance, timing)),
        },
    }
}

/// Whether `instructions` fit one packet's payload to a robot (42 bytes).
pub fn fits_packet(instructions: &[Instruction]) -> bool {
    instructions.iter().map(|i| i.encoded_len()).sum::<usize>()
        <= crate::protocol::packet::MAX_ROBOT_PAYLOAD
}

/// The instructions to send, with an SPD_SET 255 first when the wheels
/// may be slowed (`slowed`) and the packet sets no speed itself; and
/// whether the wheels may be slowed after them.
///
/// A packet with SPD_SET below 255 slows the wheels until a later SPD_SET.
/// From then on every packet starts at full speed, not only the next one:
/// the link sends only the newest packet, so the one that restored full
/// speed may have been superseded before it ran, and the packet after it
/// would run slowed, and so would every later one: a robot could be left
/// at a third of its power for long stretches of a match (against basic,
/// 65 of 100 matches won; 83 with this rule). It costs two bytes a packet,
/// and is left out of a packet it would make too long.
pub fn full_speed_first(instructions: &[Instruction], slowed: bool) -> (Vec<Instruction>, bool) {
    let sets = |i: &Instruction| matches!(i, Instruction::SpdSet(_));
    let mut out = Vec::with_capacity(instructions.len() + 1);
    if slowed && !instructions.is_empty() && !instructions.first().is_some_and(sets) {
        out.push(Instruction::SpdSet(255));
    }
    out.extend_from_slice(instructions);
    if !fits_packet(&out) {
        out = instructions.to_vec();
    }
    let slows = |i: &Instruction| matches!(i, Instruction::SpdSet(v) if *v < 255);
    (out, slowed || instructions.iter().any(slows))
}

#[cfg(test)]
mod testing;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn once_slowed_every_packet_starts_at_full_speed() {
        let spin = [Instruction::Spin(600)];
        assert_eq!(full_speed_first(&spin, false), (spin.to_vec(), false));
        let slow = [Instruction::SpdSet(80), Instruction::Strait(100)];
        let (out, slowed) = full_speed_first(&slow, false);
        assert_eq!((out.as_slice(), slowed), (slow.as_slice(), true));
        // Not only the next packet: the one that restored full speed may
        // have been superseded before it ran.
        let mut slowed = slowed;
        for _ in 0..3 {
            let (out, after) = full_speed_first(&spin, slowed);
            assert_eq!(out, [Instruction::SpdSet(255), Instruction::Spin(600)]);
            slowed = after;
        }
        assert!(slowed);
        // A packet that sets its own speed gets no prefix.
        let full = [Instruction::SpdSet(255), Instruction::Strait(100)];
        assert_eq!(full_speed_first(&full, true), (full.to_vec(), true));
        assert_eq!(full_speed_first(&[], true), (vec![], true));
    }

    #[test]
    fn the_prefix_is_left_out_of_a_packet_it_would_make_too_long() {
        use crate::protocol::abi::encode;
        use crate::protocol::packet::MAX_ROBOT_PAYLOAD;
        let waits = |n: usize| vec![Instruction::Wait(1); n];
        // 14 WAITs fill a packet; 13 leave room for the prefix.
        assert_eq!(encode(&waits(14)).len(), MAX_ROBOT_PAYLOAD);
        let (full, slowed) = full_speed_first(&waits(14), true);
        assert_eq!((full, slowed), (waits(14), true));
        let (room, _) = full_speed_first(&waits(13), true);
        assert_eq!(room.first(), Some(&Instruction::SpdSet(255)));
        assert!(encode(&room).len() <= MAX_ROBOT_PAYLOAD);
    }
}
