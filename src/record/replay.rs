//! Replaying a recording through a plan: the recorded detections and game-state changes fed tick by tick through the match's own world model and planner, and each decision compared with the recorded one.
//!
//! Why it works as it does: the planner's decisions are a function of what
//! the app takes in (detections, changes of state, switches of ends), of
//! the match clock, and of one fact about the links (whether the robots
//! run the extensions); nothing the radio hears back reaches it. So the
//! replay app is the match's app ([`crate::app::add_match_plugins`]) with
//! radios that go nowhere, its clock set by hand to each recorded tick to
//! the nanosecond, and the tick's recorded inputs written before its
//! update. With the recorded plan and the same build it decides exactly
//! what the match did; with another plan, every decision that differs is
//! a [`Difference`].
//!
//! The replay is open loop, as ER-Force's log replay is: the robots move
//! as they did in the match, whatever the new plan would have sent them.
//! A difference says what the plan would have decided at that moment, not
//! what would have happened after.

use std::time::Duration;

use bevy_app::App;
use bevy_ecs::prelude::*;
use bevy_time::{Time, TimeUpdateStrategy};

use super::channels::{DecisionMsg, GameStateMsg};
use super::read::{Reading, Tick};
use super::systems::NewDecisions;
use crate::comms::{Endpoint, Inbound, Link, LinkConfig, Radio, Radios};
use crate::plan::decision::{DecisionClock, LastDecision};
use crate::plan::reload::ActivePlan;
use crate::protocol::Address;
use crate::world::{
    Controlled, GameState, Pitch, SetGameState, Side, StateSource, SwitchSides, TeamColor,
    WorldParams,
};

/// Why a recording cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// Its metadata does not say what replay needs.
    #[error("its {key} ({value:?}) is not {wanted}")]
    Meta {
        /// The `crab` metadata key.
        key: &'static str,
        /// What it says.
        value: String,
        /// What it should be.
        wanted: &'static str,
    },
    /// Its pitch or world parameters do not read.
    #[error(transparent)]
    World(#[from] crate::world::WorldError),
    /// A game-state message replay cannot take.
    #[error("game-state message at {tick:.3} s: {reason}")]
    State {
        /// Its tick, s.
        tick: f64,
        /// Why.
        reason: String,
    },
}

/// A recorded decision, or the replayed one: what a robot chose.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Choice {
    /// The goal.
    pub goal: String,
    /// The action, if one applied.
    pub action: Option<String>,
    /// The instructions, in the text syntax.
    pub instructions: String,
}

impl Choice {
    fn of(d: &DecisionMsg) -> Choice {
        Choice {
            goal: d.goal.clone(),
            action: d.action.clone(),
            instructions: d.instructions.clone(),
        }
    }
}

impl std::fmt::Display for Choice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}/{} ({})",
            self.goal,
            self.action.as_deref().unwrap_or("no action"),
            self.instructions
        )
    }
}

/// A decision the replay made differently from the match, or made when
/// the match made none (or the other way round).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Difference {
    /// The tick, s.
    pub t: f64,
    /// `1` or `2`.
    pub robot: String,
    /// What the match decided (none: it made no decision then).
    pub recorded: Option<Choice>,
    /// What the replay decided (none: it made no decision then).
    pub replayed: Option<Choice>,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let show =
            |c: &Option<Choice>| c.as_ref().map_or("(no decision)".into(), |c| c.to_string());
        write!(
            f,
            "{:8.2} s  robot {}  recorded {}  now {}",
            self.t,
            self.robot,
            show(&self.recorded),
            show(&self.replayed)
        )
    }
}

