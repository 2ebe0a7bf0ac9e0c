//! `crab radio setup`: configure a USB RF stick (Ciseco XRF) with AT commands.
//!
//! After a guard time of silence the stick enters command mode on `~~~`;
//! then `ATEE1` and `ATEK<key>` (encryption, when a key file is given),
//! `ATID<pan>`, `ATCN<channel>`, `ATAC` (apply), `ATWR` (save) and `ATDN`
//! (leave command mode). Every step must be answered `OK`; a stick that
//! answers anything else, or nothing, stops the setup with a clear error.

use std::io::{ErrorKind, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};

/// The `radio` subcommands.
#[derive(Debug, Subcommand)]
pub enum RadioCommand {
    /// Configure a USB RF stick: channel, PAN id, encryption.
    Setup(SetupArgs),
}

/// Arguments of `crab radio setup`.
#[derive(Debug, Args)]
pub struct SetupArgs {
    /// The RF stick, e.g. /dev/ttyACM0.
    #[arg(long, value_name = "PATH")]
    pub device: PathBuf,
    /// The radio channel (60 for Group 11, 67 for Group 12 in the original).
    #[arg(long, value_name = "N")]
    pub channel: u8,
    /// The PAN id, four hex digits.
    #[arg(long, value_name = "ID", default_value = "6810", value_parser = super::ranges::Clipped(parse_pan))]
    pub pan: String,
    /// A file holding the encryption key; without it encryption is left as it is.
    #[arg(long, value_name = "F")]
    pub key_file: Option<PathBuf>,
    /// Seconds to wait for each answer (0.1 to 60).
    #[arg(long, value_name = "S", default_value_t = 2.0, allow_negative_numbers = true,
          value_parser = super::ranges::number(super::ranges::SETUP_TIMEOUT.0, super::ranges::SETUP_TIMEOUT.1))]
    pub timeout: f64,
    /// Milliseconds of silence before `~~~`, as the stick's command mode needs (0 to 10000).
    #[arg(long, value_name = "MS", default_value_t = 1100, allow_negative_numbers = true,
          value_parser = super::ranges::whole::<u64>(super::ranges::GUARD_MS.0, super::ranges::GUARD_MS.1))]
    pub guard_ms: u64,
}

fn parse_pan(text: &str) -> Result<String, String> {
    if text.len() == 4 && text.chars().all(|c| c.is_ascii_hexdigit()) {
        Ok(text.to_ascii_uppercase())
    } else {
        Err(format!(
            "`{text}` is no PAN id: give four hex digits, e.g. 6810"
        ))
    }
}

/// Read and check an encryption key: one line of printable characters.
pub fn read_key(path: &PathBuf) -> Result<String> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the key file {}", path.display()))?;
    let key = text.trim();
    if key.is_empty() || key.len() > 32 || !key.chars().all(|c| c.is_ascii_graphic()) {
        bail!(
            "{}: the key must be 1 to 32 printable characters without spaces",
            path.display()
        );
    }
    Ok(key.to_string())
}

/// The AT commands, in order, after `~~~`.
pub fn commands(channel: u8, pan: &str, key: Option<&str>) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(key) = key {
        out.push("ATEE1".to_string());
        out.push(format!("ATEK{key}"));
    }
    out.push(format!("ATID{pan}"));
    out.push(format!("ATCN{channel}"));
    out.extend(["ATAC", "ATWR", "ATDN"].map(String::from));
    out
}

