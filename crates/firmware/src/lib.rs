//! The robot's firmware, modelled in Rust, no_std and heap-free: receive, acknowledge, compile, queue, execute.
//!
//! The same semantics as the Arduino of the spec's sections 3.1, 4 and 5.2:
//! bytes arrive into a 60-byte buffer; a valid packet addressed to this
//! robot is acknowledged to its source and its ABI instructions are compiled
//! to low-level commands ([`command`]) that replace the queue under the
//! uninterruptible rule ([`queue`]); every loop the running command drives the
//! motors until its completion criterion holds ([`exec`]). Hardware is reached
//! only through [`Hal`]. No std, no heap and no bevy: fixed-capacity
//! buffers only, so the same code runs on a microcontroller (a port
//! implements [`Hal`] for its board; `docs/firmware.md` has a skeleton). The
//! profile is [`RobotProfile::default`], the built-in Tractor Crab figures,
//! or one the PC loaded from RON before the firmware starts.
//!
//! Packets for another target, acks, malformed lines and bad checksums are
//! ignored, as the spec says. A packet byte-identical to the last one run,
//! arriving within the profile's repeat window, is a resend after a lost
//! ack: it is acknowledged again but not run again (the PC link marks
//! deliberate repeats so they differ). A packet that arrives intact but whose payload
//! is not valid instructions (or does not fit the command buffer) is
//! acknowledged, because it did arrive, and not executed; an error message
//! (`e`) says why. Over-long lines produce a debug message (`d`). Messages are
//! rate-limited to one per `message_interval`; acks never are. Lines made
//! faster than the radio takes them (a burst of packets in one write) overrun
//! the 16-line outbox: the oldest are dropped, counted, and reported in one
//! `e` message once there is room for it.

#![no_std]

#[cfg(test)]
extern crate std;

pub mod body;
pub mod command;
pub mod exec;
pub mod geometry;
pub mod hal;
pub mod odometry;
pub mod profile;
pub mod queue;

use core::fmt::Write as _;

pub use command::{Command, Op};
pub use exec::Grabbers;
pub use hal::{Hal, MAX_POWER, Wheel};
pub use profile::RobotProfile;

use crab_protocol::packet::{self, ROBOT_RX_BUFFER};
use crab_protocol::{Ack, Address, Checksum, Frame, LineSplitter, ProtocolError, RawLine, abi};
use exec::{Outputs, Progress, Status};

/// The longest debug or error text (the line stays within 60 bytes).
pub const MAX_MESSAGE: usize = 40;

/// One line for the radio, CR LF included.
pub type OutLine = heapless::Vec<u8, 64>;

/// Lines waiting to be written to the radio.
const OUTBOX: usize = 16;
/// Events waiting to be read by a logger; the oldest are dropped.
const EVENTS: usize = 32;

/// Why a line was ignored.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ignored {
    /// A packet for another target.
    OtherTarget(Address),
    /// An acknowledgement (robots do not resend, so they need none).
    Ack,
    /// Not a packet: bad characters, length or checksum.
    Malformed(ProtocolError),
}

/// Something the firmware did, for logs and tests.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    /// A packet for us arrived intact and was acknowledged.
    Accepted {
        /// Who sent it.
        source: Address,
        /// Its checksum.
        checksum: Checksum,
        /// How many ABI instructions it carried (0 if they were invalid).
        instructions: usize,
        /// The payload.
        payload: heapless::Vec<u8, { packet::MAX_ROBOT_PAYLOAD }>,
        /// A resend of the last packet run (same bytes, within the repeat
        /// window): acknowledged again, not run again.
        repeat: bool,
    },
    /// A line was ignored.
    Ignored(Ignored),
    /// A line longer than the receive buffer was discarded.
    Overflow {
        /// Its length.
        len: usize,
    },
    /// An acknowledged packet was not executed.
    Rejected(ProtocolError),
    /// The compiled commands would not fit the command buffer.
    BufferFull {
        /// Bytes they would need.
        needed: usize,
    },
    /// A debug or error message was queued for the radio.
    MessageSent {
        /// `d` or `e`.
        kind: Address,
        /// The text.
        text: heapless::String<MAX_MESSAGE>,
    },
    /// A message was dropped by the rate limit.
    MessageDropped,
    /// The outbox was full, so its oldest line (an ack, most often) was
    /// dropped to make room.
    Overrun {
        /// Lines dropped so far, in all.
        dropped: u32,
    },
    /// A command started.
    Started {
        /// The command.
        command: Command,
        /// The clock, ms.
        at_ms: u32,
    },
    /// A command finished.
    Finished {
        /// The command.
        command: Command,
        /// How long it ran.
        elapsed_ms: u32,
        /// Whether it was a move abandoned after the timeout.
        timed_out: bool,
    },
    /// An interruptible command was replaced by a new packet.
    Interrupted {
        /// The command.
        command: Command,
        /// How long it had run.
        elapsed_ms: u32,
    },
}

