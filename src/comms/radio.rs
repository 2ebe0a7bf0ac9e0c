//! A robot's radio: its link, its endpoint, optional faults, and what the robot says.
//!
//! Lines from the robot are acks (matched to the pending packet by
//! checksum) or debug and error messages (`d`/`e` packets from this robot);
//! anything else counts as corrupted. The computer does not acknowledge
//! debug and error messages: robots never resend, so an ack would only take
//! air time.

use std::time::Duration;

use super::faults::{FaultInjector, Faults};
use super::link::{Delivered, Link};
use super::{CommsError, Endpoint, Inbound};
use crate::protocol::{Address, Checksum, Instruction, Message, decode};

/// Something that happened on a radio.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RadioEvent {
    /// The pending packet was acknowledged.
    Delivered(Delivered),
    /// The robot sent a debug message.
    Debug(String),
    /// The robot sent an error message.
    Error(String),
    /// A line that was neither an ack nor a message of this robot.
    Corrupted(Vec<u8>),
    /// The device went away.
    Lost(String),
    /// The device is back (the newest packet was resent).
    Back,
}

/// Faults for both directions, for tests and the simulator.
#[derive(Debug, Clone)]
struct FaultPair {
    outbound: FaultInjector,
    inbound: FaultInjector,
}

/// What a tapped line was.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineKind {
    /// A new packet, out.
    Packet,
    /// A packet sent again, out.
    Resend,
    /// An acknowledgement, in.
    Ack,
    /// A debug message, in.
    Debug,
    /// An error message, in.
    Error,
    /// Anything else that came in.
    Corrupted,
}

impl LineKind {
    /// Its name in the recording.
    pub fn name(self) -> &'static str {
        match self {
            LineKind::Packet => "packet",
            LineKind::Resend => "resend",
            LineKind::Ack => "ack",
            LineKind::Debug => "debug",
            LineKind::Error => "error",
            LineKind::Corrupted => "corrupted",
        }
    }

    /// Whether the line went out to the robot.
    pub fn outbound(self) -> bool {
        matches!(self, LineKind::Packet | LineKind::Resend)
    }
}

/// A line the radio sent or heard, kept for a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Tapped {
    /// What it was.
    pub kind: LineKind,
    /// The line, as written or read.
    pub line: Vec<u8>,
}

/// One robot's radio.
pub struct Radio {
    link: Link,
    endpoint: Box<dyn Endpoint>,
    faults: Option<FaultPair>,
    connected: bool,
    tapped: Option<Vec<Tapped>>,
}

impl std::fmt::Debug for Radio {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Radio")
            .field("link", &self.link)
            .field("connected", &self.connected)
            .finish()
    }
}

impl Radio {
    /// A radio sending through `endpoint`.
    pub fn new(link: Link, endpoint: Box<dyn Endpoint>) -> Radio {
        Radio {
            link,
            endpoint,
            faults: None,
            connected: true,
            tapped: None,
        }
    }

    /// Keep every line sent and heard from now on, for [`Radio::take_tapped`].
    pub fn tap(&mut self) {
        self.tapped.get_or_insert_with(Vec::new);
    }

    /// The lines kept since the last call (none unless [`Radio::tap`]ped).
    pub fn take_tapped(&mut self) -> Vec<Tapped> {
        self.tapped.as_mut().map(std::mem::take).unwrap_or_default()
    }

    fn keep(&mut self, kind: LineKind, line: &[u8]) {
        if let Some(t) = self.tapped.as_mut() {
            t.push(Tapped {
                kind,
                line: line.to_vec(),
            });
        }
    }

    /// Put fault injectors in both directions (seeded).
    pub fn with_faults(mut self, outbound: Faults, inbound: Faults, seed: u64) -> Radio {
        self.faults = Some(FaultPair {
            outbound: FaultInjector::new(outbound, seed),
            inbound: FaultInjector::new(inbound, seed.wrapping_add(1)),
        });
        self
    }

    /// The link.
    pub fn link(&self) -> &Link {
        &self.link
    }

    /// Whether the device is there.
    pub fn connected(&self) -> bool {
        self.connected
    }

    /// Send new instructions now; returns the packet's checksum.
    pub fn send(
        &mut self,
        instructions: &[Instruction],
        now: Duration,
    ) -> Result<Checksum, CommsError> {
        let line = self.link.send(instructions, now)?;
        self.keep(LineKind::Packet, &line);
        self.out(line, now);
        Ok(self
            .link
            .pending()
            .map_or(Checksum([b'?'; 2]), |p| p.checksum))
    }

