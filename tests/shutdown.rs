//! Stopping a live run: headless, every robot gets one BRAKE and the app
//! exits once both acknowledged it (or after the grace period); as a
//! process, quit, Ctrl-D, SIGINT and SIGTERM at random moments of a run with
//! vision on an image all exit 0, and a pty robot receives the BRAKE.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::time::{Duration, Instant};

use bevy_app::App;
use tractor_crab::app::headless_app;
use tractor_crab::comms::{CommsPlugin, SendInstructions};
use tractor_crab::protocol::{Address, Instruction};
use tractor_crab::shutdown::{Shutdown, ShutdownPlugin, StopReason, StopSwitch};

mod common;
use common::ChannelRobot as Robot;

fn app_with_two_robots() -> (App, Vec<Robot>, StopSwitch) {
    let mut app = headless_app(Duration::from_millis(33));
    let switch = StopSwitch::default();
    app.add_plugins((
        CommsPlugin,
        ShutdownPlugin {
            signals: false,
            switch: switch.clone(),
        },
    ));
    let (radios, robots) = common::radios(&[Address::Defender, Address::Attacker]);
    app.insert_resource(radios);
    app.update();
    (app, robots, switch)
}

const BRAKE_1000: [u8; 3] = [0x01, 0xe8, 0x03];

#[test]
fn every_robot_is_braked_once_and_the_app_exits_when_both_acknowledged() {
    let (mut app, mut robots, switch) = app_with_two_robots();
    switch.request(StopReason::Terminate);
    // The planner goes on asking; nothing but the stop's BRAKE goes out.
    app.world_mut().write_message(SendInstructions {
        robot: Address::Defender,
        instructions: vec![Instruction::Strait(300)],
    });
    app.update();
    assert!(app.should_exit().is_none(), "it waits for the acks");
    for (i, r) in robots.iter_mut().enumerate() {
        r.serve(40 + i as u32, true);
    }
    app.world_mut().write_message(SendInstructions {
        robot: Address::Attacker,
        instructions: vec![Instruction::Kick(100)],
    });
    app.update();
    assert!(app.should_exit().is_some_and(|e| e.is_success()));
    for r in &mut robots {
        r.serve(80, true);
        assert_eq!(r.runs(), vec![BRAKE_1000.to_vec()], "{:?}", r.fw.id());
    }
    let s = app.world().resource::<Shutdown>();
    assert!(s.braked && s.delivered);
    assert_eq!(s.since.map(|(_, r)| r), Some(StopReason::Terminate));
}

#[test]
fn a_robot_that_never_answers_is_given_up_after_the_grace_period() {
    let (mut app, mut robots, switch) = app_with_two_robots();
    switch.request(StopReason::Quit);
    let mut ticks = 0;
    let mut ran = [Vec::new(), Vec::new()];
    while app.should_exit().is_none() {
        app.update();
        robots[0].serve(ticks * 33, true);
        robots[1].serve(ticks * 33, false);
        for (r, ran) in robots.iter_mut().zip(&mut ran) {
            ran.extend(r.runs());
        }
        ticks += 1;
        assert!(ticks < 100, "it never exited");
    }
    // One second of 33 ms ticks, give or take the tick it began on.
    assert!((30..=32).contains(&ticks), "{ticks}");
    assert_eq!(ran[0], vec![BRAKE_1000.to_vec()]);
    // It heard the resends of the BRAKE, ran it once, and nothing else.
    assert_eq!(ran[1], vec![BRAKE_1000.to_vec()]);
    assert!(robots[1].fw.stats().repeats > 0, "the link resent it");
}

/// A line of `child`'s output containing `what`, within 60 s.
fn wait_for(lines: &std::sync::mpsc::Receiver<String>, what: &str) -> String {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        match lines.recv_timeout(left) {
            Ok(line) if line.contains(what) => return line,
            Ok(_) => {}
            Err(_) => panic!("no line with {what:?} within 60 s"),
        }
    }
}

/// The lines `read` produces, on a channel.
fn lines(read: impl Read + Send + 'static) -> std::sync::mpsc::Receiver<String> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(read).lines() {
            let Ok(line) = line else { return };
            if tx.send(line).is_err() {
                return;
            }
        }
    });
    rx
}

fn signal(child: &Child, name: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -{name}");
}

/// A live `crab` with `args`: its standard input (kept open until ended),
/// and its output and log lines as they come (a full pipe would stall the
/// run's logging).
struct LiveRun {
    child: Child,
    stdin: Option<ChildStdin>,
    out: std::sync::mpsc::Receiver<String>,
    log: std::sync::mpsc::Receiver<String>,
}

impl LiveRun {
    fn start(args: &[&str]) -> LiveRun {
        let mut child = Command::new(env!("CARGO_BIN_EXE_crab"))
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        LiveRun {
            stdin: child.stdin.take(),
            out: lines(child.stdout.take().unwrap()),
            log: lines(child.stderr.take().unwrap()),
            child,
        }
    }

