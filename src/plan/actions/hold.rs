//! `Hold`: send nothing; the robot stays as it is.

use super::{Action, Args, Memory, Order, Situation, Timing};
use crate::plan::vocabulary::ActionDef;

/// Do nothing.
pub struct Hold;

impl Action for Hold {
    const DEF: ActionDef = ActionDef {
        name: "Hold",
        doc: "Send nothing (the robot finishes what it was doing); decide again after `default_delay`.",
        args: &[],
    };

    fn act(_: &Situation, _: &Args, timing: &Timing, _: &mut Memory) -> Order {
        Order {
            instructions: Vec::new(),
            delay: timing.default_delay,
        }
    }
}
