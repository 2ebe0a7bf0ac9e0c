//! Benchmark of the latency from a camera frame to the radio: a frame handed
//! to the live vision thread, through the pipeline, the tick (world model,
//! planner, actions) and the link's encoding, to the radio bytes written.
//!
//! The app is a match app as `crab --plan` builds it, with `plans/game.ron`,
//! its vision on a camera whose frames this benchmark hands over, and both
//! radios on endpoints that note when each line is written. The ball jumps
//! between spots from frame to frame and `Time` moves on by more than the
//! replanning limit each tick, so every frame is a new decision and a new
//! packet. The tick runs as soon as the vision thread has sent the frame's
//! detections: a live run ticks on its own clock, which adds up to one tick
//! period of waiting (33 ms at 30 Hz) that this figure leaves out.
//!
//! Prints p50, p99 and max over the frames that led to a packet, and the
//! vision thread's share (frame handed over to detections sent), and
//! writes them to `target/latency.json` for `make bench`'s table. Run with
//! `cargo bench --bench latency`.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use glam::DVec2;
use opencv::core::Mat;
use tractor_crab::app::{MatchSetup, add_match_plugins, headless_app};
use tractor_crab::comms::{Endpoint, Inbound, Link, LinkConfig, Radio, Radios};
use tractor_crab::plan::{self, reload::ActivePlan};
use tractor_crab::protocol::Address;
use tractor_crab::vision::VisionError;
use tractor_crab::vision::plugin::{VisionInput, VisionPlugin};
use tractor_crab::vision::render::{Drawing, DrawnRobot, Renderer};
use tractor_crab::vision::source::FrameSource;
use tractor_crab::world::{
    GameState, Pitch, PlateColor, SetGameState, Side, TeamColor, WorldParams,
};

/// Frames timed after the warm-up, under `cargo bench` (under `cargo test`
/// a few, to check that it runs).
const FRAMES: usize = 3000;
const TEST_FRAMES: usize = 20;
const WARM_UP: usize = 100;

/// A camera that blocks until the benchmark hands it a frame.
struct Handed(crossbeam_channel::Receiver<Mat>);

impl FrameSource for Handed {
    fn next_frame(&mut self) -> Result<Option<Mat>, VisionError> {
        Ok(self.0.recv().ok())
    }
    fn describe(&self) -> String {
        "benchmark camera".into()
    }
}

/// A radio device that notes when each line was written.
struct Noting(Arc<Mutex<Vec<Instant>>>);

impl Endpoint for Noting {
    fn write(&mut self, _line: Vec<u8>) {
        if let Ok(mut w) = self.0.lock() {
            w.push(Instant::now());
        }
    }
    fn read(&mut self) -> Option<Inbound> {
        None
    }
}

