//! `crab replay --info FILE`: what a recording holds (its length, channels and message counts, the plan and its hash, the score).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::Args;

/// Arguments of `crab replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The recording (`--record`'s MCAP file).
    #[arg(value_name = "FILE.mcap")]
    pub file: PathBuf,
    /// Summarise the recording: length, channels and message counts, the
    /// plan and its hash, the score.
    #[arg(long)]
    pub info: bool,
    /// Print the summary as one JSON object.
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
    if !bytes.starts_with(mcap::MAGIC) {
        bail!("not an MCAP file (it does not start with MCAP's magic bytes)");
    }
    let stream =
        mcap::MessageStream::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into())?;
    let mut channels = BTreeMap::new();
    let (mut first, mut last) = (u64::MAX, 0u64);
    // Finished files end with the magic bytes again, after the summary.
    let mut complete = bytes.len() > 2 * mcap::MAGIC.len() && bytes.ends_with(mcap::MAGIC);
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
    let mut meta: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for record in mcap::read::LinearReader::new_with_options(
        bytes,
        mcap::read::Options::IgnoreEndMagic.into(),
    )?
    .map_while(Result::ok)
    {
        if let mcap::records::Record::Metadata(m) = record {
            meta.insert(m.name, m.metadata);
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
        bail!(
            "replaying a recording through the planner is not built yet; \
             `crab replay --info {}` summarises it",
            args.file.display()
        );
    }
    // Only a regular file: a FIFO or a device would be read for ever.
    crate::assets::regular_file(&args.file)?;
    let bytes =
        std::fs::read(&args.file).map_err(|e| anyhow::anyhow!("{}: {e}", args.file.display()))?;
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
    }
    for (topic, n) in &i.channels {
        println!("{topic:<14} {n:>8} messages");
    }
    Ok(ExitCode::SUCCESS)
}
