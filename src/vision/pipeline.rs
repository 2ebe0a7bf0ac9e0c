//! The detection pipeline (spec section 6): undistort, blur, crop, HSV,
//! thresholds, contours, size and shape filters, plates and ball.
//!
//! Plates: a team-colour centre dot (blue or yellow) with the corner dots
//! (green or pink) around it; the majority corner colour names the robot;
//! the odd dot sits at the plate's back-left corner, so the heading is the
//! direction from it to the centre turned `heading_offset` (45) degrees
//! counter-clockwise. Ball: a red blob of plausible size and roundness that
//! is not on a plate. Positions: `px` in the input frame (the undistorted
//! centroid mapped back through the lens), `mm` in the pitch frame.

use glam::DVec2;
use opencv::core::{self, Mat, Point, Scalar, Size, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use super::VisionError;
use super::lens::Lens;
use super::render::Marker;
use crate::world::pitch::HsvRange;
use crate::world::{BallDetection, Pitch, PlateColor, RobotDetection, TeamColor};

/// A coloured blob in the undistorted image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blob {
    /// Its colour.
    pub colour: Marker,
    /// Centroid, undistorted pixels.
    pub at: DVec2,
    /// Area, pixels.
    pub area: f64,
    /// Radius of the enclosing circle, pixels.
    pub radius: f64,
}

/// What one frame showed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameDetections {
    /// The ball, if found.
    pub ball: Option<BallDetection>,
    /// The plates found.
    pub robots: Vec<RobotDetection>,
}

/// The pipeline for one pitch, with its undistortion maps and crop mask
/// computed once.
pub struct Pipeline {
    pitch: Pitch,
    lens: Lens,
    maps: (Mat, Mat),
    crop: Mat,
    tables: [Mat; 3],
    weak_v: Mat,
    // Scratch images, reused between frames.
    undistorted: Mat,
    blurred: Mat,
    hsv: Mat,
    channels: Vector<Mat>,
    bits: [Mat; 3],
    scratch: Mat,
    colours: Mat,
    weak: Mat,
    mask: Mat,
    strong: Mat,
}

/// The bit of each colour in the per-pixel colour mask.
fn bit(colour: Marker) -> u8 {
    match colour {
        Marker::Red => 1,
        Marker::Yellow => 2,
        Marker::Blue => 4,
        Marker::Green => 8,
        Marker::Pink => 16,
    }
}

/// Lookup tables for H, S and V: entry `x` has the bit of every colour
/// whose range admits `x` in that channel (red's hue wraps past 180). The
/// AND of the three lookups is every colour's threshold in one pass.
fn lookup_tables(ranges: &[(Marker, HsvRange)]) -> Result<[Mat; 3], VisionError> {
    let mut tables = [[0u8; 256]; 3];
    for &(colour, ((h0, s0, v0), (h1, s1, v1))) in ranges {
        for x in 0..256u16 {
            let hue =
                (h0..=h1).contains(&x) || (h1 > 180 && x + 180 <= h1 && x + 180 >= h0.max(180));
            let lows = [hue, (s0..=s1).contains(&x), (v0..=v1).contains(&x)];
            for (t, ok) in tables.iter_mut().zip(lows) {
                if ok {
                    t[usize::from(x)] |= bit(colour);
                }
            }
        }
    }
    let make = |t: &[u8; 256]| -> Result<Mat, VisionError> { Ok(Mat::from_slice(t)?.try_clone()?) };
    Ok([make(&tables[0])?, make(&tables[1])?, make(&tables[2])?])
}

/// The pixels of a BGR frame inside one HSV range, as the pipeline
/// thresholds them (255 inside, 0 outside): the preview of a calibration.
pub fn colour_mask(frame: &Mat, range: HsvRange) -> Result<Mat, VisionError> {
    let tables = lookup_tables(&[(Marker::Red, range)])?;
    let mut hsv = Mat::default();
    imgproc::cvt_color(frame, &mut hsv, imgproc::COLOR_BGR2HSV, 0)?;
    let mut channels: Vector<Mat> = Vector::new();
    core::split(&hsv, &mut channels)?;
    let mut mask = Mat::default();
    for (i, table) in tables.iter().enumerate() {
        let mut looked = Mat::default();
        core::lut(&channels.get(i)?, table, &mut looked)?;
        if i == 0 {
            mask = looked;
        } else {
            let mut both = Mat::default();
            core::bitwise_and(&mask, &looked, &mut both, &core::no_array())?;
            mask = both;
        }
    }
    let mut out = Mat::default();
    imgproc::threshold(&mask, &mut out, 0.0, 255.0, imgproc::THRESH_BINARY)?;
    Ok(out)
}

