//! `FollowBallOnGoalLine`: stay just off our goal line, level with the ball (defending a penalty).

use glam::DVec2;

use super::{Action, Args, Memory, Order, Situation, Timing, moving};
use crate::plan::geometry::strait_towards;
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};

/// Keep level with the ball, `goal_line_distance` in front of our goal line.
pub struct FollowBallOnGoalLine;

const GOAL_LINE_DISTANCE: usize = 0;

impl Action for FollowBallOnGoalLine {
    const DEF: ActionDef = ActionDef {
        name: "FollowBallOnGoalLine",
        doc: "Move sideways towards the point level with the ball, `goal_line_distance` in front of our goal line.",
        args: &[ArgDef::new(
            "goal_line_distance",
            Kind::Length,
            "How far in front of our goal line the robot stays.",
        )],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, _: &mut Memory) -> Order {
        let ball = s.ball_or_their_goal();
        let target = DVec2::new(s.our_goal.centre.x + args[GOAL_LINE_DISTANCE], ball.y);
        moving(strait_towards(s.me.at, s.me.heading, target), timing)
    }
}
