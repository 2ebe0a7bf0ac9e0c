//! Criterion benchmark of one control tick of a 2v2 world: a frame of
//! detections (ball and four plates) in, smoothing and game state, radios
//! (two robots on in-process channels) out; `world/tick_2v2` without a
//! plan, `world/tick_2v2_planned` with plans/game.ron deciding as in a
//! match (each robot when its delay runs out or an interrupt holds), and
//! `world/tick_2v2_planned_recorded` the same with the match recorded to
//! MCAP (no frames): what recording costs a tick.

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec2;
use tractor_crab::app::{MatchSetup, add_match_plugins, headless_app};
use tractor_crab::comms::{ChannelEndpoint, Link, LinkConfig, Radio, Radios};
use tractor_crab::protocol::Address;
use tractor_crab::world::{
    BallDetection, Detections, Pitch, PlateColor, RobotDetection, Side, TeamColor,
};

fn tick(c: &mut Criterion) {
    bench(c, "world/tick_2v2", None, false);
    let (game, _) = tractor_crab::plan::load(std::path::Path::new("plans/game.ron")).unwrap();
    let plan = || {
        Some(tractor_crab::plan::reload::ActivePlan::new(
            game.clone(),
            None,
        ))
    };
    bench(c, "world/tick_2v2_planned", plan(), false);
    bench(c, "world/tick_2v2_planned_recorded", plan(), true);
}

fn bench(
    c: &mut Criterion,
    name: &str,
    plan: Option<tractor_crab::plan::reload::ActivePlan>,
    record: bool,
) {
    let mut app = headless_app(Duration::from_millis(33));
    let mut radios = Radios::default();
    let mut far_ends = Vec::new();
    for id in [Address::Defender, Address::Attacker] {
        let (pc, robot) = ChannelEndpoint::pair();
        radios.0.insert(
            id,
            Radio::new(Link::new(id, LinkConfig::default(), 1), Box::new(pc)),
        );
        far_ends.push(robot);
    }
    let recording = record.then(|| {
        use tractor_crab::record::plugin::{MatchInfo, RecordPlugin, RecordSpec};
        let spec = RecordSpec {
            path: std::env::temp_dir().join(format!("crab-bench-{}.mcap", std::process::id())),
            frames_fps: 0.0,
        };
        RecordPlugin::start(&spec, &MatchInfo::default(), plan.as_ref(), 0).unwrap()
    });
    add_match_plugins(
        &mut app,
        MatchSetup {
            radios,
            plan,
            ..MatchSetup::new(TeamColor::Blue, Side::Left, Pitch::built_in(0).unwrap())
        },
    );
    if let Some(r) = recording {
        app.add_plugins(r);
    }
    app.update();
    let mut t = 0.0f64;
    c.bench_function(name, |b| {
        b.iter(|| {
            t += 0.033;
            let robots = [
                (TeamColor::Blue, PlateColor::Green, -900.0),
                (TeamColor::Blue, PlateColor::Pink, -300.0),
                (TeamColor::Yellow, PlateColor::Green, 300.0),
                (TeamColor::Yellow, PlateColor::Pink, 900.0),
            ]
            .map(|(team, plate, x)| RobotDetection {
                team,
                plate,
                px: DVec2::ZERO,
                mm: DVec2::new(x, 100.0 * t.sin()),
                heading: t % 3.0,
            });
            app.world_mut().write_message(Detections {
                captured_at: t,
                ball: Some(BallDetection {
                    px: DVec2::ZERO,
                    mm: DVec2::new(200.0 * t.cos(), 150.0),
                }),
                robots: robots.to_vec(),
            });
            app.update();
            for end in &far_ends {
                while end.recv_raw().is_some() {}
            }
        })
    });
}

criterion_group!(benches, tick);
criterion_main!(benches);
