//! `crab packet`: encode and decode radio lines for people and scripts.
//!
//! `encode` prints one packet line (no CR LF) and a newline. `decode` prints
//! what a line is, as text or one JSON object, exiting 0 for a valid line
//! and 1 with a one-line reason on standard error otherwise. `decode -`
//! reads a whole capture from standard input, a line at a time.

use std::io::{self, Read, Write};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};

use crate::protocol::report::{self, LineReport};
use crate::protocol::{Address, Frame, LineSplitter, Packet, abi, lines, packet, text};

/// The `packet` subcommands.
#[derive(Debug, Subcommand)]
pub enum PacketCommand {
    /// Print the packet line for a payload (without its CR LF).
    Encode(EncodeArgs),
    /// Say what a line is; exit 0 if it is a valid packet or ack, 1 if not.
    Decode(DecodeArgs),
    /// Show a packet's instructions and the low-level commands the robot runs for them.
    Explain(super::explain::ExplainArgs),
}

/// Arguments of `crab packet encode`.
#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("payload").required(true).multiple(false)
    .args(["hex", "text", "instructions"]))]
pub struct EncodeArgs {
    /// Target: 1 (defender), 2 (attacker), c (computer), d (debug), e (error).
    #[arg(long, value_name = "T", value_parser = super::ranges::Clipped(parse_address))]
    pub to: Address,
    /// Source: 1, 2 or c.
    #[arg(long, value_name = "S", value_parser = super::ranges::Clipped(parse_address))]
    pub from: Address,
    /// The payload as hex bytes, e.g. `06 02 38 ff` (any payload, for testing).
    #[arg(long, value_name = "HEX")]
    pub hex: Option<String>,
    /// The payload as text, for debug and error messages.
    #[arg(long, value_name = "TEXT")]
    pub text: Option<String>,
    /// Instructions for a robot, e.g. `GRABBER_OPEN; STRAIT -200; SPIN 90deg`.
    #[arg(
        value_name = "INSTRUCTIONS",
        num_args = 1..,
        trailing_var_arg = true,
        allow_hyphen_values = true
    )]
    pub instructions: Vec<String>,
}

/// Arguments of `crab packet decode`.
#[derive(Debug, Args)]
pub struct DecodeArgs {
    /// The line (a trailing CR LF or LF is ignored), or `-` to read lines
    /// from standard input.
    #[arg(value_name = "LINE", allow_hyphen_values = true)]
    pub line: std::ffi::OsString,
    /// Print one JSON object (a line each when reading standard input).
    #[arg(long)]
    pub json: bool,
}

/// Accept an address as its character or its name.
pub fn parse_address(text: &str) -> Result<Address, String> {
    let lower = text.to_ascii_lowercase();
    Address::ALL
        .into_iter()
        .find(|a| {
            lower == (a.as_byte() as char).to_string()
                || lower == a.name().split(' ').next().unwrap_or_default()
        })
        .ok_or_else(|| {
            format!(
                "`{text}` is no address: use 1 (defender), 2 (attacker), c (computer), \
                 d (debug) or e (error)"
            )
        })
}

/// Run a `packet` subcommand.
pub fn run(cmd: &PacketCommand) -> Result<ExitCode> {
    match cmd {
        PacketCommand::Encode(args) => {
            let line = encode(args)?;
            println!("{line}");
            Ok(ExitCode::SUCCESS)
        }
        PacketCommand::Decode(args) if args.line == "-" => {
            decode_stream(io::stdin().lock(), args.json)
        }
        PacketCommand::Explain(args) => super::explain::run(args),
        PacketCommand::Decode(args) => {
            // Bytes, not text: a line that is not UTF-8 is an invalid line
            // (exit 1), not a command-line error.
            let bytes = std::os::unix::ffi::OsStrExt::as_bytes(args.line.as_os_str());
            match report::describe(lines::strip_terminator(bytes)) {
                Ok(r) => {
                    print_report(&r, args.json)?;
                    Ok(ExitCode::SUCCESS)
                }
                Err(e) => {
                    eprintln!(
                        "crab: invalid line: {}",
                        crate::suggest::clip_quoted(&e.to_string())
                    );
                    Ok(ExitCode::from(1))
                }
            }
        }
    }
}

