//! Plane geometry for the world model: homographies, parallax, angles.

use glam::{DMat3, DVec2, DVec3};

/// A projective map of the plane (image pixels to pitch millimetres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Homography(pub DMat3);

impl Homography {
    /// The homography taking each `from[i]` to `to[i]` (four points, no
    /// three of them on a line), by solving the 8x8 linear system.
    pub fn from_points(from: [DVec2; 4], to: [DVec2; 4]) -> Option<Homography> {
        let mut a = [[0.0f64; 9]; 8];
        for i in 0..4 {
            let (x, y) = (from[i].x, from[i].y);
            let (u, v) = (to[i].x, to[i].y);
            a[2 * i] = [x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y, u];
            a[2 * i + 1] = [0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y, v];
        }
        let h = solve8(a)?;
        let m = DMat3::from_cols(
            DVec3::new(h[0], h[3], h[6]),
            DVec3::new(h[1], h[4], h[7]),
            DVec3::new(h[2], h[5], 1.0),
        );
        Some(Homography(m))
    }

    /// Map a point.
    pub fn apply(&self, p: DVec2) -> DVec2 {
        let q = self.0 * DVec3::new(p.x, p.y, 1.0);
        DVec2::new(q.x / q.z, q.y / q.z)
    }

    /// The inverse map, if there is one.
    pub fn inverse(&self) -> Option<Homography> {
        let det = self.0.determinant();
        (det.abs() > 1e-12).then(|| Homography(self.0.inverse()))
    }
}

/// Gaussian elimination with partial pivoting on an augmented 8x9 matrix.
fn solve8(mut a: [[f64; 9]; 8]) -> Option<[f64; 8]> {
    for col in 0..8 {
        let pivot = (col..8).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        let pivot_row = a[col];
        for (r, row) in a.iter_mut().enumerate() {
            if r != col {
                let f = row[col] / pivot_row[col];
                for (x, p) in row.iter_mut().zip(pivot_row).skip(col) {
                    *x -= f * p;
                }
            }
        }
    }
    Some(core::array::from_fn(|i| a[i][8] / a[i][i]))
}

/// Move a point seen on a plate `plate_height` above the pitch to where it
/// is on the pitch, for a camera `camera_height` above the point `nadir`:
/// offsets from the nadir shrink by `(H - h) / H`.
pub fn parallax(p: DVec2, nadir: DVec2, camera_height: f64, plate_height: f64) -> DVec2 {
    nadir + (p - nadir) * ((camera_height - plate_height) / camera_height)
}

/// An angle in (-pi, pi]: the firmware crate's, so both sides of the radio
/// wrap alike.
pub use crab_firmware::geometry::wrap_angle;

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn a_scale_and_flip_is_recovered() {
        let from = [
            v(36.0, 24.0),
            v(618.0, 24.0),
            v(618.0, 450.0),
            v(36.0, 450.0),
        ];
        let to = [
            v(-1455.0, 1065.0),
            v(1455.0, 1065.0),
            v(1455.0, -1065.0),
            v(-1455.0, -1065.0),
        ];
        let h = Homography::from_points(from, to).unwrap();
        for i in 0..4 {
            assert!((h.apply(from[i]) - to[i]).length() < 1e-6);
        }
        assert!((h.apply(v(327.0, 237.0)) - v(0.0, 0.0)).length() < 1e-6);
        assert!((h.apply(v(328.0, 237.0)) - v(5.0, 0.0)).length() < 1e-6);
        let back = h.inverse().unwrap();
        assert!((back.apply(v(5.0, -10.0)) - v(328.0, 239.0)).length() < 1e-6);
    }

    #[test]
    fn a_perspective_map_fits_all_four_points() {
        let from = [v(0.0, 0.0), v(100.0, 10.0), v(90.0, 120.0), v(-5.0, 100.0)];
        let to = [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)];
        let h = Homography::from_points(from, to).unwrap();
        for i in 0..4 {
            assert!((h.apply(from[i]) - to[i]).length() < 1e-9, "{i}");
        }
    }

    #[test]
    fn collinear_points_have_no_homography() {
        let from = [v(0.0, 0.0), v(1.0, 1.0), v(2.0, 2.0), v(3.0, 3.0)];
        assert!(Homography::from_points(from, from).is_none());
    }

    #[test]
    fn parallax_shrinks_offsets_from_the_nadir() {
        // A plate 1600 mm from the nadir, camera at 2550 mm, plate at 230 mm.
        let p = parallax(v(1600.0, 0.0), v(0.0, 0.0), 2550.0, 230.0);
        assert!((p.x - 1600.0 * 2320.0 / 2550.0).abs() < 1e-9);
        assert!((p.x - 1455.69).abs() < 0.01);
        assert_eq!(
            parallax(v(5.0, 5.0), v(5.0, 5.0), 2550.0, 230.0),
            v(5.0, 5.0)
        );
    }

    #[test]
    fn angles_wrap_into_the_half_open_range() {
        use std::f64::consts::PI;
        assert!((wrap_angle(PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(-0.1) + 0.1).abs() < 1e-12);
    }
}
