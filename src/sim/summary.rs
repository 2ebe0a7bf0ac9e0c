//! The figures of many matches from our side: results, win rate with its interval, goals and where they came from.
//!
//! [`Summary::of`] folds each match's [`MatchStats`] into one row; the win
//! rate's 95% interval is Wilson's score interval ([`wilson`]), which
//! behaves at 0 and 100% and for small counts, where the normal
//! approximation gives intervals outside 0-1. A draw counts as not won.

use serde::Serialize;

use super::referee::{index, other};
use super::stats::{GoalSource, GoalSources, MatchStats};
use crate::world::{PlateColor, TeamColor};

/// z for a two-sided 95% interval.
const Z95: f64 = 1.959_963_984_540_054;

/// Wilson's score interval for `k` successes in `n` trials at 95%, as
/// fractions; `(0, 1)` when there are no trials.
pub fn wilson(k: u32, n: u32) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (f64::from(k), f64::from(n));
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// Many matches from our side.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Summary {
    /// Matches played.
    pub matches: u32,
    /// Won.
    pub won: u32,
    /// Drawn.
    pub drawn: u32,
    /// Lost.
    pub lost: u32,
    /// The share won.
    pub win_rate: f64,
    /// Its 95% Wilson interval, `[low, high]`.
    pub win_rate_ci95: [f64; 2],
    /// Goals we scored.
    pub goals_for: u32,
    /// Goals we conceded.
    pub goals_against: u32,
    /// Goals we scored per match.
    pub goals_per_match: f64,
    /// Goals we conceded per match.
    pub conceded_per_match: f64,
    /// Goals we put into our own goal.
    pub own_goals: u32,
    /// Own goals per match.
    pub own_goals_per_match: f64,
    /// Of our own goals, those our defender touched last.
    pub own_goals_by_defender: u32,
    /// Of our own goals, those already going in as our robot's last touch
    /// began.
    pub own_goals_going_in: u32,
    /// Our kicks.
    pub kicks: u32,
    /// Of those, the kicks at their goal (the ball's line met the mouth).
    pub shots: u32,
    /// Balls at our goal our defender stopped or turned.
    pub saves: u32,
    /// The share of time we touched the ball last.
    pub possession: f64,
    /// What our goals came from.
    pub scored_from: GoalSources,
    /// What the goals we conceded came from.
    pub conceded_from: GoalSources,
    /// Mean wall-clock time of one of our control ticks, µs.
    pub decision_latency_us: f64,
}

impl Summary {
    /// Fold matches, each with our colour in it.
    pub fn of(rows: &[(MatchStats, TeamColor)]) -> Summary {
        let mut s = Summary::default();
        let (mut poss, mut control, mut ticks) = (0.0, 0.0, 0u64);
        for (m, c) in rows {
            let (u, t) = (index(*c), index(other(*c)));
            match m.goals[u].cmp(&m.goals[t]) {
                std::cmp::Ordering::Greater => s.won += 1,
                std::cmp::Ordering::Equal => s.drawn += 1,
                std::cmp::Ordering::Less => s.lost += 1,
            }
            s.goals_for += m.goals[u];
            s.goals_against += m.goals[t];
            s.kicks += m.kicks[u];
            s.shots += m.shots[u];
            s.saves += m.saves[u];
            s.own_goals += m.own_goals[u];
            s.own_goals_by_defender += m.own_goals_by_defender[u];
            s.own_goals_going_in += m.own_goals_going_in[u];
            add(&mut s.scored_from, m.sources[u]);
            add(&mut s.conceded_from, m.sources[t]);
            let total = m.possession_s[0] + m.possession_s[1];
            if total > 0.0 {
                poss += m.possession_s[u] / total;
            }
            control += m.control_s[u];
            ticks += m.ticks;
        }
        s.matches = rows.len() as u32;
        let n = f64::from(s.matches.max(1));
        s.win_rate = f64::from(s.won) / n;
        let (lo, hi) = wilson(s.won, s.matches);
        s.win_rate_ci95 = [lo, hi];
        s.goals_per_match = f64::from(s.goals_for) / n;
        s.conceded_per_match = f64::from(s.goals_against) / n;
        s.own_goals_per_match = f64::from(s.own_goals) / n;
        s.possession = poss / n;
        s.decision_latency_us = control / ticks.max(1) as f64 * 1e6;
        s
    }

