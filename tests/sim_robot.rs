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
        let params = SimParams::default();
        let mut physics = Physics::new(&Pitch::built_in(0).unwrap(), &params, 0.005);
        let body = physics.add_robot(DVec2::new(-500.0, 0.0), 0.0);
        physics.place_ball(DVec2::new(1000.0, 600.0), DVec2::ZERO);
        let (pc, far) = ChannelEndpoint::pair();
        let robot = SimRobot::new(
            Address::Defender,
            RobotProfile::default(),
            body,
            far,
            &params,
            seed,
        );
        Bench {
            physics,
            robot,
            pc,
            link: Link::new(Address::Defender, LinkConfig::default(), seed),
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
