//! `Shoot`: turn towards their goal and kick.

use super::{Action, Args, KICK_TIME_ARG, Memory, Order, Situation, Timing, aim_and_kick};
use crate::plan::vocabulary::ActionDef;

/// Aim at the centre of their goal and kick.
pub struct Shoot;

const KICK_TIME: usize = 0;

impl Action for Shoot {
    const DEF: ActionDef = ActionDef {
        name: "Shoot",
        doc: "Turn to face the centre of their goal, then kick; decide again after the turn's delay plus `kick_wait`.",
        args: &[KICK_TIME_ARG],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, _: &mut Memory) -> Order {
        aim_and_kick(s, s.their_goal.centre, args[KICK_TIME], timing)
    }
}
