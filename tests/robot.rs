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

#[test]
fn crab_robot_acknowledges_packets_over_a_pty() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["robot", "--pty", "--id", "2", "-l", "error"])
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

    let mut port = serialport::new(path, 115_200)
        .timeout(Duration::from_millis(50))
        .open()
        .expect("the printed device opens");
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
