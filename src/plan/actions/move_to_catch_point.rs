//! `MoveToCatchPoint`: slide the ball into the catch zone straight and slowly, or turn for it first; grabbers opened first if closed.

use super::motion::{
    FULL_SPEED_ARG, ON_LINE_ARG, SMALLEST_MOVE, SMALLEST_TURN, SlideIn, opening_first, slide_in,
};
use super::{Action, Args, CATCH_DISTANCE_ARG, Instruction, Memory, Order, Situation, Timing};
use crate::plan::geometry::{best_catch, catch_points, keep_inside, step_away};

use crate::plan::geometry::{right_of, unit};
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};
use crate::world::geometry::wrap_angle;

/// Appendix D.3's approach, judged afresh at every decision from where the
/// camera sees the robot face. When the ball is ahead of it within
/// `catch_band` of `catch_distance`, a sideways slide brings the ball into
/// the catch zone straight: it slides, the last `slow_distance` at SPD_SET
/// `slow_speed` (with the extensions), and replanning stops it on arrival.
/// Otherwise it turns to face the ball from the tangent catch-point and
/// slides there in the same packet; the turn is open-loop, so replanning
/// watches the slide and the next decision puts a heading a few degrees
/// off right on the way (the 500 mm interrupt makes one). Grabbers
/// believed closed (a missed grab) open in the same packet, so the retry
/// starts at once.
pub struct MoveToCatchPoint;

const CATCH_DISTANCE: usize = 0;
const SLOW_DISTANCE: usize = 1;
const SLOW_SPEED: usize = 2;
const CATCH_BAND: usize = 3;
const PART_SLIDE: usize = 4;
const CLEAR_AHEAD: usize = 5;
const TURN_ROOM: usize = 6;
const TURN_CLEAR: usize = 7;
const STAGING: usize = 8;
const LEAST_STEP: usize = 9;
const WALL_STEP: usize = 10;
const ON_LINE: usize = 11;
const FULL_SPEED: usize = 12;

/// How far from a wall a robot's centre must be to turn (`turn_room`).
pub const TURN_ROOM_ARG: ArgDef = ArgDef::new(
    "turn_room",
    Kind::Length,
    "How far from the walls a robot's centre must be to turn (its corners are 155 mm out); nearer, it steps off the wall first, and its slides and catch-points stop this far from the walls.",
);

/// How far from the ball a turn with open grabbers must be (`turn_clear`).
pub const TURN_CLEAR_ARG: ArgDef = ArgDef::new(
    "turn_clear",
    Kind::Length,
    "How far from the ball's centre the robot must be to turn with its grabbers open (the open arms' tips are about 270 mm out); nearer, it steps sideways away from the ball first.",
);

/// How far aside of a catch-point off the robot's line it stops first.
pub const STAGING_ARG: ArgDef = ArgDef::new(
    "staging",
    Kind::Length,
    "How far aside of a catch-point that is not on the robot's sideways line it goes first (one MV with the extensions), so that its turn there clears the ball; it slides in from there.",
);

/// The shortest step away from the ball before a turn (`least_step`).
pub const LEAST_STEP_ARG: ArgDef = ArgDef::new(
    "least_step",
    Kind::Length,
    "The shortest sideways step the robot takes away from the ball before a turn within `turn_clear` of it (a shorter one is not worth a packet).",
);

/// A sideways slide of `lateral` mm, shortened so the robot stops `room`
/// mm from the walls: at the farthest clear point on the way when it
/// starts clear, else not at all if it would end nearer a wall.
fn keep_off_walls(s: &Situation, lateral: f64, room: f64) -> f64 {
    let right = right_of(s.me.heading);
    if s.field_half == glam::DVec2::ZERO {
        return lateral;
    }
    keep_inside(s.me.at, right, lateral, s.field_half, room)
}

/// A sideways step that takes the robot `room` and a further `margin` mm
/// from the wall it is nearest, if its sideways axis points off that wall
/// enough for one.
fn step_off_wall(s: &Situation, room: f64, margin: f64) -> Option<f64> {
    let along = right_of(s.me.heading).dot(s.off_wall(s.me.at));
    (along.abs() > 0.3).then(|| {
        along.signum() * ((room - s.wall_distance(s.me.at)).max(0.0) + margin) / along.abs()
    })
}

