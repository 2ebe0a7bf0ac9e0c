//! `MoveToCatchPoint`: slide the ball into the catch zone straight and slowly, or turn for it first; grabbers opened first if closed.

use super::motion::{SMALLEST_TURN, opening_first, slide_in};
use super::{Action, Args, CATCH_DISTANCE_ARG, Memory, Order, Situation, Timing, spin};
use crate::plan::geometry::choose_catch;
use glam::DVec2;

use crate::plan::geometry::{right_of, unit};
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};
use crate::world::geometry::wrap_angle;

/// Appendix D.3's approach, judged afresh at every decision from where the
/// camera sees the robot face. When the ball is ahead of it within
/// `catch_band` of `catch_distance`, a sideways slide brings the ball into
/// the catch zone straight: it slides, the last `slow_distance` at SPD_SET
/// `slow_speed` (with the extensions), and replanning stops it on arrival.
/// Otherwise it only turns, to face the ball from the tangent catch-point,
/// and decides again once the turn is done (the turn is open-loop: sliding
/// on a heading a few degrees off would drift into the ball). Grabbers
/// believed closed (a missed grab) open in the same packet, so the retry
/// starts at once.
pub struct MoveToCatchPoint;

const CATCH_DISTANCE: usize = 0;
const SLOW_DISTANCE: usize = 1;
const SLOW_SPEED: usize = 2;
const CATCH_BAND: usize = 3;

/// A part slide stops this far to the side of the ball, mm.
const PART_SLIDE: f64 = 250.0;

/// A ball this far ahead clears the robot's front as it slides, mm (half
/// its length, the ball's radius and a margin).
const CLEAR_AHEAD: f64 = 160.0;

/// A robot's centre nearer a wall than this cannot turn freely (its
/// corners are 155 mm out), mm.
const WALL_CLEAR: f64 = 175.0;

/// A sideways slide of `lateral` mm, shortened so the robot stops
/// [`WALL_CLEAR`] from the walls.
fn keep_off_walls(s: &Situation, lateral: f64) -> f64 {
    let right = right_of(s.me.heading);
    let mut mm = lateral;
    // Halve until the end is clear (or the slide is nothing).
    for _ in 0..8 {
        if s.wall_distance(s.me.at + right * mm) >= WALL_CLEAR || mm.abs() < 10.0 {
            break;
        }
        mm *= 0.7;
    }
    if s.wall_distance(s.me.at + right * mm) < WALL_CLEAR
        && s.wall_distance(s.me.at + right * mm) < s.wall_distance(s.me.at)
    {
        0.0
    } else {
        mm
    }
}

/// The slow stretch's length.
pub const SLOW_DISTANCE_ARG: ArgDef = ArgDef::new(
    "slow_distance",
    Kind::Length,
    "The last part of the approach, at `slow_speed` (with the extensions).",
);

/// The slow stretch's speed.
pub const SLOW_SPEED_ARG: ArgDef = ArgDef::new(
    "slow_speed",
    Kind::Count,
    "SPD_SET for the last part of the approach, out of 255.",
);

