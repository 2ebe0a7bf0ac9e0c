//! The previous pipeline's blob finder (undistort, blur, HSV, thresholds, contours), kept as the reference the lookup-table pipeline is checked against.
//!
//! It undistorts and blurs the whole frame, converts it to HSV, thresholds
//! every colour through per-channel tables, and finds each colour's blobs
//! as OpenCV contours, with the corner colours' hysteresis. The tests
//! compare its blob centres with [`super::pipeline::Pipeline::blobs`]'.

use glam::DVec2;
use opencv::core::{self, Mat, Point, Scalar, Size, Vector};
use opencv::imgproc;

use super::VisionError;
use super::classify::channel_tables;
use super::classify::ranges;
use super::classify::{COLOURS, bit};
use super::lens::Lens;
use super::pipeline::Blob;
use super::render::Marker;
use crate::world::Pitch;
use crate::world::pitch::HsvRange;
use opencv::prelude::*;

/// Channel tables as OpenCV `Mat`s, for `core::lut`.
fn lookup_mats(ranges: &[(Marker, HsvRange)]) -> Result<[Mat; 3], VisionError> {
    let tables = channel_tables(ranges, bit);
    let make = |t: &[u8; 256]| -> Result<Mat, VisionError> { Ok(Mat::from_slice(t)?.try_clone()?) };
    Ok([make(&tables[0])?, make(&tables[1])?, make(&tables[2])?])
}

/// The previous pipeline's steps up to its blobs.
pub struct Reference {
    blur: i32,
    maps: (Mat, Mat),
    crop: Mat,
    tables: [Mat; 3],
    weak_v: Mat,
    lens: Lens,
}

impl Reference {
    /// Set up for a pitch.
    pub fn new(pitch: &Pitch) -> Result<Reference, VisionError> {
        let lens = Lens::of(pitch);
        let size = super::lens::frame_size(pitch);
        let crop = super::classify::crop_mask(&pitch.spec.crop, size.width, size.height)?;
        let ranges = ranges(pitch);
        let f = pitch.spec.vision.hysteresis.clamp(0.0, 1.0);
        let relax = |x: u16| (f64::from(x) * f).floor() as u16;
        let weak = ranges.map(|(c, ((h0, s0, v0), hi))| match c {
            Marker::Green | Marker::Pink => (c, ((h0, s0, relax(v0)), hi)),
            _ => (c, ((h0, s0, v0), hi)),
        });
        let [_, _, weak_v] = lookup_mats(&weak)?;
        Ok(Reference {
            blur: pitch.spec.vision.blur.max(1) | 1,
            maps: lens.undistort_maps(size)?,
            crop,
            tables: lookup_mats(&ranges)?,
            weak_v,
            lens,
        })
    }

    /// Every colour's blobs in a BGR frame, centres in undistorted pixels.
    pub fn blobs(&self, frame: &Mat) -> Result<Vec<Blob>, VisionError> {
        let mut undistorted = Mat::default();
        super::lens::remap(frame, &mut undistorted, &self.maps, false)?;
        let mut blurred = Mat::default();
        let k = self.blur;
        imgproc::gaussian_blur(
            &undistorted,
            &mut blurred,
            Size::new(k, k),
            0.0,
            0.0,
            core::BORDER_DEFAULT,
        )?;
        let mut hsv = Mat::default();
        imgproc::cvt_color(&blurred, &mut hsv, imgproc::COLOR_BGR2HSV, 0)?;
        let mut channels: Vector<Mat> = Vector::new();
        core::split(&hsv, &mut channels)?;
        let mut bits: [Mat; 3] = Default::default();
        for (i, b) in bits.iter_mut().enumerate() {
            core::lut(&channels.get(i)?, &self.tables[i], b)?;
        }
        let and = |a: &Mat, b: &Mat| -> Result<Mat, VisionError> {
            let mut out = Mat::default();
            core::bitwise_and(a, b, &mut out, &core::no_array())?;
            Ok(out)
        };
        let hs = and(&and(&bits[0], &bits[1])?, &self.crop)?;
        let strong = and(&hs, &bits[2])?;
        let mut weak_v = Mat::default();
        core::lut(&channels.get(2)?, &self.weak_v, &mut weak_v)?;
        let weak = and(&hs, &weak_v)?;
        let mut out = Vec::new();
        for colour in COLOURS {
            let b = Scalar::all(f64::from(bit(colour)));
            let mut mask = Mat::default();
            core::bitwise_and(&weak, &b, &mut mask, &core::no_array())?;
            let mut strict = Mat::default();
            core::bitwise_and(&strong, &b, &mut strict, &core::no_array())?;
            let mut contours: Vector<Vector<Point>> = Vector::new();
            imgproc::find_contours(
                &mask,
                &mut contours,
                imgproc::RETR_EXTERNAL,
                imgproc::CHAIN_APPROX_NONE,
                Point::new(0, 0),
            )?;
            for c in contours.iter() {
                let rect = imgproc::bounding_rect(&c)?;
                if core::count_non_zero(&Mat::roi(&strict, rect)?)? == 0 {
                    continue;
                }
                let m = imgproc::moments(&Mat::roi(&mask, rect)?, true)?;
                if m.m00 <= 0.0 {
                    continue;
                }
                let at = DVec2::new(
                    f64::from(rect.x) + m.m10 / m.m00,
                    f64::from(rect.y) + m.m01 / m.m00,
                );
                let (mut centre, mut radius) = (core::Point2f::default(), 0f32);
                imgproc::min_enclosing_circle(&c, &mut centre, &mut radius)?;
                out.push(Blob {
                    colour,
                    at,
                    raw: self.lens.distort(at),
                    area: m.m00,
                    radius: f64::from(radius) + 0.5,
                });
            }
        }
        Ok(out)
    }
}
