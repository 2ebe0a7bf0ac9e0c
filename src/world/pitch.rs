//! The pitch asset: geometry, calibration and colour ranges of one room, from RON.
//!
//! `assets/pitches/pitch0.ron` (room 3.D03) and `pitch1.ron` (room 3.D04)
//! are built in; `--pitch PATH` loads another. Loading checks everything
//! later stages rely on; syntax errors give `file:line:column`, bad values
//! the field.

use std::collections::BTreeMap;
use std::path::Path;

use bevy_ecs::prelude::Resource;
use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::geometry::Homography;
use crate::assets::AssetError as WorldError;

/// The widest Gaussian blur kernel a pitch may ask for, pixels.
pub const MAX_BLUR: i32 = 31;
/// The sides a camera image may have, pixels: 16 to 8K.
pub const IMAGE_SIDE: std::ops::RangeInclusive<u32> = 16..=8192;
/// The frame rates a camera may be asked for.
pub const FPS: std::ops::RangeInclusive<u32> = 1..=240;
/// The built-in pitches' text, by number.
pub const BUILT_IN: [(&str, &str); 2] = [
    (
        "pitch0.ron",
        include_str!("../../assets/pitches/pitch0.ron"),
    ),
    (
        "pitch1.ron",
        include_str!("../../assets/pitches/pitch1.ron"),
    ),
];

/// Image size in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSize {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
}

/// The camera above the pitch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Height of the camera above the pitch, mm.
    pub height: f64,
    /// Height of the robots' top plates above the pitch, mm.
    pub plate_height: f64,
    /// Focal length in x, px.
    pub fx: f64,
    /// Focal length in y, px.
    pub fy: f64,
    /// Principal point x, px.
    pub cx: f64,
    /// Principal point y, px.
    pub cy: f64,
    /// Distortion k1, k2, p1, p2, k3.
    pub distortion: (f64, f64, f64, f64, f64),
}

/// How to open the camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Capture {
    /// Frame width.
    pub width: u32,
    /// Frame height.
    pub height: u32,
    /// Frames per second.
    pub fps: u32,
    /// Further V4L2 properties by name (brightness, contrast, ...).
    pub properties: BTreeMap<String, f64>,
}

/// One HSV range, OpenCV scale (H 0-180, a high hue above 180 wraps).
pub type HsvRange = ((u16, u16, u16), (u16, u16, u16));

/// The colour ranges of the ball and the plate markers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HsvRanges {
    /// The ball.
    pub red: HsvRange,
    /// One team's centre dot.
    pub yellow: HsvRange,
    /// The other team's centre dot.
    pub blue: HsvRange,
    /// One robot's corner dots.
    pub green: HsvRange,
    /// The other robot's corner dots.
    pub pink: HsvRange,
}

impl HsvRanges {
    /// A colour's range by its name (`red`, `yellow`, `blue`, `green`, `pink`).
    pub fn get(&self, colour: &str) -> Option<HsvRange> {
        let mut copy = *self;
        copy.get_mut(colour).map(|r| *r)
    }

    /// A colour's range by its name, to change.
    pub fn get_mut(&mut self, colour: &str) -> Option<&mut HsvRange> {
        match colour {
            "red" => Some(&mut self.red),
            "yellow" => Some(&mut self.yellow),
            "blue" => Some(&mut self.blue),
            "green" => Some(&mut self.green),
            "pink" => Some(&mut self.pink),
            _ => None,
        }
    }
}

/// A pitch file, as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitchSpec {
    /// A name for logs.
    pub name: String,
    /// The room.
    pub room: String,
    /// Goal line to goal line, mm.
    pub length: f64,
    /// Touch line to touch line, mm.
    pub width: f64,
    /// Width of each goal mouth, mm.
    pub goal_mouth: f64,
    /// Radius of the defence semicircle around each goal centre, mm.
    pub defence_radius: f64,
    /// The camera image.
    pub image: ImageSize,
    /// Undistorted image points of the corners: top-left, top-right,
    /// bottom-right, bottom-left (exactly four).
    pub corners: Vec<(f64, f64)>,
    /// The camera.
    pub camera: Camera,
    /// Capture settings.
    pub capture: Capture,
    /// Colour ranges.
    pub hsv: HsvRanges,
    /// The pitch polygon in image pixels.
    pub crop: Vec<(f64, f64)>,
    /// Marker sizes and filter settings of the vision pipeline.
    #[serde(default)]
    pub vision: super::vision_params::VisionParams,
}

