//! Link statistics per robot: counts, round-trip times, the robot's last words.

use std::time::Duration;

/// How many recent samples the time statistics keep.
pub const SAMPLES: usize = 1024;

/// A bounded window of durations with mean and percentiles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Samples {
    ring: Vec<Duration>,
    next: usize,
    /// Samples ever added.
    pub count: u64,
}

impl Samples {
    /// Add one sample, forgetting the oldest beyond [`SAMPLES`].
    pub fn add(&mut self, d: Duration) {
        if self.ring.len() < SAMPLES {
            self.ring.push(d);
        } else {
            self.ring[self.next] = d;
        }
        self.next = (self.next + 1) % SAMPLES;
        self.count += 1;
    }

    /// The mean of the window.
    pub fn mean(&self) -> Option<Duration> {
        let n = u32::try_from(self.ring.len()).ok().filter(|&n| n > 0)?;
        Some(self.ring.iter().sum::<Duration>() / n)
    }

    /// The `q` quantile (0 to 1) of the window, nearest rank.
    pub fn quantile(&self, q: f64) -> Option<Duration> {
        if self.ring.is_empty() {
            return None;
        }
        let mut sorted = self.ring.clone();
        sorted.sort_unstable();
        let rank = (q.clamp(0.0, 1.0) * sorted.len() as f64).ceil() as usize;
        Some(sorted[rank.clamp(1, sorted.len()) - 1])
    }

    /// The 99th percentile.
    pub fn p99(&self) -> Option<Duration> {
        self.quantile(0.99)
    }
}

/// What one robot's link has done.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinkStats {
    /// Packets sent for the first time.
    pub sent: u64,
    /// Retransmissions.
    pub resent: u64,
    /// Packets acknowledged.
    pub acknowledged: u64,
    /// Packets replaced by a newer one before their ack came.
    pub superseded: u64,
    /// Packets given up on after the expiry time.
    pub expired: u64,
    /// Acks that matched nothing pending (duplicates, late acks).
    pub stray_acks: u64,
    /// Lines from the robot that were not valid packets or acks.
    pub corrupted: u64,
    /// Deliberate repeats made different with a trailing `WAIT 0`.
    pub repeats_marked: u64,
    /// Times the device went away.
    pub disconnects: u64,
    /// Packets refused before sending: extension instructions for a robot
    /// whose profile does not run them.
    pub refused: u64,
    /// Round-trip times of packets acked after a single send (Karn's rule:
    /// a resent packet's ack cannot be matched to one send).
    pub rtt: Samples,
    /// Time from the first send to the ack, resends included.
    pub delivery: Samples,
    /// The robot's last debug message.
    pub last_debug: Option<String>,
    /// The robot's last error message.
    pub last_error: Option<String>,
}

impl LinkStats {
    /// Whether these statistics have moved on since `earlier`, a copy taken
    /// from the same link. A sample window changes only when a sample is
    /// added, so its count stands for it: the windows themselves (up to
    /// [`SAMPLES`] each) are not compared, which is what makes this cheap
    /// enough for every tick.
    pub fn moved_on_from(&self, earlier: &LinkStats) -> bool {
        let LinkStats {
            sent,
            resent,
            acknowledged,
            superseded,
            expired,
            stray_acks,
            corrupted,
            repeats_marked,
            disconnects,
            refused,
            rtt,
            delivery,
            last_debug,
            last_error,
        } = self;
        [
            (*sent, earlier.sent),
            (*resent, earlier.resent),
            (*acknowledged, earlier.acknowledged),
            (*superseded, earlier.superseded),
            (*expired, earlier.expired),
            (*stray_acks, earlier.stray_acks),
            (*corrupted, earlier.corrupted),
            (*repeats_marked, earlier.repeats_marked),
            (*disconnects, earlier.disconnects),
            (*refused, earlier.refused),
            (rtt.count, earlier.rtt.count),
            (delivery.count, earlier.delivery.count),
        ]
        .iter()
        .any(|(now, then)| now != then)
            || *last_debug != earlier.last_debug
            || *last_error != earlier.last_error
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    #[test]
    fn mean_and_p99() {
        let mut s = Samples::default();
        assert_eq!(s.mean(), None);
        assert_eq!(s.p99(), None);
        for i in 1..=100 {
            s.add(ms(i));
        }
        assert_eq!(s.mean(), Some(Duration::from_micros(50_500)));
        assert_eq!(s.p99(), Some(ms(99)));
        assert_eq!(s.quantile(1.0), Some(ms(100)));
        assert_eq!(s.quantile(0.0), Some(ms(1)));
    }

    #[test]
    fn statistics_move_on_with_any_count_sample_or_message() {
        let mut now = LinkStats::default();
        now.rtt.add(ms(5));
        let earlier = now.clone();
        assert!(!now.moved_on_from(&earlier));
        now.rtt.add(ms(5));
        assert!(now.moved_on_from(&earlier));
        let earlier = now.clone();
        now.stray_acks += 1;
        assert!(now.moved_on_from(&earlier));
        let earlier = now.clone();
        now.last_debug = Some("hello".into());
        assert!(now.moved_on_from(&earlier));
    }

    #[test]
    fn the_window_forgets_the_oldest() {
        let mut s = Samples::default();
        for _ in 0..SAMPLES {
            s.add(ms(1000));
        }
        for _ in 0..SAMPLES {
            s.add(ms(1));
        }
        assert_eq!(s.mean(), Some(ms(1)));
        assert_eq!(s.count, 2 * SAMPLES as u64);
    }
}
