//! Operator commands typed on standard input during a live run.
//!
//! As the original's console: `stop`, `play`, `kickoff us|them`,
//! `penalty us|them`, `switch`, `log debug|info|warning|error` (a
//! comma-separated list, as `-l`), `help`; Ctrl-D (end of input) or `quit`
//! ends the run (through [`crate::shutdown`], which brakes the robots
//! first). A thread reads the lines; the `Ingest` stage turns them into
//! messages, so a command takes effect on the next tick. Game-state changes
//! go through the same guard as the console's buttons
//! ([`super::control::allowed`]): `switch` during play is refused.

use bevy_app::{App, Plugin, PreUpdate};
use bevy_ecs::prelude::*;
use crossbeam_channel::{Receiver, TryRecvError};
use tracing::Level;

use super::control::{Control, allowed};
use super::frames::SwitchSides;
use super::game_state::{GameState, SetGameState, StateSource, Team};
use crate::schedule::ControlSystems;
use crate::shutdown::{StopReason, StopSwitch};

/// What a line asks for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OperatorCommand {
    /// Set the game state.
    Set(GameState),
    /// Change ends.
    Switch,
    /// Show these log levels.
    Log(Vec<Level>),
    /// List the commands.
    Help,
    /// End the run.
    Quit,
}

/// The commands, for `help`.
pub const HELP: &str = "commands: stop, play, kickoff us|them, penalty us|them, switch, \
                        log debug,info,warning,error, help, quit (or Ctrl-D)";

/// Read one line; `Ok(None)` for an empty one.
pub fn parse(line: &str) -> Result<Option<OperatorCommand>, String> {
    let words: Vec<String> = line
        .split_whitespace()
        .map(str::to_ascii_lowercase)
        .collect();
    let team = |w: Option<&String>| match w.map(String::as_str) {
        Some("us") => Ok(Team::Us),
        Some("them") => Ok(Team::Them),
        _ => Err(format!("`{}` needs `us` or `them`", words[0])),
    };
    let Some(first) = words.first() else {
        return Ok(None);
    };
    let cmd = match first.as_str() {
        "stop" => OperatorCommand::Set(GameState::Stopped),
        "play" | "normal" => OperatorCommand::Set(GameState::Normal),
        "kickoff" => OperatorCommand::Set(GameState::Kickoff(team(words.get(1))?)),
        "penalty" => OperatorCommand::Set(GameState::Penalty(team(words.get(1))?)),
        "switch" => OperatorCommand::Switch,
        "help" | "?" => OperatorCommand::Help,
        "quit" | "exit" => OperatorCommand::Quit,
        "log" => {
            let list = words
                .get(1)
                .ok_or("`log` needs levels, e.g. `log info,warning,error`")?;
            let levels = list
                .split(',')
                .map(|l| match l {
                    "debug" => Ok(Level::DEBUG),
                    "info" => Ok(Level::INFO),
                    "warning" | "warn" => Ok(Level::WARN),
                    "error" => Ok(Level::ERROR),
                    other => Err(format!(
                        "`{other}` is no log level (debug, info, warning, error)"
                    )),
                })
                .collect::<Result<Vec<_>, _>>()?;
            OperatorCommand::Log(levels)
        }
        other => {
            const NAMES: [&str; 8] = [
                "stop", "play", "kickoff", "penalty", "switch", "log", "help", "quit",
            ];
            let hint = crate::suggest::nearest(other, &NAMES)
                .map(|n| format!("; did you mean {n}?"))
                .unwrap_or_default();
            return Err(format!("unknown command `{other}`{hint} ({HELP})"));
        }
    };
    if words.len() > 2
        || (words.len() == 2 && !matches!(first.as_str(), "kickoff" | "penalty" | "log"))
    {
        return Err(format!("too many words for `{first}`"));
    }
    Ok(Some(cmd))
}

/// Lines from the operator, or `None` when the input ended.
#[derive(Resource)]
pub struct OperatorInput(pub Receiver<Option<String>>);

/// Reads standard input on a thread and applies the commands each tick.
#[derive(Debug, Clone, Copy, Default)]
pub struct OperatorPlugin;

