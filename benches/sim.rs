//! Criterion benchmark of the simulator: one simulated second of a 2v2
//! match (physics, four firmware models, the camera, both teams' control
//! loops), in `detections` and in `frames` camera mode. Simulated seconds
//! per wall-clock second is one over the time reported.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use tractor_crab::sim::camera::CameraMode;
use tractor_crab::sim::game::{Match, MatchConfig};
use tractor_crab::sim::params::SimParams;
use tractor_crab::world::{Pitch, WorldParams};

fn one_second(c: &mut Criterion) {
    let plan = |p: &str| tractor_crab::plan::load(Path::new(p)).unwrap().0;
    for (name, mode) in [
        ("detections", CameraMode::Detections),
        ("frames", CameraMode::Frames),
    ] {
        let mut config = MatchConfig::new(
            Pitch::built_in(0).unwrap(),
            WorldParams::default(),
            SimParams {
                half_s: 1e6,
                ..SimParams::default()
            },
            plan("plans/game.ron"),
            plan("plans/opponents/basic.ron"),
        );
        config.camera = mode;
        let mut m = Match::new(config).unwrap();
        // Into the match: kickoff over, play on.
        for _ in 0..300 {
            m.tick();
        }
        let ticks = 1000 / m.tick_ms() + 1;
        c.bench_function(&format!("sim/one_simulated_second_{name}"), |b| {
            b.iter(|| {
                for _ in 0..ticks {
                    m.tick();
                }
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = one_second
}
criterion_main!(benches);
