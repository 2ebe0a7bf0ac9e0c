//! `crab send` and `crab shell`: talk to one robot by hand over its RF stick.
//!
//! `send` delivers one packet (resending until it is acknowledged) and
//! prints the round-trip time; `shell` is an interactive console with line
//! editing and history, showing acks, round-trip times and what the robot
//! says while you type.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};

use clap::Args;

use crate::comms::link::{Delivered, LinkConfig};
use crate::comms::{Link, Radio, RadioEvent, SerialLine};
use crate::protocol::{Address, text};

/// Arguments of `crab send`.
#[derive(Debug, Args)]
pub struct SendArgs {
    /// The robot's USB RF stick, e.g. /dev/ttyACM0.
    #[arg(long, value_name = "PATH")]
    pub device: PathBuf,
    /// The robot: 1 (defender) or 2 (attacker).
    #[arg(long, value_parser = super::ranges::Clipped(parse_robot))]
    pub robot: Address,
    /// Instructions in the text syntax, quoted, e.g. "GRABBER_OPEN; STRAIT -200".
    #[arg(value_name = "INSTRUCTIONS", allow_hyphen_values = true)]
    pub instructions: String,
    /// Seconds to keep resending before giving up (0.1 to 3600).
    #[arg(long, value_name = "S", default_value_t = 5.0, allow_negative_numbers = true,
          value_parser = super::ranges::number(super::ranges::SEND_TIMEOUT.0, super::ranges::SEND_TIMEOUT.1))]
    pub timeout: f64,
}

/// Arguments of `crab shell`.
#[derive(Debug, Args)]
pub struct ShellArgs {
    /// The robot's USB RF stick, e.g. /dev/ttyACM0.
    #[arg(long, value_name = "PATH")]
    pub device: PathBuf,
    /// The robot: 1 (defender) or 2 (attacker).
    #[arg(long, value_parser = super::ranges::Clipped(parse_robot))]
    pub robot: Address,
}

/// A robot address: `1`, `2`, `defender` or `attacker`.
pub fn parse_robot(text: &str) -> Result<Address, String> {
    match super::packet::parse_address(text) {
        Ok(a) if a.is_robot() => Ok(a),
        _ => Err(format!(
            "`{text}` is no robot: use 1 (defender) or 2 (attacker)"
        )),
    }
}

/// Open a robot's RF stick, or say how to find the right path.
pub fn open_radio(device: &Path, robot: Address, config: LinkConfig) -> Result<Radio> {
    let line = SerialLine::open(device).map_err(|e| {
        let why = match e {
            crate::comms::CommsError::Open { source, .. } => source.to_string(),
            other => format!("{:#}", anyhow::Error::from(other)),
        };
        anyhow::anyhow!(
            "cannot open the {}'s RF stick {} ({why}); find its path with `ls /dev/ttyACM*`",
            robot.name(),
            device.display()
        )
    })?;
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    Ok(Radio::new(Link::new(robot, config, seed), Box::new(line)))
}

fn parse_instructions(source: &str) -> Result<Vec<crate::protocol::Instruction>> {
    text::parse(source).map_err(|e| super::packet::caret(source, e))
}

