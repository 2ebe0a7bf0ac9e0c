//! The link to one robot as a pure state machine: send, resend, ack, supersede.
//!
//! As the spec's section 3.1 says: the newest packet is pending until an
//! ack with its checksum comes back, resent after a randomised back-off
//! (100-1000 ms by default), and a newer packet supersedes it (only the
//! newest packet is ever resent). Time is passed in, never read.
//!
//! **Exactly once.** A lost ack makes the link resend a packet the robot has
//! already run. The robot therefore acknowledges but does not run again a
//! packet byte-identical to the last one it ran, within its repeat window
//! (10 s). So that a deliberate repeat of the same instructions still runs,
//! the link makes it differ: a payload equal to the previous packet's gets a
//! trailing `WAIT 0` (which does nothing). And so that a resend can never
//! outlive the robot's window, the link gives up on a packet still unacked
//! after `expire_after` (9 s), counting it as expired.

use std::time::Duration;

use super::CommsError;
use super::stats::LinkStats;
use crate::protocol::packet::MAX_ROBOT_PAYLOAD;
use crate::protocol::{Address, Checksum, Instruction, Packet, abi};

/// The payload of `WAIT 0`, appended to mark a deliberate repeat.
pub const REPEAT_MARK: [u8; 3] = [0x00, 0x00, 0x00];

/// Timing of the link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinkConfig {
    /// Shortest wait before a resend.
    pub backoff_min: Duration,
    /// Longest wait before a resend.
    pub backoff_max: Duration,
    /// Give up on a packet unacked this long after its first send; keep it
    /// below the robot's repeat window so a resend is never run twice.
    pub expire_after: Duration,
    /// Whether the robot's profile runs the extension instructions (MV,
    /// HOLD_SPIN, SPD_SET, ARC); without, a packet using one is refused.
    pub extensions: bool,
}

impl Default for LinkConfig {
    fn default() -> Self {
        LinkConfig {
            backoff_min: Duration::from_millis(100),
            backoff_max: Duration::from_millis(1000),
            expire_after: Duration::from_secs(9),
            extensions: false,
        }
    }
}

/// The packet waiting for its ack.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pending {
    /// The packet.
    pub packet: Packet,
    /// Its line, CR LF included.
    pub line: Vec<u8>,
    /// Its checksum, which the ack carries.
    pub checksum: Checksum,
    /// When it was first sent.
    pub first_sent: Duration,
    /// When it was last sent.
    pub last_sent: Duration,
    /// When it is due again.
    pub next_resend: Duration,
    /// How many times it was sent.
    pub sends: u32,
}

/// What an ack did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Delivered {
    /// The packet's checksum.
    pub checksum: Checksum,
    /// Time from the first send to the ack.
    pub delivery: Duration,
    /// Times it was sent.
    pub sends: u32,
}

/// The link from the computer to one robot.
#[derive(Debug, Clone)]
pub struct Link {
    target: Address,
    config: LinkConfig,
    rng: fastrand::Rng,
    pending: Option<Pending>,
    last_payload: Option<Vec<u8>>,
    stats: LinkStats,
}

impl Link {
    /// A link to `target` (`1` or `2`), back-offs drawn from `seed`.
    pub fn new(target: Address, config: LinkConfig, seed: u64) -> Link {
        Link {
            target,
            config,
            rng: fastrand::Rng::with_seed(seed),
            pending: None,
            last_payload: None,
            stats: LinkStats::default(),
        }
    }

    /// The robot this link talks to.
    pub fn target(&self) -> Address {
        self.target
    }

    /// Whether the robot runs the extension instructions.
    pub fn extensions(&self) -> bool {
        self.config.extensions
    }

    /// The packet waiting for its ack.
    pub fn pending(&self) -> Option<&Pending> {
        self.pending.as_ref()
    }

    /// What the link has done.
    pub fn stats(&self) -> &LinkStats {
        &self.stats
    }

    /// Mutable statistics, for the layer that reads the robot's lines.
    pub fn stats_mut(&mut self) -> &mut LinkStats {
        &mut self.stats
    }