impl Plugin for OperatorPlugin {
    fn build(&self, app: &mut App) {
        let (tx, rx) = crossbeam_channel::unbounded();
        std::thread::spawn(move || {
            let stdin = std::io::stdin();
            let mut line = String::new();
            loop {
                line.clear();
                match stdin.read_line(&mut line) {
                    Ok(0) | Err(_) => {
                        let _ = tx.send(None);
                        return;
                    }
                    Ok(_) => {
                        if tx.send(Some(line.clone())).is_err() {
                            return;
                        }
                    }
                }
            }
        });
        app.insert_resource(OperatorInput(rx)).add_systems(
            PreUpdate,
            apply_operator_commands
                .in_set(OperatorSystems::Commands)
                .in_set(ControlSystems::Ingest),
        );
    }
}

/// The operator input's systems, for other plugins to order against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, SystemSet)]
pub enum OperatorSystems {
    /// Ingest: typed commands into game-state and side-switch messages.
    Commands,
}

/// Turn the operator's lines into messages (and log changes, and the stop).
pub fn apply_operator_commands(
    input: Res<OperatorInput>,
    state: Res<GameState>,
    stop: Res<StopSwitch>,
    mut states: MessageWriter<SetGameState>,
    mut switches: MessageWriter<SwitchSides>,
) {
    // Commands read in one tick are checked against the state they lead to.
    let mut now = *state;
    loop {
        let line = match input.0.try_recv() {
            Ok(Some(line)) => line,
            Ok(None) | Err(TryRecvError::Disconnected) => {
                stop.request(StopReason::InputEnded);
                return;
            }
            Err(TryRecvError::Empty) => return,
        };
        let command = parse(&line);
        let control = match &command {
            Ok(Some(OperatorCommand::Set(s))) => Some(Control::Set(*s)),
            Ok(Some(OperatorCommand::Switch)) => Some(Control::Switch),
            _ => None,
        };
        if let Some(c) = control
            && let Err(refused) = allowed(now, c)
        {
            println!("{}: {refused}", line.trim());
            continue;
        }
        match command {
            Ok(Some(OperatorCommand::Set(s))) => {
                now = s;
                states.write(SetGameState(s, StateSource::Operator));
            }
            Ok(Some(OperatorCommand::Switch)) => {
                switches.write(SwitchSides);
            }
            Ok(Some(OperatorCommand::Log(levels))) => {
                crate::logging::set_levels(&levels);
                let names: Vec<String> = levels
                    .iter()
                    .map(|l| l.as_str().to_ascii_lowercase())
                    .collect();
                println!("showing log levels {}", names.join(", "));
            }
            Ok(Some(OperatorCommand::Help)) => println!("{HELP}"),
            Ok(Some(OperatorCommand::Quit)) => stop.request(StopReason::Quit),
            Ok(None) => {}
            Err(why) => println!("{}", crate::suggest::clip_quoted(&why)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_originals_commands() {
        assert_eq!(
            parse("stop"),
            Ok(Some(OperatorCommand::Set(GameState::Stopped)))
        );
        assert_eq!(
            parse(" PLAY "),
            Ok(Some(OperatorCommand::Set(GameState::Normal)))
        );
        assert_eq!(
            parse("kickoff us"),
            Ok(Some(OperatorCommand::Set(GameState::Kickoff(Team::Us))))
        );
        assert_eq!(
            parse("penalty them"),
            Ok(Some(OperatorCommand::Set(GameState::Penalty(Team::Them))))
        );
        assert_eq!(parse("switch"), Ok(Some(OperatorCommand::Switch)));
        assert_eq!(
            parse("log debug,error"),
            Ok(Some(OperatorCommand::Log(vec![Level::DEBUG, Level::ERROR])))
        );
        assert_eq!(parse(""), Ok(None));
        assert_eq!(parse("quit"), Ok(Some(OperatorCommand::Quit)));
    }

    #[test]
    fn junk_is_explained() {
        assert!(parse("kickoff").unwrap_err().contains("us` or `them"));
        assert!(
            parse("kickof us")
                .unwrap_err()
                .contains("did you mean kickoff")
        );
        assert!(parse("log loud").unwrap_err().contains("no log level"));
        assert!(parse("stop now").unwrap_err().contains("too many"));
    }
}