/// Run `crab send`.
pub fn send(args: &SendArgs) -> Result<ExitCode> {
    if !(args.timeout.is_finite() && args.timeout > 0.0) {
        anyhow::bail!("--timeout must be a positive number of seconds");
    }
    let instructions = parse_instructions(&args.instructions)?;
    let timeout = Duration::from_secs_f64(args.timeout);
    let config = LinkConfig {
        expire_after: timeout.min(LinkConfig::default().expire_after),
        ..LinkConfig::default()
    };
    let mut radio = open_radio(&args.device, args.robot, config)?;
    let start = Instant::now();
    radio.send(&instructions, start.elapsed())?;
    loop {
        let now = start.elapsed();
        radio.transmit(now);
        for event in radio.ingest(now) {
            match event {
                RadioEvent::Delivered(d) => {
                    println!("{}", delivered_line(&d));
                    return Ok(ExitCode::SUCCESS);
                }
                other => println!("{}", describe(args.robot, &other)),
            }
        }
        if radio.link().pending().is_none() || now >= timeout {
            let sends = radio.link().stats().sent + radio.link().stats().resent;
            eprintln!(
                "crab: no acknowledgement from robot {} ({}) after {:.1} s and {sends} sends; \
                 is it switched on, and is the RF stick on its channel?",
                args.robot,
                args.robot.name(),
                now.as_secs_f64()
            );
            return Ok(ExitCode::from(1));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn delivered_line(d: &Delivered) -> String {
    let sends = if d.sends == 1 {
        "1 send".to_string()
    } else {
        format!("{} sends", d.sends)
    };
    format!(
        "acknowledged in {:.1} ms ({sends}, packet {})",
        d.delivery.as_secs_f64() * 1e3,
        d.checksum
    )
}

/// One line for a person about something that happened on the radio.
fn describe(robot: Address, event: &RadioEvent) -> String {
    match event {
        RadioEvent::Delivered(d) => delivered_line(d),
        RadioEvent::Debug(t) => format!("{} says: {t}", robot.name()),
        RadioEvent::Error(t) => format!("{} reports an error: {t}", robot.name()),
        RadioEvent::Corrupted(l) => format!("(corrupted line: {:?})", String::from_utf8_lossy(l)),
        RadioEvent::Lost(why) => format!("the RF stick is gone ({why}); retrying every 500 ms"),
        RadioEvent::Back => "the RF stick is back; resending the newest packet".to_string(),
    }
}

/// What `help` prints in the shell.
pub const SHELL_HELP: &str = "\
Type instructions in the text syntax, separated by `;`:
  WAIT ms            wait
  BRAKE ms           brake all motors
  STRAIT mm          move right (negative: left)
  SPIN arcmin        turn clockwise (negative: counter-clockwise); or SPIN 90deg
  KICK ms            kick, solenoid on for ms
  GRABBER_OPEN       open the grabbers
  GRABBER_CLOSE      close the grabbers
e.g. `GRABBER_OPEN; STRAIT -200; SPIN 90deg; KICK 100`.
Commands: help, stats, quit (or Ctrl-D).";

/// What one typed line asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum ShellCommand {
    /// Print the help.
    Help,
    /// Print the link statistics.
    Stats,
    /// Leave.
    Quit,
    /// Nothing (an empty line).
    Nothing,
    /// Send these instructions.
    Send(Vec<crate::protocol::Instruction>),
}

/// Read one typed line.
pub fn shell_command(line: &str) -> Result<ShellCommand> {
    Ok(match line.trim().to_ascii_lowercase().as_str() {
        "" => ShellCommand::Nothing,
        "help" | "?" => ShellCommand::Help,
        "stats" => ShellCommand::Stats,
        "quit" | "exit" => ShellCommand::Quit,
        _ => ShellCommand::Send(parse_instructions(line.trim())?),
    })
}

/// Run `crab shell`: typing happens on this thread, the radio on another.
pub fn shell(args: &ShellArgs) -> Result<ExitCode> {
    let radio = open_radio(&args.device, args.robot, LinkConfig::default())?;
    let robot = args.robot;
    let (tx, rx) = crossbeam_channel::unbounded::<ShellCommand>();
    let interactive = std::io::stdin().is_terminal();
    let mut editor = rustyline::DefaultEditor::new().context("starting the line editor")?;
    // While a line is being typed, messages go above it, not through it.
    let mut printer = if interactive {
        editor.create_external_printer().ok()
    } else {
        None
    };
    let out = move |text: String| match printer.as_mut() {
        Some(p) => {
            let _ = rustyline::ExternalPrinter::print(p, text + "\n");
        }
        None => {
            println!("{text}");
            let _ = std::io::stdout().flush();
        }
    };
    let worker = std::thread::spawn(move || radio_loop(radio, robot, &rx, out));
    let history = std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".crab_history"));
    if let Some(h) = &history {
        let _ = editor.load_history(h);
    }
    if interactive {
        println!(
            "crab shell: robot {robot} ({}) on {}; `help` lists the instructions",
            robot.name(),
            args.device.display()
        );
    }
    let prompt = format!("{robot}> ");
    // Piped input is read as bytes, so a line that is not UTF-8 is
    // reported and skipped, and the lines after it still run.
    let mut piped = (!interactive).then(|| std::io::BufRead::split(std::io::stdin().lock(), b'\n'));
    let mut number = 0usize;
    loop {
        number += 1;
        let line = if let Some(lines) = piped.as_mut() {
            match lines.next() {
                Some(Ok(bytes)) => match piped_line(bytes) {
                    Ok(line) => line,
                    Err(e) => {
                        eprintln!("crab shell: line {number}: {e}; skipped");
                        continue;
                    }
                },
                Some(Err(e)) => {
                    eprintln!("crab shell: reading line {number}: {e}");
                    break;
                }
                None => break,
            }
        } else {
            match editor.readline(prompt.as_str()) {
                Ok(line) => line,
                Err(rustyline::error::ReadlineError::Interrupted) => continue,
                Err(rustyline::error::ReadlineError::Io(e))
                    if e.kind() == std::io::ErrorKind::InvalidData =>
                {
                    eprintln!("crab shell: not UTF-8 text ({e}); skipped");
                    continue;
                }
                Err(_) => break,
            }
        };
        let _ = editor.add_history_entry(line.as_str());
        match shell_command(&line) {
            Ok(ShellCommand::Quit) => break,
            Ok(ShellCommand::Help) => println!("{SHELL_HELP}"),
            Ok(ShellCommand::Nothing) => {}
            Ok(cmd) => {
                let _ = tx.send(cmd);
            }
            Err(e) => println!("{}", crate::suggest::clip_quoted(&format!("{e:#}"))),
        }
        let _ = std::io::stdout().flush();
    }
    if let Some(h) = &history {
        let _ = editor.save_history(h);
    }
    drop(tx);
    let _ = worker.join();
    Ok(ExitCode::SUCCESS)
}

