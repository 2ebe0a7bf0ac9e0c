//! `RotateToDefendPoint`: turn so that moving sideways leads to the defending point.

use super::{Action, Args, Memory, Order, Situation, Timing, turn_unless_accepted, turning};
use crate::plan::situation::turn_to_side;
use crate::plan::vocabulary::ActionDef;

/// Put the defending point on the robot's sideways axis.
pub struct RotateToDefendPoint;

impl Action for RotateToDefendPoint {
    const DEF: ActionDef = ActionDef {
        name: "RotateToDefendPoint",
        doc: "Turn (the smaller way) so that the defending point is straight to one side.",
        args: &[],
    };

    fn act(s: &Situation, _: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        turning(
            turn_unless_accepted(turn_to_side(s.me, s.defend_point), memory),
            timing,
        )
    }
}