/// The differences between the decisions one tick made in the match and
/// in the replay, robot by robot.
pub fn compare(t: f64, recorded: &[DecisionMsg], replayed: &[DecisionMsg]) -> Vec<Difference> {
    let mut robots: Vec<&str> = recorded
        .iter()
        .chain(replayed)
        .map(|d| d.robot.as_str())
        .collect();
    robots.sort_unstable();
    robots.dedup();
    robots
        .into_iter()
        .filter_map(|robot| {
            let find = |ds: &[DecisionMsg]| ds.iter().find(|d| d.robot == robot).map(Choice::of);
            let (recorded, replayed) = (find(recorded), find(replayed));
            (recorded != replayed).then(|| Difference {
                t,
                robot: robot.to_string(),
                recorded,
                replayed,
            })
        })
        .collect()
}

/// A radio that goes nowhere: replay sends nothing, and hears nothing.
struct Nowhere;

impl Endpoint for Nowhere {
    fn write(&mut self, _line: Vec<u8>) {}
    fn read(&mut self) -> Option<Inbound> {
        None
    }
}

/// The game state named in the operator's words (`kickoff us`), as the
/// operator's own parser reads them.
pub fn state_named(words: &str) -> Option<GameState> {
    use crate::world::operator::{OperatorCommand, parse};
    match parse(words) {
        Ok(Some(OperatorCommand::Set(state))) => Some(state),
        _ => None,
    }
}

/// What one replayed tick decided, beside the recorded decisions.
#[derive(Debug, Clone, PartialEq)]
pub struct Stepped {
    /// The tick, s.
    pub t: f64,
    /// What the match decided.
    pub recorded: Vec<DecisionMsg>,
    /// What the replay decided.
    pub replayed: Vec<DecisionMsg>,
}

/// A recording being replayed.
pub struct Replay {
    app: App,
    ticks: std::vec::IntoIter<Tick>,
    new: NewDecisions,
}

impl Replay {
    /// The replay of `reading` through `plan`: the match's app, on the
    /// recording's pitch and world parameters, our colour and side.
    pub fn new(reading: Reading, plan: ActivePlan) -> Result<Replay, ReplayError> {
        let meta = |key: &'static str| reading.crab(key).unwrap_or_default().to_string();
        let color = match meta("ours").as_str() {
            "blue" => TeamColor::Blue,
            "yellow" => TeamColor::Yellow,
            other => {
                return Err(ReplayError::Meta {
                    key: "ours",
                    value: other.into(),
                    wanted: "blue or yellow",
                });
            }
        };
        let goal = Side::named(&meta("our_goal")).ok_or_else(|| ReplayError::Meta {
            key: "our_goal",
            value: meta("our_goal"),
            wanted: "left or right",
        })?;
        let pitch = Pitch::parse(&meta("pitch"), "the recording's pitch")?;
        let params = WorldParams::parse(&meta("world"), "the recording's world parameters")?;
        let extensions = meta("extensions") == "true";
        let mut radios = Radios::default();
        for (k, address) in [Address::Defender, Address::Attacker]
            .into_iter()
            .enumerate()
        {
            let config = LinkConfig {
                extensions,
                ..LinkConfig::default()
            };
            let link = Link::new(address, config, k as u64);
            radios
                .0
                .insert(address, Radio::new(link, Box::new(Nowhere)));
        }
        let mut app = crate::app::headless_app(Duration::ZERO);
        crate::app::add_match_plugins(
            &mut app,
            crate::app::MatchSetup {
                params,
                radios,
                plan: Some(plan),
                ..crate::app::MatchSetup::new(color, goal, pitch)
            },
        );
        // A simulated match's app ran once at time 0 before its recording
        // began; a live one's first recorded tick is that update.
        if reading.ticks.first().is_some_and(|t| t.ns > 0) {
            app.update();
        }
        Ok(Replay {
            app,
            ticks: reading.ticks.into_iter(),
            new: NewDecisions::default(),
        })
    }

    /// The app, to add the console to or to look into.
    pub fn app_mut(&mut self) -> &mut App {
        &mut self.app
    }

    /// Replay the next tick; `None` at the end of the recording.
    pub fn step(&mut self) -> Option<Result<Stepped, ReplayError>> {
        let tick = self.ticks.next()?;
        Some(self.run(tick))
    }