impl Pipeline {
    /// Set up for a pitch and frames of its image size.
    pub fn new(pitch: &Pitch) -> Result<Pipeline, VisionError> {
        let lens = Lens::of(pitch);
        let size = super::lens::frame_size(pitch);
        let maps = lens.undistort_maps(size)?;
        let mut crop = Mat::new_size_with_default(size, core::CV_8UC1, Scalar::all(0.0))?;
        let polygon: Vector<Point> = pitch
            .spec
            .crop
            .iter()
            .map(|&(x, y)| Point::new(x.round() as i32, y.round() as i32))
            .collect();
        imgproc::fill_poly(
            &mut crop,
            &Vector::<Vector<Point>>::from_iter([polygon]),
            Scalar::all(255.0),
            imgproc::LINE_8,
            0,
            Point::new(0, 0),
        )?;
        let h = pitch.spec.hsv;
        let ranges = [
            (Marker::Red, h.red),
            (Marker::Yellow, h.yellow),
            (Marker::Blue, h.blue),
            (Marker::Green, h.green),
            (Marker::Pink, h.pink),
        ];
        let tables = lookup_tables(&ranges)?;
        let f = pitch.spec.vision.hysteresis.clamp(0.0, 1.0);
        let relax = |x: u16| (f64::from(x) * f).floor() as u16;
        let weak = ranges.map(|(c, ((h0, s0, v0), hi))| match c {
            Marker::Green | Marker::Pink => (c, ((h0, s0, relax(v0)), hi)),
            _ => (c, ((h0, s0, v0), hi)),
        });
        let [_, _, weak_v] = lookup_tables(&weak)?;
        Ok(Pipeline {
            pitch: pitch.clone(),
            lens,
            maps,
            crop,
            tables,
            weak_v,
            undistorted: Mat::default(),
            blurred: Mat::default(),
            hsv: Mat::default(),
            channels: Vector::new(),
            bits: [Mat::default(), Mat::default(), Mat::default()],
            scratch: Mat::default(),
            colours: Mat::default(),
            weak: Mat::default(),
            mask: Mat::default(),
            strong: Mat::default(),
        })
    }

