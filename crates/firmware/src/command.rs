//! Low-level commands (the spec's appendix B) and how ABI instructions compile to them.
//!
//! A low-level command is one thing the robot is doing now, with a clear
//! completion criterion. On the wire of the original firmware's buffer it is
//! an opcode byte whose bit 7 marks it uninterruptible, then (for all but
//! NOP) its little-endian arguments: one 2-byte argument, or two for ARC.
//!
//! The extension instructions (MV, HOLD_SPIN, SPD_SET, ARC) compile as the
//! 2016 team's final firmware did (`hlcmd.cpp`, `llcmd.cpp`), with its
//! three extra low-level opcodes HOLD_SPIN `0x0a`, SPD_SET `0x0b` and ARC
//! `0x0c`, and a BRAKE of `sequences.extension_brake` ms (100) after each
//! move. MV needs the geometry: [`compile_mv`] folds the travel direction
//! into +-90 degrees of the robot's right axis, so it always strafes.

use core::fmt;

use super::profile::RobotProfile;
use crab_protocol::{Instruction, abi::AbiPose};

/// Bit 7 of the opcode: the command cannot be replaced once started.
pub const UNINTERRUPTIBLE: u8 = 0x80;

/// The most low-level commands one ABI instruction compiles to.
pub const MAX_PER_INSTRUCTION: usize = 6;

/// What a low-level command does, with its argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Op {
    /// `0x00`: do nothing for the given ms (motors off).
    Wait(u16),
    /// `0x01`: brake for the given ms, holding the wheels in place.
    Brake(u16),
    /// `0x02`: run the grabber motor open for the given ms.
    GrabberOpen(u16),
    /// `0x03`: run the grabber motor closed for the given ms.
    GrabberClose(u16),
    /// `0x04`: run the grabber motor closed hard for the given ms.
    GrabberForce(u16),
    /// `0x05`: the kicker solenoid on for the given ms.
    Kick(u16),
    /// `0x08`: move right by the given mm (negative: left).
    Strait(i16),
    /// `0x09`: spin clockwise by the given arc-minutes (negative: counter-clockwise).
    Spin(i16),
    /// `0x0a` (extension): spin as SPIN does, the grabber motor closing to
    /// hold the ball in place.
    HoldSpin(i16),
    /// `0x0b` (extension): from now on scale every wheel power by
    /// `speed / 255`; finishes at once.
    SpdSet(u16),
    /// `0x0c` (extension): move right by `distance` mm (negative: left)
    /// along an arc of `radius` mm, counter-clockwise positive.
    Arc {
        /// mm along the arc.
        distance: i16,
        /// mm, counter-clockwise positive; `|radius| <= 65` is straight.
        radius: i16,
    },
    /// `0x7f`: nothing; separates uninterruptible sequences.
    Nop,
}

impl Op {
    /// The 7-bit command code.
    pub const fn code(self) -> u8 {
        match self {
            Op::Wait(_) => 0x00,
            Op::Brake(_) => 0x01,
            Op::GrabberOpen(_) => 0x02,
            Op::GrabberClose(_) => 0x03,
            Op::GrabberForce(_) => 0x04,
            Op::Kick(_) => 0x05,
            Op::Strait(_) => 0x08,
            Op::Spin(_) => 0x09,
            Op::HoldSpin(_) => 0x0a,
            Op::SpdSet(_) => 0x0b,
            Op::Arc { .. } => 0x0c,
            Op::Nop => 0x7f,
        }
    }

    /// The name, as appendix B spells it.
    pub const fn name(self) -> &'static str {
        match self {
            Op::Wait(_) => "WAIT",
            Op::Brake(_) => "BRAKE",
            Op::GrabberOpen(_) => "GRABBER_OPEN",
            Op::GrabberClose(_) => "GRABBER_CLOSE",
            Op::GrabberForce(_) => "GRABBER_FORCE",
            Op::Kick(_) => "KICK",
            Op::Strait(_) => "STRAIT",
            Op::Spin(_) => "SPIN",
            Op::HoldSpin(_) => "HOLD_SPIN",
            Op::SpdSet(_) => "SPD_SET",
            Op::Arc { .. } => "ARC",
            Op::Nop => "NOP",
        }
    }

    /// The arguments as plain integers, at most two (`len` of them).
    pub const fn arguments(self) -> ([i32; 2], usize) {
        match self {
            Op::Wait(v)
            | Op::Brake(v)
            | Op::GrabberOpen(v)
            | Op::GrabberClose(v)
            | Op::GrabberForce(v)
            | Op::SpdSet(v)
            | Op::Kick(v) => ([v as i32, 0], 1),
            Op::Strait(v) | Op::Spin(v) | Op::HoldSpin(v) => ([v as i32, 0], 1),
            Op::Arc { distance, radius } => ([distance as i32, radius as i32], 2),
            Op::Nop => ([0, 0], 0),
        }
    }

    /// The first argument as a plain integer, if any.
    pub const fn argument(self) -> Option<i32> {
        match self.arguments() {
            (_, 0) => None,
            ([first, _], _) => Some(first),
        }
    }
}

