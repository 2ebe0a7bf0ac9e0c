//! `crab replay FILE`: a recording fed again through the world model and a plan, each decision that differs printed; `--info` summarises a recording instead.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::Args;

use super::PlanRef;

/// The replay speeds `--speed` takes, times real time.
pub const SPEED: (f64, f64) = (0.01, 1000.0);

/// Arguments of `crab replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The recording (`--record`'s MCAP file).
    #[arg(value_name = "FILE.mcap")]
    pub file: PathBuf,
    /// Summarise the recording: length, channels and message counts, the
    /// plan and its hash, the score.
    #[arg(long, conflicts_with_all = ["plan", "speed", "fast", "console"])]
    pub info: bool,
    /// The plan to replay through: a path, or a name (`game` means
    /// `plans/game.ron`) [default: the plan the recording holds].
    #[arg(short = 'p', long, value_name = "PLAN", value_parser = super::ranges::Clipped(PlanRef::parse))]
    pub plan: Option<PlanRef>,
    /// Times real time (0.01 to 1000) [default: 1 with --console, else as
    /// fast as it goes].
    #[arg(long, value_name = "X", conflicts_with = "fast",
          value_parser = super::ranges::number(SPEED.0, SPEED.1))]
    pub speed: Option<f64>,
    /// As fast as it goes.
    #[arg(long)]
    pub fast: bool,
    /// Serve the operator console on this address during the replay: the
    /// pitch, decisions and explanations.
    #[arg(long, value_name = "ADDR")]
    pub console: Option<std::net::SocketAddr>,
    /// The token every console request must carry; needed to bind any
    /// address but loopback.
    #[arg(long, value_name = "TOKEN", requires = "console")]
    pub console_token: Option<String>,
    /// Print the result (or with --info the summary) as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// What a recording holds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Info {
    /// From the first message to the last, s.
    pub duration_s: f64,
    /// Messages by topic.
    pub channels: BTreeMap<String, u64>,
    /// The plan's path and hash.
    pub plan: Option<(String, String)>,
    /// `live` or `sim`, and the seed.
    pub source: String,
    /// The result record, if the match ended.
    pub result: BTreeMap<String, String>,
    /// Whether the file read to its end (false: cut short, read up to its
    /// last complete record).
    pub complete: bool,
}

/// The summary of the MCAP bytes `bytes`, read message by message (so a
/// file cut short is read up to its last complete chunk).
pub fn info(bytes: &[u8]) -> Result<Info> {
    use crate::record::read::{ends_whole, metadata};
    let mut meta = metadata(bytes)?;
    let stream =
        mcap::MessageStream::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into())?;
    let mut channels = BTreeMap::new();
    let (mut first, mut last) = (u64::MAX, 0u64);
    let mut complete = ends_whole(bytes);
    for m in stream {
        match m {
            Ok(m) => {
                *channels.entry(m.channel.topic.clone()).or_insert(0) += 1;
                first = first.min(m.log_time);
                last = last.max(m.log_time);
            }
            Err(_) => {
                complete = false;
                break;
            }
        }
    }
    let crab = meta.remove("crab").unwrap_or_default();
    let plan = meta
        .get("plan")
        .and_then(|p| Some((p.get("path")?.clone(), p.get("hash")?.clone())));
    let source = match (crab.get("source"), crab.get("seed")) {
        (Some(s), Some(seed)) => format!("{s}, seed {seed}"),
        (Some(s), None) => s.clone(),
        _ => "unknown".into(),
    };
    Ok(Info {
        duration_s: if last >= first {
            (last - first) as f64 / 1e9
        } else {
            0.0
        },
        channels,
        plan,
        source,
        result: meta.remove("result").unwrap_or_default(),
        complete,
    })
}

/// `crab replay`.
pub fn run(args: &ReplayArgs) -> Result<ExitCode> {
    if !args.info {
        return replay(args);
    }
    let bytes = read_file(&args.file)?;
    let i = info(&bytes).map_err(|e| anyhow::anyhow!("{}: {e}", args.file.display()))?;
    if !i.complete {
        tracing::warn!(
            "{}: cut short; read up to its last complete chunk",
            args.file.display()
        );
    }
    if args.json {
        println!("{}", serde_json::to_string(&i)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{}: {:.1} s, {}",
        args.file.display(),
        i.duration_s,
        i.source
    );
    match &i.plan {
        Some((path, hash)) => println!("plan     {path} (hash {hash})"),
        None => println!("plan     (none recorded)"),
    }
    if i.result.is_empty() {
        println!("result   (none: the run did not end cleanly)");
    } else {
        let get = |k: &str| i.result.get(k).map_or("?", String::as_str);
        println!(
            "result   {} - {}, {} own goals",
            get("goals_for"),
            get("goals_against"),
            get("own_goals")
        );
        // Each goal with its time, to seek to in a viewer.
        for line in i.result.get("goals").into_iter().flat_map(|g| g.lines()) {
            println!("goal     {line}");
        }
    }
    for (topic, n) in &i.channels {
        println!("{topic:<14} {n:>8} messages");
    }
    Ok(ExitCode::SUCCESS)
}

/// What a replay found.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Outcome {
    /// Decisions that differ from the recorded ones.
    pub differences: usize,
    /// Decisions the replay made.
    pub decisions: usize,
    /// Decisions the match made.
    pub recorded: usize,
    /// The recording's length, s.
    pub duration_s: f64,
    /// The plan replayed through.
    pub plan: String,
    /// Whether the file read to its end.
    pub complete: bool,
    /// The differences, in order.
    pub list: Vec<crate::record::replay::Difference>,
}

