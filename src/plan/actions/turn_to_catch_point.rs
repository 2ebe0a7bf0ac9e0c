//! `TurnToCatchPoint`: turn for the chosen catch-point.

use super::{
    Action, Args, CATCH_DISTANCE_ARG, Memory, Order, Situation, Timing, catch_point, moving,
    turn_unless_accepted, turning,
};
use crate::plan::geometry::strait_towards;
use crate::plan::vocabulary::ActionDef;
use crate::world::geometry::wrap_angle;

/// Choose the catch-point needing the smaller turn and turn so that the
/// robot faces the ball from it (appendix D.3, section 7.3.1). When the
/// rotation threshold accepts the heading, the turn is done: it moves
/// sideways onto the point instead.
pub struct TurnToCatchPoint;

const CATCH_DISTANCE: usize = 0;

impl Action for TurnToCatchPoint {
    const DEF: ActionDef = ActionDef {
        name: "TurnToCatchPoint",
        doc: "Turn to face the ball from the catch-point that needs the smaller turn; once the heading is accepted, move sideways onto it.",
        args: &[CATCH_DISTANCE_ARG],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        match catch_point(s, args[CATCH_DISTANCE], timing, memory) {
            Ok((point, face)) => {
                match turn_unless_accepted(wrap_angle(face - s.me.heading), memory) {
                    Some(t) => turning(Some(t), timing),
                    None => moving(strait_towards(s.me.at, s.me.heading, point), timing),
                }
            }
            Err(step_away) => step_away,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{memory, situation, timing};
    use super::*;
    use crate::protocol::Instruction;
    use glam::DVec2;

    #[test]
    fn it_turns_only_then_moves_once_the_heading_is_accepted() {
        // From (-600, 0) facing 90 degrees, the nearer catch-point faces the
        // ball at +75.5: a 14.5 degree clockwise turn and nothing else.
        let s = situation(DVec2::new(-600.0, 0.0), 90.0, Some(DVec2::ZERO));
        let mut m = memory();
        let args = Args::of(&[150.0]);
        let o = TurnToCatchPoint::act(&s, &args, &timing(), &mut m);
        let [Instruction::Spin(arcmin)] = o.instructions[..] else {
            panic!("{:?}", o.instructions)
        };
        assert!((arcmin - 869).abs() <= 2, "{arcmin}");
        assert_eq!(o.delay, 0.75, "0.25 s + 0.5 s for one started 45 degrees");
        // Turned: the threshold accepts, so it moves onto the point.
        let s = situation(DVec2::new(-600.0, 0.0), 75.5, Some(DVec2::ZERO));
        let o = TurnToCatchPoint::act(&s, &args, &timing(), &mut m);
        assert!(
            matches!(o.instructions[..], [Instruction::Strait(_)]),
            "{:?}",
            o.instructions
        );
    }
}
