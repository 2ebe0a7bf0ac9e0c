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
//! timings vary by a third from run to run; run back to back, as criterion
//! runs them (100,000 ticks a second, a match runs 30), the recording
//! thread never rests and competes with the tick for the two cores. So
//! after criterion the bench times ticks paced 1 ms apart, as a match runs
//! them, with and without the recording, and writes the cost to
//! `target/record_cost.json` for `make bench`'s table (`CRAB_BENCH_AA=1`
//! times two unrecorded cases instead: the bench's own noise). And it can count:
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
    // Under `cargo test` (no --bench) a few ticks, to check that it runs.
    let bench = std::env::args().any(|a| a == "--bench");
    let (planned, recorded) = if bench { paced(200, 25) } else { paced(5, 1) };
    let cost = (recorded / planned - 1.0) * 100.0;
    println!(
        "paced ticks (1 ms apart, medians): planned {planned:.1} us, recorded {recorded:.1} us: recording costs {cost:+.1}%"
    );
    if bench {
        let json = serde_json::json!({
            "planned_us": planned,
            "recorded_us": recorded,
            "cost_pct": cost,
        });
        std::fs::write("target/record_cost.json", json.to_string())
            .expect("write target/record_cost.json");
    }
}

/// What recording costs a tick at a steady rate, as in a match: each
/// tick starts 1 ms after the one before (a live match ticks every 33 ms),
/// so the recording thread has written the last tick's messages before the
/// next, as it does in a match, instead of competing with the tick for the
/// cores as it must when criterion runs ticks back to back. The two cases
/// run in alternating blocks of `ticks`, so the machine's drift falls on
/// both; returns the median of each tick's own time, us, without and with
/// the recording.
fn paced(ticks: usize, blocks: usize) -> (f64, f64) {
    use std::time::Instant;
    let aa = std::env::var("CRAB_BENCH_AA").is_ok();
    let mut cases = [Bench::new(true, false), Bench::new(true, !aa)];
    let mut times: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    for block in 0..blocks {
        // Each case runs first in every other block: whichever runs second
        // in a pair is a few percent slower (both cases planned measure
        // +2% to +6% so), and the order is to cancel out.
        let order = if block % 2 == 0 { [0, 1] } else { [1, 0] };
        for k in order {
            let (case, times) = (&mut cases[k], &mut times[k]);
            for _ in 0..ticks {
                let start = Instant::now();
                case.step();
                times.push(start.elapsed().as_secs_f64() * 1e6);
                let next = start + Duration::from_millis(1);
                std::thread::sleep(next.saturating_duration_since(Instant::now()));
            }
        }
    }
    let median = |v: &mut Vec<f64>, case: &str| {
        v.sort_by(f64::total_cmp);
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let p99 = v[v.len() * 99 / 100];
        println!(
            "paced {case}: median {:.1} us, mean {mean:.1} us, p99 {p99:.1} us",
            v[v.len() / 2]
        );
        v[v.len() / 2]
    };
    let [a, b] = &mut times;
    (median(a, "planned"), median(b, "recorded"))
}
