//! The plan in use, and hot reload: a changed file compiled on its own thread and swapped in between ticks.
//!
//! Every file of the plan's `extends` chain is watched. A change starts a
//! compile on a thread of its own; the control loop only polls its result,
//! so a big plan never stalls a tick. A plan that compiles replaces the old
//! one at the start of a tick; one that does not leaves the old one in
//! place and its error, with position, is logged and shown on the console.

use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::SystemTime;

use bevy_ecs::prelude::*;
use bevy_time::Time;

use super::compile::{Plan, Warning};
use super::vocabulary::Vocabulary;
use crate::assets::AssetError;

type Compiled = Result<(Plan, Vec<Warning>), AssetError>;

/// The plan in use, and where it came from.
#[derive(Resource)]
pub struct ActivePlan {
    /// The compiled plan.
    pub plan: Plan,
    /// Its file, watched for changes (none for a plan built in memory).
    pub path: Option<PathBuf>,
    /// The last reload's error, if the last change did not compile.
    pub last_error: Option<String>,
    /// How many times a changed plan was swapped in.
    pub reloads: u64,
    watched: Vec<(PathBuf, Option<SystemTime>)>,
    next_check: f64,
    compiling: Option<Mutex<Receiver<Compiled>>>,
}

fn modified(path: &std::path::Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

impl ActivePlan {
    /// A plan from `path` (its files watched), or built in memory.
    pub fn new(plan: Plan, path: Option<PathBuf>) -> ActivePlan {
        let mut active = ActivePlan {
            plan,
            path,
            last_error: None,
            reloads: 0,
            watched: Vec::new(),
            next_check: 0.0,
            compiling: None,
        };
        active.watch(&[]);
        active
    }

    /// Watch the plan's files (and its path), keeping the times already seen.
    fn watch(&mut self, seen: &[(PathBuf, Option<SystemTime>)]) {
        let Some(path) = &self.path else {
            return;
        };
        let mut files = self.plan.files.clone();
        if !files.contains(path) {
            files.push(path.clone());
        }
        self.watched = files
            .into_iter()
            .map(|f| {
                let t = seen
                    .iter()
                    .find(|(p, _)| *p == f)
                    .map_or_else(|| modified(&f), |(_, t)| *t);
                (f, t)
            })
            .collect();
    }

    /// Whether a reload is compiling now.
    pub fn compiling(&self) -> bool {
        self.compiling.is_some()
    }

    fn changed(&mut self) -> bool {
        let mut changed = false;
        for (path, seen) in &mut self.watched {
            let now = modified(path);
            if now.is_some() && now != *seen {
                *seen = now;
                changed = true;
            }
        }
        changed
    }

    fn apply(&mut self, result: Compiled) {
        let path = self.path.clone().unwrap_or_default();
        match result {
            Ok((plan, warnings)) => {
                for w in warnings {
                    tracing::warn!("{w}");
                }
                tracing::info!("plan {} reloaded", path.display());
                self.plan = plan;
                self.last_error = None;
                self.reloads += 1;
                let seen = std::mem::take(&mut self.watched);
                self.watch(&seen);
            }
            Err(e) => {
                tracing::error!("plan not reloaded, the old one stays: {e}");
                self.last_error = Some(e.to_string());
            }
        }
    }
}

/// How often the plan's files are looked at, seconds.
const RELOAD_EVERY: f64 = 0.5;

/// Start compiling a changed plan off the control thread; swap in a
/// finished compile that succeeded.
pub fn reload_plan(time: Res<Time>, vocabulary: Res<Vocabulary>, mut active: ResMut<ActivePlan>) {
    if let Some(rx) = &active.compiling {
        let polled = match rx.lock() {
            Ok(rx) => rx.try_recv(),
            Err(_) => Err(TryRecvError::Disconnected),
        };
        match polled {
            Ok(result) => {
                active.compiling = None;
                active.apply(result);
            }
            Err(TryRecvError::Empty) => return,
            Err(TryRecvError::Disconnected) => {
                active.compiling = None;
                tracing::error!("plan not reloaded: its compile stopped");
            }
        }
    }
    let now = time.elapsed_secs_f64();
    if now < active.next_check {
        return;
    }
    active.next_check = now + RELOAD_EVERY;
    let Some(path) = active.path.clone() else {
        return;
    };
    if !active.changed() {
        return;
    }
    let (tx, rx) = mpsc::channel();
    let vocabulary = vocabulary.clone();
    let spawned = std::thread::Builder::new()
        .name("plan-compile".into())
        .spawn(move || {
            let _ = tx.send(super::load_with(&path, &vocabulary));
        });
    match spawned {
        Ok(_) => active.compiling = Some(Mutex::new(rx)),
        Err(e) => tracing::error!("plan not reloaded: no thread to compile it: {e}"),
    }
}