    /// Blobs of one colour in the current HSV image: connected pixels of
    /// the relaxed range holding at least one of the range itself.
    fn blobs(&mut self, colour: Marker) -> Result<Vec<Blob>, VisionError> {
        let bit = Scalar::all(f64::from(bit(colour)));
        core::bitwise_and(&self.weak, &bit, &mut self.mask, &core::no_array())?;
        core::bitwise_and(&self.colours, &bit, &mut self.strong, &core::no_array())?;
        let mut contours: Vector<Vector<Point>> = Vector::new();
        imgproc::find_contours(
            &self.mask,
            &mut contours,
            imgproc::RETR_EXTERNAL,
            imgproc::CHAIN_APPROX_NONE,
            Point::new(0, 0),
        )?;
        let mut out = Vec::new();
        for c in contours.iter() {
            // Area from the filled region (contour area undercounts tiny blobs).
            let rect = imgproc::bounding_rect(&c)?;
            if core::count_non_zero(&Mat::roi(&self.strong, rect)?)? == 0 {
                continue;
            }
            let roi = Mat::roi(&self.mask, rect)?;
            let m = imgproc::moments(&roi, true)?;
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
                area: m.m00,
                radius: f64::from(radius) + 0.5,
            });
        }
        Ok(out)
    }

    /// Expected blob area in pixels for a marker of `diameter` mm, with the
    /// tolerance both ways (and slack for blur and pixel edges).
    fn area_range(&self, diameter: f64) -> (f64, f64) {
        let v = self.pitch.spec.vision;
        let r = diameter / 2.0 / v.mm_per_px;
        let lo = std::f64::consts::PI * (r * (1.0 - v.size_tolerance)).powi(2) * 0.2;
        let hi = std::f64::consts::PI * (r * (1.0 + v.size_tolerance)).powi(2) * 1.6 + 4.0;
        (lo, hi)
    }

    /// Undistorted pixel to pitch mm, and to a detection's input-frame pixel.
    fn coordinates(&self, at: DVec2) -> (DVec2, DVec2) {
        (self.lens.distort(at), self.pitch.to_pitch.apply(at))
    }

    /// Run the pipeline on one BGR frame.
    pub fn process(&mut self, frame: &Mat) -> Result<FrameDetections, VisionError> {
        let want = super::lens::frame_size(&self.pitch);
        if frame.size()? != want {
            return Err(VisionError::Frame(format!(
                "a {}x{} frame; the pitch wants {}x{}: give the pitch file this camera's \
                 image size, or the frames the pitch was calibrated on",
                frame.cols(),
                frame.rows(),
                want.width,
                want.height
            )));
        }
        if frame.typ() != core::CV_8UC3 {
            let bits = match frame.depth() {
                core::CV_8U | core::CV_8S => 8,
                core::CV_16U | core::CV_16S | core::CV_16F => 16,
                core::CV_64F => 64,
                _ => 32,
            };
            return Err(VisionError::Frame(format!(
                "a {}-channel {bits}-bit frame; the pitch wants 8-bit colour (3 channels, BGR)",
                frame.channels()
            )));
        }
        super::lens::remap(frame, &mut self.undistorted, &self.maps, false)?;
        let k = self.pitch.spec.vision.blur.max(1) | 1;
        imgproc::gaussian_blur(
            &self.undistorted,
            &mut self.blurred,
            Size::new(k, k),
            0.0,
            0.0,
            core::BORDER_DEFAULT,
        )?;
        imgproc::cvt_color(&self.blurred, &mut self.hsv, imgproc::COLOR_BGR2HSV, 0)?;
        // Every colour's threshold at once: look up H, S and V, AND the bits.
        core::split(&self.hsv, &mut self.channels)?;
        for (i, bits) in self.bits.iter_mut().enumerate() {
            core::lut(&self.channels.get(i)?, &self.tables[i], bits)?;
        }
        let [h, s, v] = &mut self.bits;
        // H and S inside the crop, then the V of the range and of the
        // hysteresis's wider one.
        core::bitwise_and(&*h, &*s, &mut self.scratch, &core::no_array())?;
        core::bitwise_and(&self.scratch, &self.crop, h, &core::no_array())?;
        core::bitwise_and(&*h, &*v, &mut self.colours, &core::no_array())?;
        core::lut(&self.channels.get(2)?, &self.weak_v, v)?;
        core::bitwise_and(&*h, &*v, &mut self.weak, &core::no_array())?;
        let v = self.pitch.spec.vision;
        let (c_lo, c_hi) = self.area_range(v.centre_dot);
        let (d_lo, d_hi) = self.area_range(v.corner_dot);
        let (b_lo, b_hi) = self.area_range(v.ball);
        let mut corners = self.blobs(Marker::Green)?;
        corners.extend(self.blobs(Marker::Pink)?);
        corners.retain(|b| (d_lo..=d_hi).contains(&b.area));
        let mut robots = Vec::new();
        let mut plates = Vec::new();
        for team in [TeamColor::Blue, TeamColor::Yellow] {
            for centre in self.blobs(team.into())? {
                if !(c_lo..=c_hi).contains(&centre.area) {
                    continue;
                }
                if let Some(r) = self.plate(team, &centre, &corners) {
                    plates.push((centre.at, centre.area, r));
                }
            }
        }
        // One robot per team and plate colour: of look-alikes, the one whose
        // centre dot has the expected size.
        let expected = std::f64::consts::PI * (v.centre_dot / 2.0 / v.mm_per_px).powi(2);
        plates.sort_by(|a, b| (a.1 - expected).abs().total_cmp(&(b.1 - expected).abs()));
        for (_, _, r) in &plates {
            if !robots
                .iter()
                .any(|k: &RobotDetection| k.team == r.team && k.plate == r.plate)
            {
                robots.push(*r);
            }
        }
        let plates: Vec<DVec2> = plates.iter().map(|p| p.0).collect();
        let plate_px = v.plate / v.mm_per_px;
        let mut ball = None;
        let mut best = 0.0;
        for b in self.blobs(Marker::Red)? {
            let round = b.area / (std::f64::consts::PI * b.radius * b.radius);
            let on_plate = plates
                .iter()
                .any(|p| (*p - b.at).length() < plate_px * 0.75);
            if (b_lo..=b_hi).contains(&b.area)
                && round >= v.ball_roundness
                && !on_plate
                && b.area > best
            {
                best = b.area;
                let (px, mm) = self.coordinates(b.at);
                ball = Some(BallDetection { px, mm });
            }
        }
        Ok(FrameDetections { ball, robots })
    }

    /// A plate around `centre`, if its corner dots are there.
    fn plate(&self, team: TeamColor, centre: &Blob, corners: &[Blob]) -> Option<RobotDetection> {
        let v = self.pitch.spec.vision;
        let expected = v.corner_offset * std::f64::consts::SQRT_2 / v.mm_per_px;
        let (lo, hi) = (
            expected * (1.0 - v.size_tolerance) - 1.5,
            expected * (1.0 + v.size_tolerance) + 1.5,
        );
        let mut around: Vec<&Blob> = corners
            .iter()
            .filter(|b| (lo..=hi).contains(&(b.at - centre.at).length()))
            .collect();
        if around.len() < 3 {
            return None;
        }
        // The four nearest to the expected distance.
        around.sort_by(|a, b| {
            let da = ((a.at - centre.at).length() - expected).abs();
            let db = ((b.at - centre.at).length() - expected).abs();
            da.total_cmp(&db)
        });
        around.truncate(4);
        // The dots must sit at the corners of a square around the centre:
        // their angles, times four, agree (mean resultant length near 1).
        let sum = around.iter().fold(DVec2::ZERO, |acc, b| {
            let d = b.at - centre.at;
            let a = 4.0 * d.y.atan2(d.x);
            acc + DVec2::new(a.cos(), a.sin())
        });
        if sum.length() / (around.len() as f64) < 0.85 {
            return None;
        }
        // And on a black plate: halfway between the centre and the middle of
        // each side (between two corner dots, away from every dot) it is dark.
        let mut by_angle: Vec<DVec2> = around.iter().map(|b| b.at - centre.at).collect();
        by_angle.sort_by(|a, b| a.y.atan2(a.x).total_cmp(&b.y.atan2(b.x)));
        let dark = (0..by_angle.len())
            .filter(|&i| {
                let side = (by_angle[i] + by_angle[(i + 1) % by_angle.len()]) / 2.0;
                let probe = centre.at + side * 0.8;
                let (x, y) = (probe.x.round() as i32, probe.y.round() as i32);
                self.hsv
                    .at_2d::<core::Vec3b>(y, x)
                    .is_ok_and(|p| p[2] < 110)
            })
            .count();
        if dark < 2 {
            return None;
        }
        let green = around.iter().filter(|b| b.colour == Marker::Green).count();
        let pink = around.len() - green;
        let (plate, majority) = if green >= pink {
            (PlateColor::Green, Marker::Green)
        } else {
            (PlateColor::Pink, Marker::Pink)
        };
        let odd_at = match around
            .iter()
            .filter(|b| b.colour != majority)
            .collect::<Vec<_>>()[..]
        {
            [odd] => odd.at,
            // Three of one colour and the odd one unseen: it is the fourth
            // corner of the square (the four corners sum to four centres).
            [] if around.len() == 3 => centre.at * 4.0 - around.iter().map(|b| b.at).sum::<DVec2>(),
            _ => return None,
        };
        let (px, mm) = self.coordinates(centre.at);
        let odd_mm = self.pitch.to_pitch.apply(odd_at);
        let d = mm - odd_mm;
        let heading =
            crate::world::geometry::wrap_angle(d.y.atan2(d.x) + v.heading_offset.to_radians());
        Some(RobotDetection {
            team,
            plate,
            px,
            mm,
            heading,
        })
    }
}