    fn out(&mut self, line: Vec<u8>, now: Duration) {
        match self.faults.as_mut() {
            Some(f) => f.outbound.push(&line, now),
            None => self.endpoint.write(line),
        }
    }

    /// Resend what is due and let delayed lines through; call every tick.
    pub fn transmit(&mut self, now: Duration) {
        if let Some(line) = self.link.poll(now) {
            self.keep(LineKind::Resend, &line);
            self.out(line, now);
        }
        if let Some(f) = self.faults.as_mut() {
            while let Some(line) = f.outbound.pop(now) {
                self.endpoint.write(line);
            }
        }
    }

    /// Read everything that came up from the robot by `now`.
    pub fn ingest(&mut self, now: Duration) -> Vec<RadioEvent> {
        let mut events = Vec::new();
        while let Some(inbound) = self.endpoint.read() {
            match inbound {
                Inbound::Line(line) => match self.faults.as_mut() {
                    Some(f) => f.inbound.push(&line, now),
                    None => events.extend(self.hear(&line, now)),
                },
                Inbound::Overflow(len) => {
                    self.link.stats_mut().corrupted += 1;
                    events.push(RadioEvent::Corrupted(format!("<{len} bytes>").into_bytes()));
                }
                Inbound::Lost(why) => {
                    self.connected = false;
                    self.link.stats_mut().disconnects += 1;
                    events.push(RadioEvent::Lost(why));
                }
                Inbound::Back => {
                    self.connected = true;
                    if let Some(line) = self.link.resend(now) {
                        self.keep(LineKind::Resend, &line);
                        self.out(line, now);
                    }
                    events.push(RadioEvent::Back);
                }
            }
        }
        while let Some(line) = self.faults.as_mut().and_then(|f| f.inbound.pop(now)) {
            events.extend(self.hear(&line, now));
        }
        events
    }

    /// Make sense of one line from the robot.
    fn hear(&mut self, line: &[u8], now: Duration) -> Option<RadioEvent> {
        let event = self.understand(line, now);
        let kind = match &event {
            None | Some(RadioEvent::Delivered(_)) => LineKind::Ack,
            Some(RadioEvent::Debug(_)) => LineKind::Debug,
            Some(RadioEvent::Error(_)) => LineKind::Error,
            Some(_) => LineKind::Corrupted,
        };
        self.keep(kind, line);
        event
    }

