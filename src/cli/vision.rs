//! `crab vision`: run the pipeline on a source and print what each frame shows.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use serde_json::json;

use super::PitchRef;
use crate::vision::pipeline::{FrameDetections, Pipeline};
use crate::vision::{annotate, source};
use crate::world::{Pitch, PlateColor, TeamColor};

/// Arguments of `crab vision`.
#[derive(Debug, Args)]
pub struct VisionArgs {
    /// The pitch: 0, 1 or a pitch file.
    #[arg(long, value_name = "0|1|PATH", value_parser = super::ranges::Clipped(PitchRef::parse), default_value = "0")]
    pub pitch: PitchRef,
    /// A camera (0 or /dev/video0), a video file, an image, or a glob of images.
    #[arg(long, value_name = "SRC")]
    pub source: String,
    /// Stop after this many frames (files are looped to reach it; 1 to 10000000).
    #[arg(long, value_name = "K", allow_negative_numbers = true,
          value_parser = super::ranges::whole::<usize>(super::ranges::FRAMES.0, super::ranges::FRAMES.1))]
    pub frames: Option<usize>,
    /// One JSON object a frame.
    #[arg(long)]
    pub json: bool,
    /// Write the last frame with overlays to this image file.
    #[arg(long, value_name = "OUT.png")]
    pub annotate: Option<PathBuf>,
}

/// One frame's JSON object, as scripts read it.
pub fn frame_json(i: usize, seen: &FrameDetections) -> serde_json::Value {
    let pair = |v: glam::DVec2| json!([v.x, v.y]);
    json!({
        "frame": i,
        "ball": seen.ball.map(|b| json!({"px": pair(b.px), "mm": pair(b.mm)})),
        "robots": seen.robots.iter().map(|r| json!({
            "team": match r.team { TeamColor::Blue => "blue", TeamColor::Yellow => "yellow" },
            "plate": match r.plate { PlateColor::Green => "green", PlateColor::Pink => "pink" },
            "px": pair(r.px),
            "mm": pair(r.mm),
            "heading_deg": r.heading.to_degrees(),
        })).collect::<Vec<_>>(),
    })
}

/// Run `crab vision`.
pub fn run(args: &VisionArgs) -> Result<ExitCode> {
    let pitch = match &args.pitch {
        PitchRef::Builtin(n) => Pitch::built_in(*n)?,
        PitchRef::File(p) => Pitch::load(p)?,
    };
    let mut src =
        source::open(&args.source, &pitch.spec.capture, args.frames.is_some()).map_err(|e| {
            let hint = if source::is_camera(&args.source) {
                "; list the cameras with `ls /dev/video*`"
            } else {
                ""
            };
            anyhow::anyhow!("--source: {e}{hint}")
        })?;
    let mut pipeline = Pipeline::new(&pitch)?;
    let mut last = None;
    let mut i = 0;
    while args.frames.is_none_or(|k| i < k) {
        let Some(frame) = src.next_frame()? else {
            break;
        };
        let seen = pipeline
            .process(&frame)
            .with_context(|| format!("frame {i} of {}", src.describe()))?;
        if args.json {
            println!("{}", frame_json(i, &seen));
        } else {
            let ball = seen.ball.map_or("no ball".to_string(), |b| {
                format!("ball at ({:.0}, {:.0}) mm", b.mm.x, b.mm.y)
            });
            let robots: Vec<String> = seen
                .robots
                .iter()
                .map(|r| {
                    format!(
                        "{:?}/{:?} at ({:.0}, {:.0}) mm facing {:.0} deg",
                        r.team,
                        r.plate,
                        r.mm.x,
                        r.mm.y,
                        r.heading.to_degrees()
                    )
                    .to_lowercase()
                })
                .collect();
            println!(
                "frame {i}: {ball}; {} robot(s){}{}",
                robots.len(),
                if robots.is_empty() { "" } else { ": " },
                robots.join(", ")
            );
        }
        last = Some((frame, seen));
        i += 1;
    }
    if let (Some(out), Some((mut frame, seen))) = (&args.annotate, last) {
        annotate::annotate(&mut frame, &seen)?;
        let ok = opencv::imgcodecs::imwrite(out, &frame, &opencv::core::Vector::new())?;
        anyhow::ensure!(ok, "could not write {}", out.display());
    }
    if i == 0 {
        anyhow::bail!("{} gave no frames", src.describe());
    }
    Ok(ExitCode::SUCCESS)
}
