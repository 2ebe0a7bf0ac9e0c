//! The command line: the spec's appendix C flags, their checks, and subcommands.
//!
//! `crab [FLAGS]` is the match program; `crab packet ...` is the radio
//! debugging tool. Parsing is clap's (bad values exit with status 2 and
//! clap's message); [`MatchConfig::resolve`] then checks what clap cannot
//! (files that must exist) before anything runs, also exiting with status 2.

mod calibrate;
mod drills;
mod explain;
mod live;
mod matches;
mod packet;
mod plans;
mod radio;
mod ranges;
mod record;
mod replay;
mod robot;
mod setup;
mod sim;
mod sweep;
mod vision;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand, ValueEnum};

pub use packet::PacketCommand;

/// Tractor Crab: robot football from an overhead camera.
#[derive(Debug, Parser)]
#[command(name = "crab", version, about, long_about = None)]
pub struct Cli {
    /// Show log lines in purple.
    #[arg(short = 'z', long, global = true)]
    pub visible: bool,

    /// Path of the defender robot's USB RF device (target 1).
    #[arg(short = '1', long, value_name = "PATH")]
    pub defender: Option<PathBuf>,

    /// Path of the attacker robot's USB RF device (target 2).
    #[arg(short = '2', long, value_name = "PATH")]
    pub attacker: Option<PathBuf>,

    /// Comma-separated log levels to show [default: info,warning,error].
    #[arg(
        short = 'l',
        long,
        value_name = "LEVELS",
        value_delimiter = ',',
        global = true
    )]
    pub logging: Vec<LogLevel>,

    /// Our team's colour.
    #[arg(short = 'c', long, value_enum)]
    pub color: Option<TeamColor>,

    /// The plan: a path to a RON file, or a bare name (`game` means `plans/game.ron`).
    #[arg(short = 'p', long, value_name = "PLAN", value_parser = ranges::Clipped(PlanRef::parse))]
    pub plan: Option<PlanRef>,

    /// The side our goal is on.
    #[arg(short = 'g', long, value_enum)]
    pub goal: Option<Side>,

    /// The pitch: 0 = room 3.D03, 1 = room 3.D04, or a path to a pitch file.
    #[arg(long, value_name = "0|1|PATH", value_parser = ranges::Clipped(PitchRef::parse))]
    pub pitch: Option<PitchRef>,

    /// The camera for vision: 0 or /dev/video0, a video file, an image or a glob of images (looped), or none [default: 0].
    #[arg(long, value_name = "SRC|none")]
    pub camera: Option<String>,

    /// World-model parameters (smoothing, timing) [default: the built-in assets/world.ron].
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,

    /// Our robots' profile: whether they run the extension instructions [default: the spec's firmware].
    #[arg(long, value_name = "FILE")]
    pub robot_profile: Option<PathBuf>,

    /// Serve the operator console on this address [default: 127.0.0.1:7878].
    #[arg(long, value_name = "ADDR")]
    pub console: Option<std::net::SocketAddr>,

    /// Run without the operator console.
    #[arg(long, conflicts_with_all = ["console", "console_token"])]
    pub no_console: bool,

    /// The token every console request must carry; needed to bind any
    /// address but loopback.
    #[arg(long, value_name = "TOKEN")]
    pub console_token: Option<String>,

    /// The simulated match's flags.
    #[command(flatten)]
    pub sim: sim::SimFlags,

    /// Recording the match.
    #[command(flatten)]
    pub record: record::RecordFlags,

    /// Watching the match live in Foxglove.
    #[command(flatten)]
    pub foxglove: record::FoxgloveFlags,

    /// A tool instead of a match.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Encode and decode radio packets, for debugging a link with a serial terminal.
    #[command(subcommand)]
    Packet(PacketCommand),
    /// Run the robot's firmware model on a serial port, against a kinematic body.
    Robot(robot::RobotArgs),
    /// Send one packet to a robot and wait for its acknowledgement.
    Send(radio::SendArgs),
    /// Type instructions to a robot interactively.
    Shell(radio::ShellArgs),
    /// Configure a USB RF stick.
    #[command(subcommand)]
    Radio(setup::RadioCommand),
    /// Check plan files: print a summary and warnings, or the errors (exit 2).
    Check(plans::CheckArgs),
    /// Explain one decision of a plan in a scene.
    Explain(plans::ExplainArgs),
    /// Run the vision pipeline on a camera, video or images and print the detections.
    Vision(vision::VisionArgs),
    /// Calibrate the camera (chessboard) or the colour ranges (samples).
    #[command(subcommand)]
    Calibrate(calibrate::CalibrateCommand),
    /// Play simulated matches headless, in parallel, or run a drill.
    Sim(Box<sim::SimArgs>),
    /// Replay a recording through a plan and list the decisions that differ, or summarise it (`--info`).
    Replay(replay::ReplayArgs),
}

