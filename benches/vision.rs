//! Criterion benchmark of the whole vision pipeline on one 640x480 frame
//! with four plates and a ball (undistort, blur, HSV, five colour masks,
//! contours, plates, ball).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec2;
use tractor_crab::vision::pipeline::Pipeline;
use tractor_crab::vision::render::{Drawing, DrawnRobot, Renderer};
use tractor_crab::world::{Pitch, PlateColor, TeamColor};

fn pipeline(c: &mut Criterion) {
    // One OpenCV thread, as the target says: "on one core".
    opencv::core::set_num_threads(1).unwrap();
    let pitch = Pitch::built_in(0).unwrap();
    let renderer = Renderer::new(&pitch, None).unwrap();
    let robots = [
        (TeamColor::Blue, PlateColor::Green, -900.0, 200.0),
        (TeamColor::Blue, PlateColor::Pink, -300.0, -400.0),
        (TeamColor::Yellow, PlateColor::Green, 400.0, 300.0),
        (TeamColor::Yellow, PlateColor::Pink, 900.0, -200.0),
    ]
    .map(|(team, plate, x, y)| DrawnRobot {
        team,
        plate,
        at: DVec2::new(x, y),
        heading: x / 1000.0,
        scale: 1.0,
    });
    let frame = renderer
        .render(
            &Drawing {
                ball: Some((DVec2::new(100.0, 50.0), 1.0)),
                robots: robots.to_vec(),
            },
            1,
        )
        .unwrap();
    let mut p = Pipeline::new(&pitch).unwrap();
    assert_eq!(p.process(&frame).unwrap().robots.len(), 4);
    c.bench_function("vision/pipeline_640x480", |b| {
        b.iter(|| p.process(black_box(&frame)).unwrap())
    });
}

criterion_group!(benches, pipeline);
criterion_main!(benches);