/// A low-level command: what to do, and whether it may be interrupted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Command {
    /// The operation.
    pub op: Op,
    /// Set for commands that new packets cannot replace once started.
    pub uninterruptible: bool,
}

impl Command {
    /// An interruptible command.
    pub const fn interruptible(op: Op) -> Command {
        Command {
            op,
            uninterruptible: false,
        }
    }

    /// An uninterruptible command.
    pub const fn uninterruptible(op: Op) -> Command {
        Command {
            op,
            uninterruptible: true,
        }
    }

    /// The opcode byte, bit 7 set when uninterruptible.
    pub const fn opcode(self) -> u8 {
        if self.uninterruptible {
            self.op.code() | UNINTERRUPTIBLE
        } else {
            self.op.code()
        }
    }

    /// Bytes the command takes in the robot's command buffer.
    pub const fn size(self) -> usize {
        1 + 2 * self.op.arguments().1
    }

    /// The command as it sits in the robot's buffer: opcode, then arguments.
    pub fn bytes(self) -> heapless::Vec<u8, 5> {
        let mut out = heapless::Vec::new();
        // Capacity 5 holds an opcode and two 2-byte arguments.
        let _ = out.push(self.opcode());
        let (args, n) = self.op.arguments();
        for arg in &args[..n] {
            // Each argument is a u16 or an i16: its low 16 bits are its bytes.
            let _ = out.extend_from_slice(&(*arg as u16).to_le_bytes());
        }
        out
    }
}

impl fmt::Display for Command {
    /// `NAME ARG…`, the arguments in ms, mm or arc-minutes.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.op.name())?;
        let (args, n) = self.op.arguments();
        for arg in &args[..n] {
            write!(f, " {arg}")?;
        }
        Ok(())
    }
}

/// The low-level commands of one ABI instruction.
pub type Compiled = heapless::Vec<Command, MAX_PER_INSTRUCTION>;

/// Compile one ABI instruction as appendix A says, with the profile's durations.
pub fn compile(instruction: Instruction, profile: &RobotProfile) -> Compiled {
    use Command as C;
    let s = &profile.sequences;
    let ext = s.extension_brake;
    let mv;
    let list: &[Command] = match instruction {
        Instruction::Wait(t) => &[C::interruptible(Op::Wait(t))],
        Instruction::Brake(t) => &[C::interruptible(Op::Brake(t))],
        Instruction::Strait(d) => &[
            C::interruptible(Op::Strait(d)),
            C::interruptible(Op::Brake(s.move_brake)),
        ],
        Instruction::Spin(a) => &[
            C::interruptible(Op::Spin(raise_spin(a, s.min_spin))),
            C::interruptible(Op::Brake(s.move_brake)),
        ],
        Instruction::Kick(t) => &[
            C::uninterruptible(Op::GrabberForce(s.kick_force)),
            C::uninterruptible(Op::GrabberOpen(s.kick_open_part)),
            C::uninterruptible(Op::Kick(t)),
            C::uninterruptible(Op::GrabberOpen(s.kick_open_rest)),
            C::interruptible(Op::Nop),
        ],
        Instruction::GrabberOpen => &[
            C::uninterruptible(Op::GrabberOpen(s.grabber_open)),
            C::interruptible(Op::Nop),
        ],
        Instruction::GrabberClose => &[
            C::uninterruptible(Op::GrabberClose(s.close_first)),
            C::uninterruptible(Op::GrabberOpen(s.close_reopen)),
            C::uninterruptible(Op::GrabberForce(s.close_force)),
            C::uninterruptible(Op::GrabberClose(s.close_again)),
            C::interruptible(Op::Nop),
        ],
        Instruction::Mv { from, to } => {
            mv = compile_mv(from, to, s.min_spin, ext);
            &mv
        }
        Instruction::HoldSpin(a) => &[
            C::interruptible(Op::HoldSpin(raise_spin(a, s.min_spin))),
            C::interruptible(Op::Brake(ext)),
        ],
        Instruction::SpdSet(speed) => &[C::interruptible(Op::SpdSet(u16::from(speed)))],
        Instruction::Arc { distance, radius } => &[
            C::interruptible(Op::Arc { distance, radius }),
            C::interruptible(Op::Brake(ext)),
        ],
    };
    // No instruction compiles to more than MAX_PER_INSTRUCTION commands.
    Compiled::from_slice(list).unwrap_or_default()
}

