//! `crab sim --sweep PARAM=LO..HI:STEPS`: the same matches for every value of a plan param, ranked by win rate.
//!
//! Given once, the param takes `STEPS` values evenly from `LO` to `HI`;
//! given twice, every pair of values (a grid). Each value's matches are
//! the same seeds, played on all cores (`--jobs`), so a row differs from
//! another only by the param; the results are in seed order whatever the
//! number of jobs, so the table is the same with `--jobs 1` and `--jobs 2`.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{Result, bail};

use super::matches::{play_all, write_json};
use crate::plan::resolve::kind_of;
use crate::plan::spec::Quantity;
use crate::sim::game::{MatchConfig, MatchStats};
use crate::sim::summary::Summary;
use crate::world::TeamColor;

/// The most values one `--sweep` may take.
pub const MAX_STEPS: u32 = 1000;

/// One `--sweep`: a param and the values it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The param's name.
    pub param: String,
    /// The first value.
    pub lo: Quantity,
    /// The last value.
    pub hi: Quantity,
    /// How many values, `lo` and `hi` included (1 plays `lo` only).
    pub steps: u32,
}

/// A quantity as a plan writes it: `S(0.8)`, `Mm(120)`, or a bare number.
fn quantity(text: &str) -> Result<Quantity, String> {
    let t = text.trim();
    if let Ok(v) = t.parse::<f64>() {
        return Ok(Quantity::Count(v));
    }
    ron::from_str::<Quantity>(t).map_err(|_| {
        format!("`{t}` is not a quantity: write it as the plan does, e.g. S(0.8), Mm(120), Deg(10)")
    })
}

fn value(q: Quantity) -> f64 {
    match q {
        Quantity::Mm(v) | Quantity::Deg(v) | Quantity::S(v) | Quantity::MmPerS(v) => v,
        Quantity::Count(v) => v,
    }
}

fn with_value(q: Quantity, v: f64) -> Quantity {
    match q {
        Quantity::Mm(_) => Quantity::Mm(v),
        Quantity::Deg(_) => Quantity::Deg(v),
        Quantity::S(_) => Quantity::S(v),
        Quantity::MmPerS(_) => Quantity::MmPerS(v),
        Quantity::Count(_) => Quantity::Count(v),
    }
}

/// A quantity as the table shows it, in the plan's syntax.
pub fn show(q: Quantity) -> String {
    let v = value(q);
    let n = if v == v.round() && v.abs() < 1e9 {
        format!("{v:.0}")
    } else {
        format!("{}", (v * 1e4).round() / 1e4)
    };
    match q {
        Quantity::Mm(_) => format!("Mm({n})"),
        Quantity::Deg(_) => format!("Deg({n})"),
        Quantity::S(_) => format!("S({n})"),
        Quantity::MmPerS(_) => format!("MmPerS({n})"),
        Quantity::Count(_) => n,
    }
}

impl Sweep {
    /// Parse `PARAM=LO..HI:STEPS`.
    pub fn parse(text: &str) -> Result<Sweep, String> {
        let form = "give PARAM=LO..HI:STEPS, e.g. close_time=S(0.8)..S(1.4):4";
        let Some((param, rest)) = text.split_once('=') else {
            return Err(format!("`{text}`: no `=`; {form}"));
        };
        let param = param.trim();
        if param.is_empty() {
            return Err(format!("`{text}`: no param name; {form}"));
        }
        let Some((range, steps)) = rest.rsplit_once(':') else {
            return Err(format!("`{text}`: no `:STEPS`; {form}"));
        };
        let Some((lo, hi)) = range.split_once("..") else {
            return Err(format!("`{text}`: no `LO..HI`; {form}"));
        };
        let steps: u32 = steps.trim().parse().map_err(|_| {
            format!(
                "`{}` is not a number of steps (1 to {MAX_STEPS})",
                steps.trim()
            )
        })?;
        if steps == 0 || steps > MAX_STEPS {
            return Err(format!("{steps} steps: give 1 to {MAX_STEPS}"));
        }
        let (lo, hi) = (quantity(lo)?, quantity(hi)?);
        if std::mem::discriminant(&lo) != std::mem::discriminant(&hi) {
            return Err(format!(
                "{} and {} are in different units",
                show(lo),
                show(hi)
            ));
        }
        if !(value(lo).is_finite() && value(hi).is_finite()) {
            return Err("the range must be finite numbers".into());
        }
        if value(lo) > value(hi) {
            return Err(format!(
                "{} > {}: give LO..HI, low first",
                show(lo),
                show(hi)
            ));
        }
        Ok(Sweep {
            param: param.to_string(),
            lo,
            hi,
            steps,
        })
    }

