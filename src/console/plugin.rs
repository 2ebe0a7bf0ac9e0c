//! The console's ECS side: requests from the page are applied in `Ingest`,
//! and a snapshot of the world is published in `Report`, so the server
//! never waits for a tick nor a tick for the server.

use std::net::SocketAddr;
use std::sync::{Arc, Mutex, RwLock};
use std::time::Instant;

use bevy_app::{App, Plugin, PostUpdate, PreUpdate, Update};
use bevy_ecs::prelude::*;
use bevy_time::Time;
use crossbeam_channel::Receiver;

use super::control::{self, Control};
use super::server::{self, Shared};
use super::snapshot::{
    Decision, Latency, LinkView, PlanView, RobotView, Snapshot, Tracked, freshness, state_words,
};
use super::{ConsoleConfig, ConsoleError};
use crate::comms::LinkStats;
use crate::plan::decision::{LastDecision, Memory};
use crate::plan::reload::ActivePlan;
use crate::plan::situation::Situation;
use crate::schedule::ControlSystems;
use crate::world::systems::OurColor;
use crate::world::{
    Ball, Controlled, Detections, GameState, Heading, Pitch, Pose, Robot, SetGameState, Sides,
    StateSource, SwitchSides, Tracking, Velocity,
};

/// A running console: where it listens, and its end of the channels.
#[derive(Resource)]
pub struct Console {
    /// The address it listens on (the port is real even when 0 was asked).
    pub addr: SocketAddr,
    latest: Arc<RwLock<(Arc<String>, GameState)>>,
    requests: Receiver<Control>,
    camera: Arc<RwLock<Option<super::camera::CameraFeed>>>,
    pitch_file: Option<std::path::PathBuf>,
}

impl Console {
    /// Bind the address and start the server.
    pub fn start(config: &ConsoleConfig) -> Result<Console, ConsoleError> {
        let bind = |source: std::io::Error| ConsoleError::Bind {
            addr: config.addr,
            source,
        };
        let listener = std::net::TcpListener::bind(config.addr).map_err(bind)?;
        let latest = Arc::new(RwLock::new((
            Arc::new("{}".to_string()),
            GameState::Stopped,
        )));
        let (tx, requests) = crossbeam_channel::unbounded();
        let camera = Arc::new(RwLock::new(None));
        let shared = Shared {
            latest: latest.clone(),
            requests: tx,
            token: config.token.clone(),
            camera: camera.clone(),
            limits: config.limits,
        };
        let addr = server::spawn(listener, shared).map_err(bind)?;
        Ok(Console {
            addr,
            latest,
            requests,
            camera,
            pitch_file: config.pitch_file.clone(),
        })
    }

    /// The page's address, with the token when there is one.
    pub fn url(&self, token: Option<&str>) -> String {
        match token {
            Some(t) => format!("http://{}/?token={t}", self.addr),
            None => format!("http://{}/", self.addr),
        }
    }
}

impl Drop for Console {
    /// The run is ending: keep the console's threads out of OpenCV from now
    /// on (the process tears it down next).
    fn drop(&mut self) {
        if let Ok(camera) = self.camera.read()
            && let Some(feed) = camera.as_ref()
        {
            feed.gate.close();
        }
    }
}

/// Where the newest frame is on its way to the radio: when it was
/// captured (on the `Time` clock) and the wall-clock marks of its tick.
#[derive(Resource, Default)]
pub struct FrameClock {
    captured_at: Option<f64>,
    taken_in: Option<(f64, Instant)>,
    acted: Option<Instant>,
    last: Option<Latency>,
}

/// Adds a started [`Console`] to a match app.
pub struct ConsolePlugin {
    console: Mutex<Option<Console>>,
}

impl ConsolePlugin {
    /// The plugin of a console already started.
    pub fn new(console: Console) -> ConsolePlugin {
        ConsolePlugin {
            console: Mutex::new(Some(console)),
        }
    }
}

impl Plugin for ConsolePlugin {
    fn build(&self, app: &mut App) {
        let Some(console) = self.console.lock().ok().and_then(|mut c| c.take()) else {
            return;
        };
        // With a camera in the run (vision, or the simulated camera's
        // frames), the page gets its camera view.
        let world = app.world();
        if let (Some(frames), Some(pitch)) = (
            world.get_resource::<crate::vision::plugin::FrameFeed>(),
            world.get_resource::<Pitch>(),
        ) && let Ok(mut camera) = console.camera.write()
        {
            let mut feed = super::camera::CameraFeed::new(
                frames.0.clone(),
                pitch.spec.hsv,
                console.pitch_file.clone(),
            );
            feed.pipeline = world
                .get_resource::<crate::vision::plugin::NewRanges>()
                .cloned();
            *camera = Some(feed);
        }
        app.insert_resource(console)
            .init_resource::<FrameClock>()
            .add_systems(
                PreUpdate,
                // Both write game-state messages: the operator's typed
                // commands of a tick go first, then the page's.
                apply_console_requests
                    .in_set(ControlSystems::Ingest)
                    .after(crate::world::operator::OperatorSystems::Commands),
            )
            .add_systems(
                Update,
                (
                    note_frames
                        .in_set(ControlSystems::Smooth)
                        .before(crate::world::WorldSystems::Smooth),
                    note_actions
                        .in_set(ControlSystems::Act)
                        .after(crate::plan::decision::PlanSystems::Send),
                ),
            )
            .add_systems(PostUpdate, publish_snapshot.in_set(ControlSystems::Report));
    }
}