    /// End it `how`; its exit status and the whole log.
    fn end(mut self, how: Ending) -> (std::process::ExitStatus, String) {
        end(&mut self.child, self.stdin.take(), how);
        let status = self.child.wait().unwrap();
        // The reader thread has the rest once the pipe closes.
        let log: Vec<String> =
            std::iter::from_fn(|| self.log.recv_timeout(Duration::from_secs(10)).ok()).collect();
        (status, log.join("\n"))
    }
}

/// How a run is ended.
#[derive(Debug, Clone, Copy)]
enum Ending {
    Quit,
    CtrlD,
    Int,
    Term,
}

fn end(child: &mut Child, stdin: Option<ChildStdin>, how: Ending) {
    let mut stdin = stdin;
    match how {
        Ending::Quit => {
            let _ = stdin.as_mut().unwrap().write_all(b"quit\n");
        }
        Ending::CtrlD => drop(stdin.take()),
        Ending::Int => signal(child, "INT"),
        Ending::Term => signal(child, "TERM"),
    }
    // Keep standard input open until the process is gone, so that only
    // `how` ends it.
    let _ = child.wait();
    drop(stdin);
}

#[test]
fn twenty_live_runs_with_vision_end_cleanly_at_random_moments() {
    let image = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/backgrounds/pitch0-room-3D03.png"
    );
    let mut rng = fastrand::Rng::with_seed(13);
    let ends = [Ending::Quit, Ending::CtrlD, Ending::Int, Ending::Term];
    for run in 0..20 {
        let how = ends[run % ends.len()];
        let live = LiveRun::start(&[
            "--plan",
            "game",
            "--camera",
            image,
            "--no-console",
            "-l",
            "info,warning,error",
        ]);
        wait_for(&live.out, "control loop at");
        // The random moment: anywhere in the first 400 ms of the loop,
        // while the vision thread reads and processes the image.
        std::thread::sleep(Duration::from_millis(rng.u64(0..400)));
        let (status, err) = live.end(how);
        assert_eq!(
            status.code(),
            Some(0),
            "run {run} ({how:?}): {status:?}\n{err}"
        );
        assert!(
            err.contains("braking the robots and stopping"),
            "run {run} ({how:?}): {err}"
        );
    }
}

#[test]
fn sigterm_brakes_a_pty_robot_before_the_run_ends() {
    let mut robot = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["robot", "--pty", "--id", "1", "-l", "info"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut path = String::new();
    BufReader::new(robot.stdout.take().unwrap())
        .read_line(&mut path)
        .unwrap();
    let robot_log = lines(robot.stderr.take().unwrap());
    // No plan: nothing but the stop sends anything.
    let live = LiveRun::start(&["-1", path.trim(), "--camera", "none", "--no-console"]);
    wait_for(&live.out, "control loop at");
    let (status, log) = live.end(Ending::Term);
    let ran = wait_for(&robot_log, "run packet");
    let _ = robot.kill();
    let _ = robot.wait();
    assert_eq!(status.code(), Some(0), "{log}");
    assert!(ran.ends_with("from c: BRAKE 1000"), "{ran}");
    assert!(
        log.contains("terminated (SIGTERM); braking the robots and stopping"),
        "{log}"
    );
    assert!(log.contains("every robot acknowledged the BRAKE"), "{log}");
}

#[test]
fn quitting_while_the_console_streams_the_camera_exits_cleanly() {
    // The console's JPEG threads must not be inside OpenCV when the process
    // tears it down: without the gate, about one run in four crashed.
    let image = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/backgrounds/pitch0-room-3D03.png"
    );
    for run in 0..10 {
        let live = LiveRun::start(&[
            "--plan",
            "game",
            "--camera",
            image,
            "--console",
            "127.0.0.1:0",
        ]);
        let url = wait_for(&live.out, "operator console: http://");
        let addr = url
            .trim_start_matches("operator console: http://")
            .trim_end_matches('/')
            .to_string();
        wait_for(&live.out, "control loop at");
        // Two viewers: the annotated frame and a mask, each until a JPEG
        // part has come, so that their threads are busy encoding.
        let viewers: Vec<std::net::TcpStream> = ["/camera.mjpg", "/camera.mjpg?mask=red"]
            .iter()
            .map(|path| {
                let mut s = std::net::TcpStream::connect(&addr).unwrap();
                s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
                write!(s, "GET {path} HTTP/1.1\r\nHost: {addr}\r\n\r\n").unwrap();
                let mut seen = Vec::new();
                let mut buf = [0u8; 4096];
                while !seen.windows(10).any(|w| w == b"image/jpeg") {
                    let n = s.read(&mut buf).unwrap_or_else(|e| {
                        panic!(
                            "run {run}: {addr}{path}: {e} after {:?}",
                            String::from_utf8_lossy(&seen)
                        )
                    });
                    assert!(n > 0, "the stream ended before a frame");
                    seen.extend_from_slice(&buf[..n]);
                }
                s
            })
            .collect();
        let (status, err) = live.end(Ending::Quit);
        drop(viewers);
        assert_eq!(status.code(), Some(0), "run {run}: {status:?}\n{err}");
    }
}
