//! Where to shoot: the point of a goal mouth farthest from every robot's line, as a pure function.
//!
//! The 2016 planner aimed at the centre of their goal, which is where a
//! goalkeeper stands. [`open_aim`] samples the mouth (inside its posts by
//! the ball's radius and a margin) and scores each point by its clearance:
//! the least distance of the ball's edge, along the shot's line, from any
//! robot's outline, its arms counted open (`plan::outline`). The best
//! clearance wins; of equal ones, the point nearer the centre. A negative
//! clearance means every line runs into a robot: the shot is blocked, and
//! the plan passes or repositions instead.
//!
//! Until issue 15's sixteenth pass a robot was a disc of 110 mm round its
//! centre. A keeper facing the ball holds its open arms out to about
//! 250 mm either side, so shots judged open ran into them: of 777 shots at
//! their goal in 100 matches against `basic.ron`, 155 went in and 442
//! were stopped by the keeper (docs/play-history.md).

use glam::DVec2;

use super::outline::{BALL_RADIUS, distance_from_line};

/// How many points of the mouth are tried.
pub const SAMPLES: usize = 13;

/// How far inside each post a shot aims at most, mm: the `post_margin`
/// `plans/common.ron` gives, and a `Situation`'s by default.
pub const POST_MARGIN: f64 = 80.0;

/// An aim point and its clearance, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aim {
    /// Where on the goal line to shoot.
    pub point: DVec2,
    /// The least distance of the ball's edge, along the line, from a
    /// robot's outline; negative when blocked.
    pub clearance: f64,
}

/// The open part of the goal mouth `mouth` wide at `centre` for a shot from
/// `from`, away from the robots at `robots` (where each stands, and where
/// it faces), their open arms counted `arm` mm long, aiming no nearer a
/// post than `post_margin`.
pub fn open_aim(
    from: DVec2,
    centre: DVec2,
    mouth: f64,
    robots: &[(DVec2, f64)],
    arm: f64,
    post_margin: f64,
) -> Aim {
    let half = (mouth / 2.0 - post_margin).max(0.0);
    let clearance = |p: DVec2| {
        robots
            .iter()
            .map(|&(at, heading)| distance_from_line(from, p, at, heading, arm) - BALL_RADIUS)
            .fold(f64::INFINITY, f64::min)
    };
    (0..SAMPLES)
        .map(|i| {
            let t = i as f64 / (SAMPLES - 1) as f64 * 2.0 - 1.0;
            let point = centre + DVec2::new(0.0, t * half);
            Aim {
                point,
                clearance: clearance(point).min(10_000.0),
            }
        })
        .max_by(|a, b| {
            a.clearance.total_cmp(&b.clearance).then(
                // Nearer the centre wins a tie.
                (b.point.y - centre.y)
                    .abs()
                    .total_cmp(&(a.point.y - centre.y).abs()),
            )
        })
        .unwrap_or(Aim {
            point: centre,
            clearance: f64::INFINITY,
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::outline::ARM;

    const GOAL: DVec2 = DVec2::new(1455.0, 0.0);

    /// Facing the shooter at the origin.
    const FACING: f64 = std::f64::consts::PI;

    fn aim(robots: &[DVec2]) -> Aim {
        let robots: Vec<(DVec2, f64)> = robots.iter().map(|&r| (r, FACING)).collect();
        open_aim(DVec2::ZERO, GOAL, 650.0, &robots, ARM, POST_MARGIN)
    }

    #[test]
    fn an_empty_goal_is_aimed_at_its_centre() {
        let a = aim(&[]);
        assert_eq!(a.point, GOAL);
        assert!(a.clearance > 1000.0);
    }

    #[test]
    fn a_keeper_on_one_side_opens_the_other() {
        // A keeper just above the centre on the line: aim low.
        let a = aim(&[DVec2::new(1400.0, 60.0)]);
        assert!(a.point.y < -150.0, "{a:?}");
        assert!(a.clearance > 0.0, "{a:?}");
    }

    #[test]
    fn the_aim_stays_post_margin_inside_the_posts() {
        // A keeper's chassis on the centre: the best line is at a post's
        // margin, as far from it as the aim may go.
        let keeper = [(DVec2::new(1400.0, 0.0), FACING)];
        for margin in [80.0, 150.0] {
            let a = open_aim(DVec2::ZERO, GOAL, 650.0, &keeper, 0.0, margin);
            assert!(
                (a.point.y.abs() - (325.0 - margin)).abs() < 1e-9,
                "{margin}: {a:?}"
            );
        }
    }

    #[test]
    fn a_robot_in_front_of_the_shooter_blocks_every_line() {
        let a = aim(&[DVec2::new(200.0, 0.0)]);
        assert!(a.clearance < 0.0, "{a:?}");
    }

    #[test]
    fn a_keepers_open_arms_close_lines_its_chassis_leaves_open() {
        // A keeper 500 mm out from the centre of the goal, facing a shot
        // from 1 m further out: its chassis leaves the corners open, its
        // open arms do not.
        let keeper = DVec2::new(955.0, 0.0);
        let from = DVec2::new(-45.0, 0.0);
        let a = open_aim(from, GOAL, 650.0, &[(keeper, FACING)], ARM, POST_MARGIN);
        assert!(a.clearance < 0.0, "{a:?}");
        let a = open_aim(from, GOAL, 650.0, &[(keeper, FACING)], 0.0, POST_MARGIN);
        assert!(a.clearance > 0.0, "{a:?}");
        // Turned side on, its arms point along the shot: a corner opens.
        let a = open_aim(
            from,
            GOAL,
            650.0,
            &[(keeper, FACING / 2.0)],
            ARM,
            POST_MARGIN,
        );
        assert!(a.clearance > 0.0, "{a:?}");
        assert!(a.point.y.abs() > 150.0, "{a:?}");
    }
}