fn read_file(path: &std::path::Path) -> Result<Vec<u8>> {
    // Only a regular file: a FIFO or a device would be read for ever.
    crate::assets::regular_file(path)?;
    std::fs::read(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// The plan to replay through: `--plan`, or the one the recording holds.
fn plan_of(
    args: &ReplayArgs,
    reading: &crate::record::read::Reading,
) -> Result<(crate::plan::reload::ActivePlan, String)> {
    if let Some(p) = &args.plan {
        let path = p.find()?;
        let plan = super::load_plan(&path)?;
        return Ok((
            crate::plan::reload::ActivePlan::new(plan, None),
            path.display().to_string(),
        ));
    }
    let Some(files) = reading.plan_texts() else {
        bail!(
            "{}: the recording holds no plan (it was a match without one); give --plan",
            args.file.display()
        );
    };
    let record = &reading.meta["plan"];
    let (plan, _) = crate::plan::compile_texts(&files)
        .map_err(|e| anyhow::anyhow!("the recorded plan: {e}"))?;
    let name = record.get("path").cloned().unwrap_or_default();
    let hash = record.get("hash").cloned().unwrap_or_default();
    Ok((
        crate::plan::reload::ActivePlan::new(plan, None),
        format!("{name} as recorded (hash {hash})"),
    ))
}

/// Replay the recording through the plan, printing each decision that
/// differs as it comes.
fn replay(args: &ReplayArgs) -> Result<ExitCode> {
    use crate::record::replay::{Replay, compare};
    let bytes = read_file(&args.file)?;
    let reading = crate::record::read::read(&bytes)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.file.display()))?;
    drop(bytes);
    if !reading.complete {
        tracing::warn!(
            "{}: cut short; replaying up to its last complete chunk",
            args.file.display()
        );
    }
    let (plan, plan_name) = plan_of(args, &reading)?;
    let (duration_s, complete) = (reading.duration_s(), reading.complete);
    let recorded = reading.decisions().count();
    let first_ns = reading.ticks.first().map_or(0, |t| t.ns);
    let mut replay =
        Replay::new(reading, plan).map_err(|e| anyhow::anyhow!("{}: {e}", args.file.display()))?;
    if args.console.is_some() {
        let console = super::console_at(args.console, args.console_token.clone(), None)?;
        if let Some(c) = console {
            replay
                .app_mut()
                .add_plugins(crate::console::plugin::ConsolePlugin::new(c));
        }
    }
    let speed = match (args.fast, args.speed) {
        (true, _) => None,
        (false, Some(x)) => Some(x),
        (false, None) => args.console.map(|_| 1.0),
    };
    // A reader that goes away (`| head`) ends the printing, not the replay.
    let mut out = std::io::stdout().lock();
    let mut printing = !args.json;
    let mut say = |printing: &mut bool, line: std::fmt::Arguments| {
        if *printing && writeln!(out, "{line}").is_err() {
            *printing = false;
        }
    };
    say(
        &mut printing,
        format_args!(
            "replaying {} ({duration_s:.1} s) through {plan_name}",
            args.file.display()
        ),
    );
    let started = std::time::Instant::now();
    let (mut list, mut decisions) = (Vec::new(), 0);
    // Ctrl-C or SIGTERM ends the replay at the next tick, with its summary.
    let stop = crate::shutdown::StopSwitch::default();
    if let Err(e) = stop.on_signals() {
        tracing::warn!("Ctrl-C will not end the replay cleanly: {e}");
    }
    while let Some(step) = replay.step() {
        let step = step.map_err(|e| anyhow::anyhow!("{}: {e}", args.file.display()))?;
        if let Some(x) = speed {
            let due = std::time::Duration::from_secs_f64(
                (crate::record::read::tick_ns(step.t).saturating_sub(first_ns)) as f64 / 1e9 / x,
            );
            if let Some(wait) = due.checked_sub(started.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        decisions += step.replayed.len();
        for d in compare(step.t, &step.recorded, &step.replayed) {
            say(&mut printing, format_args!("{d}"));
            list.push(d);
        }
        if let Some(reason) = stop.requested() {
            tracing::warn!(
                "{}: the summary covers the replay so far",
                reason.describe()
            );
            break;
        }
    }
    let outcome = Outcome {
        differences: list.len(),
        decisions,
        recorded,
        duration_s,
        plan: plan_name,
        complete,
        list,
    };
    if args.json {
        let _ = writeln!(std::io::stdout(), "{}", serde_json::to_string(&outcome)?);
    } else {
        say(
            &mut printing,
            format_args!(
                "{} differences in {} decisions ({} recorded) over {:.1} s of match, replayed in {:.2} s",
                outcome.differences,
                outcome.decisions,
                outcome.recorded,
                outcome.duration_s,
                started.elapsed().as_secs_f64()
            ),
        );
    }
    Ok(ExitCode::SUCCESS)
}
