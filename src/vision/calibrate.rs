//! Calibration: camera intrinsics from chessboard images, HSV ranges from samples.

use std::path::{Path, PathBuf};

use opencv::core::{self, Mat, Point2f, Point3f, Size, TermCriteria, Vector};
use opencv::prelude::*;
use opencv::{calib3d, imgproc};

use super::VisionError;
use crate::world::pitch::HsvRange;

/// The result of a camera calibration.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Intrinsics {
    /// Focal length in x, px.
    pub fx: f64,
    /// Focal length in y, px.
    pub fy: f64,
    /// Principal point x, px.
    pub cx: f64,
    /// Principal point y, px.
    pub cy: f64,
    /// k1, k2, p1, p2, k3.
    pub distortion: [f64; 5],
    /// RMS reprojection error, px.
    pub rms: f64,
    /// Images in which the board was found.
    pub used: Vec<PathBuf>,
    /// Images in which it was not.
    pub missed: Vec<PathBuf>,
}

/// The corners of an `inner` (columns x rows) chessboard in one image,
/// refined to sub-pixel, or `None` when the board is not found.
pub fn board_corners(image: &Mat, inner: Size) -> Result<Option<Vector<Point2f>>, VisionError> {
    let mut gray = Mat::default();
    imgproc::cvt_color(image, &mut gray, imgproc::COLOR_BGR2GRAY, 0)?;
    let mut corners: Vector<Point2f> = Vector::new();
    let flags = calib3d::CALIB_CB_ADAPTIVE_THRESH | calib3d::CALIB_CB_NORMALIZE_IMAGE;
    if !calib3d::find_chessboard_corners(&gray, inner, &mut corners, flags)? {
        return Ok(None);
    }
    let criteria = TermCriteria::new(core::TermCriteria_EPS + core::TermCriteria_COUNT, 30, 0.001)?;
    imgproc::corner_sub_pix(
        &gray,
        &mut corners,
        Size::new(5, 5),
        Size::new(-1, -1),
        criteria,
    )?;
    Ok(Some(corners))
}

/// Calibrate from chessboard images with `inner` corners and squares of
/// `square` mm.
pub fn camera(images: &[PathBuf], inner: Size, square: f64) -> Result<Intrinsics, VisionError> {
    let mut object: Vector<Vector<Point3f>> = Vector::new();
    let mut found: Vector<Vector<Point2f>> = Vector::new();
    let (mut used, mut missed) = (Vec::new(), Vec::new());
    let mut size = None;
    let board: Vector<Point3f> = (0..inner.height)
        .flat_map(|r| {
            (0..inner.width)
                .map(move |c| Point3f::new(c as f32 * square as f32, r as f32 * square as f32, 0.0))
        })
        .collect();
    for path in images {
        let img = opencv::imgcodecs::imread(path, opencv::imgcodecs::IMREAD_COLOR)?;
        if img.empty() {
            return Err(VisionError::NotAnImage(path.to_path_buf()));
        }
        size.get_or_insert(img.size()?);
        match board_corners(&img, inner)? {
            Some(corners) => {
                object.push(board.clone());
                found.push(corners);
                used.push(path.clone());
            }
            None => missed.push(path.clone()),
        }
    }
    let Some(size) = size.filter(|_| used.len() >= 3) else {
        return Err(VisionError::TooFewBoards { found: used.len() });
    };
    let mut k = Mat::default();
    let mut d = Mat::default();
    let (mut rvecs, mut tvecs) = (Vector::<Mat>::new(), Vector::<Mat>::new());
    let criteria = TermCriteria::new(
        core::TermCriteria_EPS + core::TermCriteria_COUNT,
        30,
        f64::EPSILON,
    )?;
    let rms = calib3d::calibrate_camera(
        &object, &found, size, &mut k, &mut d, &mut rvecs, &mut tvecs, 0, criteria,
    )?;
    let at = |r: i32, c: i32| k.at_2d::<f64>(r, c).copied();
    let dist: Vec<f64> = (0..5)
        .map(|i| d.at::<f64>(i).copied().unwrap_or(0.0))
        .collect();
    Ok(Intrinsics {
        fx: at(0, 0)?,
        fy: at(1, 1)?,
        cx: at(0, 2)?,
        cy: at(1, 2)?,
        distortion: [dist[0], dist[1], dist[2], dist[3], dist[4]],
        rms,
        used,
        missed,
    })
}

/// An HSV range from 3x3 samples around each point, as the original did:
/// the minimum and maximum of the samples, with S and V maxima forced to 255.
pub fn colour_range(image: &Mat, points: &[(i32, i32)]) -> Result<HsvRange, VisionError> {
    let mut hsv = Mat::default();
    imgproc::cvt_color(image, &mut hsv, imgproc::COLOR_BGR2HSV, 0)?;
    let (mut lo, mut hi) = ([u16::MAX; 3], [0u16; 3]);
    let mut any = false;
    for &(x, y) in points {
        for dy in -1..=1 {
            for dx in -1..=1 {
                let Ok(p) = hsv.at_2d::<core::Vec3b>(y + dy, x + dx) else {
                    continue;
                };
                any = true;
                for i in 0..3 {
                    lo[i] = lo[i].min(u16::from(p[i]));
                    hi[i] = hi[i].max(u16::from(p[i]));
                }
            }
        }
    }
    if !any {
        return Err(VisionError::Frame(
            "every sample point is outside the frame".into(),
        ));
    }
    // A red sample straddling hue 0 wraps: express it past 180.
    if hi[0] - lo[0] > 90 {
        let (mut l, mut h) = (u16::MAX, 0);
        for &(x, y) in points {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Ok(p) = hsv.at_2d::<core::Vec3b>(y + dy, x + dx) {
                        let v = if p[0] < 90 {
                            u16::from(p[0]) + 180
                        } else {
                            u16::from(p[0])
                        };
                        l = l.min(v);
                        h = h.max(v);
                    }
                }
            }
        }
        lo[0] = l;
        hi[0] = h;
    }
    Ok(((lo[0], lo[1], lo[2]), (hi[0], 255, 255)))
}

