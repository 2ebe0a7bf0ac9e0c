//! `crab sim --drill`: one drill's report, or with `--sweep` the same drill for every value of a param, ranked.
//!
//! A drill is one robot and one ball played for many balls (or shots) in
//! one simulated session, so a sweep plays each value's drill on a thread
//! of its own (`--jobs`) rather than splitting one drill's balls. Every
//! value plays the same seed, so a row differs from another only by the
//! param, and the table is the same whatever the number of jobs.

use std::path::Path;
use std::process::ExitCode;

use anyhow::Result;

use super::matches::{in_parallel, write_json};
use super::sweep::{Sweep, grid, label, values_width};
use crate::sim::drill::{GRAB_TIMEOUT, GrabReport, ShotsReport};
use crate::sim::game::MatchConfig;
use crate::world::TeamColor;

/// A drill of `crab sim --drill`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Drill {
    /// Shots at our goal; the share our defender blocks.
    Shots,
    /// Balls placed at random; the share our defender grabs, and how fast.
    Grab,
}

/// What a drill plays and where its figures go: `crab sim`'s flags that
/// drills read.
pub struct DrillArgs<'a> {
    /// Shots of the shots drill.
    pub shots: u32,
    /// Balls of the grab drill.
    pub trials: u32,
    /// The seed.
    pub seed: u64,
    /// Drills played at once in a sweep [default: the number of cores].
    pub jobs: Option<usize>,
    /// `--json`: the drill's figures.
    pub json: Option<&'a std::path::PathBuf>,
    /// `--summary-json`: the drill's figures, or the sweep's rows.
    pub summary_json: Option<&'a std::path::PathBuf>,
}

/// What one drill found.
#[derive(Debug, Clone, serde::Serialize)]
#[serde(untagged)]
pub enum DrillReport {
    /// The shots drill's.
    Shots(ShotsReport),
    /// The grab drill's.
    Grab(GrabReport),
}

impl DrillReport {
    /// The share of shots blocked or balls grabbed, 0 to 1.
    pub fn share(&self) -> f64 {
        let (n, of) = match self {
            DrillReport::Shots(r) => (r.blocked, r.shots),
            DrillReport::Grab(r) => (r.grabbed, r.trials),
        };
        f64::from(n) / f64::from(of.max(1))
    }

    /// The grab drill's median and mean seconds to a grab (0 with none).
    pub fn grab_times(&self) -> Option<(f64, f64)> {
        match self {
            DrillReport::Grab(r) => Some((
                crate::sim::summary::median(&r.times),
                r.times.iter().sum::<f64>() / r.times.len().max(1) as f64,
            )),
            DrillReport::Shots(_) => None,
        }
    }

    /// The report in one line, as `crab sim --drill` prints it.
    pub fn line(&self) -> String {
        let pct = 100.0 * self.share();
        match self {
            DrillReport::Shots(r) => format!(
                "shots drill: {} of {} shots blocked ({pct:.0}%), {} touched by our defender",
                r.blocked, r.shots, r.touched
            ),
            DrillReport::Grab(r) => {
                let (median, mean) = self.grab_times().unwrap_or_default();
                format!(
                    "grab drill: {} of {} balls grabbed ({pct:.0}%) within {GRAB_TIMEOUT} s, in {median:.1} s median ({mean:.1} s mean); balls placed {:.0} mm away (median)",
                    r.grabbed,
                    r.trials,
                    crate::sim::summary::median(&r.distances)
                )
            }
        }
    }
}

/// Play `drill` with `config` (its plan already the drill's).
fn play(drill: Drill, mut config: MatchConfig, args: &DrillArgs<'_>) -> Result<DrillReport> {
    config.our_color = TeamColor::Blue;
    Ok(match drill {
        Drill::Shots => DrillReport::Shots(crate::sim::drill::shots(config, args.shots)?),
        Drill::Grab => DrillReport::Grab(crate::sim::drill::grab(config, args.trials)?),
    })
}

/// `crab sim --drill D` without `--sweep`: play it, print its line.
pub fn run(
    drill: Drill,
    ours: &Path,
    mut base: MatchConfig,
    args: &DrillArgs<'_>,
) -> Result<ExitCode> {
    base.ours = crate::sim::drill::drill_plan(ours, &base.ours, drill == Drill::Grab, &[])
        .map_err(anyhow::Error::msg)?;
    let report = play(drill, base, args)?;
    println!("{}", report.line());
    write_json(args.json, &report)?;
    write_json(args.summary_json, &report)?;
    Ok(ExitCode::SUCCESS)
}

/// One row of a drill sweep's table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DrillRow {
    /// The values, as `name=value`.
    pub values: String,
    /// The drill's figures with them.
    pub report: DrillReport,
}

/// The rows, best first: the larger share blocked or grabbed, then the
/// faster median grab, then the order given.
pub fn rank(mut rows: Vec<DrillRow>) -> Vec<DrillRow> {
    let median = |r: &DrillRow| r.report.grab_times().map_or(0.0, |t| t.0);
    rows.sort_by(|a, b| {
        b.report
            .share()
            .total_cmp(&a.report.share())
            .then(median(a).total_cmp(&median(b)))
    });
    rows
}

