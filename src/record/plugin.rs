//! The recorder in the app: systems that write each tick's detections, world, game state, decisions, radio lines, log lines and frames.
//!
//! [`RecordPlugin::start`] creates the file before the match (an error
//! there is the caller's exit 2); the plugin's systems run in `Report`,
//! after everything the tick did, and only read the world and write to the
//! [`Recorder`] resource, which hands the encoded messages to the
//! recording's own thread ([`super::background`]). The file is finished
//! when the recorder is dropped with the app, or by [`finish`] with the
//! match's result.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use bevy_app::{App, Plugin, PostUpdate};
use bevy_ecs::prelude::*;
use bevy_time::Time;
use glam::DVec2;
use sha1::{Digest, Sha1};

use super::background::Background;
use super::channels::{DecisionMsg, GameStateMsg};
use super::file::{RecordError, Recording};
use super::items::{Item, RadioLine, Track, TrackId};
use super::logs;
use super::scene::{RobotMark, SceneView};
use crate::comms::plugin::{LinkStats, Radios};
use crate::console::snapshot::state_words;
use crate::plan::decision::{DecisionClock, LastDecision, Memory};
use crate::plan::situation::Situation;
use crate::schedule::ControlSystems;
use crate::world::{
    Ball, Controlled, Detections, Freshness, GameState, GameStateChanged, Heading, Pitch, Pose,
    Robot, Sides, TeamColor, Tracking, Velocity,
};

/// What to record, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSpec {
    /// The file.
    pub path: PathBuf,
    /// Camera frames a second (0: none).
    pub frames_fps: f64,
}

/// What a recording says about its match, in its `crab` metadata record.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MatchInfo {
    /// Our colour.
    pub ours: Option<TeamColor>,
    /// The side our goal is on at the start (`left`, `right`).
    pub our_goal: String,
    /// `live` or `sim`, and the seed of a simulated one.
    pub source: String,
    /// The seed, for a simulated match.
    pub seed: Option<u64>,
    /// The pitch and world parameters, as RON.
    pub pitch_ron: String,
    /// The world parameters, as RON.
    pub world_ron: String,
    /// Whether our robots' links send the extension instructions (the
    /// planner reads it, so replay needs it).
    pub extensions: bool,
}

/// The recording of this app's match.
#[derive(Resource)]
pub struct Recorder {
    rec: Background,
    frames_every: Option<f64>,
    last_frame: Option<f64>,
    last_scene: Option<f64>,
    last_pitch: Option<f64>,
    started: bool,
    decided: NewDecisions,
    ours: TeamColor,
    our_goal: Option<crate::world::Side>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder").field("rec", &self.rec).finish()
    }
}

impl Recorder {
    fn send(&mut self, item: Item) {
        self.rec.send(item);
    }
}

/// A plan's files and the SHA-1 of their names and contents, short.
pub fn plan_files(files: &[PathBuf]) -> (Vec<(String, String)>, String) {
    let mut hash = Sha1::new();
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(f).unwrap_or_default();
        let name = f.display().to_string();
        hash.update(name.as_bytes());
        hash.update([0]);
        hash.update(text.as_bytes());
        hash.update([0]);
        out.push((name, text));
    }
    let digest = hash.finalize();
    let hex: String = digest.iter().take(6).map(|b| format!("{b:02x}")).collect();
    (out, hex)
}

/// Records the match of the app it is added to.
pub struct RecordPlugin {
    recorder: std::sync::Mutex<Option<Recorder>>,
}

