//! `InterceptBall`: across onto the line of a ball coming at us, facing it (the improvement of the spec's section 7.3.2).

use glam::DVec2;

use super::{Action, Args, Memory, Order, Situation, Timing, spin, strait};
use crate::plan::geometry::right_of;
use crate::world::geometry::wrap_angle;

/// The spec's section 7.3.2 improvement: a defender far from its defending
/// point while the ball comes does not go there; it turns to face the ball
/// and moves sideways onto the ball's line where it passes nearest, in one
/// packet. A ball moving away from the robot is met at the defending point.
pub struct InterceptBall;

/// How far in front of our goal line the robot meets the ball at least, mm.
const GOAL_LINE_MARGIN: f64 = 150.0;

impl Action for InterceptBall {
    const DEF: crate::plan::vocabulary::ActionDef = crate::plan::vocabulary::ActionDef {
        name: "InterceptBall",
        doc: "Face the incoming ball and move sideways onto its line where it passes nearest (in front of our goal line); one packet.",
        args: &[],
    };

    fn act(s: &Situation, _: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        let (ball, v) = s
            .ball
            .map_or((s.defend_point, DVec2::ZERO), |b| (b.at, b.velocity));
        let point = if v.length_squared() > 1.0 {
            let t = (s.me.at - ball).dot(v) / v.length_squared();
            let p = ball + v * t.max(0.0);
            DVec2::new(p.x.max(s.our_goal.centre.x + GOAL_LINE_MARGIN), p.y)
        } else {
            s.defend_point
        };
        let face = if v.length_squared() > 1.0 {
            (-v).y.atan2(-v.x)
        } else {
            (ball - point).y.atan2((ball - point).x)
        };
        let turn = wrap_angle(face - s.me.heading);
        let mut instructions = Vec::new();
        let mut delay = timing.no_turn;
        if turn.abs() >= super::motion::SMALLEST_TURN {
            instructions.push(spin(turn));
            delay = timing.turn_delay(turn);
        }
        let mm = (point - s.me.at).dot(right_of(face));
        instructions.push(strait(mm));
        memory.target = Some(point);
        Order {
            instructions,
            delay: delay + timing.move_delay(mm),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{memory, situation, timing};
    use super::*;
    use crate::plan::compile::Args;
    use crate::plan::situation::BallFacts;

    #[test]
    fn the_defender_moves_across_onto_the_balls_line() {
        let mut s = situation(DVec2::new(-900.0, 400.0), 0.0, None);
        s.ball = Some(BallFacts {
            at: DVec2::new(0.0, 0.0),
            velocity: DVec2::new(-1000.0, 0.0),
        });
        let mut m = memory();
        let o = InterceptBall::act(&s, &Args::default(), &timing(), &mut m);
        let p = m.target.expect("target");
        assert!((p - DVec2::new(-900.0, 0.0)).length() < 1e-6, "{p}");
        // Facing the ball (+x) already: no turn, 400 mm to the right.
        assert_eq!(o.instructions, [crate::protocol::Instruction::Strait(400)]);
    }
}
