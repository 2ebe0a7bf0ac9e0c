//! Splitting a serial byte stream into lines, whatever the stream holds.
//!
//! Lines end with `\n` or `\r\n`; the terminator is removed. Empty lines are
//! skipped. The buffer is fixed (`N` bytes, no heap). A line longer than the bound is reported once as
//! [`Frame::Overflow`] and discarded up to its newline, so the next packet
//! arrives intact. Any byte value is accepted; judging the content is the
//! packet parser's job.

/// What the splitter yields.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Frame<const N: usize = DEFAULT_MAX_LINE> {
    /// A complete line without its terminator.
    Line(heapless::Vec<u8, N>),
    /// A line that exceeded the bound; its `len` bytes (terminator not
    /// counted) were discarded.
    Overflow {
        /// How many bytes the discarded line had.
        len: usize,
    },
}

/// The default bound on a line from a robot or the RF stick.
pub const DEFAULT_MAX_LINE: usize = 256;

/// A line splitter with a fixed buffer of `N` bytes (no heap), so the
/// robot's 60-byte receive buffer and the PC's 256-byte one are the same code.
#[derive(Debug, Clone)]
pub struct LineSplitter<const N: usize = DEFAULT_MAX_LINE> {
    buf: heapless::Vec<u8, N>,
    max: usize,
    /// A `\r` held back until we know whether a `\n` follows it.
    cr: bool,
    /// Bytes of the current over-long line, while discarding it.
    discarding: Option<usize>,
}

impl<const N: usize> Default for LineSplitter<N> {
    fn default() -> Self {
        LineSplitter::with_max(N)
    }
}

impl<const N: usize> LineSplitter<N> {
    /// A splitter that keeps at most `max` bytes of a line (at most `N`; the
    /// terminator, `\r\n` or `\n`, is not counted).
    pub fn with_max(max: usize) -> Self {
        LineSplitter {
            buf: heapless::Vec::new(),
            max: max.min(N),
            cr: false,
            discarding: None,
        }
    }

    /// Feed one byte; returns a frame when a line ends.
    pub fn push(&mut self, byte: u8) -> Option<Frame<N>> {
        if byte == b'\n' {
            self.cr = false;
            if let Some(len) = self.discarding.take() {
                return Some(Frame::Overflow { len });
            }
            if self.buf.is_empty() {
                return None;
            }
            return Some(Frame::Line(core::mem::take(&mut self.buf)));
        }
        if core::mem::replace(&mut self.cr, byte == b'\r') {
            self.keep(b'\r');
        }
        if byte != b'\r' {
            self.keep(byte);
        }
        None
    }

    /// Add a content byte, or count it when the line is already too long.
    fn keep(&mut self, byte: u8) {
        if let Some(len) = self.discarding.as_mut() {
            *len += 1;
        } else if self.buf.len() < self.max {
            // Room was checked: max <= N.
            let _ = self.buf.push(byte);
        } else {
            self.discarding = Some(self.buf.len() + 1);
            self.buf.clear();
        }
    }

    /// Feed a chunk of bytes, yielding the frames it completes (lazily: the
    /// bytes are fed as the iterator is driven).
    pub fn push_all<'a>(&'a mut self, bytes: &'a [u8]) -> impl Iterator<Item = Frame<N>> + 'a {
        bytes.iter().filter_map(|&b| self.push(b))
    }

    /// Bytes of an unfinished line held so far.
    pub fn pending(&self) -> usize {
        self.buf.len() + self.discarding.unwrap_or(0) + usize::from(self.cr)
    }

    /// Drop any unfinished line, e.g. after the serial port was reopened.
    pub fn reset(&mut self) {
        self.buf.clear();
        self.cr = false;
        self.discarding = None;
    }
}

/// A line without its trailing CR LF or LF, if it has one (a line given
/// on a command line, say).
pub fn strip_terminator(line: &[u8]) -> &[u8] {
    line.strip_suffix(b"\n")
        .map(|l| l.strip_suffix(b"\r").unwrap_or(l))
        .unwrap_or(line)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::{vec, vec::Vec};

    /// What a splitter yields for `bytes`, collected.
    trait All<const N: usize> {
        fn all(&mut self, bytes: &[u8]) -> Vec<Frame<N>>;
    }

    impl<const N: usize> All<N> for LineSplitter<N> {
        fn all(&mut self, bytes: &[u8]) -> Vec<Frame<N>> {
            self.push_all(bytes).collect()
        }
    }

    fn line<const N: usize>(s: &str) -> Frame<N> {
        Frame::Line(heapless::Vec::from_slice(s.as_bytes()).unwrap())
    }

    #[test]
    fn strip_terminator_takes_one_cr_lf_or_lf() {
        assert_eq!(strip_terminator(b"1cBg08\r\n"), b"1cBg08");
        assert_eq!(strip_terminator(b"1cBg08\n"), b"1cBg08");
        assert_eq!(strip_terminator(b"1cBg08\r"), b"1cBg08\r");
        assert_eq!(strip_terminator(b"a\n\n"), b"a\n");
    }

    #[test]
    fn splits_on_lf_and_crlf() {
        let mut s = LineSplitter::<256>::default();
        assert_eq!(
            s.all(b"c$08\r\n1cBg08\nabc"),
            vec![line("c$08"), line("1cBg08")]
        );
        assert_eq!(s.pending(), 3);
        assert_eq!(s.all(b"\r\n"), vec![line("abc")]);
    }

    #[test]
    fn skips_empty_lines_and_keeps_inner_cr() {
        let mut s = LineSplitter::<256>::default();
        assert_eq!(s.all(b"\n\r\n\r\r\na\rb\n"), vec![line("\r"), line("a\rb")]);
    }

    #[test]
    fn overflow_is_reported_once_and_the_next_line_survives() {
        let mut s = LineSplitter::<4>::default();
        assert_eq!(s.all(b"abcd\r\n"), vec![line("abcd")]);
        assert_eq!(
            s.all(b"abcdefgh\r\nc$08\r\n"),
            vec![Frame::Overflow { len: 8 }, line("c$08")]
        );
    }

    #[test]
    fn buffer_stays_bounded_under_garbage() {
        let mut s = LineSplitter::<256>::with_max(8);
        for _ in 0..10_000 {
            s.push(0xAA);
        }
        assert!(s.buf.len() <= 8);
        assert_eq!(s.push(b'\n'), Some(Frame::Overflow { len: 10_000 }));
    }

    #[test]
    fn reset_drops_a_partial_line() {
        let mut s = LineSplitter::<256>::default();
        s.all(b"1cB");
        s.reset();
        assert_eq!(s.all(b"g08\n"), vec![line("g08")]);
    }
}