impl RecordPlugin {
    /// Create the file of `spec` and write its start: the match's
    /// `info`, the plan's files and hash.
    pub fn start(
        spec: &RecordSpec,
        info: &MatchInfo,
        plan: Option<&crate::plan::reload::ActivePlan>,
        epoch_ns: u64,
    ) -> Result<RecordPlugin, RecordError> {
        let mut crab = BTreeMap::new();
        crab.insert("version".into(), env!("CARGO_PKG_VERSION").into());
        crab.insert("source".into(), info.source.clone());
        if let Some(seed) = info.seed {
            crab.insert("seed".into(), seed.to_string());
        }
        let ours = info.ours.unwrap_or(TeamColor::Blue);
        crab.insert("ours".into(), format!("{ours:?}").to_lowercase());
        crab.insert("our_goal".into(), info.our_goal.clone());
        crab.insert("pitch".into(), info.pitch_ron.clone());
        crab.insert("world".into(), info.world_ron.clone());
        crab.insert("extensions".into(), info.extensions.to_string());
        crab.insert("frames_fps".into(), spec.frames_fps.to_string());
        crab.insert("epoch_ns".into(), epoch_ns.to_string());
        let mut plan_record = BTreeMap::new();
        if let Some(p) = plan {
            let (files, hash) = plan_files(&p.plan.files);
            plan_record.insert(
                "path".into(),
                p.path
                    .as_ref()
                    .map_or(p.plan.origin.clone(), |p| p.display().to_string()),
            );
            plan_record.insert("hash".into(), hash);
            for (i, (name, text)) in files.into_iter().enumerate() {
                plan_record.insert(format!("file{i}"), name);
                plan_record.insert(format!("text{i}"), text);
            }
        }
        let rec = Recording::create(&spec.path, &[("crab", crab), ("plan", plan_record)])?;
        Ok(RecordPlugin {
            recorder: std::sync::Mutex::new(Some(Recorder {
                rec: Background::spawn(rec, epoch_ns),
                frames_every: (spec.frames_fps > 0.0).then(|| 1.0 / spec.frames_fps),
                last_frame: None,
                last_scene: None,
                last_pitch: None,
                started: false,
                decided: NewDecisions::default(),
                ours,
                our_goal: None,
            })),
        })
    }
}

impl Plugin for RecordPlugin {
    fn build(&self, app: &mut App) {
        let Some(recorder) = self.recorder.lock().ok().and_then(|mut r| r.take()) else {
            return;
        };
        if let Some(mut radios) = app.world_mut().get_resource_mut::<Radios>() {
            for radio in radios.0.values_mut() {
                radio.tap();
            }
        }
        logs::keep();
        app.insert_resource(recorder).add_systems(
            PostUpdate,
            (
                record_game_state,
                record_detections,
                record_decisions,
                record_radio,
                record_world,
                record_logs,
                record_frames,
            )
                .chain()
                .in_set(ControlSystems::Report),
        );
    }
}

/// Finish the app's recording with the match's `result` (pairs for the
/// `result` metadata record); an app without one does nothing.
pub fn finish(app: &mut App, result: BTreeMap<String, String>) -> Result<(), RecordError> {
    let Some(mut r) = app.world_mut().remove_resource::<Recorder>() else {
        return Ok(());
    };
    r.rec.metadata("result", result);
    logs::stop();
    r.rec.finish().map(|_| ())
}

/// The game state at the start, then each change with who made it, and
/// each switch of ends.
pub fn record_game_state(
    time: Res<Time>,
    state: Res<GameState>,
    sides: Res<Sides>,
    mut changes: MessageReader<GameStateChanged>,
    mut r: ResMut<Recorder>,
) {
    let tick = time.elapsed_secs_f64();
    let our_goal = side_name(sides.our_goal);
    if !r.started {
        r.started = true;
        r.our_goal = Some(sides.our_goal);
        let msg = GameStateMsg {
            tick,
            from: None,
            to: state_words(*state).to_string(),
            by: "start".to_string(),
            our_goal,
        };
        r.send(Item::GameState(msg));
        // Changes this first tick are in the state already.
        changes.clear();
        return;
    }
    let changes: Vec<GameStateChanged> = changes.read().copied().collect();
    if r.our_goal != Some(sides.our_goal) {
        r.our_goal = Some(sides.our_goal);
        // Ends switch in Smooth, before any change of state in Assess.
        let before = changes.first().map_or(*state, |c| c.from);
        let msg = GameStateMsg {
            tick,
            from: Some(state_words(before).to_string()),
            to: state_words(before).to_string(),
            by: "switch".to_string(),
            our_goal: our_goal.clone(),
        };
        r.send(Item::GameState(msg));
    }
    for c in changes {
        let msg = GameStateMsg {
            tick,
            from: Some(state_words(c.from).to_string()),
            to: state_words(c.to).to_string(),
            by: c.by.name().to_string(),
            our_goal: our_goal.clone(),
        };
        r.send(Item::GameState(msg));
    }
}