    /// The win rate and its interval as text: `62% (52-71%)`.
    pub fn win_rate_text(&self) -> String {
        format!(
            "{:.0}% ({:.0}-{:.0}%)",
            self.win_rate * 100.0,
            self.win_rate_ci95[0] * 100.0,
            self.win_rate_ci95[1] * 100.0
        )
    }

    /// The table `crab sim` prints.
    pub fn table(&self, ours: TeamColor) -> String {
        let sources = |g: &GoalSources| {
            format!(
                "{} shot, {} deflection, {} own goal, {} untouched",
                g.shot, g.deflection, g.own_goal, g.untouched
            )
        };
        let rows = [
            ("our team", format!("{ours:?}").to_lowercase()),
            ("matches", self.matches.to_string()),
            (
                "won / drawn / lost",
                format!("{} / {} / {}", self.won, self.drawn, self.lost),
            ),
            ("win rate (95% Wilson)", self.win_rate_text()),
            (
                "goals for / against",
                format!("{} / {}", self.goals_for, self.goals_against),
            ),
            (
                "per match",
                format!(
                    "{:.2} / {:.2}",
                    self.goals_per_match, self.conceded_per_match
                ),
            ),
            ("our goals from", sources(&self.scored_from)),
            ("conceded from", sources(&self.conceded_from)),
            (
                "own goals",
                format!(
                    "{} ({:.2} per match, {} by our defender, {} going in already)",
                    self.own_goals,
                    self.own_goals_per_match,
                    self.own_goals_by_defender,
                    self.own_goals_going_in
                ),
            ),
            (
                "kicks",
                format!("{} ({} shots at their goal)", self.kicks, self.shots),
            ),
            ("saves by our defender", self.saves.to_string()),
            ("possession", format!("{:.0}%", self.possession * 100.0)),
            (
                "mean decision latency",
                format!("{:.1} us", self.decision_latency_us),
            ),
        ];
        rows.iter().map(|(k, v)| format!("{k:<28} {v}\n")).collect()
    }
}

/// Where our own goals were scored, for finding them in the matches'
/// recordings: `seed 21 at 437.2 s (attacker)`, one a line, the first
/// `most` of them, then how many more; `None` when there are none.
/// `matches` are (seed, the match's figures, our colour).
pub fn own_goal_list(
    matches: &[(u64, &MatchStats, TeamColor)],
    defender: PlateColor,
    most: usize,
) -> Option<String> {
    let ours: Vec<String> = matches
        .iter()
        .flat_map(|&(seed, m, us)| {
            m.goal_log
                .iter()
                .filter(move |g| g.source == GoalSource::OwnGoal && g.scorer != us)
                .map(move |g| {
                    let who = match g.last_touch {
                        Some((_, plate)) if plate == defender => "defender",
                        Some(_) => "attacker",
                        None => "nobody",
                    };
                    let going = if g.going_in { ", going in already" } else { "" };
                    format!("seed {seed} at {:.1} s ({who}{going})", g.t)
                })
        })
        .collect();
    if ours.is_empty() {
        return None;
    }
    let mut text: String = ours.iter().take(most).map(|l| format!("  {l}\n")).collect();
    if ours.len() > most {
        text += &format!(
            "  ... and {} more (--json lists every goal)\n",
            ours.len() - most
        );
    }
    Some(text)
}

fn add(to: &mut GoalSources, g: GoalSources) {
    to.shot += g.shot;
    to.deflection += g.deflection;
    to.own_goal += g.own_goal;
    to.untouched += g.untouched;
}

