//! The console's camera view: the latest frame with the vision overlays,
//! or one colour's mask as the original's filter windows showed it, as an
//! MJPEG stream (`multipart/x-mixed-replace`); and colour calibration by
//! clicking on it (3x3 samples, as `crab calibrate colours`), previewed in
//! the mask and saved to the pitch file.

use std::path::PathBuf;
use std::sync::{Arc, Mutex, RwLock};
use std::time::Duration;

use opencv::core::Vector;
use opencv::prelude::*;

use crate::vision::VisionError;
use crate::vision::annotate::annotate;
use crate::vision::calibrate;
use crate::vision::picker::COLOURS;
use crate::vision::pipeline::colour_mask;
use crate::vision::plugin::LatestFrame;
use crate::world::pitch::{HsvRange, HsvRanges};

/// Frame pixels clicked per colour, in [`COLOURS`] order.
pub type Samples = [Vec<(i32, i32)>; 5];

/// Lets the console's threads into OpenCV until the run ends: closing it
/// waits for the work in progress and turns away the rest, so that no
/// thread is inside OpenCV while the process tears it down (which crashed
/// the process on exit).
#[derive(Clone, Default)]
pub struct OpenCvGate(Arc<RwLock<bool>>);

impl OpenCvGate {
    /// Run `work` unless the gate is closed.
    pub fn run<T>(&self, work: impl FnOnce() -> T) -> Option<T> {
        let closed = self.0.read().unwrap_or_else(|p| p.into_inner());
        (!*closed).then(work)
    }

    /// Wait for the work in progress, then turn away all that comes.
    pub fn close(&self) {
        *self.0.write().unwrap_or_else(|p| p.into_inner()) = true;
    }

    /// Whether it is closed.
    pub fn is_closed(&self) -> bool {
        *self.0.read().unwrap_or_else(|p| p.into_inner())
    }
}

/// Where the console finds frames, the ranges its masks show, and the
/// colour calibration going on.
#[derive(Clone)]
pub struct CameraFeed {
    /// The vision thread's latest frame.
    pub latest: LatestFrame,
    /// The colour ranges: the pitch's, as calibrated so far.
    pub hsv: Arc<RwLock<HsvRanges>>,
    /// Samples clicked per colour, in [`COLOURS`] order.
    pub samples: Arc<Mutex<Samples>>,
    /// Where a calibration is saved.
    pub pitch_file: Option<PathBuf>,
    /// Closed when the run ends.
    pub gate: OpenCvGate,
    /// The running pipeline's new ranges, handed over on a save.
    pub pipeline: Option<crate::vision::plugin::NewRanges>,
}

impl CameraFeed {
    /// A feed of `latest` over ranges `hsv`.
    pub fn new(latest: LatestFrame, hsv: HsvRanges, pitch_file: Option<PathBuf>) -> CameraFeed {
        CameraFeed {
            latest,
            hsv: Arc::new(RwLock::new(hsv)),
            samples: Arc::default(),
            pitch_file,
            gate: OpenCvGate::default(),
            pipeline: None,
        }
    }

    fn ranges(&self) -> HsvRanges {
        self.hsv
            .read()
            .map(|h| *h)
            .unwrap_or_else(|p| *p.into_inner())
    }

    /// Add a sample of `colour` at a frame pixel; the colour's new range.
    pub fn sample(&self, colour: &str, x: i32, y: i32) -> Result<HsvRange, Refused> {
        let k = index(colour)?;
        self.gate
            .run(|| self.sample_now(k, colour, x, y))
            .unwrap_or_else(|| Err(Refused(503, "the run is ending".into())))
    }

    fn sample_now(&self, k: usize, colour: &str, x: i32, y: i32) -> Result<HsvRange, Refused> {
        let frame = self
            .latest
            .lock()
            .ok()
            .and_then(|l| l.as_ref().map(|(f, _)| f.clone()))
            .ok_or(Refused(409, "no frame yet: wait for the camera".into()))?;
        // Any pixel of the frame, as `crab calibrate colours` takes it: the
        // 3x3 sample is cut at the frame's edge.
        if x < 0 || y < 0 || x >= frame.cols() || y >= frame.rows() {
            return Err(Refused(
                400,
                format!(
                    "({x}, {y}) is not inside the {}x{} frame",
                    frame.cols(),
                    frame.rows()
                ),
            ));
        }
        let mut samples = self
            .samples
            .lock()
            .map_err(|_| Refused(500, "poisoned".into()))?;
        samples[k].push((x, y));
        let range = calibrate::colour_range(&frame, &samples[k])
            .map_err(|e| Refused(500, e.to_string()))?;
        if let Ok(mut h) = self.hsv.write()
            && let Some(r) = h.get_mut(colour)
        {
            *r = range;
        }
        Ok(range)
    }

