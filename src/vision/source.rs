//! Frame sources behind one trait: a V4L2 camera, a video file, images (a
//! file or a glob), optionally looped.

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
}

/// Image files, in name order, once or looped.
pub struct Images {
    paths: Vec<PathBuf>,
    next: usize,
    looped: bool,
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
        let m = opencv::imgcodecs::imread(path, opencv::imgcodecs::IMREAD_COLOR)?;
        if m.empty() {
            return Err(VisionError::NotAnImage(path.clone()));
        }
        Ok(Some(m))
    }

    fn describe(&self) -> String {
        format!("{} image(s)", self.paths.len())
    }
}

/// A video file or a camera, through OpenCV's videoio.
pub struct Video {
    capture: VideoCapture,
    name: String,
    source: VideoOrigin,
    looped: bool,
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
        }));
    }
    let cap = VideoCapture::from_file(spec, videoio::CAP_ANY)?;
    if !cap.is_opened()? {
        return Err(VisionError::NotAVideo(path));
    }
    Ok(Box::new(Video {
        capture: cap,
        name: spec.to_string(),
        source: VideoOrigin::File(path),
        looped,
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
    use super::wildcard;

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
