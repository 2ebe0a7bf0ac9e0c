//! Synthetic camera frames: plates and ball drawn at given poses on a background.
//!
//! Markers are drawn in undistorted image space (through the pitch's
//! homography), then the lens distortion is applied, blurred, noised and
//! composited onto the background: a real empty-pitch frame, or a
//! procedural pitch with carpet texture, lines and walls. The tests and the
//! simulator's `frames` camera use it.
//!
//! Only a box round each marker is composited; the rest of the frame is the
//! background blurred once. The sensor noise is a window of one noise field
//! drawn at the start, placed by each frame's seed. Done over the whole
//! frame, with fresh noise, a frame took 10-30 ms, mostly page faults of its
//! float images and drawing the noise; the boxes are within one grey level
//! of the whole-frame composite.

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
    /// The background through the optics' blur.
    soft_background: Mat,
    /// Sensor noise, a little larger than a frame: its positive part and
    /// its negative part, each as 8-bit levels (a pixel has one or the
    /// other), so that adding it is two saturating 8-bit operations.
    noise_field: Option<(Mat, Mat)>,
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
                let flat = super::backdrop::procedural(pitch, size)?;
                let mut out = Mat::default();
                super::lens::remap(&flat, &mut out, &maps, true)?;
                out
            }
        };
        let soft_background = optics_blur(&background)?;
        let frame = background.size()?;
        let mut field = Mat::new_size_with_default(
            Size::new(frame.width + NOISE_SLACK, frame.height + NOISE_SLACK),
            core::CV_8UC3,
            Scalar::all(0.0),
        )?;
        core::set_rng_seed(0x5eed)?;
        core::randn(&mut field, &Scalar::all(128.0), &Scalar::all(NOISE_SD))?;
        let (mut up, mut down) = (Mat::default(), Mat::default());
        core::subtract(&field, &Scalar::all(128.0), &mut up, &core::no_array(), -1)?;
        core::subtract(
            &Scalar::all(128.0),
            &field,
            &mut down,
            &core::no_array(),
            -1,
        )?;
        Ok(Renderer {
            pitch: pitch.clone(),
            lens,
            background,
            maps,
            soft_background,
            noise_field: Some((up, down)),
        })
    }

    /// The same renderer without sensor noise.
    pub fn noiseless(mut self) -> Renderer {
        self.noise_field = None;
        self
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
        let (layer, mask) = self.draw(drawing, size)?;
        // The sensor's noise: a window of the noise field, placed by the seed.
        let mut rng = fastrand::Rng::with_seed(noise_seed);
        let window = core::Point::new(rng.i32(0..=NOISE_SLACK), rng.i32(0..=NOISE_SLACK));
        self.composite(&layer, &mask, &self.boxes(drawing, size), Some(window))
    }

    /// The markers in undistorted image space: their colours, and a mask of
    /// their coverage.
    fn draw(&self, drawing: &Drawing, size: Size) -> Result<(Mat, Mat), VisionError> {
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
        Ok((layer, mask))
    }

    /// The drawn markers through the lens onto the background, the optics'
    /// blur and, with a `noise` window of the noise field, the sensor noise.
    ///
    /// Only the boxes round the markers differ from the background: each
    /// (boxes that come within 4 px of each other merged first) is
    /// composited and blurred in a patch of the background 2 px larger, and
    /// its middle, 1 px larger than the box, goes into the frame; the rest
    /// is the background as blurred once in `new`. OpenCV's blur of a patch
    /// may round one grey level off its blur of the whole frame.
    fn composite(
        &self,
        layer: &Mat,
        mask: &Mat,
        boxes: &[core::Rect],
        noise: Option<core::Point>,
    ) -> Result<Mat, VisionError> {
        let size = self.background.size()?;
        let mut out = match (noise, &self.noise_field) {
            (Some(at), Some(field)) => noisy(&self.soft_background, field, at)?,
            _ => self.soft_background.try_clone()?,
        };
        for r in merged(boxes, size) {
            let (patch_at, middle) = (grow(r, 2, size), grow(r, 1, size));
            let within = |a: core::Rect| {
                core::Rect::new(a.x - patch_at.x, a.y - patch_at.y, a.width, a.height)
            };
            let mut patch = Mat::roi(&self.background, patch_at)?.try_clone()?;
            self.blend(layer, mask, r)?
                .copy_to(&mut Mat::roi_mut(&mut patch, within(r))?)?;
            let soft = optics_blur(&patch)?;
            let soft = Mat::roi(&soft, within(middle))?.try_clone()?;
            let soft = match (noise, &self.noise_field) {
                (Some(at), Some(field)) => noisy(&soft, field, at + middle.tl())?,
                _ => soft,
            };
            soft.copy_to(&mut Mat::roi_mut(&mut out, middle)?)?;
        }
        Ok(out)
    }

    /// The markers of `drawing` in the frame: a box round each robot's plate
    /// and round the ball, in distorted pixels, with room for antialiasing,
    /// the lens's interpolation and the blur.
    fn boxes(&self, drawing: &Drawing, size: Size) -> Vec<core::Rect> {
        let v = self.pitch.spec.vision;
        let mut shapes: Vec<(DVec2, f64)> = drawing
            .robots
            .iter()
            .map(|r| {
                // The plate's half-diagonal, or the farthest dot's edge.
                let plate = v.plate * r.scale / 2.0 * std::f64::consts::SQRT_2;
                let dots =
                    (v.corner_offset * std::f64::consts::SQRT_2 + v.corner_dot / 2.0) * r.scale;
                (r.at, plate.max(dots))
            })
            .collect();
        if let Some((at, scale)) = drawing.ball {
            shapes.push((at, v.ball * scale / 2.0));
        }
        shapes
            .into_iter()
            .filter_map(|(at, radius)| {
                let corners = [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)]
                    .map(|(a, b)| self.pixel(at + DVec2::new(a, b) * radius));
                let (lo, hi) = corners.iter().fold(
                    (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
                    |(lo, hi), p| (lo.min(*p), hi.max(*p)),
                );
                if !(lo.is_finite() && hi.is_finite()) {
                    return None;
                }
                let clamp = |x: f64, max: i32| (x as i32).clamp(0, max);
                let (x0, y0) = (
                    clamp(lo.x.floor() - BOX_MARGIN, size.width),
                    clamp(lo.y.floor() - BOX_MARGIN, size.height),
                );
                let (x1, y1) = (
                    clamp(hi.x.ceil() + BOX_MARGIN, size.width),
                    clamp(hi.y.ceil() + BOX_MARGIN, size.height),
                );
                (x1 > x0 && y1 > y0).then(|| core::Rect::new(x0, y0, x1 - x0, y1 - y0))
            })
            .collect()
    }

    /// The markers over the background inside `r`: the layer and its mask
    /// through the lens, blended by the mask's coverage so that antialiased
    /// edges stay soft.
    fn blend(&self, layer: &Mat, mask: &Mat, r: core::Rect) -> Result<Mat, VisionError> {
        let (mx, my) = (Mat::roi(&self.maps.0, r)?, Mat::roi(&self.maps.1, r)?);
        let maps = (mx.try_clone()?, my.try_clone()?);
        let (mut dl, mut dm) = (Mat::default(), Mat::default());
        super::lens::remap(layer, &mut dl, &maps, false)?;
        super::lens::remap(mask, &mut dm, &maps, false)?;
        let mut alpha = Mat::default();
        dm.convert_to(&mut alpha, core::CV_32F, 1.0 / 255.0, 0.0)?;
        let mut alpha3 = Mat::default();
        imgproc::cvt_color(&alpha, &mut alpha3, imgproc::COLOR_GRAY2BGR, 0)?;
        let (mut fg, mut bg) = (Mat::default(), Mat::default());
        dl.convert_to(&mut fg, core::CV_32FC3, 1.0, 0.0)?;
        Mat::roi(&self.background, r)?.convert_to(&mut bg, core::CV_32FC3, 1.0, 0.0)?;
        let mut inv = Mat::default();
        core::subtract(&Scalar::all(1.0), &alpha3, &mut inv, &core::no_array(), -1)?;
        let (mut a, mut b, mut sum) = (Mat::default(), Mat::default(), Mat::default());
        core::multiply(&fg, &alpha3, &mut a, 1.0, -1)?;
        core::multiply(&bg, &inv, &mut b, 1.0, -1)?;
        core::add(&a, &b, &mut sum, &core::no_array(), -1)?;
        let mut blended = Mat::default();
        sum.convert_to(&mut blended, core::CV_8UC3, 1.0, 0.0)?;
        Ok(blended)
    }
}