/// The table: one line a value, best first.
pub fn render(rows: &[DrillRow]) -> String {
    let width = values_width(rows.iter().map(|r| r.values.as_str()));
    let grab = rows
        .first()
        .is_some_and(|r| matches!(r.report, DrillReport::Grab(_)));
    let mut out = if grab {
        format!(
            "{:<width$}  {:>14}  {:>8}  {:>8}\n",
            "values", "grabbed", "median", "mean"
        )
    } else {
        format!(
            "{:<width$}  {:>14}  {:>8}\n",
            "values", "blocked", "touched"
        )
    };
    for r in rows {
        let pct = 100.0 * r.report.share();
        out += &match &r.report {
            DrillReport::Grab(g) => {
                let (median, mean) = r.report.grab_times().unwrap_or_default();
                format!(
                    "{:<width$}  {:>14}  {:>8}  {:>8}\n",
                    r.values,
                    format!("{}/{} ({pct:.0}%)", g.grabbed, g.trials),
                    format!("{median:.2} s"),
                    format!("{mean:.2} s")
                )
            }
            DrillReport::Shots(s) => format!(
                "{:<width$}  {:>14}  {:>8}\n",
                r.values,
                format!("{}/{} ({pct:.0}%)", s.blocked, s.shots),
                s.touched
            ),
        };
    }
    out
}

/// `crab sim --drill D --sweep ...`: check every param first (exit 2
/// before any drill), then play the drill for each combination, one
/// combination a job.
pub fn sweep(
    drill: Drill,
    sweeps: &[Sweep],
    ours: &Path,
    base: MatchConfig,
    args: &DrillArgs<'_>,
) -> Result<ExitCode> {
    super::sweep::check_all(sweeps, &base.ours)?;
    let combos = grid(sweeps);
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let (name, what) = match drill {
        Drill::Shots => ("shots", format!("{} shots", args.shots)),
        Drill::Grab => ("grab", format!("{} balls", args.trials)),
    };
    println!(
        "sweep of {}: {} values x the {name} drill of {what} with {}, seed {}, {} at a time",
        sweeps
            .iter()
            .map(|s| s.param.as_str())
            .collect::<Vec<_>>()
            .join(" x "),
        combos.len(),
        ours.display(),
        args.seed,
        jobs.clamp(1, combos.len())
    );
    let reports = in_parallel(combos.len(), jobs, |i| {
        let plan =
            crate::sim::drill::drill_plan(ours, &base.ours, drill == Drill::Grab, &combos[i])?;
        let config = MatchConfig {
            ours: plan,
            ..base.clone()
        };
        play(drill, config, args).map_err(|e| format!("{e:#}"))
    })
    .map_err(|e| anyhow::anyhow!("a drill failed: {e}"))?;
    let rows = combos
        .iter()
        .zip(reports)
        .map(|(combo, report)| DrillRow {
            values: label(combo),
            report,
        })
        .collect();
    let rows = rank(rows);
    print!("{}", render(&rows));
    write_json(args.summary_json, &rows)?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grab(grabbed: u32, times: &[f64]) -> DrillReport {
        DrillReport::Grab(GrabReport {
            trials: 4,
            grabbed,
            times: times.to_vec(),
            distances: vec![800.0, 1000.0, 1200.0, 1400.0],
        })
    }

    #[test]
    fn drill_rows_rank_by_share_then_by_the_faster_median() {
        let row = |v: &str, r: DrillReport| DrillRow {
            values: v.into(),
            report: r,
        };
        let ranked = rank(vec![
            row("slow", grab(4, &[5.0, 5.0, 6.0, 6.0])),
            row("missing", grab(3, &[1.0, 1.0, 1.0])),
            row("fast", grab(4, &[4.0, 4.0, 5.0, 5.0])),
        ]);
        let names: Vec<_> = ranked.iter().map(|r| r.values.as_str()).collect();
        assert_eq!(names, ["fast", "slow", "missing"]);
        let table = render(&ranked);
        assert!(table.contains("4/4 (100%)"), "{table}");
        assert!(table.contains("4.50 s"), "{table}");
        assert!(table.lines().nth(1).unwrap().starts_with("fast"), "{table}");
    }

    #[test]
    fn a_grab_line_gives_the_balls_median_distance() {
        assert_eq!(
            grab(3, &[4.0, 5.0, 9.0]).line(),
            "grab drill: 3 of 4 balls grabbed (75%) within 30 s, in 5.0 s median (6.0 s mean); balls placed 1100 mm away (median)"
        );
    }

    #[test]
    fn a_shots_row_shows_blocked_and_touched() {
        let r = DrillReport::Shots(ShotsReport {
            shots: 10,
            blocked: 9,
            touched: 7,
        });
        assert_eq!(
            r.line(),
            "shots drill: 9 of 10 shots blocked (90%), 7 touched by our defender"
        );
        let table = render(&[DrillRow {
            values: "a=1".into(),
            report: r,
        }]);
        assert!(
            table.contains("9/10 (90%)") && table.contains("touched"),
            "{table}"
        );
    }
}
