//! The instruction ABI (PC to robot): opcodes and little-endian arguments.
//!
//! A packet to a robot carries one or more instructions back to back. Each
//! starts with an opcode byte, followed by its arguments as little-endian C
//! types (the spec's appendix A). Decoding is strict: an unknown opcode or a
//! truncated argument rejects the whole packet, naming the byte and offset.
//!
//! Four instructions go past the spec's seven, as the 2016 team's final
//! firmware did: MV `0x05`, HOLD_SPIN `0x08`, SPD_SET `0x09` and ARC
//! `0x0a`. They are an opt-in extension ([`Instruction::is_extension`]): a
//! robot whose profile does not enable them rejects them as unknown
//! opcodes, as a robot running the spec's firmware would, and the PC
//! refuses to send them to it.

use core::fmt;

use crate::ProtocolError;

/// One instruction of the ABI, with its argument in ABI units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Instruction {
    /// `0x00`: wait for the given milliseconds.
    Wait(u16),
    /// `0x01`: brake all motors for the given milliseconds.
    Brake(u16),
    /// `0x02`: move right by the given millimetres (negative: left), then brake.
    Strait(i16),
    /// `0x03`: rotate clockwise by the given arc-minutes (negative:
    /// counter-clockwise, 60 per degree), then brake.
    Spin(i16),
    /// `0x04`: the kick sequence, with the solenoid on for the given milliseconds.
    Kick(u16),
    /// `0x06`: open the grabbers.
    GrabberOpen,
    /// `0x07`: the multi-stage grabber close.
    GrabberClose,
    /// `0x05` (extension): move from pose `from` to pose `to` in one packet:
    /// turn so the travel is sideways, move, turn to `to`'s angle.
    Mv {
        /// Where the robot is and faces.
        from: AbiPose,
        /// Where it should end and face.
        to: AbiPose,
    },
    /// `0x08` (extension): rotate clockwise by the given arc-minutes with
    /// the grabber motor holding the ball in place, then brake.
    HoldSpin(i16),
    /// `0x09` (extension): scale every later wheel power by `speed / 255`
    /// (255, the default, is full power).
    SpdSet(u8),
    /// `0x0a` (extension): move sideways by `distance` mm along an arc of
    /// `radius` mm, then brake. A positive radius bends the path
    /// counter-clockwise, a negative one clockwise; `|radius| <= 65` is
    /// straight.
    Arc {
        /// Millimetres along the arc, right positive.
        distance: i16,
        /// The arc's radius in mm, counter-clockwise positive.
        radius: i16,
    },
}

/// A pose in an MV instruction: mm in any frame whose y axis is
/// counter-clockwise of its x axis (the pitch frame), and the direction the
/// robot faces in ABI arc-minutes, clockwise positive from the x axis (so
/// a heading `h` counter-clockwise is the angle `-h`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct AbiPose {
    /// x, mm.
    pub x: i16,
    /// y, mm.
    pub y: i16,
    /// Facing, arc-minutes clockwise from the x axis.
    pub angle: i16,
}

/// The arguments of one instruction, in ABI units and order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Arguments {
    values: [i32; 6],
    len: usize,
}

impl Arguments {
    const fn of(values: [i32; 6], len: usize) -> Arguments {
        Arguments { values, len }
    }

    /// The values.
    pub fn as_slice(&self) -> &[i32] {
        &self.values[..self.len]
    }
}

/// The opcodes of the ABI, by name.
pub mod opcode {
    /// WAIT u16 ms.
    pub const WAIT: u8 = 0x00;
    /// BRAKE u16 ms.
    pub const BRAKE: u8 = 0x01;
    /// STRAIT i16 mm.
    pub const STRAIT: u8 = 0x02;
    /// SPIN i16 arc-minutes.
    pub const SPIN: u8 = 0x03;
    /// KICK u16 ms.
    pub const KICK: u8 = 0x04;
    /// GRABBER_OPEN, no arguments.
    pub const GRABBER_OPEN: u8 = 0x06;
    /// GRABBER_CLOSE, no arguments.
    pub const GRABBER_CLOSE: u8 = 0x07;
    /// MV i16 x0, y0, angle0, x1, y1, angle1 (extension).
    pub const MV: u8 = 0x05;
    /// HOLD_SPIN i16 arc-minutes (extension).
    pub const HOLD_SPIN: u8 = 0x08;
    /// SPD_SET u8 speed (extension).
    pub const SPD_SET: u8 = 0x09;
    /// ARC i16 mm, i16 radius mm (extension).
    pub const ARC: u8 = 0x0a;
}

/// The largest encoded instruction: MV, an opcode and six two-byte arguments.
pub const MAX_INSTRUCTION_LEN: usize = 13;

