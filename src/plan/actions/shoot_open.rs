//! `ShootOpen`: turn (holding the ball) to the open part of their goal and kick.

use super::{Action, Args, KICK_TIME_ARG, Memory, Order, Situation, Timing, heading_to};
use crate::plan::vocabulary::ActionDef;
use crate::protocol::Instruction;
use crate::world::geometry::wrap_angle;

/// Shoot where the goalkeeper is not: the point of their mouth whose line
/// clears every robot by most ([`crate::plan::aim::open_aim`]). The turn holds the ball with
/// HOLD_SPIN when the robot runs the extensions; a turn under 5 degrees is
/// left out.
pub struct ShootOpen;

const KICK_TIME: usize = 0;

impl Action for ShootOpen {
    const DEF: ActionDef = ActionDef {
        name: "ShootOpen",
        doc: "Turn to the open part of their goal (away from the robots in the way), holding the ball with HOLD_SPIN when the robot has the extensions, and kick.",
        args: &[KICK_TIME_ARG],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, _: &mut Memory) -> Order {
        let aim = s.open_shot();
        let turn = wrap_angle(heading_to(s, aim.point) - s.me.heading);
        let ms = (args[KICK_TIME] * 1000.0).round().clamp(1.0, 65535.0) as u16;
        let mut instructions = Vec::new();
        let mut delay = timing.no_turn;
        if turn.abs() >= super::motion::SMALLEST_TURN {
            instructions.push(super::motion::holding_spin(s, turn));
            delay = timing.turn_delay(turn);
        }
        instructions.push(Instruction::Kick(ms));
        Order {
            instructions,
            delay: delay + timing.kick_wait,
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::super::testing::{memory, situation, timing};
    use super::*;
    use crate::plan::compile::Args;
    use crate::plan::situation::RobotFacts;

    #[test]
    fn it_aims_away_from_the_keeper_and_holds_the_ball_while_turning() {
        let mut s = situation(DVec2::new(800.0, 0.0), 0.0, None);
        s.extensions = true;
        s.opponents.push(RobotFacts {
            at: DVec2::new(1380.0, 80.0),
            heading: 0.0,
        });
        let o = ShootOpen::act(
            &s,
            &Args([0.1, 0.0, 0.0, 0.0, 0.0, 0.0]),
            &timing(),
            &mut memory(),
        );
        // The keeper is above the centre: turn clockwise, down.
        match o.instructions[..] {
            [Instruction::HoldSpin(a), Instruction::Kick(100)] => assert!(a > 0, "{a}"),
            ref other => panic!("{other:?}"),
        }
    }
}
