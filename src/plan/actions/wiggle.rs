//! `Wiggle`: oscillate around the defending point.

use super::{Action, Args, Memory, Order, Situation, Timing, moving};
use crate::plan::geometry::wiggle;
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};

/// Swing sideways past the defending point, alternating sides.
pub struct Wiggle;

const WIGGLE_AMPLITUDE: usize = 0;

impl Action for Wiggle {
    const DEF: ActionDef = ActionDef {
        name: "Wiggle",
        doc: "Move sideways to one side of the defending point, the other side next time.",
        args: &[ArgDef::new(
            "wiggle_amplitude",
            Kind::Length,
            "How far past the defending point each swing goes.",
        )],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        let mm = wiggle(
            s.me.at,
            s.me.heading,
            s.defend_point,
            args[WIGGLE_AMPLITUDE],
            memory.wiggle_right,
        );
        memory.wiggle_right = !memory.wiggle_right;
        moving(mm, timing)
    }
}
