//! The recorder resource and its one system: what each tick hands the recording thread (game state, detections, decisions, radio lines, the world and scene, log lines, frames).
//!
//! One system rather than one for each channel, because each system a
//! tick runs costs its dispatch, and recording is to cost the tick little:
//! the system only reads the world and copies plain facts into
//! [`Item`]s; the recording thread encodes them ([`super::items`]).

use std::collections::BTreeMap;

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;
use bevy_time::Time;
use glam::DVec2;

use super::background::Background;
use super::channels::{DecisionMsg, GameStateMsg};
use super::items::{Item, RadioLine, Track, TrackId};
use super::logs;
use super::scene::{RobotMark, SceneView};
use crate::comms::plugin::{LinkStats, Radios};
use crate::console::snapshot::state_words;
use crate::plan::decision::{DecisionClock, LastDecision, Memory};
use crate::plan::situation::Situation;
use crate::world::{
    Ball, Controlled, Detections, Freshness, GameState, GameStateChanged, Heading, Pitch, Pose,
    Robot, Sides, TeamColor, Tracking, Velocity,
};

/// The ball's track.
type BallTrack = (&'static Pose, &'static Velocity, &'static Tracking);

/// A robot's track, and our planner's marks for one of ours.
type RobotTrack = (
    &'static Robot,
    &'static Pose,
    &'static Velocity,
    &'static Heading,
    &'static Tracking,
    Option<(&'static Memory, &'static Situation)>,
);

/// The recording of this app's match.
#[derive(Resource)]
pub struct Recorder {
    pub(super) rec: Background,
    pub(super) frames_every: Option<f64>,
    pub(super) last_frame: Option<f64>,
    pub(super) last_scene: Option<f64>,
    pub(super) started: bool,
    pub(super) decided: NewDecisions,
    /// How the other team's log lines are marked (`color=Yellow`).
    pub(super) theirs: String,
    pub(super) our_goal: Option<crate::world::Side>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder").field("rec", &self.rec).finish()
    }
}

impl Recorder {
    pub(super) fn send(&mut self, item: Item) {
        self.rec.send(item);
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
                    .map(|k| super::channels::ConsideredMsg {
                        action: k.action.to_string(),
                        failed: k.failed.as_ref().map(|f| f.to_string()),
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

/// Everything a tick's recording reads.
#[derive(SystemParam)]
pub struct TickFacts<'w, 's> {
    time: Res<'w, Time>,
    state: Res<'w, GameState>,
    sides: Res<'w, Sides>,
    pitch: Res<'w, Pitch>,
    changes: MessageReader<'w, 's, GameStateChanged>,
    frames: MessageReader<'w, 's, Detections>,
    decided: Query<
        'w,
        's,
        (
            &'static Controlled,
            &'static LastDecision,
            &'static DecisionClock,
        ),
    >,
    ball: Query<'w, 's, BallTrack, With<Ball>>,
    robots: Query<'w, 's, RobotTrack>,
    radios: Option<ResMut<'w, Radios>>,
    stats: Option<Res<'w, LinkStats>>,
    feed: Option<Res<'w, crate::vision::plugin::FrameFeed>>,
}

/// Record the tick, after everything it did.
pub fn record_tick(mut f: TickFacts, mut r: ResMut<Recorder>) {
    let r = &mut *r;
    let tick = f.time.elapsed_secs_f64();
    game_state(r, tick, *f.state, &f.sides, &mut f.changes);
    for d in f.frames.read() {
        r.send(Item::Detections(tick, d.clone()));
    }
    for msg in r.decided.take(tick, f.decided) {
        r.send(Item::Decision(msg));
    }
    if let Some(radios) = f.radios.as_deref_mut() {
        radio(r, tick, radios, f.stats.as_deref());
    }
    world(r, tick, &f.pitch, &f.sides, &f.ball, &f.robots);
    for line in logs::drain() {
        // Not the other team's (a simulated match runs both teams' apps
        // on one thread).
        if !line.scope.contains(&r.theirs) {
            r.send(Item::Log(tick, line));
        }
    }
    if let Some(feed) = f.feed.as_deref() {
        frame(r, tick, feed);
    }
}

/// The game state at the start, then each change with who made it, and
/// each switch of ends.
fn game_state(
    r: &mut Recorder,
    tick: f64,
    state: GameState,
    sides: &Sides,
    changes: &mut MessageReader<GameStateChanged>,
) {
    let our_goal = || sides.our_goal.name().to_string();
    if !r.started {
        r.started = true;
        r.our_goal = Some(sides.our_goal);
        let msg = GameStateMsg {
            tick,
            from: None,
            to: state_words(state).to_string(),
            by: "start".to_string(),
            our_goal: our_goal(),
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
        let before = changes.first().map_or(state, |c| c.from);
        let msg = GameStateMsg {
            tick,
            from: Some(state_words(before).to_string()),
            to: state_words(before).to_string(),
            by: "switch".to_string(),
            our_goal: our_goal(),
        };
        r.send(Item::GameState(msg));
    }
    for c in changes {
        let msg = GameStateMsg {
            tick,
            from: Some(state_words(c.from).to_string()),
            to: state_words(c.to).to_string(),
            by: c.by.name().to_string(),
            our_goal: our_goal(),
        };
        r.send(Item::GameState(msg));
    }
}

/// Every line each radio sent and heard this tick, with its link's figures.
fn radio(r: &mut Recorder, tick: f64, radios: &mut Radios, stats: Option<&LinkStats>) {
    for (robot, radio) in radios.0.iter_mut() {
        let figures = stats.and_then(|s| s.0.get(robot));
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
fn world(
    r: &mut Recorder,
    tick: f64,
    pitch: &Pitch,
    sides: &Sides,
    ball: &Query<BallTrack, With<Ball>>,
    robots: &Query<RobotTrack>,
) {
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
        if !scene_due {
            continue;
        }
        if t.freshness != Freshness::Unseen {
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
    r.last_scene = Some(tick);
    r.send(Item::Scene(tick, view));
}

/// The scene's period, s: ten a second.
pub const SCENE_EVERY: f64 = 0.1;

/// The newest camera frame as JPEG, at the recording's frame rate.
fn frame(r: &mut Recorder, tick: f64, feed: &crate::vision::plugin::FrameFeed) {
    let Some(every) = r.frames_every else {
        return;
    };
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
