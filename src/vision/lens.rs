//! The camera's lens: the distortion model as pure math, and remap tables.
//!
//! OpenCV's model (k1, k2, p1, p2, k3) maps an undistorted normalised point
//! to where the lens puts it. Detections are found in the undistorted image
//! (through maps computed once) and reported back at their place in the
//! input frame through [`Lens::distort`].

use glam::DVec2;
use opencv::core::{self, Mat, Size};
use opencv::prelude::*;

use super::VisionError;
use crate::world::pitch::Camera;

/// The lens of a pitch's camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lens {
    /// Camera parameters from the pitch file.
    pub camera: Camera,
}

/// Remap `src` through `maps` (linear interpolation); pixels mapped from
/// outside the source are black, or copy the nearest edge with `replicate`.
pub fn remap(
    src: &Mat,
    dst: &mut Mat,
    maps: &(Mat, Mat),
    replicate: bool,
) -> Result<(), VisionError> {
    let border = if replicate {
        core::BORDER_REPLICATE
    } else {
        core::BORDER_CONSTANT
    };
    opencv::imgproc::remap(
        src,
        dst,
        &maps.0,
        &maps.1,
        opencv::imgproc::INTER_LINEAR,
        border,
        core::Scalar::all(0.0),
    )?;
    Ok(())
}

/// The frame size a pitch's camera gives.
pub fn frame_size(pitch: &crate::world::Pitch) -> Size {
    Size::new(
        pitch.spec.image.width as i32,
        pitch.spec.image.height as i32,
    )
}

impl Lens {
    /// The lens of a pitch's camera.
    pub fn of(pitch: &crate::world::Pitch) -> Lens {
        Lens {
            camera: pitch.spec.camera,
        }
    }

    /// Where the lens shows a point seen at undistorted pixel `p`.
    pub fn distort(&self, p: DVec2) -> DVec2 {
        let c = &self.camera;
        let (k1, k2, p1, p2, k3) = c.distortion;
        let x = (p.x - c.cx) / c.fx;
        let y = (p.y - c.cy) / c.fy;
        let r2 = x * x + y * y;
        let radial = 1.0 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
        let xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
        let yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
        DVec2::new(xd * c.fx + c.cx, yd * c.fy + c.cy)
    }

    /// The undistorted pixel of a point seen at `p` (iterating the model).
    pub fn undistort(&self, p: DVec2) -> DVec2 {
        let mut u = p;
        for _ in 0..20 {
            let err = self.distort(u) - p;
            u -= err;
            if err.length() < 1e-6 {
                break;
            }
        }
        u
    }

    /// The camera matrix as an OpenCV `Mat`.
    pub fn matrix(&self) -> Result<Mat, VisionError> {
        let c = &self.camera;
        Ok(Mat::from_slice_2d(&[
            [c.fx, 0.0, c.cx],
            [0.0, c.fy, c.cy],
            [0.0, 0.0, 1.0],
        ])?)
    }

    /// The distortion coefficients as an OpenCV `Mat`.
    pub fn coefficients(&self) -> Result<Mat, VisionError> {
        let (k1, k2, p1, p2, k3) = self.camera.distortion;
        Ok(Mat::from_slice(&[k1, k2, p1, p2, k3])?.try_clone()?)
    }

    /// Remap tables that undistort a frame of `size` (same camera matrix).
    pub fn undistort_maps(&self, size: Size) -> Result<(Mat, Mat), VisionError> {
        let (mut map1, mut map2) = (Mat::default(), Mat::default());
        opencv::calib3d::init_undistort_rectify_map(
            &self.matrix()?,
            &self.coefficients()?,
            &core::no_array(),
            &self.matrix()?,
            size,
            core::CV_16SC2,
            &mut map1,
            &mut map2,
        )?;
        Ok((map1, map2))
    }

    /// Remap tables that distort an undistorted frame of `size`, as the lens
    /// would (for synthetic frames): each output pixel takes the colour of
    /// its undistorted position.
    pub fn distort_maps(&self, size: Size) -> Result<(Mat, Mat), VisionError> {
        let (w, h) = (size.width, size.height);
        let mut mx = Mat::new_rows_cols_with_default(h, w, core::CV_32F, core::Scalar::all(0.0))?;
        let mut my = Mat::new_rows_cols_with_default(h, w, core::CV_32F, core::Scalar::all(0.0))?;
        for y in 0..h {
            for x in 0..w {
                let u = self.undistort(DVec2::new(f64::from(x), f64::from(y)));
                *mx.at_2d_mut::<f32>(y, x)? = u.x as f32;
                *my.at_2d_mut::<f32>(y, x)? = u.y as f32;
            }
        }
        Ok((mx, my))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Pitch;

    #[test]
    fn distort_and_undistort_are_inverse() {
        let lens = Lens {
            camera: Pitch::built_in(0).unwrap().spec.camera,
        };
        for p in [
            DVec2::new(10.0, 10.0),
            DVec2::new(320.0, 240.0),
            DVec2::new(600.0, 450.0),
        ] {
            let back = lens.undistort(lens.distort(p));
            assert!((back - p).length() < 1e-3, "{p} -> {back}");
        }
        // Barrel distortion pulls the corners towards the centre.
        let corner = lens.distort(DVec2::new(0.0, 0.0));
        assert!(corner.x > 0.0 && corner.y > 0.0, "{corner}");
    }
}