/// Run `crab radio setup`: exit 0 when every step was answered `OK`, 1 when
/// the stick refused or did not answer, 2 when it could not be opened.
pub fn run(cmd: &RadioCommand) -> Result<ExitCode> {
    let RadioCommand::Setup(args) = cmd;
    if !(args.timeout.is_finite() && args.timeout > 0.0) {
        bail!("--timeout must be a positive number of seconds");
    }
    let key = args.key_file.as_ref().map(read_key).transpose()?;
    let mut port = serialport::new(args.device.to_string_lossy(), crate::comms::serial::BAUD)
        .timeout(Duration::from_millis(20))
        .open()
        .with_context(|| {
            format!(
                "cannot open the RF stick {}; find its path with `ls /dev/ttyACM*`",
                args.device.display()
            )
        })?;
    let timeout = Duration::from_secs_f64(args.timeout);
    std::thread::sleep(Duration::from_millis(args.guard_ms));
    let steps =
        std::iter::once("~~~".to_string()).chain(commands(args.channel, &args.pan, key.as_deref()));
    for step in steps {
        let wire = if step == "~~~" {
            step.clone()
        } else {
            format!("{step}\r")
        };
        if let Err(e) = port.write_all(wire.as_bytes()).and_then(|()| port.flush()) {
            eprintln!(
                "crab: writing `{}` to {}: {e}",
                shown(&step),
                args.device.display()
            );
            return Ok(ExitCode::from(1));
        }
        match answer(&mut *port, timeout) {
            Ok(reply) if reply == "OK" => println!("{} OK", shown(&step)),
            Ok(reply) => {
                eprintln!(
                    "crab: the RF stick answered `{reply}` to `{}`; nothing after it was sent",
                    shown(&step)
                );
                return Ok(ExitCode::from(1));
            }
            Err(None) => {
                eprintln!(
                    "crab: the RF stick on {} did not answer `{}` within {:.1} s; is this the \
                     right device (ls /dev/ttyACM*), and is nothing else using it?",
                    args.device.display(),
                    shown(&step),
                    args.timeout
                );
                return Ok(ExitCode::from(1));
            }
            Err(Some(e)) => {
                eprintln!("crab: reading from {}: {e}", args.device.display());
                return Ok(ExitCode::from(1));
            }
        }
    }
    println!(
        "configured {}: channel {}, PAN {}, encryption {}",
        args.device.display(),
        args.channel,
        args.pan,
        if key.is_some() { "on" } else { "unchanged" }
    );
    Ok(ExitCode::SUCCESS)
}

/// A step as shown to people: the key is not printed.
fn shown(step: &str) -> String {
    if step.starts_with("ATEK") {
        "ATEK<key>".into()
    } else {
        step.into()
    }
}

/// The next non-empty line the stick sends, or `Err(None)` after `timeout`.
fn answer(
    port: &mut dyn serialport::SerialPort,
    timeout: Duration,
) -> Result<String, Option<std::io::Error>> {
    let deadline = Instant::now() + timeout;
    let mut line = Vec::new();
    let mut byte = [0u8; 1];
    while Instant::now() < deadline {
        match port.read(&mut byte) {
            Ok(1) if byte[0] == b'\r' || byte[0] == b'\n' => {
                if !line.is_empty() {
                    return Ok(String::from_utf8_lossy(&line).trim().to_string());
                }
            }
            Ok(1) => line.push(byte[0]),
            Ok(_) => {}
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                ) => {}
            Err(e) => return Err(Some(e)),
        }
    }
    Err(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_sequence() {
        assert_eq!(
            commands(60, "6810", Some("secret")),
            [
                "ATEE1",
                "ATEKsecret",
                "ATID6810",
                "ATCN60",
                "ATAC",
                "ATWR",
                "ATDN"
            ]
        );
        assert_eq!(commands(67, "6810", None)[0], "ATID6810");
        assert_eq!(shown("ATEKsecret"), "ATEK<key>");
    }

    #[test]
    fn pan_ids_are_four_hex_digits() {
        assert_eq!(parse_pan("6810"), Ok("6810".into()));
        assert_eq!(parse_pan("beef"), Ok("BEEF".into()));
        assert!(parse_pan("68100").is_err());
        assert!(parse_pan("zz10").is_err());
    }

    #[test]
    fn keys_are_checked() {
        let dir = std::env::temp_dir().join(format!("crab-key-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("good");
        std::fs::write(&good, "abc123\n").unwrap();
        assert_eq!(read_key(&good).unwrap(), "abc123");
        let bad = dir.join("bad");
        std::fs::write(&bad, "has space\n").unwrap();
        assert!(read_key(&bad).is_err());
        assert!(read_key(&dir.join("missing")).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
