//! Splitting a serial byte stream into lines, whatever the stream holds.
//!
//! Lines end with `\n` or `\r\n`; the terminator is removed. Empty lines are
//! skipped. A line longer than the bound is reported once as
//! [`Frame::Overflow`] and discarded up to its newline, so the next packet
//! arrives intact. Any byte value is accepted; judging the content is the
//! packet parser's job.

/// What the splitter yields.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Frame {
    /// A complete line without its terminator.
    Line(Vec<u8>),
    /// A line that exceeded the bound; `len` bytes were discarded, counting
    /// up to but not including its newline.
    Overflow {
        /// How many bytes the discarded line had.
        len: usize,
    },
}

/// The default bound on a line from a robot or the RF stick.
pub const DEFAULT_MAX_LINE: usize = 256;

/// A line splitter with a bounded buffer.
#[derive(Debug, Clone)]
pub struct LineSplitter {
    buf: Vec<u8>,
    max: usize,
    /// Bytes of the current over-long line, while discarding it.
    discarding: Option<usize>,
}

impl Default for LineSplitter {
    fn default() -> Self {
        LineSplitter::new(DEFAULT_MAX_LINE)
    }
}

impl LineSplitter {
    /// A splitter that keeps at most `max` bytes of a line (its terminator
    /// not counted; a `\r` before the `\n` does not count either).
    pub fn new(max: usize) -> LineSplitter {
        LineSplitter {
            buf: Vec::with_capacity(max.min(4096) + 1),
            max,
            discarding: None,
        }
    }

    /// Feed one byte; returns a frame when a line ends.
    pub fn push(&mut self, byte: u8) -> Option<Frame> {
        if byte == b'\n' {
            if let Some(len) = self.discarding.take() {
                self.buf.clear();
                return Some(Frame::Overflow { len });
            }
            if self.buf.last() == Some(&b'\r') {
                self.buf.pop();
            }
            if self.buf.is_empty() {
                return None;
            }
            return Some(Frame::Line(std::mem::take(&mut self.buf)));
        }
        if let Some(len) = self.discarding.as_mut() {
            *len += 1;
            return None;
        }
        self.buf.push(byte);
        // One byte of slack for a `\r` that may still turn out to end the line.
        let content = self.buf.len() - usize::from(byte == b'\r');
        if content > self.max {
            self.discarding = Some(self.buf.len());
            self.buf.clear();
        }
        None
    }

    /// Feed a chunk of bytes, collecting the frames it completes.
    pub fn push_all(&mut self, bytes: &[u8]) -> Vec<Frame> {
        bytes.iter().filter_map(|&b| self.push(b)).collect()
    }

    /// Bytes of an unfinished line held so far.
    pub fn pending(&self) -> usize {
        self.buf.len() + self.discarding.unwrap_or(0)
    }

    /// Drop any unfinished line, e.g. after the serial port was reopened.
    pub fn reset(&mut self) {
        self.buf.clear();
        self.discarding = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(s: &str) -> Frame {
        Frame::Line(s.as_bytes().to_vec())
    }

    #[test]
    fn splits_on_lf_and_crlf() {
        let mut s = LineSplitter::default();
        assert_eq!(
            s.push_all(b"c$08\r\n1cBg08\nabc"),
            vec![line("c$08"), line("1cBg08")]
        );
        assert_eq!(s.pending(), 3);
        assert_eq!(s.push_all(b"\r\n"), vec![line("abc")]);
    }

    #[test]
    fn skips_empty_lines_and_keeps_inner_cr() {
        let mut s = LineSplitter::default();
        assert_eq!(
            s.push_all(b"\n\r\n\r\r\na\rb\n"),
            vec![line("\r"), line("a\rb")]
        );
    }

    #[test]
    fn overflow_is_reported_once_and_the_next_line_survives() {
        let mut s = LineSplitter::new(4);
        assert_eq!(s.push_all(b"abcd\r\n"), vec![line("abcd")]);
        assert_eq!(
            s.push_all(b"abcdefgh\r\nc$08\r\n"),
            vec![Frame::Overflow { len: 9 }, line("c$08")]
        );
    }

    #[test]
    fn buffer_stays_bounded_under_garbage() {
        let mut s = LineSplitter::new(8);
        for _ in 0..10_000 {
            s.push(0xAA);
        }
        assert!(s.buf.capacity() <= 4096);
        assert!(s.buf.len() <= 9);
        assert_eq!(s.push(b'\n'), Some(Frame::Overflow { len: 10_000 }));
    }

    #[test]
    fn reset_drops_a_partial_line() {
        let mut s = LineSplitter::default();
        s.push_all(b"1cB");
        s.reset();
        assert_eq!(s.push_all(b"g08\n"), vec![line("g08")]);
    }
}
