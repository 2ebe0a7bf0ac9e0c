//! The firmware model end to end: radio lines in, acks and motion out.

use tractor_crab::firmware::body::{BodyParams, KinematicBody, Pose, run_for};
use tractor_crab::firmware::{Event, Firmware, Grabbers, Hal, Ignored, Op, RobotProfile};
use tractor_crab::protocol::{Address, Packet, abi, text};

fn robot() -> (Firmware, KinematicBody) {
    (
        Firmware::new(Address::Defender, RobotProfile::default()),
        KinematicBody::new(BodyParams::default(), Pose::default()),
    )
}

fn packet_to(target: Address, instructions: &str) -> Packet {
    let seq = text::parse(instructions).unwrap();
    Packet::new(target, Address::Computer, abi::encode(&seq))
}

fn outputs(fw: &mut Firmware) -> Vec<String> {
    std::iter::from_fn(|| fw.next_output())
        .map(|l| String::from_utf8_lossy(&l).into_owned())
        .collect()
}

fn events(fw: &mut Firmware) -> Vec<Event> {
    std::iter::from_fn(|| fw.next_event()).collect()
}

fn started(events: &[Event]) -> Vec<String> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Started { command, .. } => Some(command.to_string()),
            _ => None,
        })
        .collect()
}

#[test]
fn every_valid_packet_is_acknowledged_and_nothing_else() {
    let (mut fw, _) = robot();
    let good = packet_to(Address::Defender, "WAIT 10");
    let other = packet_to(Address::Attacker, "WAIT 10");
    let mut bad_checksum = good.encode().into_bytes();
    let last = bad_checksum.len() - 1;
    bad_checksum[last] = if bad_checksum[last] == b'A' {
        b'B'
    } else {
        b'A'
    };
    let mut stream = Vec::new();
    stream.extend(good.to_line());
    stream.extend(other.to_line());
    stream.extend(&bad_checksum);
    stream.extend(b"\r\n");
    stream.extend(b"garbage\r\n");
    stream.extend(good.ack().line_bytes()); // an ack is never acked
    stream.extend(b"\n\r\n");
    let second = packet_to(Address::Defender, "BRAKE 5");
    stream.extend(second.to_line());
    fw.receive(&stream, 0);
    assert_eq!(
        outputs(&mut fw),
        [
            format!("c${}\r\n", good.checksum()),
            format!("c${}\r\n", second.checksum())
        ]
    );
    let s = fw.stats();
    assert_eq!((s.accepted, s.other_target, s.malformed), (2, 1, 2));
    let ignored: Vec<_> = events(&mut fw)
        .into_iter()
        .filter_map(|e| match e {
            Event::Ignored(i) => Some(i),
            _ => None,
        })
        .collect();
    assert_eq!(ignored.len(), 4);
    assert_eq!(ignored[0], Ignored::OtherTarget(Address::Attacker));
    assert!(matches!(ignored[1], Ignored::Malformed(_)));
    assert_eq!(ignored[3], Ignored::Ack);
}

#[test]
fn the_ack_carries_the_packets_checksum_to_its_source() {
    let mut fw = Firmware::new(Address::Attacker, RobotProfile::default());
    let p = Packet::new(
        Address::Attacker,
        Address::Defender,
        abi::encode(&[tractor_crab::protocol::Instruction::GrabberOpen]),
    );
    fw.receive(&p.to_line(), 0);
    let sum = p.checksum();
    assert_eq!(outputs(&mut fw), [format!("1${sum}\r\n")]);
    assert!(matches!(
        events(&mut fw)[0],
        Event::Accepted { source: Address::Defender, checksum, instructions: 1, .. } if checksum == sum
    ));
}