/// Pixels round a marker's box beyond its outline: 1 for antialiasing, 1
/// for the lens's interpolation, 2 to spare for the box of a curved edge.
const BOX_MARGIN: f64 = 4.0;

/// The optics' blur, a 3x3 Gaussian of this sigma.
const BLUR_SIGMA: f64 = 0.45;

/// The noise field is this many pixels wider and taller than a frame, so
/// that each frame's window of it sits at one of 33 x 33 places.
const NOISE_SLACK: i32 = 32;

/// The sensor noise's standard deviation, in grey levels.
const NOISE_SD: f64 = 2.0;

/// `image` plus the noise field's window at `at` (the same as adding the
/// signed noise and saturating once: where a pixel's noise is up, its down
/// part is 0, and the other way round).
fn noisy(image: &Mat, (up, down): &(Mat, Mat), at: core::Point) -> Result<Mat, VisionError> {
    let size = image.size()?;
    let window = core::Rect::new(at.x, at.y, size.width, size.height);
    let (mut raised, mut out) = (Mat::default(), Mat::default());
    core::add(
        image,
        &Mat::roi(up, window)?,
        &mut raised,
        &core::no_array(),
        -1,
    )?;
    core::subtract(
        &raised,
        &Mat::roi(down, window)?,
        &mut out,
        &core::no_array(),
        -1,
    )?;
    Ok(out)
}

