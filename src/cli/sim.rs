//! `crab --sim` (a simulated match, live) and `crab sim` (headless matches
//! in parallel, and drills).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::Args;

use super::matches::{play_all, write_json};
use super::{Cli, PitchRef, PlanRef, load_pitch, load_plan, load_world};
use crate::sim::camera::CameraMode;
use crate::sim::game::{Match, MatchConfig, MatchStats};
use crate::sim::params::SimParams;
use crate::sim::referee::{Call, index, other};
use crate::sim::summary::{Summary, own_goal_list};
use crate::sim::touches::{NEAR_GOAL, goalward_table};
use crate::world::{Side, TeamColor};

/// How many of our own goals `crab sim` lists under its table.
const OWN_GOALS_LISTED: usize = 20;

/// The flags of `crab --sim`.
#[derive(Debug, Clone, Args)]
pub struct SimFlags {
    /// Play a simulated match: simulated camera, radio and robots, the real
    /// control loop in between.
    #[arg(long)]
    pub sim: bool,
    /// The opponents' plan [default: plans/opponents/basic.ron].
    #[arg(long, value_name = "PLAN", value_parser = super::ranges::Clipped(PlanRef::parse), requires = "sim")]
    pub opponent: Option<PlanRef>,
    /// The seed everything random in the simulation draws from.
    #[arg(long, value_name = "S", requires = "sim")]
    pub seed: Option<u64>,
    /// Play this many times faster than real time (0.01 to 100000).
    #[arg(long, value_name = "X", requires = "sim", allow_negative_numbers = true,
          value_parser = super::ranges::number(super::ranges::SPEED.0, super::ranges::SPEED.1))]
    pub speed: Option<f64>,
    /// The match's length in minutes, two halves (0.01 to 600) [default: assets/sim.ron's].
    #[arg(long, value_name = "M", requires = "sim", allow_negative_numbers = true,
          value_parser = super::ranges::number(super::ranges::MINUTES.0, super::ranges::MINUTES.1))]
    pub minutes: Option<f64>,
    /// What the simulated camera hands over.
    #[arg(long, value_enum, value_name = "MODE", requires = "sim")]
    pub camera_mode: Option<CameraMode>,
    /// The simulator's figures [default: assets/sim.ron].
    #[arg(long, value_name = "FILE", requires = "sim")]
    pub sim_file: Option<PathBuf>,
}

