//! The planner's geometry (spec section 7), as pure functions in the team frame.
//!
//! Team frame: mm, our goal at -x; headings in radians counter-clockwise
//! from +x. A robot moves only sideways: `strait` distances are along its
//! right axis (positive to the right), turns are counter-clockwise positive.

use glam::DVec2;

use crate::world::geometry::wrap_angle;

/// The team-frame turn (counter-clockwise radians) of ABI clockwise
/// arc-minutes: the inverse of the actions' `spin`.
pub fn turn_of(arcmin: i16) -> f64 {
    -(f64::from(arcmin) / 60.0).to_radians()
}

/// The robot's right axis for a heading.
pub fn right_of(heading: f64) -> DVec2 {
    DVec2::new(heading.sin(), -heading.cos())
}

/// The unit vector of a heading.
pub fn unit(heading: f64) -> DVec2 {
    DVec2::new(heading.cos(), heading.sin())
}

/// The two catch-points: where a robot at `robot`, moving sideways in a
/// straight line, arrives facing the ball at `distance` from it. They are
/// the tangent points from the robot to the circle of that radius around
/// the ball; there are none when the robot is already inside it.
pub fn catch_points(robot: DVec2, ball: DVec2, distance: f64) -> Option<[DVec2; 2]> {
    let to_robot = robot - ball;
    let d = to_robot.length();
    if d <= distance || distance <= 0.0 {
        return None;
    }
    // The angle at the ball between the robot and a tangent point.
    let a = (distance / d).acos();
    let base = to_robot.y.atan2(to_robot.x);
    Some([a, -a].map(|s| ball + distance * unit(base + s)))
}

/// A way to a catch-point: turn first, then move sideways.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CatchPlan {
    /// The catch-point.
    pub point: DVec2,
    /// The heading that faces the ball from it.
    pub heading: f64,
    /// The turn to that heading, counter-clockwise positive, radians.
    pub turn: f64,
    /// The sideways move after the turn, positive to the right, mm.
    pub strait: f64,
}

/// The catch-point and turn with the smaller angle (of the four rotations,
/// one for each catch-point and each direction of movement, only two end
/// facing the ball; the smaller of those two is taken).
pub fn choose_catch(robot: DVec2, heading: f64, ball: DVec2, distance: f64) -> Option<CatchPlan> {
    best_catch(
        catch_points(robot, ball, distance)?,
        robot,
        heading,
        ball,
        |_| true,
    )
}

/// [`choose_catch`]'s choice among `points` (from [`catch_points`]), of
/// those for which `fits` holds (`None` when neither does).
pub fn best_catch(
    points: [DVec2; 2],
    robot: DVec2,
    heading: f64,
    ball: DVec2,
    fits: impl Fn(DVec2) -> bool,
) -> Option<CatchPlan> {
    points
        .into_iter()
        .filter(|&p| fits(p))
        .map(|point| {
            let face = (ball - point).y.atan2((ball - point).x);
            CatchPlan {
                point,
                heading: face,
                turn: wrap_angle(face - heading),
                strait: (point - robot).dot(right_of(face)),
            }
        })
        .min_by(|a, b| a.turn.abs().total_cmp(&b.turn.abs()))
}

/// The distance from `p` to the segment from `a` to `b`.
pub fn distance_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

/// The sideways move, mm to the robot's right, that takes a robot away
/// from a ball `ahead` mm in front of its centre and `right` mm to its
/// right until the ball is `reach` mm from its centre: never towards the
/// ball (which would push it along), and at least `least` mm.
pub fn step_away(ahead: f64, right: f64, reach: f64, least: f64) -> f64 {
    let away = if right > 0.0 { -1.0 } else { 1.0 };
    let needed = (reach * reach - ahead * ahead).max(0.0).sqrt();
    away * (needed - right.abs()).max(least)
}

/// Whether a ball sent from `from` along `dir` crosses our goal line (at
/// `goal.x`, our goal at -x in the team frame) within `half` mm of the
/// goal's centre.
pub fn ray_enters_our_goal(from: DVec2, dir: DVec2, goal: DVec2, half: f64) -> bool {
    our_line_crossing(from, dir, goal.x).is_some_and(|y| (y - goal.y).abs() <= half)
}

/// Where a line from `from` along `dir` crosses our goal line `x = line`
/// (our goal at -x): its y, or `None` when it is not heading there from
/// in front of the line.
pub fn our_line_crossing(from: DVec2, dir: DVec2, line: f64) -> Option<f64> {
    let to_line = line - from.x;
    (dir.x < 0.0 && to_line < 0.0).then(|| from.y + dir.y * to_line / dir.x)
}