/// A log level of the spec's `-l` list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LogLevel {
    /// Debug messages.
    Debug,
    /// Informational messages.
    Info,
    /// Warnings.
    #[value(alias = "warn")]
    Warning,
    /// Errors.
    Error,
}

impl LogLevel {
    /// The tracing level.
    pub fn level(self) -> tracing::Level {
        match self {
            LogLevel::Debug => tracing::Level::DEBUG,
            LogLevel::Info => tracing::Level::INFO,
            LogLevel::Warning => tracing::Level::WARN,
            LogLevel::Error => tracing::Level::ERROR,
        }
    }
}

pub use crate::world::{Side, TeamColor};

/// A plan as given on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PlanRef {
    /// A bare name, looked up as `plans/NAME.ron`.
    Name(String),
    /// A path to a plan file.
    Path(PathBuf),
}

impl PlanRef {
    /// Tell a bare name from a path: a name has no path separator and no
    /// extension.
    pub fn parse(text: &str) -> Result<PlanRef, String> {
        if text.trim().is_empty() {
            return Err("the plan is empty: give a name such as `game` or a path".into());
        }
        let path = Path::new(text);
        if text.contains(['/', '\\']) || path.extension().is_some() {
            Ok(PlanRef::Path(path.to_path_buf()))
        } else {
            Ok(PlanRef::Name(text.to_string()))
        }
    }

    /// The files this plan may be, in the order they are tried: relative to
    /// the working directory, then to the crate's own directory.
    pub fn candidates(&self) -> Vec<PathBuf> {
        match self {
            PlanRef::Path(p) => vec![p.clone()],
            PlanRef::Name(n) => {
                let rel = Path::new("plans").join(format!("{n}.ron"));
                vec![rel.clone(), Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)]
            }
        }
    }
    /// A path that is there but no file (a directory, a FIFO, a device, a
    /// symlink loop) is an error naming what it is, not "not found".
    pub fn refuse_non_file(&self) -> Result<(), crate::assets::AssetError> {
        match self {
            PlanRef::Path(p) if std::fs::symlink_metadata(p).is_ok() => {
                crate::assets::regular_file(p)
            }
            _ => Ok(()),
        }
    }

    /// The plan file, the first candidate that exists.
    pub fn find(&self) -> Result<PathBuf> {
        let tried = self.candidates();
        self.refuse_non_file()?;
        let found = tried.iter().find(|p| p.is_file()).cloned();
        let shown: Vec<_> = tried.iter().map(|p| p.display().to_string()).collect();
        found.with_context(|| format!("plan not found: looked for {}", shown.join(" and ")))
    }
}

/// A pitch as given on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PitchRef {
    /// A built-in pitch: 0 (room 3.D03) or 1 (room 3.D04).
    Builtin(u8),
    /// A pitch file.
    File(PathBuf),
}

impl PitchRef {
    /// `0` and `1` name the built-in pitches; anything else is a path.
    pub fn parse(text: &str) -> Result<PitchRef, String> {
        match text.trim() {
            "0" => Ok(PitchRef::Builtin(0)),
            "1" => Ok(PitchRef::Builtin(1)),
            "" => Err("the pitch is empty: give 0, 1 or a path to a pitch file".into()),
            t if t.parse::<i64>().is_ok() => Err(format!(
                "there is no pitch {t}: use 0 (room 3.D03), 1 (room 3.D04) or a path"
            )),
            _ => Ok(PitchRef::File(PathBuf::from(text))),
        }
    }

