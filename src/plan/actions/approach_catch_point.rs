//! `ApproachCatchPoint`: turn for the catch-point and move onto it, in one packet.

use super::{
    Action, Args, CATCH_DISTANCE_ARG, Memory, Order, Situation, Timing, catch_point, spin, strait,
    turn_unless_accepted,
};
use crate::plan::geometry::strait_towards;
use crate::plan::vocabulary::ActionDef;
use crate::world::geometry::wrap_angle;

/// `TurnToCatchPoint` and `GoToStaticBall` in one decision: the turn (unless
/// the rotation threshold accepts the heading) and the sideways move go in
/// one packet, and the next decision waits for both. This is how the
/// planner approached the ball before the two actions followed appendix
/// D.3 one decision each.
pub struct ApproachCatchPoint;

const CATCH_DISTANCE: usize = 0;

impl Action for ApproachCatchPoint {
    const DEF: ActionDef = ActionDef {
        name: "ApproachCatchPoint",
        doc: "Turn for the catch-point (unless accepted) and move sideways onto it, in one packet.",
        args: &[CATCH_DISTANCE_ARG],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        let (point, face) = match catch_point(s, args[CATCH_DISTANCE], timing, memory) {
            Ok(p) => p,
            Err(step_away) => return step_away,
        };
        let mut instructions = Vec::new();
        let mut delay = 0.0;
        let mut heading = s.me.heading;
        if let Some(t) = turn_unless_accepted(wrap_angle(face - s.me.heading), memory) {
            instructions.push(spin(t));
            delay += timing.turn_delay(t);
            heading = face;
        }
        let mm = strait_towards(s.me.at, heading, point);
        instructions.push(strait(mm));
        Order {
            instructions,
            delay: delay + timing.move_delay(mm),
        }
    }
}
