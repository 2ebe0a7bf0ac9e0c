//! `crab robot`: the firmware model on a real serial port, against a kinematic body.
//!
//! With `--pty` a pseudo-terminal pair is made and the path of its far end
//! is printed on standard output (alone on the first line) for a PC side, a
//! terminal program or a test to open; with `--device` an existing port is
//! used at 115200 8N1. Every packet, ack, message, command start and finish
//! and the body's pose are logged until the process is interrupted. A device
//! that vanishes is reported once and reopened every 500 ms while the robot
//! carries on.

use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::Args;

use serialport::SerialPort;

use crate::comms::serial::{REOPEN_EVERY, Raw, RawInbound, SerialLine};

use crate::firmware::body::{BodyParams, KinematicBody, Pose};
use crate::firmware::{Event, Firmware, Hal, Op, RobotProfile};
use crate::protocol::{Address, abi, text};

/// Arguments of `crab robot`.
#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("port").required(true).args(["pty", "device"]))]
pub struct RobotArgs {
    /// Make a pseudo-terminal pair and print the path to connect to.
    #[arg(long)]
    pub pty: bool,
    /// Use this serial device (e.g. /dev/ttyUSB0).
    #[arg(long, value_name = "PATH")]
    pub device: Option<PathBuf>,
    /// The robot's address: 1 (defender) or 2 (attacker).
    #[arg(long, default_value = "1", value_parser = super::ranges::Clipped(super::radio::parse_robot))]
    pub id: Address,
    /// The robot profile [default: the built-in Tractor Crab].
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
}

/// Run the robot until interrupted.
pub fn run(args: &RobotArgs) -> Result<ExitCode> {
    let profile = match &args.profile {
        Some(path) => crate::firmware::profile::load(path)?,
        None => RobotProfile::default(),
    };
    // For a pty, the far end is kept open so that the pair lives.
    let (link, _far_end, name) = if args.pty {
        let (near, far) = serialport::TTYPort::pair().context("making a pseudo-terminal pair")?;
        let path = far.name().context("the pseudo-terminal has no path")?;
        println!("{path}");
        io::stdout().flush()?;
        let line = SerialLine::<Raw>::from_port(Box::new(near), "the pseudo-terminal")?;
        (line, Some(far), "pseudo-terminal".to_string())
    } else {
        let path = args
            .device
            .clone()
            .context("--device or --pty is required")?;
        let line = SerialLine::<Raw>::open_framed(&path).with_context(|| {
            format!(
                "cannot open serial device {}; list candidates with `ls /dev/ttyACM* /dev/ttyUSB*`",
                path.display()
            )
        })?;
        (line, None, format!("serial device {}", path.display()))
    };
    tracing::info!(
        "robot {} ({}) running the {} profile",
        args.id,
        args.id.name(),
        profile.name
    );
    let mut firmware = Firmware::new(args.id, profile);
    let mut body = KinematicBody::new(BodyParams::default(), Pose::default());
    let started = Instant::now();
    let mut last_pose_log = 0u32;
    let mut last_stats_log = 0u32;
    let mut last_stats = crate::firmware::Stats::default();
    loop {
        let mut heard = false;
        let elapsed_us = started.elapsed().as_micros() as u64;
        body.advance(elapsed_us.saturating_sub(body.clock_us()));
        while let Some(inbound) = link.read_raw() {
            heard = true;
            match inbound {
                RawInbound::Bytes(bytes) => firmware.receive(&bytes, body.now_ms()),
                RawInbound::Lost(why) if args.pty => {
                    tracing::error!("{name} failed: {why}")
                }
                RawInbound::Lost(why) => tracing::error!(
                    "{name} failed ({why}); retrying every {} ms",
                    REOPEN_EVERY.as_millis()
                ),
                RawInbound::Back => tracing::info!("{name} is back"),
            }
        }
        firmware.step(&mut body);
        while let Some(line) = firmware.next_output() {
            tracing::info!("sent {}", String::from_utf8_lossy(&line).trim_end());
            link.write_raw(line.to_vec());
        }
        while let Some(event) = firmware.next_event() {
            log_event(&event, &body);
        }
        let now = body.now_ms();
        if body.wheels() != [0; 4] && now.wrapping_sub(last_pose_log) >= 1000 {
            last_pose_log = now;
            log_pose(&body);
        }
        // The counters, every 10 s while they change.
        if now.wrapping_sub(last_stats_log) >= 10_000 && firmware.stats() != last_stats {
            last_stats_log = now;
            last_stats = firmware.stats();
            tracing::info!("{}", stats_line(&last_stats));
        }
        if !heard {
            // One main loop a millisecond, as on the Arduino.
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

/// The firmware's counters as one log line.
pub fn stats_line(s: &crate::firmware::Stats) -> String {
    format!(
        "stats: {} accepted ({} not run, {} resends), {} for the other robot, {} malformed, \
         {} too long, {} overrun (lines dropped), {} messages held back",
        s.accepted,
        s.rejected,
        s.repeats,
        s.other_target,
        s.malformed,
        s.overflows,
        s.outbox_dropped,
        s.messages_dropped
    )
}

fn log_pose(body: &KinematicBody) {
    let p = body.pose;
    tracing::info!(
        "pose x {:.0} mm, y {:.0} mm, heading {:.1} deg",
        p.x,
        p.y,
        p.heading.to_degrees()
    );
}

fn log_event(event: &Event, body: &KinematicBody) {
    match event {
        Event::Accepted {
            source,
            checksum,
            payload,
            repeat,
            ..
        } => {
            if *repeat {
                tracing::info!(
                    "repeat of packet {checksum} from {source}: acknowledged again, not run"
                );
            } else {
                let shown = abi::decode(payload)
                    .map(|seq| text::format(&seq))
                    .unwrap_or_else(|e| format!("invalid: {e}"));
                tracing::info!("run packet {checksum} from {source}: {shown}");
            }
        }
        Event::Ignored(why) => tracing::debug!("ignored a line: {why:?}"),
        Event::Overflow { len } => tracing::warn!("discarded a {len}-byte line (buffer 60)"),
        Event::Rejected(e) => tracing::warn!("not executed: {e}"),
        Event::BufferFull { needed } => {
            tracing::warn!("not executed: commands need {needed} bytes")
        }
        Event::MessageSent { kind, text } => tracing::info!("message ({}): {text}", kind.name()),
        Event::MessageDropped => tracing::debug!("a message was dropped by the rate limit"),
        Event::Overrun { dropped } => {
            tracing::debug!("outbox full: a line dropped ({dropped} in all)")
        }
        Event::Started { command, at_ms } => {
            let flag = if command.uninterruptible {
                " (uninterruptible)"
            } else {
                ""
            };
            tracing::info!("start {command}{flag} at {at_ms} ms");
        }
        Event::Finished {
            command,
            elapsed_ms,
            timed_out,
        } => {
            let how = if *timed_out { "timed out" } else { "finished" };
            match command.op {
                Op::Nop => tracing::debug!("{how} {command}"),
                Op::Strait(_) | Op::Spin(_) => {
                    tracing::info!("{how} {command} after {elapsed_ms} ms");
                    log_pose(body);
                }
                _ => tracing::info!("{how} {command} after {elapsed_ms} ms"),
            }
        }
        Event::Interrupted {
            command,
            elapsed_ms,
        } => {
            tracing::info!("interrupted {command} after {elapsed_ms} ms")
        }
    }
}