    /// The room a built-in pitch is in, or the file's path.
    pub fn describe(&self) -> String {
        match self {
            PitchRef::Builtin(0) => "pitch 0 (room 3.D03)".into(),
            PitchRef::Builtin(n) => format!("pitch {n} (room 3.D04)"),
            PitchRef::File(p) => format!("pitch file {}", p.display()),
        }
    }
}

/// The match settings, checked: every file named exists.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MatchConfig {
    /// The defender's RF device.
    pub defender: Option<PathBuf>,
    /// The attacker's RF device.
    pub attacker: Option<PathBuf>,
    /// Our colour.
    pub color: Option<TeamColor>,
    /// The plan file, found.
    pub plan: Option<PathBuf>,
    /// Our goal's side.
    pub goal: Option<Side>,
    /// The pitch.
    pub pitch: Option<PitchRef>,
}

impl MatchConfig {
    /// Check the match flags; every error says what to do about it.
    pub fn resolve(cli: &Cli) -> Result<MatchConfig> {
        for (role, path) in [("defender", &cli.defender), ("attacker", &cli.attacker)] {
            if let Some(path) = path
                && !path.exists()
            {
                bail!(
                    "the {role}'s RF device {} does not exist; plug in its USB RF stick and \
                     find its path with `ls /dev/ttyACM*`",
                    path.display()
                );
            }
        }
        let plan = cli.plan.as_ref().map(PlanRef::find).transpose()?;
        if let Some(PitchRef::File(path)) = &cli.pitch {
            // There but no file: say what it is; not there: say so.
            if std::fs::symlink_metadata(path).is_ok() {
                crate::assets::regular_file(path)?;
            } else {
                bail!(
                    "pitch file {} not found; use --pitch 0 or 1 for the built-in pitches",
                    path.display()
                );
            }
        }
        Ok(MatchConfig {
            defender: cli.defender.clone(),
            attacker: cli.attacker.clone(),
            color: cli.color,
            plan,
            goal: cli.goal,
            pitch: cli.pitch.clone(),
        })
    }

    /// A summary for the operator, one setting a line.
    pub fn summary(&self) -> String {
        fn or_unset<T>(v: &Option<T>, f: impl Fn(&T) -> String) -> String {
            v.as_ref().map_or_else(|| "(not set)".to_string(), f)
        }
        let path = |p: &PathBuf| p.display().to_string();
        [
            format!("defender RF device: {}", or_unset(&self.defender, path)),
            format!("attacker RF device: {}", or_unset(&self.attacker, path)),
            format!(
                "our colour:         {}",
                or_unset(&self.color, |c| format!("{c:?}").to_lowercase())
            ),
            format!("plan:               {}", or_unset(&self.plan, path)),
            format!(
                "our goal:           {}",
                or_unset(&self.goal, |g| format!("{g:?}").to_lowercase())
            ),
            format!(
                "pitch:              {}",
                or_unset(&self.pitch, PitchRef::describe)
            ),
        ]
        .join("\n")
    }
}

/// Open the RF stick of each robot given: `-1` speaks to target 1, `-2` to
/// target 2, each on its own stick; either may be absent.
pub fn open_radios(
    config: &MatchConfig,
    link: crate::comms::LinkConfig,
) -> Result<crate::comms::Radios> {
    let mut radios = crate::comms::Radios::default();
    for (robot, device) in [
        (crate::protocol::Address::Defender, &config.defender),
        (crate::protocol::Address::Attacker, &config.attacker),
    ] {
        if let Some(device) = device {
            let radio = radio::open_radio(device, robot, link)?;
            radios.0.insert(robot, radio);
        }
    }
    Ok(radios)
}

/// The pitch given, or pitch 0.
pub fn load_pitch(pitch: Option<&PitchRef>) -> Result<crate::world::Pitch> {
    Ok(match pitch.unwrap_or(&PitchRef::Builtin(0)) {
        PitchRef::Builtin(n) => crate::world::Pitch::built_in(*n)?,
        PitchRef::File(path) => crate::world::Pitch::load(path)?,
    })
}

/// The world parameters of `--world`, or the built-in ones.
pub fn load_world(path: Option<&Path>) -> Result<crate::world::WorldParams> {
    Ok(match path {
        Some(path) => crate::world::WorldParams::parse(
            &crate::assets::read(path)?,
            &path.display().to_string(),
        )?,
        None => crate::world::WorldParams::default(),
    })
}

