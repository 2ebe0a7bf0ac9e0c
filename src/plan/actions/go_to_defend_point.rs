//! `GoToDefendPoint`: move sideways to the defending point.

use super::{Action, Args, Memory, Order, Situation, Timing, moving};
use crate::plan::geometry::strait_towards;
use crate::plan::vocabulary::ActionDef;

/// Move sideways towards the defending point.
pub struct GoToDefendPoint;

impl Action for GoToDefendPoint {
    const DEF: ActionDef = ActionDef {
        name: "GoToDefendPoint",
        doc: "Move sideways by the defending point's offset along the robot's sideways axis.",
        args: &[],
    };

    fn act(s: &Situation, _: &Args, timing: &Timing, _: &mut Memory) -> Order {
        moving(
            strait_towards(s.me.at, s.me.heading, s.defend_point),
            timing,
        )
    }
}
