//! Synthetic camera frames: plates and ball drawn at given poses on a background.
//!
//! Markers are drawn in undistorted image space (through the pitch's
//! homography), then the lens distortion is applied, blurred, noised and
//! composited onto the background: a real empty-pitch frame, or a
//! procedural pitch with carpet texture, lines and walls. Tests use it now;
//! the simulator's camera will too.

use glam::DVec2;
use opencv::core::{self, Mat, Point, Scalar, Size, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use super::VisionError;
use super::lens::Lens;
use crate::world::{Pitch, PlateColor, TeamColor};

/// Fractional bits of drawing coordinates (1/16 px).
const SHIFT: i32 = 4;

/// BGR colours inside both built-in pitches' HSV ranges.
pub fn bgr(colour: Marker) -> Scalar {
    match colour {
        Marker::Red => Scalar::new(30.0, 30.0, 230.0, 0.0),
        Marker::Yellow => Scalar::new(0.0, 245.0, 255.0, 0.0),
        Marker::Blue => Scalar::new(240.0, 125.0, 0.0, 0.0),
        Marker::Green => Scalar::new(80.0, 255.0, 80.0, 0.0),
        Marker::Pink => Scalar::new(205.0, 80.0, 245.0, 0.0),
    }
}

/// The colours of markers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Marker {
    /// The ball.
    Red,
    /// A yellow team's centre dot.
    Yellow,
    /// A blue team's centre dot.
    Blue,
    /// Green corner dots.
    Green,
    /// Pink corner dots.
    Pink,
}

impl From<TeamColor> for Marker {
    fn from(t: TeamColor) -> Marker {
        match t {
            TeamColor::Blue => Marker::Blue,
            TeamColor::Yellow => Marker::Yellow,
        }
    }
}

impl From<PlateColor> for Marker {
    fn from(p: PlateColor) -> Marker {
        match p {
            PlateColor::Green => Marker::Green,
            PlateColor::Pink => Marker::Pink,
        }
    }
}

/// A robot to draw: pitch-frame mm and heading (radians, counter-clockwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawnRobot {
    /// Team colour.
    pub team: TeamColor,
    /// Plate colour.
    pub plate: PlateColor,
    /// Plate centre, mm.
    pub at: DVec2,
    /// Heading, radians.
    pub heading: f64,
    /// Marker size factor (1.0: the pitch file's sizes).
    pub scale: f64,
}

/// What to draw.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Drawing {
    /// The ball (mm) and its size factor.
    pub ball: Option<(DVec2, f64)>,
    /// The robots.
    pub robots: Vec<DrawnRobot>,
}

/// Draws frames for one pitch.
pub struct Renderer {
    pitch: Pitch,
    lens: Lens,
    background: Mat,
    maps: (Mat, Mat),
    /// Standard deviation of the pixel noise.
    pub noise: f64,
}

impl Renderer {
    /// A renderer over `background` (a frame as the camera sees it), or a
    /// procedural pitch when `None`.
    pub fn new(pitch: &Pitch, background: Option<Mat>) -> Result<Renderer, VisionError> {
        let lens = Lens::of(pitch);
        let size = super::lens::frame_size(pitch);
        let maps = lens.distort_maps(size)?;
        let background = match background {
            Some(b) => b,
            None => {
                let flat = procedural(pitch, size)?;
                let mut out = Mat::default();
                super::lens::remap(&flat, &mut out, &maps, true)?;
                out
            }
        };
        Ok(Renderer {
            pitch: pitch.clone(),
            lens,
            background,
            maps,
            noise: 2.0,
        })
    }

    /// Where a pitch point appears in the frame (distorted pixels).
    pub fn pixel(&self, mm: DVec2) -> DVec2 {
        self.lens.distort(self.pitch.to_image.apply(mm))
    }

    fn undistorted(&self, mm: DVec2) -> Point {
        let p = self.pitch.to_image.apply(mm) * f64::from(1 << SHIFT);
        Point::new(p.x.round() as i32, p.y.round() as i32)
    }

