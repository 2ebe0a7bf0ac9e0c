//! Criterion benchmark of one planner decision (goal, action, instructions,
//! explanation) for the defender of plans/game.ron in a Defend scene.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec2;
use tractor_crab::plan::decide::{Memory, Role, decide};
use tractor_crab::plan::facts::{BallFacts, Facts, RobotFacts};
use tractor_crab::plan::spec::GameStateSpec;

fn decision(c: &mut Criterion) {
    let (plan, _) = tractor_crab::plan::load(Path::new("plans/game.ron")).unwrap();
    let robot = |x: f64, y: f64, h: f64| RobotFacts {
        at: DVec2::new(x, y),
        heading: h,
    };
    let facts = Facts {
        state: GameStateSpec::Normal,
        me: robot(-1300.0, -700.0, 1.57),
        grabbers_open: true,
        has_ball: false,
        mate: Some(robot(600.0, -500.0, 3.1)),
        opponents: vec![robot(150.0, 350.0, 3.1), robot(900.0, 400.0, 3.1)],
        ball: Some(BallFacts {
            at: DVec2::new(0.0, 300.0),
            velocity: DVec2::new(-900.0, -150.0),
        }),
        pitch_length: 2910.0,
    };
    let mut memory = Memory::new(&plan);
    c.bench_function("plan/decide_defender", |b| {
        b.iter(|| {
            decide(
                black_box(&plan),
                Role::Defender,
                black_box(&facts),
                &mut memory,
            )
        })
    });
}

criterion_group!(benches, decision);
criterion_main!(benches);
