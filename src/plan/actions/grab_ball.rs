//! `GrabBall`: close the grabbers on the ball in the catch zone.

use super::{Action, Args, Memory, Order, Situation, Timing};
use crate::plan::vocabulary::ActionDef;
use crate::protocol::Instruction;

/// Close the grabbers; the catch-point is done with.
pub struct GrabBall;

impl Action for GrabBall {
    const DEF: ActionDef = ActionDef {
        name: "GrabBall",
        doc: "Close the grabbers on the ball; the next decision waits for the whole close sequence (`close_time`).",
        args: &[],
    };

    fn act(_: &Situation, _: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        memory.catch_point = None;
        Order {
            instructions: vec![Instruction::GrabberClose],
            delay: timing.close_time,
        }
    }
}
