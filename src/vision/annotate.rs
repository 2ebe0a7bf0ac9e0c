//! Overlays like the original's Filter window: team circle, plate circle,
//! heading arrow, ball circle, drawn on the input frame.

use opencv::core::{Mat, Point, Scalar};
use opencv::imgproc;

use super::VisionError;
use super::pipeline::FrameDetections;
use super::render::{Marker, bgr};

/// Draw `seen` onto `frame` (input-frame pixels).
pub fn annotate(frame: &mut Mat, seen: &FrameDetections) -> Result<(), VisionError> {
    let at = |p: glam::DVec2| Point::new(p.x.round() as i32, p.y.round() as i32);
    for r in &seen.robots {
        imgproc::circle(
            frame,
            at(r.px),
            14,
            bgr(r.team.into()),
            2,
            imgproc::LINE_AA,
            0,
        )?;
        imgproc::circle(
            frame,
            at(r.px),
            9,
            bgr(Marker::from(r.plate)),
            1,
            imgproc::LINE_AA,
            0,
        )?;
        // Image y grows downwards; the heading is counter-clockwise in the pitch frame.
        let tip = r.px + glam::DVec2::new(r.heading.cos(), -r.heading.sin()) * 24.0;
        imgproc::arrowed_line(
            frame,
            at(r.px),
            at(tip),
            Scalar::new(255.0, 255.0, 255.0, 0.0),
            2,
            imgproc::LINE_AA,
            0,
            0.3,
        )?;
    }
    if let Some(b) = seen.ball {
        imgproc::circle(frame, at(b.px), 9, bgr(Marker::Red), 2, imgproc::LINE_AA, 0)?;
    }
    Ok(())
}
