//! Vision in a live run: a thread reads frames and runs the pipeline; the
//! `Ingest` stage turns its results into `Detections` on the `Time` clock.
//!
//! A file source plays at its frame rate ([`source::Paced`]); a camera
//! paces itself. A frame the pipeline refuses is reported once, then with
//! a count every 5 s. Frames are timestamped when read. The channel holds two frames at most;
//! a frame that finds it full is dropped and counted. A source that stops
//! delivering (or does not open) is reported once and reopened every
//! second until it delivers again; meanwhile the world model's stale
//! handling takes over (our robots brake).
//!
//! The thread is joined when the app's resources drop ([`VisionThread`]),
//! after the last tick and before `main` returns: a thread still inside
//! OpenCV while the process tears OpenCV down crashes it.

use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use bevy_app::{App, Plugin, PreUpdate};
use bevy_ecs::prelude::*;
use bevy_time::Time;
use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TryRecvError, TrySendError};

use super::VisionError;
use super::pipeline::{FrameDetections, Pipeline};
use super::source::{self, FrameSource, Next, Paced};
use crate::logging::{Say, Throttle};
use crate::schedule::ControlSystems;
use crate::world::{Detections, Pitch};

/// What the vision thread sends.
pub struct Seen {
    /// When the frame was read.
    pub at: Instant,
    /// What it showed.
    pub detections: FrameDetections,
}

/// The vision thread's counters, shared with the control loop.
#[derive(Debug, Default)]
pub struct VisionStatus {
    read: AtomicU64,
    dropped: AtomicU64,
    opens: AtomicU64,
    outages: AtomicU64,
    delivering: AtomicBool,
}

impl VisionStatus {
    /// Frames read and run through the pipeline.
    pub fn read(&self) -> u64 {
        self.read.load(Ordering::Acquire)
    }
    /// Frames dropped because the control loop was behind.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
    /// Attempts to open the source, the first included.
    pub fn opens(&self) -> u64 {
        self.opens.load(Ordering::Acquire)
    }
    /// Times the source stopped or did not open after delivering (each
    /// reported once), the very first failure to open included.
    pub fn outages(&self) -> u64 {
        self.outages.load(Ordering::Acquire)
    }
    /// Whether the last frame read came after the last (re)open.
    pub fn delivering(&self) -> bool {
        self.delivering.load(Ordering::Acquire)
    }
}

/// The last frame read and what the pipeline found in it, for the console.
pub type LatestFrame = Arc<Mutex<Option<(opencv::core::Mat, FrameDetections)>>>;

/// The newest frame of this run's camera, for a console's camera view:
/// the vision thread's, or the simulated camera's in `frames` mode.
#[derive(Resource, Clone)]
pub struct FrameFeed(pub LatestFrame);

/// Colour ranges for the running pipeline, put here when the console saves
/// a calibration: the vision thread takes them before its next frame and
/// compiles its colour table again.
#[derive(Resource, Clone, Default)]
pub struct NewRanges(pub Arc<Mutex<Option<crate::world::pitch::HsvRanges>>>);

impl NewRanges {
    /// Hand `hsv` to the pipeline.
    pub fn publish(&self, hsv: crate::world::pitch::HsvRanges) {
        // A poisoned cell holds at worst an older range set: replace it.
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = Some(hsv);
    }

    /// The ranges published since the last take, if any.
    pub fn take(&self) -> Option<crate::world::pitch::HsvRanges> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).take()
    }
}

/// The vision thread's output, and its counters.
#[derive(Resource)]
pub struct VisionInput {
    rx: Receiver<Seen>,
    /// The last frame, for whoever wants to show it.
    pub latest: LatestFrame,
    /// The thread's counters.
    pub status: Arc<VisionStatus>,
    /// Frames turned into detections.
    pub frames: u64,
}

impl VisionInput {
    /// Frames dropped because the control loop was behind.
    pub fn dropped(&self) -> u64 {
        self.status.dropped()
    }
}

/// How long dropping the app waits for the vision thread to finish its frame.
const JOIN_LIMIT: Duration = Duration::from_secs(3);

