//! What the console may ask for, and when: the game-state buttons are
//! enabled only where the world's guard ([`crate::world::control`]) allows
//! them, the same guard the operator's terminal commands go through.

use serde::Deserialize;

use crate::world::GameState;
use crate::world::operator::{OperatorCommand, parse};

/// A request's body: `{"command": "kickoff us"}`, in the operator's words.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// The command.
    pub command: String,
}

pub use crate::world::control::{Control, name};

/// Why a request was refused, with its HTTP status.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refusal {
    /// 400 (not a command) or 409 (not now).
    pub status: u16,
    /// What to tell the operator.
    pub reason: String,
}

/// The console's buttons, in the page's order: label, command, key.
pub const BUTTONS: [(&str, &str, char); 7] = [
    ("Stop", "stop", 's'),
    ("Normal play", "play", 'n'),
    ("Kickoff us", "kickoff us", 'k'),
    ("Kickoff them", "kickoff them", 'j'),
    ("Penalty us", "penalty us", 'p'),
    ("Penalty them", "penalty them", 'o'),
    ("Switch sides", "switch", 'w'),
];

/// Read a command the console may give.
pub fn read(command: &str) -> Result<Control, Refusal> {
    let bad = |reason: String| Refusal {
        status: 400,
        reason,
    };
    match parse(command) {
        Ok(Some(OperatorCommand::Set(s))) => Ok(Control::Set(s)),
        Ok(Some(OperatorCommand::Switch)) => Ok(Control::Switch),
        Ok(Some(_)) | Ok(None) => Err(bad(format!(
            "`{}` is not a game command: use stop, play, kickoff us|them, penalty us|them or switch",
            command.trim()
        ))),
        Err(why) => Err(bad(why)),
    }
}

/// Whether `control` makes sense in `state`: the world's one guard
/// ([`crate::world::control::allowed`]), refused with 409.
pub fn allowed(state: GameState, control: Control) -> Result<(), Refusal> {
    crate::world::control::allowed(state, control).map_err(|e| Refusal {
        status: 409,
        reason: e.to_string(),
    })
}

/// Which buttons are enabled in `state`, in [`BUTTONS`] order.
pub fn enabled(state: GameState) -> [bool; 7] {
    BUTTONS.map(|(_, command, _)| read(command).is_ok_and(|c| allowed(state, c).is_ok()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Team;

    #[test]
    fn commands_are_the_operators_words() {
        assert_eq!(
            read("kickoff us"),
            Ok(Control::Set(GameState::Kickoff(Team::Us)))
        );
        assert_eq!(read(" SWITCH "), Ok(Control::Switch));
        assert_eq!(read("quit").unwrap_err().status, 400, "not from a browser");
        assert_eq!(read("").unwrap_err().status, 400);
        let e = read("kickof us").unwrap_err();
        assert!(e.reason.contains("kickoff"), "{e:?}");
    }

    #[test]
    fn buttons_are_enabled_only_where_they_make_sense() {
        assert_eq!(
            enabled(GameState::Stopped),
            [true, true, true, true, true, true, true]
        );
        assert_eq!(
            enabled(GameState::Normal),
            [true, false, false, false, false, false, false]
        );
        assert_eq!(
            enabled(GameState::Kickoff(Team::Us)),
            [true, true, false, false, false, false, false]
        );
        let e = allowed(GameState::Normal, Control::Switch).unwrap_err();
        assert_eq!(e.status, 409);
        assert!(e.reason.contains("stop first"), "{e:?}");
    }
}