/// After an overshoot: the sideways move back towards the same point.
pub fn strait_towards(robot: DVec2, heading: f64, point: DVec2) -> f64 {
    (point - robot).dot(right_of(heading))
}

/// The rotation acceptance threshold: a turn within it counts as done; it
/// grows after each unsuccessful turn while below its ceiling, and resets
/// after a success.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationThreshold {
    /// The threshold now, radians.
    pub value: f64,
    /// Where it starts and returns to.
    pub start: f64,
    /// How much it grows after a miss.
    pub step: f64,
    /// It grows only while below this.
    pub ceiling: f64,
}

impl RotationThreshold {
    /// A threshold at its start.
    pub fn new(start: f64, step: f64, ceiling: f64) -> RotationThreshold {
        RotationThreshold {
            value: start,
            start,
            step,
            ceiling,
        }
    }

    /// Judge a heading error: `true` (and reset) when it is within the
    /// threshold, `false` (and grow) when another turn is needed.
    pub fn accept(&mut self, error: f64) -> bool {
        if error.abs() <= self.value {
            self.value = self.start;
            true
        } else {
            if self.value < self.ceiling {
                self.value += self.step;
            }
            false
        }
    }
}

/// Our goal's centre in the team frame for a pitch of `length` mm.
pub fn our_goal(length: f64) -> DVec2 {
    DVec2::new(-length / 2.0, 0.0)
}

/// The defending point: where the ball's predicted path meets the
/// semicircle of `radius` around our goal centre, its angle (from the +y
/// axis, towards +x) clamped to `[min_angle, max_angle]`. A ball moving away
/// from our goal, or whose path misses the semicircle, is covered on the
/// line from the goal centre to the ball.
pub fn defend_point(
    goal: DVec2,
    radius: f64,
    ball: DVec2,
    velocity: DVec2,
    min_angle: f64,
    max_angle: f64,
) -> DVec2 {
    let on_circle = |p: DVec2| {
        let d = p - goal;
        // Angle from +y, growing towards +x then -y: 0 at the top, pi/2 straight ahead.
        let angle = d.x.atan2(d.y).clamp(min_angle, max_angle);
        goal + radius * DVec2::new(angle.sin(), angle.cos())
    };
    let coming = velocity.length() > 1e-9 && velocity.dot(goal - ball) > 0.0;
    if coming {
        // Solve |ball + t v - goal| = radius for the first t >= 0.
        let f = ball - goal;
        let (a, b, c) = (
            velocity.dot(velocity),
            2.0 * f.dot(velocity),
            f.dot(f) - radius * radius,
        );
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let s = disc.sqrt();
            let t = [(-b - s) / (2.0 * a), (-b + s) / (2.0 * a)]
                .into_iter()
                .find(|t| *t >= 0.0);
            if let Some(t) = t {
                let p = ball + t * velocity;
                if p.x >= goal.x {
                    return on_circle(p);
                }
            }
        }
    }
    on_circle(ball)
}

/// Wiggle: the sideways move for the next swing around `point`, alternating
/// sides with `phase` (true: to the right of it).
pub fn wiggle(robot: DVec2, heading: f64, point: DVec2, amplitude: f64, phase: bool) -> f64 {
    let offset = if phase { amplitude } else { -amplitude };
    strait_towards(robot, heading, point) + offset
}

/// The sideways move that puts the robot in the ball's path (where the
/// path crosses the robot's line of movement), or level with the ball when
/// it does not cross.
pub fn intercept(robot: DVec2, heading: f64, ball: DVec2, velocity: DVec2) -> f64 {
    match path_crossing(robot, heading, ball, velocity) {
        Some((t, mm)) if t >= 0.0 => mm,
        _ => (ball - robot).dot(right_of(heading)),
    }
}

/// Where the ball's path (`ball + velocity t`, at any `t`) crosses the
/// robot's line of movement: `(t, mm)`, the seconds until (negative: since)
/// and the sideways move to there; `None` when the path runs along it.
pub fn path_crossing(
    robot: DVec2,
    heading: f64,
    ball: DVec2,
    velocity: DVec2,
) -> Option<(f64, f64)> {
    let (r, f) = (right_of(heading), unit(heading));
    // Ball path in the robot's frame: forward distance falls to 0 at the crossing.
    let (ahead, closing) = ((ball - robot).dot(f), velocity.dot(f));
    (closing.abs() > 1e-9).then(|| {
        let t = -ahead / closing;
        (t, (ball + velocity * t - robot).dot(r))
    })
}

