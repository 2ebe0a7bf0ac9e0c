//! The computer's side of the radio: acknowledged delivery to each robot.
//!
//! - [`link`]: the pure per-robot state machine (pending, resend, ack,
//!   supersede, exactly once);
//! - [`radio`]: a link joined to an [`Endpoint`] (a serial RF stick, or an
//!   in-process channel for the simulator), optionally through a
//!   [`faults::FaultInjector`] in each direction; it reads the robot's lines
//!   as acks and debug or error messages;
//! - [`serial`]: the RF stick's reader and writer threads, with reopening;
//! - [`stats`]: counts and round-trip times per robot;
//! - [`plugin`]: the bevy plugin (`Transmit` and `Ingest` systems, the
//!   `LinkStats` resource).

pub mod faults;
pub mod link;
pub mod plugin;
pub mod radio;
pub mod serial;
pub mod stats;

pub use link::{Link, LinkConfig};
pub use plugin::{CommsPlugin, LinkStats, Radios, SendInstructions};
pub use radio::{Radio, RadioEvent};
pub use serial::SerialLine;

use thiserror::Error;

/// What comes up from an endpoint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Inbound {
    /// A line, without its terminator.
    Line(Vec<u8>),
    /// A line too long to be anything, dropped (its length).
    Overflow(usize),
    /// The device went away (the reason).
    Lost(String),
    /// The device is back.
    Back,
}

/// Where a radio's lines go and come from.
pub trait Endpoint: Send + Sync {
    /// Hand over a line (CR LF included) to send.
    fn write(&mut self, line: Vec<u8>);
    /// The next thing that came up, if any.
    fn read(&mut self) -> Option<Inbound>;
}

/// One end of an in-process pair of line channels.
#[derive(Debug, Clone)]
pub struct ChannelEndpoint {
    tx: crossbeam_channel::Sender<Vec<u8>>,
    rx: crossbeam_channel::Receiver<Vec<u8>>,
}

impl ChannelEndpoint {
    /// Two connected ends: what one writes, the other reads as a line.
    pub fn pair() -> (ChannelEndpoint, ChannelEndpoint) {
        let (a_tx, a_rx) = crossbeam_channel::unbounded();
        let (b_tx, b_rx) = crossbeam_channel::unbounded();
        (
            ChannelEndpoint { tx: a_tx, rx: b_rx },
            ChannelEndpoint { tx: b_tx, rx: a_rx },
        )
    }

    /// The next raw line written by the other end (terminator included).
    pub fn recv_raw(&self) -> Option<Vec<u8>> {
        self.rx.try_recv().ok()
    }

    /// Send a raw line to the other end.
    pub fn send_raw(&self, line: Vec<u8>) {
        let _ = self.tx.send(line);
    }
}

impl Endpoint for ChannelEndpoint {
    fn write(&mut self, line: Vec<u8>) {
        self.send_raw(line);
    }

    fn read(&mut self) -> Option<Inbound> {
        let line = self.recv_raw()?;
        let end = line
            .iter()
            .rposition(|&b| b != b'\r' && b != b'\n')
            .map_or(0, |i| i + 1);
        Some(Inbound::Line(line[..end].to_vec()))
    }
}

/// Errors of the radio link.
#[derive(Debug, Error)]
pub enum CommsError {
    /// A serial device that cannot be opened.
    #[error("cannot open {}", path.display())]
    Open {
        /// The device.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: serialport::Error,
    },
    /// The reader or writer thread of a serial device could not start.
    #[error("cannot start the threads of {}", path.display())]
    Thread {
        /// The device.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A send with no instructions.
    #[error("no instructions to send")]
    NoInstructions,
    /// Instructions that do not fit the robot's receive buffer.
    #[error("{len} bytes of instructions do not fit the robot's buffer ({max} at most)")]
    TooLong {
        /// Payload bytes.
        len: usize,
        /// The most that fit.
        max: usize,
    },
    /// An extension instruction for a robot whose profile does not run them.
    #[error(
        "robot {robot} does not run {instruction}: it is an extension instruction and the \
         robot's profile has no `extensions: true` (refused, nothing sent)"
    )]
    Unsupported {
        /// The robot.
        robot: crate::protocol::Address,
        /// The first extension instruction in the packet.
        instruction: &'static str,
    },
    /// A robot with no radio.
    #[error("no radio for robot {0}")]
    NoRadio(crate::protocol::Address),
}