    /// Send new instructions, superseding any pending packet; returns the
    /// line to write now.
    pub fn send(
        &mut self,
        instructions: &[Instruction],
        now: Duration,
    ) -> Result<Vec<u8>, CommsError> {
        if instructions.is_empty() {
            return Err(CommsError::NoInstructions);
        }
        if !self.config.extensions
            && let Some(i) = instructions.iter().find(|i| i.is_extension())
        {
            self.stats.refused += 1;
            return Err(CommsError::Unsupported {
                robot: self.target,
                instruction: i.name(),
            });
        }
        let mut payload = abi::encode(instructions);
        if payload.len() > MAX_ROBOT_PAYLOAD {
            return Err(CommsError::TooLong {
                len: payload.len(),
                max: MAX_ROBOT_PAYLOAD,
            });
        }
        if self.last_payload.as_deref() == Some(payload.as_slice()) {
            if payload.len() + REPEAT_MARK.len() <= MAX_ROBOT_PAYLOAD {
                payload.extend_from_slice(&REPEAT_MARK);
                self.stats.repeats_marked += 1;
            } else {
                tracing::warn!(
                    "robot {}: an identical repeat of a {}-byte packet has no room for WAIT 0; \
                     the robot will take it for a resend",
                    self.target,
                    payload.len()
                );
            }
        }
        if self.pending.take().is_some() {
            self.stats.superseded += 1;
        }
        let packet = Packet::new(self.target, Address::Computer, payload.clone());
        let line = packet.to_line();
        let checksum = crate::protocol::packet::checksum_of_line(&line);
        self.last_payload = Some(payload);
        self.stats.sent += 1;
        self.pending = Some(Pending {
            packet,
            line: line.clone(),
            checksum,
            first_sent: now,
            last_sent: now,
            next_resend: now + self.backoff(),
            sends: 1,
        });
        Ok(line)
    }

    fn backoff(&mut self) -> Duration {
        let (lo, hi) = (
            self.config.backoff_min,
            self.config.backoff_max.max(self.config.backoff_min),
        );
        let span = (hi - lo).as_micros() as u64;
        lo + Duration::from_micros(self.rng.u64(0..=span))
    }

    /// A resend that is due at `now`, if any; gives up on an expired packet.
    pub fn poll(&mut self, now: Duration) -> Option<Vec<u8>> {
        let pending = self.pending.as_ref()?;
        if now.saturating_sub(pending.first_sent) >= self.config.expire_after {
            tracing::warn!(
                "robot {}: gave up on packet {} after {} sends in {:.1} s",
                self.target,
                pending.checksum,
                pending.sends,
                now.saturating_sub(pending.first_sent).as_secs_f64()
            );
            self.pending = None;
            self.stats.expired += 1;
            return None;
        }
        if now < pending.next_resend {
            return None;
        }
        self.resend(now)
    }

    /// Resend the pending packet now (e.g. when the device is back).
    pub fn resend(&mut self, now: Duration) -> Option<Vec<u8>> {
        let next = now + self.backoff();
        let pending = self.pending.as_mut()?;
        pending.sends += 1;
        pending.last_sent = now;
        pending.next_resend = next;
        self.stats.resent += 1;
        Some(pending.line.clone())
    }

