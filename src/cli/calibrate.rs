//! `crab calibrate camera` and `crab calibrate colours`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};

use super::PitchRef;
use crate::vision::{calibrate, picker, source, window};

/// The calibration subcommands.
#[derive(Debug, Subcommand)]
pub enum CalibrateCommand {
    /// Camera intrinsics from chessboard images.
    Camera(CameraArgs),
    /// HSV ranges from samples of each colour on a frame.
    Colours(ColourArgs),
}

/// Arguments of `crab calibrate camera`.
#[derive(Debug, Args)]
pub struct CameraArgs {
    /// The chessboard images (a glob).
    #[arg(long, value_name = "GLOB")]
    pub images: String,
    /// Inner corners, columns x rows.
    #[arg(long, value_name = "CxR", default_value = "8x5", value_parser = super::ranges::Clipped(parse_board))]
    pub board: (i32, i32),
    /// The side of one square, mm (1 to 1000).
    #[arg(long, value_name = "S", default_value_t = 25.0, allow_negative_numbers = true,
          value_parser = super::ranges::number(super::ranges::SQUARE_MM.0, super::ranges::SQUARE_MM.1))]
    pub square_mm: f64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The pitch file to update with `--write`: 0, 1 or a path.
    #[arg(long, value_name = "N", value_parser = super::ranges::Clipped(PitchRef::parse))]
    pub pitch: Option<PitchRef>,
    /// Write the figures into the pitch file, keeping the rest of it.
    #[arg(long, requires = "pitch")]
    pub write: bool,
}

/// Arguments of `crab calibrate colours`.
#[derive(Debug, Args)]
pub struct ColourArgs {
    /// The pitch: 0, 1 or a path.
    #[arg(long, value_name = "N", value_parser = super::ranges::Clipped(PitchRef::parse))]
    pub pitch: PitchRef,
    /// A still frame of the pitch with the markers on it.
    #[arg(long, value_name = "IMG")]
    pub frame: PathBuf,
    /// A sample: COLOUR:X,Y (red, yellow, blue, green or pink), repeatable.
    /// Without any, an OpenCV window opens to click them in.
    #[arg(long, value_name = "COLOUR:X,Y", value_parser = super::ranges::Clipped(parse_sample))]
    pub sample: Vec<(String, (i32, i32))>,
    /// Write the ranges into the pitch file.
    #[arg(long)]
    pub write: bool,
}

/// A chessboard's inner corners each way: OpenCV needs 2, and a board of
/// more than 50 a side has squares too small to find in 640x480.
pub const BOARD_SIDE: std::ops::RangeInclusive<i32> = 2..=50;

fn parse_board(text: &str) -> Result<(i32, i32), String> {
    let (c, r) = text
        .split_once(['x', 'X'])
        .ok_or("give the inner corners as CxR, e.g. 8x5")?;
    let (lo, hi) = (BOARD_SIDE.start(), BOARD_SIDE.end());
    match (c.trim().parse::<i32>(), r.trim().parse::<i32>()) {
        (Ok(c), Ok(r)) if BOARD_SIDE.contains(&c) && BOARD_SIDE.contains(&r) => Ok((c, r)),
        _ => Err(format!(
            "`{}` is no board size: give CxR with {lo} to {hi} inner corners each way, e.g. 8x5",
            crate::suggest::clip(text)
        )),
    }
}

fn parse_sample(text: &str) -> Result<(String, (i32, i32)), String> {
    let (colour, at) = text
        .split_once(':')
        .ok_or("give COLOUR:X,Y, e.g. red:320,240")?;
    let colour = colour.to_ascii_lowercase();
    if !["red", "yellow", "blue", "green", "pink"].contains(&colour.as_str()) {
        return Err(format!(
            "`{colour}` is no marker colour: red, yellow, blue, green or pink"
        ));
    }
    let (x, y) = at.split_once(',').ok_or("give the point as X,Y")?;
    match (x.trim().parse(), y.trim().parse()) {
        (Ok(x), Ok(y)) => Ok((colour, (x, y))),
        _ => Err(format!("`{at}` is no pixel position")),
    }
}