impl Action for MoveToCatchPoint {
    const DEF: ActionDef = ActionDef {
        name: "MoveToCatchPoint",
        doc: "With the ball ahead within `catch_band` of `catch_distance`, slide sideways until it is straight ahead, the last `slow_distance` at SPD_SET `slow_speed`; otherwise turn to face it from the tangent catch-point and decide again. Opens the grabbers first when they are closed.",
        args: &[
            CATCH_DISTANCE_ARG,
            SLOW_DISTANCE_ARG,
            SLOW_SPEED_ARG,
            ArgDef::new(
                "catch_band",
                Kind::Length,
                "How far the ball's distance ahead may be from `catch_distance` for a slide.",
            ),
        ],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        let ball = s.ball_or_their_goal();
        let d = ball - s.me.at;
        let ahead = d.dot(unit(s.me.heading));
        let lateral = d.dot(right_of(s.me.heading));
        if (ahead - args[CATCH_DISTANCE]).abs() <= args[CATCH_BAND] {
            // Slide until the ball is straight ahead (not into a wall).
            let lateral = keep_off_walls(s, lateral);
            let point = s.me.at + right_of(s.me.heading) * lateral;
            memory.target = Some(point);
            memory.catch_point = None;
            return slide_in(
                s,
                point,
                s.me.heading,
                args[SLOW_DISTANCE],
                args[SLOW_SPEED],
                timing,
            );
        }
        // The tangent catch-point from where the robot is now.
        let Some(plan) = choose_catch(s.me.at, s.me.heading, ball, args[CATCH_DISTANCE]) else {
            // Inside the catch circle: step aside first.
            return opening_first(s, super::moving(-args[CATCH_DISTANCE], timing), timing);
        };
        let face = plan.heading;
        let turn = wrap_angle(face - s.me.heading);
        // A robot against a wall cannot turn: its corners catch. Step off.
        if s.wall_distance(s.me.at) < WALL_CLEAR && turn.abs() > 2.0 * SMALLEST_TURN {
            let right = right_of(s.me.heading);
            let toward_middle =
                if s.field_half.x - s.me.at.x.abs() < s.field_half.y - s.me.at.y.abs() {
                    DVec2::new(-s.me.at.x.signum(), 0.0)
                } else {
                    DVec2::new(0.0, -s.me.at.y.signum())
                };
            let along = right.dot(toward_middle);
            if along.abs() > 0.4 {
                let mm =
                    along.signum() * (WALL_CLEAR - s.wall_distance(s.me.at) + 60.0) / along.abs();
                memory.target = Some(s.me.at + right * mm);
                return opening_first(s, super::moving(mm, timing), timing);
            }
        }
        // Facing about right already, far to the side and clear of the
        // ball: slide part of the way, the rest judged nearer.
        if turn.abs() < 2.0 * SMALLEST_TURN && lateral.abs() > PART_SLIDE && ahead > CLEAR_AHEAD {
            let part = keep_off_walls(s, lateral - lateral.signum() * PART_SLIDE);
            let point = s.me.at + right_of(s.me.heading) * part;
            memory.target = Some(point);
            return opening_first(s, super::moving(part, timing), timing);
        }
        if turn.abs() < SMALLEST_TURN {
            // On the tangent already but not in the band (the firmware
            // cannot turn this little): slide if the ball clears, else
            // step aside and come again.
            let mm = if ahead >= CLEAR_AHEAD {
                keep_off_walls(s, lateral)
            } else {
                -lateral.signum() * args[CATCH_DISTANCE]
            };
            memory.target = Some(s.me.at + right_of(s.me.heading) * mm);
            return opening_first(s, super::moving(mm, timing), timing);
        }
        memory.face = Some(face);
        let order = Order {
            instructions: vec![spin(turn)],
            delay: timing.turn_delay(turn),
        };
        opening_first(s, order, timing)
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::super::testing::{memory, situation, timing};
    use super::*;
    use crate::plan::compile::Args;
    use crate::protocol::Instruction;

    const ARGS: Args = Args([200.0, 100.0, 85.0, 35.0, 0.0, 0.0]);

    #[test]
    fn with_the_ball_in_the_band_it_slides_the_last_part_slowly() {
        // Facing +x, the ball 210 mm ahead and 500 mm to the right (-y).
        let mut s = situation(DVec2::ZERO, 0.0, Some(DVec2::new(210.0, -500.0)));
        s.extensions = true;
        let mut m = memory();
        let o = MoveToCatchPoint::act(&s, &ARGS, &timing(), &mut m);
        assert_eq!(
            o.instructions,
            [
                Instruction::Strait(400),
                Instruction::SpdSet(85),
                Instruction::Strait(100)
            ]
        );
        assert_eq!(m.target, Some(DVec2::new(0.0, -500.0)));
    }

    #[test]
    fn otherwise_it_turns_for_the_catch_point_and_opens_a_closed_grabber() {
        let mut s = situation(DVec2::ZERO, 90.0, Some(DVec2::new(800.0, 400.0)));
        s.grabbers_open = false;
        let mut m = memory();
        let o = MoveToCatchPoint::act(&s, &ARGS, &timing(), &mut m);
        assert!(matches!(
            o.instructions[..],
            [Instruction::GrabberOpen, Instruction::Spin(_)]
        ));
        assert!(m.face.is_some() && m.target.is_none());
    }
}