impl Event {
    /// The payload of a packet that was accepted to run (not a resend).
    pub fn ran(&self) -> Option<&[u8]> {
        match self {
            Event::Accepted {
                payload,
                repeat: false,
                ..
            } => Some(payload),
            _ => None,
        }
    }
}

/// Counters since start-up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Packets for us, acknowledged.
    pub accepted: u32,
    /// Of those, packets not executed (invalid instructions, buffer full).
    pub rejected: u32,
    /// Packets for another target.
    pub other_target: u32,
    /// Lines that were not packets.
    pub malformed: u32,
    /// Over-long lines discarded.
    pub overflows: u32,
    /// Messages dropped by the rate limit.
    pub messages_dropped: u32,
    /// Lines dropped because nobody read the outbox in time: an overrun,
    /// reported by an `e` message once there is room for one.
    pub outbox_dropped: u32,
    /// Resends of the last packet run, acknowledged but not run again.
    pub repeats: u32,
}

/// The firmware of one robot.
#[derive(Debug, Clone)]
pub struct Firmware {
    id: Address,
    profile: RobotProfile,
    rx: LineSplitter<ROBOT_RX_BUFFER>,
    queue: queue::Queue,
    started_at: u32,
    start_counts: [i32; 4],
    grabbers: Grabbers,
    outputs: Outputs,
    outbox: heapless::Deque<OutLine, OUTBOX>,
    events: heapless::Deque<Event, EVENTS>,
    stats: Stats,
    last_message: Option<u32>,
    /// The last packet run: its line and when it arrived.
    last_run: Option<(heapless::Vec<u8, ROBOT_RX_BUFFER>, u32)>,
    /// The SPD_SET scale of wheel powers, out of 255.
    speed: u16,
    /// Lines dropped by overruns and not yet reported.
    unreported: u32,
}

impl Firmware {
    /// A robot answering to `id` (`1` or `2`), idle, grabbers believed open.
    pub fn new(id: Address, profile: RobotProfile) -> Firmware {
        Firmware {
            id,
            profile,
            rx: LineSplitter::default(),
            queue: queue::Queue::default(),
            started_at: 0,
            start_counts: [0; 4],
            grabbers: Grabbers::Open,
            outputs: Outputs::default(),
            outbox: heapless::Deque::new(),
            events: heapless::Deque::new(),
            stats: Stats::default(),
            last_message: None,
            last_run: None,
            speed: 255,
            unreported: 0,
        }
    }

    /// The SPD_SET scale of wheel powers, out of 255 (255 at start-up).
    pub fn speed(&self) -> u16 {
        self.speed
    }

    /// The address this robot answers to.
    pub fn id(&self) -> Address {
        self.id
    }

    /// The profile in use.
    pub fn profile(&self) -> &RobotProfile {
        &self.profile
    }

    /// What the robot believes about its grabbers.
    pub fn grabbers(&self) -> Grabbers {
        self.grabbers
    }

    /// The running and waiting commands.
    pub fn queue(&self) -> &queue::Queue {
        &self.queue
    }

    /// The outputs set by the last [`Firmware::step`].
    pub fn outputs(&self) -> Outputs {
        self.outputs
    }

    /// Counters since start-up.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The next line to write to the radio (acks and messages, CR LF included).
    pub fn next_output(&mut self) -> Option<OutLine> {
        self.outbox.pop_front()
    }

    /// The next event, oldest first.
    pub fn next_event(&mut self) -> Option<Event> {
        self.events.pop_front()
    }

