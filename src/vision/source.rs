//! Frame sources behind one trait: a V4L2 camera, a video file, images (a
//! file or a glob), optionally looped; and [`Paced`], which plays files at
//! their frame rate in a live run.
//!
//! A camera paces itself: reading blocks until the next frame. A file does
//! not, so a live run on `--camera FILE` would loop it as fast as the CPU
//! allows. [`Pacer`] spaces reads one period apart on the caller's clock,
//! never bursting to catch up after a slow frame.

use std::time::Duration;

use std::path::{Path, PathBuf};

use opencv::core::Mat;
use opencv::prelude::*;
use opencv::videoio::{self, VideoCapture};

use super::VisionError;
use crate::world::pitch::Capture;

/// Where frames come from.
pub trait FrameSource: Send {
    /// The next frame, or `None` when the source has ended.
    fn next_frame(&mut self) -> Result<Option<Mat>, VisionError>;
    /// A name for messages.
    fn describe(&self) -> String;
    /// The rate to play it at, frames a second; `None` for a source that
    /// paces itself (a camera blocks until its next frame).
    fn fps(&self) -> Option<f64> {
        None
    }
}

/// Spaces frames one period apart on a caller's clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pacer {
    period: Duration,
    due: Duration,
}

impl Pacer {
    /// Frames at `fps` a second, the first due at once.
    pub fn new(fps: f64) -> Pacer {
        let fps = if fps.is_finite() {
            fps.clamp(0.1, 1000.0)
        } else {
            25.0
        };
        Pacer {
            period: Duration::from_secs_f64(1.0 / fps),
            due: Duration::ZERO,
        }
    }

    /// At `now`: `None` to read a frame now, or how long to wait first. A
    /// read more than a period late starts the schedule again from `now`
    /// instead of bursting.
    pub fn wait(&mut self, now: Duration) -> Option<Duration> {
        if now < self.due {
            return Some(self.due - now);
        }
        self.due = if now - self.due > self.period {
            now + self.period
        } else {
            self.due + self.period
        };
        None
    }
}

/// What a paced source has at a moment.
pub enum Next {
    /// A frame to process now.
    Frame(Mat),
    /// Nothing until this long from now.
    Wait(Duration),
    /// The source has ended.
    End,
}

/// A source played at its own rate ([`FrameSource::fps`]).
pub struct Paced {
    source: Box<dyn FrameSource>,
    pacer: Option<Pacer>,
}

impl Paced {
    /// Pace `source` at its rate, if it has one.
    pub fn new(source: Box<dyn FrameSource>) -> Paced {
        let pacer = source.fps().map(Pacer::new);
        Paced { source, pacer }
    }

    /// The next frame if one is due at `now` on the caller's clock.
    pub fn next_at(&mut self, now: Duration) -> Result<Next, VisionError> {
        if let Some(wait) = self.pacer.as_mut().and_then(|p| p.wait(now)) {
            return Ok(Next::Wait(wait));
        }
        Ok(match self.source.next_frame()? {
            Some(frame) => Next::Frame(frame),
            None => Next::End,
        })
    }

    /// The source's name for messages.
    pub fn describe(&self) -> String {
        self.source.describe()
    }
}

/// Image files, in name order, once or looped.
pub struct Images {
    paths: Vec<PathBuf>,
    next: usize,
    looped: bool,
    fps: f64,
    only: Option<Mat>,
}

impl FrameSource for Images {
    fn next_frame(&mut self) -> Result<Option<Mat>, VisionError> {
        if self.next >= self.paths.len() {
            if !self.looped || self.paths.is_empty() {
                return Ok(None);
            }
            self.next = 0;
        }
        let path = &self.paths[self.next];
        self.next += 1;
        // One image looped: decode it once.
        if let Some(m) = &self.only {
            return Ok(Some(m.try_clone()?));
        }
        let m = opencv::imgcodecs::imread(path, opencv::imgcodecs::IMREAD_COLOR)?;
        if m.empty() {
            return Err(VisionError::NotAnImage(path.clone()));
        }
        if self.paths.len() == 1 && self.looped {
            self.only = Some(m.try_clone()?);
        }
        Ok(Some(m))
    }

    fn describe(&self) -> String {
        format!("{} image(s)", self.paths.len())
    }

    /// Images play at the pitch's capture rate.
    fn fps(&self) -> Option<f64> {
        Some(self.fps)
    }
}

/// A video file or a camera, through OpenCV's videoio.
pub struct Video {
    capture: VideoCapture,
    name: String,
    source: VideoOrigin,
    looped: bool,
    fps: f64,
}

enum VideoOrigin {
    File(PathBuf),
    Camera,
}

impl FrameSource for Video {
    fn next_frame(&mut self) -> Result<Option<Mat>, VisionError> {
        let mut frame = Mat::default();
        if self.capture.read(&mut frame)? && !frame.empty() {
            return Ok(Some(frame));
        }
        match &self.source {
            VideoOrigin::File(path) if self.looped => {
                self.capture = VideoCapture::from_file(path, videoio::CAP_ANY)?;
                if self.capture.read(&mut frame)? && !frame.empty() {
                    return Ok(Some(frame));
                }
                Ok(None)
            }
            _ => Ok(None),
        }
    }

    fn describe(&self) -> String {
        self.name.clone()
    }

    /// A video file plays at its own rate (the pitch's, if it states none);
    /// a camera paces itself.
    fn fps(&self) -> Option<f64> {
        match self.source {
            VideoOrigin::Camera => None,
            VideoOrigin::File(_) => Some(self.fps),
        }
    }
}

