//! `GoToStaticBall`: move sideways onto the catch-point of a still ball.

use super::{Action, Args, Memory, Order, Situation, Timing, approach_catch_point};
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};

/// Move sideways onto the catch-point.
pub struct GoToStaticBall;

const CATCH_DISTANCE: usize = 0;

impl Action for GoToStaticBall {
    const DEF: ActionDef = ActionDef {
        name: "GoToStaticBall",
        doc: "Move sideways onto the catch-point (kept after an overshoot while the ball stays put).",
        args: &[ArgDef::new(
            "catch_distance",
            Kind::Length,
            "How far from the ball the catch-point is.",
        )],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        approach_catch_point(s, args[CATCH_DISTANCE], timing, memory)
    }
}
