//! `ShootOpen`: turn (holding the ball) to the open part of their goal and kick; a large turn first, alone.

use super::{Action, Args, KICK_TIME_ARG, Memory, Order, Situation, Timing, heading_to, kick};
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};
use crate::world::geometry::wrap_angle;

/// Shoot where the goalkeeper is not: the point of their mouth whose line
/// clears every robot by most ([`crate::plan::aim::open_aim`]).
///
/// The turn holds the ball with HOLD_SPIN when the robot runs the
/// extensions. A turn of up to `aim_tolerance` goes in one packet with the
/// kick; a robot further off only turns, and decides again once it has
/// stood still (`replan_still`), knowing from the camera where it faces.
/// A turn and a kick in one packet kick wherever the turn ended, and a
/// robot turning with the ball near a wall or beside an opponent is often
/// stopped short while its wheels slip, so the encoders call the turn
/// done: of 78 shots in ten matches against `basic.ron` sent that way, 41
/// left more than 10 degrees off their aim (docs/play-history.md, the
/// eighth pass). A turn under 4 degrees
/// (`SMALLEST_TURN` of the actions' motion) is left out.
pub struct ShootOpen;

const KICK_TIME: usize = 0;
const AIM_TOLERANCE: usize = 1;

impl Action for ShootOpen {
    const DEF: ActionDef = ActionDef {
        name: "ShootOpen",
        doc: "Turn to the open part of their goal (away from the robots in the way), holding the ball with HOLD_SPIN when the robot has the extensions, and kick; a turn over aim_tolerance is made alone, and the kick waits for a later decision.",
        args: &[
            KICK_TIME_ARG,
            ArgDef::new(
                "aim_tolerance",
                Kind::Angle,
                "The largest turn sent in one packet with the kick; a larger one is sent alone, and the robot kicks on a later decision, once the camera sees it facing the aim.",
            ),
        ],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, _: &mut Memory) -> Order {
        let aim = s.open_shot();
        let turn = wrap_angle(heading_to(s, aim.point) - s.me.heading);
        let mut order = Order {
            instructions: Vec::new(),
            delay: timing.no_turn,
        };
        if turn.abs() >= super::motion::SMALLEST_TURN {
            order
                .instructions
                .push(super::motion::holding_spin(s, turn));
            order.delay = timing.turn_delay(turn);
            if turn.abs() > args[AIM_TOLERANCE] {
                // The turn alone: the kick waits for the next decision.
                return order;
            }
        }
        order.instructions.push(kick(args[KICK_TIME]));
        order.delay += timing.kick_wait;
        order
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::super::testing::{memory, situation, timing};
    use super::*;
    use crate::plan::compile::Args;
    use crate::plan::situation::RobotFacts;
    use crate::protocol::Instruction;

    fn shoot(s: &Situation) -> Order {
        ShootOpen::act(
            s,
            &Args::of(&[0.1, 6f64.to_radians()]),
            &timing(),
            &mut memory(),
        )
    }

    #[test]
    fn it_turns_away_from_the_keeper_holding_the_ball_and_kicks_only_once_facing_there() {
        let mut s = situation(DVec2::new(800.0, 0.0), 0.0, None);
        s.extensions = true;
        s.opponents.push(RobotFacts {
            at: DVec2::new(1380.0, 80.0),
            heading: 0.0,
        });
        // The keeper is above the centre: turn clockwise, down, and no kick
        // in the same packet.
        let o = shoot(&s);
        let [Instruction::HoldSpin(a)] = o.instructions[..] else {
            panic!("{:?}", o.instructions)
        };
        assert!(a > 0, "{a}");
        // Facing where that turn was to end: the kick alone.
        s.me.heading = -f64::from(a).to_radians() / 60.0;
        assert_eq!(shoot(&s).instructions, [Instruction::Kick(100)]);
        // A turn stopped short (a wall, an opponent) is turned again.
        s.me.heading /= 3.0;
        assert!(matches!(shoot(&s).instructions[..], [Instruction::HoldSpin(b)] if b > 0));
        // Within a larger tolerance, the turn and the kick in one packet.
        let o = ShootOpen::act(
            &s,
            &Args::of(&[0.1, 30f64.to_radians()]),
            &timing(),
            &mut memory(),
        );
        assert!(
            matches!(o.instructions[..], [Instruction::HoldSpin(b), Instruction::Kick(100)] if b > 0),
            "{:?}",
            o.instructions
        );
    }

    #[test]
    fn a_robot_without_the_extensions_turns_with_a_plain_spin() {
        let mut s = situation(DVec2::new(800.0, 0.0), 40.0, None);
        s.extensions = false;
        assert!(matches!(shoot(&s).instructions[..], [Instruction::Spin(_)]));
    }
}
