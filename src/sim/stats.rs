//! What a simulated match counts: goals and what each came from, kicks, shots, saves and possession.
//!
//! A `Match` (game.rs) counts as it plays; `Summary` (summary.rs) folds
//! many matches' counts into one row. Each goal is also kept whole
//! ([`GoalRecord`]: its time, the team credited, the last touch), so an
//! own goal can be found in a match's recording by its time.

use serde::Serialize;

use super::referee::index;
use super::touches::{GoalwardTouch, mark_followed};
use crate::world::{PlateColor, TeamColor};

/// What a match has counted so far, per team (index by colour: blue 0,
/// yellow 1).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct MatchStats {
    /// Goals scored.
    pub goals: [u32; 2],
    /// Kicks that sent the ball off.
    pub kicks: [u32; 2],
    /// Of those, the kicks at the other team's goal: the ball's line, as
    /// it left, met the goal mouth.
    pub shots: [u32; 2],
    /// Balls coming at the team's goal stopped or turned by its defender.
    pub saves: [u32; 2],
    /// Goals scored into the team's own goal (last touch theirs).
    pub own_goals: [u32; 2],
    /// Of those, the ones its defender touched last.
    pub own_goals_by_defender: [u32; 2],
    /// Of those, the ones already going in as the team's last touch
    /// began (a shot or a push of the other team's, turned but not
    /// stopped).
    pub own_goals_going_in: [u32; 2],
    /// What each team's goals came from.
    pub sources: [GoalSources; 2],
    /// Every goal in the order scored: when, by whom, from what.
    pub goal_log: Vec<GoalRecord>,
    /// Every touch that turned the ball onto a line into the toucher's
    /// own goal, near it, in the order they came (touches.rs).
    pub goalward_touches: Vec<GoalwardTouch>,
    /// Seconds the team last touched the ball.
    pub possession_s: [f64; 2],
    /// Wall-clock seconds spent in the team's control ticks.
    pub control_s: [f64; 2],
    /// Control ticks run.
    pub ticks: u64,
}

/// What a team's goals came from, by the last touch before the ball went in.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct GoalSources {
    /// A kick of the scoring team.
    pub shot: u32,
    /// A scoring robot's touch that was not a kick (a push or a bounce).
    pub deflection: u32,
    /// The other team's touch: their own goal.
    pub own_goal: u32,
    /// Nobody touched the ball since it was put in play.
    pub untouched: u32,
}

/// What one goal came from, by the last touch before the ball went in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalSource {
    /// A kick of the scoring team.
    Shot,
    /// A scoring robot's touch that was not a kick.
    Deflection,
    /// The conceding team's touch.
    OwnGoal,
    /// Nobody touched the ball since it was put in play.
    Untouched,
}

/// One goal, as the simulator saw it go in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GoalRecord {
    /// Match time, s (the clock of `crab replay` and a recording's ticks).
    pub t: f64,
    /// The team credited.
    pub scorer: TeamColor,
    /// What it came from.
    pub source: GoalSource,
    /// The robot that touched the ball last, by team and plate.
    pub last_touch: Option<(TeamColor, PlateColor)>,
    /// For an own goal: whether the ball was already going in as that
    /// last touch began.
    pub going_in: bool,
}

impl MatchStats {
    /// Count `goal`, scored into `conceding`'s goal: the scorer's goals
    /// and their sources, and for an own goal the conceding team's own
    /// goals (`by_defender`: its defender touched the ball last); the goal
    /// itself goes on the log.
    pub fn count_goal(&mut self, goal: GoalRecord, conceding: TeamColor, by_defender: bool) {
        let (s, c) = (index(goal.scorer), index(conceding));
        self.goals[s] += 1;
        self.sources[s].count(goal.source);
        if goal.source == GoalSource::OwnGoal {
            self.own_goals[c] += 1;
            self.own_goals_by_defender[c] += u32::from(by_defender);
            self.own_goals_going_in[c] += u32::from(goal.going_in);
            mark_followed(&mut self.goalward_touches, conceding, goal.t);
        }
        self.goal_log.push(goal);
    }
}

impl GoalSources {
    /// One more goal from `source`.
    pub fn count(&mut self, source: GoalSource) {
        match source {
            GoalSource::Shot => self.shot += 1,
            GoalSource::Deflection => self.deflection += 1,
            GoalSource::OwnGoal => self.own_goal += 1,
            GoalSource::Untouched => self.untouched += 1,
        }
    }
}

impl GoalSource {
    /// Its name in the report: `shot`, `deflection`, `own goal`, `untouched`.
    pub fn name(self) -> &'static str {
        match self {
            GoalSource::Shot => "shot",
            GoalSource::Deflection => "deflection",
            GoalSource::OwnGoal => "own goal",
            GoalSource::Untouched => "untouched",
        }
    }
}

/// `goals` as one line each: `437.2 s yellow, own goal (last touch blue
/// pink, going in already)`, the form a recording's `result` metadata
/// keeps them in (`crab replay --info` prints it).
pub fn goal_lines(goals: &[GoalRecord]) -> String {
    let lower = |c: &dyn std::fmt::Debug| format!("{c:?}").to_lowercase();
    goals
        .iter()
        .map(|g| {
            let touch = match g.last_touch {
                Some((team, plate)) => format!(" (last touch {} {}", lower(&team), lower(&plate)),
                None => " (nobody touched it".to_string(),
            };
            let going = if g.going_in { ", going in already" } else { "" };
            format!(
                "{:.1} s {}, {}{touch}{going})\n",
                g.t,
                lower(&g.scorer),
                g.source.name()
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goals_read_one_a_line() {
        let goals = [
            GoalRecord {
                t: 22.06,
                scorer: TeamColor::Blue,
                source: GoalSource::Shot,
                last_touch: Some((TeamColor::Blue, PlateColor::Pink)),
                going_in: false,
            },
            GoalRecord {
                t: 437.2,
                scorer: TeamColor::Yellow,
                source: GoalSource::OwnGoal,
                last_touch: Some((TeamColor::Blue, PlateColor::Green)),
                going_in: true,
            },
            GoalRecord {
                t: 500.0,
                scorer: TeamColor::Yellow,
                source: GoalSource::Untouched,
                last_touch: None,
                going_in: false,
            },
        ];
        assert_eq!(
            goal_lines(&goals),
            "22.1 s blue, shot (last touch blue pink)\n\
             437.2 s yellow, own goal (last touch blue green, going in already)\n\
             500.0 s yellow, untouched (nobody touched it)\n"
        );
        assert_eq!(goal_lines(&[]), "");
    }
}
