//! The match as a `foxglove.SceneUpdate`: the pitch, goals, robots with headings, the ball and its path, the defending point and catch-points, in metres.
//!
//! A pure function of a [`SceneView`], which the recorder fills from the
//! world each tick. Every entity is in the frame `pitch` (x along the
//! pitch, y across, z up, the centre spot at the origin) and replaced by
//! the next update of its id.

use foxglove::messages::{
    ArrowPrimitive, Color, CubePrimitive, KeyValuePair, LinePrimitive, Point3, Pose, Quaternion,
    SceneEntity, SceneUpdate, SpherePrimitive, Timestamp, Vector3, line_primitive,
};
use glam::DVec2;

/// One robot in the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotMark {
    /// Its entity id: team and plate (`blue green`).
    pub id: &'static str,
    /// Blue or yellow (drawn in its team's colour).
    pub blue: bool,
    /// Where it is, mm.
    pub at: DVec2,
    /// Heading, radians counter-clockwise from +x.
    pub heading: f64,
    /// Whether the camera sees it now.
    pub fresh: bool,
}

/// What the scene shows, in the pitch frame, mm.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneView {
    /// Pitch length and width.
    pub pitch: DVec2,
    /// Goal mouth width.
    pub goal_mouth: f64,
    /// The ball and its velocity, mm/s, if tracked.
    pub ball: Option<(DVec2, DVec2)>,
    /// The robots.
    pub robots: Vec<RobotMark>,
    /// Our defending point.
    pub defend_point: Option<DVec2>,
    /// Our robots' catch-points.
    pub catch_points: Vec<DVec2>,
}

/// The pitch frame's name.
pub const FRAME: &str = "pitch";

/// Robot body size, m (the plates are 220 mm square).
const ROBOT_M: f64 = 0.22;

fn m(p: DVec2, z: f64) -> Vector3 {
    Vector3 {
        x: p.x / 1000.0,
        y: p.y / 1000.0,
        z,
    }
}

fn point(p: DVec2) -> Point3 {
    Point3 {
        x: p.x / 1000.0,
        y: p.y / 1000.0,
        z: 0.0,
    }
}

