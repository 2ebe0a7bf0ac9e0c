//! The recording flags of a live or simulated match and of `crab sim`, checked before anything runs.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use clap::Args;

use crate::record::live::{Live, LiveConfig, LiveError};
use crate::record::plugin::{MatchInfo, RecordPlugin, RecordSpec, match_file};

/// The most camera frames a second a recording takes.
pub const FRAMES_FPS: (f64, f64) = (0.0, 30.0);

/// `--record` and `--record-frames` of a match.
#[derive(Debug, Clone, Default, Args)]
pub struct RecordFlags {
    /// Record the match to this MCAP file: detections, world, game state,
    /// decisions, radio, log and camera (docs/recording.md).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Camera frames a second in the recording and the live view, as JPEG (0 to 30; 0 for none) [default: 5].
    #[arg(long, value_name = "FPS", allow_negative_numbers = true,
          value_parser = super::ranges::number(FRAMES_FPS.0, FRAMES_FPS.1))]
    pub record_frames: Option<f64>,
}

/// `--foxglove` and `--foxglove-token` of a match.
#[derive(Debug, Clone, Default, Args)]
pub struct FoxgloveFlags {
    /// Serve the match live to the Foxglove app (its WebSocket protocol) on this address [default: 127.0.0.1:8765].
    #[arg(long, value_name = "ADDR", num_args = 0..=1,
          default_missing_value = crate::record::live::DEFAULT_ADDR)]
    pub foxglove: Option<std::net::SocketAddr>,
    /// The token a Foxglove connection must carry (`ws://HOST:PORT/?token=TOKEN`); needed to bind any address but loopback.
    #[arg(long, value_name = "TOKEN", requires = "foxglove")]
    pub foxglove_token: Option<String>,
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

/// The recorder of `spec` (and `live`), as an error naming `--record`
/// when the file cannot be written.
fn file_plugin(
    spec: &RecordSpec,
    live: Option<Live>,
    info: &MatchInfo,
    plan: Option<&crate::plan::reload::ActivePlan>,
    epoch_ns: u64,
) -> Result<RecordPlugin> {
    RecordPlugin::begin(
        Some(&spec.path),
        live,
        spec.frames_fps,
        info,
        plan,
        epoch_ns,
    )
    .map_err(|e| anyhow::anyhow!("--record: {e}; give a file in a directory you can write"))
}

/// The live Foxglove view the flags ask for, started and announced.
fn live(flags: &FoxgloveFlags) -> Result<Option<Live>> {
    let Some(addr) = flags.foxglove else {
        return Ok(None);
    };
    let config = LiveConfig::new(addr, flags.foxglove_token.clone()).map_err(|e| match e {
        LiveError::NeedsToken(_) => {
            anyhow::anyhow!("--foxglove {e}: give --foxglove-token TOKEN, or bind 127.0.0.1")
        }
        LiveError::BadToken => anyhow::anyhow!("--foxglove-token: {e}"),
        other => anyhow::anyhow!("--foxglove {addr}: {other}"),
    })?;
    let live = Live::start(&config).map_err(|e| anyhow::anyhow!("--foxglove {addr}: {e}"))?;
    println!(
        "Foxglove live view: {} (Foxglove app: Open connection, Foxglove WebSocket)",
        live.url(config.token.as_deref())
    );
    Ok(Some(live))
}

/// What a match's `--record` and `--foxglove` ask for, started before
/// the match: a file, the live view, both, or nothing. A file that cannot
/// be written, or an address that cannot be served, is an error (exit 2).
pub fn start_outputs(
    record: &RecordFlags,
    foxglove: &FoxgloveFlags,
    info: &MatchInfo,
    plan: Option<&crate::plan::reload::ActivePlan>,
    epoch_ns: u64,
) -> Result<Option<RecordPlugin>> {
    if record.record_frames.is_some() && record.record.is_none() && foxglove.foxglove.is_none() {
        bail!(
            "--record-frames: frames go to a recording or the live view; give --record FILE or --foxglove too"
        );
    }
    // The file first: a path that cannot be written fails before a port
    // is taken.
    let spec = record.spec();
    if let Some(spec) = &spec
        && spec.path.is_dir()
    {
        bail!(
            "--record {}: is a directory; give a file such as match.mcap",
            spec.path.display()
        );
    }
    let live = live(foxglove)?;
    Ok(match (spec, live) {
        (None, None) => None,
        (Some(spec), live) => {
            let plugin = file_plugin(&spec, live, info, plan, epoch_ns)?;
            println!("recording to {}", spec.path.display());
            Some(plugin)
        }
        (None, Some(live)) => Some(
            RecordPlugin::begin(
                None,
                Some(live),
                record.record_frames.unwrap_or(DEFAULT_FPS),
                info,
                plan,
                epoch_ns,
            )
            .map_err(|e| anyhow::anyhow!("--foxglove: {e}"))?,
        ),
    })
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
        our_goal: config.our_goal.name().to_string(),
        source: "sim".into(),
        seed: Some(config.seed),
        pitch_ron: ron::to_string(&config.pitch.spec).unwrap_or_default(),
        world_ron: ron::to_string(&config.world).unwrap_or_default(),
        extensions: config.sim.extensions,
    }
}
