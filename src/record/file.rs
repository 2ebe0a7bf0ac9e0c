//! The recording file: an MCAP writer that ends a chunk every second, and stops with one warning when the disk does.
//!
//! Why it works as it does:
//! - **A chunk a second.** MCAP's writer holds messages in a chunk until the
//!   chunk is full; a process killed with SIGKILL loses the chunk it holds.
//!   [`Recording::tick`] ends the chunk and flushes the file once a second of
//!   wall time has passed, so a killed run leaves every message but those of
//!   its last second, readable by any MCAP reader (it reads records up to
//!   the first incomplete one).
//! - **Checked at the start.** [`Recording::create`] writes MCAP's magic
//!   through to the file before anything else: a path that cannot be
//!   written is an error before the match starts, not a warning after it.
//!   The first chunk ends with the first second, not before: a chunk with
//!   no message in it has no message index, and Lichtblick refuses a file
//!   that has one.
//! - **A full disk stops the recording, not the match.** The first write
//!   that fails logs one warning naming the file and the error, and the
//!   recording stops there: every later write is a no-op. What was flushed
//!   before stays readable.
//!
//! The writer is generic over its output, so the failure rule is tested
//! with an output that fails after so many bytes.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::channels::Topic;

/// Why a recording could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be created or written.
    #[error("cannot record to {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The MCAP writer refused.
    #[error("cannot record to {path}: {}", cause(source))]
    Mcap {
        /// The file.
        path: PathBuf,
        /// Why.
        source: mcap::McapError,
    },
}

/// How often a chunk is ended and flushed, at least.
pub const FLUSH_EVERY: Duration = Duration::from_secs(1);

/// An MCAP recording in progress.
pub struct Recording<W: Write + Seek> {
    writer: Option<mcap::Writer<W>>,
    path: PathBuf,
    channels: BTreeMap<Topic, u16>,
    sequence: u32,
    flushed: Instant,
    written: u64,
    /// Messages written since the chunk last ended.
    pending: bool,
    failed: Option<String>,
}

impl<W: Write + Seek> std::fmt::Debug for Recording<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recording")
            .field("path", &self.path)
            .field("written", &self.written)
            .field("failed", &self.failed)
            .finish()
    }
}