/// `left` or `right`.
pub fn side_name(side: crate::world::Side) -> String {
    format!("{side:?}").to_lowercase()
}

/// Each frame's detections as the world model took them in.
pub fn record_detections(
    time: Res<Time>,
    mut frames: MessageReader<Detections>,
    mut r: ResMut<Recorder>,
) {
    let tick = time.elapsed_secs_f64();
    for d in frames.read() {
        r.send(Item::Detections(tick, d.clone()));
    }
}

/// Each new decision of our robots, with its explanation.
pub fn record_decisions(
    time: Res<Time>,
    robots: Query<(&Controlled, &LastDecision, &DecisionClock)>,
    mut r: ResMut<Recorder>,
) {
    let tick = time.elapsed_secs_f64();
    for msg in r.decided.take(tick, robots) {
        r.send(Item::Decision(msg));
    }
}

/// Which decisions were seen already: the recorder and replay take each
/// new one once, as a [`DecisionMsg`].
#[derive(Debug, Clone, Default)]
pub struct NewDecisions(BTreeMap<crate::protocol::Address, f64>);

impl NewDecisions {
    /// The decisions made since the last call, at `tick`.
    pub fn take<'a>(
        &mut self,
        tick: f64,
        robots: impl IntoIterator<Item = (&'a Controlled, &'a LastDecision, &'a DecisionClock)>,
    ) -> Vec<DecisionMsg> {
        let mut out = Vec::new();
        for (c, last, clock) in robots {
            let (Some(at), Some(e)) = (last.at, last.explanation.as_ref()) else {
                continue;
            };
            if self.0.get(&c.link) == Some(&at) {
                continue;
            }
            self.0.insert(c.link, at);
            out.push(DecisionMsg {
                tick,
                robot: c.link.to_string(),
                departure: clock.departure.map(|d| d.describe().to_string()),
                role: e.role.to_string(),
                goal: e.goal.to_string(),
                rule: e.rule,
                rule_file: e.rule_file.to_string(),
                rule_line: e.rule_line,
                considered: e
                    .considered
                    .iter()
                    .map(|k| {
                        (
                            k.action.to_string(),
                            k.failed.as_ref().map(|f| f.to_string()),
                        )
                    })
                    .collect(),
                action: e.action.map(str::to_string),
                instructions: e.instructions.to_string(),
                next_at: clock.next_at,
            });
        }
        out
    }
}

/// Every line each radio sent and heard this tick, with its link's figures.
pub fn record_radio(
    time: Res<Time>,
    radios: Option<ResMut<Radios>>,
    stats: Option<Res<LinkStats>>,
    mut r: ResMut<Recorder>,
) {
    let Some(mut radios) = radios else {
        return;
    };
    let tick = time.elapsed_secs_f64();
    for (robot, radio) in radios.0.iter_mut() {
        let figures = stats.as_ref().and_then(|s| s.0.get(robot));
        for t in radio.take_tapped() {
            r.send(Item::Radio(
                tick,
                RadioLine {
                    robot: *robot,
                    kind: t.kind,
                    line: t.line,
                    sent: figures.map_or(0, |f| f.sent),
                    resent: figures.map_or(0, |f| f.resent),
                    rtt_ms: figures
                        .and_then(|f| f.rtt.mean())
                        .map(|d| d.as_secs_f64() * 1000.0),
                },
            ));
        }
    }
}

fn track(id: TrackId, p: &Pose, v: &Velocity, h: Option<&Heading>, t: &Tracking) -> Track {
    Track {
        id,
        at: p.pitch,
        velocity: v.pitch,
        heading: h.map(|h| h.pitch),
        freshness: t.freshness,
    }
}

