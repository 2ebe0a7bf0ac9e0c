//! `PassAction`: turn to the clearest direction towards the teammate and kick.

use super::{Action, Args, KICK_TIME_ARG, Memory, Order, Situation, Timing, aim_and_kick};
use crate::plan::geometry::{pass_direction, unit};
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};

/// Pass to the teammate along the ray scan of section 7.3; at their goal
/// when there is no clear ray or no teammate.
pub struct PassAction;

const RAY_LENGTH: usize = 0;
const CLEARANCE: usize = 1;
const MARGIN: usize = 2;
const TARGET_DISTANCE: usize = 3;
const KICK_TIME: usize = 4;

impl Action for PassAction {
    const DEF: ActionDef = ActionDef {
        name: "PassAction",
        doc: "Scan rays for the clearest pass towards the teammate, turn to it and kick; with none, kick towards their goal.",
        args: &[
            ArgDef::new(
                "pass_ray_length",
                Kind::Length,
                "How far each scanned ray reaches.",
            ),
            ArgDef::new(
                "pass_clearance",
                Kind::Length,
                "A ray passing an opponent this close is blocked.",
            ),
            ArgDef::new(
                "pass_margin",
                Kind::Length,
                "Opponents count up to the teammate's distance plus this.",
            ),
            ArgDef::new(
                "pass_target_distance",
                Kind::Length,
                "The aiming point's distance along the chosen ray.",
            ),
            KICK_TIME_ARG,
        ],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, _: &mut Memory) -> Order {
        let dir = s.mate.and_then(|m| {
            let opponents: Vec<_> = s.opponents.iter().map(|o| o.at).collect();
            pass_direction(
                s.me.at,
                m.at,
                &opponents,
                args[RAY_LENGTH],
                args[CLEARANCE],
                args[MARGIN],
            )
        });
        let target = dir.map_or(s.their_goal.centre, |a| {
            s.me.at + unit(a) * args[TARGET_DISTANCE]
        });
        aim_and_kick(s, target, args[KICK_TIME], timing)
    }
}
