//! The recording flags of a live or simulated match and of `crab sim`, checked before anything runs.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use clap::Args;

use crate::record::plugin::{RecordPlugin, RecordSpec, match_file};

/// The most camera frames a second a recording takes.
pub const FRAMES_FPS: (f64, f64) = (0.0, 30.0);

/// `--record` and `--record-frames` of a match.
#[derive(Debug, Clone, Default, Args)]
pub struct RecordFlags {
    /// Record the match to this MCAP file: detections, world, game state,
    /// decisions, radio, log and camera (docs/recording.md).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Camera frames a second in the recording, as JPEG (0 to 30; 0 for none) [default: 5].
    #[arg(long, value_name = "FPS", requires = "record", allow_negative_numbers = true,
          value_parser = super::ranges::number(FRAMES_FPS.0, FRAMES_FPS.1))]
    pub record_frames: Option<f64>,
}

/// `crab sim`'s `--record DIR` and `--record-frames`.
#[derive(Debug, Clone, Default, Args)]
pub struct SimRecordFlags {
    /// Record every match to DIR/seed-N.mcap (the directory is made if it
    /// is not there).
    #[arg(long, value_name = "DIR")]
    pub record: Option<PathBuf>,
    /// Camera frames a second in each recording (0 to 30; 0 for none) [default: 5].
    #[arg(long, value_name = "FPS", requires = "record", allow_negative_numbers = true,
          value_parser = super::ranges::number(FRAMES_FPS.0, FRAMES_FPS.1))]
    pub record_frames: Option<f64>,
}

/// Frames a second by default.
pub const DEFAULT_FPS: f64 = 5.0;

impl RecordFlags {
    /// What to record, if asked.
    pub fn spec(&self) -> Option<RecordSpec> {
        self.record.as_ref().map(|path| RecordSpec {
            path: path.clone(),
            frames_fps: self.record_frames.unwrap_or(DEFAULT_FPS),
        })
    }
}

/// Start the recording of `spec`, as an error before the match when the
/// file cannot be written.
pub fn start(
    spec: &RecordSpec,
    info: &crate::record::plugin::MatchInfo,
    plan: Option<&crate::plan::reload::ActivePlan>,
    epoch_ns: u64,
) -> Result<RecordPlugin> {
    if spec.path.is_dir() {
        bail!(
            "--record {}: is a directory; give a file such as match.mcap",
            spec.path.display()
        );
    }
    let plugin = RecordPlugin::start(spec, info, plan, epoch_ns)
        .map_err(|e| anyhow::anyhow!("--record: {e}; give a file in a directory you can write"))?;
    println!("recording to {}", spec.path.display());
    Ok(plugin)
}

/// Make the directory of `crab sim --record DIR` and check it can be
/// written, before any match.
pub fn sim_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!(
            "--record {}: is not a directory; crab sim writes one file a match into a directory",
            dir.display()
        );
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("--record {}: cannot make it: {e}", dir.display()))?;
    let probe = dir.join(".crab-write-check");
    std::fs::write(&probe, b"")
        .map_err(|e| anyhow::anyhow!("--record {}: cannot write there: {e}", dir.display()))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// The file of the match of `seed` in `crab sim --record DIR`.
pub fn sim_spec(flags: &SimRecordFlags, seed: u64) -> Option<RecordSpec> {
    flags.record.as_ref().map(|dir| RecordSpec {
        path: match_file(dir, seed),
        frames_fps: flags.record_frames.unwrap_or(DEFAULT_FPS),
    })
}

/// Now, as nanoseconds since the Unix epoch: a live recording's clock
/// starts here.
pub fn now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

/// What the recording of a simulated match of `config` says about it.
pub fn sim_info(config: &crate::sim::game::MatchConfig) -> crate::record::plugin::MatchInfo {
    crate::record::plugin::MatchInfo {
        ours: Some(config.our_color),
        our_goal: format!("{:?}", config.our_goal).to_lowercase(),
        source: "sim".into(),
        seed: Some(config.seed),
        pitch_ron: ron::to_string(&config.pitch.spec).unwrap_or_default(),
        world_ron: ron::to_string(&config.world).unwrap_or_default(),
        extensions: config.sim.extensions,
    }
}