/// The pass direction: of `rays` one-degree rays spread evenly over 180
/// degrees around the direction to the teammate, `length` mm long, the free
/// one nearest that direction. A ray is blocked by an opponent within
/// `clearance` mm of it; only opponents nearer than the teammate plus
/// `margin` count. `None` when every ray is blocked.
pub fn pass_direction(
    passer: DVec2,
    teammate: DVec2,
    opponents: &[DVec2],
    length: f64,
    clearance: f64,
    margin: f64,
) -> Option<f64> {
    let towards = (teammate - passer).y.atan2((teammate - passer).x);
    let reach = (teammate - passer).length() + margin;
    let counted: Vec<DVec2> = opponents
        .iter()
        .copied()
        .filter(|o| (*o - passer).length() < reach)
        .collect();
    let free = |angle: f64| {
        let d = unit(angle);
        counted.iter().all(|o| {
            let along = (*o - passer).dot(d).clamp(0.0, length);
            (passer + d * along - *o).length() > clearance
        })
    };
    // 0, +1, -1, +2, -2 ... degrees: the first free one is the nearest.
    (0..=90)
        .flat_map(|k| [k, -k])
        .map(|k| wrap_angle(towards + f64::from(k).to_radians()))
        .find(|a| free(*a))
}

/// How far along `dir` (a unit vector) from `from`, up to `len` (either
/// sign), a point stays at least `clear` inside the box of half-sizes
/// `half` around the origin: `len` itself when the whole run is clear, the
/// farthest clear point otherwise, and `None` when `from` is not clear.
pub fn clear_run(from: DVec2, dir: DVec2, len: f64, half: DVec2, clear: f64) -> Option<f64> {
    let limit = half - DVec2::splat(clear);
    if from.x.abs() > limit.x || from.y.abs() > limit.y {
        return None;
    }
    let step = dir * len.signum();
    let mut run = len.abs();
    for (p, d, l) in [(from.x, step.x, limit.x), (from.y, step.y, limit.y)] {
        if d > 0.0 {
            run = run.min((l - p) / d);
        } else if d < 0.0 {
            run = run.min((-l - p) / d);
        }
    }
    Some(run.max(0.0) * len.signum())
}

/// How far `p` is inside the box of half-sizes `half` around the origin
/// (negative outside): its distance to the nearest edge.
pub fn depth_inside(p: DVec2, half: DVec2) -> f64 {
    (half.x - p.x.abs()).min(half.y - p.y.abs())
}