/// A sideways move of `mm`, watched by replanning as the target;
/// grabbers opened first when closed.
pub fn sideways(s: &Situation, mm: f64, timing: &Timing, memory: &mut Memory) -> Order {
    memory.target = Some(s.me.at + right_of(s.me.heading) * mm);
    opening_first(s, super::moving(mm, timing), timing)
}

/// How far a turn must be from the ball (`turn_clear`) and from the walls
/// (`turn_room`), mm: the args of [`TURN_CLEAR_ARG`] and [`TURN_ROOM_ARG`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnRoom {
    /// From the ball's centre, with the grabbers open.
    pub ball: f64,
    /// From the walls, the robot's centre.
    pub wall: f64,
    /// The shortest step away from the ball (`least_step`).
    pub least: f64,
}

/// The sideways step, mm to the right, away from a ball `ahead` mm in
/// front and `lateral` mm to the right (never towards it, which pushes it
/// along) until it is `room.ball` away, so the next turn clears it;
/// shortened to keep `room.wall` off the walls.
pub fn clear_step(s: &Situation, ahead: f64, lateral: f64, room: TurnRoom) -> f64 {
    keep_off_walls(
        s,
        step_away(ahead, lateral, room.ball, room.least),
        room.wall,
    )
}

/// The rule before a turn: within `room.ball` of the ball (the open arms'
/// sweep), the robot steps sideways away from it first ([`clear_step`]),
/// mm; `None` when it is clear to turn.
pub fn step_before_turn(s: &Situation, room: TurnRoom) -> Option<f64> {
    let d = s.ball_or_their_goal() - s.me.at;
    let h = s.me.heading;
    (d.length() < room.ball).then(|| clear_step(s, d.dot(unit(h)), d.dot(right_of(h)), room))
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
        doc: "With the ball ahead within `catch_band` of `catch_distance`, slide sideways until it is straight ahead, the last `slow_distance` at SPD_SET `slow_speed`; otherwise turn to face it from the tangent catch-point and slide there in the same packet. Opens the grabbers first when they are closed.",
        args: &[
            CATCH_DISTANCE_ARG,
            SLOW_DISTANCE_ARG,
            SLOW_SPEED_ARG,
            ArgDef::new(
                "catch_band",
                Kind::Length,
                "How far the ball's distance ahead may be from `catch_distance` for a slide.",
            ),
            ArgDef::new(
                "part_slide",
                Kind::Length,
                "Facing about right already, with the ball clear ahead and further than this to the side, the robot slides only part of the way, to stop this far to the side of the ball; the rest is judged nearer.",
            ),
            ArgDef::new(
                "clear_ahead",
                Kind::Length,
                "A ball at least this far ahead clears the robot's front as it slides past (half its length, the ball's radius and a margin).",
            ),
            TURN_ROOM_ARG,
            TURN_CLEAR_ARG,
            STAGING_ARG,
            LEAST_STEP_ARG,
            ArgDef::new(
                "wall_step",
                Kind::Length,
                "A step off a wall, before a turn or when the walls cut a slide to nothing, takes the robot this much further than `turn_room` from it. A robot within `turn_room` and this of a wall whose slide the walls cut to nothing steps off it.",
            ),
            ON_LINE_ARG,
            FULL_SPEED_ARG,
        ],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        let order = approach(s, args, timing, memory);
        // A slide the walls cut to nothing would be sent again and again:
        // off the wall instead.
        let moves = order.instructions.iter().any(|i| match i {
            Instruction::Strait(mm) => mm.unsigned_abs() >= SMALLEST_MOVE as u16,
            Instruction::SpdSet(_) | Instruction::GrabberOpen => false,
            _ => true,
        });
        if !moves
            && s.wall_distance(s.me.at) < args[TURN_ROOM] + args[WALL_STEP]
            && let Some(mm) = step_off_wall(s, args[TURN_ROOM], args[WALL_STEP])
        {
            return sideways(s, mm, timing, memory);
        }
        order
    }
}