/// Write new camera figures into a pitch file's text, keeping everything
/// else (comments included); `None` when a field is not found.
pub fn rewrite_camera(text: &str, i: &Intrinsics) -> Option<String> {
    let mut out = text.to_string();
    for (key, value) in [("fx", i.fx), ("fy", i.fy), ("cx", i.cx), ("cy", i.cy)] {
        out = replace_number(&out, &format!("{key}:"), value)?;
    }
    let start = out.find("distortion:")?;
    let open = start + out[start..].find('(')?;
    let close = open + out[open..].find(')')?;
    let d = i.distortion;
    out.replace_range(
        open..=close,
        &format!(
            "({:.5}, {:.5}, {:.5}, {:.5}, {:.5})",
            d[0], d[1], d[2], d[3], d[4]
        ),
    );
    Some(out)
}

fn replace_number(text: &str, key: &str, value: f64) -> Option<String> {
    let at = text.find(key)? + key.len();
    let rest = &text[at..];
    let skip = rest.len() - rest.trim_start().len();
    let len = rest[skip..]
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .unwrap_or(rest.len() - skip);
    let mut out = text.to_string();
    out.replace_range(at + skip..at + skip + len, &format!("{value:.2}"));
    Some(out)
}

/// Rewrite one colour's range in a pitch file's text.
pub fn rewrite_colour(text: &str, colour: &str, range: HsvRange) -> Option<String> {
    let key = format!("{colour}:");
    let hsv = text.find("hsv:")?;
    let at = hsv + text[hsv..].find(&key)? + key.len();
    let line_end = at + text[at..].find('\n')?;
    let ((a, b, c), (d, e, f)) = range;
    let mut out = text.to_string();
    out.replace_range(
        at..line_end,
        &format!(" (({a}, {b}, {c}), ({d}, {e}, {f})),"),
    );
    Some(out)
}

/// Write a rewritten pitch file, once it is checked to be a pitch.
pub fn write_pitch(path: &Path, text: &str) -> Result<(), VisionError> {
    crate::world::Pitch::parse(text, &path.display().to_string()).map_err(VisionError::Rewrite)?;
    std::fs::write(path, text).map_err(|source| VisionError::PitchIo {
        path: path.to_path_buf(),
        writing: true,
        source,
    })
}

/// Write colour ranges into the pitch file at `path`, keeping the rest of it.
pub fn save_colours(path: &Path, ranges: &[(&str, HsvRange)]) -> Result<(), VisionError> {
    let mut text = std::fs::read_to_string(path).map_err(|source| VisionError::PitchIo {
        path: path.to_path_buf(),
        writing: false,
        source,
    })?;
    for &(colour, range) in ranges {
        text = rewrite_colour(&text, colour, range).ok_or_else(|| VisionError::NoRange {
            path: path.to_path_buf(),
            colour: colour.to_string(),
        })?;
    }
    write_pitch(path, &text)
}

/// The pitch file a built-in pitch number is written to.
pub fn pitch_file(n: u8) -> PathBuf {
    let rel = Path::new("assets/pitches").join(format!("pitch{n}.ron"));
    if rel.exists() {
        rel
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_figures_are_rewritten_in_place() {
        let text = crate::world::pitch::BUILT_IN[0].1;
        let i = Intrinsics {
            fx: 400.0,
            fy: 401.5,
            cx: 320.0,
            cy: 240.0,
            distortion: [-0.1, 0.02, 0.0, 0.0, 0.001],
            rms: 0.3,
            used: vec![],
            missed: vec![],
        };
        let out = rewrite_camera(text, &i).unwrap();
        assert!(
            out.contains("fx: 400.00, fy: 401.50, cx: 320.00, cy: 240.00"),
            "{out}"
        );
        assert!(out.contains("distortion: (-0.10000, 0.02000, 0.00000, 0.00000, 0.00100)"));
        assert!(out.contains("// k1, k2, p1, p2, k3"), "comments stay");
        let p = crate::world::Pitch::parse(&out, "x").unwrap();
        assert_eq!(p.spec.camera.fx, 400.0);
        let out = rewrite_colour(&out, "green", ((41, 120, 100), (69, 255, 255))).unwrap();
        let p = crate::world::Pitch::parse(&out, "x").unwrap();
        assert_eq!(p.spec.hsv.green, ((41, 120, 100), (69, 255, 255)));
        assert_eq!(
            p.spec.hsv.pink,
            crate::world::Pitch::built_in(0).unwrap().spec.hsv.pink
        );
    }
}
