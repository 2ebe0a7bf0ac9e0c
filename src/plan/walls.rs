//! Moves that stay on the pitch: a sideways move that would drive a robot into a wall stops short of it, and one longer than the firmware lets a move run goes in parts.
//!
//! Actions aim their moves at points, and some points are off the pitch:
//! `FollowBall` (the spec's D.1) slides to where the ball's path crosses
//! the robot's sideways line, and a ball rolling nearly along that line
//! crosses it metres away (STRAIT 11399 in a recorded match). The robot
//! then drives into the wall until the firmware gives up: a STRAIT or SPIN
//! that has not finished after `move_timeout` (6 s) ends with an error
//! line. On a real pitch that is six seconds of stalled motors, and the
//! operator reads errors during normal play. A STRAIT of more than about
//! 2 m times out the same way on open ground: the robot covers about
//! 340 mm/s at full power.
//!
//! So before a decision's instructions are recorded and sent,
//! [`keep_on_pitch`] follows them from the robot's pose, as
//! [`super::sweep`] does. Each STRAIT is shortened so that the robot's
//! centre stops `wall_clear` inside the side lines, and on the end lines;
//! a move that starts nearer a wall than that may still go away from it,
//! not towards it. A STRAIT longer than `longest_move` becomes equal
//! parts, each within it, in the same packet (the firmware brakes between
//! them, and no decision is needed); when the parts would not fit the
//! robot's payload, the move is cut to `longest_move` instead. MV and ARC
//! are left as they are, and the pose is not followed past an ARC.
//!
//! The end lines stay open because the goal mouths open there, and the
//! goal side of a ball at our goal, where our robots clear it from, is on
//! the line. With them closed too, 100 matches against `basic.ron`
//! conceded 60 goals instead of 40 (docs/play-history.md). Beside a mouth the end
//! wall stops a robot 100 mm short of the line, and its wheels slip out
//! the rest of the move.
//!
//! Both are off at 0 (`common.ron`, the 2016 planner, which sends what
//! its actions say); `game.ron` turns them on.

use bevy_ecs::prelude::*;
use glam::DVec2;

use super::actions::{amend, fits_packet, turn_of};
use super::decision::{Decided, DecisionClock};
use super::geometry::{keep_inside, right_of};
use super::reload::ActivePlan;
use super::situation::Situation;
use crate::protocol::Instruction;
use crab_firmware::command::mv_parts;

/// How far a move is to stay clear of the walls, and how long one may be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// The pitch's half length and half width, mm (zero: not known).
    pub half: DVec2,
    /// The robot's centre stays this far inside the lines, mm (0: off).
    pub wall_clear: f64,
    /// A STRAIT longer than this goes in parts, mm (0: off).
    pub longest_move: f64,
}

/// `instructions` from a robot at `at` facing `heading`, each STRAIT kept
/// on the pitch and split when too long; `None` when none needs it.
pub fn keep_on_pitch(
    at: DVec2,
    heading: f64,
    limits: Limits,
    instructions: &[Instruction],
) -> Option<Vec<Instruction>> {
    let out = follow(at, heading, limits, instructions, true)?;
    if fits_packet(&out) {
        return Some(out);
    }
    // No room for the parts: each long move cut to its first part.
    follow(at, heading, limits, instructions, false)
}

/// [`keep_on_pitch`], long moves split or, without `split`, cut to
/// `longest_move`.
fn follow(
    at: DVec2,
    heading: f64,
    limits: Limits,
    instructions: &[Instruction],
    split: bool,
) -> Option<Vec<Instruction>> {
    let (mut at, mut heading) = (at, heading);
    let mut changed = false;
    let mut out = Vec::with_capacity(instructions.len() + 1);
    for (k, &i) in instructions.iter().enumerate() {
        match i {
            Instruction::Spin(a) | Instruction::HoldSpin(a) => {
                heading += turn_of(a);
                out.push(i);
            }
            Instruction::Strait(d) => {
                let right = right_of(heading);
                let mut mm = on_pitch(at, right, f64::from(d), limits);
                let longest = limits.longest_move;
                if !split && longest > 0.0 {
                    mm = mm.clamp(-longest, longest);
                }
                at += right * mm;
                let parts = parts(mm, if split { longest } else { 0.0 });
                changed |= parts[..] != [i];
                out.extend(parts);
            }
            Instruction::Mv { from, to } => {
                let (first, signed, last) = mv_parts(from, to);
                at += right_of(heading + first) * signed;
                heading += first + last;
                out.push(i);
            }
            Instruction::Arc { .. } => {
                // Not followed further: the rest goes as it was.
                out.extend_from_slice(&instructions[k..]);
                break;
            }
            _ => out.push(i),
        }
    }
    changed.then_some(out)
}

/// A sideways move of `mm` along `right` from `at`, shortened so the
/// robot's centre stays `wall_clear` inside the lines: to the farthest
/// clear point on the way, or, from a start nearer a wall than that, to
/// nothing when it would end nearer still.
fn on_pitch(at: DVec2, right: DVec2, mm: f64, limits: Limits) -> f64 {
    if limits.wall_clear <= 0.0 || limits.half == DVec2::ZERO || mm == 0.0 {
        return mm;
    }
    keep_inside(at, right, mm, limits.half, limits.wall_clear)
}

/// `mm` as STRAITs each at most `longest` long (equal parts; one when
/// `longest` is 0).
fn parts(mm: f64, longest: f64) -> Vec<Instruction> {
    let parts = if longest > 0.0 {
        (mm.abs() / longest).ceil().max(1.0)
    } else {
        1.0
    };
    let part = (mm / parts).round() as i16;
    // Rounding each part: the last takes what is left.
    let mut out = vec![Instruction::Strait(part); parts as usize];
    let rest = mm.round() as i16 - part * (parts as i16 - 1);
    if let Some(last) = out.last_mut() {
        *last = Instruction::Strait(rest);
    }
    out
}