fn pitch_path(p: &PitchRef) -> PathBuf {
    match p {
        PitchRef::Builtin(n) => calibrate::pitch_file(*n),
        PitchRef::File(f) => f.clone(),
    }
}

/// Check and write a rewritten pitch file.
fn write_pitch(path: &std::path::Path, text: Option<String>) -> Result<()> {
    let text =
        text.with_context(|| format!("{}: the fields to update were not found", path.display()))?;
    calibrate::write_pitch(path, &text)?;
    println!("wrote {}", path.display());
    Ok(())
}

/// Run a calibration.
pub fn run(cmd: &CalibrateCommand) -> Result<ExitCode> {
    match cmd {
        CalibrateCommand::Camera(args) => {
            let images = source::expand(&args.images)?;
            if images.is_empty() {
                bail!("{}: no files match", args.images);
            }
            let inner = opencv::core::Size::new(args.board.0, args.board.1);
            let i = calibrate::camera(&images, inner, args.square_mm)?;
            if args.json {
                println!("{}", serde_json::to_string(&i)?);
            } else {
                println!("{} of {} images show the board", i.used.len(), images.len());
                println!(
                    "fx {:.2}, fy {:.2}, cx {:.2}, cy {:.2}",
                    i.fx, i.fy, i.cx, i.cy
                );
                let d = i.distortion;
                println!(
                    "distortion k1 {:.5}, k2 {:.5}, p1 {:.5}, p2 {:.5}, k3 {:.5}",
                    d[0], d[1], d[2], d[3], d[4]
                );
                println!("RMS reprojection error {:.3} px", i.rms);
                for m in &i.missed {
                    println!("no board found in {}", m.display());
                }
            }
            if args.write
                && let Some(p) = &args.pitch
            {
                let path = pitch_path(p);
                let text = crate::assets::read(&path)?;
                write_pitch(&path, calibrate::rewrite_camera(&text, &i))?;
            }
            Ok(ExitCode::SUCCESS)
        }
        CalibrateCommand::Colours(args) => {
            let frame = opencv::imgcodecs::imread(&args.frame, opencv::imgcodecs::IMREAD_COLOR)?;
            if opencv::prelude::MatTraitConst::empty(&frame) {
                bail!("{}: not an image OpenCV can read", args.frame.display());
            }
            let path = pitch_path(&args.pitch);
            let text = crate::assets::read(&path)?;
            let samples = if args.sample.is_empty() {
                if !window::display_present() {
                    bail!(
                        "no --sample given, and no display for the interactive window \
                         (DISPLAY is not set or its X server is not there): \
                         give samples as --sample red:X,Y, or run where a display is"
                    );
                }
                let pitch = crate::world::Pitch::parse(&text, &path.display().to_string())?;
                let picker = window::pick(&frame, &pitch.spec.hsv, |said| println!("{said}"))?;
                if picker.state() == picker::State::Cancelled {
                    println!("cancelled: nothing changed");
                    return Ok(ExitCode::FAILURE);
                }
                let samples = picker.samples();
                if samples.is_empty() {
                    println!("no colour sampled: nothing changed");
                    return Ok(ExitCode::SUCCESS);
                }
                samples
            } else {
                args.sample.clone()
            };
            let mut ranges = Vec::new();
            for colour in picker::COLOURS {
                let points: Vec<(i32, i32)> = samples
                    .iter()
                    .filter(|(c, _)| c == colour)
                    .map(|(_, p)| *p)
                    .collect();
                if points.is_empty() {
                    continue;
                }
                let range = calibrate::colour_range(&frame, &points)?;
                println!("{colour}: {range:?}");
                ranges.push((colour, range));
            }
            if args.write {
                calibrate::save_colours(&path, &ranges)?;
                println!("wrote {}", path.display());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