/// MV as the final 2016 firmware compiled it: SPIN to the travel
/// direction, BRAKE, STRAIT the distance, BRAKE, SPIN to `to`'s angle,
/// BRAKE ([`mv_parts`]).
pub fn compile_mv(from: AbiPose, to: AbiPose, min_spin: i16, brake: u16) -> [Command; 6] {
    use core::f64::consts::PI;
    let arcmin = |turn_ccw: f64| libm::round(-turn_ccw * 180.0 / PI * 60.0) as i16;
    let (turn, signed, last) = mv_parts(from, to);
    let strait = libm::round(signed).clamp(-32768.0, 32767.0) as i16;
    [
        Command::interruptible(Op::Spin(raise_spin(arcmin(turn), min_spin))),
        Command::interruptible(Op::Brake(brake)),
        Command::interruptible(Op::Strait(strait)),
        Command::interruptible(Op::Brake(brake)),
        Command::interruptible(Op::Spin(raise_spin(arcmin(last), min_spin))),
        Command::interruptible(Op::Brake(brake)),
    ]
}

/// An MV's three parts, as the firmware runs them: the first turn
/// (counter-clockwise radians), the sideways move (mm, right positive) and
/// the last turn. The travel direction is taken relative to the robot's
/// right axis and folded into +-90 degrees by flipping the distance's
/// sign, so the robot always strafes. A move shorter than 1 mm turns only.
/// The planner follows an order's MVs with the same parts.
pub fn mv_parts(from: AbiPose, to: AbiPose) -> (f64, f64, f64) {
    use crate::geometry::wrap_angle;
    use core::f64::consts::{FRAC_PI_2, PI};
    let rad = |arcmin: i16| -f64::from(arcmin) / 60.0 * PI / 180.0;
    let (dx, dy) = (
        f64::from(to.x) - f64::from(from.x),
        f64::from(to.y) - f64::from(from.y),
    );
    let distance = libm::hypot(dx, dy);
    let heading = rad(from.angle);
    let (mut turn, mut signed) = (0.0, distance);
    if distance >= 1.0 {
        // The right axis is the heading less a quarter turn.
        turn = wrap_angle(libm::atan2(dy, dx) - (heading - FRAC_PI_2));
        if turn.abs() > FRAC_PI_2 {
            turn -= PI * turn.signum();
            signed = -distance;
        }
    }
    let last = wrap_angle(rad(to.angle) - (heading + turn));
    (turn, signed, last)
}

