//! `crab packet explain`: a packet's ABI instructions and the low-level commands they become.
//!
//! Each instruction is listed with the commands the firmware compiles it to
//! (with the robot profile's durations), their buffer bytes, and whether
//! each is uninterruptible; NOPs included.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use serde::Serialize;

use crate::firmware::{RobotProfile, command};
use crate::protocol::{Message, ProtocolError, abi, packet, report};

/// Arguments of `crab packet explain`.
#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("input").required(true).args(["line", "hex"]))]
pub struct ExplainArgs {
    /// A packet line to a robot (a trailing CR LF or LF is ignored).
    #[arg(value_name = "LINE")]
    pub line: Option<String>,
    /// A bare payload as hex bytes instead of a packet line.
    #[arg(long, value_name = "HEX")]
    pub hex: Option<String>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The robot profile whose durations to use [default: the built-in Tractor Crab].
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
}

/// One low-level command, as explained.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct CommandRow {
    /// In the text form, e.g. `GRABBER_OPEN 600`.
    pub command: String,
    /// Whether new packets cannot replace it once started.
    pub uninterruptible: bool,
    /// Its bytes in the robot's command buffer, hex.
    pub bytes: String,
}

/// One ABI instruction and its commands.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct InstructionRow {
    /// In the text syntax.
    pub instruction: String,
    /// One of the four extension instructions past the spec's seven.
    pub extension: bool,
    /// Whether the profile's robot runs it; a robot without the extensions
    /// rejects the whole packet, and the PC refuses to send it.
    pub understood: bool,
    /// What the firmware runs for it (with the extensions enabled).
    pub commands: Vec<CommandRow>,
}

/// The whole explanation.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Explanation {
    /// The target, for a packet line.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<String>,
    /// The source, for a packet line.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// The instructions in order.
    pub instructions: Vec<InstructionRow>,
}

/// Explain a payload with a profile's durations.
pub fn explain_payload(
    payload: &[u8],
    profile: &RobotProfile,
) -> Result<Vec<InstructionRow>, ProtocolError> {
    Ok(abi::decode(payload)?
        .into_iter()
        .map(|instruction| InstructionRow {
            instruction: instruction.to_string(),
            extension: instruction.is_extension(),
            understood: profile.extensions || !instruction.is_extension(),
            commands: command::compile(instruction, profile)
                .iter()
                .map(|c| CommandRow {
                    command: c.to_string(),
                    uninterruptible: c.uninterruptible,
                    bytes: report::hex(&c.bytes()),
                })
                .collect(),
        })
        .collect())
}

/// Explain a packet line or a bare payload.
pub fn explain(args: &ExplainArgs, profile: &RobotProfile) -> Result<Explanation, String> {
    if let Some(hex) = &args.hex {
        let payload = report::parse_hex(hex).map_err(|e| e.to_string())?;
        let instructions = explain_payload(&payload, profile).map_err(|e| e.to_string())?;
        return Ok(Explanation {
            target: None,
            source: None,
            instructions,
        });
    }
    let line = args.line.as_deref().unwrap_or_default().as_bytes();
    let line = crate::protocol::lines::strip_terminator(line);
    let p = match packet::decode(line).map_err(|e| e.to_string())? {
        Message::Data(p) if p.target.is_robot() => p,
        Message::Data(p) => {
            return Err(format!(
                "a packet to {} ({}) carries no instructions",
                p.target,
                p.target.name()
            ));
        }
        Message::Ack(_) => return Err("an acknowledgement carries no instructions".into()),
    };
    Ok(Explanation {
        target: Some(p.target.to_string()),
        source: Some(p.source.to_string()),
        instructions: explain_payload(&p.payload, profile).map_err(|e| e.to_string())?,
    })
}

/// The text form: an instruction a line, its commands indented below it.
pub fn render(e: &Explanation) -> String {
    let mut out = String::new();
    if let (Some(t), Some(s)) = (&e.target, &e.source) {
        let _ = writeln!(
            out,
            "packet to {t} from {s}: {} instructions",
            e.instructions.len()
        );
    }
    for row in &e.instructions {
        if row.understood {
            let _ = writeln!(out, "{}", row.instruction);
        } else {
            let _ = writeln!(
                out,
                "{}  (extension: this profile's robot does not run it and rejects the packet; \
                 a profile with `extensions: true` does, as below)",
                row.instruction
            );
        }
        for c in &row.commands {
            let flag = if c.uninterruptible {
                "uninterruptible"
            } else {
                "interruptible"
            };
            let _ = writeln!(out, "    {:<8} {:<20} {flag}", c.bytes, c.command);
        }
    }
    out
}

