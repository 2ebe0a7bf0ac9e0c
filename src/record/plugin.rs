//! The recorder in the app: the file started before the match, the resource that hands each tick's facts to the recording thread, and the file finished with the result.
//!
//! [`RecordPlugin::start`] creates the file before the match (an error
//! there is the caller's exit 2); the plugin's one system
//! ([`super::systems::record_tick`]) runs in `Report`, after everything
//! the tick did, and only reads the world and writes to the [`Recorder`]
//! resource, which hands the facts to the recording's own thread
//! ([`super::background`]), where they are encoded. The file is finished
//! when the recorder is dropped with the app, or by [`finish`] with the
//! match's result.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use bevy_app::{App, Plugin, PostUpdate};
use bevy_ecs::prelude::*;
use sha1::{Digest, Sha1};

use super::background::Background;
use super::file::{RecordError, Recording};
use super::logs;
use super::systems::{NewDecisions, Recorder};
use crate::comms::plugin::Radios;
use crate::schedule::ControlSystems;
use crate::world::TeamColor;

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
        RecordPlugin::begin(
            Some(&spec.path),
            None,
            spec.frames_fps,
            info,
            plan,
            epoch_ns,
        )
    }

    /// Record to the file at `path`, serve `live`, or both, with
    /// `frames_fps` camera frames a second.
    pub fn begin(
        path: Option<&Path>,
        live: Option<super::live::Live>,
        frames_fps: f64,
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
        crab.insert("frames_fps".into(), frames_fps.to_string());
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
        let rec = match path {
            Some(path) => Some(Recording::create(
                path,
                &[("crab", crab), ("plan", plan_record)],
            )?),
            None => None,
        };
        Ok(RecordPlugin {
            recorder: std::sync::Mutex::new(Some(Recorder {
                rec: Background::spawn(rec, live, epoch_ns, info.source == "sim"),
                frames_every: (frames_fps > 0.0).then(|| 1.0 / frames_fps),
                last_frame: None,
                last_scene: None,
                started: false,
                decided: NewDecisions::default(),
                theirs: format!("color={:?}", ours.other()),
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
        // One system: each system a tick runs costs its dispatch, and
        // recording is to cost the tick little (docs/recording.md).
        app.insert_resource(recorder).add_systems(
            PostUpdate,
            super::systems::record_tick.in_set(ControlSystems::Report),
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

/// Where `crab sim --record DIR` puts the match of `seed`.
pub fn match_file(dir: &Path, seed: u64) -> PathBuf {
    dir.join(format!("seed-{seed}.mcap"))
}