/// A non-zero SPIN smaller than `min` is raised to `min`, keeping its sign.
pub fn raise_spin(arcmin: i16, min: i16) -> i16 {
    if arcmin == 0 || arcmin.unsigned_abs() >= min.unsigned_abs() {
        arcmin
    } else {
        min.abs() * arcmin.signum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mv_parts_fold_the_travel_onto_the_right_axis() {
        // Facing +x, to a point up and to the left: an eighth of a turn
        // left, then a strafe left.
        let pose = |x, y, angle| AbiPose { x, y, angle };
        let (first, signed, last) = mv_parts(pose(0, 0, 0), pose(-100, 100, 0));
        assert!(
            (first - core::f64::consts::FRAC_PI_4).abs() < 1e-9,
            "{first}"
        );
        assert!((signed + 141.42).abs() < 0.01, "{signed}");
        assert!((first + last).abs() < 1e-9);
    }
    use std::string::{String, ToString};
    use std::vec::Vec;

    fn table(instruction: Instruction) -> Vec<(String, bool)> {
        compile(instruction, &RobotProfile::default())
            .iter()
            .map(|c| (c.to_string(), c.uninterruptible))
            .collect()
    }

    fn expect(rows: &[(&str, bool)]) -> Vec<(String, bool)> {
        rows.iter().map(|&(s, u)| (s.to_string(), u)).collect()
    }

    #[test]
    fn one_table_per_abi_instruction() {
        use Instruction::*;
        assert_eq!(table(Wait(250)), expect(&[("WAIT 250", false)]));
        assert_eq!(table(Brake(100)), expect(&[("BRAKE 100", false)]));
        assert_eq!(
            table(Strait(-200)),
            expect(&[("STRAIT -200", false), ("BRAKE 200", false)])
        );
        assert_eq!(
            table(Spin(5400)),
            expect(&[("SPIN 5400", false), ("BRAKE 200", false)])
        );
        assert_eq!(
            table(Kick(100)),
            expect(&[
                ("GRABBER_FORCE 100", true),
                ("GRABBER_OPEN 300", true),
                ("KICK 100", true),
                ("GRABBER_OPEN 600", true),
                ("NOP", false),
            ])
        );
        assert_eq!(
            table(GrabberOpen),
            expect(&[("GRABBER_OPEN 600", true), ("NOP", false)])
        );
        assert_eq!(
            table(GrabberClose),
            expect(&[
                ("GRABBER_CLOSE 400", true),
                ("GRABBER_OPEN 100", true),
                ("GRABBER_FORCE 600", true),
                ("GRABBER_CLOSE 200", true),
                ("NOP", false),
            ])
        );
    }

    #[test]
    fn the_extensions_compile_as_the_final_2016_firmware_did() {
        use Instruction::*;
        assert_eq!(
            table(HoldSpin(-5400)),
            expect(&[("HOLD_SPIN -5400", false), ("BRAKE 100", false)])
        );
        assert_eq!(table(SpdSet(128)), expect(&[("SPD_SET 128", false)]));
        assert_eq!(
            table(Arc {
                distance: 300,
                radius: -500
            }),
            expect(&[("ARC 300 -500", false), ("BRAKE 100", false)])
        );
        let pose = |x, y, angle| AbiPose { x, y, angle };
        // Facing +x (angle 0), the robot's right axis is -y.
        let rows = |from, to| {
            compile_mv(from, to, 300, 100)
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>()
        };
        // Straight down the right axis: no turn, 500 mm right, face 90 deg clockwise.
        assert_eq!(
            rows(pose(0, 0, 0), pose(0, -500, 5400)),
            [
                "SPIN 0",
                "BRAKE 100",
                "STRAIT 500",
                "BRAKE 100",
                "SPIN 5400",
                "BRAKE 100"
            ]
        );
        // Up +y, opposite the right axis: folded to a left strafe, no turn.
        assert_eq!(
            rows(pose(0, 0, 0), pose(0, 500, 0)),
            [
                "SPIN 0",
                "BRAKE 100",
                "STRAIT -500",
                "BRAKE 100",
                "SPIN 0",
                "BRAKE 100"
            ]
        );
        // Diagonal (300, -300) is 45 deg counter-clockwise of the right axis:
        // SPIN -2700 (counter-clockwise), 424 mm right, then back to angle 0.
        assert_eq!(
            rows(pose(0, 0, 0), pose(300, -300, 0)),
            [
                "SPIN -2700",
                "BRAKE 100",
                "STRAIT 424",
                "BRAKE 100",
                "SPIN 2700",
                "BRAKE 100"
            ]
        );
        // A pose to itself turns only; small turns are raised as SPIN's are.
        assert_eq!(
            rows(pose(10, 10, 0), pose(10, 10, 60))[..3],
            ["SPIN 0", "BRAKE 100", "STRAIT 0"]
        );
        assert_eq!(rows(pose(10, 10, 0), pose(10, 10, 60))[4], "SPIN 300");
        let arc = Command::interruptible(Op::Arc {
            distance: 300,
            radius: -500,
        });
        assert_eq!(arc.bytes().as_slice(), &[0x0c, 0x2c, 0x01, 0x0c, 0xfe]);
        assert_eq!(arc.size(), 5);
    }

    #[test]
    fn small_spins_are_raised_to_five_degrees() {
        assert_eq!(raise_spin(100, 300), 300);
        assert_eq!(raise_spin(-1, 300), -300);
        assert_eq!(raise_spin(0, 300), 0);
        assert_eq!(raise_spin(-301, 300), -301);
        assert_eq!(
            table(Instruction::Spin(-60))[0],
            ("SPIN -300".to_string(), false)
        );
    }

    #[test]
    fn buffer_bytes_carry_the_flag() {
        let kick = Command::uninterruptible(Op::Kick(100));
        assert_eq!(kick.bytes().as_slice(), &[0x85, 0x64, 0x00]);
        assert_eq!(Command::interruptible(Op::Nop).bytes().as_slice(), &[0x7f]);
        assert_eq!(
            Command::interruptible(Op::Strait(-200)).bytes().as_slice(),
            &[0x08, 0x38, 0xff]
        );
        assert_eq!(Command::interruptible(Op::Nop).size(), 1);
        assert_eq!(kick.size(), 3);
    }
}
