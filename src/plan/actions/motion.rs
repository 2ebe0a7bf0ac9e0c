//! Motion the newer actions share: a pose-to-pose move in one packet, a slow last stretch onto a catch-point, and a way round the ball.
//!
//! The robot only moves sideways, so reaching a pose is a turn, a sideways
//! move and a turn. [`go_to_pose`] sends that as one MV when the robot runs
//! the extensions and all three parts are worth it, and as plain SPIN and
//! STRAIT otherwise (a turn under the firmware's smallest SPIN is left out:
//! the firmware would raise it to 5 degrees). [`slide_in`] approaches a
//! catch-point so that the ball enters the catch zone straight and slowly:
//! facing the ball already, the last `slow` millimetres sideways at a
//! reduced SPD_SET. [`around_ball`] gives the waypoint that keeps a robot's
//! path clear of the ball, so moving never pushes it.

use glam::DVec2;

use super::{Instruction, Order, Situation, Timing, spin, strait};
use crate::plan::geometry::{right_of, unit};
use crate::plan::replan::distance_to_segment;
use crate::plan::vocabulary::{ArgDef, Kind};
use crate::protocol::abi::AbiPose;
use crate::world::geometry::wrap_angle;

/// The smallest turn worth sending, radians: the firmware raises any SPIN
/// below 5 degrees to 5 degrees.
pub const SMALLEST_TURN: f64 = 0.07;

/// A sideways move shorter than this is left out, mm.
pub const SMALLEST_MOVE: f64 = 10.0;

/// The robot's pose as MV writes it: mm, and clockwise arc-minutes.
pub fn abi_pose(at: DVec2, heading: f64) -> AbiPose {
    let mm = |v: f64| v.round().clamp(-32768.0, 32767.0) as i16;
    AbiPose {
        x: mm(at.x),
        y: mm(at.y),
        angle: (-wrap_angle(heading).to_degrees() * 60.0).round() as i16,
    }
}

/// Turn, move sideways and turn, from the robot's pose to `to` facing
/// `face`, with the 2016 delay model's time for it.
pub fn go_to_pose(s: &Situation, to: DVec2, face: f64, timing: &Timing) -> Order {
    let d = to - s.me.at;
    let distance = d.length();
    // The turn that puts the travel on the right axis, folded into +-90 deg.
    let mut first = 0.0;
    if distance >= SMALLEST_MOVE {
        first = wrap_angle(d.y.atan2(d.x) - (s.me.heading - std::f64::consts::FRAC_PI_2));
        if first.abs() > std::f64::consts::FRAC_PI_2 {
            // The robot strafes left instead.
            first -= std::f64::consts::PI * first.signum();
        }
    }
    let last = wrap_angle(face - (s.me.heading + first));
    let delay = timing.turn_delay(first) + timing.move_delay(distance) + timing.turn_delay(last);
    let worth = |t: f64| t.abs() >= SMALLEST_TURN;
    if s.extensions && worth(first) && worth(last) && distance >= SMALLEST_MOVE {
        return Order {
            instructions: vec![Instruction::Mv {
                from: abi_pose(s.me.at, s.me.heading),
                to: abi_pose(to, face),
            }],
            delay,
        };
    }
    let mut instructions = Vec::new();
    let mut heading = s.me.heading;
    if distance >= SMALLEST_MOVE {
        if worth(first) {
            instructions.push(spin(first));
            heading += first;
        }
        instructions.push(strait(d.dot(right_of(heading))));
    }
    let last = wrap_angle(face - heading);
    if worth(last) {
        instructions.push(spin(last));
    }
    Order {
        instructions,
        delay,
    }
}

/// A turn holding the ball: HOLD_SPIN (the grabber motor keeps closing)
/// when the robot runs the extensions, SPIN otherwise.
pub fn holding_spin(s: &Situation, turn: f64) -> Instruction {
    match spin(turn) {
        Instruction::Spin(a) if s.extensions => Instruction::HoldSpin(a),
        other => other,
    }
}

/// How [`slide_in`] ends on a catch-point: the action args it takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlideIn {
    /// The last part of the slide at `speed`, mm (with the extensions).
    pub slow: f64,
    /// SPD_SET for that part, out of 255.
    pub speed: f64,
    /// How far aside of a point off the robot's sideways line it stops
    /// first, mm: far enough that its turn there clears the ball.
    pub staging: f64,
    /// A point within this of the robot's sideways line (after its turn)
    /// is slid onto straight, mm; further off, by the staging pose.
    pub on_line: f64,
    /// The robot's sideways speed at full power, mm/s: the slow part's
    /// delay is its length at `speed / 255` of this.
    pub full_speed: f64,
}

