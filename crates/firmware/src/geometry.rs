//! The little geometry the firmware needs, without std: wrapping an angle.
//!
//! The PC side's world model uses the same function (re-exported there), so
//! a heading means the same on both sides of the radio.

use core::f64::consts::{PI, TAU};

/// An angle in (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    // `rem_euclid` without std: `%` keeps the sign of `a`.
    let mut r = a % TAU;
    if r < 0.0 {
        r += TAU;
    }
    if r > PI { r - TAU } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_the_half_open_interval() {
        assert_eq!(wrap_angle(0.0), 0.0);
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(-5.0 * TAU - 0.25) + 0.25).abs() < 1e-9);
        assert!((wrap_angle(7.0 * TAU + 1.0) - 1.0).abs() < 1e-9);
    }
}