/// The page's requests into messages, checked against the state now.
pub fn apply_console_requests(
    console: Res<Console>,
    state: Res<GameState>,
    mut states: MessageWriter<SetGameState>,
    mut switches: MessageWriter<SwitchSides>,
) {
    while let Ok(request) = console.requests.try_recv() {
        if let Err(refusal) = control::allowed(*state, request) {
            tracing::warn!("console: {request:?} refused: {}", refusal.reason);
            continue;
        }
        tracing::info!("console: {request:?}");
        match request {
            Control::Set(s) => {
                states.write(SetGameState(s, StateSource::Console));
            }
            Control::Switch => {
                switches.write(SwitchSides);
            }
        }
    }
}

/// A frame came in this tick: note its capture time and the tick's start.
pub fn note_frames(
    time: Res<Time>,
    mut frames: MessageReader<Detections>,
    mut clock: ResMut<FrameClock>,
) {
    if let Some(newest) = frames.read().map(|d| d.captured_at).reduce(f64::max) {
        clock.captured_at = Some(newest);
        clock.taken_in = Some((time.elapsed_secs_f64(), Instant::now()));
        clock.acted = None;
    }
}

/// The planner's actions for this tick are out.
pub fn note_actions(mut clock: ResMut<FrameClock>) {
    if clock.taken_in.is_some() && clock.acted.is_none() {
        clock.acted = Some(Instant::now());
    }
}

/// The frame's latency once the radio has been written (in `Report`).
fn latency(clock: &mut FrameClock) -> Option<Latency> {
    if let (Some(captured), Some((tick, started)), Some(acted)) =
        (clock.captured_at, clock.taken_in, clock.acted)
    {
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1000.0;
        let vision_ms = ((tick - captured) * 1000.0).max(0.0);
        let control_ms = ms(acted.duration_since(started));
        let radio_ms = ms(acted.elapsed());
        clock.last = Some(Latency {
            vision_ms,
            control_ms,
            radio_ms,
            total_ms: vision_ms + control_ms + radio_ms,
        });
        clock.taken_in = None;
    }
    clock.last
}

fn tracked(pose: &Pose, velocity: &Velocity, tracking: &Tracking) -> Tracked {
    Tracked {
        at: pose.pitch.to_array(),
        velocity: velocity.pitch.to_array(),
        raw: tracking.raw.map(|r| r.to_array()),
        freshness: freshness(tracking.freshness),
    }
}

/// The world after this tick, as JSON for the page.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn publish_snapshot(
    console: Res<Console>,
    time: Res<Time>,
    state: Res<GameState>,
    ours: Res<OurColor>,
    sides: Res<Sides>,
    pitch: Res<Pitch>,
    links: Option<Res<LinkStats>>,
    plan: Option<Res<ActivePlan>>,
    mut clock: ResMut<FrameClock>,
    ball: Query<(&Pose, &Velocity, &Tracking), With<Ball>>,
    robots: Query<(
        &Robot,
        &Pose,
        &Velocity,
        &Heading,
        &Tracking,
        Option<&Controlled>,
        Option<(&LastDecision, &Memory, &Situation)>,
    )>,
) {
    let Ok((bp, bv, bt)) = ball.single() else {
        return;
    };
    // The defending point, as Assess wrote it, in the pitch frame.
    let defend_point = robots
        .iter()
        .find_map(|(.., planner)| planner)
        .map(|(.., situation)| sides.to_pitch(situation.defend_point).to_array());
    let robots = robots
        .iter()
        .map(|(r, p, v, h, t, c, planner)| RobotView {
            team: r.team,
            plate: r.plate,
            tracked: tracked(p, v, t),
            heading_deg: h.pitch.to_degrees(),
            link: c.map(|c| c.link.to_string()),
            decision: planner.and_then(|(last, ..)| {
                last.explanation.as_ref().map(|e| Decision {
                    at: last.at,
                    explanation: e.clone(),
                })
            }),
            catch_point: planner
                .and_then(|(_, memory, _)| memory.catch_point)
                .map(|(point, _)| sides.to_pitch(point).to_array()),
        })
        .collect();
    let plan = plan.map(|p| PlanView {
        path: p.path.as_ref().map(|p| p.display().to_string()),
        error: p.last_error.clone(),
    });
    let links = links
        .map(|l| {
            l.0.iter()
                .map(|(robot, s)| LinkView {
                    robot: robot.to_string(),
                    rtt_ms: s.rtt.mean().map(|d| d.as_secs_f64() * 1000.0),
                    sent: s.sent,
                    resent: s.resent,
                    last_debug: s.last_debug.clone(),
                    last_error: s.last_error.clone(),
                })
                .collect()
        })
        .unwrap_or_default();
    let snapshot = Snapshot {
        time: time.elapsed_secs_f64(),
        state: state_words(*state),
        enabled: control::enabled(*state),
        ours: ours.0,
        our_goal: sides.our_goal,
        pitch: [pitch.spec.length, pitch.spec.width],
        goal_mouth: pitch.spec.goal_mouth,
        ball: tracked(bp, bv, bt),
        robots,
        links,
        defend_point,
        plan,
        latency: latency(&mut clock),
    };
    match serde_json::to_string(&snapshot) {
        Ok(json) => {
            if let Ok(mut l) = console.latest.write() {
                *l = (Arc::new(json), *state);
            }
        }
        Err(e) => tracing::warn!("console: snapshot not sent: {e}"),
    }
}
