//! `CarryForward`: holding the ball, move sideways towards their goal, so the shot comes from nearer.

use super::motion::{SMALLEST_TURN, holding_spin};
use super::{Action, Args, Memory, Order, Situation, Timing, strait};
use crate::plan::geometry::right_of;
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};
use crate::world::geometry::wrap_angle;
use std::f64::consts::FRAC_PI_2;

/// A shot from far gives a goalkeeper time to move across. The robot
/// moves only sideways, and a held ball stays between its closed grabbers
/// as it moves, so it carries the ball nearer first: it turns (holding
/// the ball, with HOLD_SPIN when it has the extensions) to whichever of
/// the two headings puts their goal's centre on its sideways axis with the
/// smaller turn, and moves `carry_step` along it, never past `carry_stop`
/// from their goal's centre.
pub struct CarryForward;

const STEP: usize = 0;
const STOP: usize = 1;

impl Action for CarryForward {
    const DEF: ActionDef = ActionDef {
        name: "CarryForward",
        doc: "Holding the ball, turn its sideways axis onto their goal's centre (the smaller turn, HOLD_SPIN with the extensions) and move up to `carry_step` towards it, stopping `carry_stop` from it.",
        args: &[
            ArgDef::new("carry_step", Kind::Length, "How far one carry goes."),
            ArgDef::new(
                "carry_stop",
                Kind::Length,
                "How near their goal's centre a carry ends.",
            ),
        ],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        let d = s.their_goal.centre - s.me.at;
        let towards = d.y.atan2(d.x);
        // Moving right (+) faces `towards + 90 deg`; moving left faces `towards - 90 deg`.
        let right_turn = wrap_angle(towards + FRAC_PI_2 - s.me.heading);
        let left_turn = wrap_angle(towards - FRAC_PI_2 - s.me.heading);
        let (turn, sign) = if right_turn.abs() <= left_turn.abs() {
            (right_turn, 1.0)
        } else {
            (left_turn, -1.0)
        };
        let mm = args[STEP].min((d.length() - args[STOP]).max(0.0)) * sign;
        let mut order = Order {
            instructions: Vec::new(),
            delay: timing.no_turn,
        };
        if turn.abs() >= SMALLEST_TURN {
            order.instructions.push(holding_spin(s, turn));
            order.delay = timing.turn_delay(turn);
        }
        let heading = s.me.heading
            + if turn.abs() >= SMALLEST_TURN {
                turn
            } else {
                0.0
            };
        if mm.abs() >= super::motion::SMALLEST_MOVE {
            order.instructions.push(strait(mm));
            order.delay += timing.move_delay(mm);
            memory.target = Some(s.me.at + right_of(heading) * mm);
        }
        order
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::super::testing::{memory, situation, timing};
    use super::*;
    use crate::plan::compile::Args;
    use crate::protocol::Instruction;

    const ARGS: Args = Args::of(&[400.0, 700.0]);

    #[test]
    fn it_turns_the_smaller_way_and_carries_towards_their_goal() {
        // Their goal is at +x. Facing +y, the robot's right is +x: no turn.
        let s = situation(DVec2::new(-500.0, 0.0), 90.0, None);
        let mut m = memory();
        let o = CarryForward::act(&s, &ARGS, &timing(), &mut m);
        assert_eq!(o.instructions, [Instruction::Strait(400)]);
        let t = m.target.expect("target");
        assert!(t.distance(DVec2::new(-100.0, 0.0)) < 1e-6, "{t}");
        // Facing -y a little off, the robot's left is +x: a small turn, then left.
        let mut s = situation(DVec2::new(-500.0, 0.0), -80.0, None);
        s.extensions = true;
        let o = CarryForward::act(&s, &ARGS, &timing(), &mut m);
        assert!(
            matches!(
                o.instructions[..],
                [Instruction::HoldSpin(_), Instruction::Strait(-400)]
            ),
            "{:?}",
            o.instructions
        );
    }

    #[test]
    fn it_stops_short_of_their_goal() {
        let s = situation(DVec2::new(555.0, 0.0), 90.0, None);
        let o = CarryForward::act(&s, &ARGS, &timing(), &mut memory());
        // 900 mm from their goal's centre, stopping 700 from it: 200 mm.
        assert_eq!(o.instructions, [Instruction::Strait(200)]);
    }
}