impl Instruction {
    /// The opcode byte.
    pub const fn opcode(self) -> u8 {
        match self {
            Instruction::Wait(_) => opcode::WAIT,
            Instruction::Brake(_) => opcode::BRAKE,
            Instruction::Strait(_) => opcode::STRAIT,
            Instruction::Spin(_) => opcode::SPIN,
            Instruction::Kick(_) => opcode::KICK,
            Instruction::GrabberOpen => opcode::GRABBER_OPEN,
            Instruction::GrabberClose => opcode::GRABBER_CLOSE,
            Instruction::Mv { .. } => opcode::MV,
            Instruction::HoldSpin(_) => opcode::HOLD_SPIN,
            Instruction::SpdSet(_) => opcode::SPD_SET,
            Instruction::Arc { .. } => opcode::ARC,
        }
    }

    /// Whether this is one of the four instructions past the spec's seven,
    /// which only a robot whose profile enables them understands.
    pub const fn is_extension(self) -> bool {
        is_extension_opcode(self.opcode())
    }

    /// The name of the instruction, as the spec and the text syntax spell it.
    pub const fn name(self) -> &'static str {
        match opcode_name(self.opcode()) {
            Some(name) => name,
            None => "?",
        }
    }

    /// The single argument as a plain integer in ABI units, for the
    /// instructions that take exactly one.
    pub fn argument(self) -> Option<i32> {
        match self.arguments().as_slice() {
            [one] => Some(*one),
            _ => None,
        }
    }

    /// Every argument as a plain integer in ABI units, in wire order.
    pub const fn arguments(self) -> Arguments {
        match self {
            Instruction::Wait(v) | Instruction::Brake(v) | Instruction::Kick(v) => {
                Arguments::of([v as i32, 0, 0, 0, 0, 0], 1)
            }
            Instruction::Strait(v) | Instruction::Spin(v) | Instruction::HoldSpin(v) => {
                Arguments::of([v as i32, 0, 0, 0, 0, 0], 1)
            }
            Instruction::SpdSet(v) => Arguments::of([v as i32, 0, 0, 0, 0, 0], 1),
            Instruction::Arc { distance, radius } => {
                Arguments::of([distance as i32, radius as i32, 0, 0, 0, 0], 2)
            }
            Instruction::Mv { from, to } => Arguments::of(
                [
                    from.x as i32,
                    from.y as i32,
                    from.angle as i32,
                    to.x as i32,
                    to.y as i32,
                    to.angle as i32,
                ],
                6,
            ),
            Instruction::GrabberOpen | Instruction::GrabberClose => Arguments::of([0; 6], 0),
        }
    }

    /// The number of bytes this instruction takes on the wire.
    pub const fn encoded_len(self) -> usize {
        1 + arg_len(self.opcode()) as usize
    }

    /// Write the instruction into the start of `out`, returning the bytes
    /// written, or `None` when `out` is too short.
    pub fn encode_into(self, out: &mut [u8]) -> Option<usize> {
        let len = self.encoded_len();
        let slot = out.get_mut(..len)?;
        slot[0] = self.opcode();
        if let Instruction::SpdSet(speed) = self {
            slot[1] = speed;
            return Some(len);
        }
        for (i, &arg) in self.arguments().as_slice().iter().enumerate() {
            // Each argument is a u16 or an i16: its low 16 bits are its bytes.
            slot[1 + 2 * i..3 + 2 * i].copy_from_slice(&(arg as u16).to_le_bytes());
        }
        Some(len)
    }

    /// Decode the instruction at the start of `bytes`, returning it and its
    /// length. `offset` is where `bytes` starts in the payload, for errors.
    pub fn decode_at(bytes: &[u8], offset: usize) -> Result<(Instruction, usize), ProtocolError> {
        let Some(&op) = bytes.first() else {
            return Err(ProtocolError::EmptyInstructions);
        };
        let Some(name) = opcode_name(op) else {
            return Err(ProtocolError::UnknownOpcode { opcode: op, offset });
        };
        let needed = arg_len(op) as usize;
        let args = &bytes[1..];
        if args.len() < needed {
            return Err(ProtocolError::TruncatedArgument {
                name,
                offset,
                needed,
                left: args.len(),
            });
        }
        let word = |i: usize| [args[2 * i], args[2 * i + 1]];
        let int = |i: usize| i16::from_le_bytes(word(i));
        let instruction = match op {
            opcode::WAIT => Instruction::Wait(u16::from_le_bytes(word(0))),
            opcode::BRAKE => Instruction::Brake(u16::from_le_bytes(word(0))),
            opcode::STRAIT => Instruction::Strait(int(0)),
            opcode::SPIN => Instruction::Spin(int(0)),
            opcode::KICK => Instruction::Kick(u16::from_le_bytes(word(0))),
            opcode::GRABBER_OPEN => Instruction::GrabberOpen,
            opcode::GRABBER_CLOSE => Instruction::GrabberClose,
            opcode::MV => Instruction::Mv {
                from: AbiPose {
                    x: int(0),
                    y: int(1),
                    angle: int(2),
                },
                to: AbiPose {
                    x: int(3),
                    y: int(4),
                    angle: int(5),
                },
            },
            opcode::HOLD_SPIN => Instruction::HoldSpin(int(0)),
            opcode::SPD_SET => Instruction::SpdSet(args[0]),
            _ => Instruction::Arc {
                distance: int(0),
                radius: int(1),
            },
        };
        Ok((instruction, 1 + needed))
    }
}

