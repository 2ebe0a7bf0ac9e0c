//! The firmware model allocates nothing while it runs, as on the Arduino.
//!
//! This test binary counts heap allocations (allocation-counter installs a
//! counting global allocator); everything is prepared outside the measured
//! closure, then lines go in and the main loop runs inside it.

use tractor_crab::firmware::body::{BodyParams, KinematicBody, Pose};
use tractor_crab::firmware::{Firmware, RobotProfile};
use tractor_crab::protocol::{Address, Packet, abi, text};

#[test]
fn receive_and_step_never_touch_the_heap() {
    let mut fw = Firmware::new(Address::Defender, RobotProfile::default());
    let mut body = KinematicBody::new(BodyParams::default(), Pose::default());
    let packet = |s: &str| {
        Packet::new(
            Address::Defender,
            Address::Computer,
            abi::encode(&text::parse(s).unwrap()),
        )
        .to_line()
    };
    let lines: Vec<Vec<u8>> = vec![
        packet("GRABBER_CLOSE; STRAIT 300; SPIN -90deg; KICK 100"),
        Packet::new(Address::Attacker, Address::Computer, [6]).to_line(),
        b"garbage that is not a packet\r\n".to_vec(),
        [vec![b'A'; 90], b"\r\n".to_vec()].concat(),
        Packet::new(Address::Defender, Address::Computer, [0x06, 0x0b]).to_line(),
        packet("STRAIT -100"),
        b"c$08\r\n".to_vec(),
    ];
    let mut sent = 0usize;
    let info = allocation_counter::measure(|| {
        for (i, line) in lines.iter().enumerate() {
            fw.receive(line, (i as u32) * 1000);
            for _ in 0..1000 {
                body.advance(1000);
                fw.step(&mut body);
                while fw.next_output().is_some() {
                    sent += 1;
                }
                while fw.next_event().is_some() {}
            }
        }
    });
    assert!(sent >= 4, "acks and messages were produced: {sent}");
    assert_eq!(fw.stats().accepted, 3);
    assert_eq!(info.count_total, 0, "{info:?}");
}