    fn disc(
        &self,
        layer: &mut Mat,
        mask: &mut Mat,
        at: DVec2,
        diameter: f64,
        colour: Scalar,
    ) -> Result<(), VisionError> {
        let centre = self.undistorted(at);
        let edge = self
            .pitch
            .to_image
            .apply(at + DVec2::new(diameter / 2.0, 0.0));
        let r = ((edge - self.pitch.to_image.apply(at)).length() * f64::from(1 << SHIFT)).round()
            as i32;
        imgproc::circle(layer, centre, r, colour, -1, imgproc::LINE_AA, SHIFT)?;
        imgproc::circle(
            mask,
            centre,
            r,
            Scalar::all(255.0),
            -1,
            imgproc::LINE_AA,
            SHIFT,
        )?;
        Ok(())
    }

    /// Draw a frame with `noise_seed` for its pixel noise.
    pub fn render(&self, drawing: &Drawing, noise_seed: u64) -> Result<Mat, VisionError> {
        let size = self.background.size()?;
        let mut layer = Mat::new_size_with_default(size, core::CV_8UC3, Scalar::all(0.0))?;
        let mut mask = Mat::new_size_with_default(size, core::CV_8UC1, Scalar::all(0.0))?;
        let v = self.pitch.spec.vision;
        for r in &drawing.robots {
            let f = DVec2::new(r.heading.cos(), r.heading.sin());
            let l = DVec2::new(-f.y, f.x);
            let half = v.plate * r.scale / 2.0;
            let corners: Vector<Point> = [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)]
                .into_iter()
                .map(|(a, b)| self.undistorted(r.at + f * (a * half) + l * (b * half)))
                .collect();
            imgproc::fill_convex_poly(
                &mut layer,
                &corners,
                Scalar::new(20.0, 20.0, 20.0, 0.0),
                imgproc::LINE_AA,
                SHIFT,
            )?;
            imgproc::fill_convex_poly(
                &mut mask,
                &corners,
                Scalar::all(255.0),
                imgproc::LINE_AA,
                SHIFT,
            )?;
            self.disc(
                &mut layer,
                &mut mask,
                r.at,
                v.centre_dot * r.scale,
                bgr(r.team.into()),
            )?;
            let o = v.corner_offset * r.scale;
            let other = match r.plate {
                PlateColor::Green => PlateColor::Pink,
                PlateColor::Pink => PlateColor::Green,
            };
            // The odd dot at the back-left corner; the other three are the plate colour.
            for (a, b) in [(-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
                let colour = if (a, b) == (-1.0, 1.0) {
                    other
                } else {
                    r.plate
                };
                self.disc(
                    &mut layer,
                    &mut mask,
                    r.at + f * (a * o) + l * (b * o),
                    v.corner_dot * r.scale,
                    bgr(colour.into()),
                )?;
            }
        }
        if let Some((at, scale)) = drawing.ball {
            self.disc(&mut layer, &mut mask, at, v.ball * scale, bgr(Marker::Red))?;
        }
        let (mut dl, mut dm) = (Mat::default(), Mat::default());
        super::lens::remap(&layer, &mut dl, &self.maps, false)?;
        super::lens::remap(&mask, &mut dm, &self.maps, false)?;
        // Blend by the mask's coverage, so antialiased edges stay soft.
        let mut out = self.background.try_clone()?;
        let mut alpha = Mat::default();
        dm.convert_to(&mut alpha, core::CV_32F, 1.0 / 255.0, 0.0)?;
        let mut alpha3 = Mat::default();
        imgproc::cvt_color(&alpha, &mut alpha3, imgproc::COLOR_GRAY2BGR, 0)?;
        let (mut fg, mut bg) = (Mat::default(), Mat::default());
        dl.convert_to(&mut fg, core::CV_32FC3, 1.0, 0.0)?;
        out.convert_to(&mut bg, core::CV_32FC3, 1.0, 0.0)?;
        let mut inv = Mat::default();
        core::subtract(&Scalar::all(1.0), &alpha3, &mut inv, &core::no_array(), -1)?;
        let (mut a, mut b, mut sum) = (Mat::default(), Mat::default(), Mat::default());
        core::multiply(&fg, &alpha3, &mut a, 1.0, -1)?;
        core::multiply(&bg, &inv, &mut b, 1.0, -1)?;
        core::add(&a, &b, &mut sum, &core::no_array(), -1)?;
        let mut blended = Mat::default();
        sum.convert_to(&mut blended, core::CV_8UC3, 1.0, 0.0)?;
        // The optics blur a little; the sensor adds noise.
        let mut soft = Mat::default();
        imgproc::gaussian_blur(
            &blended,
            &mut soft,
            Size::new(3, 3),
            0.45,
            0.45,
            core::BORDER_DEFAULT,
        )?;
        if self.noise <= 0.0 {
            return Ok(soft);
        }
        core::set_rng_seed(noise_seed as i32)?;
        let mut noise = Mat::new_size_with_default(size, core::CV_8UC3, Scalar::all(0.0))?;
        core::randn(&mut noise, &Scalar::all(128.0), &Scalar::all(self.noise))?;
        let mut noisy = Mat::default();
        core::add_weighted(&soft, 1.0, &noise, 1.0, -128.0, &mut noisy, -1)?;
        out = noisy;
        Ok(out)
    }
}

