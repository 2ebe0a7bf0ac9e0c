//! The radio protocol of the spec's section 3: packets, acks and the instruction ABI.
//!
//! The wire format itself is the `no_std`, heap-free `crab-protocol` crate
//! (`crates/protocol`), which the robot's firmware uses too; this module
//! re-exports it and adds what only the PC needs:
//!
//! - [`checksum`], [`lines`]: the crate's, as they are;
//! - [`packet`]: the crate's borrowed [`RawLine`] view, plus the owning
//!   [`Packet`] and [`decode`];
//! - [`abi`]: the crate's [`Instruction`] encoding, plus `Vec` forms;
//! - [`text`]: the instruction syntax people type (`STRAIT -200; SPIN 90deg`);
//! - [`report`]: a full description of a line, for `crab packet decode`.
//!
//! No bevy and no I/O here.
//!
//! ```
//! use tractor_crab::protocol::{abi, decode, text, Address, Message, Packet};
//!
//! let instructions = text::parse("GRABBER_OPEN; STRAIT -200").expect("valid text");
//! let packet = Packet::new(Address::Defender, Address::Computer, abi::encode(&instructions));
//! let line = packet.encode();
//! assert_eq!(line, "1cBgI4/wD0");
//! assert_eq!(decode(line.as_bytes())?, Message::Data(packet.clone()));
//! assert_eq!(packet.ack().to_string(), "c$D0");
//! # Ok::<(), tractor_crab::protocol::ProtocolError>(())
//! ```

pub mod abi;
pub mod packet;
pub mod report;
pub mod text;

pub use crab_protocol::{ProtocolError, checksum, lines};

pub use abi::Instruction;
pub use lines::{Frame, LineSplitter};
pub use packet::{Ack, Address, Checksum, Message, Packet, RawLine, decode, parse};

use thiserror::Error;

/// Text a person typed that does not parse: instructions or hex.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum TextError {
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
