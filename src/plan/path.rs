//! The path a decision's instructions trace by the firmware's own dead reckoning, and what else a packet says: a turn alone, a grab.
//!
//! Replanning (`replan.rs`) compares the robot with this path each
//! tick: the firmware counts a turn stopped short against a wall as done,
//! and the move after it goes off at a slant, so a robot far off the path
//! its packet traces has departed from what its decision assumed. The
//! path is read off the instructions as the firmware would run them
//! (STRAIT along the right axis of the heading the turns before it leave,
//! MV as its three parts), not from the action that chose them.

use glam::DVec2;

use super::geometry::{distance_to_segment, right_of, turn_of};
use crate::protocol::Instruction;

/// The most corners a [`Path`] keeps.
const PATH_POINTS: usize = 8;

/// A polyline from where the robot stood: the ends of the moves its
/// instructions make, each from the pose the moves before it leave (the
/// firmware's own dead reckoning). Empty when the instructions move along
/// an arc, or have more moves than it keeps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Path {
    points: [DVec2; PATH_POINTS],
    len: usize,
    /// The heading the instructions leave the robot at, unwrapped (0 in
    /// the empty path of an arc or of too many moves).
    heading: f64,
}

impl Path {
    /// The path of `instructions` from `at` facing `heading`.
    pub fn trace(at: DVec2, heading: f64, instructions: &[Instruction]) -> Path {
        let mut path = Path {
            heading,
            ..Path::default()
        };
        path.points[0] = at;
        path.len = 1;
        let (mut p, mut h) = (at, heading);
        for i in instructions {
            let end = match *i {
                Instruction::Spin(a) | Instruction::HoldSpin(a) => {
                    h += turn_of(a);
                    continue;
                }
                Instruction::Strait(mm) => p + right_of(h) * f64::from(mm),
                Instruction::Mv { from, to } => {
                    let (first, signed, last) = crab_firmware::command::mv_parts(from, to);
                    h += first;
                    let end = p + right_of(h) * signed;
                    h += last;
                    end
                }
                Instruction::Arc { .. } => return Path::default(),
                _ => continue,
            };
            if path.len == PATH_POINTS {
                return Path::default();
            }
            path.points[path.len] = end;
            path.len += 1;
            p = end;
        }
        path.heading = h;
        path
    }

    /// How far `at` is from the path; `None` when the path makes no move.
    pub fn distance(&self, at: DVec2) -> Option<f64> {
        let points = &self.points[..self.len];
        points
            .windows(2)
            .map(|w| distance_to_segment(at, w[0], w[1]))
            .min_by(f64::total_cmp)
    }
}

/// The heading a packet that only turns the robot leaves it at, by the
/// reckoning of its [`Path`]; `None` when it does anything else as well
/// (a move, a kick after the turn), or nothing.
pub fn turned_to(path: &Path, instructions: &[Instruction]) -> Option<f64> {
    let turn = |i: &Instruction| matches!(i, Instruction::Spin(_) | Instruction::HoldSpin(_));
    let only_turns = instructions
        .iter()
        .all(|i| turn(i) || matches!(i, Instruction::SpdSet(_)));
    (only_turns && instructions.iter().any(turn))
        .then(|| crate::world::geometry::wrap_angle(path.heading))
}

/// Whether `instructions` close the grabbers, or do nothing but open them:
/// what a decision's `Assumed::grabbing` (in `replan.rs`) means.
pub fn works_grabbers(instructions: &[Instruction]) -> bool {
    instructions.contains(&Instruction::GrabberClose) || instructions == [Instruction::GrabberOpen]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_follows_the_moves_from_the_poses_the_turns_leave() {
        use crate::protocol::abi::AbiPose;
        // Facing +x, right is -y: a quarter turn left (clockwise -5400
        // arc-minutes) faces +y, whose right is +x.
        let p = Path::trace(
            DVec2::ZERO,
            0.0,
            &[
                Instruction::Strait(100),
                Instruction::Spin(-5400),
                Instruction::SpdSet(100),
                Instruction::Strait(200),
            ],
        );
        assert_eq!(p.distance(DVec2::new(0.0, -100.0)), Some(0.0));
        assert!((p.distance(DVec2::new(200.0, -100.0)).unwrap()).abs() < 1e-9);
        assert!((p.distance(DVec2::new(100.0, 0.0)).unwrap() - 100.0).abs() < 1e-9);
        // An MV goes straight from pose to pose.
        let pose = |x, y| AbiPose { x, y, angle: 0 };
        let mv = Path::trace(
            DVec2::ZERO,
            0.0,
            &[Instruction::Mv {
                from: pose(0, 0),
                to: pose(300, 400),
            }],
        );
        assert!(mv.distance(DVec2::new(150.0, 200.0)).unwrap() < 1e-6);
        // Turns alone, or an arc, trace no path to be off.
        assert_eq!(
            Path::trace(DVec2::ZERO, 0.0, &[Instruction::Spin(600)]).distance(DVec2::X),
            None
        );
        let arc = Instruction::Arc {
            distance: 300,
            radius: 600,
        };
        assert_eq!(
            Path::trace(DVec2::ZERO, 0.0, &[arc]).distance(DVec2::X),
            None
        );
    }

    #[test]
    fn only_a_packet_that_only_turns_aims_at_a_heading() {
        use Instruction::*;
        let turned_to =
            |heading: f64, i: &[Instruction]| turned_to(&Path::trace(DVec2::ZERO, heading, i), i);
        // SPIN 5400 arc-minutes is 90 degrees clockwise.
        let h = turned_to(0.5, &[Spin(5400)]).expect("a turn");
        assert!(
            (h - (0.5 - std::f64::consts::FRAC_PI_2)).abs() < 1e-9,
            "{h}"
        );
        let h = turned_to(0.0, &[SpdSet(255), HoldSpin(-5400), Spin(-5400)]).expect("turns");
        assert!(
            (h.abs() - std::f64::consts::PI).abs() < 1e-9,
            "wrapped: {h}"
        );
        assert_eq!(turned_to(0.0, &[Spin(600), Strait(300)]), None);
        assert_eq!(turned_to(0.0, &[HoldSpin(600), Kick(100)]), None);
        assert_eq!(turned_to(0.0, &[SpdSet(255)]), None);
        assert_eq!(turned_to(0.0, &[]), None);
    }

    #[test]
    fn a_close_or_a_bare_open_works_the_grabbers_and_a_move_does_not() {
        use Instruction::*;
        assert!(works_grabbers(&[GrabberClose]));
        assert!(works_grabbers(&[GrabberOpen]));
        // Opening on the way to the ball: a ball moving near it is news.
        assert!(!works_grabbers(&[GrabberOpen, Strait(300)]));
        assert!(!works_grabbers(&[Spin(600), Strait(300)]));
    }
}
