//! The detection pipeline (spec section 6): colour classes of the raw frame, blobs, size and shape filters, plates and ball.
//!
//! The raw frame's pixels inside the pitch crop go through one lookup table
//! to their colour classes, and run-length connected components give the
//! blobs ([`super::classify`]); only the blob centres are corrected for the
//! lens. Nothing is undistorted or blurred whole (the 2016 steps, kept in
//! the `reference` module to check this against).
//!
//! Plates: a team-colour centre dot (blue or yellow) with the corner dots
//! (green or pink) around it; the majority corner colour names the robot;
//! the odd dot sits at the plate's back-left corner, so the heading is the
//! direction from it to the centre turned `heading_offset` (45) degrees
//! counter-clockwise. Ball: a red blob of plausible size and roundness that
//! is not on a plate. Positions: `px` in the input frame (the blob's
//! centroid there), `mm` in the pitch frame (from the centroid with the
//! lens taken out).

use glam::DVec2;
use opencv::core::{self, Mat};
use opencv::imgproc;
use opencv::prelude::*;

use super::VisionError;
use super::blobs::Blobs;
use super::classify::{ColourTable, Spans, bit, channel_tables, classes_of_hsv, ranges};
use super::lens::Lens;
use super::render::Marker;
use crate::world::pitch::HsvRange;
use crate::world::{BallDetection, Pitch, PlateColor, RobotDetection, TeamColor};

/// A coloured blob.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blob {
    /// Its colour.
    pub colour: Marker,
    /// Centroid, undistorted pixels.
    pub at: DVec2,
    /// Centroid in the input frame, pixels.
    pub raw: DVec2,
    /// Area, pixels.
    pub area: f64,
    /// Radius of a circle round it, pixels.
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

/// The pipeline for one pitch, with its colour table and crop spans
/// computed once.
pub struct Pipeline {
    pitch: Pitch,
    lens: Lens,
    spans: Spans,
    table: std::sync::Arc<ColourTable>,
    finder: Blobs,
    /// A continuous copy of a frame that is not.
    copy: Mat,
}

/// The pixels of a BGR frame inside one HSV range, as the pipeline
/// thresholds them (255 inside, 0 outside): the preview of a calibration.
pub fn colour_mask(frame: &Mat, range: HsvRange) -> Result<Mat, VisionError> {
    let mut hsv = Mat::default();
    imgproc::cvt_color(frame, &mut hsv, imgproc::COLOR_BGR2HSV, 0)?;
    let mask = classes_of_hsv(&hsv, &channel_tables(&[(Marker::Red, range)], bit))?;
    let mut out = Mat::default();
    imgproc::threshold(&mask, &mut out, 0.0, 255.0, imgproc::THRESH_BINARY)?;
    Ok(out)
}

/// A frame's bytes, row after row (through `copy` when the frame is not
/// continuous).
fn bytes<'a>(frame: &'a Mat, copy: &'a mut Mat) -> Result<&'a [u8], VisionError> {
    if frame.is_continuous() {
        return Ok(frame.data_bytes()?);
    }
    frame.copy_to(copy)?;
    Ok(copy.data_bytes()?)
}

impl Pipeline {
    /// Set up for a pitch and frames of its image size.
    pub fn new(pitch: &Pitch) -> Result<Pipeline, VisionError> {
        let size = super::lens::frame_size(pitch);
        Ok(Pipeline {
            pitch: pitch.clone(),
            lens: Lens::of(pitch),
            spans: Spans::of_polygon(&pitch.spec.crop, size.width, size.height)?,
            table: ColourTable::shared(&ranges(pitch), pitch.spec.vision.hysteresis)?,
            finder: Blobs::default(),
            copy: Mat::default(),
        })
    }

    /// Take new HSV ranges (the console saved a calibration): the colour
    /// table is compiled again.
    pub fn set_ranges(&mut self, hsv: crate::world::pitch::HsvRanges) -> Result<(), VisionError> {
        let mut pitch = self.pitch.clone();
        pitch.spec.hsv = hsv;
        self.table = ColourTable::shared(&ranges(&pitch), pitch.spec.vision.hysteresis)?;
        self.pitch = pitch;
        Ok(())
    }

