//! The PC side of the radio: the plugin headless, and real serial devices
//! (pseudo-terminals) that fail and come back, or carry heavy faults.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use tractor_crab::app::headless_app;
use tractor_crab::comms::faults::Faults;
use tractor_crab::comms::{
    ChannelEndpoint, CommsPlugin, Link, LinkConfig, LinkStats, Radio, RadioEvent, Radios,
    SendInstructions, SerialLine,
};
use tractor_crab::firmware::{Firmware, RobotProfile};
use tractor_crab::protocol::{Address, Instruction, Packet};

mod common;
use common::ChannelRobot as Robot;

#[test]
fn the_plugin_routes_each_robots_instructions_to_its_own_radio() {
    let mut app = headless_app(Duration::from_millis(10));
    app.add_plugins(CommsPlugin);
    let (radios, mut robots) = common::radios(&[Address::Defender, Address::Attacker]);
    app.insert_resource(radios);
    app.update();
    app.world_mut().write_message(SendInstructions {
        robot: Address::Defender,
        instructions: vec![Instruction::Strait(100)],
    });
    app.world_mut().write_message(SendInstructions {
        robot: Address::Attacker,
        instructions: vec![Instruction::Kick(50)],
    });
    // Asking a robot that has no radio is logged, not a crash.
    app.world_mut().write_message(SendInstructions {
        robot: Address::Computer,
        instructions: vec![Instruction::Wait(1)],
    });
    app.update();
    for (i, r) in robots.iter_mut().enumerate() {
        r.serve(20 + i as u32, true);
    }
    robots[0]
        .end
        .send_raw(Packet::message(Address::Debug, Address::Defender, "battery low").to_line());
    app.update();
    let stats = app.world().resource::<LinkStats>();
    assert_eq!(stats.0[&Address::Defender].acknowledged, 1);
    assert_eq!(stats.0[&Address::Attacker].acknowledged, 1);
    assert_eq!(
        stats.0[&Address::Defender].last_debug.as_deref(),
        Some("battery low")
    );
    assert_eq!(robots[0].runs(), vec![vec![0x02, 0x64, 0x00]]);
    assert_eq!(robots[1].runs(), vec![vec![0x04, 0x32, 0x00]]);
    assert_eq!(
        robots[1].fw.stats().other_target,
        0,
        "each stick hears only its robot's packets"
    );
}

#[test]
fn only_the_newest_request_of_a_tick_is_sent() {
    let mut app = headless_app(Duration::from_millis(10));
    app.add_plugins(CommsPlugin);
    let (pc, end) = ChannelEndpoint::pair();
    let mut radios = Radios::default();
    radios.0.insert(
        Address::Defender,
        Radio::new(
            Link::new(Address::Defender, LinkConfig::default(), 3),
            Box::new(pc),
        ),
    );
    app.insert_resource(radios);
    app.update();
    for n in [1, 2, 3] {
        app.world_mut().write_message(SendInstructions {
            robot: Address::Defender,
            instructions: vec![Instruction::Wait(n)],
        });
    }
    app.update();
    let mut robot = Robot {
        end,
        fw: Firmware::new(Address::Defender, RobotProfile::default()),
    };
    robot.serve(0, true);
    assert_eq!(robot.runs(), vec![vec![0x00, 0x03, 0x00]]);
}

/// Kills the robot process when the test ends.
struct Process(Child);

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn through_30_percent_loss_every_packet_runs_exactly_once_on_crab_robot() {
    let dir = std::env::temp_dir().join(format!("crab-faults-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log_path = dir.join("robot.log");
    let mut child = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["robot", "--pty", "--id", "1", "-l", "info"])
        .stdout(Stdio::piped())
        .stderr(std::fs::File::create(&log_path).unwrap())
        .spawn()
        .expect("crab robot starts");
    let stdout = child.stdout.take().unwrap();
    let robot = Process(child);
    let mut path = String::new();
    BufReader::new(stdout).read_line(&mut path).unwrap();

    let faults = Faults {
        loss: 0.30,
        corruption: 0.05,
        duplication: 0.05,
        latency: Duration::from_millis(2),
        jitter: Duration::from_millis(3),
    };
    let line = SerialLine::open(std::path::Path::new(path.trim())).unwrap();
    // Shorter back-offs than a match uses, to keep the test quick; the rule is the same.
    let config = LinkConfig {
        backoff_min: Duration::from_millis(20),
        backoff_max: Duration::from_millis(100),
        ..LinkConfig::default()
    };
    let mut radio = Radio::new(Link::new(Address::Defender, config, 11), Box::new(line))
        .with_faults(faults, faults, 2024);
    let start = Instant::now();
    let mut delivered = Vec::new();
    let pump = |radio: &mut Radio, delivered: &mut Vec<u16>, current: u16| {
        let now = start.elapsed();
        radio.transmit(now);
        for e in radio.ingest(now) {
            if let RadioEvent::Delivered(_) = e {
                delivered.push(current);
            }
        }
        std::thread::yield_now();
    };
    // 40 packets, each the newest until acknowledged (or given up after 9 s).
    for i in 0..40u16 {
        radio
            .send(&[Instruction::Wait(i)], start.elapsed())
            .unwrap();
        while radio.link().pending().is_some() {
            pump(&mut radio, &mut delivered, i);
        }
    }
    // A burst where each packet supersedes the last; only the newest must land.
    for i in 100..105u16 {
        radio
            .send(&[Instruction::Wait(i)], start.elapsed())
            .unwrap();
        pump(&mut radio, &mut delivered, i);
    }
    while radio.link().pending().is_some() {
        pump(&mut radio, &mut delivered, 104);
    }
    // Let in-flight duplicates land before reading the robot's log.
    let settle = Instant::now();
    while settle.elapsed() < Duration::from_millis(300) {
        pump(&mut radio, &mut delivered, u16::MAX);
    }
    drop(robot);
    let log = std::fs::read_to_string(&log_path).unwrap();
    let ran: Vec<u16> = log
        .lines()
        .filter_map(|l| l.split("run packet ").nth(1))
        .filter_map(|rest| rest.rsplit("WAIT ").next()?.trim().parse().ok())
        .collect();
    let stats = radio.link().stats().clone();
    eprintln!(
        "ran {} packets, {} delivered; sent {}, resent {}, expired {}, corrupted lines {}, \
         repeats the robot skipped {}",
        ran.len(),
        delivered.len(),
        stats.sent,
        stats.resent,
        stats.expired,
        stats.corrupted,
        log.matches("repeat of packet").count()
    );
    // In order and never twice.
    assert!(ran.windows(2).all(|w| w[0] < w[1]), "{ran:?}");
    // Every packet acknowledged while newest ran, exactly once.
    for d in delivered.iter().filter(|&&d| d != u16::MAX) {
        assert_eq!(
            ran.iter().filter(|&&r| r == *d).count(),
            1,
            "packet {d}: {ran:?}"
        );
    }
    // The newest packet of the burst ran.
    assert!(ran.contains(&104), "{ran:?}");
    assert!(
        stats.resent > 10,
        "the faults made resends happen: {stats:?}"
    );
    assert!(delivered.len() >= 38, "{delivered:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
