//! Odometry: encoder counts to distance or angle, piecewise linear on measured points.
//!
//! The input is `s`, the sum of the absolute encoder counts of the four
//! wheels since a command started. Below the first point the value is that
//! point's (usually 0: wheels slip before the robot moves); between points it
//! is interpolated; beyond the last it grows by a fixed slope per count.

use serde::{Deserialize, Serialize};

/// The most points a table holds (fixed capacity: no heap on the robot).
pub const MAX_POINTS: usize = 16;

/// The 2016 firmware's distance table: encoder sum to mm (then 0.68 mm a
/// count; docs/reference-2016.md).
pub const DISTANCE_2016: [(u32, f32); 11] = [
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

/// The 2016 firmware's rotation table: encoder sum to arc-minutes (then 18
/// a count).
pub const ROTATION_2016: [(u32, f32); 4] =
    [(30, 0.0), (120, 2700.0), (450, 10800.0), (700, 16200.0)];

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
    pub fn problem(&self) -> Option<TableProblem> {
        if self.points.len() < 2 {
            return Some(TableProblem::TooFewPoints {
                len: self.points.len(),
            });
        }
        for pair in self.points.windows(2) {
            let ((s0, v0), (s1, v1)) = (pair[0], pair[1]);
            if s1 <= s0 {
                return Some(TableProblem::CountsNotIncreasing {
                    counts: s1,
                    after: s0,
                });
            }
            if !v1.is_finite() || v1 < v0 {
                return Some(TableProblem::ValuesDecrease {
                    value: v1,
                    after: v0,
                });
            }
        }
        if !self.beyond.is_finite() || self.beyond < 0.0 {
            return Some(TableProblem::BadSlope {
                beyond: self.beyond,
            });
        }
        None
    }
}

/// What makes a [`Table`] unusable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TableProblem {
    /// Fewer than two points.
    TooFewPoints {
        /// How many there are.
        len: usize,
    },
    /// A point whose counts do not exceed the previous point's.
    CountsNotIncreasing {
        /// Its counts.
        counts: u32,
        /// The previous point's.
        after: u32,
    },
    /// A point whose value is below the previous point's, or not finite.
    ValuesDecrease {
        /// Its value.
        value: f32,
        /// The previous point's.
        after: f32,
    },
    /// A negative or non-finite slope beyond the last point.
    BadSlope {
        /// The slope.
        beyond: f32,
    },
}

impl core::fmt::Display for TableProblem {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            TableProblem::TooFewPoints { len } => write!(f, "needs at least 2 points, has {len}"),
            TableProblem::CountsNotIncreasing { counts, after } => {
                write!(f, "counts must increase: {counts} follows {after}")
            }
            TableProblem::ValuesDecrease { value, after } => {
                write!(f, "values must not decrease: {value} follows {after}")
            }
            TableProblem::BadSlope { beyond } => {
                write!(f, "`beyond` must be a slope of 0 or more, not {beyond}")
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distance() -> Table {
        Table {
            points: heapless::Vec::from_slice(&DISTANCE_2016).unwrap(),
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
        assert!(
            std::string::ToString::to_string(&t.problem().unwrap())
                .contains("counts must increase")
        );
        let mut t = distance();
        t.points[3].1 = 10.0;
        assert!(
            std::string::ToString::to_string(&t.problem().unwrap()).contains("must not decrease")
        );
        let mut t = distance();
        t.beyond = -1.0;
        assert!(t.problem().is_some());
        t.points.truncate(1);
        assert!(std::string::ToString::to_string(&t.problem().unwrap()).contains("at least 2"));
    }
}
