//! The radio protocol of the spec's section 3: packets, acks and the instruction ABI.
//!
//! - [`checksum`]: the link's base64 and the even/odd XOR checksum;
//! - [`packet`]: addresses, data packets and acknowledgements, parsed and
//!   encoded without allocating;
//! - [`lines`]: a bounded line splitter for a serial byte stream;
//! - [`abi`]: the [`Instruction`] enum and its little-endian encoding;
//! - [`text`]: the instruction syntax people type (`STRAIT -200; SPIN 90deg`);
//! - [`report`]: a full description of a line, for `crab packet decode`.
//!
//! No bevy and no I/O here: this module is shared by the PC side and the
//! robot's firmware model.
//!
//! ```
//! use tractor_crab::protocol::{abi, decode, text, Address, Message, Packet};
//!
//! let instructions = text::parse("GRABBER_OPEN; STRAIT -200")?;
//! let packet = Packet::new(Address::Defender, Address::Computer, abi::encode(&instructions));
//! let line = packet.encode();
//! assert_eq!(line, "1cBgI4/wD0");
//! assert_eq!(decode(line.as_bytes())?, Message::Data(packet.clone()));
//! assert_eq!(packet.ack().encode(), "c$D0");
//! # Ok::<(), tractor_crab::protocol::ProtocolError>(())
//! ```

pub mod abi;
pub mod checksum;
pub mod lines;
pub mod packet;
pub mod report;
pub mod text;

pub use abi::Instruction;
pub use lines::{Frame, LineSplitter};
pub use packet::{Ack, Address, Checksum, Message, Packet, RawLine, decode, parse};

use thiserror::Error;

/// Everything that can be wrong with a line, a payload or typed instructions.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ProtocolError {
    /// A byte outside the base64 alphabet (or `$` out of place).
    #[error("bad character {} at offset {offset}", show_byte(*.byte))]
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
    #[error("unknown address {} at offset {offset} (expected 1, 2, c, d or e)", show_byte(*.byte))]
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
    /// Instruction text that does not parse.
    #[error("column {column}: {reason}")]
    Syntax {
        /// Column in the text, counting characters from 1.
        column: usize,
        /// What is wrong.
        reason: String,
    },
    /// Hex text that does not parse.
    #[error("bad hex: {reason}")]
    BadHex {
        /// What is wrong.
        reason: String,
    },
}

/// A byte as a readable character or a hex escape.
fn show_byte(byte: u8) -> String {
    if byte.is_ascii_graphic() {
        format!("'{}'", byte as char)
    } else {
        format!("0x{byte:02x}")
    }
}