/// Arguments of `crab sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// Our plan.
    #[arg(long, value_name = "PLAN", value_parser = super::ranges::Clipped(PlanRef::parse))]
    pub plan: PlanRef,
    /// The opponents' plan [default: plans/opponents/basic.ron].
    #[arg(long, value_name = "PLAN", value_parser = super::ranges::Clipped(PlanRef::parse))]
    pub opponent: Option<PlanRef>,
    /// Matches to play (match i has seed S + i; 1 to 100000).
    #[arg(long, value_name = "N", default_value_t = 1, allow_negative_numbers = true,
          value_parser = super::ranges::whole::<u32>(super::ranges::COUNT.0, super::ranges::COUNT.1))]
    pub matches: u32,
    /// The first match's seed.
    #[arg(long, value_name = "S", default_value_t = 1, allow_negative_numbers = true,
          value_parser = super::ranges::whole::<u64>(super::ranges::SEED.0, super::ranges::SEED.1))]
    pub seed: u64,
    /// Each match's length in minutes, two halves (0.01 to 600) [default: assets/sim.ron's].
    #[arg(long, value_name = "M", allow_negative_numbers = true,
          value_parser = super::ranges::number(super::ranges::MINUTES.0, super::ranges::MINUTES.1))]
    pub minutes: Option<f64>,
    /// Matches played at once (1 to 256) [default: the number of cores].
    #[arg(long, value_name = "J", allow_negative_numbers = true,
          value_parser = super::ranges::whole::<usize>(super::ranges::JOBS.0, super::ranges::JOBS.1))]
    pub jobs: Option<usize>,
    /// Write each match's figures (or the drill's) to this JSON file, a list
    /// of one object per match.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write the summary (results, win rate and its 95% interval, goals per
    /// match, own goals, what the goals came from; a drill's figures; a
    /// sweep's ranked rows) to this JSON file.
    #[arg(long, value_name = "FILE")]
    pub summary_json: Option<PathBuf>,
    /// Play the matches (or the drill) for every value of one of our plan's
    /// params: `PARAM=LO..HI:STEPS`, the ends in the param's unit as the plan
    /// writes them (`close_time=S(0.8)..S(1.4):4`). Twice for a grid.
    #[arg(long, value_name = "PARAM=LO..HI:STEPS", value_parser = super::ranges::Clipped(super::sweep::Sweep::parse))]
    pub sweep: Vec<super::sweep::Sweep>,
    /// Run a drill instead of matches (with `--sweep`, the drill for every
    /// value). A drill has no opponent, no match count and no recording.
    #[arg(long, value_enum, conflicts_with_all = ["opponent", "matches", "record"])]
    pub drill: Option<super::drills::Drill>,
    /// Recording each match.
    #[command(flatten)]
    pub record: super::record::SimRecordFlags,
    /// Shots of the shots drill (1 to 100000).
    #[arg(long, value_name = "N", default_value_t = 50, allow_negative_numbers = true,
          value_parser = super::ranges::whole::<u32>(super::ranges::COUNT.0, super::ranges::COUNT.1))]
    pub shots: u32,
    /// Balls of the grab drill (1 to 100000).
    #[arg(long, value_name = "N", default_value_t = 20, allow_negative_numbers = true,
          value_parser = super::ranges::whole::<u32>(super::ranges::COUNT.0, super::ranges::COUNT.1))]
    pub trials: u32,
    /// The pitch: 0, 1 or a path.
    #[arg(long, value_name = "0|1|PATH", value_parser = super::ranges::Clipped(PitchRef::parse))]
    pub pitch: Option<PitchRef>,
    /// What the simulated camera hands over.
    #[arg(long, value_enum, value_name = "MODE", default_value_t = CameraMode::Detections)]
    pub camera_mode: CameraMode,
    /// World-model parameters [default: assets/world.ron].
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,
    /// The simulator's figures [default: assets/sim.ron].
    #[arg(long, value_name = "FILE")]
    pub sim_file: Option<PathBuf>,
}

fn sim_params(file: Option<&std::path::Path>, minutes: Option<f64>) -> Result<SimParams> {
    let mut p = match file {
        Some(path) => SimParams::parse(&crate::assets::read(path)?, &path.display().to_string())?,
        None => SimParams::built_in(),
    };
    if let Some(m) = minutes {
        if !(m.is_finite() && m > 0.0) {
            bail!("--minutes {m}: give a positive length, e.g. 2");
        }
        p.half_s = m * 30.0;
    }
    Ok(p)
}

/// The opponents' plan given, or `plans/opponents/basic.ron`.
fn opponent(plan: Option<&PlanRef>) -> Result<PathBuf> {
    match plan {
        Some(p) => p.find(),
        None => {
            let rel = PathBuf::from("plans/opponents/basic.ron");
            let here = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(&rel);
            PlanRef::Path(rel)
                .find()
                .or_else(|_| PlanRef::Path(here).find())
        }
    }
}

/// The summary line of one match's figures from our side.
fn score_line(stats: &MatchStats, ours: TeamColor) -> String {
    let (us, them) = (index(ours), index(other(ours)));
    format!(
        "{:?} {} - {} {:?}",
        ours,
        stats.goals[us],
        stats.goals[them],
        other(ours)
    )
}

