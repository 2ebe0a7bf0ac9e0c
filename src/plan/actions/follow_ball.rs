//! `FollowBall`: move sideways into the path of a kicked ball.

use glam::DVec2;

use super::{Action, Args, Memory, Order, Situation, Timing, moving};
use crate::plan::geometry::intercept;
use crate::plan::vocabulary::ActionDef;

/// Stay in the path of a moving ball.
pub struct FollowBall;

impl Action for FollowBall {
    const DEF: ActionDef = ActionDef {
        name: "FollowBall",
        doc: "Move sideways to where the ball's path crosses the robot's sideways axis.",
        args: &[],
    };

    fn act(s: &Situation, _: &Args, timing: &Timing, _: &mut Memory) -> Order {
        let velocity = s.ball.map_or(DVec2::ZERO, |b| b.velocity);
        moving(
            intercept(s.me.at, s.me.heading, s.ball_or_their_goal(), velocity),
            timing,
        )
    }
}