    fn run(&mut self, tick: Tick) -> Result<Stepped, ReplayError> {
        let world = self.app.world_mut();
        let elapsed = world.resource::<Time>().elapsed();
        let step = Duration::from_nanos(tick.ns).saturating_sub(elapsed);
        world.insert_resource(TimeUpdateStrategy::ManualDuration(step));
        for d in tick.detections {
            world.write_message(d);
        }
        for s in &tick.states {
            if let Some(m) = state_message(s)? {
                match m {
                    Input::State(m) => {
                        world.write_message(m);
                    }
                    Input::Switch => {
                        world.write_message(SwitchSides);
                    }
                }
            }
        }
        self.app.update();
        let world = self.app.world_mut();
        let t = world.resource::<Time>().elapsed_secs_f64();
        let mut q = world.query::<(&Controlled, &LastDecision, &DecisionClock)>();
        let replayed = self.new.take(t, q.iter(world));
        Ok(Stepped {
            t,
            recorded: tick.decisions,
            replayed,
        })
    }
}

enum Input {
    State(SetGameState),
    Switch,
}

/// What the app is told for a recorded game-state message: a change asked
/// for (the start's state too), a switch of ends, or nothing (a restart
/// that ended when the ball moved, which the world model sees for itself).
fn state_message(s: &GameStateMsg) -> Result<Option<Input>, ReplayError> {
    let bad = |reason: String| ReplayError::State {
        tick: s.tick,
        reason,
    };
    if s.by == "switch" {
        return Ok(Some(Input::Switch));
    }
    // The start's state is set as the operator sets one.
    let by = if s.by == "start" { "operator" } else { &s.by };
    let source = StateSource::named(by).ok_or_else(|| bad(format!("unknown source {:?}", s.by)))?;
    if source == StateSource::BallMoved {
        return Ok(None);
    }
    let state = state_named(&s.to).ok_or_else(|| bad(format!("unknown state {:?}", s.to)))?;
    Ok(Some(Input::State(SetGameState(state, source))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Team;

    fn decision(robot: &str, goal: &str, action: &str) -> DecisionMsg {
        DecisionMsg {
            tick: 1.0,
            robot: robot.into(),
            departure: None,
            role: "defender".into(),
            goal: goal.into(),
            rule: 1,
            rule_file: "plans/game.ron".into(),
            rule_line: 3,
            considered: vec![],
            action: Some(action.into()),
            instructions: "BRAKE 10".into(),
            next_at: 1.2,
        }
    }

    #[test]
    fn the_same_choice_is_no_difference_and_a_missing_one_is() {
        let a = decision("1", "Defend", "Wiggle");
        assert!(compare(1.0, std::slice::from_ref(&a), std::slice::from_ref(&a)).is_empty());
        // Only what was chosen counts, not when the next decision is due.
        let later = DecisionMsg {
            next_at: 9.0,
            ..a.clone()
        };
        assert!(compare(1.0, std::slice::from_ref(&a), &[later]).is_empty());
        let b = decision("1", "Intercept", "InterceptBall");
        let d = compare(1.0, std::slice::from_ref(&a), &[b]);
        assert_eq!(d.len(), 1);
        assert_eq!(d[0].recorded.as_ref().unwrap().goal, "Defend");
        assert_eq!(d[0].replayed.as_ref().unwrap().goal, "Intercept");
        let d = compare(1.0, &[], &[decision("2", "GetBall", "MoveToCatchPoint")]);
        assert_eq!((d[0].robot.as_str(), d[0].recorded.is_none()), ("2", true));
        assert!(d[0].to_string().contains("(no decision)"), "{}", d[0]);
    }

    #[test]
    fn every_state_reads_back_from_its_words() {
        for s in [
            GameState::Stopped,
            GameState::Normal,
            GameState::Kickoff(Team::Us),
            GameState::Penalty(Team::Them),
        ] {
            assert_eq!(
                state_named(crate::console::snapshot::state_words(s)),
                Some(s)
            );
        }
        assert_eq!(state_named("half time"), None);
    }
}