/// Run `crab packet explain`: exit 0, or 1 with a one-line reason.
pub fn run(args: &ExplainArgs) -> Result<ExitCode> {
    let profile = match &args.profile {
        Some(path) => crate::firmware::profile::load(path)?,
        None => RobotProfile::default(),
    };
    match explain(args, &profile) {
        Ok(e) if args.json => println!("{}", serde_json::to_string(&e)?),
        Ok(e) => print!("{}", render(&e)),
        Err(why) => {
            eprintln!(
                "crab: cannot explain: {}",
                crate::suggest::clip_quoted(&why.to_string())
            );
            return Ok(ExitCode::from(1));
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(line: Option<&str>, hex: Option<&str>) -> ExplainArgs {
        ExplainArgs {
            line: line.map(Into::into),
            hex: hex.map(Into::into),
            json: false,
            profile: None,
        }
    }

    #[test]
    fn a_kick_becomes_its_sequence() {
        let e = explain(&args(None, Some("04 64 00")), &RobotProfile::default()).unwrap();
        let rows: Vec<_> = e.instructions[0]
            .commands
            .iter()
            .map(|c| (c.command.as_str(), c.uninterruptible, c.bytes.as_str()))
            .collect();
        assert_eq!(
            rows,
            [
                ("GRABBER_FORCE 100", true, "846400"),
                ("GRABBER_OPEN 300", true, "822c01"),
                ("KICK 100", true, "856400"),
                ("GRABBER_OPEN 600", true, "825802"),
                ("NOP", false, "7f"),
            ]
        );
    }

    #[test]
    fn an_extension_instruction_is_explained_and_marked_for_a_spec_robot() {
        // MV (0,0,0) -> (0,-500,0): straight down the right axis.
        let hex = "05 00 00 00 00 00 00 00 00 0c fe 00 00";
        let spec = explain(&args(None, Some(hex)), &RobotProfile::default()).unwrap();
        assert!(spec.instructions[0].extension && !spec.instructions[0].understood);
        assert!(
            render(&spec).contains("does not run it"),
            "{}",
            render(&spec)
        );
        let fin = crate::firmware::profile::final_firmware();
        let e = explain(&args(None, Some(hex)), &fin).unwrap();
        assert!(e.instructions[0].understood);
        let commands: Vec<_> = e.instructions[0]
            .commands
            .iter()
            .map(|c| c.command.as_str())
            .collect();
        assert_eq!(
            commands,
            [
                "SPIN 0",
                "BRAKE 100",
                "STRAIT 500",
                "BRAKE 100",
                "SPIN 0",
                "BRAKE 100"
            ]
        );
        let arc = explain(&args(None, Some("0a 2c 01 0c fe")), &fin).unwrap();
        assert_eq!(arc.instructions[0].commands[0].bytes, "0c2c010cfe");
    }

    #[test]
    fn a_packet_line_names_its_addresses() {
        let e = explain(&args(Some("2cAjj/VA\r\n"), None), &RobotProfile::default()).unwrap();
        assert_eq!(e.target.as_deref(), Some("2"));
        let text = render(&e);
        assert!(
            text.contains("STRAIT -200\n    0838ff   STRAIT -200"),
            "{text}"
        );
        assert!(text.contains("BRAKE 200"), "{text}");
    }

    #[test]
    fn what_cannot_be_explained_says_why() {
        let p = RobotProfile::default();
        assert!(
            explain(&args(Some("c$08"), None), &p)
                .unwrap_err()
                .contains("acknowledgement")
        );
        assert!(
            explain(&args(Some("d1aGkjz"), None), &p)
                .unwrap_err()
                .contains("no instructions")
        );
        assert!(
            explain(&args(Some("1cBg09"), None), &p)
                .unwrap_err()
                .contains("bad checksum")
        );
        assert!(
            explain(&args(None, Some("0b")), &p)
                .unwrap_err()
                .contains("unknown opcode")
        );
    }
}
