//! Vision in a live app: the vision thread's frames reach the world model;
//! a source that stops is reported once and reopened until it delivers
//! again, and meanwhile our robot brakes. The thread runs for real; the
//! test waits on its counters (conditions with a deadline), and `Time` is
//! stepped by hand.

use std::sync::Arc;
use std::time::{Duration, Instant};

use bevy_ecs::prelude::*;
use crossbeam_channel::{Receiver, Sender};
use glam::DVec2;
use opencv::core::Mat;
use tractor_crab::app::{ControlSystems, MatchSetup, add_match_plugins, headless_app};
use tractor_crab::comms::SendInstructions;
use tractor_crab::plan::{self, reload::ActivePlan};
use tractor_crab::protocol::Instruction;
use tractor_crab::vision::VisionError;
use tractor_crab::vision::plugin::{VisionInput, VisionPlugin, VisionStatus};
use tractor_crab::vision::render::{Drawing, DrawnRobot, Renderer};
use tractor_crab::vision::source::FrameSource;
use tractor_crab::world::{
    Freshness, GameState, Pitch, PlateColor, Robot, SetGameState, Side, TeamColor, Tracking,
    WorldParams,
};

/// A camera whose frames the test hands over; it stops when the test drops
/// the sender.
struct Scripted(Receiver<Mat>);

impl FrameSource for Scripted {
    fn next_frame(&mut self) -> Result<Option<Mat>, VisionError> {
        Ok(self.0.recv().ok())
    }
    fn describe(&self) -> String {
        "scripted camera".into()
    }
}

#[derive(Resource, Default)]
struct Sent(Vec<(f64, Vec<Instruction>)>);

fn record(
    time: Res<bevy_time::Time>,
    mut msgs: MessageReader<SendInstructions>,
    mut sent: ResMut<Sent>,
) {
    for m in msgs.read() {
        sent.0
            .push((time.elapsed_secs_f64(), m.instructions.clone()));
    }
}

/// A match app seeing through the vision thread; each camera the opener
/// opens is the next receiver sent on the returned channel (none waiting:
/// "does not open"). The first is there from the start: its frames go to
/// the returned camera.
fn app() -> (bevy_app::App, Sender<Receiver<Mat>>, Sender<Mat>) {
    let mut app = headless_app(Duration::from_millis(40));
    let game = plan::load(std::path::Path::new("plans/game.ron"))
        .unwrap()
        .0;
    add_match_plugins(
        &mut app,
        MatchSetup {
            params: WorldParams {
                vision_delay: 0.0,
                ..WorldParams::default()
            },
            plan: Some(ActivePlan::new(game, None)),
            ..MatchSetup::new(TeamColor::Blue, Side::Left, Pitch::built_in(0).unwrap())
        },
    );
    let (cameras, opened) = crossbeam_channel::unbounded::<Receiver<Mat>>();
    let (camera, frames) = crossbeam_channel::unbounded();
    cameras.send(frames).unwrap();
    app.add_plugins(VisionPlugin::with_opener(
        Box::new(move || match opened.try_recv() {
            Ok(frames) => Ok(Box::new(Scripted(frames)) as Box<dyn FrameSource>),
            Err(_) => Err(VisionError::CameraClosed("0".into())),
        }),
        Duration::from_millis(1),
    ));
    app.init_resource::<Sent>()
        .add_systems(bevy_app::PostUpdate, record.after(ControlSystems::Transmit));
    app.world_mut()
        .write_message(SetGameState::operator(GameState::Normal));
    app.update();
    (app, cameras, camera)
}

fn status(app: &bevy_app::App) -> Arc<VisionStatus> {
    app.world().resource::<VisionInput>().status.clone()
}

/// Wait until `done` holds, failing after a generous deadline.
fn until(what: &str, done: impl Fn() -> bool) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while !done() {
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        std::thread::yield_now();
    }
}

/// Hand one frame to the camera, wait until the thread has processed it,
/// then tick.
fn show(app: &mut bevy_app::App, camera: &Sender<Mat>, frame: &Mat) {
    let s = status(app);
    let before = s.read();
    camera.send(frame.clone()).unwrap();
    until("the frame to be processed", || s.read() > before);
    app.update();
}

fn our_defender(app: &mut bevy_app::App) -> Freshness {
    let mut q = app.world_mut().query::<(&Robot, &Tracking)>();
    q.iter(app.world())
        .find(|(r, _)| r.team == TeamColor::Blue && r.plate == PlateColor::Green)
        .map(|(_, t)| t.freshness)
        .unwrap()
}

fn brakes_only_after(sent: &[(f64, Vec<Instruction>)], from: f64) -> Vec<f64> {
    assert!(
        sent.iter()
            .all(|(t, i)| *t < from || i == &vec![Instruction::Brake(1000)]),
        "only brakes once stale: {sent:?}"
    );
    sent.iter()
        .filter(|(_, i)| i == &vec![Instruction::Brake(1000)])
        .map(|(t, _)| *t)
        .collect()
}