/// The slide's tolerance of a point off its line (`on_line`).
pub const ON_LINE_ARG: ArgDef = ArgDef::new(
    "on_line",
    Kind::Length,
    "A catch-point this near the robot's sideways line, once it has turned, is slid onto straight; further off, the robot goes first to the staging pose beside it.",
);

/// The robot's speed the slow part's delay is reckoned at (`full_speed`).
pub const FULL_SPEED_ARG: ArgDef = ArgDef::new(
    "full_speed",
    Kind::Speed,
    "The robot's sideways speed at full power: the slow last part's delay is its length at `slow_speed / 255` of this (replanning ends it on arrival).",
);

/// Onto `point` facing `face` (the ball ahead), the last `how.slow` mm
/// sideways at SPD_SET `how.speed` when the robot runs the extensions;
/// grabbers opened first when they are believed closed.
///
/// The robot turns where it stands, so no turn happens next to the ball.
/// When the point then lies on its right axis (a tangent catch-point does)
/// it slides straight onto it; otherwise it goes first to a staging pose
/// `how.staging` mm aside of the point on that line (one MV with the
/// extensions), then slides in.
pub fn slide_in(s: &Situation, point: DVec2, face: f64, how: &SlideIn, timing: &Timing) -> Order {
    let SlideIn {
        slow,
        speed,
        staging,
        on_line,
        full_speed,
    } = *how;
    let right = right_of(face);
    let lateral = (point - s.me.at).dot(right);
    let off_line = (point - s.me.at).dot(unit(face)).abs();
    let turn = wrap_angle(face - s.me.heading);
    let slow_part = |lateral: f64| {
        if s.extensions {
            slow.min(lateral.abs()) * lateral.signum()
        } else {
            0.0
        }
    };
    let (mut order, slow) = if off_line < on_line {
        // The point is on the line: turn here, slide along the right axis.
        let slow = slow_part(lateral);
        let rest = lateral - slow;
        let mut order = Order {
            instructions: Vec::new(),
            delay: timing.move_delay(rest),
        };
        if turn.abs() >= SMALLEST_TURN {
            order.instructions.push(spin(turn));
            order.delay += timing.turn_delay(turn);
        }
        if rest.abs() >= SMALLEST_MOVE {
            order.instructions.push(strait(rest));
        }
        (order, slow)
    } else {
        let side = if lateral >= 0.0 { 1.0 } else { -1.0 };
        let slow = slow_part(staging * side);
        let mut order = go_to_pose(s, point - right * staging * side, face, timing);
        let rest = staging * side - slow;
        if rest.abs() >= SMALLEST_MOVE {
            order.instructions.push(strait(rest));
        }
        (order, slow)
    };
    if slow.abs() >= SMALLEST_MOVE {
        let speed = speed.round().clamp(1.0, 255.0) as u8;
        order.instructions.push(Instruction::SpdSet(speed));
        order.instructions.push(strait(slow));
        // The slow stretch at `speed / 255` of the full speed.
        order.delay += slow.abs() / (full_speed.max(1.0) * f64::from(speed) / 255.0);
    }
    opening_first(s, order, timing)
}

/// `order` with GRABBER_OPEN first when the grabbers are believed closed
/// (a missed grab): the retry starts at once.
pub fn opening_first(s: &Situation, mut order: Order, timing: &Timing) -> Order {
    if !s.grabbers_open {
        order.instructions.insert(0, Instruction::GrabberOpen);
        order.delay += timing.open_time;
    }
    order
}

/// Where to go first on the way from `from` to `to` so the robot's path
/// stays `clearance` mm from `ball`'s centre: beside the ball on `from`'s
/// side, across the line from `from` to `to`, `clearance` and `margin` mm
/// out; `None` when the straight path is clear.
pub fn around_ball(
    from: DVec2,
    to: DVec2,
    ball: DVec2,
    clearance: f64,
    margin: f64,
) -> Option<DVec2> {
    if distance_to_segment(ball, from, to) >= clearance {
        return None;
    }
    let along = (to - from).normalize_or_zero();
    let across = DVec2::new(-along.y, along.x);
    let side = if (from - ball).dot(across) >= 0.0 {
        1.0
    } else {
        -1.0
    };
    Some(ball + across * side * (clearance + margin))
}

#[cfg(test)]
mod tests {
    use super::super::testing::{situation, timing};
    use super::*;

    const HOW: SlideIn = SlideIn {
        slow: 100.0,
        speed: 85.0,
        staging: 220.0,
        on_line: 30.0,
        full_speed: 340.0,
    };

