//! `TurnToCatchPoint`: turn for the chosen catch-point.

use super::{Action, Args, Memory, Order, Situation, Timing, approach_catch_point};
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};

/// Choose a catch-point and turn so that the robot faces the ball from it.
pub struct TurnToCatchPoint;

const CATCH_DISTANCE: usize = 0;

impl Action for TurnToCatchPoint {
    const DEF: ActionDef = ActionDef {
        name: "TurnToCatchPoint",
        doc: "Choose the catch-point needing the smaller turn and turn to face the ball from it.",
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