fn pose(p: DVec2, z: f64, heading: f64) -> Option<Pose> {
    Some(Pose {
        position: Some(m(p, z)),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: (heading / 2.0).sin(),
            w: (heading / 2.0).cos(),
        }),
    })
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn line(points: Vec<DVec2>, c: Option<Color>, thickness: f64, strip: bool) -> LinePrimitive {
    LinePrimitive {
        r#type: if strip {
            line_primitive::Type::LineStrip as i32
        } else {
            line_primitive::Type::LineList as i32
        },
        pose: pose(DVec2::ZERO, 0.0, 0.0),
        thickness,
        scale_invariant: false,
        points: points.into_iter().map(point).collect(),
        color: c,
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

fn entity(id: &str, at: Option<Timestamp>) -> SceneEntity {
    SceneEntity {
        timestamp: at,
        frame_id: FRAME.to_string(),
        id: id.to_string(),
        ..SceneEntity::default()
    }
}

fn sphere(p: DVec2, diameter_m: f64, c: Option<Color>) -> SpherePrimitive {
    SpherePrimitive {
        pose: pose(p, diameter_m / 2.0, 0.0),
        size: Some(Vector3 {
            x: diameter_m,
            y: diameter_m,
            z: diameter_m,
        }),
        color: c,
    }
}

/// Foxglove's timestamp of `ns` nanoseconds.
pub fn timestamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// The scene of `view` at `ns` on the recording's clock.
pub fn scene(view: &SceneView, ns: u64) -> SceneUpdate {
    let at = Some(timestamp(ns));
    let mut entities = Vec::new();
    let (l, w) = (view.pitch.x / 2.0, view.pitch.y / 2.0);
    let g = view.goal_mouth / 2.0;
    let white = color(1.0, 1.0, 1.0, 1.0);
    let mut pitch = entity("pitch", at);
    pitch.lines.push(line(
        vec![
            DVec2::new(-l, -w),
            DVec2::new(l, -w),
            DVec2::new(l, w),
            DVec2::new(-l, w),
            DVec2::new(-l, -w),
        ],
        white,
        0.02,
        true,
    ));
    pitch.lines.push(line(
        vec![DVec2::new(0.0, -w), DVec2::new(0.0, w)],
        white,
        0.01,
        false,
    ));
    pitch.lines.push(line(
        vec![
            DVec2::new(-l, -g),
            DVec2::new(-l, g),
            DVec2::new(l, -g),
            DVec2::new(l, g),
        ],
        color(1.0, 0.5, 0.0, 1.0),
        0.05,
        false,
    ));
    // The pitch in every scene, though it never changes: a viewer that
    // seeks shows only the last scene before the place it seeks to (zstd
    // makes the repeat all but free).
    entities.push(pitch);
    if let Some((b, v)) = view.ball {
        let mut ball = entity("ball", at);
        ball.spheres
            .push(sphere(b, 0.05, color(1.0, 0.1, 0.1, 1.0)));
        // Where it rolls in the next second.
        if v.length() > 50.0 {
            ball.lines
                .push(line(vec![b, b + v], color(1.0, 0.3, 0.3, 0.6), 0.01, false));
        }
        entities.push(ball);
    }
    for r in &view.robots {
        let mut e = entity(r.id, at);
        let a = if r.fresh { 1.0 } else { 0.4 };
        let c = if r.blue {
            color(0.2, 0.4, 1.0, a)
        } else {
            color(1.0, 0.9, 0.1, a)
        };
        e.cubes.push(CubePrimitive {
            pose: pose(r.at, 0.05, r.heading),
            size: Some(Vector3 {
                x: ROBOT_M,
                y: ROBOT_M,
                z: 0.1,
            }),
            color: c,
        });
        e.arrows.push(ArrowPrimitive {
            pose: pose(r.at, 0.11, r.heading),
            shaft_length: 0.15,
            shaft_diameter: 0.02,
            head_length: 0.05,
            head_diameter: 0.05,
            color: white,
        });
        e.metadata.push(KeyValuePair {
            key: "fresh".to_string(),
            value: r.fresh.to_string(),
        });
        entities.push(e);
    }
    let mut marks = entity("plan", at);
    if let Some(p) = view.defend_point {
        marks
            .spheres
            .push(sphere(p, 0.06, color(0.0, 1.0, 0.4, 0.8)));
    }
    for &p in &view.catch_points {
        marks
            .spheres
            .push(sphere(p, 0.04, color(0.9, 0.2, 0.9, 0.8)));
    }
    entities.push(marks);
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scene_has_the_pitch_the_ball_each_robot_and_the_plan_marks_in_metres() {
        let view = SceneView {
            pitch: DVec2::new(2910.0, 2130.0),
            goal_mouth: 600.0,
            ball: Some((DVec2::new(500.0, -250.0), DVec2::new(400.0, 0.0))),
            robots: vec![RobotMark {
                id: "blue green",
                blue: true,
                at: DVec2::new(-1000.0, 0.0),
                heading: std::f64::consts::FRAC_PI_2,
                fresh: true,
            }],
            defend_point: Some(DVec2::new(-955.0, 0.0)),
            catch_points: vec![DVec2::new(300.0, -250.0)],
        };
        let s = scene(&view, 1_500_000_000);
        let ids: Vec<&str> = s.entities.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(ids, ["pitch", "ball", "blue green", "plan"]);
        let ball = &s.entities[1];
        let p = ball.spheres[0].pose.unwrap().position.unwrap();
        assert_eq!((p.x, p.y), (0.5, -0.25));
        assert_eq!(ball.lines.len(), 1, "the ball's path");
        let robot = &s.entities[2];
        let q = robot.cubes[0].pose.unwrap().orientation.unwrap();
        // A quarter turn about z.
        assert!((q.z - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9);
        assert_eq!(s.entities[3].spheres.len(), 2);
        assert_eq!(
            s.entities[0].timestamp,
            Some(Timestamp::new(1, 500_000_000))
        );
    }
}
