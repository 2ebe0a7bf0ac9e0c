//! Serial I/O for one RF stick: a reader thread that frames what arrives, a writer thread.
//!
//! The reader passes on what arrives, split into lines (the PC's radios)
//! or as raw bytes (`crab robot`, whose firmware model keeps its own
//! 60-byte buffer); the writer writes each chunk it is handed at once. When
//! the device fails (unplugged, or its pseudo-terminal closed) the failure
//! is reported once, what is handed to the writer meanwhile is dropped (the
//! link resends the newest packet), and the reader reopens the path every
//! 500 ms, reporting when it is back. A line made from an open port with no
//! path (a pseudo-terminal's own end) cannot be reopened.

use std::io::{ErrorKind, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender};
use serialport::SerialPort;

use super::{CommsError, Endpoint, Inbound};
use crate::protocol::{Frame, LineSplitter};

/// The radio's speed: 115200 baud, 8N1.
pub const BAUD: u32 = 115_200;

/// How often a failed device is looked for again.
pub const REOPEN_EVERY: Duration = Duration::from_millis(500);

/// How long a read waits for bytes before checking for a stop.
const READ_TIMEOUT: Duration = Duration::from_millis(2);

type Shared = Arc<Mutex<Option<Box<dyn SerialPort>>>>;

/// How the reader hands on what arrives.
pub trait Framing: Default + Send + 'static {
    /// What it hands on.
    type Item: Send + 'static;
    /// Frame the bytes that arrived.
    fn frame(&mut self, bytes: &[u8], out: &Sender<Self::Item>);
    /// The device failed.
    fn lost(why: String) -> Self::Item;
    /// The device is back; a half-read frame is forgotten.
    fn back(&mut self) -> Self::Item;
}

/// Lines, as the PC's radios want them.
#[derive(Default)]
pub struct Lines(LineSplitter);

impl Framing for Lines {
    type Item = Inbound;
    fn frame(&mut self, bytes: &[u8], out: &Sender<Inbound>) {
        for frame in self.0.push_all(bytes) {
            let _ = out.send(match frame {
                Frame::Line(line) => Inbound::Line(line.to_vec()),
                Frame::Overflow { len } => Inbound::Overflow(len),
            });
        }
    }
    fn lost(why: String) -> Inbound {
        Inbound::Lost(why)
    }
    fn back(&mut self) -> Inbound {
        self.0.reset();
        Inbound::Back
    }
}

/// What a raw line hands on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RawInbound {
    /// Bytes as they came.
    Bytes(Vec<u8>),
    /// The device went away (the reason).
    Lost(String),
    /// The device is back.
    Back,
}

/// Raw bytes, for a peer that frames them itself.
#[derive(Default)]
pub struct Raw;

impl Framing for Raw {
    type Item = RawInbound;
    fn frame(&mut self, bytes: &[u8], out: &Sender<RawInbound>) {
        let _ = out.send(RawInbound::Bytes(bytes.to_vec()));
    }
    fn lost(why: String) -> RawInbound {
        RawInbound::Lost(why)
    }
    fn back(&mut self) -> RawInbound {
        RawInbound::Back
    }
}

/// An open RF stick (or any serial port) with its two threads; closing it
/// stops them.
pub struct SerialLine<F: Framing = Lines> {
    path: PathBuf,
    out: Sender<Vec<u8>>,
    inbound: Receiver<F::Item>,
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
}

impl<F: Framing> std::fmt::Debug for SerialLine<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SerialLine")
            .field("path", &self.path)
            .finish()
    }
}

fn open_port(path: &Path) -> serialport::Result<Box<dyn SerialPort>> {
    serialport::new(path.to_string_lossy(), BAUD)
        .data_bits(serialport::DataBits::Eight)
        .parity(serialport::Parity::None)
        .stop_bits(serialport::StopBits::One)
        .flow_control(serialport::FlowControl::None)
        .timeout(READ_TIMEOUT)
        .open()
}

impl SerialLine<Lines> {
    /// Open `path` now (an error if it cannot be opened) and start the
    /// threads, handing on lines.
    pub fn open(path: &Path) -> Result<SerialLine<Lines>, CommsError> {
        SerialLine::open_framed(path)
    }
}

impl SerialLine<Raw> {
    /// What arrived since the last call, if anything.
    pub fn read_raw(&self) -> Option<RawInbound> {
        self.inbound.try_recv().ok()
    }

    /// Hand bytes to the writer.
    pub fn write_raw(&self, bytes: Vec<u8>) {
        let _ = self.out.send(bytes);
    }
}

impl<F: Framing> SerialLine<F> {
    /// Open `path` now (an error if it cannot be opened) and start the threads.
    pub fn open_framed(path: &Path) -> Result<SerialLine<F>, CommsError> {
        let port = open_port(path).map_err(|source| CommsError::Open {
            path: path.to_path_buf(),
            source,
        })?;
        SerialLine::start(port, path, true)
    }

