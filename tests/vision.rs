//! The vision pipeline on synthetic frames over the real empty-pitch frames
//! (`../shared/data/sdp2016/backgrounds/`, skipped with a message when absent)
//! and over procedural ones.

use std::path::PathBuf;

use glam::DVec2;
use opencv::prelude::*;
use tractor_crab::vision::pipeline::Pipeline;
use tractor_crab::vision::render::{Drawing, DrawnRobot, Renderer};
use tractor_crab::world::{Pitch, PlateColor, TeamColor};

fn shared(file: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/sdp2016")
        .join(file);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipped: {} is absent", p.display());
        None
    }
}

fn background(file: &str) -> Option<Mat> {
    let path = shared(file)?;
    let m = opencv::imgcodecs::imread(&path, opencv::imgcodecs::IMREAD_COLOR).unwrap();
    assert!(!m.empty(), "{} did not load", path.display());
    Some(m)
}

/// Random poses: up to four robots (distinct plates), a ball, apart from each other.
fn random_drawing(rng: &mut fastrand::Rng, pitch: &Pitch) -> Drawing {
    let (hl, hw) = (
        pitch.spec.length / 2.0 - 180.0,
        pitch.spec.width / 2.0 - 180.0,
    );
    let mut taken: Vec<DVec2> = Vec::new();
    let mut place = |rng: &mut fastrand::Rng, gap: f64| loop {
        let p = DVec2::new(rng.f64() * 2.0 * hl - hl, rng.f64() * 2.0 * hw - hw);
        if taken.iter().all(|q| (*q - p).length() > gap) {
            taken.push(p);
            return p;
        }
    };
    let mut robots = Vec::new();
    for (team, plate) in [
        (TeamColor::Blue, PlateColor::Green),
        (TeamColor::Blue, PlateColor::Pink),
        (TeamColor::Yellow, PlateColor::Green),
        (TeamColor::Yellow, PlateColor::Pink),
    ] {
        if rng.f64() < 0.75 {
            robots.push(DrawnRobot {
                team,
                plate,
                at: place(rng, 260.0),
                heading: rng.f64() * std::f64::consts::TAU - std::f64::consts::PI,
                scale: 0.75 + rng.f64() * 0.5,
            });
        }
    }
    let ball = (rng.f64() < 0.9).then(|| (place(rng, 200.0), 0.75 + rng.f64() * 0.5));
    Drawing { ball, robots }
}

struct Score {
    cases: usize,
    right: usize,
    worst_ball: f64,
    worst_robot: f64,
    worst_heading: f64,
}

fn score(pitch: &Pitch, background: Option<Mat>, seed: u64, n: usize) -> Score {
    let renderer = Renderer::new(pitch, background).unwrap();
    let mut pipeline = Pipeline::new(pitch).unwrap();
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut s = Score {
        cases: 0,
        right: 0,
        worst_ball: 0.0,
        worst_robot: 0.0,
        worst_heading: 0.0,
    };
    for i in 0..n {
        let drawing = random_drawing(&mut rng, pitch);
        let frame = renderer.render(&drawing, seed + i as u64).unwrap();
        let seen = pipeline.process(&frame).unwrap();
        if let Some((at, _)) = drawing.ball {
            s.cases += 1;
            if let Some(b) = seen.ball {
                s.right += 1;
                s.worst_ball = s.worst_ball.max((b.px - renderer.pixel(at)).length());
            }
        }
        for r in &drawing.robots {
            s.cases += 1;
            let found: Vec<_> = seen
                .robots
                .iter()
                .filter(|d| d.team == r.team && d.plate == r.plate)
                .collect();
            if let [d] = found[..] {
                s.right += 1;
                s.worst_robot = s.worst_robot.max((d.px - renderer.pixel(r.at)).length());
                let err = tractor_crab::world::geometry::wrap_angle(d.heading - r.heading)
                    .abs()
                    .to_degrees();
                s.worst_heading = s.worst_heading.max(err);
            }
        }
        // Nothing is seen that is not there.
        assert!(
            seen.robots.len() <= drawing.robots.len(),
            "frame {i}: {seen:?}"
        );
    }
    s
}

fn check(name: &str, s: &Score) {
    let rate = s.right as f64 / s.cases as f64;
    eprintln!(
        "{name}: {}/{} objects found and named right ({:.2}%), worst errors: ball {:.2} px, robot {:.2} px, heading {:.2} deg",
        s.right,
        s.cases,
        rate * 100.0,
        s.worst_ball,
        s.worst_robot,
        s.worst_heading
    );
    assert!(rate >= 0.99, "{name}: {rate}");
    assert!(s.worst_ball <= 3.0, "{name}: ball {}", s.worst_ball);
    assert!(s.worst_robot <= 4.0, "{name}: robot {}", s.worst_robot);
    assert!(
        s.worst_heading <= 6.0,
        "{name}: heading {}",
        s.worst_heading
    );
}

#[test]
fn five_hundred_random_poses_on_a_procedural_pitch() {
    let pitch = Pitch::built_in(0).unwrap();
    check("procedural pitch 0", &score(&pitch, None, 1, 500));
}

#[test]
fn five_hundred_random_poses_on_the_real_pitches() {
    for (n, file) in [
        (0u8, "backgrounds/pitch0-room-3D03.png"),
        (1, "backgrounds/pitch1-room-3D04.png"),
    ] {
        let Some(bg) = background(file) else { return };
        let pitch = Pitch::built_in(n).unwrap();
        check(file, &score(&pitch, Some(bg), 100 + u64::from(n), 500));
    }
}

#[test]
fn the_empty_real_pitches_show_nothing() {
    for (n, file) in [
        (0u8, "backgrounds/pitch0-room-3D03.png"),
        (1, "backgrounds/pitch1-room-3D04.png"),
    ] {
        let Some(bg) = background(file) else { return };
        let seen = Pipeline::new(&Pitch::built_in(n).unwrap())
            .unwrap()
            .process(&bg)
            .unwrap();
        assert_eq!(seen.ball, None, "{file}");
        assert!(seen.robots.is_empty(), "{file}: {:?}", seen.robots);
    }
}

#[test]
fn a_frame_of_the_wrong_size_is_refused() {
    let mut p = Pipeline::new(&Pitch::built_in(0).unwrap()).unwrap();
    let small = Mat::new_rows_cols_with_default(
        10,
        10,
        opencv::core::CV_8UC3,
        opencv::core::Scalar::all(0.0),
    )
    .unwrap();
    assert!(p.process(&small).unwrap_err().to_string().contains("10x10"));
}
