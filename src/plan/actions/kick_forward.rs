//! `KickForward`: kick the ball towards their goal line (our kickoff, as the rules require).

use glam::DVec2;

use super::{Action, Args, Memory, Order, Situation, Timing, aim_and_kick};
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};

/// Turn to +x and kick.
pub struct KickForward;

const KICK_TIME: usize = 0;

impl Action for KickForward {
    const DEF: ActionDef = ActionDef {
        name: "KickForward",
        doc: "Turn to face straight up the pitch (towards their goal line), then kick.",
        args: &[ArgDef::new(
            "kick_time",
            Kind::Time,
            "How long the kicker fires.",
        )],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, _: &mut Memory) -> Order {
        let ahead = s.me.at + DVec2::new(1000.0, 0.0);
        aim_and_kick(s, ahead, args[KICK_TIME], timing)
    }
}
