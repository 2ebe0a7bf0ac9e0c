//! Playing many headless matches on all cores, in seed order: what `crab sim` and its `--sweep` share.

use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result};

use crate::sim::game::{Match, MatchConfig, MatchStats};
use crate::world::TeamColor;

/// One headless match's figures.
#[derive(Debug, Clone, serde::Serialize)]
pub struct MatchResult {
    /// Its seed.
    pub seed: u64,
    /// Our colour in it.
    pub ours: TeamColor,
    /// Its figures.
    pub stats: MatchStats,
}

/// Play `matches` matches of `base` with seeds from `seed`, `jobs` at a
/// time; the results in seed order, so the same whatever `jobs` is.
pub fn play_all(
    base: &MatchConfig,
    seed: u64,
    matches: u32,
    jobs: usize,
    progress: bool,
    record: Option<&super::record::SimRecordFlags>,
) -> Result<Vec<MatchResult>> {
    let bar = if progress {
        indicatif::ProgressBar::new(u64::from(matches))
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} matches, {elapsed} ({eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let results = in_parallel(matches as usize, jobs, |i| {
        let mut config = base.clone();
        config.seed = seed + i as u64;
        let spec = record.and_then(|r| super::record::sim_spec(r, config.seed));
        let result = play(config, spec.as_ref()).map_err(|e| format!("{e:#}"));
        bar.inc(1);
        result
    });
    bar.finish_and_clear();
    results.map_err(|e| anyhow::anyhow!("a match failed: {e}"))
}

/// `f` of 0 to `n - 1`, `jobs` at a time on threads that share nothing
/// but the list of results; the results in order, whatever `jobs` is,
/// or the first error (in that order).
pub fn in_parallel<T: Send>(
    n: usize,
    jobs: usize,
    f: impl Fn(usize) -> Result<T, String> + Sync,
) -> Result<Vec<T>, String> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<T, String>>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, n.max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= n {
                        break;
                    }
                    let result = f(i);
                    if let Ok(mut r) = results.lock() {
                        r[i] = Some(result);
                    }
                }
            });
        }
    });
    results
        .into_inner()
        .map_err(|_| "a thread panicked".to_string())?
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err("not played".into())))
        .collect()
}

/// Play one match to the end, recorded to `record` if given.
pub fn play(
    config: MatchConfig,
    record: Option<&crate::record::plugin::RecordSpec>,
) -> Result<MatchResult> {
    let (seed, ours) = (config.seed, config.our_color);
    let recording = match record {
        Some(spec) => {
            let info = super::record::sim_info(&config);
            let plan = crate::plan::reload::ActivePlan::new(config.ours.clone(), None);
            Some(crate::record::plugin::RecordPlugin::start(
                spec,
                &info,
                Some(&plan),
                0,
            )?)
        }
        None => None,
    };
    let mut m = Match::new(config)?;
    if let Some(frames) = recording.as_ref().and_then(|_| m.camera.share_frames()) {
        m.teams[0]
            .app
            .insert_resource(crate::vision::plugin::FrameFeed(frames));
    }
    if let Some(r) = recording {
        m.record(r);
    }
    while !m.over() {
        m.tick();
    }
    m.finish_recording()?;
    Ok(MatchResult {
        seed,
        ours,
        stats: m.stats,
    })
}

pub fn write_json(path: Option<&PathBuf>, value: &impl serde::Serialize) -> Result<()> {
    if let Some(path) = path {
        std::fs::write(path, serde_json::to_string_pretty(value)?)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