/// Frames of a match: our robots and theirs where a kickoff puts them, the
/// ball at one of four spots.
fn frames(pitch: &Pitch) -> Vec<Mat> {
    let renderer = Renderer::new(pitch, None).expect("renderer");
    let robots = [
        (TeamColor::Blue, PlateColor::Green, -1100.0, 0.0, 0.0),
        (TeamColor::Blue, PlateColor::Pink, -250.0, 0.0, 0.0),
        (TeamColor::Yellow, PlateColor::Green, 1100.0, 0.0, 3.1),
        (TeamColor::Yellow, PlateColor::Pink, 600.0, 300.0, 3.1),
    ]
    .map(|(team, plate, x, y, heading)| DrawnRobot {
        team,
        plate,
        at: DVec2::new(x, y),
        heading,
        scale: 1.0,
    })
    .to_vec();
    [
        (-600.0, 400.0),
        (300.0, -350.0),
        (-800.0, -300.0),
        (500.0, 350.0),
    ]
    .iter()
    .enumerate()
    .map(|(k, &(x, y))| {
        let drawing = Drawing {
            ball: Some((DVec2::new(x, y), 1.0)),
            robots: robots.clone(),
        };
        renderer.render(&drawing, k as u64 + 1).expect("render")
    })
    .collect()
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let timed = if bench { FRAMES } else { TEST_FRAMES };
    let pitch = Pitch::built_in(0).expect("pitch 0");
    let frames = frames(&pitch);
    let written = Arc::new(Mutex::new(Vec::new()));
    let radios = [Address::Defender, Address::Attacker]
        .into_iter()
        .enumerate()
        .map(|(k, id)| {
            let link = Link::new(id, LinkConfig::default(), k as u64 + 1);
            (id, Radio::new(link, Box::new(Noting(written.clone()))))
        })
        .collect();
    let game = plan::load(std::path::Path::new("plans/game.ron"))
        .expect("plans/game.ron")
        .0;
    // More than the replanning limit (0.2 s) a tick: each frame may decide.
    let mut app = headless_app(Duration::from_millis(250));
    add_match_plugins(
        &mut app,
        MatchSetup {
            params: WorldParams {
                vision_delay: 0.0,
                ..WorldParams::default()
            },
            radios: Radios(radios),
            plan: Some(ActivePlan::new(game, None)),
            ..MatchSetup::new(TeamColor::Blue, Side::Left, pitch.clone())
        },
    );
    let (camera, handed) = crossbeam_channel::bounded(1);
    let mut handed = Some(handed);
    app.add_plugins(VisionPlugin::with_opener(
        Box::new(move || match handed.take() {
            Some(rx) => Ok(Box::new(Handed(rx)) as Box<dyn FrameSource>),
            None => Err(VisionError::CameraClosed("benchmark".into())),
        }),
        Duration::from_secs(1),
    ));
    app.world_mut()
        .write_message(SetGameState::operator(GameState::Normal));
    app.update();
    let status = app.world().resource::<VisionInput>().status.clone();
    let (mut total, mut vision) = (Vec::new(), Vec::new());
    let mut silent = 0;
    for n in 0..WARM_UP + timed {
        let before = status.read();
        let frame = frames[n % frames.len()].clone();
        written.lock().expect("written").clear();
        let handed_at = Instant::now();
        camera.send(frame).expect("the vision thread is running");
        let deadline = handed_at + Duration::from_secs(10);
        while status.read() == before {
            assert!(Instant::now() < deadline, "the vision thread stopped");
            std::hint::spin_loop();
        }
        let seen_at = Instant::now();
        app.update();
        let first = written.lock().expect("written").first().copied();
        if n < WARM_UP {
            continue;
        }
        match first {
            Some(at) => {
                total.push(at.duration_since(handed_at).as_secs_f64() * 1e3);
                vision.push(seen_at.duration_since(handed_at).as_secs_f64() * 1e3);
            }
            None => silent += 1,
        }
    }
    assert!(!total.is_empty(), "no frame led to a packet");
    total.sort_by(f64::total_cmp);
    vision.sort_by(f64::total_cmp);
    println!(
        "latency/frame_to_radio: {} frames with a packet ({silent} without), ms: p50 {:.3}  p99 {:.3}  max {:.3}",
        total.len(),
        percentile(&total, 0.5),
        percentile(&total, 0.99),
        total[total.len() - 1]
    );
    println!(
        "latency/vision_thread:  frame handed over to detections sent, ms: p50 {:.3}  p99 {:.3}  max {:.3}",
        percentile(&vision, 0.5),
        percentile(&vision, 0.99),
        vision[vision.len() - 1]
    );
    if bench {
        // For `make bench`'s table (benches/table.rs).
        let figures = serde_json::json!({
            "frames": total.len(),
            "p50_ms": percentile(&total, 0.5),
            "p99_ms": percentile(&total, 0.99),
            "max_ms": total[total.len() - 1],
        });
        std::fs::create_dir_all("target").expect("target/");
        std::fs::write("target/latency.json", figures.to_string()).expect("target/latency.json");
    }
}