/// The smoothed world after the tick, and the same as a 3D scene.
#[allow(clippy::type_complexity)]
pub fn record_world(
    time: Res<Time>,
    pitch: Res<Pitch>,
    sides: Res<Sides>,
    ball: Query<(&Pose, &Velocity, &Tracking), With<Ball>>,
    robots: Query<(
        &Robot,
        &Pose,
        &Velocity,
        &Heading,
        &Tracking,
        Option<(&Memory, &Situation)>,
    )>,
    mut r: ResMut<Recorder>,
) {
    let tick = time.elapsed_secs_f64();
    let mut tracks = [None; 5];
    let mut view = SceneView {
        pitch: DVec2::new(pitch.spec.length, pitch.spec.width),
        goal_mouth: pitch.spec.goal_mouth,
        ..SceneView::default()
    };
    if let Ok((p, v, t)) = ball.single() {
        tracks[0] = Some(track(TrackId::Ball, p, v, None, t));
        if t.freshness != Freshness::Unseen {
            view.ball = Some((p.pitch, v.pitch));
        }
    }
    let scene_due = r.last_scene.is_none_or(|t| tick - t >= SCENE_EVERY - 1e-9);
    let mut marks: [Option<_>; 4] = [None; 4];
    for (k, m) in robots.iter().take(4).enumerate() {
        marks[k] = Some(m);
    }
    marks.sort_by_key(|m| m.map(|(robot, ..)| (robot.team, robot.plate)));
    for (k, (robot, p, v, h, t, planner)) in marks.into_iter().flatten().enumerate() {
        let id = TrackId::Robot(robot.team, robot.plate);
        tracks[k + 1] = Some(track(id, p, v, Some(h), t));
        if scene_due && t.freshness != Freshness::Unseen {
            view.robots.push(RobotMark {
                id: id.name(),
                blue: robot.team == TeamColor::Blue,
                at: p.pitch,
                heading: h.pitch,
                fresh: t.freshness == Freshness::Fresh,
            });
        }
        if let Some((memory, situation)) = planner {
            view.defend_point = Some(sides.to_pitch(situation.defend_point));
            if let Some((point, _)) = memory.catch_point {
                view.catch_points.push(sides.to_pitch(point));
            }
        }
    }
    r.send(Item::World(tick, tracks));
    if !scene_due {
        return;
    }
    // The pitch does not move: once a second is enough to find it
    // wherever one seeks.
    view.with_pitch = r.last_pitch.is_none_or(|t| tick - t >= 1.0 - 1e-9);
    if view.with_pitch {
        r.last_pitch = Some(tick);
    }
    r.last_scene = Some(tick);
    r.send(Item::Scene(tick, view));
}

/// The scene's period, s: ten a second.
pub const SCENE_EVERY: f64 = 0.1;

/// This thread's log lines of the tick, but the other team's (a simulated
/// match runs both teams' apps on one thread).
pub fn record_logs(time: Res<Time>, mut r: ResMut<Recorder>) {
    let tick = time.elapsed_secs_f64();
    let theirs = format!("color={:?}", r.ours.other());
    for line in logs::drain() {
        if !line.scope.contains(&theirs) {
            r.send(Item::Log(tick, line));
        }
    }
}

/// The newest camera frame as JPEG, at the recording's frame rate.
pub fn record_frames(
    time: Res<Time>,
    feed: Option<Res<crate::vision::plugin::FrameFeed>>,
    mut r: ResMut<Recorder>,
) {
    let (Some(every), Some(feed)) = (r.frames_every, feed) else {
        return;
    };
    let tick = time.elapsed_secs_f64();
    if r.last_frame.is_some_and(|t| tick - t < every - 1e-9) {
        return;
    }
    let frame = {
        let Ok(latest) = feed.0.lock() else {
            return;
        };
        let Some((mat, _)) = latest.as_ref() else {
            return;
        };
        mat.clone()
    };
    r.last_frame = Some(tick);
    r.send(Item::Frame(tick, frame));
}

/// Where `crab sim --record DIR` puts the match of `seed`.
pub fn match_file(dir: &Path, seed: u64) -> PathBuf {
    dir.join(format!("seed-{seed}.mcap"))
}