/// Act, after the turn check: each order's sideways moves kept on the
/// pitch ([`keep_on_pitch`]), its delay grown to cover any parts.
pub fn keep_orders_on_pitch(
    plan: Res<ActivePlan>,
    mut robots: Query<(&DecisionClock, &Situation, &mut Decided)>,
) {
    let beliefs = &plan.plan.beliefs;
    if beliefs.wall_clear <= 0.0 && beliefs.longest_move <= 0.0 {
        return;
    }
    let timing = &plan.plan.timing;
    for (clock, s, mut decided) in &mut robots {
        if !clock.due {
            continue;
        }
        let Some(order) = decided.order.as_mut() else {
            continue;
        };
        // Along the pitch the robot's centre may reach the end lines: the
        // goal mouths open there, and the goal side of a ball at our goal
        // is on the line.
        let half = if s.field_half == DVec2::ZERO {
            DVec2::ZERO
        } else {
            s.field_half + DVec2::new(beliefs.wall_clear, 0.0)
        };
        let limits = Limits {
            half,
            wall_clear: beliefs.wall_clear,
            longest_move: beliefs.longest_move,
        };
        let Some(kept) = keep_on_pitch(s.me.at, s.me.heading, limits, &order.instructions) else {
            continue;
        };
        amend(order, kept, timing);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::actions::spin;
    use std::f64::consts::FRAC_PI_2;

    const LIMITS: Limits = Limits {
        half: DVec2::new(1455.0, 1065.0),
        wall_clear: 110.0,
        longest_move: 1800.0,
    };

    fn strait_total(out: &[Instruction]) -> i32 {
        out.iter()
            .map(|i| match *i {
                Instruction::Strait(d) => i32::from(d),
                _ => 0,
            })
            .sum()
    }

    #[test]
    fn a_slide_towards_a_wall_stops_short_of_it() {
        // Facing +x, right is -y: 11 m to the right ends 110 mm inside the
        // side line, 955 mm from the centre.
        let out = keep_on_pitch(DVec2::ZERO, 0.0, LIMITS, &[Instruction::Strait(11399)]).unwrap();
        assert_eq!(out, [Instruction::Strait(955)]);
    }

    #[test]
    fn a_slide_on_the_pitch_is_left_alone() {
        let order = [Instruction::Strait(-400), Instruction::SpdSet(100)];
        assert_eq!(keep_on_pitch(DVec2::ZERO, 0.0, LIMITS, &order), None);
    }

    #[test]
    fn a_long_slide_goes_in_parts_each_within_the_longest_move() {
        // Facing -y, right is -x: 2.6 m along the pitch.
        let out = keep_on_pitch(
            DVec2::new(1300.0, 0.0),
            -FRAC_PI_2,
            LIMITS,
            &[Instruction::Strait(2600)],
        )
        .unwrap();
        assert_eq!(out, [Instruction::Strait(1300), Instruction::Strait(1300)]);
        let odd = parts(2601.0, 1800.0);
        assert_eq!(strait_total(&odd), 2601);
        assert!(odd.len() == 2);
    }

    #[test]
    fn the_pose_is_followed_through_a_turn() {
        // A quarter turn clockwise (facing -y, right is -x), then a slide
        // to the right: towards our end line, 1345 mm away.
        let order = [spin(-FRAC_PI_2), Instruction::Strait(3000)];
        let out = keep_on_pitch(DVec2::ZERO, 0.0, LIMITS, &order).unwrap();
        assert_eq!(out[0], order[0]);
        assert_eq!(strait_total(&out), 1345);
    }

    #[test]
    fn from_beside_a_wall_a_move_goes_away_from_it_but_not_into_it() {
        // 50 mm from the side line (y = -1015), right is -y: into the wall.
        let at = DVec2::new(0.0, -1015.0);
        let into = keep_on_pitch(at, 0.0, LIMITS, &[Instruction::Strait(200)]).unwrap();
        assert_eq!(into, [Instruction::Strait(0)]);
        assert_eq!(
            keep_on_pitch(at, 0.0, LIMITS, &[Instruction::Strait(-200)]),
            None
        );
    }

    #[test]
    fn off_at_zero_and_unknown_pitch() {
        let off = Limits {
            wall_clear: 0.0,
            longest_move: 0.0,
            ..LIMITS
        };
        assert_eq!(
            keep_on_pitch(DVec2::ZERO, 0.0, off, &[Instruction::Strait(11399)]),
            None
        );
        let unknown = Limits {
            half: DVec2::ZERO,
            longest_move: 0.0,
            ..LIMITS
        };
        assert_eq!(
            keep_on_pitch(DVec2::ZERO, 0.0, unknown, &[Instruction::Strait(11399)]),
            None
        );
    }

    #[test]
    fn a_packet_too_full_for_the_parts_keeps_only_the_first() {
        // 19 SPD_SETs (38 bytes) and a STRAIT (3) fill 41 of the 42.
        let mut order = vec![Instruction::SpdSet(255); 19];
        order.push(Instruction::Strait(2600));
        let out = keep_on_pitch(DVec2::new(1300.0, 0.0), -FRAC_PI_2, LIMITS, &order).unwrap();
        // Checked by the encoder itself, not the helper under test.
        let payload = crate::protocol::abi::encode(&out).len();
        assert!(
            payload <= crate::protocol::packet::MAX_ROBOT_PAYLOAD,
            "{payload}"
        );
        assert_eq!(out.last(), Some(&Instruction::Strait(1800)));
    }
}
