//! `Brake`: brake and hold position.

use super::{Action, Args, Memory, Order, Situation, Timing};
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};
use crate::protocol::Instruction;

/// Brake for `brake_time`.
pub struct Brake;

const BRAKE_TIME: usize = 0;

impl Action for Brake {
    const DEF: ActionDef = ActionDef {
        name: "Brake",
        doc: "Brake and hold position; decide again after `default_delay`.",
        args: &[ArgDef::new(
            "brake_time",
            Kind::Time,
            "How long the robot brakes.",
        )],
    };

    fn act(_: &Situation, args: &Args, timing: &Timing, _: &mut Memory) -> Order {
        let ms = (args[BRAKE_TIME] * 1000.0).round().clamp(0.0, 65535.0) as u16;
        Order {
            instructions: vec![Instruction::Brake(ms)],
            delay: timing.default_delay,
        }
    }
}
