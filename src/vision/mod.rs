//! Vision on OpenCV (spec section 6): frames in, `Detections` out.
//!
//! - [`params`]: marker sizes and filter settings, part of the pitch file;
//! - [`lens`]: the distortion model and remap tables;
//! - [`pipeline`]: undistort, blur, crop, HSV thresholds, contours, plates, ball;
//! - [`render`]: synthetic frames of plates and ball on a background;
//! - [`source`]: cameras, video files and images behind one trait;
//! - [`annotate`]: the overlays of `crab vision --annotate`;
//! - [`calibrate`]: chessboard intrinsics and HSV ranges from samples;
//! - [`picker`], [`window`]: the interactive colour calibration;
//! - [`plugin`]: the vision thread of a live run and its `Ingest` system.

pub mod annotate;
pub mod calibrate;
pub mod lens;
pub mod params;
pub mod picker;
pub mod pipeline;
pub mod plugin;
pub mod render;
pub mod source;
pub mod window;

use thiserror::Error;

/// What can go wrong in vision.
#[derive(Debug, Error)]
pub enum VisionError {
    /// OpenCV refused something.
    #[error("OpenCV: {0}")]
    OpenCv(#[from] opencv::Error),
    /// A frame the pipeline cannot use.
    #[error("unusable frame: {0}")]
    Frame(String),
    /// A frame source that cannot be opened or read.
    #[error("{0}")]
    Source(String),
    /// A pitch file that cannot be updated.
    #[error("{0}")]
    PitchFile(String),
}
