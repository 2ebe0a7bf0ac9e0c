//! Criterion benchmark of one control tick of a 2v2 world: a frame of
//! detections (ball and four plates) in, smoothing and game state, radios
//! (two robots on in-process channels) out; `world/tick_2v2` without a
//! plan, `world/tick_2v2_planned` with plans/game.ron deciding as in a
//! match (each robot when its delay runs out or an interrupt holds), and
//! `world/tick_2v2_planned_recorded` the same with the match recorded to
//! MCAP (no frames): what recording costs a tick.
//!
//! On a machine whose two cores share one physical core, the recording
//! thread's work slows the tick's thread whatever the code does, and
//! timings vary by a third from run to run. So the bench can also count:
//! `CRAB_BENCH_TICKS=N` runs N ticks of `CRAB_BENCH_CASE` (`planned` or
//! `recorded`) without criterion, for `valgrind --tool=callgrind
//! --separate-threads=yes`, whose instruction counts per thread repeat
//! exactly (docs/recording.md gives the command and the figures).

use std::time::Duration;

use criterion::{Criterion, criterion_group};
use glam::DVec2;
use tractor_crab::app::{MatchSetup, add_match_plugins, headless_app};
use tractor_crab::comms::{ChannelEndpoint, Link, LinkConfig, Radio, Radios};
use tractor_crab::protocol::Address;
use tractor_crab::world::{
    BallDetection, Detections, Pitch, PlateColor, RobotDetection, Side, TeamColor,
};

fn tick(c: &mut Criterion) {
    bench(c, "world/tick_2v2", false, false);
    bench(c, "world/tick_2v2_planned", true, false);
    bench(c, "world/tick_2v2_planned_recorded", true, true);
}

fn game() -> tractor_crab::plan::reload::ActivePlan {
    let (game, _) = tractor_crab::plan::load(std::path::Path::new("plans/game.ron")).unwrap();
    tractor_crab::plan::reload::ActivePlan::new(game, None)
}

/// A 2v2 match app, with the plan and the recording asked for.
struct Bench {
    app: bevy_app::App,
    far_ends: Vec<ChannelEndpoint>,
    t: f64,
}

impl Bench {
    fn new(planned: bool, record: bool) -> Bench {
        let plan = planned.then(game);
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
        Bench {
            app,
            far_ends,
            t: 0.0,
        }
    }

    /// One tick: a frame of detections in, the radios drained.
    fn step(&mut self) {
        self.t += 0.033;
        let t = self.t;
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
        self.app.world_mut().write_message(Detections {
            captured_at: t,
            ball: Some(BallDetection {
                px: DVec2::ZERO,
                mm: DVec2::new(200.0 * t.cos(), 150.0),
            }),
            robots: robots.to_vec(),
        });
        self.app.update();
        for end in &self.far_ends {
            while end.recv_raw().is_some() {}
        }
    }
}

fn bench(c: &mut Criterion, name: &str, planned: bool, record: bool) {
    let mut b = Bench::new(planned, record);
    c.bench_function(name, |i| i.iter(|| b.step()));
}

/// `CRAB_BENCH_TICKS` ticks of `CRAB_BENCH_CASE`, to count under callgrind.
fn count(ticks: u64) {
    let case = std::env::var("CRAB_BENCH_CASE").unwrap_or_default();
    let mut b = match case.as_str() {
        "planned" => Bench::new(true, false),
        "recorded" => Bench::new(true, true),
        other => panic!("CRAB_BENCH_CASE is planned or recorded, not {other:?}"),
    };
    for _ in 0..ticks {
        b.step();
    }
}

criterion_group!(benches, tick);

fn main() {
    if let Some(n) = std::env::var("CRAB_BENCH_TICKS")
        .ok()
        .and_then(|n| n.parse().ok())
    {
        count(n);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
