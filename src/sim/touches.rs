//! Touches that turn the ball at a team's own goal: the toucher's goal and action at the time, and whether an own goal followed.
//!
//! An own goal is rare (about one in eight matches), so reading them one
//! by one says little about which behaviour puts the ball in. A touch
//! that turns the ball onto a line into the toucher's own goal mouth,
//! near that goal, is the same event before luck decides whether it goes
//! in, and there are many more of them. A `Match` (game.rs) watches for
//! them after each physics step with [`TouchWatch`]; each is kept as a
//! [`GoalwardTouch`] with the goal and action the robot's last decision
//! chose (read from its team's control app), and a goal into the team's
//! own goal within [`FOLLOWED_S`] marks the touches before it.

use std::collections::BTreeMap;

use bevy_app::App;
use glam::DVec2;
use serde::Serialize;

use super::referee::crossing;

use crate::plan::decision::LastDecision;
use crate::protocol::Address;
use crate::world::{Controlled, TeamColor};

/// How near the toucher's own goal's centre the ball must be, mm.
pub const NEAR_GOAL: f64 = 900.0;

/// The slowest ball counted as sent anywhere, mm/s.
pub const MOVING: f64 = 60.0;

/// How far outside each post a line still counts as into the mouth, mm.
pub const POST_MARGIN: f64 = 30.0;

/// A robot's touches this close together are one touch, s.
pub const SAME_TOUCH_S: f64 = 0.5;

/// An own goal this soon after a touch follows it, s.
pub const FOLLOWED_S: f64 = 4.0;

/// One touch that turned the ball at the toucher's own goal.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GoalwardTouch {
    /// Match time, s (as a goal's).
    pub t: f64,
    /// The toucher's team.
    pub team: TeamColor,
    /// `defender` or `attacker`.
    pub role: &'static str,
    /// The goal and the action of the robot's last decision.
    pub goal: String,
    /// See `goal`.
    pub action: String,
    /// The ball's speed after the touch, mm/s.
    pub speed: f64,
    /// Whether an own goal followed within [`FOLLOWED_S`].
    pub own_goal: bool,
}

/// Whether a ball at `at` moving at `vel` (pitch frame, mm and mm/s) is
/// on a line into the goal mouth on the end line at `goal_x`, `half_mouth`
/// either side of the centre line: moving at least [`MOVING`], towards
/// it, and crossing it within the mouth (or [`POST_MARGIN`] outside).
pub fn into_mouth(at: DVec2, vel: DVec2, goal_x: f64, half_mouth: f64) -> bool {
    vel.length() >= MOVING
        && crossing(at, vel, goal_x).is_some_and(|y| y.abs() < half_mouth + POST_MARGIN)
}

/// What [`TouchWatch::watch`] needs of the step just taken.
#[derive(Debug, Clone, Copy)]
pub struct Step {
    /// Match time, s.
    pub t: f64,
    /// The ball, mm.
    pub at: DVec2,
    /// Its velocity after the step, mm/s.
    pub vel: DVec2,
}

/// The watcher's memory between physics steps.
#[derive(Debug, Clone, PartialEq)]
pub struct TouchWatch {
    before: DVec2,
    last: [f64; 4],
}

impl Default for TouchWatch {
    fn default() -> Self {
        TouchWatch {
            before: DVec2::ZERO,
            last: [f64::NEG_INFINITY; 4],
        }
    }
}

impl TouchWatch {
    /// The robots (slots) whose touch in this step turned the ball onto a
    /// line into their own goal: `own_goal_x(slot)` is the end line the
    /// slot's team defends and `touching(slot)` whether it touches the
    /// ball now (and does not hold it). A ball already on such a line
    /// before the step is not turned.
    pub fn watch(
        &mut self,
        step: Step,
        half_mouth: f64,
        own_goal_x: impl Fn(usize) -> f64,
        touching: impl Fn(usize) -> bool,
    ) -> Vec<usize> {
        let before = self.before;
        self.before = step.vel;
        let turned: Vec<usize> = (0..self.last.len())
            .filter(|&k| {
                let x = own_goal_x(k);
                step.t - self.last[k] > SAME_TOUCH_S
                    && step.at.distance(DVec2::new(x, 0.0)) < NEAR_GOAL
                    && into_mouth(step.at, step.vel, x, half_mouth)
                    && !into_mouth(step.at, before, x, half_mouth)
                    && touching(k)
            })
            .collect();
        for &k in &turned {
            self.last[k] = step.t;
        }
        turned
    }
}

impl GoalwardTouch {
    /// The touch in `step` by `team`'s robot `link`, with the goal and
    /// action its last decision in its team's `app` chose.
    pub fn of(step: Step, team: TeamColor, link: Address, app: &mut App) -> GoalwardTouch {
        let (goal, action) = doing(app, link);
        GoalwardTouch {
            t: step.t,
            team,
            role: link.name(),
            goal,
            action,
            speed: step.vel.length(),
            own_goal: false,
        }
    }
}

/// The goal and action of `link`'s last decision in `app`, `-` for none.
fn doing(app: &mut App, link: Address) -> (String, String) {
    let world = app.world_mut();
    let mut robots = world.query::<(&Controlled, &LastDecision)>();
    robots
        .iter(world)
        .find(|(c, _)| c.link == link)
        .and_then(|(_, d)| d.explanation.as_ref())
        .map_or(("-".into(), "-".into()), |e| {
            (e.goal.to_string(), e.action.unwrap_or("-").to_string())
        })
}

/// Mark `team`'s touches within [`FOLLOWED_S`] before an own goal of its
/// at `t`.
pub fn mark_followed(touches: &mut [GoalwardTouch], team: TeamColor, t: f64) {
    for touch in touches.iter_mut().rev() {
        if t - touch.t > FOLLOWED_S {
            break;
        }
        if touch.team == team {
            touch.own_goal = true;
        }
    }
}

