//! Firmware in the loop: instructions sent over the radio are run by the
//! firmware model on a simulated body, with motor asymmetry and noise.

use std::time::Duration;

use glam::DVec2;
use tractor_crab::comms::{ChannelEndpoint, Link, LinkConfig};
use tractor_crab::firmware::profile::RobotProfile;
use tractor_crab::protocol::{Address, Instruction};
use tractor_crab::sim::params::SimParams;
use tractor_crab::sim::physics::Physics;
use tractor_crab::sim::robot::SimRobot;
use tractor_crab::world::Pitch;

struct Bench {
    physics: Physics,
    robot: SimRobot,
    pc: ChannelEndpoint,
    link: Link,
    ms: u64,
}

impl Bench {
    fn new(seed: u64) -> Bench {
        Bench::with(seed, RobotProfile::default())
    }

    /// A bench whose robot runs `profile`, the PC's link matching it.
    fn with(seed: u64, profile: RobotProfile) -> Bench {
        let params = SimParams::default();
        let mut physics = Physics::new(&Pitch::built_in(0).unwrap(), &params, 0.005);
        let body = physics.add_robot(DVec2::new(-500.0, 0.0), 0.0);
        physics.place_ball(DVec2::new(1000.0, 600.0), DVec2::ZERO);
        let (pc, far) = ChannelEndpoint::pair();
        let config = LinkConfig {
            extensions: profile.extensions,
            ..LinkConfig::default()
        };
        let robot = SimRobot::new(Address::Defender, profile, body, far, &params, seed);
        Bench {
            physics,
            robot,
            pc,
            link: Link::new(Address::Defender, config, seed),
            ms: 0,
        }
    }

    fn send(&mut self, instructions: &[Instruction]) {
        let line = self
            .link
            .send(instructions, Duration::from_millis(self.ms))
            .unwrap();
        self.pc.send_raw(line);
    }

    fn run(&mut self, ms: u64) {
        for _ in 0..ms {
            self.robot.tick_ms(&mut self.physics);
            self.ms += 1;
            if self.ms.is_multiple_of(5) {
                self.robot.drive(&mut self.physics, 0.005);
                self.physics.step();
            }
        }
    }

    fn pose(&self) -> (DVec2, f64) {
        self.robot.pose(&self.physics)
    }
}

#[test]
fn every_packet_is_acknowledged_over_the_simulated_radio() {
    let mut b = Bench::new(1);
    b.send(&[Instruction::Brake(100)]);
    b.run(10);
    let ack = b.pc.recv_raw().expect("an ack");
    assert_eq!(&ack[..2], b"c$", "{}", String::from_utf8_lossy(&ack));
}

#[test]
fn strait_300_lands_within_30_mm_of_300_mm() {
    for seed in 1..=5 {
        let mut b = Bench::new(seed);
        let (start, h) = b.pose();
        b.send(&[Instruction::Strait(300)]);
        b.run(4000);
        let (end, h2) = b.pose();
        // STRAIT moves to the robot's right: facing +x, that is -y.
        let right = DVec2::new(h.sin(), -h.cos());
        let along = (end - start).dot(right);
        assert!(
            (along - 300.0).abs() < 30.0,
            "seed {seed}: {along:.1} mm along, strengths {:?}",
            b.robot.hal.params.strength
        );
        assert!(
            (h2 - h).abs().to_degrees() < 8.0,
            "seed {seed}: turned {:.1} deg",
            (h2 - h).to_degrees()
        );
        eprintln!(
            "seed {seed}: STRAIT 300 went {along:.1} mm, turned {:.2} deg",
            (h2 - h).to_degrees()
        );
    }
}

#[test]
fn spin_90_degrees_lands_within_10_degrees() {
    for seed in 1..=5 {
        let mut b = Bench::new(seed);
        let (_, h) = b.pose();
        // SPIN takes arc-minutes, clockwise positive: -5400 is 90 degrees anticlockwise.
        b.send(&[Instruction::Spin(-5400)]);
        b.run(4000);
        let (_, h2) = b.pose();
        let turned = tractor_crab::world::geometry::wrap_angle(h2 - h).to_degrees();
        assert!(
            (turned - 90.0).abs() < 10.0,
            "seed {seed}: turned {turned:.1}"
        );
        eprintln!("seed {seed}: SPIN 90deg turned {turned:.1} deg");
    }
}