#[test]
fn an_over_long_line_is_dropped_without_disturbing_the_next() {
    let (mut fw, _) = robot();
    let long = packet_to(Address::Defender, &["WAIT 1"; 15].join(";"));
    assert!(long.encode().len() > 60);
    let next = packet_to(Address::Defender, "WAIT 2");
    // Split across reads, as a serial port delivers it.
    let mut stream = long.to_line();
    stream.extend(next.to_line());
    for chunk in stream.chunks(7) {
        fw.receive(chunk, 0);
    }
    let lines = outputs(&mut fw);
    assert_eq!(lines.len(), 2, "{lines:?}");
    // A debug message about the overflow, then the ack of the next packet.
    let debug = tractor_crab::protocol::decode(lines[0].trim_end().as_bytes()).unwrap();
    let tractor_crab::protocol::Message::Data(debug) = debug else {
        panic!()
    };
    assert_eq!(
        (debug.target, debug.source),
        (Address::Debug, Address::Defender)
    );
    assert!(debug.text().contains("overflow"), "{}", debug.text());
    assert_eq!(lines[1], format!("c${}\r\n", next.checksum()));
    assert_eq!(fw.stats().overflows, 1);
}

#[test]
fn invalid_instructions_are_acknowledged_reported_and_not_run() {
    let (mut fw, mut body) = robot();
    fw.receive(&packet_to(Address::Defender, "STRAIT 100").to_line(), 0);
    run_for(&mut fw, &mut body, 5);
    let bad = Packet::new(Address::Defender, Address::Computer, [0x06, 0x0b]);
    fw.receive(&bad.to_line(), 5);
    let lines = outputs(&mut fw);
    assert_eq!(lines[1], format!("c${}\r\n", bad.checksum()));
    let tractor_crab::protocol::Message::Data(err) =
        tractor_crab::protocol::decode(lines[2].trim_end().as_bytes()).unwrap()
    else {
        panic!()
    };
    assert_eq!(err.target, Address::Error);
    assert_eq!(err.text(), "unknown opcode 0x0b at offset 1");
    // The STRAIT goes on.
    assert_eq!(fw.queue().running().unwrap().op, Op::Strait(100));
    assert_eq!(fw.stats().rejected, 1);
}

#[test]
fn messages_are_rate_limited() {
    let (mut fw, _) = robot();
    let mut messages = 0;
    for t in 0..10 {
        // Different bytes each time, so none is taken for a resend.
        let bad = Packet::new(Address::Defender, Address::Computer, [0xff, t as u8]).to_line();
        fw.receive(&bad, t * 20); // every 20 ms; the interval is 100 ms
        messages += outputs(&mut fw)
            .iter()
            .filter(|l| l.starts_with('e'))
            .count();
    }
    assert_eq!(messages, 2);
    assert_eq!(fw.stats().messages_dropped, 8);
}

#[test]
fn a_packet_during_a_kick_runs_after_the_sequence() {
    let (mut fw, mut body) = robot();
    fw.receive(&packet_to(Address::Defender, "KICK 100").to_line(), 0);
    run_for(&mut fw, &mut body, 150); // in the part-way GRABBER_OPEN
    fw.receive(
        &packet_to(Address::Defender, "WAIT 50").to_line(),
        body_ms(&body),
    );
    run_for(&mut fw, &mut body, 1200);
    assert_eq!(
        started(&events(&mut fw)),
        [
            "GRABBER_FORCE 100",
            "GRABBER_OPEN 300",
            "KICK 100",
            "GRABBER_OPEN 600",
            "WAIT 50"
        ]
    );
}

#[test]
fn a_packet_during_a_strait_replaces_it() {
    let (mut fw, mut body) = robot();
    fw.receive(&packet_to(Address::Defender, "STRAIT 500").to_line(), 0);
    run_for(&mut fw, &mut body, 300);
    fw.receive(
        &packet_to(Address::Defender, "SPIN 90deg").to_line(),
        body_ms(&body),
    );
    run_for(&mut fw, &mut body, 2000);
    let ev = events(&mut fw);
    assert!(
        ev.iter().any(
            |e| matches!(e, Event::Interrupted { command, .. } if command.op == Op::Strait(500))
        )
    );
    assert_eq!(started(&ev), ["STRAIT 500", "SPIN 5400", "BRAKE 200"]);
    // It moved about 300 ms worth of STRAIT, not 500 mm.
    assert!(
        body.pose.y > -120.0 && body.pose.y < -80.0,
        "{:?}",
        body.pose
    );
}