/// Our touches of `matches` (each match's touches and our colour) by
/// role, goal and action under a header line: how many, and how many an
/// own goal followed, those first; `None` when there are none.
pub fn goalward_table(matches: &[(&[GoalwardTouch], TeamColor)]) -> Option<String> {
    let mut rows: BTreeMap<(&str, &str, &str), (u32, u32)> = BTreeMap::new();
    for (touches, us) in matches {
        for t in touches.iter().filter(|t| t.team == *us) {
            let row = rows
                .entry((t.role, t.goal.as_str(), t.action.as_str()))
                .or_default();
            row.0 += 1;
            row.1 += u32::from(t.own_goal);
        }
    }
    if rows.is_empty() {
        return None;
    }
    let mut rows: Vec<_> = rows.into_iter().collect();
    // Most followed first, then most touches; ties by name (the map's order).
    rows.sort_by_key(|&(_, (n, followed))| std::cmp::Reverse((followed, n)));
    let header = format!(
        "  {:<9} {:<10} {:<22} {:>5} own goal within {FOLLOWED_S} s\n",
        "robot", "goal", "action", "times"
    );
    Some(
        rows.iter()
            .map(|((role, goal, action), (n, followed))| {
                format!("  {role:<9} {goal:<10} {action:<22} {n:>5} {followed:>5}\n")
            })
            .fold(header, |text, row| text + &row),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_into_the_mouth_is_towards_the_goal_and_between_the_posts() {
        let at = DVec2::new(-1200.0, 0.0);
        assert!(into_mouth(at, DVec2::new(-300.0, 100.0), -1455.0, 250.0));
        // Away from it, too slow, or wide of the post.
        assert!(!into_mouth(at, DVec2::new(300.0, 0.0), -1455.0, 250.0));
        assert!(!into_mouth(at, DVec2::new(-50.0, 0.0), -1455.0, 250.0));
        assert!(!into_mouth(at, DVec2::new(-100.0, 150.0), -1455.0, 250.0));
        // Along the end line: never reaches it.
        assert!(!into_mouth(at, DVec2::new(0.0, 300.0), -1455.0, 250.0));
    }

    #[test]
    fn a_touch_that_turns_the_ball_in_counts_once_and_not_one_going_in_already() {
        let mut w = TouchWatch::default();
        let step = |t: f64, vel: DVec2| Step {
            t,
            at: DVec2::new(-1200.0, 100.0),
            vel,
        };
        let goal_x = |k: usize| if k < 2 { -1455.0 } else { 1455.0 };
        // Slot 1 touches a ball going across and turns it in.
        w.watch(step(1.0, DVec2::new(0.0, 200.0)), 250.0, goal_x, |_| true);
        assert_eq!(
            w.watch(step(1.005, DVec2::new(-400.0, 0.0)), 250.0, goal_x, |k| k
                == 1),
            vec![1]
        );
        // Turned away and in again at once: the same touch.
        w.watch(step(1.01, DVec2::new(400.0, 0.0)), 250.0, goal_x, |_| true);
        assert!(
            w.watch(step(1.2, DVec2::new(-400.0, 0.0)), 250.0, goal_x, |k| k
                == 1)
                .is_empty()
        );
        // Going in already: not turned, whoever touches it.
        assert!(
            w.watch(step(3.0, DVec2::new(-300.0, 0.0)), 250.0, goal_x, |_| true)
                .is_empty()
        );
        // Slot 2 defends the other end: a ball into this goal is not its own.
        w.watch(step(4.0, DVec2::new(0.0, 200.0)), 250.0, goal_x, |_| true);
        assert!(
            w.watch(step(4.005, DVec2::new(-400.0, 0.0)), 250.0, goal_x, |k| k
                == 2)
                .is_empty()
        );
    }

    #[test]
    fn an_own_goal_marks_its_teams_touches_of_the_last_seconds() {
        let touch = |t: f64, team: TeamColor| GoalwardTouch {
            t,
            team,
            role: "defender",
            goal: "ClearBall".into(),
            action: "ApproachFromGoalSide".into(),
            speed: 200.0,
            own_goal: false,
        };
        let mut list = vec![
            touch(10.0, TeamColor::Blue),
            touch(17.0, TeamColor::Blue),
            touch(18.0, TeamColor::Yellow),
        ];
        mark_followed(&mut list, TeamColor::Blue, 20.0);
        let marked: Vec<bool> = list.iter().map(|t| t.own_goal).collect();
        assert_eq!(marked, [false, true, false]);
        // The table: ours only, the row an own goal followed first.
        let mut attacker = touch(30.0, TeamColor::Blue);
        attacker.role = "attacker";
        (attacker.goal, attacker.action) = ("GetBall".into(), "MoveToCatchPoint".into());
        list.push(attacker.clone());
        list.push(attacker);
        let table = goalward_table(&[(&list, TeamColor::Blue)]).unwrap();
        let lines: Vec<Vec<&str>> = table
            .lines()
            .skip(1)
            .map(|l| l.split_whitespace().collect())
            .collect();
        assert_eq!(
            lines,
            [
                ["defender", "ClearBall", "ApproachFromGoalSide", "2", "1"],
                ["attacker", "GetBall", "MoveToCatchPoint", "2", "0"],
            ]
        );
        assert_eq!(
            goalward_table(&[(&list, TeamColor::Yellow)])
                .unwrap()
                .lines()
                .skip(1)
                .count(),
            1
        );
        assert!(table.starts_with("  robot "), "{table}");
        assert_eq!(goalward_table(&[(&[], TeamColor::Blue)]), None);
    }
}
