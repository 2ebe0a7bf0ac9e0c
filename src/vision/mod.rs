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
pub mod picker;
pub mod pipeline;
pub mod plugin;
pub mod render;
pub mod source;
pub mod window;

/// The pitch file's vision section, which the world's pitch file owns (so
/// that the world does not import vision).
pub use crate::world::vision_params as params;

use std::path::PathBuf;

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
    /// A camera that does not open.
    #[error("camera {0} does not open")]
    CameraClosed(String),
    /// A source that is neither a file nor a camera number.
    #[error("{0}: no such file, and not a camera number")]
    NoSuchSource(String),
    /// A glob that matches no file.
    #[error("{0}: no files match")]
    NoMatch(String),
    /// A file OpenCV cannot read as an image.
    #[error("{}: not an image OpenCV can read", .0.display())]
    NotAnImage(PathBuf),
    /// A file OpenCV cannot read as a video.
    #[error("{}: not a video OpenCV can read", .0.display())]
    NotAVideo(PathBuf),
    /// A folder of a glob that cannot be listed.
    #[error("cannot list {}", path.display())]
    Dir {
        /// The folder.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Too few chessboards found to calibrate.
    #[error("the board was found in {found} image(s); calibration needs at least 3")]
    TooFewBoards {
        /// Images the board was found in.
        found: usize,
    },
    /// A pitch file that cannot be read or written.
    #[error("cannot {} {}", if *.writing { "write" } else { "read" }, path.display())]
    PitchIo {
        /// The file.
        path: PathBuf,
        /// Writing (or reading).
        writing: bool,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A pitch file without the colour range to rewrite.
    #[error("{}: no `{colour}` range to update", path.display())]
    NoRange {
        /// The file.
        path: PathBuf,
        /// The colour.
        colour: String,
    },
    /// A rewritten pitch file that would no longer load (nothing is written).
    #[error("the rewritten pitch file would not load")]
    Rewrite(#[source] crate::world::WorldError),
}