#[test]
fn a_camera_that_stops_is_reported_once_retried_and_our_robot_brakes() {
    let pitch = Pitch::built_in(0).unwrap();
    let frame = Renderer::new(&pitch, None)
        .unwrap()
        .render(
            &Drawing {
                ball: Some((DVec2::new(200.0, 0.0), 1.0)),
                robots: vec![DrawnRobot {
                    team: TeamColor::Blue,
                    plate: PlateColor::Green,
                    at: DVec2::new(-955.0, 0.0),
                    heading: 0.0,
                    scale: 1.0,
                }],
            },
            1,
        )
        .unwrap();
    let (mut app, cameras, camera) = app();
    for _ in 0..125 {
        show(&mut app, &camera, &frame);
    }
    let s = status(&app);
    assert_eq!(our_defender(&mut app), Freshness::Fresh);
    assert!(s.delivering());
    assert_eq!((s.opens(), s.outages(), s.read()), (1, 0, 125));
    assert_eq!(app.world().resource::<VisionInput>().frames, 125);
    // A control loop that falls behind: the channel holds two frames, the
    // rest are dropped and counted.
    for _ in 0..5 {
        camera.send(frame.clone()).unwrap();
    }
    until("five more frames", || s.read() == 130);
    assert_eq!(s.dropped(), 3);
    app.update();
    assert_eq!(app.world().resource::<VisionInput>().frames, 127);
    let sent_before = app.world().resource::<Sent>().0.len();
    assert!(sent_before > 0, "the planner acted on what vision saw");

    // The camera stops: reported once, reopened again and again.
    drop(camera);
    until("reopen attempts", || s.opens() >= 20);
    assert_eq!(s.outages(), 1, "reported once, not per attempt");
    assert!(!s.delivering());
    // Staleness counts from the last frame's capture, which is when the
    // thread read it, before the pipeline ran (slow in a debug build).
    let last_seen = {
        let mut q = app.world_mut().query::<(&Robot, &Tracking)>();
        q.iter(app.world())
            .find(|(r, _)| r.team == TeamColor::Blue && r.plate == PlateColor::Green)
            .and_then(|(_, t)| t.track.last_seen())
            .unwrap()
    };
    let step = 0.04; // the app's tick
    for _ in 0..60 {
        app.update();
    }
    assert_eq!(our_defender(&mut app), Freshness::Lost);
    let brakes = brakes_only_after(
        &app.world().resource::<Sent>().0[sent_before..],
        last_seen + 0.3,
    );
    assert!(!brakes.is_empty(), "our robot brakes while unseen");
    let after = brakes[0] - last_seen;
    assert!(
        (0.3 - 1e-9..0.3 + step + 1e-9).contains(&after),
        "the first brake {after} s after the last capture, within a tick of 0.3 s"
    );

    // The camera comes back: seen again, and the next outage is reported.
    let (camera, frames) = crossbeam_channel::unbounded();
    cameras.send(frames).unwrap();
    show(&mut app, &camera, &frame);
    until("the camera to deliver", || s.delivering());
    assert_eq!(our_defender(&mut app), Freshness::Fresh);
    assert_eq!(s.outages(), 1);
    drop(camera);
    until("the second outage", || s.outages() == 2);
}

/// What the vision thread found in its latest frame.
fn latest(app: &bevy_app::App) -> tractor_crab::vision::pipeline::FrameDetections {
    let input = app.world().resource::<VisionInput>();
    let latest = input.latest.lock().unwrap();
    latest.as_ref().map(|(_, d)| d.clone()).unwrap()
}

#[test]
fn ranges_the_console_saves_are_used_by_the_running_pipeline_from_its_next_frame() {
    use tractor_crab::vision::plugin::NewRanges;
    let (mut app, _cameras, camera) = app();
    let pitch = Pitch::built_in(0).unwrap();
    let frame = Renderer::new(&pitch, None)
        .unwrap()
        .render(
            &Drawing {
                ball: Some((DVec2::new(100.0, 50.0), 1.0)),
                robots: vec![],
            },
            1,
        )
        .unwrap();
    show(&mut app, &camera, &frame);
    assert!(
        latest(&app).ball.is_some(),
        "the ball with the pitch's ranges"
    );
    // A red range no pixel is in: the next frame shows no ball.
    let mut hsv = pitch.spec.hsv;
    hsv.red = ((0, 255, 255), (0, 255, 255));
    let ranges = app.world().resource::<NewRanges>().clone();
    ranges.publish(hsv);
    show(&mut app, &camera, &frame);
    assert!(latest(&app).ball.is_none(), "{:?}", latest(&app));
    ranges.publish(pitch.spec.hsv);
    show(&mut app, &camera, &frame);
    assert!(latest(&app).ball.is_some());
}