    /// Bytes from the radio, at clock time `now_ms`.
    pub fn receive(&mut self, bytes: &[u8], now_ms: u32) {
        for &byte in bytes {
            match self.rx.push(byte) {
                None => {}
                Some(Frame::Line(line)) => self.handle_line(&line, now_ms),
                Some(Frame::Overflow { len }) => {
                    self.stats.overflows += 1;
                    self.event(Event::Overflow { len });
                    self.message(
                        Address::Debug,
                        now_ms,
                        format_args!("overflow: {len}-byte line dropped"),
                    );
                }
            }
        }
    }

    fn handle_line(&mut self, line: &[u8], now_ms: u32) {
        let raw = match packet::parse(line) {
            Ok(RawLine::Ack(_)) => return self.event(Event::Ignored(Ignored::Ack)),
            Ok(raw) => raw,
            Err(e) => {
                self.stats.malformed += 1;
                return self.event(Event::Ignored(Ignored::Malformed(e)));
            }
        };
        let RawLine::Data {
            target,
            source,
            checksum,
            ..
        } = raw
        else {
            return;
        };
        if target != self.id {
            self.stats.other_target += 1;
            return self.event(Event::Ignored(Ignored::OtherTarget(target)));
        }
        // A line of at most 60 characters carries at most 42 payload bytes.
        let mut buf = [0u8; ROBOT_RX_BUFFER];
        let payload = match raw.payload_into(&mut buf) {
            Ok(p) => p,
            Err(e) => {
                self.stats.malformed += 1;
                return self.event(Event::Ignored(Ignored::Malformed(e)));
            }
        };
        self.stats.accepted += 1;
        self.push_output(
            &Ack {
                target: source,
                checksum,
            }
            .line_bytes(),
        );
        let repeat = matches!(&self.last_run, Some((last, at))
            if last.as_slice() == line && now_ms.wrapping_sub(*at) < self.profile.repeat_window);
        let valid = abi::iter(payload).try_fold(0, |n, r| r.map(|_| n + 1));
        self.event(Event::Accepted {
            source,
            checksum,
            instructions: valid.unwrap_or(0),
            payload: heapless::Vec::from_slice(payload).unwrap_or_default(),
            repeat,
        });
        if repeat {
            self.stats.repeats += 1;
            return;
        }
        // The line fits: it came out of the 60-byte receive buffer.
        self.last_run = heapless::Vec::from_slice(line).ok().map(|l| (l, now_ms));
        self.execute(payload, now_ms);
    }

    /// Compile and queue a payload.
    fn execute(&mut self, payload: &[u8], now_ms: u32) {
        let mut compiled: heapless::Vec<Command, { queue::CAPACITY }> = heapless::Vec::new();
        let mut count = 0usize;
        let mut needed = 0;
        let mut offset = 0;
        for item in abi::iter(payload) {
            let instruction = match item {
                Ok(i) => i,
                Err(e) => return self.reject(e, now_ms),
            };
            if instruction.is_extension() && !self.profile.extensions {
                // A robot with the spec's firmware does not know the opcode.
                let opcode = instruction.opcode();
                return self.reject(ProtocolError::UnknownOpcode { opcode, offset }, now_ms);
            }
            offset += instruction.encoded_len();
            count += 1;
            for c in command::compile(instruction, &self.profile) {
                needed += c.size();
                if compiled.push(c).is_err() {
                    return self.buffer_full(needed, now_ms);
                }
            }
        }
        if count == 0 {
            return self.reject(ProtocolError::EmptyInstructions, now_ms);
        }
        let interrupted = self.queue.running();
        match self.queue.replace(&compiled) {
            Ok(true) => {
                if let Some(command) = interrupted {
                    let elapsed_ms = now_ms.wrapping_sub(self.started_at);
                    self.event(Event::Interrupted {
                        command,
                        elapsed_ms,
                    });
                }
            }
            Ok(false) => {}
            Err(overflow) => self.buffer_full(overflow.needed, now_ms),
        }
    }

    fn reject(&mut self, e: ProtocolError, now_ms: u32) {
        self.stats.rejected += 1;
        self.message(Address::Error, now_ms, format_args!("{e}"));
        self.event(Event::Rejected(e));
    }

    fn buffer_full(&mut self, needed: usize, now_ms: u32) {
        self.stats.rejected += 1;
        self.message(
            Address::Error,
            now_ms,
            format_args!("buffer full: {needed}B > {}B", queue::BUFFER_BYTES),
        );
        self.event(Event::BufferFull { needed });
    }

