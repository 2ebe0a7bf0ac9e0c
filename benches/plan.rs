//! Criterion benchmark of one planner decision: the defender of
//! plans/game.ron in a Defend scene, through the planner's own systems
//! (Assess, Decide, Act) in a headless app; its teammate is assessed but
//! not due. `plan/decide_defender` is a whole app tick with the decision,
//! `plan/decide_defender_stages` the Update schedule (the stages) alone.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use tractor_crab::plan::decision::DecisionClock;
use tractor_crab::plan::explain::scene_app;
use tractor_crab::plan::scene::Scene;
use tractor_crab::protocol::Address;
use tractor_crab::world::{Controlled, Pitch, WorldParams};

const SCENE: &str = "(
    state: Normal, our_color: blue, our_goal: left,
    ball: Some((at: (0, 300), velocity: (-900, -150))),
    robots: [
        (team: blue, plate: green, at: (-1300, -700), heading: 90),
        (team: blue, plate: pink, at: (600, -500), heading: 178),
        (team: yellow, plate: green, at: (150, 350), heading: 178),
        (team: yellow, plate: pink, at: (900, 400), heading: 178),
    ],
)";

fn decision(c: &mut Criterion) {
    let (plan, _) = tractor_crab::plan::load(Path::new("plans/game.ron")).unwrap();
    let scene = Scene::parse(SCENE, "bench").unwrap();
    let mut app = scene_app(
        &plan,
        &scene,
        &Pitch::built_in(0).unwrap(),
        &WorldParams::default(),
    );
    app.update();
    let mut clocks = app.world_mut().query::<(&Controlled, &mut DecisionClock)>();
    let mut due = |app: &mut bevy_app::App| {
        let world = app.world_mut();
        for (c, mut clock) in clocks.iter_mut(world) {
            clock.next_at = if c.link == Address::Defender {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            };
            clock.last_at = None;
        }
    };
    // The whole app tick, as a match runs it (bevy's schedules included).
    c.bench_function("plan/decide_defender", |b| {
        b.iter(|| {
            due(&mut app);
            app.update();
            black_box(&mut app);
        })
    });
    // The Update schedule only: the stages Smooth, Assess, Decide and Act,
    // where the decision is made.
    c.bench_function("plan/decide_defender_stages", |b| {
        b.iter(|| {
            due(&mut app);
            app.world_mut().run_schedule(bevy_app::Update);
            black_box(&mut app);
        })
    });
}

criterion_group!(benches, decision);
criterion_main!(benches);