/// A sideways move of `len` along `dir` from `from`, shortened so that it
/// stays at least `clear` inside the box of half-sizes `half`: to the
/// farthest clear point on the way ([`clear_run`]) when it starts clear;
/// from a start nearer an edge than that, `len` itself when it ends no
/// nearer an edge, else nothing.
pub fn keep_inside(from: DVec2, dir: DVec2, len: f64, half: DVec2, clear: f64) -> f64 {
    if let Some(run) = clear_run(from, dir, len, half, clear) {
        return run;
    }
    if depth_inside(from + dir * len, half) < depth_inside(from, half) {
        0.0
    } else {
        len
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_away_goes_away_from_the_ball_and_out_of_reach() {
        // A ball 100 mm ahead and 150 mm to the right: step left until it
        // is 310 mm from the centre.
        let step = step_away(100.0, 150.0, 310.0, 40.0);
        assert!(step < 0.0, "{step}");
        assert!((DVec2::new(100.0, 150.0 - step).length() - 310.0).abs() < 1e-9);
        // To the left, the other way; out of reach already, the least step.
        assert!(step_away(100.0, -150.0, 310.0, 40.0) > 0.0);
        assert_eq!(step_away(0.0, -400.0, 310.0, 40.0), 40.0);
        assert_eq!(step_away(0.0, -400.0, 310.0, 0.0), 0.0);
    }

    #[test]
    fn a_ray_enters_our_goal_only_between_its_posts_and_going_goalwards() {
        let goal = DVec2::new(-1455.0, 0.0);
        // Straight at it, and at a post from 1 m out.
        assert!(ray_enters_our_goal(
            DVec2::new(-400.0, 0.0),
            DVec2::NEG_X,
            goal,
            325.0
        ));
        assert!(ray_enters_our_goal(
            DVec2::new(-455.0, 0.0),
            DVec2::new(-1000.0, 320.0),
            goal,
            325.0
        ));
        // Wide of the post, away from the goal, along the line.
        assert!(!ray_enters_our_goal(
            DVec2::new(-455.0, 0.0),
            DVec2::new(-1000.0, 330.0),
            goal,
            325.0
        ));
        assert!(!ray_enters_our_goal(
            DVec2::new(-1400.0, 0.0),
            DVec2::X,
            goal,
            325.0
        ));
        assert!(!ray_enters_our_goal(
            DVec2::new(-1400.0, 0.0),
            DVec2::Y,
            goal,
            325.0
        ));
        // A ball already behind the line is not sent in again.
        assert!(!ray_enters_our_goal(
            DVec2::new(-1500.0, 0.0),
            DVec2::NEG_X,
            goal,
            325.0
        ));
    }
    use std::f64::consts::{FRAC_PI_2, PI};

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn catch_points_are_the_tangent_points() {
        let [p, q] = catch_points(v(0.0, 0.0), v(1000.0, 0.0), 150.0).unwrap();
        for point in [p, q] {
            assert!(((point - v(1000.0, 0.0)).length() - 150.0).abs() < 1e-9);
            // Facing the ball from it is perpendicular to the way there.
            assert!((v(1000.0, 0.0) - point).dot(point - v(0.0, 0.0)).abs() < 1e-6);
        }
        assert!(
            (p.y + q.y).abs() < 1e-9 && p.y.abs() > 100.0,
            "one either side"
        );
        assert!(
            catch_points(v(0.0, 0.0), v(100.0, 0.0), 150.0).is_none(),
            "inside the circle"
        );
    }

    #[test]
    fn the_rotation_with_the_smaller_angle_is_chosen() {
        let ball = v(1000.0, 0.0);
        // The catch-points face the ball at +-acos(150 / 1000) = +-81.4
        // degrees: the robot approaches sideways. Facing a little up (+0.2),
        // the upper heading is the nearer turn; facing a little down, the lower.
        let a = (150.0f64 / 1000.0).acos();
        let plan = choose_catch(v(0.0, 0.0), 0.2, ball, 150.0).unwrap();
        let other = choose_catch(v(0.0, 0.0), -0.2, ball, 150.0).unwrap();
        assert!(
            (plan.heading - a).abs() < 1e-9 && (plan.turn - (a - 0.2)).abs() < 1e-9,
            "{plan:?}"
        );
        assert!(
            (other.heading + a).abs() < 1e-9 && (other.turn + (a - 0.2)).abs() < 1e-9,
            "{other:?}"
        );
        // After the turn and the sideways move the robot stands on the point.
        for c in [plan, other] {
            let end = v(0.0, 0.0) + right_of(c.heading) * c.strait;
            assert!((end - c.point).length() < 1e-6, "{c:?}");
        }
        // A robot facing away turns the short way round.
        let back = choose_catch(v(0.0, 0.0), PI, ball, 150.0).unwrap();
        assert!(back.turn.abs() <= PI);
    }

    #[test]
    fn after_an_overshoot_the_robot_moves_back_to_the_same_point() {
        let point = v(500.0, 0.0);
        // Facing +y, the right axis is +x: overshot to x = 560, so move 60 mm left.
        assert!((strait_towards(v(560.0, 0.0), FRAC_PI_2, point) + 60.0).abs() < 1e-9);
        assert!((strait_towards(v(420.0, 0.0), FRAC_PI_2, point) - 80.0).abs() < 1e-9);
    }

    #[test]
    fn the_threshold_grows_after_misses_and_resets_on_success() {
        let mut t = RotationThreshold::new(0.1, 0.07, 0.30);
        assert!(!t.accept(0.5));
        assert!((t.value - 0.17).abs() < 1e-12);
        assert!(!t.accept(0.5));
        assert!(!t.accept(0.5));
        assert!((t.value - 0.31).abs() < 1e-12);
        assert!(!t.accept(0.5));
        assert!(
            (t.value - 0.31).abs() < 1e-12,
            "stops growing past the ceiling"
        );
        assert!(t.accept(-0.25));
        assert!((t.value - 0.1).abs() < 1e-12, "reset");
    }

    const MIN: f64 = 20.0 * PI / 180.0;
    const MAX: f64 = 160.0 * PI / 180.0;

    #[test]
    fn the_defending_point_is_where_the_path_meets_the_semicircle() {
        let goal = v(-1455.0, 0.0);
        // Straight at the goal centre: the point straight in front.
        let p = defend_point(goal, 500.0, v(0.0, 0.0), v(-1000.0, 0.0), MIN, MAX);
        assert!((p - v(-955.0, 0.0)).length() < 1e-6, "{p}");
        // Coming in at an angle: on the circle and on the path.
        let p = defend_point(goal, 500.0, v(0.0, 600.0), v(-1455.0, -600.0), MIN, MAX);
        assert!(((p - goal).length() - 500.0).abs() < 1e-6);
        let d = p - v(0.0, 600.0);
        assert!(
            (d.x * -600.0 - d.y * -1455.0).abs() < 1e-3,
            "on the path: {p}"
        );
    }

    #[test]
    fn a_ball_moving_away_or_parallel_is_covered_on_the_line_to_it() {
        let goal = v(-1455.0, 0.0);
        let ball = v(-500.0, 400.0);
        let away = defend_point(goal, 500.0, ball, v(800.0, 0.0), MIN, MAX);
        let toward_ball = goal + 500.0 * (ball - goal).normalize();
        assert!((away - toward_ball).length() < 1e-6, "{away}");
        // Parallel to the goal line and outside the semicircle's reach.
        let parallel = defend_point(goal, 500.0, ball, v(0.0, -800.0), MIN, MAX);
        assert!((parallel - toward_ball).length() < 1e-6, "{parallel}");
        // A still ball far up the touch line: the angle is clamped to 20 degrees.
        let clamped = defend_point(goal, 500.0, v(-1400.0, 1000.0), DVec2::ZERO, MIN, MAX);
        assert!((clamped - (goal + 500.0 * v(MIN.sin(), MIN.cos()))).length() < 1e-6);
    }

    #[test]
    fn wiggle_alternates_around_the_point() {
        let point = v(0.0, 0.0);
        let a = wiggle(v(0.0, 0.0), FRAC_PI_2, point, 75.0, true);
        let b = wiggle(v(75.0, 0.0), FRAC_PI_2, point, 75.0, false);
        assert_eq!((a, b), (75.0, -150.0));
    }

    #[test]
    fn intercept_moves_into_the_balls_path() {
        // Robot at the origin facing +x (right axis -y); ball ahead coming
        // straight back, 300 mm to the robot's left (+y).
        let s = intercept(v(0.0, 0.0), 0.0, v(1000.0, 300.0), v(-1000.0, 0.0));
        assert!((s + 300.0).abs() < 1e-9, "{s}");
        // A ball not crossing the line: level with it.
        let s = intercept(v(0.0, 0.0), 0.0, v(1000.0, -200.0), v(0.0, 500.0));
        assert!((s - 200.0).abs() < 1e-9, "{s}");
    }

    #[test]
    fn the_pass_takes_the_free_ray_nearest_the_teammate() {
        let passer = v(0.0, 0.0);
        let mate = v(1000.0, 0.0);
        assert_eq!(
            pass_direction(passer, mate, &[], 2500.0, 200.0, 600.0),
            Some(0.0)
        );
        // An opponent on the line: the nearest free ray is about 20 degrees off.
        let a = pass_direction(passer, mate, &[v(500.0, 0.0)], 2500.0, 200.0, 600.0).unwrap();
        assert!(
            a.abs().to_degrees() > 20.0 && a.abs().to_degrees() < 25.0,
            "{}",
            a.to_degrees()
        );
        // An opponent far beyond the teammate does not count.
        assert_eq!(
            pass_direction(passer, mate, &[v(2000.0, 0.0)], 2500.0, 200.0, 600.0),
            Some(0.0)
        );
        // Surrounded: no pass.
        let ring: Vec<DVec2> = (0..36)
            .map(|i| 150.0 * unit(f64::from(i) * 10f64.to_radians()))
            .collect();
        assert_eq!(
            pass_direction(passer, mate, &ring, 2500.0, 200.0, 600.0),
            None
        );
    }

    #[test]
    fn a_clear_run_stops_at_the_margin() {
        let half = DVec2::new(1000.0, 500.0);
        // Up the y axis from the centre: stops 100 short of the wall.
        let r = clear_run(DVec2::ZERO, DVec2::Y, 800.0, half, 100.0).unwrap();
        assert!((r - 400.0).abs() < 1e-9);
        // Negative lengths run the other way, and keep their sign.
        let r = clear_run(DVec2::ZERO, DVec2::Y, -800.0, half, 100.0).unwrap();
        assert!((r + 400.0).abs() < 1e-9);
        // A clear run is whole.
        let r = clear_run(DVec2::ZERO, DVec2::X, 300.0, half, 100.0).unwrap();
        assert!((r - 300.0).abs() < 1e-9);
        // Diagonal: the nearer wall decides.
        let d = DVec2::new(1.0, 1.0).normalize();
        let r = clear_run(DVec2::ZERO, d, 5000.0, half, 100.0).unwrap();
        assert!((r * d.y - 400.0).abs() < 1e-9);
        // A start inside the margin has no clear run.
        assert!(clear_run(DVec2::new(0.0, 450.0), DVec2::X, 100.0, half, 100.0).is_none());
    }
}
