//! Logging set-up: the spec's `-l` level list and `-z` purple output, on tracing.
//!
//! The original took a list of levels to show (`-l info,error` shows info
//! and error lines only), so the filter here enables exactly the listed
//! levels rather than a minimum. Log lines go to standard error; with
//! `visible` each line is wrapped in the ANSI colour purple (magenta).

use std::io::{self, Write};
use std::sync::atomic::{AtomicU8, Ordering};

use tracing::{Level, Metadata};
use tracing_subscriber::filter::filter_fn;
use tracing_subscriber::fmt::MakeWriter;
use tracing_subscriber::prelude::*;

/// The levels shown when `-l` is not given.
pub const DEFAULT_LEVELS: [Level; 3] = [Level::INFO, Level::WARN, Level::ERROR];

/// The ANSI escape that starts purple text.
pub const PURPLE: &[u8] = b"\x1b[35m";
/// The ANSI escape that ends coloured text.
pub const RESET: &[u8] = b"\x1b[0m";

/// Whether an event at `level` is shown with the given level list.
pub fn shows(levels: &[Level], level: &Level) -> bool {
    levels.contains(level)
}

/// The levels shown now, one bit each (see [`bit`]); the operator's `log`
/// command changes them while a run goes on.
static SHOWN: AtomicU8 = AtomicU8::new(0b1110);

fn bit(level: &Level) -> u8 {
    match *level {
        Level::ERROR => 1 << 3,
        Level::WARN => 1 << 2,
        Level::INFO => 1 << 1,
        Level::DEBUG => 1,
        _ => 1 << 4,
    }
}

/// Show exactly `levels` from now on.
pub fn set_levels(levels: &[Level]) {
    SHOWN.store(
        levels.iter().map(bit).fold(0, |m, b| m | b),
        Ordering::Relaxed,
    );
}

/// Install the global subscriber showing `levels`. Calling it twice keeps
/// the first subscriber (the levels still change).
pub fn init(levels: &[Level], visible: bool) {
    set_levels(levels);
    let filter =
        filter_fn(|meta: &Metadata<'_>| SHOWN.load(Ordering::Relaxed) & bit(meta.level()) != 0);
    let layer = tracing_subscriber::fmt::layer()
        .with_ansi(false)
        .with_target(false)
        .with_writer(Stderr { visible });
    let _ = tracing_subscriber::registry()
        .with(layer.with_filter(filter))
        .with(crate::record::logs::KeepLayer)
        .try_init();
}

/// Makes writers to standard error, purple or plain.
#[derive(Debug, Clone, Copy)]
struct Stderr {
    visible: bool,
}

impl<'a> MakeWriter<'a> for Stderr {
    type Writer = Tint<io::StderrLock<'static>>;

    fn make_writer(&'a self) -> Self::Writer {
        Tint::new(io::stderr().lock(), self.visible)
    }
}

/// A writer that wraps every line it is given in purple when asked to.
/// The fmt layer writes one whole event per `write` call.
#[derive(Debug)]
pub struct Tint<W> {
    inner: W,
    visible: bool,
}

impl<W: Write> Tint<W> {
    /// Wrap `inner`; `visible` turns the colour on.
    pub fn new(inner: W, visible: bool) -> Tint<W> {
        Tint { inner, visible }
    }
}

impl<W: Write> Write for Tint<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if !self.visible {
            return self.inner.write(buf);
        }
        for line in buf.split_inclusive(|&b| b == b'\n') {
            let (text, newline) = match line.strip_suffix(b"\n") {
                Some(text) => (text, true),
                None => (line, false),
            };
            self.inner.write_all(PURPLE)?;
            self.inner.write_all(text)?;
            self.inner.write_all(RESET)?;
            if newline {
                self.inner.write_all(b"\n")?;
            }
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

/// Rate limits one repeated warning: the first time it is said at once,
/// later times at most once every `every` seconds, with the count of the
/// ones held back in between. Time is whatever clock the caller keeps, in
/// seconds, so tests drive it by hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Throttle {
    every: f64,
    last: Option<f64>,
    held: u64,
}

/// What [`Throttle::note`] says to do with one occurrence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Say {
    /// Log it: the first occurrence.
    First,
    /// Log it, with how many more happened since the last line.
    Again {
        /// Occurrences held back since the last line, this one included.
        times: u64,
    },
    /// Hold it back.
    Quiet,
}

impl Throttle {
    /// A throttle saying one line every `every` seconds at most.
    pub const fn new(every: f64) -> Throttle {
        Throttle {
            every,
            last: None,
            held: 0,
        }
    }

    /// One occurrence at `now`.
    pub fn note(&mut self, now: f64) -> Say {
        match self.last {
            None => {
                self.last = Some(now);
                Say::First
            }
            Some(last) if now - last >= self.every => {
                let times = self.held + 1;
                self.last = Some(now);
                self.held = 0;
                Say::Again { times }
            }
            Some(_) => {
                self.held += 1;
                Say::Quiet
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exactly_the_listed_levels_are_shown() {
        let levels = [Level::DEBUG, Level::ERROR];
        assert!(shows(&levels, &Level::DEBUG));
        assert!(shows(&levels, &Level::ERROR));
        assert!(!shows(&levels, &Level::INFO));
        assert!(!shows(&levels, &Level::WARN));
        assert!(!shows(&DEFAULT_LEVELS, &Level::DEBUG));
    }

    #[test]
    fn visible_wraps_each_line_in_purple() {
        let mut out = Vec::new();
        Tint::new(&mut out, true).write_all(b"one\ntwo\n").unwrap();
        assert_eq!(out, b"\x1b[35mone\x1b[0m\n\x1b[35mtwo\x1b[0m\n");
    }

    #[test]
    fn plain_output_is_untouched() {
        let mut out = Vec::new();
        Tint::new(&mut out, false).write_all(b"one\n").unwrap();
        assert_eq!(out, b"one\n");
    }

    #[test]
    fn a_throttle_says_once_then_a_count_every_few_seconds() {
        let mut t = Throttle::new(5.0);
        assert_eq!(t.note(0.0), Say::First);
        for i in 1..100 {
            assert_eq!(t.note(f64::from(i) * 0.04), Say::Quiet);
        }
        assert_eq!(t.note(5.0), Say::Again { times: 100 });
        assert_eq!(t.note(5.1), Say::Quiet);
        assert_eq!(t.note(30.0), Say::Again { times: 2 });
    }
}
