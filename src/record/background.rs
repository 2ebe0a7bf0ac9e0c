//! The recording's own thread: the control tick hands over plain copies of its facts, and encoding, compression, writing and the once-a-second flush happen off it.
//!
//! A slow or full disk then never holds up a tick. The thread keeps the
//! order messages were handed over in, ends a chunk once a second whether
//! messages come or not, and finishes the file when [`Background::finish`]
//! is called or the handle is dropped. A run killed with SIGKILL loses what
//! was handed over but not yet flushed: under a second.
//!
//! Why the thread polls: a channel whose receiver sleeps in `recv` must
//! be woken by the sender, a system call on the tick's thread for every
//! message (a few microseconds each, as much as the rest of the
//! recording's work on the tick). The thread instead drains what is there
//! and sleeps [`POLL`] when there is nothing, so the sender never has a
//! sleeper to wake. A live match drops a message the thread has no room
//! for (counted, and warned about at the end); a simulated one waits for
//! room, so its recording is whole.

use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender, TryRecvError};

use super::file::{FLUSH_EVERY, RecordError, Recording};
use super::items::{Item, encode};

// Nearly every command is an item; boxing them would allocate per item to
// save room on the rare metadata record.
#[allow(clippy::large_enum_variant)]
enum Cmd {
    Item(Item),
    Metadata(String, BTreeMap<String, String>),
}

/// Messages waiting for the thread, at most (a minute of a live match);
/// more are dropped and counted, or in a simulated match waited for (the
/// thread is behind only if the disk is).
pub const BACKLOG: usize = 16_384;

/// How long the thread sleeps when there is nothing to write.
pub const POLL: Duration = Duration::from_millis(2);

/// A recording written on its own thread.
pub struct Background {
    tx: Option<Sender<Cmd>>,
    thread: Option<JoinHandle<Result<u64, RecordError>>>,
    lossless: bool,
    dropped: u64,
}

impl std::fmt::Debug for Background {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Background")
            .field("lossless", &self.lossless)
            .field("dropped", &self.dropped)
            .finish()
    }
}

impl Background {
    /// Write `recording` (if any) and serve `live` (if any) on a new
    /// thread, its clock starting at `epoch_ns`; `lossless`: wait for room
    /// rather than drop a message (a simulated match, whose clock waits
    /// too).
    pub fn spawn<W: Write + Seek + Send + 'static>(
        recording: Option<Recording<W>>,
        live: Option<super::live::Live>,
        epoch_ns: u64,
        lossless: bool,
    ) -> Background {
        let (tx, rx) = crossbeam_channel::bounded(BACKLOG);
        let thread = std::thread::Builder::new()
            .name("crab-record".into())
            .spawn(move || run(recording, live, &rx, epoch_ns))
            .ok();
        Background {
            tx: thread.is_some().then_some(tx),
            thread,
            lossless,
            dropped: 0,
        }
    }

    /// Hand over one thing to record.
    pub fn send(&mut self, item: Item) {
        let Some(tx) = &self.tx else {
            return;
        };
        let sent = if self.lossless {
            tx.send(Cmd::Item(item)).is_ok()
        } else {
            tx.try_send(Cmd::Item(item)).is_ok()
        };
        if !sent {
            self.dropped += 1;
        }
    }

    /// Hand over a metadata record.
    pub fn metadata(&mut self, name: &str, pairs: BTreeMap<String, String>) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(Cmd::Metadata(name.to_string(), pairs));
        }
    }

    /// Messages the thread could not take in time.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Finish the file and wait for it: the messages written.
    pub fn finish(mut self) -> Result<u64, RecordError> {
        self.stop()
    }

    fn stop(&mut self) -> Result<u64, RecordError> {
        if self.dropped > 0 && self.tx.is_some() {
            tracing::warn!(
                "recording: {} messages left out, the recording thread was behind",
                self.dropped
            );
        }
        drop(self.tx.take());
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            _ => Ok(0),
        }
    }
}

impl Drop for Background {
    fn drop(&mut self) {
        if let Err(e) = self.stop() {
            tracing::warn!("{e}");
        }
    }
}

fn run<W: Write + Seek>(
    mut rec: Option<Recording<W>>,
    live: Option<super::live::Live>,
    rx: &Receiver<Cmd>,
    epoch_ns: u64,
) -> Result<u64, RecordError> {
    loop {
        match rx.try_recv() {
            Ok(Cmd::Item(item)) => {
                if let Some((topic, log_ns, publish_ns, data)) = encode(item, epoch_ns) {
                    if let Some(rec) = rec.as_mut() {
                        rec.write(topic, log_ns, publish_ns, &data);
                    }
                    if let Some(live) = &live {
                        live.log(topic, log_ns, &data);
                    }
                }
            }
            Ok(Cmd::Metadata(name, pairs)) => {
                if let Some(rec) = rec.as_mut() {
                    rec.metadata(&name, pairs);
                }
            }
            Err(TryRecvError::Empty) => std::thread::sleep(POLL.min(FLUSH_EVERY)),
            Err(TryRecvError::Disconnected) => break,
        }
        if let Some(rec) = rec.as_mut() {
            rec.tick(Instant::now());
        }
    }
    drop(live);
    match rec {
        Some(rec) => {
            let written = rec.written();
            rec.finish().map(|()| written)
        }
        None => Ok(0),
    }
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;
    use std::path::Path;

    use super::*;

    #[test]
    fn every_message_handed_over_is_written_before_finish_returns() {
        let rec = Recording::new(Cursor::new(Vec::new()), Path::new("bg.mcap"), &[]).unwrap();
        let mut bg = Background::spawn(Some(rec), None, 0, true);
        for i in 0..500u64 {
            bg.send(Item::World(i as f64, [None; 5]));
        }
        bg.metadata("result", BTreeMap::new());
        assert_eq!(bg.finish().unwrap(), 500);
    }
}
