//! `Reposition`: with the ball held and the shot blocked, move sideways to where the shot opens.

use glam::DVec2;

use super::{Action, Args, Memory, Order, Situation, Timing, strait};
use crate::plan::geometry::right_of;
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};

/// Instead of shooting into a robot: move `reposition_step` sideways (the
/// ball stays between the closed grabbers) to whichever side opens the
/// shot more, towards the middle of the pitch when near a side wall.
pub struct Reposition;

const STEP: usize = 0;
const NEAR_WALL: usize = 1;

impl Action for Reposition {
    const DEF: ActionDef = ActionDef {
        name: "Reposition",
        doc: "Holding the ball, move `reposition_step` sideways to the side from which the shot at their goal is more open (towards the middle near a wall).",
        args: &[
            ArgDef::new(
                "reposition_step",
                Kind::Length,
                "How far one sideways step goes.",
            ),
            ArgDef::new(
                "reposition_wall",
                Kind::Length,
                "Further than this from the pitch's long axis, the step goes towards it unless the shot opens much more the other way.",
            ),
        ],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        let right = right_of(s.me.heading);
        let (step, near_wall) = (args[STEP], args[NEAR_WALL]);
        let score = |at: DVec2| {
            let wall = if at.y.abs() > near_wall {
                -(at.y.abs() - near_wall)
            } else {
                0.0
            };
            s.open_shot_from(at).clearance + wall
        };
        let to_right = score(s.me.at + right * step) >= score(s.me.at - right * step);
        let mm = if to_right { step } else { -step };
        memory.target = Some(s.me.at + right * mm);
        Order {
            instructions: vec![strait(mm)],
            delay: timing.move_delay(mm),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{memory, situation, timing};
    use super::*;
    use crate::plan::compile::Args;
    use crate::plan::situation::RobotFacts;
    use crate::protocol::Instruction;

    #[test]
    fn it_steps_to_the_side_away_from_the_blocker() {
        // Facing their goal (+x): right is -y. A blocker ahead and a little
        // to the right: step left.
        let mut s = situation(DVec2::new(600.0, 0.0), 0.0, None);
        s.opponents.push(RobotFacts {
            at: DVec2::new(850.0, -60.0),
            heading: 0.0,
        });
        let o = Reposition::act(&s, &Args::of(&[250.0, 600.0]), &timing(), &mut memory());
        assert_eq!(o.instructions, [Instruction::Strait(-250)]);
    }
}
