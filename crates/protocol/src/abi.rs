//! The instruction ABI (PC to robot): opcodes and little-endian arguments.
//!
//! A packet to a robot carries one or more instructions back to back. Each
//! starts with an opcode byte, followed by its arguments as little-endian C
//! types (the spec's appendix A). Decoding is strict: an unknown opcode or a
//! truncated argument rejects the whole packet, naming the byte and offset.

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
}

/// The largest encoded instruction: an opcode and a two-byte argument.
pub const MAX_INSTRUCTION_LEN: usize = 3;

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
        }
    }

    /// The name of the instruction, as the spec and the text syntax spell it.
    pub const fn name(self) -> &'static str {
        match opcode_name(self.opcode()) {
            Some(name) => name,
            None => "?",
        }
    }

    /// The argument as a plain integer in ABI units, if the instruction has one.
    pub const fn argument(self) -> Option<i32> {
        match self {
            Instruction::Wait(v) | Instruction::Brake(v) | Instruction::Kick(v) => Some(v as i32),
            Instruction::Strait(v) | Instruction::Spin(v) => Some(v as i32),
            Instruction::GrabberOpen | Instruction::GrabberClose => None,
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
        if let Some(arg) = self.argument() {
            // The argument is a u16 or an i16: its low 16 bits are its bytes.
            slot[1..3].copy_from_slice(&(arg as u16).to_le_bytes());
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
        let word = if needed == 2 {
            [args[0], args[1]]
        } else {
            [0, 0]
        };
        let instruction = match op {
            opcode::WAIT => Instruction::Wait(u16::from_le_bytes(word)),
            opcode::BRAKE => Instruction::Brake(u16::from_le_bytes(word)),
            opcode::STRAIT => Instruction::Strait(i16::from_le_bytes(word)),
            opcode::SPIN => Instruction::Spin(i16::from_le_bytes(word)),
            opcode::KICK => Instruction::Kick(u16::from_le_bytes(word)),
            opcode::GRABBER_OPEN => Instruction::GrabberOpen,
            _ => Instruction::GrabberClose,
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
        _ => None,
    }
}

/// Argument bytes of an assigned opcode.
const fn arg_len(op: u8) -> u8 {
    match op {
        opcode::GRABBER_OPEN | opcode::GRABBER_CLOSE => 0,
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
    /// The text syntax: the name, then the argument in ABI units.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.argument() {
            Some(arg) => write!(f, "{} {}", self.name(), arg),
            None => f.write_str(self.name()),
        }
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
    fn unassigned_opcode_five_is_rejected() {
        assert_eq!(
            decode(&[0x05, 0x00, 0x00]),
            Err(ProtocolError::UnknownOpcode {
                opcode: 0x05,
                offset: 0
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