/// [`MoveToCatchPoint`]'s order, before the walls are checked.
fn approach(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
    let ball = s.ball_or_their_goal();
    let d = ball - s.me.at;
    let ahead = d.dot(unit(s.me.heading));
    let lateral = d.dot(right_of(s.me.heading));
    let in_band = (ahead - args[CATCH_DISTANCE]).abs() <= args[CATCH_BAND];
    let wall = args[TURN_ROOM];
    let room = TurnRoom {
        ball: args[TURN_CLEAR],
        wall,
        least: args[LEAST_STEP],
    };
    let how = SlideIn {
        slow: args[SLOW_DISTANCE],
        speed: args[SLOW_SPEED],
        staging: args[STAGING],
        on_line: args[ON_LINE],
        full_speed: args[FULL_SPEED],
    };
    let off_wall = || step_off_wall(s, wall, args[WALL_STEP]);
    let slide = keep_off_walls(s, lateral, wall);
    if in_band && slide.abs() < SMALLEST_MOVE && lateral.abs() >= SMALLEST_MOVE {
        // The slide runs into a wall: off it first, then judge again.
        if let Some(mm) = off_wall() {
            return sideways(s, mm, timing, memory);
        }
    }
    if in_band {
        // Slide until the ball is straight ahead (not into a wall).
        let lateral = slide;
        let point = s.me.at + right_of(s.me.heading) * lateral;
        memory.target = Some(point);
        memory.catch_point = None;
        return slide_in(s, point, s.me.heading, &how, timing);
    }
    // The tangent catch-point from where the robot is now, kept off the walls.
    let Some(points) = catch_points(s.me.at, ball, args[CATCH_DISTANCE]) else {
        // Inside the catch circle: step aside, away from the ball.
        return sideways(s, clear_step(s, ahead, lateral, room), timing, memory);
    };
    let Some(plan) = best_catch(points, s.me.at, s.me.heading, ball, |p| {
        s.wall_distance(p) >= wall
    }) else {
        // Both lie too near a wall (the ball is at one): catch it from the
        // pitch's side, facing the wall.
        let point = ball + s.off_wall(ball) * args[CATCH_DISTANCE];
        let face = (ball - point).y.atan2((ball - point).x);
        memory.target = Some(point);
        memory.catch_point = None;
        return slide_in(s, point, face, &how, timing);
    };
    let face = plan.heading;
    let turn = wrap_angle(face - s.me.heading);
    // A robot against a wall cannot turn: its corners catch. Step off.
    if s.wall_distance(s.me.at) < wall
        && turn.abs() > 2.0 * SMALLEST_TURN
        && let Some(mm) = off_wall()
    {
        return sideways(s, mm, timing, memory);
    }
    // Facing about right already, far to the side and clear of the
    // ball: slide part of the way, the rest judged nearer.
    if turn.abs() < 2.0 * SMALLEST_TURN
        && lateral.abs() > args[PART_SLIDE]
        && ahead > args[CLEAR_AHEAD]
    {
        let part = keep_off_walls(s, lateral - lateral.signum() * args[PART_SLIDE], wall);
        return sideways(s, part, timing, memory);
    }
    if turn.abs() < SMALLEST_TURN {
        // On the tangent already but not in the band (the firmware
        // cannot turn this little): slide if the ball clears, else
        // step aside and come again.
        let mm = if ahead >= args[CLEAR_AHEAD] {
            keep_off_walls(s, lateral, wall)
        } else {
            -lateral.signum() * args[CATCH_DISTANCE]
        };
        return sideways(s, mm, timing, memory);
    }
    // A turn this near the ball would swing the open arms into it.
    if let Some(mm) = step_before_turn(s, room) {
        return sideways(s, mm, timing, memory);
    }
    // Turn to face the ball from the tangent catch-point and slide there
    // in the same packet: replanning watches the slide, and a turn a few
    // degrees off is put right by the next decision on the way.
    memory.target = Some(plan.point);
    memory.catch_point = None;
    slide_in(s, plan.point, face, &how, timing)
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::super::testing::{memory, situation, timing};
    use super::*;
    use crate::plan::compile::Args;
    use crate::protocol::Instruction;

    const ARGS: Args = Args::of(&[
        200.0, 100.0, 85.0, 35.0, 250.0, 160.0, 175.0, 310.0, 220.0, 40.0, 60.0, 30.0, 340.0,
    ]);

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
    fn inside_the_catch_circle_it_steps_away_from_the_ball_before_turning() {
        // Facing +x, the ball 150 mm to the left (+y): a step right (+).
        let s = situation(DVec2::ZERO, 0.0, Some(DVec2::new(0.0, 150.0)));
        let mut m = memory();
        let o = MoveToCatchPoint::act(&s, &ARGS, &timing(), &mut m);
        match o.instructions[..] {
            [Instruction::Strait(mm)] => assert!(mm > 0, "{mm}"),
            ref other => panic!("{other:?}"),
        }
        let t = m.target.expect("target");
        assert!(
            t.distance(DVec2::new(0.0, 150.0)) >= ARGS[TURN_CLEAR] - 1.0,
            "{t}"
        );
        // 260 mm off and needing a turn: still too near to turn.
        let s = situation(DVec2::ZERO, 0.0, Some(DVec2::new(-100.0, 240.0)));
        let o = MoveToCatchPoint::act(&s, &ARGS, &timing(), &mut memory());
        assert!(
            matches!(o.instructions[..], [Instruction::Strait(mm)] if mm > 0),
            "{:?}",
            o.instructions
        );
    }

    #[test]
    fn the_step_away_and_the_step_off_a_wall_are_least_step_and_wall_step() {
        let with = |k: usize, v: f64| {
            let mut a = ARGS;
            a.0[k] = v;
            a
        };
        let step = |s: &Situation, args: &Args| {
            MoveToCatchPoint::act(s, args, &timing(), &mut memory()).instructions
        };
        // The ball 300 mm to the left and a turn to make: 10 mm more takes
        // the robot out of the 310 mm sweep, but a step is 40 mm at least.
        let s = situation(DVec2::ZERO, 0.0, Some(DVec2::new(0.0, 300.0)));
        assert_eq!(step(&s, &ARGS), [Instruction::Strait(40)]);
        assert_eq!(step(&s, &with(LEAST_STEP, 80.0)), [Instruction::Strait(80)]);
        // 100 mm from the top wall, facing along it, the ball below: off
        // the wall to 175 mm and 60 mm more before the turn (135 mm).
        let mut s = situation(DVec2::new(0.0, 965.0), 0.0, Some(DVec2::new(0.0, 300.0)));
        s.field_half = DVec2::new(1455.0, 1065.0);
        assert_eq!(step(&s, &ARGS), [Instruction::Strait(135)]);
        assert_eq!(
            step(&s, &with(WALL_STEP, 120.0)),
            [Instruction::Strait(195)]
        );
    }

    #[test]
    fn a_ball_at_a_wall_is_caught_from_the_pitchs_side() {
        // The ball 100 mm from the top wall, the robot below it: both
        // tangent catch-points lie within 175 mm of the wall.
        let mut s = situation(DVec2::new(0.0, 300.0), 0.0, Some(DVec2::new(0.0, 965.0)));
        s.field_half = DVec2::new(1455.0, 1065.0);
        let mut m = memory();
        MoveToCatchPoint::act(&s, &ARGS, &timing(), &mut m);
        let t = m.target.expect("target");
        assert!(
            (t - DVec2::new(0.0, 765.0)).length() < 1e-6,
            "straight out from the wall: {t}"
        );
    }

    #[test]
    fn otherwise_it_turns_and_slides_to_the_catch_point_in_one_packet() {
        let ball = DVec2::new(800.0, 400.0);
        let mut s = situation(DVec2::ZERO, 90.0, Some(ball));
        s.grabbers_open = false;
        let mut m = memory();
        let o = MoveToCatchPoint::act(&s, &ARGS, &timing(), &mut m);
        assert!(
            matches!(
                o.instructions[..],
                [
                    Instruction::GrabberOpen,
                    Instruction::Spin(_),
                    Instruction::Strait(_)
                ]
            ),
            "{:?}",
            o.instructions
        );
        // The target is the tangent catch-point: 200 mm from the ball, the
        // slide from the robot square to the line on to the ball.
        let t = m.target.expect("target");
        assert!((t.distance(ball) - 200.0).abs() < 1e-6, "{t}");
        assert!(t.normalize().dot((ball - t).normalize()).abs() < 1e-6);
    }
}