/// A plan file, loaded, its warnings logged.
pub fn load_plan(path: &Path) -> Result<crate::plan::Plan> {
    let (plan, warnings) = crate::plan::load(path)?;
    for w in warnings {
        tracing::warn!(
            "{}:{}:{}: {}",
            w.file,
            w.line,
            w.column,
            crate::suggest::clip_quoted(&w.message)
        );
    }
    Ok(plan)
}

/// Start the operator console the flags ask for, and say where it is. The
/// default address in use is a warning (the match goes on without it); an
/// address given that cannot be bound is an error.
pub fn start_console(cli: &Cli) -> Result<Option<crate::console::plugin::Console>> {
    if cli.no_console {
        return Ok(None);
    }
    // Colour calibration from the console saves to the pitch in use.
    let pitch_file = match cli.pitch.as_ref().unwrap_or(&PitchRef::Builtin(0)) {
        PitchRef::Builtin(n) => crate::vision::calibrate::pitch_file(*n),
        PitchRef::File(path) => path.clone(),
    };
    console_at(cli.console, cli.console_token.clone(), Some(pitch_file))
}

/// Start a console on `addr` (none: the default address, where a failure
/// is only a warning) with `token`, saving colours to `pitch_file`.
pub fn console_at(
    addr: Option<std::net::SocketAddr>,
    token: Option<String>,
    pitch_file: Option<PathBuf>,
) -> Result<Option<crate::console::plugin::Console>> {
    use crate::console::{ConsoleConfig, ConsoleError, DEFAULT_ADDR, plugin::Console};
    let asked = addr.is_some();
    let addr = match addr {
        Some(a) => a,
        None => DEFAULT_ADDR.parse()?,
    };
    let mut config = ConsoleConfig::new(addr, token).map_err(|e| match e {
        ConsoleError::NeedsToken(_) => {
            anyhow::anyhow!("--console {e}: give --console-token TOKEN, or bind 127.0.0.1")
        }
        ConsoleError::BadToken => anyhow::anyhow!("--console-token: {e}"),
        other => anyhow::Error::from(other).context(format!("--console {addr}")),
    })?;
    config.pitch_file = pitch_file;
    match Console::start(&config) {
        Ok(c) => {
            println!("operator console: {}", c.url(config.token.as_deref()));
            Ok(Some(c))
        }
        Err(e) if !asked => {
            tracing::warn!(
                "{:#}; no console in this run (give --console ADDR for another)",
                anyhow::Error::from(e)
            );
            Ok(None)
        }
        Err(e) => Err(anyhow::Error::from(e).context("--console")),
    }
}

