//! Low-level commands (the spec's appendix B) and how ABI instructions compile to them.
//!
//! A low-level command is one thing the robot is doing now, with a clear
//! completion criterion. On the wire of the original firmware's buffer it is
//! an opcode byte whose bit 7 marks it uninterruptible, then (for all but
//! NOP) a little-endian 2-byte argument.

use core::fmt;

use super::profile::RobotProfile;
use crab_protocol::Instruction;

/// Bit 7 of the opcode: the command cannot be replaced once started.
pub const UNINTERRUPTIBLE: u8 = 0x80;

/// The most low-level commands one ABI instruction compiles to.
pub const MAX_PER_INSTRUCTION: usize = 5;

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
            Op::Nop => "NOP",
        }
    }

    /// The argument as a plain integer, if any.
    pub const fn argument(self) -> Option<i32> {
        match self {
            Op::Wait(v)
            | Op::Brake(v)
            | Op::GrabberOpen(v)
            | Op::GrabberClose(v)
            | Op::GrabberForce(v)
            | Op::Kick(v) => Some(v as i32),
            Op::Strait(v) | Op::Spin(v) => Some(v as i32),
            Op::Nop => None,
        }
    }

    /// The argument's two bytes, little-endian, if the command has one.
    pub const fn argument_bytes(self) -> Option<[u8; 2]> {
        match self.argument() {
            // The argument is a u16 or an i16: its low 16 bits are its bytes.
            Some(arg) => Some((arg as u16).to_le_bytes()),
            None => None,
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
        match self.op {
            Op::Nop => 1,
            _ => 3,
        }
    }

    /// The command as it sits in the robot's buffer: opcode, then argument.
    pub fn bytes(self) -> heapless::Vec<u8, 3> {
        let mut out = heapless::Vec::new();
        // Capacity 3 holds an opcode and a 2-byte argument.
        let _ = out.push(self.opcode());
        if let Some(arg) = self.op.argument_bytes() {
            let _ = out.extend_from_slice(&arg);
        }
        out
    }
}

impl fmt::Display for Command {
    /// `NAME ARG`, the argument in ms, mm or arc-minutes.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.op.argument() {
            Some(arg) => write!(f, "{} {arg}", self.op.name()),
            None => f.write_str(self.op.name()),
        }
    }
}

/// The low-level commands of one ABI instruction.
pub type Compiled = heapless::Vec<Command, MAX_PER_INSTRUCTION>;

/// Compile one ABI instruction as appendix A says, with the profile's durations.
pub fn compile(instruction: Instruction, profile: &RobotProfile) -> Compiled {
    use Command as C;
    let s = &profile.sequences;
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
    };
    // No instruction compiles to more than MAX_PER_INSTRUCTION commands.
    Compiled::from_slice(list).unwrap_or_default()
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