/// The ABI name of an opcode, or `None` for an unassigned one.
pub const fn opcode_name(op: u8) -> Option<&'static str> {
    match op {
        opcode::WAIT => Some("WAIT"),
        opcode::BRAKE => Some("BRAKE"),
        opcode::STRAIT => Some("STRAIT"),
        opcode::SPIN => Some("SPIN"),
        opcode::KICK => Some("KICK"),
        opcode::GRABBER_OPEN => Some("GRABBER_OPEN"),
        opcode::GRABBER_CLOSE => Some("GRABBER_CLOSE"),
        opcode::MV => Some("MV"),
        opcode::HOLD_SPIN => Some("HOLD_SPIN"),
        opcode::SPD_SET => Some("SPD_SET"),
        opcode::ARC => Some("ARC"),
        _ => None,
    }
}

/// Whether an opcode is one of the four extension instructions.
pub const fn is_extension_opcode(op: u8) -> bool {
    matches!(
        op,
        opcode::MV | opcode::HOLD_SPIN | opcode::SPD_SET | opcode::ARC
    )
}

/// Argument bytes of an assigned opcode.
const fn arg_len(op: u8) -> u8 {
    match op {
        opcode::GRABBER_OPEN | opcode::GRABBER_CLOSE => 0,
        opcode::SPD_SET => 1,
        opcode::ARC => 4,
        opcode::MV => 12,
        _ => 2,
    }
}

/// Iterate over the instructions of a payload without allocating; the first
/// error ends the iteration.
pub fn iter(payload: &[u8]) -> Instructions<'_> {
    Instructions {
        payload,
        offset: 0,
        failed: false,
    }
}

/// The iterator returned by [`iter`].
#[derive(Debug, Clone)]
pub struct Instructions<'a> {
    payload: &'a [u8],
    offset: usize,
    failed: bool,
}

impl Iterator for Instructions<'_> {
    type Item = Result<Instruction, ProtocolError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed || self.offset >= self.payload.len() {
            return None;
        }
        match Instruction::decode_at(&self.payload[self.offset..], self.offset) {
            Ok((instruction, len)) => {
                self.offset += len;
                Some(Ok(instruction))
            }
            Err(e) => {
                self.failed = true;
                Some(Err(e))
            }
        }
    }
}

/// Check a whole payload without allocating: every instruction decodes,
/// and there is at least one, as every packet to a robot carries one.
/// Returns how many there are.
pub fn validate(payload: &[u8]) -> Result<usize, ProtocolError> {
    if payload.is_empty() {
        return Err(ProtocolError::EmptyInstructions);
    }
    let mut n = 0;
    for instruction in iter(payload) {
        instruction?;
        n += 1;
    }
    Ok(n)
}

/// Encode a sequence of instructions into `out`, returning the bytes
/// written, or `None` when `out` is too short.
pub fn encode_into(instructions: &[Instruction], out: &mut [u8]) -> Option<usize> {
    let mut n = 0;
    for instruction in instructions {
        n += instruction.encode_into(out.get_mut(n..)?)?;
    }
    Some(n)
}