/// `boxes` with any two that come within 4 px of each other merged, so that
/// no box's patch holds another's markers.
fn merged(boxes: &[core::Rect], size: Size) -> Vec<core::Rect> {
    let mut out: Vec<core::Rect> = Vec::new();
    for &b in boxes {
        let mut b = b;
        // Merging may reach boxes already kept: go round until none does.
        while let Some(k) = out
            .iter()
            .position(|&o| (grow(o, 2, size) & grow(b, 2, size)).area() > 0)
        {
            b |= out.swap_remove(k);
        }
        out.push(b);
    }
    out
}

/// `image` through the optics' blur, a 3x3 Gaussian of [`BLUR_SIGMA`].
fn optics_blur(image: &Mat) -> Result<Mat, VisionError> {
    let mut soft = Mat::default();
    imgproc::gaussian_blur(
        image,
        &mut soft,
        Size::new(3, 3),
        BLUR_SIGMA,
        BLUR_SIGMA,
        core::BORDER_DEFAULT,
    )?;
    Ok(soft)
}

/// `r` grown by `n` pixels each way, inside a frame of `size`.
fn grow(r: core::Rect, n: i32, size: Size) -> core::Rect {
    let (x0, y0) = ((r.x - n).max(0), (r.y - n).max(0));
    let (x1, y1) = (
        (r.x + r.width + n).min(size.width),
        (r.y + r.height + n).min(size.height),
    );
    core::Rect::new(x0, y0, x1 - x0, y1 - y0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The compositing as it was done over the whole frame: the lens on the
    /// whole layer and mask, the blend and the blur everywhere.
    fn whole_frame(r: &Renderer, layer: &Mat, mask: &Mat) -> Mat {
        let (mut dl, mut dm) = (Mat::default(), Mat::default());
        super::super::lens::remap(layer, &mut dl, &r.maps, false).unwrap();
        super::super::lens::remap(mask, &mut dm, &r.maps, false).unwrap();
        let mut alpha = Mat::default();
        dm.convert_to(&mut alpha, core::CV_32F, 1.0 / 255.0, 0.0)
            .unwrap();
        let mut alpha3 = Mat::default();
        imgproc::cvt_color(&alpha, &mut alpha3, imgproc::COLOR_GRAY2BGR, 0).unwrap();
        let (mut fg, mut bg) = (Mat::default(), Mat::default());
        dl.convert_to(&mut fg, core::CV_32FC3, 1.0, 0.0).unwrap();
        r.background
            .convert_to(&mut bg, core::CV_32FC3, 1.0, 0.0)
            .unwrap();
        let mut inv = Mat::default();
        core::subtract(&Scalar::all(1.0), &alpha3, &mut inv, &core::no_array(), -1).unwrap();
        let (mut a, mut b, mut sum) = (Mat::default(), Mat::default(), Mat::default());
        core::multiply(&fg, &alpha3, &mut a, 1.0, -1).unwrap();
        core::multiply(&bg, &inv, &mut b, 1.0, -1).unwrap();
        core::add(&a, &b, &mut sum, &core::no_array(), -1).unwrap();
        let mut blended = Mat::default();
        sum.convert_to(&mut blended, core::CV_8UC3, 1.0, 0.0)
            .unwrap();
        optics_blur(&blended).unwrap()
    }

    #[test]
    fn boxes_give_the_whole_frame_composite_within_a_grey_level() {
        let mut rng = fastrand::Rng::with_seed(3);
        for pitch in [Pitch::built_in(0).unwrap(), Pitch::built_in(1).unwrap()] {
            let r = Renderer::new(&pitch, None).unwrap();
            let size = r.background.size().unwrap();
            let (l, w) = (pitch.spec.length / 2.0, pitch.spec.width / 2.0);
            // Random poses, some past the pitch's edge and overlapping.
            let mut at =
                || DVec2::new(rng.f64() * 2.4 * l - 1.2 * l, rng.f64() * 2.4 * w - 1.2 * w);
            for k in 0..12 {
                let robots = (0..4)
                    .map(|i| DrawnRobot {
                        team: if i < 2 {
                            TeamColor::Blue
                        } else {
                            TeamColor::Yellow
                        },
                        plate: if i % 2 == 0 {
                            PlateColor::Green
                        } else {
                            PlateColor::Pink
                        },
                        at: at(),
                        heading: k as f64 * 0.7 + i as f64,
                        scale: 0.7 + 0.05 * (k + i) as f64,
                    })
                    .collect();
                let mut drawing = Drawing {
                    ball: Some((at(), 1.3)),
                    robots,
                };
                if k % 3 == 0 {
                    // Touching: a robot beside another, the ball against it.
                    let (a, b) = (drawing.robots[0].at, DVec2::new(110.0, 40.0));
                    drawing.robots[1].at = a + b;
                    drawing.ball = Some((a - b * 0.6, 1.0));
                }
                let (layer, mask) = r.draw(&drawing, size).unwrap();
                let boxed = r
                    .composite(&layer, &mask, &r.boxes(&drawing, size), None)
                    .unwrap();
                let whole = whole_frame(&r, &layer, &mask);
                let differ =
                    core::norm2(&boxed, &whole, core::NORM_INF, &core::no_array()).unwrap();
                // OpenCV's blur of a view can round one grey level off its
                // blur of the whole frame; nothing more may differ.
                assert!(
                    differ <= 1.0,
                    "pitch {} drawing {k}: {drawing:?}",
                    pitch.spec.name
                );
            }
        }
    }

    #[test]
    fn the_noise_moves_with_the_seed_and_keeps_its_spread() {
        let pitch = Pitch::built_in(0).unwrap();
        let r = Renderer::new(&pitch, None).unwrap();
        let quiet = Renderer::new(&pitch, None).unwrap().noiseless();
        let drawing = Drawing::default();
        let clean = quiet.render(&drawing, 1).unwrap();
        let (a, b) = (
            r.render(&drawing, 1).unwrap(),
            r.render(&drawing, 2).unwrap(),
        );
        assert_eq!(
            core::norm2(
                &a,
                &r.render(&drawing, 1).unwrap(),
                core::NORM_INF,
                &core::no_array()
            )
            .unwrap(),
            0.0
        );
        assert!(core::norm2(&a, &b, core::NORM_INF, &core::no_array()).unwrap() > 0.0);
        let mut diff = Mat::default();
        let (mut fa, mut fc) = (Mat::default(), Mat::default());
        a.convert_to(&mut fa, core::CV_32FC3, 1.0, 0.0).unwrap();
        clean.convert_to(&mut fc, core::CV_32FC3, 1.0, 0.0).unwrap();
        core::subtract(&fa, &fc, &mut diff, &core::no_array(), -1).unwrap();
        let (mut mean, mut sd) = (Mat::default(), Mat::default());
        core::mean_std_dev(&diff, &mut mean, &mut sd, &core::no_array()).unwrap();
        for c in 0..3 {
            let (m, s) = (*mean.at::<f64>(c).unwrap(), *sd.at::<f64>(c).unwrap());
            assert!(
                m.abs() < 0.2 && (s - NOISE_SD).abs() < 0.3,
                "channel {c}: mean {m}, sd {s}"
            );
        }
    }
}