/// A procedural pitch in undistorted image space: a speckled carpet, white
/// lines, the goal boxes and wooden walls outside the playing area.
fn procedural(pitch: &Pitch, size: Size) -> Result<Mat, VisionError> {
    let mut img =
        Mat::new_size_with_default(size, core::CV_8UC3, Scalar::new(60.0, 120.0, 150.0, 0.0))?;
    let to = |x: f64, y: f64| {
        let p = pitch.to_image.apply(DVec2::new(x, y));
        Point::new(p.x.round() as i32, p.y.round() as i32)
    };
    let (hl, hw) = (pitch.spec.length / 2.0, pitch.spec.width / 2.0);
    let field: Vector<Point> = [to(-hl, hw), to(hl, hw), to(hl, -hw), to(-hl, -hw)]
        .into_iter()
        .collect();
    imgproc::fill_convex_poly(
        &mut img,
        &field,
        Scalar::new(70.0, 80.0, 75.0, 0.0),
        imgproc::LINE_8,
        0,
    )?;
    let mut carpet = Mat::new_size_with_default(size, core::CV_8UC3, Scalar::all(0.0))?;
    core::set_rng_seed(7)?;
    core::randn(&mut carpet, &Scalar::all(128.0), &Scalar::all(12.0))?;
    let mut textured = Mat::default();
    core::add_weighted(&img, 1.0, &carpet, 1.0, -128.0, &mut textured, -1)?;
    let white = Scalar::new(215.0, 215.0, 210.0, 0.0);
    imgproc::polylines(
        &mut textured,
        &Vector::<Vector<Point>>::from_iter([field]),
        true,
        white,
        2,
        imgproc::LINE_AA,
        0,
    )?;
    imgproc::line(
        &mut textured,
        to(0.0, hw),
        to(0.0, -hw),
        white,
        2,
        imgproc::LINE_AA,
        0,
    )?;
    imgproc::line(
        &mut textured,
        to(-hl, 0.0),
        to(hl, 0.0),
        white,
        2,
        imgproc::LINE_AA,
        0,
    )?;
    for s in [-1.0, 1.0] {
        let box_: Vector<Point> = [
            to(s * hl, 600.0),
            to(s * (hl - 650.0), 600.0),
            to(s * (hl - 650.0), -600.0),
            to(s * hl, -600.0),
        ]
        .into_iter()
        .collect();
        imgproc::polylines(
            &mut textured,
            &Vector::<Vector<Point>>::from_iter([box_]),
            false,
            white,
            2,
            imgproc::LINE_AA,
            0,
        )?;
    }
    Ok(textured)
}