/// `crab --plan PLAN --sim`: one match, live, in real time or faster.
pub fn live(cli: &Cli) -> Result<ExitCode> {
    let f = &cli.sim;
    let Some(plan) = &cli.plan else {
        bail!("--sim needs our plan: give --plan, e.g. --plan game");
    };
    let ours = plan.find()?;
    let theirs = opponent(f.opponent.as_ref())?;
    let speed = f.speed.unwrap_or(1.0);
    if !(speed.is_finite() && speed > 0.0) {
        bail!("--speed {speed}: give a positive factor, e.g. 1 or 10");
    }
    let mut config = MatchConfig::new(
        load_pitch(cli.pitch.as_ref())?,
        load_world(cli.world.as_deref())?,
        sim_params(f.sim_file.as_deref(), f.minutes)?,
        load_plan(&ours)?,
        load_plan(&theirs)?,
    );
    config.our_color = cli.color.unwrap_or(TeamColor::Blue);
    config.our_goal = cli.goal.unwrap_or(Side::Left);
    config.seed = f.seed.unwrap_or(1);
    config.camera = f.camera_mode.unwrap_or_default();
    // Edits to our plan (and the files it extends) are taken in as in a real match.
    config.ours_path = Some(ours.clone());
    let ours_color = config.our_color;
    let recording = {
        let info = super::record::sim_info(&config);
        let plan = crate::plan::reload::ActivePlan::new(config.ours.clone(), Some(ours.clone()));
        super::record::start_outputs(&cli.record, &cli.foxglove, &info, Some(&plan), 0)?
    };
    println!(
        "simulated match: {} ({:?}) against {} ({:?}), seed {}, {} s halves, {speed}x real time, camera {:?}",
        ours.display(),
        ours_color,
        theirs.display(),
        other(ours_color),
        config.seed,
        config.sim.half_s,
        config.camera
    );
    let mut m = Match::new(config)?;
    let console = super::start_console(cli)?;
    // In frames mode the console and the recording show the simulated
    // camera's frames.
    if (console.is_some() || recording.is_some())
        && let Some(frames) = m.camera.share_frames()
    {
        m.teams[0]
            .app
            .insert_resource(crate::vision::plugin::FrameFeed(frames));
    }
    if let Some(c) = console {
        m.teams[0]
            .app
            .add_plugins(crate::console::plugin::ConsolePlugin::new(c));
    }
    if let Some(r) = recording {
        m.record(r);
    }
    let tty = std::io::stdout().is_terminal();
    let started = Instant::now();
    let mut shown = -1.0f64;
    // Ctrl-C or SIGTERM ends the match at the next tick, with its table.
    let stop = crate::shutdown::StopSwitch::default();
    if let Err(e) = stop.on_signals() {
        tracing::warn!("Ctrl-C will not end the match cleanly: {e}");
    }
    while !m.over() {
        if let Some(reason) = stop.requested() {
            if tty {
                println!();
            }
            println!(
                "{:>6.1} s  {}: the match ends here",
                m.now(),
                reason.describe()
            );
            break;
        }
        for call in m.tick() {
            let text = match call {
                Call::Goal { scorer, .. } => format!("GOAL for {scorer:?}"),
                Call::HalfTime => "half time: sides switch".to_string(),
                Call::FullTime => "full time".to_string(),
                Call::BallReplaced { to } => {
                    format!("the ball sat still: put back at ({:.0}, {:.0})", to.x, to.y)
                }
            };
            if tty {
                println!();
            }
            println!(
                "{:>6.1} s  {text}: {}",
                m.now(),
                score_line(&m.stats, ours_color)
            );
        }
        let every = if tty { 0.5 } else { 10.0 };
        if m.now() - shown >= every {
            shown = m.now();
            let line = format!(
                "{:>6.1} s  half {}  {:>5.1} s  {:<14}  {}",
                m.now(),
                m.referee.half,
                m.referee.clock,
                format!("{:?}", m.our_state()),
                score_line(&m.stats, ours_color)
            );
            if tty {
                print!("\r{line}");
                let _ = std::io::Write::flush(&mut std::io::stdout());
            } else {
                println!("{line}");
            }
        }
        let due = Duration::from_secs_f64(m.now() / speed);
        if let Some(wait) = due.checked_sub(started.elapsed()) {
            std::thread::sleep(wait);
        }
    }
    if tty {
        println!();
    }
    print_table(&[(m.stats.clone(), ours_color)], ours_color);
    if let Err(e) = m.finish_recording() {
        tracing::warn!("{e}");
    }
    Ok(ExitCode::SUCCESS)
}