    /// Forget `colour`'s samples (its range stays where it got to).
    pub fn clear(&self, colour: &str) -> Result<(), Refused> {
        let k = index(colour)?;
        if let Ok(mut s) = self.samples.lock() {
            s[k].clear();
        }
        Ok(())
    }

    /// Write the sampled colours' ranges into the pitch file, keeping the
    /// rest of it; the file written.
    pub fn save(&self) -> Result<PathBuf, Refused> {
        let path = self
            .pitch_file
            .clone()
            .ok_or(Refused(409, "this run has no pitch file to save to".into()))?;
        let samples = self.samples.lock().map(|s| s.clone()).unwrap_or_default();
        let ranges = self.ranges();
        let sampled: Vec<(&str, HsvRange)> = COLOURS
            .iter()
            .zip(&samples)
            .filter(|(_, s)| !s.is_empty())
            .filter_map(|(c, _)| ranges.get(c).map(|r| (*c, r)))
            .collect();
        if sampled.is_empty() {
            return Err(Refused(
                409,
                "no colour sampled yet: click on the camera view".into(),
            ));
        }
        calibrate::save_colours(&path, &sampled).map_err(|e| Refused(500, e.to_string()))?;
        // The running pipeline sees with what was saved from its next frame.
        if let Some(pipeline) = &self.pipeline {
            pipeline.publish(ranges);
        }
        Ok(path)
    }
}

/// A refused calibration request: its HTTP status and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refused(pub u16, pub String);

/// A marker colour by its name, any case.
fn marker(name: &str) -> Result<&'static str, String> {
    COLOURS
        .iter()
        .find(|c| c.eq_ignore_ascii_case(name))
        .copied()
        .ok_or_else(|| format!("`{name}` is no marker colour: red, yellow, blue, green or pink"))
}

fn index(colour: &str) -> Result<usize, Refused> {
    let c = marker(colour).map_err(|why| Refused(400, why))?;
    Ok(COLOURS.iter().position(|k| *k == c).unwrap_or(0))
}

/// The MJPEG part boundary.
pub const BOUNDARY: &str = "frame";

/// Frames a second of the stream.
pub const FPS: u64 = 10;

/// Check a `mask` query: a marker colour, or none for the overlays.
pub fn mask_of(query: Option<&str>) -> Result<Option<&'static str>, String> {
    match query {
        None | Some("") => Ok(None),
        Some(q) => marker(q).map(Some),
    }
}

/// The latest frame as a JPEG: annotated, or one colour's mask.
pub fn jpeg(feed: &CameraFeed, mask: Option<&str>) -> Result<Option<Vec<u8>>, VisionError> {
    feed.gate.run(|| jpeg_now(feed, mask)).unwrap_or(Ok(None))
}

fn jpeg_now(feed: &CameraFeed, mask: Option<&str>) -> Result<Option<Vec<u8>>, VisionError> {
    // A copy of its own, so the vision thread is not held up.
    let Some((mut frame, seen)) = feed.latest.lock().ok().and_then(|l| l.clone()) else {
        return Ok(None);
    };
    let image = match mask {
        Some(colour) => colour_mask(&frame, feed.ranges().get(colour).unwrap_or_default())?,
        None => {
            annotate(&mut frame, &seen)?;
            frame
        }
    };
    let mut out: Vector<u8> = Vector::new();
    opencv::imgcodecs::imencode(".jpg", &image, &mut out, &Vector::new())?;
    Ok(Some(out.to_vec()))
}

/// One part of the stream.
pub fn part(jpeg: &[u8]) -> Vec<u8> {
    let mut out = format!(
        "--{BOUNDARY}\r\nContent-Type: image/jpeg\r\nContent-Length: {}\r\n\r\n",
        jpeg.len()
    )
    .into_bytes();
    out.extend_from_slice(jpeg);
    out.extend_from_slice(b"\r\n");
    out
}

/// Feed `tx` with parts at [`FPS`] on a thread of its own (OpenCV work
/// stays off the server's runtime) until the viewer goes.
pub fn stream(
    feed: CameraFeed,
    mask: Option<&'static str>,
    tx: tokio::sync::mpsc::Sender<Result<Vec<u8>, std::io::Error>>,
) {
    let spawned = std::thread::Builder::new()
        .name("console-camera".into())
        .spawn(move || {
            loop {
                match jpeg(&feed, mask) {
                    Ok(Some(j)) => {
                        if tx.blocking_send(Ok(part(&j))).is_err() {
                            return;
                        }
                    }
                    Ok(None) => {}
                    Err(e) => tracing::warn!("console camera: {e}"),
                }
                if tx.is_closed() || feed.gate.is_closed() {
                    return;
                }
                std::thread::sleep(Duration::from_millis(1000 / FPS));
            }
        });
    if let Err(e) = spawned {
        tracing::error!("console camera: {e}");
    }
}