/// A piped line's text without its line end, or why it is not text.
pub fn piped_line(mut bytes: Vec<u8>) -> Result<String, String> {
    if bytes.last() == Some(&b'\r') {
        bytes.pop();
    }
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "not UTF-8 text (byte {} of the line)",
            e.utf8_error().valid_up_to() + 1
        )
    })
}

/// How long the shell waits for an outstanding ack after the last line.
const DRAIN: Duration = Duration::from_secs(2);

fn radio_loop(
    mut radio: Radio,
    robot: Address,
    rx: &crossbeam_channel::Receiver<ShellCommand>,
    mut out: impl FnMut(String),
) {
    let start = Instant::now();
    let mut closed_at: Option<Instant> = None;
    loop {
        let now = start.elapsed();
        match rx.try_recv() {
            Ok(ShellCommand::Send(instructions)) => match radio.send(&instructions, now) {
                Ok(sum) => out(format!(
                    "sent {} (packet {sum})",
                    text::format(&instructions)
                )),
                Err(e) => out(format!("not sent: {e}")),
            },
            Ok(ShellCommand::Stats) => out(stats_line(&radio)),
            Ok(_) => {}
            Err(crossbeam_channel::TryRecvError::Disconnected) => {
                let since = *closed_at.get_or_insert_with(Instant::now);
                if radio.link().pending().is_none() || since.elapsed() >= DRAIN {
                    return;
                }
            }
            Err(crossbeam_channel::TryRecvError::Empty) => {}
        }
        radio.transmit(now);
        for event in radio.ingest(now) {
            out(describe(robot, &event));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn stats_line(radio: &Radio) -> String {
    let s = radio.link().stats();
    let ms = |d: Option<Duration>| {
        d.map_or("-".to_string(), |d| {
            format!("{:.1} ms", d.as_secs_f64() * 1e3)
        })
    };
    format!(
        "sent {}, resent {}, acknowledged {}, superseded {}, expired {}, corrupted lines {}; \
         round trip mean {} p99 {}; last debug {:?}, last error {:?}",
        s.sent,
        s.resent,
        s.acknowledged,
        s.superseded,
        s.expired,
        s.corrupted,
        ms(s.rtt.mean()),
        ms(s.rtt.p99()),
        s.last_debug.as_deref().unwrap_or("-"),
        s.last_error.as_deref().unwrap_or("-"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::Instruction;

    #[test]
    fn a_piped_line_that_is_not_utf8_is_an_error_naming_the_byte() {
        assert_eq!(piped_line(b"WAIT 1\r".to_vec()), Ok("WAIT 1".to_string()));
        let e = piped_line(vec![b'W', 0xff, 0xfe]).unwrap_err();
        assert!(e.contains("byte 2"), "{e}");
    }

    #[test]
    fn shell_lines() {
        assert_eq!(shell_command(" HELP ").unwrap(), ShellCommand::Help);
        assert_eq!(shell_command("quit").unwrap(), ShellCommand::Quit);
        assert_eq!(shell_command("").unwrap(), ShellCommand::Nothing);
        assert_eq!(
            shell_command("spin 90deg").unwrap(),
            ShellCommand::Send(vec![Instruction::Spin(5400)])
        );
        let err = shell_command("STRAT 5").unwrap_err().to_string();
        assert!(err.contains("did you mean STRAIT"), "{err}");
    }

    #[test]
    fn robots_only() {
        assert_eq!(parse_robot("2"), Ok(Address::Attacker));
        assert_eq!(parse_robot("defender"), Ok(Address::Defender));
        assert!(parse_robot("c").is_err());
    }
}
