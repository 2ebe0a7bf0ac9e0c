//! `GoToStaticBall`: move sideways onto the catch-point of a still ball.

use super::{
    Action, Args, CATCH_DISTANCE_ARG, Memory, Order, Situation, Timing, TurnToCatchPoint,
    catch_point, moving,
};
use crate::plan::geometry::{strait_towards, unit};
use crate::plan::vocabulary::ActionDef;

/// Move sideways onto the catch-point, without turning (appendix D.3: the
/// robot already faces the ball). A point off the robot's sideways line
/// (more than a third of the catch distance ahead or behind, after a turn
/// that went wide) cannot be reached by moving sideways: it is given up
/// and the robot turns for a new one, as `TurnToCatchPoint` does.
pub struct GoToStaticBall;

const CATCH_DISTANCE: usize = 0;

impl Action for GoToStaticBall {
    const DEF: ActionDef = ActionDef {
        name: "GoToStaticBall",
        doc: "Move sideways (no turn) onto the catch-point, kept after an overshoot while the ball stays put.",
        args: &[CATCH_DISTANCE_ARG],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        match catch_point(s, args[CATCH_DISTANCE], timing, memory) {
            Ok((point, _)) => {
                let ahead = (point - s.me.at).dot(unit(s.me.heading));
                if ahead.abs() > args[CATCH_DISTANCE] / 3.0 {
                    memory.catch_point = None;
                    return TurnToCatchPoint::act(s, args, timing, memory);
                }
                moving(strait_towards(s.me.at, s.me.heading, point), timing)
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
    fn it_moves_sideways_onto_the_catch_point_without_turning() {
        // At (-600, 0), already facing the ball from the nearer catch-point
        // (75.5 degrees), with the ball at the origin: the point is 581 mm
        // along the sideways axis, and there is no turn.
        let s = situation(DVec2::new(-600.0, 0.0), 75.5, Some(DVec2::ZERO));
        let mut m = memory();
        let o = GoToStaticBall::act(&s, &Args::of(&[150.0]), &timing(), &mut m);
        let [Instruction::Strait(mm)] = o.instructions[..] else {
            panic!("{:?}", o.instructions)
        };
        assert!((mm.abs() - 581).abs() <= 3, "{mm}");
        assert_eq!(o.delay, 1.5, "a move over 500 mm");
        assert!(m.catch_point.is_some(), "the point is remembered");
    }

    #[test]
    fn a_point_it_cannot_reach_sideways_is_given_up_for_a_turn() {
        // 370 mm from the ball and facing it, with a kept point 150 mm from
        // the ball straight ahead: sideways moves never get there.
        let s = situation(DVec2::new(-370.0, 0.0), 0.0, Some(DVec2::ZERO));
        let mut m = memory();
        m.catch_point = Some((DVec2::new(-150.0, 0.0), DVec2::ZERO));
        let args = Args::of(&[150.0]);
        let o = GoToStaticBall::act(&s, &args, &timing(), &mut m);
        assert!(
            matches!(o.instructions[..], [Instruction::Spin(_)]),
            "{:?}",
            o.instructions
        );
        let (point, _) = m.catch_point.unwrap();
        assert!(
            (point.length() - 150.0).abs() < 1e-6 && point.y.abs() > 1.0,
            "a tangent point: {point}"
        );
    }
}
