//! A seeded fault injector for one direction of a radio link.
//!
//! Lines pushed in come out later, or never: each may be lost, have one
//! byte corrupted, be duplicated, and is delayed by a fixed latency plus
//! random jitter. Order is kept, as on a serial line. Used by tests and the
//! simulator; time is passed in.

use std::collections::VecDeque;
use std::time::Duration;

/// What goes wrong in one direction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Faults {
    /// Probability a line is lost.
    pub loss: f64,
    /// Probability one byte of a line is changed.
    pub corruption: f64,
    /// Probability a line arrives twice.
    pub duplication: f64,
    /// Delay of every line.
    pub latency: Duration,
    /// Extra random delay, up to this much (order is still kept).
    pub jitter: Duration,
}

impl Faults {
    /// No faults at all.
    pub const NONE: Faults = Faults {
        loss: 0.0,
        corruption: 0.0,
        duplication: 0.0,
        latency: Duration::ZERO,
        jitter: Duration::ZERO,
    };
}

/// Counts of what the injector did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FaultCounts {
    /// Lines pushed in.
    pub lines: u64,
    /// Lines dropped.
    pub lost: u64,
    /// Lines corrupted.
    pub corrupted: u64,
    /// Lines duplicated.
    pub duplicated: u64,
}

/// One direction of a faulty link.
#[derive(Debug, Clone)]
pub struct FaultInjector {
    faults: Faults,
    rng: fastrand::Rng,
    queue: VecDeque<(Duration, Vec<u8>)>,
    counts: FaultCounts,
}

impl FaultInjector {
    /// An injector drawing its dice from `seed`.
    pub fn new(faults: Faults, seed: u64) -> FaultInjector {
        FaultInjector {
            faults,
            rng: fastrand::Rng::with_seed(seed),
            queue: VecDeque::new(),
            counts: FaultCounts::default(),
        }
    }

    /// What it has done so far.
    pub fn counts(&self) -> FaultCounts {
        self.counts
    }

    /// A line enters at `now`.
    pub fn push(&mut self, line: &[u8], now: Duration) {
        self.counts.lines += 1;
        if self.rng.f64() < self.faults.loss {
            self.counts.lost += 1;
            return;
        }
        let mut line = line.to_vec();
        if self.rng.f64() < self.faults.corruption {
            self.corrupt(&mut line);
        }
        let jitter = self.faults.jitter.as_micros() as u64;
        let due = now + self.faults.latency + Duration::from_micros(self.rng.u64(0..=jitter));
        // Never before the line ahead of it: a serial line keeps order.
        let due = self.queue.back().map_or(due, |(last, _)| due.max(*last));
        if self.rng.f64() < self.faults.duplication {
            self.counts.duplicated += 1;
            self.queue.push_back((due, line.clone()));
        }
        self.queue.push_back((due, line));
    }

    /// Change one byte that is not part of the line terminator to another
    /// printable character, so the line stays one line.
    fn corrupt(&mut self, line: &mut [u8]) {
        let content = line
            .iter()
            .take_while(|&&b| b != b'\r' && b != b'\n')
            .count();
        if content == 0 {
            return;
        }
        let at = self.rng.usize(0..content);
        let old = line[at];
        let mut new = old;
        while new == old {
            new = self.rng.u8(b'!'..=b'~');
        }
        line[at] = new;
        self.counts.corrupted += 1;
    }

    /// The next line due by `now`, if any.
    pub fn pop(&mut self, now: Duration) -> Option<Vec<u8>> {
        match self.queue.front() {
            Some((due, _)) if *due <= now => self.queue.pop_front().map(|(_, l)| l),
            _ => None,
        }
    }

    /// Lines still in flight.
    pub fn in_flight(&self) -> usize {
        self.queue.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    fn drain(f: &mut FaultInjector, now: Duration) -> Vec<Vec<u8>> {
        std::iter::from_fn(|| f.pop(now)).collect()
    }

    #[test]
    fn no_faults_is_a_wire() {
        let mut f = FaultInjector::new(Faults::NONE, 1);
        f.push(b"a\r\n", ms(0));
        f.push(b"b\r\n", ms(0));
        assert_eq!(
            drain(&mut f, ms(0)),
            vec![b"a\r\n".to_vec(), b"b\r\n".to_vec()]
        );
    }

    #[test]
    fn rates_are_close_to_the_configured_ones() {
        let faults = Faults {
            loss: 0.3,
            corruption: 0.05,
            duplication: 0.05,
            ..Faults::NONE
        };
        let mut f = FaultInjector::new(faults, 42);
        for _ in 0..10_000 {
            f.push(b"1cBg08\r\n", ms(0));
        }
        let c = f.counts();
        assert!((2800..3200).contains(&c.lost), "{c:?}");
        assert!((250..450).contains(&c.corrupted), "{c:?}");
        assert!((250..450).contains(&c.duplicated), "{c:?}");
        let out = drain(&mut f, ms(0));
        assert_eq!(out.len() as u64, 10_000 - c.lost + c.duplicated);
        let changed = out.iter().filter(|l| l.as_slice() != b"1cBg08\r\n").count() as u64;
        assert!(
            changed >= c.corrupted,
            "duplicates of a corrupted line count twice"
        );
        assert!(out.iter().all(|l| l.ends_with(b"\r\n") && l.len() == 8));
    }

    #[test]
    fn latency_and_jitter_delay_but_keep_order() {
        let faults = Faults {
            latency: ms(30),
            jitter: ms(20),
            ..Faults::NONE
        };
        let mut f = FaultInjector::new(faults, 3);
        for i in 0..50u8 {
            f.push(&[i], ms(u64::from(i)));
        }
        assert!(f.pop(ms(29)).is_none());
        let out = drain(&mut f, ms(200));
        assert_eq!(out, (0..50u8).map(|i| vec![i]).collect::<Vec<_>>());
    }

    #[test]
    fn the_same_seed_gives_the_same_faults() {
        let faults = Faults {
            loss: 0.5,
            corruption: 0.5,
            ..Faults::NONE
        };
        let run = |seed| {
            let mut f = FaultInjector::new(faults, seed);
            for _ in 0..100 {
                f.push(b"2cAjj/VA\r\n", ms(0));
            }
            drain(&mut f, ms(0))
        };
        assert_eq!(run(9), run(9));
        assert_ne!(run(9), run(10));
    }
}