    /// Every blob of a checked frame: connected pixels of a colour's class
    /// (the relaxed range for the corner colours) holding at least one
    /// pixel of the range itself, centres corrected for the lens.
    pub fn blobs(&mut self, frame: &Mat) -> Result<Vec<Blob>, VisionError> {
        let mut copy = std::mem::take(&mut self.copy);
        let found = self.blobs_sized(bytes(frame, &mut copy)?, 0.0, f64::INFINITY);
        self.copy = copy;
        Ok(found)
    }

    /// The blobs of a frame's bytes of an area from `lo` to `hi` pixels
    /// (only those are corrected for the lens, the costly part).
    fn blobs_sized(&mut self, frame: &[u8], lo: f64, hi: f64) -> Vec<Blob> {
        let width = self.pitch.spec.image.width as usize;
        let found = self.finder.find(frame, width, &self.spans, &self.table);
        let lens = self.lens;
        found
            .into_iter()
            .filter(|b| b.strong && (lo..=hi).contains(&f64::from(b.area)))
            .map(|b| Blob {
                colour: b.colour,
                at: lens.undistort(b.at),
                raw: b.at,
                area: f64::from(b.area),
                radius: b.radius,
            })
            .collect()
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

    /// HSV's V (the largest of B, G and R) of the frame's pixel at `p`.
    fn value(&self, frame: &[u8], p: DVec2) -> Option<u8> {
        let (w, h) = (
            self.pitch.spec.image.width as i64,
            self.pitch.spec.image.height as i64,
        );
        let (x, y) = (p.x.round() as i64, p.y.round() as i64);
        if !(0..w).contains(&x) || !(0..h).contains(&y) {
            return None;
        }
        let i = ((y * w + x) * 3) as usize;
        frame.get(i..i + 3).map(|p| p[0].max(p[1]).max(p[2]))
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
        let v = self.pitch.spec.vision;
        let (c_lo, c_hi) = self.area_range(v.centre_dot);
        let (d_lo, d_hi) = self.area_range(v.corner_dot);
        let (b_lo, b_hi) = self.area_range(v.ball);
        let mut copy = std::mem::take(&mut self.copy);
        let bytes = bytes(frame, &mut copy)?;
        let blobs = self.blobs_sized(bytes, c_lo.min(d_lo).min(b_lo), c_hi.max(d_hi).max(b_hi));
        let of = |colour: Marker| blobs.iter().filter(move |b| b.colour == colour).copied();
        let corners: Vec<Blob> = of(Marker::Green)
            .chain(of(Marker::Pink))
            .filter(|b| (d_lo..=d_hi).contains(&b.area))
            .collect();
        let mut robots = Vec::new();
        let mut plates = Vec::new();
        for team in [TeamColor::Blue, TeamColor::Yellow] {
            for centre in of(team.into()) {
                if !(c_lo..=c_hi).contains(&centre.area) {
                    continue;
                }
                if let Some(r) = self.plate(bytes, team, &centre, &corners) {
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
        for b in of(Marker::Red) {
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
                ball = Some(BallDetection {
                    px: b.raw,
                    mm: self.pitch.to_pitch.apply(b.at),
                });
            }
        }
        let found = FrameDetections { ball, robots };
        self.copy = copy;
        Ok(found)
    }

    /// A plate around `centre`, if its corner dots are there.
    fn plate(
        &self,
        frame: &[u8],
        team: TeamColor,
        centre: &Blob,
        corners: &[Blob],
    ) -> Option<RobotDetection> {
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
                let probe = self.lens.distort(centre.at + side * 0.8);
                self.value(frame, probe).is_some_and(|v| v < 110)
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
        let (px, mm) = (centre.raw, self.pitch.to_pitch.apply(centre.at));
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