#[test]
fn the_robot_grabs_a_ball_in_front_of_it_and_kicks_it() {
    let mut b = Bench::new(2);
    let (at, _) = b.pose();
    b.physics
        .place_ball(at + DVec2::new(170.0, 0.0), DVec2::ZERO);
    b.send(&[Instruction::GrabberClose]);
    b.run(2000);
    assert!(b.physics.robots()[0].holds, "held");
    // GRABBER_FORCE 100 ms, GRABBER_OPEN 300 ms, then the kick.
    b.send(&[Instruction::Kick(100)]);
    b.run(500);
    assert_eq!(b.robot.kicks, 1);
    let v = b.physics.ball_velocity();
    assert!(v.x > 1500.0 && v.y.abs() < 200.0, "kicked forward: {v}");
}

/// The robot as the simulator runs it: the final firmware, its odometry
/// calibrated to the simulated body.
fn final_firmware(seed: u64) -> Bench {
    Bench::with(seed, SimParams::default().robot_profile())
}

/// The ABI angle (clockwise arc-minutes) of a counter-clockwise heading.
fn abi_angle(heading: f64) -> i16 {
    (-heading.to_degrees() * 60.0).round() as i16
}

#[test]
fn mv_ends_within_30_mm_and_5_degrees_of_its_target_pose() {
    use tractor_crab::protocol::abi::AbiPose;
    use tractor_crab::world::geometry::wrap_angle;
    // Targets around the robot: ahead, behind, to each side, diagonal, with
    // a final heading of their own.
    let moves = [
        (DVec2::new(400.0, 0.0), 90.0),
        (DVec2::new(-300.0, 250.0), -45.0),
        (DVec2::new(0.0, -500.0), 0.0),
        (DVec2::new(350.0, 350.0), 180.0),
        (DVec2::new(-200.0, -400.0), 30.0),
    ];
    for seed in 1..=5u64 {
        for &(offset, face) in &moves {
            let mut b = final_firmware(seed);
            let (start, h) = b.pose();
            let target = start + offset;
            let face = wrap_angle(h + f64::to_radians(face));
            let pose = |p: DVec2, heading: f64| AbiPose {
                x: p.x.round() as i16,
                y: p.y.round() as i16,
                angle: abi_angle(heading),
            };
            b.send(&[Instruction::Mv {
                from: pose(start, h),
                to: pose(target, face),
            }]);
            b.run(12000);
            let (end, h2) = b.pose();
            let miss = end.distance(target);
            let turn = wrap_angle(h2 - face).to_degrees();
            assert!(
                miss < 30.0 && turn.abs() < 5.0,
                "seed {seed}, to {offset} facing {:.0}: {miss:.1} mm and {turn:.1} deg off",
                face.to_degrees()
            );
        }
    }
}

#[test]
fn hold_spin_turns_with_the_ball_held() {
    let mut b = final_firmware(3);
    let (at, h) = b.pose();
    b.physics
        .place_ball(at + DVec2::new(170.0, 0.0), DVec2::ZERO);
    b.send(&[Instruction::GrabberClose]);
    b.run(2000);
    assert!(b.physics.robots()[0].holds, "held");
    b.send(&[Instruction::HoldSpin(-5400)]);
    b.run(4000);
    let (_, h2) = b.pose();
    let turned = tractor_crab::world::geometry::wrap_angle(h2 - h).to_degrees();
    assert!((turned - 90.0).abs() < 10.0, "turned {turned:.1}");
    assert!(b.physics.robots()[0].holds, "still held after the turn");
    assert_eq!(b.robot.hal.grabber(), 0, "motors off once done");
}

#[test]
fn spd_set_slows_the_robot_and_keeps_the_distance() {
    let mut full = final_firmware(4);
    let mut slow = final_firmware(4);
    slow.send(&[Instruction::SpdSet(85), Instruction::Strait(300)]);
    full.send(&[Instruction::Strait(300)]);
    let (a0, _) = full.pose();
    let (b0, _) = slow.pose();
    full.run(600);
    slow.run(600);
    let early = |b: &Bench, s: DVec2| b.pose().0.distance(s);
    // A third of the power covers about a third of the ground in the same time.
    let (f, s) = (early(&full, a0), early(&slow, b0));
    assert!(
        s < 0.5 * f && s > 0.15 * f,
        "full {f:.0} mm, slow {s:.0} mm"
    );
    slow.run(6000);
    let went = early(&slow, b0);
    assert!(
        (went - 300.0).abs() < 30.0,
        "slow STRAIT 300 went {went:.0} mm"
    );
    assert_eq!(slow.robot.firmware.speed(), 85);
}

