//! `crab robot`: the firmware model on a real serial port, against a kinematic body.
//!
//! With `--pty` a pseudo-terminal pair is made and the path of its far end
//! is printed on standard output (alone on the first line) for a PC side, a
//! terminal program or a test to open; with `--device` an existing port is
//! used at 115200 8N1. Every packet, ack, message, command start and finish
//! and the body's pose are logged until the process is interrupted. A device
//! that vanishes is reported once and reopened every 500 ms while the robot
//! carries on.

use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::Args;
use serialport::SerialPort;

use crate::firmware::body::{BodyParams, KinematicBody, Pose};
use crate::firmware::{Event, Firmware, Hal, Op, RobotProfile};
use crate::protocol::{Address, abi, text};

/// The radio's serial speed.
pub const BAUD: u32 = 115_200;

/// How often a vanished device is looked for again.
const REOPEN_EVERY: Duration = Duration::from_millis(500);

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
    #[arg(long, default_value = "1", value_parser = super::radio::parse_robot)]
    pub id: Address,
    /// The robot profile [default: the built-in Tractor Crab].
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
}

/// The serial line, and for a pty the far end kept open so the pair lives.
struct Link {
    port: Option<Box<dyn SerialPort>>,
    _far_end: Option<serialport::TTYPort>,
    device: Option<PathBuf>,
    last_attempt: Instant,
}

impl Link {
    fn open_device(path: &Path) -> serialport::Result<Box<dyn SerialPort>> {
        serialport::new(path.to_string_lossy(), BAUD)
            .timeout(Duration::from_millis(1))
            .open()
    }

    /// Read what has arrived; `None` when the port is gone.
    fn read(&mut self, buf: &mut [u8]) -> usize {
        let Some(port) = self.port.as_mut() else {
            self.reopen();
            return 0;
        };
        match port.read(buf) {
            Ok(n) => n,
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::TimedOut
                        | io::ErrorKind::WouldBlock
                        | io::ErrorKind::Interrupted
                ) =>
            {
                0
            }
            Err(e) => {
                self.lost(&e.to_string());
                0
            }
        }
    }

    fn write(&mut self, line: &[u8]) {
        if let Some(port) = self.port.as_mut()
            && let Err(e) = port.write_all(line).and_then(|()| port.flush())
        {
            self.lost(&e.to_string());
        }
    }

    fn lost(&mut self, why: &str) {
        match &self.device {
            Some(path) => tracing::error!(
                "serial device {} failed ({why}); retrying every {} ms",
                path.display(),
                REOPEN_EVERY.as_millis()
            ),
            None => tracing::error!("pseudo-terminal failed: {why}"),
        }
        self.port = None;
        self.last_attempt = Instant::now();
    }

    fn reopen(&mut self) {
        let Some(path) = &self.device else { return };
        if self.last_attempt.elapsed() < REOPEN_EVERY {
            return;
        }
        self.last_attempt = Instant::now();
        if let Ok(port) = Link::open_device(path) {
            tracing::info!("serial device {} is back", path.display());
            self.port = Some(port);
        }
    }
}

/// Run the robot until interrupted.
pub fn run(args: &RobotArgs) -> Result<ExitCode> {
    let profile = match &args.profile {
        Some(path) => RobotProfile::load(path)?,
        None => RobotProfile::default(),
    };
    let mut link = if args.pty {
        let (mut near, far) =
            serialport::TTYPort::pair().context("making a pseudo-terminal pair")?;
        near.set_timeout(Duration::from_millis(1))?;
        let path = far.name().context("the pseudo-terminal has no path")?;
        println!("{path}");
        io::stdout().flush()?;
        Link {
            port: Some(Box::new(near)),
            _far_end: Some(far),
            device: None,
            last_attempt: Instant::now(),
        }
    } else {
        let path = args
            .device
            .clone()
            .context("--device or --pty is required")?;
        let port = Link::open_device(&path).with_context(|| {
            format!(
                "cannot open serial device {}; list candidates with `ls /dev/ttyACM* /dev/ttyUSB*`",
                path.display()
            )
        })?;
        Link {
            port: Some(port),
            _far_end: None,
            device: Some(path),
            last_attempt: Instant::now(),
        }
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
    let mut buf = [0u8; 256];
    loop {
        let n = link.read(&mut buf);
        let elapsed_us = started.elapsed().as_micros() as u64;
        body.advance(elapsed_us.saturating_sub(body.clock_us()));
        firmware.receive(&buf[..n], body.now_ms());
        firmware.step(&mut body);
        while let Some(line) = firmware.next_output() {
            tracing::info!("sent {}", String::from_utf8_lossy(&line).trim_end());
            link.write(&line);
        }
        while let Some(event) = firmware.next_event() {
            log_event(&event, &body);
        }
        let now = body.now_ms();
        if body.wheels() != [0; 4] && now.wrapping_sub(last_pose_log) >= 1000 {
            last_pose_log = now;
            log_pose(&body);
        }
        if n == 0 && link.port.is_none() {
            std::thread::sleep(Duration::from_millis(1));
        }
    }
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