#[test]
fn two_uninterruptible_sequences_in_a_row_stay_separate() {
    let (mut fw, mut body) = robot();
    fw.receive(
        &packet_to(Address::Defender, "KICK 50; GRABBER_CLOSE").to_line(),
        0,
    );
    run_for(&mut fw, &mut body, 10);
    fw.receive(&packet_to(Address::Defender, "GRABBER_OPEN").to_line(), 10);
    run_for(&mut fw, &mut body, 3000);
    assert_eq!(
        started(&events(&mut fw)),
        [
            "GRABBER_FORCE 100",
            "GRABBER_OPEN 300",
            "KICK 50",
            "GRABBER_OPEN 600",
            "GRABBER_OPEN 600",
            "NOP"
        ]
    );
    assert_eq!(fw.grabbers(), Grabbers::Open);
}

#[test]
fn grabber_belief_and_actuators_follow_the_sequence() {
    let (mut fw, mut body) = robot();
    assert_eq!(fw.grabbers(), Grabbers::Open);
    fw.receive(
        &packet_to(Address::Defender, "GRABBER_CLOSE; STRAIT 100").to_line(),
        0,
    );
    run_for(&mut fw, &mut body, 100);
    assert_eq!(body.grabber(), -50);
    run_for(&mut fw, &mut body, 1250); // into the STRAIT
    assert_eq!(fw.grabbers(), Grabbers::Closed);
    assert_eq!(fw.queue().running().unwrap().op, Op::Strait(100));
    assert_eq!(
        body.grabber(),
        -30,
        "closed grabbers are held closed while moving"
    );
    fw.receive(
        &packet_to(Address::Defender, "KICK 80").to_line(),
        body_ms(&body),
    );
    run_for(&mut fw, &mut body, 450);
    assert!(body.kicker());
    run_for(&mut fw, &mut body, 100);
    assert!(!body.kicker());
}

#[test]
fn brake_holds_position_against_a_push() {
    let (mut fw, mut body) = robot();
    fw.receive(&packet_to(Address::Defender, "BRAKE 1000").to_line(), 0);
    run_for(&mut fw, &mut body, 10);
    // Something pushes a wheel 10 counts: emulate by driving it for a moment.
    body.set_wheels([255, 0, 0, 0]);
    body.advance(100_000);
    fw.step(&mut body);
    assert_eq!(body.wheels(), [-100, 0, 0, 0]);
    run_for(&mut fw, &mut body, 200);
    let counts = body.encoders();
    assert!(counts[0].abs() <= 3, "{counts:?}");
}

#[test]
fn a_blocked_move_times_out_with_an_error_message() {
    let (mut fw, mut body) = robot();
    body.params.strength = [0.0; 4]; // against a wall
    fw.receive(&packet_to(Address::Defender, "STRAIT 200").to_line(), 0);
    outputs(&mut fw);
    run_for(&mut fw, &mut body, 6100);
    let lines = outputs(&mut fw);
    assert_eq!(lines.len(), 1);
    assert!(lines[0].starts_with("e1"));
    assert!(events(&mut fw).iter().any(|e| matches!(
        e,
        Event::Finished {
            timed_out: true,
            ..
        }
    )));
}

fn body_ms(body: &KinematicBody) -> u32 {
    body.now_ms()
}

/// A STRAIT 500 with the front pair 10% weaker: the heading change in
/// degrees, how far (mm) the robot ends off the line it set out on, and the
/// distance travelled (mm).
fn drift(correction: bool) -> (f64, f64, f64) {
    let mut profile = RobotProfile::default();
    profile.correction.enabled = correction;
    let mut fw = Firmware::new(Address::Defender, profile);
    let params = BodyParams {
        strength: [0.9, 0.9, 1.0, 1.0],
        ..BodyParams::default()
    };
    // Facing +x, so the robot's right (the line it sets out on) is -y.
    let mut body = KinematicBody::new(params, Pose::default());
    fw.receive(&packet_to(Address::Defender, "STRAIT 500").to_line(), 0);
    run_for(&mut fw, &mut body, 4000);
    assert!(fw.queue().is_empty(), "the move finished");
    let p = body.pose;
    (p.heading.to_degrees().abs(), p.x.abs(), p.x.hypot(p.y))
}

