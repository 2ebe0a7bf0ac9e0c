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
pub mod backdrop;
pub mod blobs;
pub mod calibrate;
pub mod classify;
pub mod lens;
pub mod picker;
pub mod pipeline;
pub mod plugin;
pub mod reference;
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
    OpenCv(OpenCvError),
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

impl From<opencv::Error> for VisionError {
    fn from(raw: opencv::Error) -> VisionError {
        VisionError::OpenCv(OpenCvError::from(raw))
    }
}

/// An OpenCV failure in crab's words: one line, without OpenCV's source
/// file, line and internal codes (`(code: StsError, -2)`, `-215`).
///
/// The raw error is kept ([`OpenCvError::raw`]) and logged at debug when
/// it arrives, but is deliberately not the `source()`: the binary prints
/// each error's chain of sources, and OpenCV's text belongs at `-l debug`.
#[derive(Debug)]
pub struct OpenCvError {
    plain: String,
    raw: opencv::Error,
}

impl OpenCvError {
    /// OpenCV's own error.
    pub fn raw(&self) -> &opencv::Error {
        &self.raw
    }
}

impl From<opencv::Error> for OpenCvError {
    fn from(raw: opencv::Error) -> OpenCvError {
        tracing::debug!("OpenCV said: {raw}");
        OpenCvError {
            plain: plain_opencv(&raw.message),
            raw,
        }
    }
}

impl std::fmt::Display for OpenCvError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.plain)
    }
}

impl std::error::Error for OpenCvError {}

/// OpenCV's message as one plain line: `OpenCV(4.6.0) file.cpp:73:
/// error: (-4:Insufficient memory) Failed to allocate 8 bytes in function
/// 'f'` becomes `insufficient memory: Failed to allocate 8 bytes`.
pub fn plain_opencv(message: &str) -> String {
    let line = message
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or("");
    if line.contains("bad_alloc") {
        return "out of memory; ask for a smaller image or board".into();
    }
    let body = line.split_once("error: ").map_or(line, |(_, b)| b);
    let (kind, rest) = match body.strip_prefix('(').and_then(|b| b.split_once(')')) {
        Some((code, rest)) => (code.split_once(':').map(|(_, k)| k.trim()), rest),
        None => (None, body),
    };
    let detail = rest
        .split(" in function ")
        .next()
        .unwrap_or(rest)
        .trim()
        .trim_end_matches('.');
    let text = match (kind.map(str::to_lowercase), detail) {
        (Some(k), "") => k,
        (Some(k), d) => format!("{k}: {d}"),
        (None, "") => "it gave no reason".into(),
        (None, d) => d.to_string(),
    };
    crate::suggest::clip_quoted(&text).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opencv_messages_become_one_plain_line() {
        let raw = "OpenCV(4.6.0) ./modules/core/src/alloc.cpp:73: error: (-4:Insufficient \
                   memory) Failed to allocate 40000000000 bytes in function 'OutOfMemoryError'\n";
        assert_eq!(
            plain_opencv(raw),
            "insufficient memory: Failed to allocate 40000000000 bytes"
        );
        let assert = "OpenCV(4.6.0) /x/imgproc/src/smooth.dispatch.cpp:617: error: \
                      (-215:Assertion failed) ksize.width > 0 && ksize.width % 2 == 1 in \
                      function 'createGaussianKernels'\n\nmore";
        assert_eq!(
            plain_opencv(assert),
            "assertion failed: ksize.width > 0 && ksize.width % 2 == 1"
        );
        assert_eq!(
            plain_opencv("std::bad_alloc"),
            "out of memory; ask for a smaller image or board"
        );
        let e = VisionError::from(opencv::Error::new(-2, "unknown exception".to_string()));
        assert_eq!(e.to_string(), "OpenCV: unknown exception");
        assert!(!e.to_string().contains("StsError"));
        assert!(std::error::Error::source(&e).is_none());
    }
}
