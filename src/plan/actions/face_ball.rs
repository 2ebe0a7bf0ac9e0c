//! `FaceBall`: turn to face the ball.

use super::{
    Action, Args, Memory, Order, Situation, Timing, heading_to, turn_unless_accepted, turning,
};
use crate::plan::vocabulary::ActionDef;
use crate::world::geometry::wrap_angle;

/// Turn towards the ball (or their goal when it is not seen).
pub struct FaceBall;

impl Action for FaceBall {
    const DEF: ActionDef = ActionDef {
        name: "FaceBall",
        doc: "Turn to face the ball, unless the rotation threshold accepts the heading.",
        args: &[],
    };

    fn act(s: &Situation, _: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        let error = wrap_angle(heading_to(s, s.ball_or_their_goal()) - s.me.heading);
        turning(turn_unless_accepted(error, memory), timing)
    }
}
