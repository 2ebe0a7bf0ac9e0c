//! The procedural pitch synthetic frames are drawn on when no real empty-pitch frame is given.

use glam::DVec2;
use opencv::core::{self, Mat, Point, Scalar, Size, Vector};
use opencv::imgproc;

use super::VisionError;
use crate::world::Pitch;

/// A procedural pitch in undistorted image space: a speckled carpet, white
/// lines, the goal boxes and wooden walls outside the playing area.
pub fn procedural(pitch: &Pitch, size: Size) -> Result<Mat, VisionError> {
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
