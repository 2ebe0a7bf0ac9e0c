//! A serial device that vanishes and comes back: the link reopens it and delivers.
//!
//! In a test binary of its own: a pseudo-terminal's master fd is inherited by
//! any child process spawned meanwhile (other tests start `crab robot`), which
//! would keep the "unplugged" device alive.

use std::io::{Read, Write};
use std::time::{Duration, Instant};

use tractor_crab::comms::{Link, LinkConfig, Radio, RadioEvent, SerialLine};
use tractor_crab::firmware::{Firmware, RobotProfile};
use tractor_crab::protocol::{Address, Instruction};

/// Serve a firmware on the master end of a pty until `until` says stop.
fn serve_pty(master: &mut serialport::TTYPort, fw: &mut Firmware, start: Instant) {
    let mut buf = [0u8; 256];
    if let Ok(n) = master.read(&mut buf) {
        fw.receive(&buf[..n], start.elapsed().as_millis() as u32);
    }
    while let Some(out) = fw.next_output() {
        let _ = master.write_all(&out);
    }
}

fn pty() -> (serialport::TTYPort, String) {
    let (mut master, slave) = serialport::TTYPort::pair().expect("a pseudo-terminal pair");
    use serialport::SerialPort;
    master.set_timeout(Duration::from_millis(2)).unwrap();
    let name = slave.name().unwrap();
    drop(slave);
    (master, name)
}

#[test]
fn a_device_that_vanishes_and_comes_back_is_reopened_and_delivers() {
    let dir = std::env::temp_dir().join(format!("crab-vanish-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let link_path = dir.join("rf-stick");
    let (mut master, slave) = pty();
    let _ = std::fs::remove_file(&link_path);
    std::os::unix::fs::symlink(&slave, &link_path).unwrap();

    let line = SerialLine::open(&link_path).expect("opens through the symlink");
    let mut radio = Radio::new(
        Link::new(Address::Defender, LinkConfig::default(), 5),
        Box::new(line),
    );
    let mut fw = Firmware::new(Address::Defender, RobotProfile::default());
    let start = Instant::now();
    let deadline = start + Duration::from_secs(20);
    let mut events = Vec::new();
    let step = |radio: &mut Radio,
                master: Option<&mut serialport::TTYPort>,
                fw: &mut Firmware,
                events: &mut Vec<RadioEvent>| {
        let now = start.elapsed();
        radio.transmit(now);
        if let Some(m) = master {
            serve_pty(m, fw, start);
        }
        events.extend(radio.ingest(now));
        assert!(Instant::now() < deadline, "gave up waiting: {events:?}");
    };

    radio
        .send(&[Instruction::Wait(1)], start.elapsed())
        .unwrap();
    while radio.link().pending().is_some() {
        step(&mut radio, Some(&mut master), &mut fw, &mut events);
    }
    // The stick is pulled out: its pty closes and its path disappears.
    drop(master);
    std::fs::remove_file(&link_path).unwrap();
    while !events.iter().any(|e| matches!(e, RadioEvent::Lost(_))) {
        step(&mut radio, None, &mut fw, &mut events);
    }
    assert!(!radio.connected());
    // The planner goes on sending while the stick is gone.
    radio
        .send(&[Instruction::Wait(2)], start.elapsed())
        .unwrap();
    // It is plugged back in (a new pty behind the same path).
    let (mut master, slave) = pty();
    std::os::unix::fs::symlink(&slave, &link_path).unwrap();
    while radio.link().pending().is_some() {
        step(&mut radio, Some(&mut master), &mut fw, &mut events);
    }
    assert!(radio.connected());
    let lost = events
        .iter()
        .filter(|e| matches!(e, RadioEvent::Lost(_)))
        .count();
    assert_eq!(lost, 1, "reported once: {events:?}");
    assert!(events.contains(&RadioEvent::Back));
    let runs: Vec<_> = std::iter::from_fn(|| fw.next_event())
        .filter_map(|e| e.ran().map(<[u8]>::to_vec))
        .collect();
    assert_eq!(runs, vec![vec![0, 1, 0], vec![0, 2, 0]]);
    let _ = std::fs::remove_dir_all(&dir);
}