    /// Run on a port already open, named `name`; it is never reopened.
    pub fn from_port(port: Box<dyn SerialPort>, name: &str) -> Result<SerialLine<F>, CommsError> {
        SerialLine::start(port, Path::new(name), false)
    }

    fn start(
        mut port: Box<dyn SerialPort>,
        path: &Path,
        reopen: bool,
    ) -> Result<SerialLine<F>, CommsError> {
        let _ = port.set_timeout(READ_TIMEOUT);
        let writer_port = port.try_clone().map_err(|source| CommsError::Open {
            path: path.to_path_buf(),
            source,
        })?;
        let shared: Shared = Arc::new(Mutex::new(Some(writer_port)));
        let (out_tx, out_rx) = crossbeam_channel::unbounded::<Vec<u8>>();
        let (in_tx, in_rx) = crossbeam_channel::unbounded::<F::Item>();
        let stop = Arc::new(AtomicBool::new(false));
        let spawn_error = |source: std::io::Error| CommsError::Thread {
            path: path.to_path_buf(),
            source,
        };
        let reader = {
            let (shared, in_tx, stop, owned) = (
                shared.clone(),
                in_tx.clone(),
                stop.clone(),
                path.to_path_buf(),
            );
            std::thread::Builder::new()
                .name(format!("serial-read {}", path.display()))
                .spawn(move || {
                    read_loop::<F>(port, reopen.then_some(&*owned), &shared, &in_tx, &stop)
                })
                .map_err(spawn_error)?
        };
        let writer = {
            let (shared, stop) = (shared.clone(), stop.clone());
            std::thread::Builder::new()
                .name(format!("serial-write {}", path.display()))
                .spawn(move || write_loop::<F>(&out_rx, &shared, &in_tx, &stop))
                .map_err(spawn_error)?
        };
        Ok(SerialLine {
            path: path.to_path_buf(),
            out: out_tx,
            inbound: in_rx,
            stop,
            threads: vec![reader, writer],
        })
    }

    /// The device's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Endpoint for SerialLine<Lines> {
    fn write(&mut self, line: Vec<u8>) {
        // The writer only goes away when the line is dropped.
        let _ = self.out.send(line);
    }

    fn read(&mut self) -> Option<Inbound> {
        self.inbound.try_recv().ok()
    }
}

impl<F: Framing> Drop for SerialLine<F> {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

fn read_loop<F: Framing>(
    first: Box<dyn SerialPort>,
    path: Option<&Path>,
    shared: &Shared,
    tx: &Sender<F::Item>,
    stop: &AtomicBool,
) {
    let mut port = Some(first);
    let mut framing = F::default();
    let mut buf = [0u8; 512];
    let mut last_attempt = Instant::now();
    while !stop.load(Ordering::Relaxed) {
        if port.is_some()
            && shared
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .is_none()
        {
            // The writer found the device gone: reopen from scratch.
            port = None;
            last_attempt = Instant::now();
        }
        let Some(p) = port.as_mut() else {
            if let Some(path) = path
                && last_attempt.elapsed() >= REOPEN_EVERY
            {
                last_attempt = Instant::now();
                if let Ok(p) = open_port(path)
                    && let Ok(w) = p.try_clone()
                {
                    *shared.lock().unwrap_or_else(PoisonError::into_inner) = Some(w);
                    port = Some(p);
                    let _ = tx.send(framing.back());
                    continue;
                }
            }
            std::thread::sleep(READ_TIMEOUT);
            continue;
        };
        match p.read(&mut buf) {
            Ok(0) => {}
            Ok(n) => framing.frame(&buf[..n], tx),
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                ) => {}
            Err(e) => {
                let taken = shared.lock().unwrap_or_else(PoisonError::into_inner).take();
                // Only report when the writer has not already done so.
                if taken.is_some() {
                    let _ = tx.send(F::lost(e.to_string()));
                }
                port = None;
                last_attempt = Instant::now();
            }
        }
    }
}

fn write_loop<F: Framing>(
    rx: &Receiver<Vec<u8>>,
    shared: &Shared,
    tx: &Sender<F::Item>,
    stop: &AtomicBool,
) {
    while !stop.load(Ordering::Relaxed) {
        let line = match rx.recv_timeout(Duration::from_millis(50)) {
            Ok(line) => line,
            Err(RecvTimeoutError::Timeout) => continue,
            Err(RecvTimeoutError::Disconnected) => return,
        };
        let mut guard = shared.lock().unwrap_or_else(PoisonError::into_inner);
        // No port: the line is dropped; the link resends when it is back.
        if let Some(port) = guard.as_mut()
            && let Err(e) = port.write_all(&line).and_then(|()| port.flush())
        {
            *guard = None;
            let _ = tx.send(F::lost(e.to_string()));
        }
    }
}