/// The median of `values` (0 for none).
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => 0.0,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_is_the_middle_value_or_the_mean_of_the_two() {
        assert_eq!(median(&[]), 0.0);
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
    }

    #[test]
    fn wilson_matches_published_values_and_stays_in_range() {
        // 8 of 10: 0.490 to 0.943 (Wilson 1927; Newcombe 1998, method 3).
        let (lo, hi) = wilson(8, 10);
        assert!(
            (lo - 0.4902).abs() < 1e-3 && (hi - 0.9433).abs() < 1e-3,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson(0, 20);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.1611).abs() < 1e-3, "{hi}");
        let (lo, hi) = wilson(20, 20);
        assert!(
            (lo - 0.8389).abs() < 1e-3 && (hi - 1.0).abs() < 1e-12,
            "{lo} {hi}"
        );
        assert_eq!(wilson(0, 0), (0.0, 1.0));
    }

    #[test]
    fn our_own_goals_are_listed_by_seed_and_time() {
        use super::super::stats::GoalRecord;
        let goal = |t, scorer, source, last_touch, going_in| GoalRecord {
            t,
            scorer,
            source,
            last_touch,
            going_in,
        };
        let (b, y) = (TeamColor::Blue, TeamColor::Yellow);
        let m = MatchStats {
            goal_log: vec![
                goal(
                    12.0,
                    b,
                    GoalSource::Shot,
                    Some((b, PlateColor::Pink)),
                    false,
                ),
                goal(
                    80.34,
                    y,
                    GoalSource::OwnGoal,
                    Some((b, PlateColor::Green)),
                    true,
                ),
                // Their own goal counts for us: not listed.
                goal(
                    90.0,
                    b,
                    GoalSource::OwnGoal,
                    Some((y, PlateColor::Green)),
                    false,
                ),
                goal(
                    400.0,
                    y,
                    GoalSource::OwnGoal,
                    Some((b, PlateColor::Pink)),
                    false,
                ),
            ],
            ..MatchStats::default()
        };
        let text = own_goal_list(&[(7, &m, b)], PlateColor::Green, 5).expect("two");
        assert_eq!(
            text,
            "  seed 7 at 80.3 s (defender, going in already)\n  seed 7 at 400.0 s (attacker)\n"
        );
        let short = own_goal_list(&[(7, &m, b), (8, &m, b)], PlateColor::Green, 3).unwrap();
        assert!(short.ends_with("  seed 8 at 80.3 s (defender, going in already)\n  ... and 1 more (--json lists every goal)\n"), "{short}");
        // From yellow's side the one own goal is blue's (at 90 s).
        let yellow = own_goal_list(&[(7, &m, y)], PlateColor::Green, 5).unwrap();
        assert_eq!(yellow, "  seed 7 at 90.0 s (defender)\n");
        assert_eq!(own_goal_list(&[], PlateColor::Green, 5), None);
    }

    #[test]
    fn a_summary_counts_from_our_side() {
        let scored = GoalSources {
            shot: 2,
            own_goal: 1,
            ..GoalSources::default()
        };
        let a = MatchStats {
            goals: [3, 1],
            own_goals: [0, 1],
            sources: [scored, GoalSources::default()],
            kicks: [7, 4],
            shots: [5, 1],
            ..MatchStats::default()
        };
        let b = MatchStats {
            goals: [0, 2],
            own_goals: [1, 0],
            own_goals_by_defender: [1, 0],
            own_goals_going_in: [1, 0],
            ..MatchStats::default()
        };
        let s = Summary::of(&[(a.clone(), TeamColor::Blue), (b, TeamColor::Blue)]);
        assert_eq!((s.won, s.drawn, s.lost), (1, 0, 1));
        assert_eq!((s.goals_for, s.goals_against, s.own_goals), (3, 3, 1));
        assert_eq!(s.scored_from.shot, 2);
        assert_eq!(s.own_goals_by_defender, 1);
        assert_eq!(s.goals_per_match, 1.5);
        // The same match seen from yellow is a loss.
        let y = Summary::of(&[(a, TeamColor::Yellow)]);
        assert_eq!((y.won, y.lost, y.goals_for), (0, 1, 1));
        assert_eq!((s.kicks, s.shots), (7, 5));
        let table = s.table(TeamColor::Blue);
        assert!(table.contains("win rate (95% Wilson)"));
        assert!(table.contains("7 (5 shots at their goal)"), "{table}");
        assert_eq!(s.own_goals_going_in, 1);
        assert!(
            table.contains("1 by our defender, 1 going in already"),
            "{table}"
        );
    }
}
