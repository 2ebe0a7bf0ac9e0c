//! `KickForward`: kick the ball towards their goal line (our kickoff, as the rules require).

use glam::DVec2;

use super::{Action, Args, KICK_TIME_ARG, Memory, Order, Situation, Timing, aim_and_kick};
use crate::plan::vocabulary::ActionDef;

/// Turn to +x and kick.
pub struct KickForward;

const KICK_TIME: usize = 0;

impl Action for KickForward {
    const DEF: ActionDef = ActionDef {
        name: "KickForward",
        doc: "Turn to face straight up the pitch (towards their goal line), then kick.",
        args: &[KICK_TIME_ARG],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, _: &mut Memory) -> Order {
        let ahead = s.me.at + DVec2::new(1000.0, 0.0);
        aim_and_kick(s, ahead, args[KICK_TIME], timing)
    }
}
