//! The pitch-side radio tools as people run them: crab send, crab shell,
//! crab radio setup (against a fake RF stick that answers AT commands).

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use serialport::SerialPort;

fn crab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(args)
        .output()
        .expect("crab runs")
}

/// A `crab robot --pty`, killed when dropped.
struct Robot(Child, String);

impl Robot {
    fn start(id: &str) -> Robot {
        let mut child = Command::new(env!("CARGO_BIN_EXE_crab"))
            .args(["robot", "--pty", "--id", id, "-l", "error"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("crab robot starts");
        let mut path = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut path)
            .unwrap();
        Robot(child, path.trim().to_string())
    }
}

impl Drop for Robot {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn send_prints_the_round_trip_time() {
    let robot = Robot::start("2");
    let o = crab(&[
        "send",
        "--device",
        &robot.1,
        "--robot",
        "2",
        "GRABBER_OPEN; STRAIT -200",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.starts_with("acknowledged in ") && out.contains(" ms (1 send"),
        "{out}"
    );
}

#[test]
fn send_gives_up_after_the_timeout() {
    // The robot answers to 1 only, so a packet to 2 is never acknowledged.
    let robot = Robot::start("1");
    let o = crab(&[
        "send",
        "--device",
        &robot.1,
        "--robot",
        "2",
        "WAIT 1",
        "--timeout",
        "0.4",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no acknowledgement from robot 2 (attacker)"),
        "{err}"
    );
    let o = crab(&[
        "send",
        "--device",
        "/dev/no-such-stick",
        "--robot",
        "1",
        "WAIT 1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("ls /dev/ttyACM*"));
    let o = crab(&["send", "--device", &robot.1, "--robot", "1", "STRAT 5"]);
    assert_eq!(o.status.code(), Some(2));
}

/// `crab shell` to robot 1 on `device`, with `input` piped in.
fn shell(device: &str, input: &[u8]) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["shell", "--device", device, "--robot", "1"])
        .env("HOME", std::env::temp_dir())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn shell_sends_typed_instructions_and_shows_acks() {
    let robot = Robot::start("1");
    let o = shell(&robot.1, b"help\nSTRAT 5\nspin 90deg\nquit\n");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    assert!(
        out.contains("GRABBER_CLOSE      close the grabbers"),
        "{out}"
    );
    assert!(out.contains("did you mean STRAIT"), "{out}");
    assert!(out.contains("sent SPIN 5400 (packet "), "{out}");
    assert!(out.contains("acknowledged in "), "{out}");
}

#[test]
fn shell_reports_a_line_that_is_not_utf8_skips_it_and_carries_on() {
    // The hostile-input pass: `printf 'WAIT 1\n\xff\xfe\nWAIT 2\n' | crab shell`
    // stopped at the bad line and exited 0 without sending WAIT 2.
    let robot = Robot::start("1");
    let o = shell(&robot.1, b"WAIT 1\n\xff\xfe\nWAIT 2\n");
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("line 2: not UTF-8 text (byte 1 of the line); skipped"),
        "{err}"
    );
    assert!(out.contains("sent WAIT 1 "), "{out}");
    assert!(out.contains("sent WAIT 2 "), "{out}");
}

/// A fake RF stick on a pty that answers AT commands; `refuse` is a command
/// it answers `ERROR` to, `silent` makes it answer nothing.
struct FakeStick {
    path: String,
    heard: Arc<Mutex<Vec<String>>>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
    _slave: serialport::TTYPort,
}

impl FakeStick {
    fn start(refuse: Option<&'static str>, silent: bool) -> FakeStick {
        let (mut master, slave) = serialport::TTYPort::pair().unwrap();
        master.set_timeout(Duration::from_millis(5)).unwrap();
        let path = slave.name().unwrap();
        let heard = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let thread = {
            let (heard, stop) = (heard.clone(), stop.clone());
            std::thread::spawn(move || {
                let mut pending = Vec::new();
                let mut buf = [0u8; 64];
                while !stop.load(Ordering::Relaxed) {
                    let Ok(n) = master.read(&mut buf) else {
                        continue;
                    };
                    pending.extend_from_slice(&buf[..n]);
                    loop {
                        let text = String::from_utf8_lossy(&pending).to_string();
                        let cmd = if text.starts_with("~~~") {
                            pending.drain(..3);
                            "~~~".to_string()
                        } else if let Some(end) = pending.iter().position(|&b| b == b'\r') {
                            let cmd = String::from_utf8_lossy(&pending[..end]).to_string();
                            pending.drain(..=end);
                            cmd
                        } else {
                            break;
                        };
                        heard.lock().unwrap().push(cmd.clone());
                        if !silent {
                            let reply: &[u8] = if Some(cmd.as_str()) == refuse {
                                b"ERROR\r"
                            } else {
                                b"OK\r"
                            };
                            let _ = master.write_all(reply);
                        }
                    }
                }
            })
        };
        FakeStick {
            path,
            heard,
            stop,
            thread: Some(thread),
            _slave: slave,
        }
    }

    fn heard(&self) -> Vec<String> {
        self.heard.lock().unwrap().clone()
    }
}

impl Drop for FakeStick {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[test]
fn radio_setup_walks_the_at_sequence() {
    let stick = FakeStick::start(None, false);
    let key = std::env::temp_dir().join(format!("crab-xrf-key-{}", std::process::id()));
    std::fs::write(&key, "s3cretKey\n").unwrap();
    let key_arg = key.to_string_lossy().to_string();
    let o = crab(&[
        "radio",
        "setup",
        "--device",
        &stick.path,
        "--channel",
        "60",
        "--key-file",
        &key_arg,
        "--guard-ms",
        "0",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{}{}",
        out,
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        stick.heard(),
        [
            "~~~",
            "ATEE1",
            "ATEKs3cretKey",
            "ATID6810",
            "ATCN60",
            "ATAC",
            "ATWR",
            "ATDN"
        ]
    );
    assert!(
        out.contains("ATEK<key> OK") && !out.contains("s3cretKey"),
        "the key is not printed: {out}"
    );
    assert!(
        out.contains("configured") && out.contains("channel 60, PAN 6810, encryption on"),
        "{out}"
    );
    let _ = std::fs::remove_file(&key);
}

#[test]
fn radio_setup_stops_at_a_refusal() {
    let stick = FakeStick::start(Some("ATCN67"), false);
    let o = crab(&[
        "radio",
        "setup",
        "--device",
        &stick.path,
        "--channel",
        "67",
        "--guard-ms",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("answered `ERROR` to `ATCN67`"), "{err}");
    assert_eq!(stick.heard(), ["~~~", "ATID6810", "ATCN67"]);
}

#[test]
fn radio_setup_reports_a_stick_that_never_answers() {
    let stick = FakeStick::start(None, true);
    let o = crab(&[
        "radio",
        "setup",
        "--device",
        &stick.path,
        "--channel",
        "60",
        "--guard-ms",
        "0",
        "--timeout",
        "0.3",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("did not answer `~~~` within 0.3 s"), "{err}");
    let o = crab(&[
        "radio",
        "setup",
        "--device",
        "/dev/no-such-stick",
        "--channel",
        "60",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = crab(&[
        "radio",
        "setup",
        "--device",
        &stick.path,
        "--channel",
        "60",
        "--pan",
        "xyz",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn crab_opens_one_stick_per_robot() {
    let (_m1, s1) = serialport::TTYPort::pair().unwrap();
    let (_m2, s2) = serialport::TTYPort::pair().unwrap();
    let (p1, p2) = (s1.name().unwrap(), s2.name().unwrap());
    let o = crab(&["-1", &p1, "-2", &p2, "--camera", "none"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.contains("defender radio:     open, speaking to target 1"),
        "{out}"
    );
    assert!(
        out.contains("attacker radio:     open, speaking to target 2"),
        "{out}"
    );
    let o = crab(&["-2", &p2, "--camera", "none"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        !out.contains("defender radio") && out.contains("attacker radio"),
        "{out}"
    );
}
