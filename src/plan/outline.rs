//! The robot's outline, a square chassis and two grabber arms, and how near a point or a line comes to it.
//!
//! Two planner checks need the robot's shape, not its centre: a turn that
//! would swing the open arms into a loose ball (`plan::sweep`), and a
//! shot whose line would run into a robot's open arms (`plan::aim`). Open,
//! the arms stand out sideways from the front corners, so a robot facing
//! the ball is about 500 mm across, where its chassis is 220: a shot
//! judged against the chassis alone ran into a keeper's arms. Of 690
//! shots at their goal from within 1.3 m in 100 matches against
//! `basic.ron`, 531 were stopped by a robot, and judged against this
//! outline at the kick, 491 of those had no clear line (docs/play-history.md,
//! issue 15's sixteenth pass).
//!
//! The camera sees plates, not arms, so another team's robot counts with
//! its arms open: a robot without the ball, which is what stands in a
//! shot's way, holds them open.

use glam::DVec2;

use super::geometry::{distance_to_segment, right_of, unit};

/// Half the chassis's side, mm: a 220 mm square (the 2016 robot, and the
/// simulator's).
pub const HALF: f64 = 110.0;
/// A grabber arm's length from its pivot at a front corner, mm.
pub const ARM: f64 = 140.0;
/// An open arm's angle from forward, radians: it stands out 95 degrees.
const ARM_OPEN: f64 = 1.66;
/// The ball's radius, mm.
pub const BALL_RADIUS: f64 = 25.0;

/// The arms' angle from forward, radians: open, or closed with the tips
/// 10 mm either side of the centre line ahead of the front.
pub fn arm_angle(open: bool) -> f64 {
    if open {
        ARM_OPEN
    } else {
        -((HALF - 10.0) / ARM).asin()
    }
}

/// The two arms, pivot then tip, in the robot's frame (x ahead, y to its
/// left), mm.
pub fn arms(open: bool) -> [(DVec2, DVec2); 2] {
    arms_of(open, ARM)
}

/// The two arms, `length` mm long.
fn arms_of(open: bool, length: f64) -> [(DVec2, DVec2); 2] {
    let angle = arm_angle(open);
    [1.0, -1.0].map(|side: f64| {
        let base = DVec2::new(HALF, side * HALF);
        (
            base,
            base + DVec2::new(angle.cos(), side * angle.sin()) * length,
        )
    })
}

/// `p` in the frame of a robot at `at` facing `heading`: x ahead, y to its
/// left.
pub fn in_frame(p: DVec2, at: DVec2, heading: f64) -> DVec2 {
    let d = p - at;
    DVec2::new(d.dot(unit(heading)), -d.dot(right_of(heading)))
}

/// Whether a point `b` of the robot's frame is within `reach` of the
/// outline (the chassis grown by `reach` on each side, or an arm).
pub fn touches(b: DVec2, open: bool, reach: f64) -> bool {
    if b.x.abs() <= HALF + reach && b.y.abs() <= HALF + reach {
        return true;
    }
    arms(open)
        .into_iter()
        .any(|(base, tip)| distance_to_segment(b, base, tip) <= reach)
}

/// Whether the segments `a`-`b` and `c`-`d` cross.
fn crosses(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let side = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let (d1, d2) = (side(c, d, a), side(c, d, b));
    let (d3, d4) = (side(a, b, c), side(a, b, d));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// The least distance between the segments `a`-`b` and `c`-`d`, mm.
pub fn segment_distance(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> f64 {
    if crosses(a, b, c, d) {
        return 0.0;
    }
    distance_to_segment(a, c, d)
        .min(distance_to_segment(b, c, d))
        .min(distance_to_segment(c, a, b))
        .min(distance_to_segment(d, a, b))
}

/// The least distance from the segment `a`-`b` (pitch frame) to the
/// outline of a robot at `at` facing `heading`, its arms open and counted
/// `arm` mm long (0: the chassis alone, [`ARM`]: the whole arm); 0 when the
/// segment meets it.
pub fn distance_from_line(a: DVec2, b: DVec2, at: DVec2, heading: f64, arm: f64) -> f64 {
    let (a, b) = (in_frame(a, at, heading), in_frame(b, at, heading));
    let inside = |p: DVec2| p.x.abs() <= HALF && p.y.abs() <= HALF;
    if inside(a) || inside(b) {
        return 0.0;
    }
    let corners =
        [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)].map(|(x, y)| DVec2::new(x, y) * HALF);
    let edges = (0..4).map(|k| (corners[k], corners[(k + 1) % 4]));
    edges
        .chain(arms_of(true, arm))
        .map(|(c, d)| segment_distance(a, b, c, d))
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_past_the_chassis_is_as_far_as_its_gap() {
        // A robot at the origin facing +x, its arms not counted: a line
        // along y = 200 passes 90 mm from the chassis's left side.
        let d = distance_from_line(
            DVec2::new(-500.0, 200.0),
            DVec2::new(500.0, 200.0),
            DVec2::ZERO,
            0.0,
            0.0,
        );
        assert!((d - 90.0).abs() < 1e-9, "{d}");
        // Through the chassis: 0.
        let d = distance_from_line(
            DVec2::new(-500.0, 50.0),
            DVec2::new(500.0, 50.0),
            DVec2::ZERO,
            0.0,
            0.0,
        );
        assert_eq!(d, 0.0);
    }

    #[test]
    fn open_arms_widen_a_robot_facing_the_line_to_about_half_a_metre() {
        // A keeper at the origin facing -x (towards a shooter at -x): a
        // shot along x at y = 200 clears its chassis, but meets its open
        // right arm, which stands out to +y (facing -x, its right is +y).
        let (a, b) = (DVec2::new(-1000.0, 200.0), DVec2::new(1000.0, 200.0));
        let keeper = std::f64::consts::PI;
        assert_eq!(distance_from_line(a, b, DVec2::ZERO, keeper, ARM), 0.0);
        assert!(distance_from_line(a, b, DVec2::ZERO, keeper, 0.0) > 80.0);
        // At y = 300 the line clears the arm's tip (about 250 mm out).
        let (a, b) = (DVec2::new(-1000.0, 300.0), DVec2::new(1000.0, 300.0));
        let d = distance_from_line(a, b, DVec2::ZERO, keeper, ARM);
        assert!((30.0..60.0).contains(&d), "{d}");
        // Half the arm counted: clear of it by more.
        let d = distance_from_line(a, b, DVec2::ZERO, keeper, ARM / 2.0);
        assert!((100.0..130.0).contains(&d), "{d}");
    }

    #[test]
    fn segments_that_cross_are_at_no_distance_and_parallel_ones_at_their_gap() {
        let o = DVec2::ZERO;
        assert_eq!(
            segment_distance(
                DVec2::new(-1.0, -1.0),
                DVec2::new(1.0, 1.0),
                DVec2::new(-1.0, 1.0),
                DVec2::new(1.0, -1.0)
            ),
            0.0
        );
        let d = segment_distance(
            o,
            DVec2::new(10.0, 0.0),
            DVec2::new(0.0, 3.0),
            DVec2::new(10.0, 3.0),
        );
        assert!((d - 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_point_touches_the_grown_chassis_or_an_arm() {
        assert!(touches(DVec2::new(0.0, 140.0), true, 35.0));
        assert!(!touches(DVec2::new(0.0, 150.0), false, 35.0));
        // Beside the open arm's tip, 250 mm out at the front.
        assert!(touches(DVec2::new(100.0, 260.0), true, 35.0));
        assert!(!touches(DVec2::new(100.0, 260.0), false, 35.0));
    }
}