    /// An ack with `checksum` arrived at `now`.
    pub fn on_ack(&mut self, checksum: Checksum, now: Duration) -> Option<Delivered> {
        match &self.pending {
            Some(p) if p.checksum == checksum => {
                let delivered = Delivered {
                    checksum,
                    delivery: now.saturating_sub(p.first_sent),
                    sends: p.sends,
                };
                if p.sends == 1 {
                    self.stats.rtt.add(now.saturating_sub(p.last_sent));
                }
                self.stats.delivery.add(delivered.delivery);
                self.stats.acknowledged += 1;
                self.pending = None;
                Some(delivered)
            }
            _ => {
                self.stats.stray_acks += 1;
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::{Message, decode};

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    fn link() -> Link {
        Link::new(Address::Defender, LinkConfig::default(), 7)
    }

    fn payload_of(line: &[u8]) -> Vec<u8> {
        let Ok(Message::Data(p)) = decode(&line[..line.len() - 2]) else {
            panic!("not a packet")
        };
        p.payload
    }

    #[test]
    fn the_newest_packet_waits_for_its_ack() {
        let mut l = link();
        let line = l.send(&[Instruction::Strait(200)], ms(0)).unwrap();
        assert_eq!(payload_of(&line), vec![0x02, 0xc8, 0x00]);
        let sum = l.pending().unwrap().checksum;
        assert_eq!(
            l.on_ack(sum, ms(30)),
            Some(Delivered {
                checksum: sum,
                delivery: ms(30),
                sends: 1
            })
        );
        assert!(l.pending().is_none());
        assert_eq!(l.stats().rtt.mean(), Some(ms(30)));
        assert_eq!(
            l.on_ack(sum, ms(40)),
            None,
            "a duplicate ack matches nothing"
        );
        assert_eq!(l.stats().stray_acks, 1);
    }

    #[test]
    fn resends_come_after_a_random_backoff_between_the_bounds() {
        let mut l = link();
        l.send(&[Instruction::Wait(1)], ms(0)).unwrap();
        let mut t = ms(0);
        let mut gaps = Vec::new();
        let mut last = ms(0);
        while gaps.len() < 50 {
            t += ms(1);
            if l.poll(t).is_some() {
                gaps.push(t - last);
                last = t;
            }
            if t > ms(8000) {
                break;
            }
        }
        assert!(gaps.len() >= 8, "{gaps:?}");
        assert!(
            gaps.iter().all(|g| *g >= ms(100) && *g <= ms(1001)),
            "{gaps:?}"
        );
        let distinct: std::collections::BTreeSet<_> = gaps.iter().collect();
        assert!(distinct.len() > gaps.len() / 2, "randomised: {gaps:?}");
    }

    #[test]
    fn a_newer_packet_supersedes_and_only_it_is_resent() {
        let mut l = link();
        l.send(&[Instruction::Wait(1)], ms(0)).unwrap();
        let first = l.pending().unwrap().checksum;
        let newer = l.send(&[Instruction::Wait(2)], ms(50)).unwrap();
        assert_eq!(l.stats().superseded, 1);
        assert_eq!(
            l.on_ack(first, ms(60)),
            None,
            "the old ack no longer counts"
        );
        let resend = l.poll(ms(50 + 1001)).unwrap();
        assert_eq!(resend, newer);
    }

    #[test]
    fn a_deliberate_repeat_is_made_different() {
        let mut l = link();
        let a = l.send(&[Instruction::Strait(200)], ms(0)).unwrap();
        let sum = l.pending().unwrap().checksum;
        l.on_ack(sum, ms(10));
        let b = l.send(&[Instruction::Strait(200)], ms(20)).unwrap();
        assert_ne!(a, b);
        assert_eq!(payload_of(&b), vec![0x02, 0xc8, 0x00, 0x00, 0x00, 0x00]);
        // A third repeat differs from the second, so it goes unmarked.
        let c = l.send(&[Instruction::Strait(200)], ms(30)).unwrap();
        assert_eq!(c, a);
        assert_eq!(l.stats().repeats_marked, 1);
    }

    #[test]
    fn a_packet_is_given_up_before_the_robots_window_ends() {
        let mut l = link();
        l.send(&[Instruction::Wait(1)], ms(0)).unwrap();
        let mut t = ms(0);
        while l.pending().is_some() {
            t += ms(10);
            l.poll(t);
        }
        assert_eq!(t, ms(9000));
        assert_eq!(l.stats().expired, 1);
    }

    #[test]
    fn bad_requests_are_refused() {
        let mut l = link();
        assert!(matches!(
            l.send(&[], ms(0)),
            Err(CommsError::NoInstructions)
        ));
        let too_many = [Instruction::Wait(1); 15];
        assert!(matches!(
            l.send(&too_many, ms(0)),
            Err(CommsError::TooLong { len: 45, .. })
        ));
        assert!(l.pending().is_none());
    }

    #[test]
    fn an_extension_is_refused_before_it_goes_on_air_unless_the_robot_runs_it() {
        let mv = [Instruction::SpdSet(100), Instruction::Strait(50)];
        let mut spec = Link::new(Address::Attacker, LinkConfig::default(), 1);
        let err = spec.send(&mv, Duration::ZERO).unwrap_err();
        assert!(matches!(
            err,
            CommsError::Unsupported {
                instruction: "SPD_SET",
                ..
            }
        ));
        assert!(err.to_string().contains("robot 2"), "{err}");
        assert!(spec.pending().is_none());
        assert_eq!((spec.stats().sent, spec.stats().refused), (0, 1));
        let config = LinkConfig {
            extensions: true,
            ..LinkConfig::default()
        };
        let mut fin = Link::new(Address::Attacker, config, 1);
        assert!(fin.send(&mv, Duration::ZERO).is_ok());
    }

    #[test]
    fn karn_rtt_ignores_resent_packets() {
        let mut l = link();
        l.send(&[Instruction::Wait(1)], ms(0)).unwrap();
        l.resend(ms(200));
        let sum = l.pending().unwrap().checksum;
        let d = l.on_ack(sum, ms(230)).unwrap();
        assert_eq!((d.delivery, d.sends), (ms(230), 2));
        assert_eq!(l.stats().rtt.count, 0);
        assert_eq!(l.stats().delivery.mean(), Some(ms(230)));
    }
}