    /// Run one main-loop iteration against the hardware.
    pub fn step(&mut self, hal: &mut impl Hal) {
        let now = hal.now_ms();
        self.report_overrun(now);
        let counts = hal.encoders();
        // Each pass finishes a command or returns; the queue bounds the passes.
        for _ in 0..=queue::CAPACITY {
            let command = match self.queue.running() {
                Some(c) => c,
                None => match self.queue.start_next() {
                    Some(c) => {
                        self.started_at = now;
                        self.start_counts = counts;
                        self.grabbers = self.grabbers.after(c.op);
                        if let Op::SpdSet(speed) = c.op {
                            self.speed = speed.min(255);
                        }
                        self.event(Event::Started {
                            command: c,
                            at_ms: now,
                        });
                        c
                    }
                    None => break,
                },
            };
            let progress = Progress {
                elapsed_ms: now.wrapping_sub(self.started_at),
                deltas: core::array::from_fn(|i| counts[i].wrapping_sub(self.start_counts[i])),
            };
            let (outputs, status) =
                exec::drive(command.op, &progress, &self.profile, self.grabbers);
            if status == Status::Running {
                return self.apply(hal, outputs);
            }
            let timed_out = status == Status::TimedOut;
            if timed_out {
                self.message(
                    Address::Error,
                    now,
                    format_args!("{command} timed out after {}ms", progress.elapsed_ms),
                );
            }
            self.event(Event::Finished {
                command,
                elapsed_ms: progress.elapsed_ms,
                timed_out,
            });
            self.queue.finish();
        }
        self.apply(hal, Outputs::default());
    }

    fn apply(&mut self, hal: &mut impl Hal, mut outputs: Outputs) {
        if self.speed < 255 {
            // SPD_SET scales every wheel power; 255 leaves them exact.
            let scale = i32::from(self.speed);
            outputs.wheels = outputs.wheels.map(|w| (i32::from(w) * scale / 255) as i16);
        }
        hal.set_wheels(outputs.wheels);
        hal.set_grabber(outputs.grabber);
        hal.set_kicker(outputs.kicker);
        self.outputs = outputs;
    }

    fn event(&mut self, event: Event) {
        if self.events.is_full() {
            self.events.pop_front();
        }
        let _ = self.events.push_back(event);
    }

    fn push_output(&mut self, line: &[u8]) {
        if self.outbox.is_full() {
            self.outbox.pop_front();
            self.stats.outbox_dropped += 1;
            self.unreported += 1;
            self.event(Event::Overrun {
                dropped: self.stats.outbox_dropped,
            });
        }
        if let Ok(line) = OutLine::from_slice(line) {
            let _ = self.outbox.push_back(line);
        }
    }

    /// Say that lines were dropped, once the outbox has room for the
    /// message and the rate limit allows one; until then the count grows.
    fn report_overrun(&mut self, now_ms: u32) {
        if self.unreported == 0 || self.outbox.is_full() {
            return;
        }
        let n = self.unreported;
        if self.message(
            Address::Error,
            now_ms,
            format_args!("overrun: {n} lines dropped"),
        ) {
            self.unreported = 0;
        }
    }

    /// Queue a `d` or `e` message, unless the rate limit says no; whether
    /// it was queued.
    fn message(&mut self, kind: Address, now_ms: u32, args: core::fmt::Arguments<'_>) -> bool {
        if let Some(last) = self.last_message
            && now_ms.wrapping_sub(last) < self.profile.message_interval
        {
            self.stats.messages_dropped += 1;
            self.event(Event::MessageDropped);
            return false;
        }
        self.last_message = Some(now_ms);
        let mut text = Truncating(heapless::String::new());
        let _ = text.write_fmt(args);
        let text = text.0;
        let mut line = [0u8; 64];
        if let Some(n) = packet::encode_into(kind, self.id, text.as_bytes(), &mut line) {
            line[n..n + 2].copy_from_slice(packet::LINE_END);
            self.push_output(&line[..n + 2]);
        }
        self.event(Event::MessageSent { kind, text });
        true
    }
}

/// A string that keeps what fits and drops the rest.
struct Truncating(heapless::String<MAX_MESSAGE>);

impl core::fmt::Write for Truncating {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        for c in s.chars() {
            if self.0.push(c).is_err() {
                break;
            }
        }
        Ok(())
    }
}