    #[test]
    fn a_pose_far_off_is_one_mv_with_the_extensions_and_three_moves_without() {
        let mut s = situation(DVec2::ZERO, 0.0, None);
        let to = DVec2::new(300.0, -300.0);
        let spec = go_to_pose(&s, to, 1.0, &timing());
        assert_eq!(spec.instructions.len(), 3, "{:?}", spec.instructions);
        assert!(spec.instructions.iter().all(|i| !i.is_extension()));
        s.extensions = true;
        let ext = go_to_pose(&s, to, 1.0, &timing());
        assert!(matches!(ext.instructions[..], [Instruction::Mv { .. }]));
        assert_eq!(ext.delay, spec.delay);
    }

    #[test]
    fn small_turns_are_left_out() {
        // Straight down the right axis, facing as now: one STRAIT.
        let s = situation(DVec2::ZERO, 0.0, None);
        let o = go_to_pose(&s, DVec2::new(0.0, -400.0), 0.0, &timing());
        assert_eq!(o.instructions, [Instruction::Strait(400)]);
    }

    #[test]
    fn the_last_stretch_is_slow_and_grabbers_open_first() {
        let mut s = situation(DVec2::ZERO, 0.0, None);
        s.extensions = true;
        s.grabbers_open = false;
        // Facing +x, the point 300 mm to the right on the same line.
        let o = slide_in(&s, DVec2::new(0.0, -300.0), 0.0, &HOW, &timing());
        assert_eq!(
            o.instructions,
            [
                Instruction::GrabberOpen,
                Instruction::Strait(200),
                Instruction::SpdSet(85),
                Instruction::Strait(100)
            ]
        );
        // Without the extensions: the whole way at one speed.
        s.extensions = false;
        let o = slide_in(&s, DVec2::new(0.0, -300.0), 0.0, &HOW, &timing());
        assert_eq!(
            o.instructions,
            [Instruction::GrabberOpen, Instruction::Strait(300)]
        );
        // Off the line: a staging pose 220 mm aside first, then the slide.
        s.extensions = true;
        s.grabbers_open = true;
        let o = slide_in(&s, DVec2::new(400.0, -300.0), 0.0, &HOW, &timing());
        assert_eq!(
            o.instructions[1..],
            [
                Instruction::Strait(120),
                Instruction::SpdSet(85),
                Instruction::Strait(100)
            ]
        );
    }

    #[test]
    fn on_line_and_full_speed_are_the_slides_tolerance_and_its_slow_delay() {
        let mut s = situation(DVec2::ZERO, 0.0, None);
        s.extensions = true;
        // 40 mm ahead of the sideways line: off it at 30 mm (a staging MV
        // first), on it at 50 mm (the slide alone).
        let point = DVec2::new(40.0, -300.0);
        let off = slide_in(&s, point, 0.0, &HOW, &timing());
        assert!(matches!(off.instructions[0], Instruction::Mv { .. }));
        let wide = SlideIn {
            on_line: 50.0,
            ..HOW
        };
        let on = slide_in(&s, point, 0.0, &wide, &timing());
        assert_eq!(
            on.instructions,
            [
                Instruction::Strait(200),
                Instruction::SpdSet(85),
                Instruction::Strait(100)
            ]
        );
        // The slow 100 mm at 85/255 of full speed: 0.3 s more at 1000 mm/s
        // than at 500 (0.3 s against 0.6 s).
        let fast = slide_in(
            &s,
            point,
            0.0,
            &SlideIn {
                full_speed: 1000.0,
                ..wide
            },
            &timing(),
        );
        let slow = slide_in(
            &s,
            point,
            0.0,
            &SlideIn {
                full_speed: 500.0,
                ..wide
            },
            &timing(),
        );
        assert!(
            (slow.delay - fast.delay - 0.3).abs() < 1e-9,
            "{} {}",
            slow.delay,
            fast.delay
        );
    }

    #[test]
    fn a_path_through_the_ball_goes_round_it_on_the_robots_side() {
        let ball = DVec2::new(0.0, 0.0);
        let from = DVec2::new(-500.0, 50.0);
        let to = DVec2::new(500.0, 0.0);
        let w = around_ball(from, to, ball, 200.0, 100.0).expect("a waypoint");
        assert!(w.y > 250.0, "{w}");
        // The margin is how far past the clearance the waypoint stands.
        let near = around_ball(from, to, ball, 200.0, 0.0).expect("a waypoint");
        assert!((w.distance(ball) - 300.0).abs() < 1e-9, "{w}");
        assert!((near.distance(ball) - 200.0).abs() < 1e-9, "{near}");
        assert!(
            around_ball(
                DVec2::new(-500.0, 400.0),
                DVec2::new(500.0, 400.0),
                ball,
                200.0,
                100.0
            )
            .is_none()
        );
    }
}
