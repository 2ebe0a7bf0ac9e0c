//! `InterceptBall`: across onto the line of a ball coming at us, facing it (the improvement of the spec's section 7.3.2).

use glam::DVec2;

use super::motion::go_to_pose;
use super::{Action, Args, Memory, Order, Situation, Timing, spin, strait};
use crate::plan::geometry::{path_crossing, right_of};
use crate::plan::vocabulary::{ArgDef, Kind};
use crate::world::geometry::wrap_angle;

/// The spec's section 7.3.2 improvement: a defender far from its defending
/// point while the ball comes does not go there; it gets onto the ball's
/// line. Sideways moves are the quickest, so when its sideways line crosses
/// the ball's path ahead of the ball, in front of our goal, and it can get
/// there about as soon as the ball, it only slides there. Otherwise it turns
/// to face the ball and slides onto its line where it passes nearest, or,
/// when the ball is past it already, where it reaches our goal line. With
/// no ball moving it goes to the defending point, facing the ball.
pub struct InterceptBall;

/// Its args, in order: how fast the robot is taken to slide (mm/s), how
/// much later than the ball it may arrive and still slide (s), how much
/// longer a turn to face the ball may be than one to face away (radians),
/// and how far in front of our goal line it meets the ball at least (mm).
const SPEED: usize = 0;
const SLACK: usize = 1;
const TURN_PREFERENCE: usize = 2;
const GOAL_LINE_MARGIN: usize = 3;

impl Action for InterceptBall {
    const DEF: crate::plan::vocabulary::ActionDef = crate::plan::vocabulary::ActionDef {
        name: "InterceptBall",
        doc: "Onto the moving ball's line in front of our goal: a slide when the robot's sideways line crosses it in time, else face the ball and slide to where it passes nearest (or reaches our goal line, once past); one packet.",
        args: &[
            ArgDef::new(
                "intercept_speed",
                Kind::Speed,
                "How fast the robot is taken to slide when judging whether it gets onto the ball's path in time.",
            ),
            ArgDef::new(
                "intercept_slack",
                Kind::Time,
                "How much later than the ball the robot may get there and still only slide (the ball slows as it rolls).",
            ),
            ArgDef::new(
                "intercept_turn_preference",
                Kind::Angle,
                "How much longer the turn to face the ball may be than the one to face away from it.",
            ),
            ArgDef::new(
                "intercept_line",
                Kind::Length,
                "How far in front of our goal line the robot meets the ball at least.",
            ),
        ],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        let Some((ball, v)) = s
            .ball
            .map(|b| (b.at, b.velocity))
            .filter(|(_, v)| v.length_squared() > 1.0)
        else {
            // No ball coming: face it from the defending point.
            let ball = s.ball_or_their_goal();
            let d = ball - s.defend_point;
            memory.target = Some(s.defend_point);
            return go_to_pose(s, s.defend_point, d.y.atan2(d.x), timing);
        };
        let line = s.our_goal.centre.x + args[GOAL_LINE_MARGIN];
        let face = (-v).y.atan2(-v.x);
        // Without a turn: where the ball's path crosses the robot's sideways
        // line, if the ball has not passed it and the robot gets there first.
        if let Some((t, mm)) = path_crossing(s.me.at, s.me.heading, ball, v) {
            let point = s.me.at + right_of(s.me.heading) * mm;
            if t > 0.0 && point.x >= line && mm.abs() / args[SPEED].max(1.0) <= t + args[SLACK] {
                memory.target = Some(point);
                return Order {
                    instructions: vec![strait(mm)],
                    delay: timing.move_delay(mm),
                };
            }
        }
        // Otherwise turn onto the line: where it passes nearest, or, once the
        // ball is past the robot, where it reaches our goal line.
        let t = (s.me.at - ball).dot(v) / v.length_squared();
        let nearest = ball + v * t;
        let point = if t > 0.0 && nearest.x >= line {
            nearest
        } else if v.x < 0.0 && ball.x > line {
            ball + v * ((line - ball.x) / v.x)
        } else {
            DVec2::new(nearest.x.max(line), nearest.y)
        };
        memory.target = Some(point);
        // Facing the ball or away from it, whichever is the smaller turn:
        // the body blocks either way, and a long turn lets the ball by.
        let mut turn = wrap_angle(face - s.me.heading);
        let mut face = face;
        if turn.abs() > std::f64::consts::FRAC_PI_2 + args[TURN_PREFERENCE] {
            face = wrap_angle(face + std::f64::consts::PI);
            turn = wrap_angle(face - s.me.heading);
        }
        let mut instructions = Vec::new();
        let mut delay = timing.no_turn;
        if turn.abs() >= super::motion::SMALLEST_TURN {
            instructions.push(spin(turn));
            delay = timing.turn_delay(turn);
        }
        let mm = (point - s.me.at).dot(right_of(face));
        instructions.push(strait(mm));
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

    /// `game.ron`'s args: speed, slack, turn preference, goal-line margin.
    fn args() -> Args {
        Args::of(&[340.0, 0.3, 0.35, 150.0])
    }

    #[test]
    fn the_defender_moves_across_onto_the_balls_line() {
        let mut s = situation(DVec2::new(-900.0, 400.0), 0.0, None);
        s.ball = Some(BallFacts {
            at: DVec2::new(0.0, 0.0),
            velocity: DVec2::new(-1000.0, 0.0),
        });
        let mut m = memory();
        let o = InterceptBall::act(&s, &args(), &timing(), &mut m);
        let p = m.target.expect("target");
        assert!((p - DVec2::new(-900.0, 0.0)).length() < 1e-6, "{p}");
        // Facing the ball (+x) already: no turn, 400 mm to the right.
        assert_eq!(o.instructions, [crate::protocol::Instruction::Strait(400)]);
    }

    #[test]
    fn a_ball_crossing_its_sideways_line_in_time_is_met_by_a_slide() {
        // Facing +y (sideways axis along x), the ball coming from upfield
        // at an angle: the path crosses x-axis line ahead of the ball.
        let mut s = situation(DVec2::new(-600.0, 0.0), 90.0, None);
        s.ball = Some(BallFacts {
            at: DVec2::new(0.0, 300.0),
            velocity: DVec2::new(-1000.0, -300.0),
        });
        let mut m = memory();
        let o = InterceptBall::act(&s, &args(), &timing(), &mut m);
        // On the ball's path: (0, 300) + t (-1000, -300) at y = 0 is
        // x = -1000, 400 mm to the robot's left, with no turn.
        assert_eq!(o.instructions, [crate::protocol::Instruction::Strait(-400)]);
        let p = m.target.expect("target");
        assert!((p - DVec2::new(-1000.0, 0.0)).length() < 1e-6, "{p}");
    }

    #[test]
    fn a_ball_past_the_robot_is_met_where_it_reaches_our_goal_line() {
        // The ball is between the robot and our goal, rolling in; the
        // robot's sideways line (x = -900) is behind the ball.
        let mut s = situation(DVec2::new(-900.0, 400.0), 0.0, None);
        s.ball = Some(BallFacts {
            at: DVec2::new(-1100.0, 0.0),
            velocity: DVec2::new(-300.0, 0.0),
        });
        let mut m = memory();
        InterceptBall::act(&s, &args(), &timing(), &mut m);
        let p = m.target.expect("target");
        assert!(
            p.x < -1100.0 && p.y.abs() < 1e-6,
            "ahead of the ball, on its path: {p}"
        );
        assert!(p.x >= s.our_goal.centre.x + 150.0 - 1e-6, "{p}");
    }
}
