//! The Tractor Crab radio protocol, for the PC and the robot alike: packets, acks, checksum and the instruction ABI.
//!
//! The protocol of the 2016 specification's section 3, with no std, no heap
//! and no I/O, so that the robot's firmware and the PC side share one
//! implementation:
//!
//! - [`checksum`]: the link's base64 and the even/odd XOR checksum;
//! - [`packet`]: addresses, the borrowed [`RawLine`] view of a line, packet
//!   encoding into a caller's buffer, and acknowledgements;
//! - [`lines`]: a bounded line splitter for a serial byte stream;
//! - [`abi`]: the [`Instruction`] enum and its little-endian encoding.
//!
//! Everything works on slices the caller owns. The PC side (the `crab`
//! crate) adds an owning `Packet`, the instruction text syntax and reports.
//!
//! ```
//! use crab_protocol::{abi, packet, Address, Instruction, RawLine};
//!
//! let mut payload = [0u8; 8];
//! let n = abi::encode_into(&[Instruction::GrabberOpen, Instruction::Strait(-200)], &mut payload)
//!     .unwrap();
//! let mut line = [0u8; 16];
//! let len = packet::encode_into(Address::Defender, Address::Computer, &payload[..n], &mut line)
//!     .unwrap();
//! assert_eq!(&line[..len], b"1cBgI4/wD0");
//! let RawLine::Data { source, .. } = packet::parse(&line[..len])? else { unreachable!() };
//! assert_eq!(source, Address::Computer);
//! # Ok::<(), crab_protocol::ProtocolError>(())
//! ```

#![no_std]

#[cfg(test)]
extern crate std;

pub mod abi;
pub mod checksum;
pub mod lines;
pub mod packet;

use core::fmt;

pub use abi::Instruction;
pub use lines::{Frame, LineSplitter};
pub use packet::{Ack, Address, Checksum, RawLine, parse};

use thiserror::Error;

/// Everything that can be wrong with a line or a payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum ProtocolError {
    /// A byte outside the base64 alphabet (or `$` out of place).
    #[error("bad character {} at offset {offset}", ShowByte(*.byte))]
    BadCharacter {
        /// The offending byte.
        byte: u8,
        /// Its offset in the line.
        offset: usize,
    },
    /// Fewer characters than the shortest data packet.
    #[error("too short: {len} characters, a data packet has at least 6")]
    TooShort {
        /// The line's length.
        len: usize,
    },
    /// Base64 text whose length leaves a single dangling character.
    #[error("bad base64 length: {len} data characters cannot encode whole bytes")]
    BadBase64Length {
        /// Characters of data between source and checksum.
        len: usize,
    },
    /// A target or source character that names nobody.
    #[error("unknown address {} at offset {offset} (expected 1, 2, c, d or e)", ShowByte(*.byte))]
    UnknownAddress {
        /// The byte.
        byte: u8,
        /// 0 for the target, 1 for the source.
        offset: usize,
    },
    /// `d` or `e` given as a packet's source.
    #[error("bad source {address}: only 1, 2 and c send packets")]
    BadSource {
        /// The address found.
        address: Address,
    },
    /// The checksum does not match the characters before it.
    #[error("bad checksum: line has {found}, contents give {expected}")]
    BadChecksum {
        /// The checksum computed from the line.
        expected: Checksum,
        /// The checksum the line carries.
        found: Checksum,
    },
    /// An acknowledgement of the wrong length.
    #[error("bad acknowledgement: {len} characters, an ack has 4 (<target>$<checksum>)")]
    BadAckLength {
        /// The line's length.
        len: usize,
    },
    /// An acknowledgement to `d` or `e`.
    #[error("bad acknowledgement target {target}: only 1, 2 and c are acknowledged")]
    BadAckTarget {
        /// The address found.
        target: Address,
    },
    /// A decoded payload that does not fit the buffer given for it.
    #[error("payload too long: {len} bytes, room for {max}")]
    PayloadTooLong {
        /// Payload bytes.
        len: usize,
        /// Room available.
        max: usize,
    },
    /// A payload byte where an instruction starts that is no opcode.
    #[error("unknown opcode 0x{opcode:02x} at offset {offset}")]
    UnknownOpcode {
        /// The byte.
        opcode: u8,
        /// Its offset in the payload.
        offset: usize,
    },
    /// An instruction whose argument runs past the end of the payload.
    #[error(
        "truncated argument: {name} at offset {offset} needs {needed} argument bytes, {left} left"
    )]
    TruncatedArgument {
        /// The instruction's name.
        name: &'static str,
        /// The offset of its opcode in the payload.
        offset: usize,
        /// Argument bytes it needs.
        needed: usize,
        /// Bytes left in the payload.
        left: usize,
    },
    /// A packet to a robot with no instructions.
    #[error("no instructions: a packet to a robot carries at least one")]
    EmptyInstructions,
}

/// A byte as a readable character or a hex escape.
struct ShowByte(u8);

impl fmt::Display for ShowByte {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_ascii_graphic() {
            write!(f, "'{}'", self.0 as char)
        } else {
            write!(f, "0x{:02x}", self.0)
        }
    }
}