/// Run what the command line asks for; `Err` means exit status 2.
pub fn run(cli: Cli) -> Result<ExitCode> {
    let levels: Vec<_> = if cli.logging.is_empty() {
        if matches!(cli.command, Some(Command::Sim(_) | Command::Replay(_))) {
            // Many matches at once, or a whole match replayed in seconds:
            // their game-state changes would bury the table.
            vec![tracing::Level::WARN, tracing::Level::ERROR]
        } else {
            crate::logging::DEFAULT_LEVELS.to_vec()
        }
    } else {
        cli.logging.iter().map(|l| l.level()).collect()
    };
    crate::logging::init(&levels, cli.visible);
    // OpenCV's own warnings repeat what our errors say, in its terms.
    let _ = opencv::core::set_log_level(opencv::core::LogLevel::LOG_LEVEL_ERROR);
    match &cli.command {
        Some(Command::Packet(cmd)) => packet::run(cmd),
        Some(Command::Robot(args)) => robot::run(args),
        Some(Command::Send(args)) => radio::send(args),
        Some(Command::Shell(args)) => radio::shell(args),
        Some(Command::Radio(cmd)) => setup::run(cmd),
        Some(Command::Check(args)) => plans::check(args),
        Some(Command::Explain(args)) => plans::explain(args),
        Some(Command::Vision(args)) => vision::run(args),
        Some(Command::Calibrate(cmd)) => calibrate::run(cmd),
        Some(Command::Sim(args)) => sim::run(args),
        Some(Command::Replay(args)) => replay::run(args),
        None if cli.sim.sim => {
            if cli.defender.is_some() || cli.attacker.is_some() || cli.camera.is_some() {
                bail!("--sim simulates the radios and the camera: leave out -1, -2 and --camera");
            }
            sim::live(&cli)
        }
        None => live::run(&cli),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(std::iter::once("crab").chain(args.iter().copied()))
    }

    #[test]
    fn every_flag_of_appendix_c() {
        let cli = parse(&[
            "-z",
            "-1",
            "/dev/a",
            "-2",
            "/dev/b",
            "-l",
            "debug,warning",
            "-c",
            "y",
            "-p",
            "game",
            "-g",
            "left",
            "--pitch",
            "1",
        ])
        .unwrap();
        assert!(cli.visible);
        assert_eq!(cli.defender.as_deref(), Some(Path::new("/dev/a")));
        assert_eq!(cli.attacker.as_deref(), Some(Path::new("/dev/b")));
        assert_eq!(cli.logging, vec![LogLevel::Debug, LogLevel::Warning]);
        assert_eq!(cli.color, Some(TeamColor::Yellow));
        assert_eq!(cli.plan, Some(PlanRef::Name("game".into())));
        assert_eq!(cli.goal, Some(Side::Left));
        assert_eq!(cli.pitch, Some(PitchRef::Builtin(1)));
    }

    #[test]
    fn long_names_and_aliases() {
        let cli = parse(&[
            "--visible",
            "--defender",
            "/dev/a",
            "--logging",
            "info",
            "--color",
            "blue",
            "--plan",
            "plans/x.ron",
            "--goal",
            "right",
            "--pitch",
            "my.ron",
        ])
        .unwrap();
        assert_eq!(cli.color, Some(TeamColor::Blue));
        assert_eq!(cli.plan, Some(PlanRef::Path("plans/x.ron".into())));
        assert_eq!(cli.pitch, Some(PitchRef::File("my.ron".into())));
        assert_eq!(parse(&["-c", "b"]).unwrap().color, Some(TeamColor::Blue));
        assert_eq!(
            parse(&["-l", "warn"]).unwrap().logging,
            vec![LogLevel::Warning]
        );
    }

    #[test]
    fn invalid_values_are_usage_errors() {
        for args in [
            &["-c", "red"][..],
            &["-g", "up"],
            &["-l", "verbose"],
            &["--pitch", "2"],
            &["--pitch", ""],
            &["-p", ""],
            &["--bogus"],
        ] {
            let err = parse(args).unwrap_err();
            assert_eq!(err.exit_code(), 2, "{args:?}");
        }
    }

    #[test]
    fn plan_names_become_paths_under_plans() {
        let name = PlanRef::parse("game").unwrap();
        assert_eq!(name.candidates()[0], Path::new("plans/game.ron"));
        assert!(name.candidates()[1].ends_with("plans/game.ron"));
        assert_eq!(
            PlanRef::parse("drills/x").unwrap(),
            PlanRef::Path("drills/x".into())
        );
    }

    #[test]
    fn missing_files_are_reported_before_anything_runs() {
        let cli = parse(&["-1", "/nonexistent/ttyACM9"]).unwrap();
        let err = MatchConfig::resolve(&cli).unwrap_err().to_string();
        assert!(
            err.contains("defender") && err.contains("ls /dev/ttyACM*"),
            "{err}"
        );
        let cli = parse(&["-p", "no_such_plan_name"]).unwrap();
        let err = MatchConfig::resolve(&cli).unwrap_err().to_string();
        assert!(err.contains("plans/no_such_plan_name.ron"), "{err}");
        let cli = parse(&["--pitch", "/nonexistent/pitch.ron"]).unwrap();
        assert!(MatchConfig::resolve(&cli).is_err());
    }

    #[test]
    fn a_valid_configuration_resolves() {
        let cli = parse(&["-p", "Cargo.toml", "--pitch", "0", "-c", "y", "-g", "right"]).unwrap();
        let config = MatchConfig::resolve(&cli).unwrap();
        assert_eq!(config.plan.as_deref(), Some(Path::new("Cargo.toml")));
        let summary = config.summary();
        assert!(
            summary.contains("yellow") && summary.contains("room 3.D03"),
            "{summary}"
        );
    }
}
