//! `ApproachFromGoalSide`: to the ball's catch-point between it and our goal, going round the ball, never pushing it goalwards.

use glam::DVec2;

use super::motion::{around_ball, go_to_pose, slide_in};
use super::move_to_catch_point::{SLOW_DISTANCE_ARG, SLOW_SPEED_ARG};
use super::{Action, Args, CATCH_DISTANCE_ARG, Memory, Order, Situation, Timing};
use crate::plan::vocabulary::ActionDef;

/// For a ball near our goal: the catch-point on the line from the ball to
/// our goal's centre, facing out, so a grab or a touch sends the ball away
/// from our goal. When the way there passes the ball, the robot first goes
/// round it on its own side, so its sideways sweep never pushes the ball.
pub struct ApproachFromGoalSide;

const CATCH_DISTANCE: usize = 0;
const SLOW_DISTANCE: usize = 1;
const SLOW_SPEED: usize = 2;

/// How far in front of our goal line a robot's centre may be, mm.
const GOAL_LINE_MARGIN: f64 = 130.0;

impl Action for ApproachFromGoalSide {
    const DEF: ActionDef = ActionDef {
        name: "ApproachFromGoalSide",
        doc: "Onto the catch-point between the ball and our goal, facing out, by a path round the ball; the last `slow_distance` at SPD_SET `slow_speed`.",
        args: &[CATCH_DISTANCE_ARG, SLOW_DISTANCE_ARG, SLOW_SPEED_ARG],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        let ball = s.ball_or_their_goal();
        let goal = s.our_goal.centre;
        let out = (ball - goal).normalize_or(DVec2::X);
        let mut point = ball - out * args[CATCH_DISTANCE];
        // Never behind our goal line.
        let line = goal.x + GOAL_LINE_MARGIN;
        point.x = point.x.max(line);
        let face = (ball - point).y.atan2((ball - point).x);
        memory.catch_point = None;
        // The way to the staging pose beside the point must clear the ball.
        let right = crate::plan::geometry::right_of(face);
        let side = if (point - s.me.at).dot(right) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let staging = point - right * super::motion::STAGING * side;
        if let Some(waypoint) = around_ball(s.me.at, staging, ball) {
            let waypoint = DVec2::new(waypoint.x.max(line), waypoint.y);
            memory.target = Some(waypoint);
            return go_to_pose(s, waypoint, face, timing);
        }
        memory.target = Some(point);
        slide_in(
            s,
            point,
            face,
            args[SLOW_DISTANCE],
            args[SLOW_SPEED],
            timing,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{memory, situation, timing};
    use super::*;
    use crate::plan::compile::Args;

    const ARGS: Args = Args([150.0, 100.0, 85.0, 0.0, 0.0, 0.0]);

    #[test]
    fn the_point_is_between_the_ball_and_our_goal_facing_out() {
        // Robot goal-side already, below the ball.
        let ball = DVec2::new(-1100.0, 100.0);
        let s = situation(DVec2::new(-1250.0, -400.0), 0.0, Some(ball));
        let mut m = memory();
        ApproachFromGoalSide::act(&s, &ARGS, &timing(), &mut m);
        let t = m.target.expect("target");
        assert!(t.x < ball.x, "goal side: {t}");
        assert!((t.distance(ball) - 150.0).abs() < 1.0);
    }

    #[test]
    fn a_robot_beyond_the_ball_goes_round_it_first() {
        // The robot is upfield of the ball: its straight way to the goal
        // side would sweep the ball into our goal.
        let ball = DVec2::new(-1100.0, 0.0);
        let s = situation(DVec2::new(-700.0, 20.0), 180.0, Some(ball));
        let mut m = memory();
        ApproachFromGoalSide::act(&s, &ARGS, &timing(), &mut m);
        let w = m.target.expect("waypoint");
        assert!(w.distance(ball) > 250.0, "round the ball: {w}");
        assert!(crate::plan::replan::distance_to_segment(ball, s.me.at, w) >= 150.0);
    }
}