#[test]
fn arc_bends_its_path_by_the_sign_of_the_radius() {
    use tractor_crab::world::geometry::wrap_angle;
    for (radius, ccw) in [(400i16, true), (-400, false)] {
        let mut b = final_firmware(5);
        let (start, h) = b.pose();
        b.send(&[Instruction::Arc {
            distance: 400,
            radius,
        }]);
        b.run(5000);
        let (end, h2) = b.pose();
        let turned = wrap_angle(h2 - h).to_degrees();
        assert_eq!(
            turned > 10.0,
            ccw,
            "radius {radius}: turned {turned:.1} deg"
        );
        assert_eq!(
            turned < -10.0,
            !ccw,
            "radius {radius}: turned {turned:.1} deg"
        );
        // About 400 mm of path: the chord is shorter, but not much.
        let chord = end.distance(start);
        assert!(
            chord > 300.0 && chord < 420.0,
            "radius {radius}: chord {chord:.0}"
        );
    }
}

#[test]
fn a_spec_robot_rejects_an_extension_and_the_pc_refuses_to_send_one() {
    // The PC's link, matching the robot's profile, refuses it.
    let mut b = Bench::new(6);
    let err = b
        .link
        .send(&[Instruction::SpdSet(100)], Duration::ZERO)
        .unwrap_err();
    assert!(err.to_string().contains("SPD_SET"), "{err}");
    // A robot with the spec's firmware sent one anyway rejects it: an ack,
    // an `e` message naming the opcode, and nothing run.
    let line = tractor_crab::protocol::Packet::new(
        Address::Defender,
        Address::Computer,
        tractor_crab::protocol::abi::encode(&[Instruction::Strait(100), Instruction::SpdSet(9)]),
    )
    .to_line();
    b.pc.send_raw(line);
    b.run(20);
    let lines: Vec<Vec<u8>> = std::iter::from_fn(|| b.pc.recv_raw()).collect();
    assert!(
        lines.iter().any(|l| l.starts_with(b"c$")),
        "{:?}",
        lines
            .iter()
            .map(|l| String::from_utf8_lossy(l))
            .collect::<Vec<_>>()
    );
    let error = error_texts(&lines)
        .into_iter()
        .next()
        .expect("an error message");
    assert!(error.contains("0x09"), "{error}");
    assert_eq!(b.robot.firmware.stats().rejected, 1);
}

/// The error messages the robot has sent back since the last look.
fn errors(b: &mut Bench) -> Vec<String> {
    error_texts(&std::iter::from_fn(|| b.pc.recv_raw()).collect::<Vec<_>>())
}

/// The texts of the error messages among `lines` from the robot.
fn error_texts(lines: &[Vec<u8>]) -> Vec<String> {
    lines
        .iter()
        .filter_map(
            |l| match tractor_crab::protocol::decode(l.trim_ascii_end()).ok()? {
                tractor_crab::protocol::Message::Data(p) if p.target == Address::Error => {
                    Some(p.text())
                }
                _ => None,
            },
        )
        .collect()
}

#[test]
fn a_move_too_long_for_the_firmware_times_out_but_its_parts_do_not() {
    use tractor_crab::plan::walls::{Limits, keep_on_pitch};
    // Facing +y (right is +x) near our end: 2.4 m along the pitch, clear
    // of every wall.
    let long = [Instruction::Strait(2400)];
    let at = DVec2::new(-1300.0, 0.0);
    let heading = std::f64::consts::FRAC_PI_2;
    let mut one = Bench::new(7);
    one.physics.place_robot(0, at, heading);
    one.send(&long);
    one.run(9000);
    let e = errors(&mut one);
    assert_eq!(
        e,
        ["STRAIT 2400 timed out after 6000ms"],
        "one STRAIT of 2.4 m times out after 6 s"
    );
    let limits = Limits {
        half: DVec2::new(1455.0, 1065.0),
        wall_clear: 0.0,
        longest_move: 1800.0,
    };
    let parts = keep_on_pitch(at, heading, limits, &long).expect("split");
    assert_eq!(
        parts,
        [Instruction::Strait(1200), Instruction::Strait(1200)]
    );
    let mut two = Bench::new(7);
    two.physics.place_robot(0, at, heading);
    two.send(&parts);
    two.run(12000);
    assert_eq!(errors(&mut two), Vec::<String>::new());
    let (end, _) = two.pose();
    assert!(
        (end.x - at.x - 2400.0).abs() < 150.0,
        "the parts cover the 2.4 m: ended at {end:?}"
    );
}