    fn understand(&mut self, line: &[u8], now: Duration) -> Option<RadioEvent> {
        let robot = self.link.target();
        match decode(line) {
            Ok(Message::Ack(ack)) if ack.target == Address::Computer => self
                .link
                .on_ack(ack.checksum, now)
                .map(RadioEvent::Delivered),
            Ok(Message::Data(p)) if p.source == robot && p.target == Address::Debug => {
                let text = p.text();
                self.link.stats_mut().last_debug = Some(text.clone());
                Some(RadioEvent::Debug(text))
            }
            Ok(Message::Data(p)) if p.source == robot && p.target == Address::Error => {
                let text = p.text();
                self.link.stats_mut().last_error = Some(text.clone());
                Some(RadioEvent::Error(text))
            }
            _ => {
                self.link.stats_mut().corrupted += 1;
                Some(RadioEvent::Corrupted(line.to_vec()))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::comms::ChannelEndpoint;
    use crate::comms::link::LinkConfig;
    use crate::firmware::{Firmware, RobotProfile};
    use crate::protocol::Packet;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    /// A radio and the robot end of its channel, served by a firmware.
    fn rig() -> (Radio, ChannelEndpoint, Firmware) {
        let (pc, robot) = ChannelEndpoint::pair();
        let radio = Radio::new(
            Link::new(Address::Defender, LinkConfig::default(), 1),
            Box::new(pc),
        );
        (
            radio,
            robot,
            Firmware::new(Address::Defender, RobotProfile::default()),
        )
    }

    fn serve(robot: &ChannelEndpoint, fw: &mut Firmware, now_ms: u32) {
        while let Some(line) = robot.recv_raw() {
            fw.receive(&line, now_ms);
        }
        while let Some(out) = fw.next_output() {
            robot.send_raw(out.to_vec());
        }
    }

    #[test]
    fn a_packet_is_delivered_and_acknowledged() {
        let (mut radio, robot, mut fw) = rig();
        radio.send(&[Instruction::Strait(100)], ms(0)).unwrap();
        serve(&robot, &mut fw, 0);
        let events = radio.ingest(ms(5));
        assert!(
            matches!(
                events[..],
                [RadioEvent::Delivered(Delivered { sends: 1, .. })]
            ),
            "{events:?}"
        );
        assert_eq!(radio.link().stats().acknowledged, 1);
        assert_eq!(fw.stats().accepted, 1);
    }

    #[test]
    fn messages_and_junk_from_the_robot_are_told_apart() {
        let (mut radio, robot, _) = rig();
        robot.send_raw(Packet::message(Address::Debug, Address::Defender, "hello").to_line());
        robot.send_raw(Packet::message(Address::Error, Address::Defender, "oops").to_line());
        robot.send_raw(Packet::message(Address::Debug, Address::Attacker, "not ours").to_line());
        robot.send_raw(b"noise\r\n".to_vec());
        let events = radio.ingest(ms(0));
        assert_eq!(events[0], RadioEvent::Debug("hello".into()));
        assert_eq!(events[1], RadioEvent::Error("oops".into()));
        assert!(matches!(events[2], RadioEvent::Corrupted(_)));
        assert!(matches!(events[3], RadioEvent::Corrupted(_)));
        let s = radio.link().stats();
        assert_eq!(
            (
                s.last_debug.as_deref(),
                s.last_error.as_deref(),
                s.corrupted
            ),
            (Some("hello"), Some("oops"), 2)
        );
    }

    #[test]
    fn a_tapped_radio_keeps_every_line_out_and_in_with_what_it_was() {
        let (mut radio, robot, mut fw) = rig();
        radio.send(&[Instruction::Strait(100)], ms(0)).unwrap();
        assert!(radio.take_tapped().is_empty(), "not tapped yet");
        radio.tap();
        radio.send(&[Instruction::Strait(200)], ms(10)).unwrap();
        serve(&robot, &mut fw, 10);
        robot.send_raw(Packet::message(Address::Debug, Address::Defender, "hi").to_line());
        robot.send_raw(b"noise\r\n".to_vec());
        radio.ingest(ms(20));
        // Nothing answers the next one: it is sent again.
        radio.send(&[Instruction::Strait(300)], ms(30)).unwrap();
        radio.transmit(ms(5_000));
        let kinds: Vec<LineKind> = radio.take_tapped().iter().map(|t| t.kind).collect();
        assert_eq!(
            kinds,
            [
                LineKind::Packet,
                // The acks of the packet sent before the tap, and of this one.
                LineKind::Ack,
                LineKind::Ack,
                LineKind::Debug,
                LineKind::Corrupted,
                LineKind::Packet,
                LineKind::Resend
            ]
        );
        assert!(radio.take_tapped().is_empty(), "taken");
    }

    #[test]
    fn through_heavy_faults_every_packet_runs_exactly_once() {
        let (radio, robot, mut fw) = rig();
        let faults = Faults {
            loss: 0.3,
            corruption: 0.05,
            duplication: 0.05,
            latency: ms(10),
            jitter: ms(10),
        };
        let mut radio = radio.with_faults(faults, faults, 99);
        let mut delivered = 0;
        let mut run = Vec::new();
        for i in 0..100u16 {
            let start = u64::from(i) * 20_000;
            radio.send(&[Instruction::Wait(i)], ms(start)).unwrap();
            let mut t = start;
            while radio.link().pending().is_some() && t < start + 9_500 {
                t += 1;
                radio.transmit(ms(t));
                serve(&robot, &mut fw, t as u32);
                while let Some(e) = fw.next_event() {
                    run.extend(e.ran().map(<[u8]>::to_vec));
                }
                delivered += radio
                    .ingest(ms(t))
                    .iter()
                    .filter(|e| matches!(e, RadioEvent::Delivered(_)))
                    .count();
            }
        }
        let expected: Vec<Vec<u8>> = (0..100u16)
            .map(|i| crate::protocol::abi::encode(&[Instruction::Wait(i)]))
            .collect();
        let s = radio.link().stats();
        assert_eq!(delivered + s.expired as usize, 100, "{s:?}");
        // Every packet the robot ran, it ran once and in order; all acked ones ran.
        assert!(run.windows(2).all(|w| w[0] != w[1]));
        let positions: Vec<_> = run
            .iter()
            .map(|p| expected.iter().position(|e| e == p).unwrap())
            .collect();
        assert!(positions.windows(2).all(|w| w[0] < w[1]), "{positions:?}");
        assert!(
            run.len() >= delivered,
            "{} run, {delivered} acked",
            run.len()
        );
        assert!(s.resent > 30, "faults made resends happen: {s:?}");
    }
}
