//! `crab robot --pty` as a real serial peer: packets in through the printed
//! device, acks out.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use tractor_crab::protocol::{Address, Packet, abi, text};

/// Kills the robot when the test ends, passed or failed.
struct Robot(Child);

impl Drop for Robot {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn packet(target: Address, instructions: &str) -> Packet {
    Packet::new(
        target,
        Address::Computer,
        abi::encode(&text::parse(instructions).unwrap()),
    )
}

/// `crab robot --pty --id ID`, and the device it prints, opened.
fn pty_robot(id: &str) -> (Robot, Box<dyn serialport::SerialPort>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["robot", "--pty", "--id", id, "-l", "error"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("crab robot starts");
    let stdout = child.stdout.take().unwrap();
    let robot = Robot(child);
    let mut path = String::new();
    BufReader::new(stdout).read_line(&mut path).unwrap();
    let path = path.trim();
    assert!(path.starts_with("/dev/"), "printed {path:?}");
    let port = serialport::new(path, 115_200)
        .timeout(Duration::from_millis(50))
        .open()
        .expect("the printed device opens");
    (robot, port)
}

#[test]
fn crab_robot_acknowledges_packets_over_a_pty() {
    let (robot, mut port) = pty_robot("2");
    let first = packet(Address::Attacker, "GRABBER_OPEN; STRAIT 50");
    let other = packet(Address::Defender, "WAIT 5");
    let mut corrupted = packet(Address::Attacker, "WAIT 5").encode().into_bytes();
    corrupted[2] ^= 0x01;
    let second = packet(Address::Attacker, "SPIN -90deg");
    let mut stream = first.to_line();
    stream.extend(other.to_line());
    stream.extend(&corrupted);
    stream.extend(b"\r\nnoise\n");
    stream.extend(second.to_line());
    port.write_all(&stream).unwrap();

    let expected = format!("c${}\r\nc${}\r\n", first.checksum(), second.checksum());
    let mut got = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut buf = [0u8; 64];
    while got.len() < expected.len() && Instant::now() < deadline {
        match port.read(&mut buf) {
            Ok(n) => got.extend_from_slice(&buf[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
            Err(e) => panic!("reading the pty: {e}"),
        }
    }
    assert_eq!(String::from_utf8_lossy(&got), expected);
    drop(robot);
}

#[test]
fn crab_robot_refuses_a_missing_device_and_a_bad_profile() {
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["robot", "--device", "/dev/no-such-tty"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/dev/no-such-tty"));
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["robot", "--pty", "--profile", "Cargo.toml"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("Cargo.toml:1:"), "{err}");
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["robot", "--pty", "--id", "c"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// Starts `crab robot` with `args`, its standard error going to `log`.
fn spawn_robot(args: &[&str], log: &std::path::Path) -> Robot {
    Robot(
        Command::new(env!("CARGO_BIN_EXE_crab"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(log).unwrap())
            .spawn()
            .expect("crab robot starts"),
    )
}

fn first_line(robot: &mut Robot) -> String {
    let mut line = String::new();
    BufReader::new(robot.0.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    line.trim().to_string()
}

fn wait_for(log: &std::path::Path, text: &str) -> String {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let got = std::fs::read_to_string(log).unwrap_or_default();
        if got.contains(text) {
            return got;
        }
        assert!(Instant::now() < deadline, "no {text:?} in:\n{got}");
        std::thread::yield_now();
    }
}

#[test]
fn crab_robot_reopens_a_device_that_vanishes() {
    // The devices come from other crab robots' pseudo-terminals, so that no
    // pty fd of this process leaks into the robot under test.
    let dir = std::env::temp_dir().join(format!("crab-robot-vanish-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stick = dir.join("stick");
    let mut first = spawn_robot(&["robot", "--pty", "--id", "2"], &dir.join("first.log"));
    let _ = std::fs::remove_file(&stick);
    std::os::unix::fs::symlink(first_line(&mut first), &stick).unwrap();
    let log = dir.join("robot.log");
    let stick_arg = stick.to_string_lossy().to_string();
    let _robot = spawn_robot(&["robot", "--device", &stick_arg], &log);
    wait_for(&log, "running the Tractor Crab profile");
    // Unplugged: the pty behind the path closes and the path goes.
    drop(first);
    std::fs::remove_file(&stick).unwrap();
    wait_for(&log, "failed");
    // Plugged back in behind the same path.
    let mut second = spawn_robot(&["robot", "--pty", "--id", "2"], &dir.join("second.log"));
    std::os::unix::fs::symlink(first_line(&mut second), &stick).unwrap();
    let got = wait_for(&log, "is back");
    assert_eq!(got.matches("failed").count(), 1, "reported once:\n{got}");
    drop(second);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn crab_robot_reports_an_overrun_when_a_burst_outruns_its_acks() {
    // Was: 100 packets in one write got 16 acks and not a word.
    let (robot, mut port) = pty_robot("1");
    let mut burst = Vec::new();
    for i in 0..100 {
        burst.extend(packet(Address::Defender, &format!("WAIT {}", i + 1)).to_line());
    }
    port.write_all(&burst).unwrap();
    let mut got = String::new();
    let text_of = |line: &str| match tractor_crab::protocol::decode(line.as_bytes()) {
        Ok(tractor_crab::protocol::Message::Data(p)) => {
            String::from_utf8_lossy(&p.payload).into_owned()
        }
        other => panic!("{line:?} is not a message: {other:?}"),
    };
    let said = |got: &str| -> Vec<String> {
        // Whole lines only: the last piece may still be arriving.
        let mut lines: Vec<&str> = got.split("\r\n").collect();
        lines.pop();
        lines
            .into_iter()
            .filter(|l| l.starts_with('e'))
            .map(text_of)
            .collect()
    };
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut buf = [0u8; 256];
    while said(&got).is_empty() && Instant::now() < deadline {
        match port.read(&mut buf) {
            Ok(n) => got.push_str(&String::from_utf8_lossy(&buf[..n])),
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
            Err(e) => panic!("reading the pty: {e}"),
        }
    }
    let acks = got.lines().filter(|l| l.starts_with("c$")).count();
    let said = said(&got);
    assert_eq!(said.len(), 1, "one overrun message: {got}");
    let dropped: usize = said[0]
        .strip_prefix("overrun: ")
        .and_then(|t| t.strip_suffix(" lines dropped"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("a count in {:?}", said[0]));
    assert!(dropped > 0, "{got}");
    assert_eq!(
        acks + dropped,
        100,
        "every packet was acked or counted: {got}"
    );
    drop(robot);
}