/// The pitch in use: its spec and what follows from it.
#[derive(Debug, Clone, PartialEq, Resource)]
pub struct Pitch {
    /// The file's contents.
    pub spec: PitchSpec,
    /// Undistorted image pixels to pitch millimetres.
    pub to_pitch: Homography,
    /// Pitch millimetres to undistorted image pixels.
    pub to_image: Homography,
    /// The point of the pitch under the camera (the principal point, mapped).
    pub nadir: DVec2,
}

impl Pitch {
    /// A built-in pitch: 0 (room 3.D03) or 1 (room 3.D04).
    pub fn built_in(n: u8) -> Result<Pitch, WorldError> {
        let (name, text) = BUILT_IN
            .get(usize::from(n))
            .ok_or_else(|| WorldError::Invalid {
                path: format!("pitch {n}"),
                field: "pitch",
                reason: "there are built-in pitches 0 and 1 only".into(),
            })?;
        Pitch::parse(text, &format!("built-in {name}"))
    }

    /// Read and check a pitch file.
    pub fn load(path: &Path) -> Result<Pitch, WorldError> {
        Pitch::parse(&crate::assets::read(path)?, &path.display().to_string())
    }

    /// Parse and check pitch text; `origin` names it in errors.
    ///
    /// `vision.blur` must be odd and at most [`MAX_BLUR`]; image sides are
    /// within [`IMAGE_SIDE`] and the frame rate within [`FPS`].
    pub fn parse(text: &str, origin: &str) -> Result<Pitch, WorldError> {
        let spec: PitchSpec = crate::assets::parse_ron(text, origin)?;
        let invalid = |field: &'static str, reason: String| WorldError::Invalid {
            path: origin.to_string(),
            field,
            reason,
        };
        for (field, v) in [
            ("length", spec.length),
            ("width", spec.width),
            ("goal_mouth", spec.goal_mouth),
            ("defence_radius", spec.defence_radius),
            ("camera.height", spec.camera.height),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(
                    field,
                    format!("must be a positive length, not {v}"),
                ));
            }
        }
        if spec.goal_mouth >= spec.width {
            return Err(invalid(
                "goal_mouth",
                "must be narrower than the pitch".into(),
            ));
        }
        if !(0.0..spec.camera.height).contains(&spec.camera.plate_height) {
            return Err(invalid(
                "camera.plate_height",
                "must be between 0 and the camera height".into(),
            ));
        }
        // An odd kernel of at most 31 px: 7 is the spec's, and a wider one
        // costs seconds a frame and blurs the corner dots away.
        let blur = spec.vision.blur;
        if !(1..=MAX_BLUR).contains(&blur) || blur % 2 == 0 {
            return Err(invalid(
                "vision.blur",
                format!("must be an odd kernel from 1 to {MAX_BLUR} px, not {blur}"),
            ));
        }
        for (field, v) in [
            ("image.width", spec.image.width),
            ("image.height", spec.image.height),
            ("capture.width", spec.capture.width),
            ("capture.height", spec.capture.height),
        ] {
            if !IMAGE_SIDE.contains(&v) {
                let (lo, hi) = (IMAGE_SIDE.start(), IMAGE_SIDE.end());
                return Err(invalid(field, format!("must be {lo} to {hi} px, not {v}")));
            }
        }
        if !FPS.contains(&spec.capture.fps) {
            let (lo, hi, v) = (FPS.start(), FPS.end(), spec.capture.fps);
            return Err(invalid(
                "capture.fps",
                format!("must be {lo} to {hi} frames a second, not {v}"),
            ));
        }
        if spec.crop.len() < 3 {
            return Err(invalid(
                "crop",
                format!("needs at least 3 points, has {}", spec.crop.len()),
            ));
        }
        for (name, (lo, hi)) in [
            ("hsv.red", spec.hsv.red),
            ("hsv.yellow", spec.hsv.yellow),
            ("hsv.blue", spec.hsv.blue),
            ("hsv.green", spec.hsv.green),
            ("hsv.pink", spec.hsv.pink),
        ] {
            if lo.0 > hi.0 || lo.1 > hi.1 || lo.2 > hi.2 || hi.1 > 255 || hi.2 > 255 || hi.0 > 360 {
                return Err(invalid(
                    name,
                    format!("{lo:?} to {hi:?} is not a range of H, S, V"),
                ));
            }
        }
        let (hl, hw) = (spec.length / 2.0, spec.width / 2.0);
        let to = [
            DVec2::new(-hl, hw),
            DVec2::new(hl, hw),
            DVec2::new(hl, -hw),
            DVec2::new(-hl, -hw),
        ];
        let from: [DVec2; 4] = match spec.corners[..] {
            [a, b, c, d] => [a, b, c, d].map(|(x, y)| DVec2::new(x, y)),
            _ => {
                return Err(invalid(
                    "corners",
                    format!("needs exactly 4 points, has {}", spec.corners.len()),
                ));
            }
        };
        let to_pitch = Homography::from_points(from, to)
            .ok_or_else(|| invalid("corners", "three of the corners are on one line".into()))?;
        let to_image = to_pitch
            .inverse()
            .ok_or_else(|| invalid("corners", "the corners do not span the pitch".into()))?;
        let nadir = to_pitch.apply(DVec2::new(spec.camera.cx, spec.camera.cy));
        Ok(Pitch {
            spec,
            to_pitch,
            to_image,
            nadir,
        })
    }

    /// The centre of the goal on the left (`-1.0`) or right (`1.0`) goal line.
    pub fn goal_centre(&self, side: f64) -> DVec2 {
        DVec2::new(side.signum() * self.spec.length / 2.0, 0.0)
    }

    /// Correct a plate position (mm) for the plate's height.
    pub fn parallax(&self, at: DVec2) -> DVec2 {
        super::geometry::parallax(
            at,
            self.nadir,
            self.spec.camera.height,
            self.spec.camera.plate_height,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_built_in_pitches_load() {
        for n in [0, 1] {
            let p = Pitch::built_in(n).unwrap();
            assert_eq!(p.spec.image.width, 640);
            // The image corners land on the pitch corners.
            let tl = p
                .to_pitch
                .apply(DVec2::new(p.spec.corners[0].0, p.spec.corners[0].1));
            assert!((tl - DVec2::new(-1455.0, 1065.0)).length() < 1e-6);
        }
        assert!(Pitch::built_in(2).is_err());
    }

    #[test]
    fn pitch_0_is_five_mm_a_pixel() {
        let p = Pitch::built_in(0).unwrap();
        let a = p.to_pitch.apply(DVec2::new(327.0, 237.0));
        let b = p.to_pitch.apply(DVec2::new(337.0, 227.0));
        assert!(a.length() < 1e-6, "{a}");
        assert!((b - DVec2::new(50.0, 50.0)).length() < 1e-6, "{b}");
        assert!(
            (p.nadir - DVec2::new(40.95, -28.1)).length() < 1e-6,
            "{}",
            p.nadir
        );
    }

    #[test]
    fn errors_name_the_file_line_or_field() {
        let text = BUILT_IN[0]
            .1
            .replacen("goal_mouth: 650.0", "goal_mouth: 650.0,,", 1);
        let err = Pitch::parse(&text, "x.ron").unwrap_err().to_string();
        assert!(err.starts_with("x.ron:"), "{err}");
        let text = BUILT_IN[0]
            .1
            .replacen("goal_mouth: 650.0", "goal_mouht: 650.0", 1);
        let err = Pitch::parse(&text, "x.ron").unwrap_err().to_string();
        let line = BUILT_IN[0]
            .1
            .lines()
            .position(|l| l.contains("goal_mouth: 650.0"))
            .unwrap()
            + 1;
        assert!(err.starts_with(&format!("x.ron:{line}:")), "{err}");
        let text = BUILT_IN[0].1.replacen("width: 2130.0", "width: -5.0", 1);
        let err = Pitch::parse(&text, "x.ron").unwrap_err().to_string();
        assert!(err.contains("width") && err.contains("positive"), "{err}");
        let text = BUILT_IN[0].1.replacen(
            "(618.0, 24.0), (618.0, 450.0)",
            "(36.0, 24.0), (36.0, 24.0)",
            1,
        );
        assert!(
            Pitch::parse(&text, "x.ron")
                .unwrap_err()
                .to_string()
                .contains("corners")
        );
    }

    #[test]
    fn image_sizes_and_frame_rates_have_ranges() {
        let text = BUILT_IN[0].1;
        for (from, to, want) in [
            (
                "fps: 25",
                "fps: 0",
                "capture.fps: must be 1 to 240 frames a second, not 0",
            ),
            ("fps: 25", "fps: 100000", "capture.fps: must be 1 to 240"),
            (
                "image: (width: 640",
                "image: (width: 100000",
                "image.width: must be 16 to 8192 px, not 100000",
            ),
            (
                "height: 480, fps",
                "height: 0, fps",
                "capture.height: must be 16 to 8192 px",
            ),
        ] {
            assert!(text.contains(from), "{from}");
            let e = Pitch::parse(&text.replacen(from, to, 1), "p.ron").unwrap_err();
            assert!(e.to_string().contains(want), "{e}");
        }
    }
}
