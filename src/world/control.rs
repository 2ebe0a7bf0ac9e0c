//! The one guard on the game-state changes an operator asks for, from the terminal or the console.
//!
//! As the SSL game controller guards its commands: a restart is set up from
//! Stopped, play starts from Stopped or a restart, ends are changed while
//! stopped, and Stop is always allowed. The referee of the simulator sets
//! states directly; only people go through this.

use super::game_state::{GameState, Team};

/// What an operator can change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Set the game state.
    Set(GameState),
    /// Change ends.
    Switch,
}

/// Why a change is refused now.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("not while the game is {}: stop first", name(*.state))]
pub struct NotNow {
    /// The state the game is in.
    pub state: GameState,
}

/// Whether `control` makes sense in `state`.
pub fn allowed(state: GameState, control: Control) -> Result<(), NotNow> {
    let ok = match control {
        Control::Set(GameState::Stopped) => true,
        Control::Set(GameState::Normal) => state != GameState::Normal,
        Control::Set(GameState::Kickoff(_) | GameState::Penalty(_)) => state == GameState::Stopped,
        Control::Switch => state == GameState::Stopped,
    };
    if ok { Ok(()) } else { Err(NotNow { state }) }
}

/// A state as people read it.
pub fn name(state: GameState) -> &'static str {
    match state {
        GameState::Stopped => "stopped",
        GameState::Normal => "in normal play",
        GameState::Kickoff(Team::Us) => "in our kickoff",
        GameState::Kickoff(Team::Them) => "in their kickoff",
        GameState::Penalty(Team::Us) => "in our penalty",
        GameState::Penalty(Team::Them) => "in their penalty",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restarts_and_switches_only_from_stopped_and_stop_always() {
        use GameState::*;
        for state in [Stopped, Normal, Kickoff(Team::Us), Penalty(Team::Them)] {
            assert!(allowed(state, Control::Set(Stopped)).is_ok(), "{state:?}");
        }
        assert!(allowed(Stopped, Control::Switch).is_ok());
        assert!(allowed(Stopped, Control::Set(Kickoff(Team::Us))).is_ok());
        assert!(allowed(Kickoff(Team::Us), Control::Set(Normal)).is_ok());
        assert_eq!(
            allowed(Normal, Control::Switch),
            Err(NotNow { state: Normal })
        );
        assert!(allowed(Normal, Control::Set(Normal)).is_err());
        assert!(allowed(Normal, Control::Set(Penalty(Team::Us))).is_err());
        let e = allowed(Normal, Control::Switch).unwrap_err().to_string();
        assert_eq!(e, "not while the game is in normal play: stop first");
    }
}