    /// The values, evenly from `lo` to `hi`.
    pub fn values(&self) -> Vec<Quantity> {
        let (a, b) = (value(self.lo), value(self.hi));
        (0..self.steps)
            .map(|i| {
                let t = if self.steps == 1 {
                    0.0
                } else {
                    f64::from(i) / f64::from(self.steps - 1)
                };
                with_value(self.lo, a + (b - a) * t)
            })
            .collect()
    }

    /// Check the param against the plan's own: it exists, in the same unit.
    pub fn check(&self, plan: &crate::plan::Plan) -> Result<(), String> {
        let Some(&(kind, _)) = plan.params.get(&self.param) else {
            let names: Vec<&str> = plan.params.keys().map(String::as_str).collect();
            let hint = crate::suggest::nearest(&self.param, &names)
                .map(|n| format!("; did you mean {n}?"))
                .unwrap_or_default();
            return Err(format!(
                "--sweep: the plan has no param `{}`{hint}",
                self.param
            ));
        };
        if plan.unused.contains(&self.param) {
            return Err(format!(
                "--sweep: nothing in the plan reads `{}`, so every value would play the same",
                self.param
            ));
        }
        let (given, _) = kind_of(self.lo);
        if given != kind {
            return Err(format!(
                "--sweep {}: the plan's `{}` is a {kind:?}, not a {given:?} like {}",
                self.param,
                self.param,
                show(self.lo)
            ));
        }
        Ok(())
    }
}

/// Every combination of the sweeps' values.
pub fn grid(sweeps: &[Sweep]) -> Vec<Vec<(String, Quantity)>> {
    let mut out: Vec<Vec<(String, Quantity)>> = vec![Vec::new()];
    for s in sweeps {
        out = out
            .into_iter()
            .flat_map(|row| {
                s.values().into_iter().map(move |v| {
                    let mut r = row.clone();
                    r.push((s.param.clone(), v));
                    r
                })
            })
            .collect();
    }
    out
}

/// A combination as its row names it: `name=value`, space-separated.
pub fn label(combo: &[(String, Quantity)]) -> String {
    combo
        .iter()
        .map(|(n, q)| format!("{n}={}", show(*q)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The width of a table's first column: its longest label, at least
/// that of the word `values`.
pub fn values_width<'a>(labels: impl Iterator<Item = &'a str>) -> usize {
    labels.map(str::len).max().unwrap_or(0).max(6)
}

/// One row of the sweep's table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Row {
    /// The values, as `name=value`.
    pub values: String,
    /// The matches' figures.
    pub summary: Summary,
}

/// The rows, best win rate first; ties by goal difference, then by order.
pub fn rank(mut rows: Vec<Row>) -> Vec<Row> {
    rows.sort_by(|a, b| {
        let gd = |r: &Row| i64::from(r.summary.goals_for) - i64::from(r.summary.goals_against);
        b.summary
            .win_rate
            .total_cmp(&a.summary.win_rate)
            .then(gd(b).cmp(&gd(a)))
    });
    rows
}

/// The table: one line a value, best first.
pub fn render(rows: &[Row]) -> String {
    let width = values_width(rows.iter().map(|r| r.values.as_str()));
    let mut out = format!(
        "{:<width$}  {:>10}  {:>16}  {:>11}  {:>9}\n",
        "values", "won/dr/lost", "win rate (95%)", "goals/match", "own goals"
    );
    for r in rows {
        let s = &r.summary;
        out += &format!(
            "{:<width$}  {:>10}  {:>16}  {:>11}  {:>9}\n",
            r.values,
            format!("{}/{}/{}", s.won, s.drawn, s.lost),
            s.win_rate_text(),
            format!("{:.2}-{:.2}", s.goals_per_match, s.conceded_per_match),
            s.own_goals
        );
    }
    out
}

/// What a sweep plays: the `--sweep`s and the matches for each value.
pub struct SweepRun<'a> {
    /// The params and their values.
    pub sweeps: &'a [Sweep],
    /// Matches for each value.
    pub matches: u32,
    /// The first match's seed.
    pub seed: u64,
    /// Matches at once.
    pub jobs: usize,
    /// Where to write the ranked rows as JSON.
    pub summary_json: Option<&'a std::path::PathBuf>,
}

/// Check the `--sweep`s before anything is played: at most two, of two
/// different params, each a param of `plan` in its unit.
pub fn check_all(sweeps: &[Sweep], plan: &crate::plan::Plan) -> Result<()> {
    if sweeps.len() > 2 {
        bail!("--sweep at most twice (a grid of two params)");
    }
    if sweeps.len() == 2 && sweeps[0].param == sweeps[1].param {
        bail!(
            "--sweep {} twice: sweep two different params",
            sweeps[0].param
        );
    }
    for s in sweeps {
        s.check(plan).map_err(anyhow::Error::msg)?;
    }
    Ok(())
}