#[test]
fn auto_correction_reduces_drift_of_a_weak_side() {
    let (turn_without, off_without, travel_without) = drift(false);
    let (turn_with, off_with, travel_with) = drift(true);
    eprintln!(
        "without correction: {turn_without:.2} deg, {off_without:.1} mm off the line; \
         with: {turn_with:.2} deg, {off_with:.1} mm"
    );
    // Measured: 14.98 deg and 64.5 mm off the line without correction,
    // 0.38 deg and 3.3 mm with it.
    assert!(turn_without > 10.0 && off_without > 40.0);
    assert!(turn_with < 1.0 && off_with < 5.0);
    // Both moves end after about 500 mm of odometry.
    for travel in [travel_without, travel_with] {
        assert!((450.0..550.0).contains(&travel), "{travel}");
    }
}

#[test]
fn spin_turns_about_as_far_as_asked() {
    let (mut fw, mut body) = robot();
    fw.receive(&packet_to(Address::Defender, "SPIN 90deg").to_line(), 0);
    run_for(&mut fw, &mut body, 3000);
    let turned = -body.pose.heading.to_degrees(); // clockwise is negative heading
    assert!((80.0..100.0).contains(&turned), "{turned}");
}

#[test]
fn a_resend_is_acknowledged_but_not_run_twice() {
    let (mut fw, mut body) = robot();
    let p = packet_to(Address::Defender, "STRAIT 200");
    fw.receive(&p.to_line(), 0);
    run_for(&mut fw, &mut body, 300);
    fw.receive(&p.to_line(), 300); // the ack was lost; the PC resends
    run_for(&mut fw, &mut body, 2000);
    let ack = format!("c${}\r\n", p.checksum());
    assert_eq!(outputs(&mut fw), [ack.clone(), ack]);
    assert_eq!(started(&events(&mut fw)), ["STRAIT 200", "BRAKE 200"]);
    assert_eq!(fw.stats().repeats, 1);
    // A deliberate repeat is marked with a trailing WAIT 0 and runs.
    let marked = packet_to(Address::Defender, "STRAIT 200; WAIT 0");
    fw.receive(&marked.to_line(), 2300);
    run_for(&mut fw, &mut body, 10);
    assert_eq!(started(&events(&mut fw))[0], "STRAIT 200");
    // The same bytes after the repeat window are new instructions.
    let (mut fw, mut body) = robot();
    fw.receive(&p.to_line(), 0);
    run_for(&mut fw, &mut body, 11_000);
    fw.receive(&p.to_line(), 11_000);
    run_for(&mut fw, &mut body, 10);
    let runs = started(&events(&mut fw))
        .iter()
        .filter(|s| *s == "STRAIT 200")
        .count();
    assert_eq!(runs, 2);
}

#[test]
fn a_burst_of_packets_overruns_the_outbox_and_the_robot_says_so() {
    // Was: 100 packets in one write got 16 acks, and not a word.
    let (mut fw, mut body) = robot();
    let mut burst = Vec::new();
    for i in 0..100 {
        burst.extend(packet_to(Address::Defender, &format!("WAIT {}", i + 1)).to_line());
    }
    fw.receive(&burst, body.now_ms());
    assert_eq!(fw.stats().accepted, 100);
    assert_eq!(fw.stats().outbox_dropped, 84, "16 lines fit the outbox");
    let seen = events(&mut fw);
    assert!(
        seen.contains(&Event::Overrun { dropped: 84 }),
        "the last overrun is an event: {seen:?}"
    );
    // The loop runs while the outbox is still full: no room to say it yet.
    fw.step(&mut body);
    let acks = outputs(&mut fw);
    assert_eq!(acks.len(), 16);
    assert!(acks.iter().all(|l| l.starts_with("c$")), "{acks:?}");
    // Next loop there is room: one `e` message with the count.
    fw.step(&mut body);
    let said = outputs(&mut fw);
    assert_eq!(said.len(), 1, "{said:?}");
    let want = Packet::message(
        Address::Error,
        Address::Defender,
        "overrun: 84 lines dropped",
    );
    assert_eq!(said[0].as_bytes(), want.to_line(), "{said:?}");
    fw.step(&mut body);
    assert!(outputs(&mut fw).is_empty(), "said once");
}
