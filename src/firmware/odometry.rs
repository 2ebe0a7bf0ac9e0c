//! Odometry: encoder counts to distance or angle, piecewise linear on measured points.
//!
//! The input is `s`, the sum of the absolute encoder counts of the four
//! wheels since a command started. Below the first point the value is that
//! point's (usually 0: wheels slip before the robot moves); between points it
//! is interpolated; beyond the last it grows by a fixed slope per count.

use serde::{Deserialize, Serialize};

/// The most points a table holds (fixed capacity: no heap on the robot).
pub const MAX_POINTS: usize = 16;

/// A measured table: `(counts, value)` points and the slope beyond them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table {
    /// Points in increasing order of counts.
    pub points: heapless::Vec<(u32, f32), MAX_POINTS>,
    /// Value added per count beyond the last point.
    pub beyond: f32,
}

impl Table {
    /// The value at `s` counts.
    pub fn value(&self, s: u32) -> f32 {
        let Some(&(first_s, first_v)) = self.points.first() else {
            return self.beyond * s as f32;
        };
        if s <= first_s {
            return first_v;
        }
        for pair in self.points.windows(2) {
            let ((s0, v0), (s1, v1)) = (pair[0], pair[1]);
            if s <= s1 {
                let t = (s - s0) as f32 / (s1 - s0) as f32;
                return v0 + t * (v1 - v0);
            }
        }
        let &(last_s, last_v) = self.points.last().unwrap_or(&(first_s, first_v));
        last_v + self.beyond * (s - last_s) as f32
    }

    /// Why the table is unusable, if it is: fewer than two points, counts
    /// not strictly increasing, values decreasing, or a negative or
    /// non-finite slope.
    pub fn problem(&self) -> Option<String> {
        if self.points.len() < 2 {
            return Some(format!(
                "needs at least 2 points, has {}",
                self.points.len()
            ));
        }
        for pair in self.points.windows(2) {
            let ((s0, v0), (s1, v1)) = (pair[0], pair[1]);
            if s1 <= s0 {
                return Some(format!("counts must increase: {s1} follows {s0}"));
            }
            if !v1.is_finite() || v1 < v0 {
                return Some(format!("values must not decrease: {v1} follows {v0}"));
            }
        }
        if !self.beyond.is_finite() || self.beyond < 0.0 {
            return Some(format!(
                "`beyond` must be a slope of 0 or more, not {}",
                self.beyond
            ));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 2016 firmware's distance table (s -> mm; docs/reference-2016.md).
    fn distance() -> Table {
        let points = [
            (17, 0.0),
            (50, 45.0),
            (75, 77.0),
            (100, 100.0),
            (150, 140.0),
            (200, 172.0),
            (250, 210.0),
            (300, 240.0),
            (400, 305.0),
            (500, 355.0),
            (750, 530.0),
        ];
        Table {
            points: heapless::Vec::from_slice(&points).unwrap(),
            beyond: 0.68,
        }
    }

    #[test]
    fn exact_at_every_point() {
        let t = distance();
        for &(s, v) in &t.points {
            assert_eq!(t.value(s), v, "at {s}");
        }
    }

    #[test]
    fn linear_between_points() {
        let t = distance();
        assert_eq!(t.value(0), 0.0);
        assert_eq!(t.value(10), 0.0);
        assert!((t.value(125) - 120.0).abs() < 1e-4);
        assert!((t.value(60) - 57.8).abs() < 1e-4);
        assert!((t.value(625) - 442.5).abs() < 1e-3);
    }

    #[test]
    fn slope_beyond_the_table() {
        let t = distance();
        assert!((t.value(850) - 598.0).abs() < 1e-3);
        assert!((t.value(1750) - 1210.0).abs() < 1e-2);
    }

    #[test]
    fn problems_are_found() {
        let mut t = distance();
        assert_eq!(t.problem(), None);
        t.points[3].0 = 60;
        assert!(t.problem().unwrap().contains("counts must increase"));
        let mut t = distance();
        t.points[3].1 = 10.0;
        assert!(t.problem().unwrap().contains("must not decrease"));
        let mut t = distance();
        t.beyond = -1.0;
        assert!(t.problem().is_some());
        t.points.truncate(1);
        assert!(t.problem().unwrap().contains("at least 2"));
    }
}