impl fmt::Display for Instruction {
    /// The text syntax: the name, then the arguments in ABI units.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())?;
        for arg in self.arguments().as_slice() {
            write!(f, " {arg}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::{vec, vec::Vec};

    fn decode(payload: &[u8]) -> Result<Vec<Instruction>, ProtocolError> {
        validate(payload)?;
        iter(payload).collect()
    }

    fn encode(instructions: &[Instruction]) -> Vec<u8> {
        let mut buf = [0u8; 64];
        let n = encode_into(instructions, &mut buf).unwrap();
        buf[..n].to_vec()
    }

    #[test]
    fn validate_counts_and_encode_into_refuses_a_short_buffer() {
        assert_eq!(validate(&[0x06, 0x02, 0xff, 0x00]), Ok(2));
        let mut four = [0u8; 4];
        let seq = [
            Instruction::GrabberOpen,
            Instruction::Strait(1),
            Instruction::GrabberClose,
        ];
        assert_eq!(encode_into(&seq[..2], &mut four), Some(4));
        assert_eq!(encode_into(&seq, &mut four), None);
    }

    #[test]
    fn spec_examples_of_section_3_2() {
        assert_eq!(
            decode(&[0x06, 0x02, 0xff, 0x00]),
            Ok(vec![Instruction::GrabberOpen, Instruction::Strait(255)])
        );
        assert_eq!(
            decode(&[0x02, 0xff, 0x00, 0x06]),
            Ok(vec![Instruction::Strait(255), Instruction::GrabberOpen])
        );
        assert_eq!(
            decode(&[0x06, 0xff, 0x02, 0x00]),
            Err(ProtocolError::UnknownOpcode {
                opcode: 0xff,
                offset: 1
            })
        );
    }

    #[test]
    fn appendix_a_little_endian_example() {
        // "0x03 29, read as a uint16_t, is 10499."
        assert_eq!(
            decode(&[0x00, 0x03, 0x29]),
            Ok(vec![Instruction::Wait(10499)])
        );
    }

    #[test]
    fn every_instruction_round_trips() {
        let all = [
            Instruction::Wait(250),
            Instruction::Brake(100),
            Instruction::Strait(-200),
            Instruction::Spin(5400),
            Instruction::Kick(100),
            Instruction::GrabberOpen,
            Instruction::GrabberClose,
        ];
        let bytes = encode(&all);
        assert_eq!(
            bytes,
            [
                0x00, 0xfa, 0x00, 0x01, 0x64, 0x00, 0x02, 0x38, 0xff, 0x03, 0x18, 0x15, 0x04, 0x64,
                0x00, 0x06, 0x07
            ]
        );
        assert_eq!(decode(&bytes), Ok(all.to_vec()));
    }

    #[test]
    fn unassigned_opcodes_are_rejected() {
        for op in [0x0b, 0x0c, 0x7f, 0xff] {
            assert_eq!(
                decode(&[op, 0x00, 0x00]),
                Err(ProtocolError::UnknownOpcode {
                    opcode: op,
                    offset: 0
                })
            );
        }
    }

    #[test]
    fn the_extension_instructions_golden_bytes() {
        let mv = Instruction::Mv {
            from: AbiPose {
                x: 100,
                y: -200,
                angle: 5400,
            },
            to: AbiPose {
                x: 400,
                y: 300,
                angle: -60,
            },
        };
        let all = [
            mv,
            Instruction::HoldSpin(-2700),
            Instruction::SpdSet(128),
            Instruction::Arc {
                distance: 300,
                radius: -500,
            },
        ];
        let bytes = encode(&all);
        assert_eq!(
            bytes,
            [
                0x05, 0x64, 0x00, 0x38, 0xff, 0x18, 0x15, 0x90, 0x01, 0x2c, 0x01, 0xc4,
                0xff, //
                0x08, 0x74, 0xf5, //
                0x09, 0x80, //
                0x0a, 0x2c, 0x01, 0x0c, 0xfe,
            ]
        );
        assert_eq!(decode(&bytes), Ok(all.to_vec()));
        assert!(all.iter().all(|i| i.is_extension()));
        assert!(!Instruction::Spin(1).is_extension());
        assert_eq!(mv.encoded_len(), MAX_INSTRUCTION_LEN);
        assert_eq!(
            std::format!("{mv}; {}", all[3]),
            "MV 100 -200 5400 400 300 -60; ARC 300 -500"
        );
        assert_eq!(all[2].argument(), Some(128));
        assert_eq!(mv.argument(), None);
    }

    #[test]
    fn a_truncated_mv_names_what_it_needed() {
        assert_eq!(
            decode(&[0x05, 1, 2, 3]),
            Err(ProtocolError::TruncatedArgument {
                name: "MV",
                offset: 0,
                needed: 12,
                left: 3
            })
        );
    }

    #[test]
    fn truncated_argument_names_offset_and_bytes() {
        assert_eq!(
            decode(&[0x06, 0x02, 0x10]),
            Err(ProtocolError::TruncatedArgument {
                name: "STRAIT",
                offset: 1,
                needed: 2,
                left: 1
            })
        );
    }

    #[test]
    fn empty_payload_is_an_error() {
        assert_eq!(decode(&[]), Err(ProtocolError::EmptyInstructions));
    }

    #[test]
    fn encode_into_refuses_short_buffers() {
        let mut two = [0u8; 2];
        assert_eq!(Instruction::Kick(1).encode_into(&mut two), None);
        assert_eq!(Instruction::GrabberOpen.encode_into(&mut two), Some(1));
    }
}