/// `crab sim`: matches or a drill.
pub fn run(args: &SimArgs) -> Result<ExitCode> {
    let ours = args.plan.find()?;
    let theirs = opponent(args.opponent.as_ref())?;
    let mut base = MatchConfig::new(
        load_pitch(args.pitch.as_ref())?,
        load_world(args.world.as_deref())?,
        sim_params(args.sim_file.as_deref(), args.minutes)?,
        load_plan(&ours)?,
        load_plan(&theirs)?,
    );
    base.camera = args.camera_mode;
    base.seed = args.seed;
    if let Some(drill) = args.drill {
        let flags = super::drills::DrillArgs {
            shots: args.shots,
            trials: args.trials,
            seed: args.seed,
            jobs: args.jobs,
            json: args.json.as_ref(),
            summary_json: args.summary_json.as_ref(),
        };
        if !args.sweep.is_empty() {
            return super::drills::sweep(drill, &args.sweep, &ours, base, &flags);
        }
        return super::drills::run(drill, &ours, base, &flags);
    }
    if args.matches == 0 {
        bail!("--matches 0: give at least 1");
    }
    let jobs = jobs(args);
    if !args.sweep.is_empty() {
        let sweep = super::sweep::SweepRun {
            sweeps: &args.sweep,
            matches: args.matches,
            seed: args.seed,
            jobs,
            summary_json: args.summary_json.as_ref(),
        };
        return super::sweep::run(&sweep, &ours, &theirs, base);
    }
    println!(
        "{} matches of {} against {} ({} s halves), seeds {}..{}, {jobs} at a time",
        args.matches,
        ours.display(),
        theirs.display(),
        base.sim.half_s,
        args.seed,
        args.seed + u64::from(args.matches) - 1
    );
    if let Some(dir) = &args.record.record {
        super::record::sim_dir(dir)?;
    }
    let results = play_all(
        &base,
        args.seed,
        args.matches,
        jobs,
        true,
        Some(&args.record),
    )?;
    let rows: Vec<(MatchStats, TeamColor)> =
        results.iter().map(|r| (r.stats.clone(), r.ours)).collect();
    let summary = Summary::of(&rows);
    print!("{}", summary.table(base.our_color));
    let matches: Vec<_> = results.iter().map(|r| (r.seed, &r.stats, r.ours)).collect();
    if let Some(list) = own_goal_list(&matches, base.world.defender_plate, OWN_GOALS_LISTED) {
        print!("our own goals, for a recording's timeline:\n{list}");
    }
    let touches: Vec<_> = results
        .iter()
        .map(|r| (r.stats.goalward_touches.as_slice(), r.ours))
        .collect();
    if let Some(table) = goalward_table(&touches) {
        print!(
            "our touches that turned the ball into our goal mouth's line, within {NEAR_GOAL:.0} mm of it:\n{table}"
        );
    }
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&results)?;
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    write_json(args.summary_json.as_ref(), &summary)?;
    Ok(ExitCode::SUCCESS)
}

/// The matches played at once: `--jobs`, or one per core, at most one per match.
pub fn jobs(args: &SimArgs) -> usize {
    args.jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, args.matches.max(1) as usize)
}

/// The table of `crab sim`: our side of every match.
fn print_table(rows: &[(MatchStats, TeamColor)], ours: TeamColor) {
    print!("{}", Summary::of(rows).table(ours));
}