/// Run the sweep: check every param first (exit 2 before any match), then
/// play each combination's matches.
pub fn run(args: &SweepRun<'_>, ours: &Path, theirs: &Path, base: MatchConfig) -> Result<ExitCode> {
    let jobs = args.jobs;
    check_all(args.sweeps, &base.ours)?;
    let combos = grid(args.sweeps);
    println!(
        "sweep of {}: {} values x {} matches of {} against {}, seeds {}..{}, {jobs} at a time",
        args.sweeps
            .iter()
            .map(|s| s.param.as_str())
            .collect::<Vec<_>>()
            .join(" x "),
        combos.len(),
        args.matches,
        ours.display(),
        theirs.display(),
        args.seed,
        args.seed + u64::from(args.matches) - 1
    );
    let mut rows = Vec::with_capacity(combos.len());
    for combo in &combos {
        let (plan, _) = crate::plan::load_overriding(ours, combo)?;
        let config = MatchConfig {
            ours: plan,
            ..base.clone()
        };
        let results = play_all(&config, args.seed, args.matches, jobs, false, None)?;
        let stats: Vec<(MatchStats, TeamColor)> =
            results.iter().map(|r| (r.stats.clone(), r.ours)).collect();
        rows.push(Row {
            values: label(combo),
            summary: Summary::of(&stats),
        });
    }
    let rows = rank(rows);
    print!("{}", render(&rows));
    write_json(args.summary_json, &rows)?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sweep_parses_and_spreads_its_values() {
        let s = Sweep::parse("close_time=S(0.8)..S(1.4):4").unwrap();
        assert_eq!(s.param, "close_time");
        let v: Vec<String> = s.values().into_iter().map(show).collect();
        assert_eq!(v, ["S(0.8)", "S(1)", "S(1.2)", "S(1.4)"]);
        assert_eq!(Sweep::parse("x=Mm(5)..Mm(5):1").unwrap().values().len(), 1);
        assert_eq!(
            Sweep::parse("n=1..3:3").unwrap().values()[2],
            Quantity::Count(3.0)
        );
        assert_eq!(
            Sweep::parse("a=Deg(-10)..Deg(10):2").unwrap().values()[0],
            Quantity::Deg(-10.0)
        );
    }

    #[test]
    fn bad_sweeps_say_what_is_wrong() {
        let err = |t: &str| Sweep::parse(t).unwrap_err();
        assert!(err("close_time").contains("no `=`"));
        assert!(err("x=S(1)..S(2)").contains("STEPS"));
        assert!(err("x=S(1)..S(2):0").contains("1 to 1000"));
        assert!(err("x=S(1)..S(2):1001").contains("1 to 1000"));
        assert!(err("x=S(2)..S(1):3").contains("low first"));
        assert!(err("x=S(1)..Mm(2):3").contains("different units"));
        assert!(err("x=Sec(1)..Sec(2):3").contains("not a quantity"));
        assert!(err("x=S(1)-S(2):3").contains("LO..HI"));
    }

    #[test]
    fn the_param_is_checked_against_the_plan() {
        let (plan, _) = crate::plan::load(Path::new("plans/game.ron")).unwrap();
        let s = Sweep::parse("close_tme=S(1)..S(2):2").unwrap();
        assert!(
            s.check(&plan)
                .unwrap_err()
                .contains("did you mean close_time")
        );
        let s = Sweep::parse("close_time=Mm(1)..Mm(2):2").unwrap();
        let e = s.check(&plan).unwrap_err();
        assert!(e.contains("Time") && e.contains("Length"), "{e}");
        // game.ron never passes, so common.ron's pass params are unread.
        let s = Sweep::parse("pass_margin=Mm(1)..Mm(2):2").unwrap();
        let e = s.check(&plan).unwrap_err();
        assert!(e.contains("nothing in the plan reads `pass_margin`"), "{e}");
        assert!(
            Sweep::parse("close_time=S(1)..S(2):2")
                .unwrap()
                .check(&plan)
                .is_ok()
        );
    }

    #[test]
    fn two_sweeps_make_a_grid_and_rows_rank_by_win_rate() {
        let a = Sweep::parse("a=1..2:2").unwrap();
        let b = Sweep::parse("b=S(1)..S(3):3").unwrap();
        let g = grid(&[a, b]);
        assert_eq!(g.len(), 6);
        assert_eq!(
            g[5],
            vec![
                ("a".into(), Quantity::Count(2.0)),
                ("b".into(), Quantity::S(3.0))
            ]
        );
        let row = |name: &str, rate: f64| Row {
            values: name.into(),
            summary: Summary {
                win_rate: rate,
                ..Summary::default()
            },
        };
        let ranked = rank(vec![row("low", 0.1), row("high", 0.9), row("mid", 0.5)]);
        let names: Vec<_> = ranked.iter().map(|r| r.values.as_str()).collect();
        assert_eq!(names, ["high", "mid", "low"]);
    }
}