/// Whether `name` matches a glob `pattern` of `*` and `?`.
pub fn wildcard(pattern: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pattern.chars().collect(), name.chars().collect());
    let (mut pi, mut ni, mut star, mut mark) = (0, 0, None, 0);
    while ni < n.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == n[ni]) {
            pi += 1;
            ni += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some(pi);
            mark = ni;
            pi += 1;
        } else if let Some(s) = star {
            pi = s + 1;
            mark += 1;
            ni = mark;
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|c| *c == '*')
}

/// The files a glob names (wildcards in the file name only), sorted.
pub fn expand(glob: &str) -> Result<Vec<PathBuf>, VisionError> {
    let path = Path::new(glob);
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let pattern = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let entries = std::fs::read_dir(dir).map_err(|source| VisionError::Dir {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut out: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.is_file()
                && p.file_name()
                    .is_some_and(|f| wildcard(&pattern, &f.to_string_lossy()))
        })
        .collect();
    out.sort();
    Ok(out)
}

/// Whether `spec` names a camera (a number or `/dev/videoN`), not a file.
pub fn is_camera(spec: &str) -> bool {
    camera_index(spec).is_some()
}

fn camera_index(spec: &str) -> Option<i32> {
    spec.parse::<i32>()
        .ok()
        .or_else(|| spec.strip_prefix("/dev/video").and_then(|n| n.parse().ok()))
}

/// Open a source: a camera number or `/dev/videoN`, a video file, an
/// image file, or a glob of images. `looped` restarts files at their end.
pub fn open(
    spec: &str,
    capture: &Capture,
    looped: bool,
) -> Result<Box<dyn FrameSource>, VisionError> {
    if let Some(index) = camera_index(spec) {
        let mut cap = VideoCapture::new(index, videoio::CAP_V4L2)?;
        if !cap.is_opened()? {
            return Err(VisionError::CameraClosed(spec.to_string()));
        }
        cap.set(videoio::CAP_PROP_FRAME_WIDTH, f64::from(capture.width))?;
        cap.set(videoio::CAP_PROP_FRAME_HEIGHT, f64::from(capture.height))?;
        cap.set(videoio::CAP_PROP_FPS, f64::from(capture.fps))?;
        for (name, value) in &capture.properties {
            match property(name) {
                Some(id) => {
                    cap.set(id, *value)?;
                }
                None => tracing::warn!("unknown capture property `{name}` ignored"),
            }
        }
        return Ok(Box::new(Video {
            capture: cap,
            name: format!("camera {spec}"),
            source: VideoOrigin::Camera,
            looped: false,
            fps: f64::from(capture.fps),
        }));
    }
    if spec.contains(['*', '?']) {
        let paths = expand(spec)?;
        if paths.is_empty() {
            return Err(VisionError::NoMatch(spec.to_string()));
        }
        return Ok(Box::new(Images {
            paths,
            next: 0,
            looped,
            fps: f64::from(capture.fps),
            only: None,
        }));
    }
    let path = PathBuf::from(spec);
    if !path.is_file() {
        return Err(VisionError::NoSuchSource(spec.to_string()));
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if matches!(
        ext.as_str(),
        "png" | "jpg" | "jpeg" | "bmp" | "tif" | "tiff" | "ppm"
    ) {
        return Ok(Box::new(Images {
            paths: vec![path],
            next: 0,
            looped,
            fps: f64::from(capture.fps),
            only: None,
        }));
    }
    let cap = VideoCapture::from_file(spec, videoio::CAP_ANY)?;
    if !cap.is_opened()? {
        return Err(VisionError::NotAVideo(path));
    }
    // A file's own rate, when it states a sane one.
    let own = cap.get(videoio::CAP_PROP_FPS).unwrap_or(0.0);
    let fps = if (1.0..=240.0).contains(&own) {
        own
    } else {
        f64::from(capture.fps)
    };
    Ok(Box::new(Video {
        capture: cap,
        name: spec.to_string(),
        source: VideoOrigin::File(path),
        looped,
        fps,
    }))
}

/// The V4L2 property of a capture setting's name.
fn property(name: &str) -> Option<i32> {
    Some(match name {
        "brightness" => videoio::CAP_PROP_BRIGHTNESS,
        "contrast" => videoio::CAP_PROP_CONTRAST,
        "saturation" => videoio::CAP_PROP_SATURATION,
        "hue" => videoio::CAP_PROP_HUE,
        "gain" => videoio::CAP_PROP_GAIN,
        "exposure" => videoio::CAP_PROP_EXPOSURE,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::{Duration, Pacer, wildcard};

    #[test]
    fn a_pacer_spaces_frames_a_period_apart() {
        let mut p = Pacer::new(25.0);
        let ms = Duration::from_millis;
        let reads = (0..1000).filter(|&t| p.wait(ms(t)).is_none()).count();
        assert_eq!(reads, 25, "25 frames in a second at 25 fps");
        let mut p = Pacer::new(25.0);
        assert_eq!(p.wait(ms(0)), None);
        assert_eq!(p.wait(ms(10)), Some(ms(30)));
        // A frame that took 500 ms: one read, then the schedule restarts,
        // no burst of the twelve missed.
        assert_eq!(p.wait(ms(500)), None);
        assert_eq!(p.wait(ms(501)), Some(ms(39)));
    }

    #[test]
    fn wildcards() {
        assert!(wildcard("*.png", "a.png"));
        assert!(wildcard("s?00_9x6.png", "s200_9x6.png"));
        assert!(!wildcard("*.png", "a.jpg"));
        assert!(wildcard("*", ""));
        assert!(wildcard("a*b*c", "aXXbYYc"));
        assert!(!wildcard("a*b*c", "aXXbYY"));
    }
}