impl Recording<BufWriter<File>> {
    /// Create `path` (replacing it) and write the start of a recording:
    /// every channel of [`Topic::ALL`] and `metadata` (name, then pairs).
    pub fn create(
        path: &Path,
        metadata: &[(&str, BTreeMap<String, String>)],
    ) -> Result<Recording<BufWriter<File>>, RecordError> {
        let file = File::create(path).map_err(|source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Recording::new(BufWriter::new(file), path, metadata)
    }
}

impl<W: Write + Seek> Recording<W> {
    /// Start a recording on `out`, named `path` in messages.
    pub fn new(
        mut out: W,
        path: &Path,
        metadata: &[(&str, BTreeMap<String, String>)],
    ) -> Result<Recording<W>, RecordError> {
        let mcap_error = |source| RecordError::Mcap {
            path: path.to_path_buf(),
            source,
        };
        // Can it be written? The magic goes through to the file, then the
        // writer writes it again over itself.
        let probe = |out: &mut W| -> std::io::Result<()> {
            out.write_all(mcap::MAGIC)?;
            out.flush()?;
            out.rewind()
        };
        probe(&mut out).map_err(|source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut writer = mcap::WriteOptions::new()
            .profile("")
            .library(concat!("crab ", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            // On the recording thread alone: zstd's own workers (one per
            // core by default) would take the control tick's core.
            .compression_threads(0)
            // zstd's fastest level: a third less work than its default
            // (3), for files about 10% larger.
            .compression_level(1)
            // Chunks end on the clock (`tick`), or at 4 MiB.
            .chunk_size(Some(4 << 20))
            .create(out)
            .map_err(mcap_error)?;
        // The start metadata first, outside any chunk: written after the
        // schemas, it would end a chunk that holds no message.
        for (name, pairs) in metadata {
            writer
                .write_metadata(&mcap::records::Metadata {
                    name: (*name).to_string(),
                    metadata: pairs.clone(),
                })
                .map_err(mcap_error)?;
        }
        let mut channels = BTreeMap::new();
        for topic in Topic::ALL {
            let schema = topic.schema();
            let schema_id = writer
                .add_schema(&schema.name, &schema.encoding, &schema.data)
                .map_err(mcap_error)?;
            let id = writer
                .add_channel(
                    schema_id,
                    topic.name(),
                    topic.message_encoding(),
                    &BTreeMap::new(),
                )
                .map_err(mcap_error)?;
            channels.insert(topic, id);
        }
        // No chunk is ended here: an empty one (schemas and channels, no
        // message) has no message index, and Lichtblick (Foxglove's open
        // fork) refuses a file with such a chunk.
        Ok(Recording {
            writer: Some(writer),
            path: path.to_path_buf(),
            channels,
            sequence: 0,
            flushed: Instant::now(),
            written: 0,
            pending: false,
            failed: None,
        })
    }

    /// The file, as given.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether it still records (no write has failed).
    pub fn recording(&self) -> bool {
        self.writer.is_some()
    }

    /// Why it stopped, if a write failed.
    pub fn failure(&self) -> Option<&str> {
        self.failed.as_deref()
    }

    /// Messages written.
    pub fn written(&self) -> u64 {
        self.written
    }

    /// Write one message on `topic`, logged at `log_ns` (the tick) and
    /// published at `publish_ns` (the capture, where there is one).
    pub fn write(&mut self, topic: Topic, log_ns: u64, publish_ns: u64, data: &[u8]) {
        let Some(writer) = self.writer.as_mut() else {
            return;
        };
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[&topic],
            sequence: self.sequence,
            log_time: log_ns,
            publish_time: publish_ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        match writer.write_to_known_channel(&header, data) {
            Ok(()) => {
                self.written += 1;
                self.pending = true;
            }
            Err(e) => self.fail(e),
        }
    }

    /// Write a metadata record (the result at the end of a match).
    pub fn metadata(&mut self, name: &str, pairs: BTreeMap<String, String>) {
        let Some(writer) = self.writer.as_mut() else {
            return;
        };
        let record = mcap::records::Metadata {
            name: name.to_string(),
            metadata: pairs,
        };
        if let Err(e) = writer.write_metadata(&record) {
            self.fail(e);
        }
    }

    /// End the chunk and flush the file if a second has passed since the
    /// last time; call every tick.
    pub fn tick(&mut self, now: Instant) {
        if now.duration_since(self.flushed) >= FLUSH_EVERY {
            self.flush(now);
        }
    }

    /// End the chunk and flush the file now.
    pub fn flush(&mut self, now: Instant) {
        self.flushed = now;
        // A chunk with no message has no message index (Lichtblick refuses
        // a file with one): with nothing new, there is nothing to end.
        if !std::mem::take(&mut self.pending) {
            return;
        }
        if let Some(writer) = self.writer.as_mut()
            && let Err(e) = writer.flush()
        {
            self.fail(e);
        }
    }

    /// Finish the file: the summary and the footer. A recording that
    /// failed earlier reports that failure.
    pub fn finish(mut self) -> Result<(), RecordError> {
        let path = self.path.clone();
        let Some(mut writer) = self.writer.take() else {
            return Ok(());
        };
        writer
            .finish()
            .map_err(|source| RecordError::Mcap { path, source })?;
        writer
            .into_inner()
            .flush()
            .map_err(|source| RecordError::Io {
                path: self.path.clone(),
                source,
            })
    }

    fn fail(&mut self, e: mcap::McapError) {
        let why = cause(&e);
        tracing::warn!(
            "recording to {} stopped: {why}; the match goes on, and the file holds what was flushed before",
            self.path.display()
        );
        self.failed = Some(why);
        // Its drop tries to finish the file once more, which fails the
        // same way or appends a summary readers do not need.
        self.writer = None;
    }
}

/// What went wrong at the bottom: the I/O error under the writer's own
/// words ("No space left on device"), or its words when there is none.
fn cause(e: &(dyn std::error::Error + 'static)) -> String {
    let mut last = e;
    while let Some(next) = last.source() {
        last = next;
    }
    last.to_string()
}

impl<W: Write + Seek> Drop for Recording<W> {
    fn drop(&mut self) {
        if let Some(mut w) = self.writer.take() {
            let _ = w.finish();
        }
    }
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use super::*;

    /// An output that takes `room` bytes, then fails as a full disk does.
    struct FillsUp {
        inner: Cursor<Vec<u8>>,
        room: usize,
    }

    impl Write for FillsUp {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            let pos = self.inner.position() as usize;
            if pos + buf.len() > self.room {
                return Err(std::io::Error::from_raw_os_error(28));
            }
            self.inner.write(buf)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for FillsUp {
        fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
            self.inner.seek(pos)
        }
    }

    fn messages(bytes: &[u8]) -> usize {
        mcap::MessageStream::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into())
            .expect("mcap")
            .take_while(Result::is_ok)
            .count()
    }

    #[test]
    fn a_finished_recording_reads_back_every_message() {
        let mut r = Recording::new(Cursor::new(Vec::new()), Path::new("t.mcap"), &[]).unwrap();
        for i in 0..100 {
            r.write(Topic::World, i * 1000, i * 1000, b"{}");
        }
        let mut out = r.writer.take().unwrap();
        out.finish().unwrap();
        let bytes = out.into_inner().into_inner();
        assert_eq!(messages(&bytes), 100);
    }

    #[test]
    fn a_full_disk_stops_the_recording_once_and_keeps_what_was_flushed() {
        let out = FillsUp {
            inner: Cursor::new(Vec::new()),
            room: 64 << 10,
        };
        let mut r = Recording::new(out, Path::new("full.mcap"), &[]).unwrap();
        let start = Instant::now();
        let payload = vec![b'x'; 1000];
        let mut t = start;
        for i in 0..10_000u64 {
            r.write(Topic::World, i, i, &payload);
            t += Duration::from_millis(50);
            r.tick(t);
        }
        assert!(!r.recording(), "stopped");
        assert!(
            r.failure().is_some_and(|f| f.contains("No space")),
            "{:?}",
            r.failure()
        );
        let written = r.written();
        assert!(written > 10 && written < 10_000, "{written}");
        // Later writes are no-ops, not errors.
        r.write(Topic::World, 1, 1, b"{}");
        assert_eq!(r.written(), written);
    }

    /// An output whose bytes can be read while it is being written.
    #[derive(Clone, Default)]
    struct Shared(std::rc::Rc<std::cell::RefCell<Cursor<Vec<u8>>>>);

    impl Write for Shared {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0.borrow_mut().write(buf)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for Shared {
        fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
            self.0.borrow_mut().seek(pos)
        }
    }

    #[test]
    fn flushing_every_second_leaves_a_readable_file_when_cut_off() {
        let out = Shared::default();
        let mut r = Recording::new(out.clone(), Path::new("cut.mcap"), &[]).unwrap();
        let start = Instant::now();
        // 3.5 s at 20 messages a second: three flushes.
        for i in 0..70u64 {
            r.write(Topic::World, i, i, b"{\"tick\":0}");
            r.tick(start + Duration::from_millis(50 * (i + 1)));
        }
        // Killed here: what reached the output so far, unfinished.
        let bytes = out.0.borrow().get_ref().clone();
        let n = messages(&bytes);
        assert_eq!(n, 60, "the first three seconds");
    }
}
