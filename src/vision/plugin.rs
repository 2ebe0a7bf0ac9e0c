//! Vision in a live run: a thread reads frames and runs the pipeline; the
//! `Ingest` stage turns its results into `Detections` on the `Time` clock.
//!
//! Frames are timestamped when read. The channel holds two frames at most;
//! a frame that finds it full is dropped and counted. A source that stops
//! delivering is reported once and reopened every second; meanwhile the
//! world model's stale handling takes over (our robots brake).

use std::time::{Duration, Instant};

use bevy_app::{App, Plugin, PreUpdate};
use bevy_ecs::prelude::*;
use bevy_time::Time;
use crossbeam_channel::{Receiver, Sender, TrySendError};

use super::pipeline::{FrameDetections, Pipeline};
use super::source;
use crate::app::ControlSystems;
use crate::world::{Detections, Pitch};

/// What the vision thread sends.
pub struct Seen {
    /// When the frame was read.
    pub at: Instant,
    /// What it showed.
    pub detections: FrameDetections,
}

/// The vision thread's output, and its counters.
#[derive(Resource)]
pub struct VisionInput {
    rx: Receiver<Seen>,
    dropped: std::sync::Arc<std::sync::atomic::AtomicU64>,
    /// Frames turned into detections.
    pub frames: u64,
}

impl VisionInput {
    /// Frames dropped because the control loop was behind.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(std::sync::atomic::Ordering::Relaxed)
    }
}

/// Starts the vision thread on `source` and feeds the world model.
pub struct VisionPlugin {
    /// The frame source, as `crab vision --source` takes it.
    pub source: String,
}

impl Plugin for VisionPlugin {
    fn build(&self, app: &mut App) {
        let pitch = app.world().get_resource::<Pitch>().cloned();
        let Some(pitch) = pitch else {
            tracing::error!("vision needs the pitch; no vision in this run");
            return;
        };
        let (tx, rx) = crossbeam_channel::bounded(2);
        let dropped = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
        let (spec, counter) = (self.source.clone(), dropped.clone());
        std::thread::Builder::new()
            .name("vision".into())
            .spawn(move || run(&spec, &pitch, &tx, &counter))
            .map(drop)
            .unwrap_or_else(|e| tracing::error!("the vision thread did not start: {e}"));
        app.insert_resource(VisionInput {
            rx,
            dropped,
            frames: 0,
        })
        .add_systems(PreUpdate, ingest_vision.in_set(ControlSystems::Ingest));
    }
}

fn run(spec: &str, pitch: &Pitch, tx: &Sender<Seen>, dropped: &std::sync::atomic::AtomicU64) {
    let mut pipeline = match Pipeline::new(pitch) {
        Ok(p) => p,
        Err(e) => return tracing::error!("vision: {e}"),
    };
    let mut reported = false;
    loop {
        let mut src = match source::open(spec, &pitch.spec.capture, true) {
            Ok(s) => s,
            Err(e) => {
                if !reported {
                    tracing::error!("vision: {e}; retrying every second");
                    reported = true;
                }
                std::thread::sleep(Duration::from_secs(1));
                continue;
            }
        };
        loop {
            let frame = match src.next_frame() {
                Ok(Some(f)) => f,
                Ok(None) | Err(_) => break,
            };
            reported = false;
            let at = Instant::now();
            match pipeline.process(&frame) {
                Ok(detections) => match tx.try_send(Seen { at, detections }) {
                    Ok(()) => {}
                    Err(TrySendError::Full(_)) => {
                        dropped.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    }
                    Err(TrySendError::Disconnected(_)) => return,
                },
                Err(e) => tracing::warn!("vision: {e}"),
            }
        }
        if !reported {
            tracing::error!(
                "vision: {} stopped delivering frames; retrying every second",
                src.describe()
            );
            reported = true;
        }
        std::thread::sleep(Duration::from_secs(1));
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
