//! `OpenGrabbers`: open the grabbers.

use super::{Action, Args, Memory, Order, Situation, Timing};
use crate::plan::vocabulary::ActionDef;
use crate::protocol::Instruction;

/// Open the grabbers.
pub struct OpenGrabbers;

impl Action for OpenGrabbers {
    const DEF: ActionDef = ActionDef {
        name: "OpenGrabbers",
        doc: "Open the grabbers; the next decision comes after `open_time`.",
        args: &[],
    };

    fn act(_: &Situation, _: &Args, timing: &Timing, _: &mut Memory) -> Order {
        Order {
            instructions: vec![Instruction::GrabberOpen],
            delay: timing.open_time,
        }
    }
}