/// Build the packet line `encode` prints; warnings go to the log.
pub fn encode(args: &EncodeArgs) -> Result<String> {
    if !args.from.is_device() {
        bail!("--from must be a device: 1, 2 or c (not {})", args.from);
    }
    let payload = if let Some(hex) = &args.hex {
        let bytes = report::parse_hex(hex)?;
        if args.to.is_robot()
            && let Err(e) = abi::decode(&bytes)
        {
            tracing::warn!("the payload is not valid instructions, the robot will reject it: {e}");
        }
        bytes
    } else if let Some(text) = &args.text {
        if args.to.is_robot() {
            bail!("robots take instructions, not text: give INSTRUCTIONS or --hex");
        }
        text.as_bytes().to_vec()
    } else {
        if !args.to.is_robot() {
            bail!(
                "only robots (1, 2) take instructions; use --text or --hex for {}",
                args.to
            );
        }
        let source = args.instructions.join(" ");
        let instructions = text::parse(&source).map_err(|e| caret(&source, e))?;
        abi::encode(&instructions)
    };
    if payload.is_empty() {
        bail!("the payload is empty: a packet carries at least one byte");
    }
    let packet = Packet::new(args.to, args.from, payload);
    if args.to.is_robot() && !packet.fits_robot_buffer() {
        tracing::warn!(
            "the packet is {} characters; the robot's {}-byte receive buffer will discard it \
             (at most {} payload bytes fit)",
            packet.encode().len(),
            packet::ROBOT_RX_BUFFER,
            packet::MAX_ROBOT_PAYLOAD
        );
    }
    Ok(packet.encode())
}

/// A syntax error shown under the text it is about.
pub fn caret(source: &str, e: crate::protocol::TextError) -> anyhow::Error {
    let column = match &e {
        crate::protocol::TextError::Syntax { column, .. } => *column,
        _ => 1,
    };
    anyhow::anyhow!(
        "bad instructions: {e}\n  {source}\n  {}^",
        " ".repeat(column.saturating_sub(1))
    )
}

fn print_report(r: &LineReport, json: bool) -> Result<()> {
    let mut out = io::stdout().lock();
    if json {
        serde_json::to_writer(&mut out, r).context("writing JSON")?;
        writeln!(out)?;
    } else {
        write!(out, "{r}")?;
    }
    Ok(())
}

/// Decode every line of a capture; exit 1 if any line was invalid.
pub fn decode_stream(mut input: impl Read, json: bool) -> Result<ExitCode> {
    let mut splitter: LineSplitter = LineSplitter::default();
    let (mut number, mut bad) = (0usize, 0usize);
    let mut chunk = [0u8; 4096];
    loop {
        let n = input.read(&mut chunk).context("reading standard input")?;
        let mut frames: Vec<_> = splitter.push_all(&chunk[..n]).collect();
        if n == 0 {
            // A last line without a newline still counts.
            frames.extend(splitter.push(b'\n'));
        }
        for frame in frames {
            number += 1;
            let result = match &frame {
                Frame::Line(line) => report::describe(line).map_err(|e| e.to_string()),
                Frame::Overflow { len } => Err(format!("line of {len} bytes is too long")),
            };
            match result {
                Ok(r) => print_report(&r, json)?,
                Err(why) => {
                    bad += 1;
                    let shown = match &frame {
                        Frame::Line(line) => {
                            String::from_utf8_lossy(line).escape_debug().to_string()
                        }
                        Frame::Overflow { .. } => String::new(),
                    };
                    eprintln!("crab: line {number}: invalid: {why}: \"{shown}\"");
                }
            }
        }
        if n == 0 {
            break;
        }
    }
    Ok(if bad == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(to: Address, from: Address, instructions: &str) -> EncodeArgs {
        EncodeArgs {
            to,
            from,
            hex: None,
            text: None,
            instructions: vec![instructions.into()],
        }
    }

    #[test]
    fn addresses_by_character_or_name() {
        assert_eq!(parse_address("1"), Ok(Address::Defender));
        assert_eq!(parse_address("attacker"), Ok(Address::Attacker));
        assert_eq!(parse_address("C"), Ok(Address::Computer));
        assert_eq!(parse_address("debug"), Ok(Address::Debug));
        assert_eq!(parse_address("e"), Ok(Address::Error));
        assert!(parse_address("x").is_err());
    }

    #[test]
    fn encodes_instructions() {
        let line = encode(&args(Address::Attacker, Address::Computer, "STRAIT -200")).unwrap();
        assert_eq!(line, "2cAjj/VA");
    }

    #[test]
    fn refuses_what_makes_no_sense() {
        assert!(encode(&args(Address::Defender, Address::Debug, "WAIT 1")).is_err());
        assert!(encode(&args(Address::Debug, Address::Defender, "WAIT 1")).is_err());
        let err = encode(&args(
            Address::Defender,
            Address::Computer,
            "WAIT 1; STRAT 5",
        ))
        .unwrap_err()
        .to_string();
        assert!(err.ends_with("\n  WAIT 1; STRAT 5\n          ^"), "{err}");
        let mut empty = args(Address::Computer, Address::Defender, "");
        empty.instructions.clear();
        empty.hex = Some(String::new());
        assert!(encode(&empty).is_err());
    }

    #[test]
    fn stream_decoding_counts_bad_lines() {
        let input: &[u8] = b"1cBg08\r\nc$08\r\ngarbage\r\n2cAjj/VA";
        assert_eq!(decode_stream(input, true).unwrap(), ExitCode::from(1));
        let good: &[u8] = b"1cBg08\r\nc$08\r\n";
        assert_eq!(decode_stream(good, false).unwrap(), ExitCode::SUCCESS);
    }
}
