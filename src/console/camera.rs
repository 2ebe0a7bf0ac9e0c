//! The console's camera view: the latest frame with the vision overlays,
//! or one colour's mask as the original's filter windows showed it, as an
//! MJPEG stream (`multipart/x-mixed-replace`).

use std::time::Duration;

use opencv::core::Vector;
use opencv::prelude::*;

use crate::vision::VisionError;
use crate::vision::annotate::annotate;
use crate::vision::picker::{COLOURS, range_of};
use crate::vision::pipeline::colour_mask;
use crate::vision::plugin::LatestFrame;
use crate::world::pitch::HsvRanges;

/// Where the console finds frames, and the ranges its masks show.
#[derive(Clone)]
pub struct CameraFeed {
    /// The vision thread's latest frame.
    pub latest: LatestFrame,
    /// The pitch's colour ranges.
    pub hsv: HsvRanges,
}

/// The MJPEG part boundary.
pub const BOUNDARY: &str = "frame";

/// Frames a second of the stream.
pub const FPS: u64 = 10;

/// Check a `mask` query: a marker colour, or none for the overlays.
pub fn mask_of(query: Option<&str>) -> Result<Option<&'static str>, String> {
    match query {
        None | Some("") => Ok(None),
        Some(q) => COLOURS
            .iter()
            .find(|c| c.eq_ignore_ascii_case(q))
            .map(|c| Some(*c))
            .ok_or_else(|| format!("`{q}` is no marker colour: red, yellow, blue, green or pink")),
    }
}

/// The latest frame as a JPEG: annotated, or one colour's mask.
pub fn jpeg(feed: &CameraFeed, mask: Option<&str>) -> Result<Option<Vec<u8>>, VisionError> {
    let Some((frame, seen)) = feed.latest.lock().ok().and_then(|l| l.clone()) else {
        return Ok(None);
    };
    let image = match mask {
        Some(colour) => colour_mask(&frame, range_of(&feed.hsv, colour))?,
        None => {
            let mut shown = frame.try_clone()?;
            annotate(&mut shown, &seen)?;
            shown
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
                if tx.is_closed() {
                    return;
                }
                std::thread::sleep(Duration::from_millis(1000 / FPS));
            }
        });
    if let Err(e) = spawned {
        tracing::error!("console camera: {e}");
    }
}
