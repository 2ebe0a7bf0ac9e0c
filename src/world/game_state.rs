//! The game state: stopped, normal play, kickoff and penalty for either team.
//!
//! It starts `Stopped`; the operator sets it. A kickoff or penalty turns
//! into normal play by itself once the ball has moved `restart_moved` mm
//! from where it was when the state was set. Every change is logged.

use bevy_ecs::prelude::*;
use glam::DVec2;

/// Which team a restart is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Team {
    /// Our team.
    Us,
    /// The other team.
    Them,
}

/// The state of the game.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Resource)]
pub enum GameState {
    /// No play: robots hold still.
    #[default]
    Stopped,
    /// Normal play.
    Normal,
    /// A kickoff by one team.
    Kickoff(Team),
    /// A penalty by one team.
    Penalty(Team),
}

impl GameState {
    /// Whether the state ends once the ball moves.
    pub fn is_restart(self) -> bool {
        matches!(self, GameState::Kickoff(_) | GameState::Penalty(_))
    }
}

/// Who changes the game state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum StateSource {
    /// The operator at the terminal.
    #[default]
    Operator,
    /// The web console.
    Console,
    /// A referee (the simulator's).
    Referee,
    /// A restart that ended because the ball moved.
    BallMoved,
}

impl StateSource {
    /// Every source.
    pub const ALL: [StateSource; 4] = [
        StateSource::Operator,
        StateSource::Console,
        StateSource::Referee,
        StateSource::BallMoved,
    ];

    /// The source `name` names ([`StateSource::name`]).
    pub fn named(name: &str) -> Option<StateSource> {
        StateSource::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Its name in the recording.
    pub fn name(self) -> &'static str {
        match self {
            StateSource::Operator => "operator",
            StateSource::Console => "console",
            StateSource::Referee => "referee",
            StateSource::BallMoved => "ball moved",
        }
    }
}

/// A request to change the game state, and who asks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Message)]
pub struct SetGameState(pub GameState, pub StateSource);

impl SetGameState {
    /// The operator's request for `state`.
    pub fn operator(state: GameState) -> SetGameState {
        SetGameState(state, StateSource::Operator)
    }
}

/// A change of the game state that took effect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Message)]
pub struct GameStateChanged {
    /// The state before.
    pub from: GameState,
    /// The state now.
    pub to: GameState,
    /// Who changed it.
    pub by: StateSource,
}

/// Where the ball was when a restart began.
#[derive(Debug, Clone, Copy, PartialEq, Default, Resource)]
pub struct RestartSpot(pub Option<DVec2>);

/// The state after `current`, given the ball's position now and where it
/// was when the restart began.
pub fn after_ball_moved(
    current: GameState,
    spot: Option<DVec2>,
    ball: Option<DVec2>,
    moved: f64,
) -> GameState {
    match (current.is_restart(), spot, ball) {
        (true, Some(spot), Some(ball)) if (ball - spot).length() >= moved => GameState::Normal,
        _ => current,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restarts_end_once_the_ball_moves() {
        let k = GameState::Kickoff(Team::Us);
        let spot = Some(DVec2::ZERO);
        assert_eq!(
            after_ball_moved(k, spot, Some(DVec2::new(49.0, 0.0)), 50.0),
            k
        );
        assert_eq!(
            after_ball_moved(k, spot, Some(DVec2::new(30.0, 40.0)), 50.0),
            GameState::Normal
        );
        let p = GameState::Penalty(Team::Them);
        assert_eq!(
            after_ball_moved(p, spot, Some(DVec2::new(0.0, -60.0)), 50.0),
            GameState::Normal
        );
        assert_eq!(
            after_ball_moved(GameState::Stopped, spot, Some(DVec2::splat(900.0)), 50.0),
            GameState::Stopped
        );
        assert_eq!(
            after_ball_moved(k, None, Some(DVec2::splat(900.0)), 50.0),
            k,
            "no spot yet"
        );
        assert_eq!(GameState::default(), GameState::Stopped);
    }
}