/// The vision thread itself: asked to stop and joined when dropped.
#[derive(Resource)]
pub struct VisionThread {
    /// Dropping it is the stop: the thread sees the channel disconnected.
    stop: Option<Sender<()>>,
    handle: Option<std::thread::JoinHandle<()>>,
}

impl VisionThread {
    /// Ask the thread to stop and wait for it, at most `limit`; whether it
    /// ended in time.
    pub fn stop(&mut self, limit: Duration) -> bool {
        self.stop.take();
        let Some(handle) = self.handle.take() else {
            return true;
        };
        let deadline = Instant::now() + limit;
        while !handle.is_finished() {
            if Instant::now() >= deadline {
                tracing::warn!("the vision thread did not stop within {limit:?}");
                return false;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        handle.join().is_ok()
    }
}

impl Drop for VisionThread {
    fn drop(&mut self) {
        self.stop(JOIN_LIMIT);
    }
}

/// Opens a frame source; called again after each outage.
pub type Opener = Box<dyn FnMut() -> Result<Box<dyn FrameSource>, VisionError> + Send>;

/// Starts the vision thread and feeds the world model.
pub struct VisionPlugin {
    opener: Mutex<Option<Opener>>,
    retry: Duration,
}

impl VisionPlugin {
    /// Vision on `first`, a source already opened from `spec` as `crab
    /// vision --source` takes it (files loop), so that a source that does
    /// not open is an error before the run starts; after an outage, `spec`
    /// is reopened every second.
    pub fn opened(first: Box<dyn FrameSource>, spec: String, pitch: &Pitch) -> VisionPlugin {
        let capture = pitch.spec.capture.clone();
        let mut first = Some(first);
        VisionPlugin::with_opener(
            Box::new(move || match first.take() {
                Some(source) => Ok(source),
                None => source::open(&spec, &capture, true),
            }),
            Duration::from_secs(1),
        )
    }

    /// Vision on whatever `opener` opens, retried every `retry`.
    pub fn with_opener(opener: Opener, retry: Duration) -> VisionPlugin {
        VisionPlugin {
            opener: Mutex::new(Some(opener)),
            retry,
        }
    }
}

impl Plugin for VisionPlugin {
    fn build(&self, app: &mut App) {
        let pitch = app.world().get_resource::<Pitch>().cloned();
        let Some(pitch) = pitch else {
            tracing::error!("vision needs the pitch; no vision in this run");
            return;
        };
        let Some(opener) = self.opener.lock().ok().and_then(|mut o| o.take()) else {
            tracing::error!("the vision plugin was added twice; the second is ignored");
            return;
        };
        let (tx, rx) = crossbeam_channel::bounded(2);
        let status = Arc::new(VisionStatus::default());
        let latest: LatestFrame = Arc::default();
        let (shared, retry, last) = (status.clone(), self.retry, latest.clone());
        let ranges = NewRanges::default();
        let new_ranges = ranges.clone();
        let (stop, stopping) = crossbeam_channel::bounded::<()>(0);
        let handle = std::thread::Builder::new()
            .name("vision".into())
            .spawn(move || {
                let output = Output {
                    tx: &tx,
                    status: &shared,
                    latest: &last,
                    ranges: &new_ranges,
                };
                run(opener, &pitch, &output, retry, &stopping)
            })
            .map_err(|e| tracing::error!("the vision thread did not start: {e}"))
            .ok();
        app.insert_resource(VisionThread {
            stop: Some(stop),
            handle,
        });
        app.insert_resource(FrameFeed(latest.clone()));
        app.insert_resource(ranges);
        app.insert_resource(VisionInput {
            rx,
            latest,
            status,
            frames: 0,
        })
        .add_systems(PreUpdate, ingest_vision.in_set(ControlSystems::Ingest));
    }
}

/// The vision thread: open, read and process until the source stops, then
/// report once and reopen every `retry`; ends when `stop` disconnects (the
/// app is gone).
/// Where the vision thread's results go, and where new ranges come from.
struct Output<'a> {
    tx: &'a Sender<Seen>,
    status: &'a Arc<VisionStatus>,
    latest: &'a LatestFrame,
    ranges: &'a NewRanges,
}

fn run(mut open: Opener, pitch: &Pitch, out: &Output, retry: Duration, stop: &Receiver<()>) {
    let Output {
        tx,
        status,
        latest,
        ranges,
    } = *out;
    let stopped = || matches!(stop.try_recv(), Err(TryRecvError::Disconnected));
    let mut pipeline = match Pipeline::new(pitch) {
        Ok(p) => p,
        Err(e) => return tracing::error!("vision: {e}"),
    };
    let mut reported = false;
    let began = Instant::now();
    // A frame the pipeline cannot use (the wrong size, say) tends to come
    // every frame: say so once, then with a count every 5 s.
    let mut unusable = Throttle::new(5.0);
    let report = |what: &str, reported: &mut bool| {
        if !*reported {
            tracing::error!("vision: {what}; retrying every {retry:?}");
            status.outages.fetch_add(1, Ordering::AcqRel);
            *reported = true;
        }
    };
    loop {
        if stopped() {
            return;
        }
        status.opens.fetch_add(1, Ordering::AcqRel);
        status.delivering.store(false, Ordering::Release);
        match open() {
            Ok(src) => {
                let mut src = Paced::new(src);
                loop {
                    if stopped() {
                        return;
                    }
                    let frame = match src.next_at(began.elapsed()) {
                        Ok(Next::Frame(f)) => f,
                        Ok(Next::Wait(wait)) => {
                            // A file waits for its next frame; the stop ends the wait.
                            if let Err(RecvTimeoutError::Disconnected) = stop.recv_timeout(wait) {
                                return;
                            }
                            continue;
                        }
                        Ok(Next::End) | Err(_) => break,
                    };
                    reported = false;
                    status.delivering.store(true, Ordering::Release);
                    if let Some(hsv) = ranges.take() {
                        match pipeline.set_ranges(hsv) {
                            Ok(()) => tracing::info!("vision: new colour ranges in use"),
                            Err(e) => tracing::warn!("vision: the new colour ranges: {e}"),
                        }
                    }
                    let at = Instant::now();
                    match pipeline.process(&frame) {
                        Ok(detections) => {
                            if let Ok(mut l) = latest.lock() {
                                *l = Some((frame, detections.clone()));
                            }
                            match tx.try_send(Seen { at, detections }) {
                                Ok(()) => {}
                                Err(TrySendError::Full(_)) => {
                                    status.dropped.fetch_add(1, Ordering::Relaxed);
                                }
                                Err(TrySendError::Disconnected(_)) => return,
                            }
                        }
                        Err(e) => match unusable.note(began.elapsed().as_secs_f64()) {
                            Say::First => tracing::warn!("vision: {e}"),
                            Say::Again { times } => {
                                tracing::warn!(
                                    "vision: {e} ({times} frames in the last 5 s or more)"
                                )
                            }
                            Say::Quiet => {}
                        },
                    }
                    status.read.fetch_add(1, Ordering::AcqRel);
                }
                status.delivering.store(false, Ordering::Release);
                report(
                    &format!("{} stopped delivering frames", src.describe()),
                    &mut reported,
                );
            }
            Err(e) => report(&e.to_string(), &mut reported),
        }
        // Wait for the retry; the stop (a disconnected channel) ends it at once.
        if let Err(RecvTimeoutError::Disconnected) = stop.recv_timeout(retry) {
            return;
        }
    }
}

/// Hand the vision thread's frames to the world model.
pub fn ingest_vision(
    time: Res<Time>,
    mut input: ResMut<VisionInput>,
    mut out: MessageWriter<Detections>,
) {
    let now = time.elapsed_secs_f64();
    while let Ok(seen) = input.rx.try_recv() {
        input.frames += 1;
        out.write(Detections {
            captured_at: now - seen.at.elapsed().as_secs_f64(),
            ball: seen.detections.ball,
            robots: seen.detections.robots,
        });
    }
}
