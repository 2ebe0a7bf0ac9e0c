//! A simulated robot: the firmware model driving a physics body through its
//! `Hal`, and its end of the radio.
//!
//! Each millisecond the robot reads what the radio brought, integrates its
//! wheels (each with its own strength and a little noise, so the
//! firmware's auto-correction has work to do) into encoder counts, runs one
//! firmware main loop and sends what the firmware wrote. At each physics
//! step the wheels' mean speeds become the body's sideways motion and spin;
//! the grabber motor moves the arms and a kicker switched on kicks.

use glam::DVec2;

use super::params::SimParams;
use super::physics::Physics;
use crate::comms::ChannelEndpoint;
use crate::firmware::body::{BodyParams, KinematicBody, Pose};
use crate::firmware::{Firmware, profile::RobotProfile};
use crate::protocol::Address;

/// The hardware of a robot `params` describes, as the firmware sees it:
/// the firmware's own kinematic body, with each wheel's strength drawn
/// within `motor_asymmetry` of 1 and `motor_noise` on every step.
pub fn hardware(params: &SimParams, seed: u64) -> KinematicBody {
    let mut rng = fastrand::Rng::with_seed(seed);
    let a = params.motor_asymmetry;
    let body = BodyParams {
        counts_per_s: params.counts_per_s,
        mm_per_count: params.mm_per_count,
        lever_mm: params.lever_mm,
        strength: std::array::from_fn(|_| 1.0 + a * (2.0 * rng.f64() - 1.0)),
        noise: params.motor_noise,
    };
    // The physics moves the robot: the body only counts its encoders.
    KinematicBody::seeded(body, Pose::default(), rng.u64(..)).wheels_only()
}

/// One simulated robot.
pub struct SimRobot {
    /// Its firmware.
    pub firmware: Firmware,
    /// Its hardware (its pose stays put: the physics has the body).
    pub hal: KinematicBody,
    /// Its body in the physics.
    pub body: usize,
    radio: ChannelEndpoint,
    kicker_was: bool,
    speeds: [f64; 4],
    ms: u32,
    mm_per_count: f64,
    lever_mm: f64,
    /// Kicks that hit the ball.
    pub kicks: u32,
}

impl SimRobot {
    /// A robot answering to `id`, on physics body `body`, hearing `radio`.
    pub fn new(
        id: Address,
        profile: RobotProfile,
        body: usize,
        radio: ChannelEndpoint,
        params: &SimParams,
        seed: u64,
    ) -> SimRobot {
        SimRobot {
            firmware: Firmware::new(id, profile),
            hal: hardware(params, seed),
            body,
            radio,
            kicker_was: false,
            speeds: [0.0; 4],
            ms: 0,
            mm_per_count: params.mm_per_count,
            lever_mm: params.lever_mm,
            kicks: 0,
        }
    }

    /// One millisecond of the robot: radio in, wheels, a firmware loop,
    /// radio out, the kicker.
    pub fn tick_ms(&mut self, physics: &mut Physics) {
        while let Some(bytes) = self.radio.recv_raw() {
            let now = crate::firmware::hal::Hal::now_ms(&self.hal);
            self.firmware.receive(&bytes, now);
        }
        let s = self.hal.advance(1000);
        for (acc, v) in self.speeds.iter_mut().zip(s) {
            *acc += v;
        }
        self.ms += 1;
        self.firmware.step(&mut self.hal);
        while let Some(line) = self.firmware.next_output() {
            self.radio.send_raw(line.to_vec());
        }
        while self.firmware.next_event().is_some() {}
        let kicker = self.hal.kicker();
        if kicker && !self.kicker_was && physics.kick(self.body) {
            self.kicks += 1;
        }
        self.kicker_was = kicker;
    }

    /// Hand the wheels' mean speeds since the last physics step to the body.
    pub fn drive(&mut self, physics: &mut Physics, dt: f64) {
        let n = f64::from(self.ms.max(1));
        let s = self.speeds.map(|v| v / n * self.mm_per_count);
        let (front, back) = ((s[0] + s[1]) / 2.0, (s[2] + s[3]) / 2.0);
        let sideways = (front + back) / 2.0;
        // Front faster than back to the right turns the robot clockwise.
        let spin = (back - front) / (2.0 * self.lever_mm);
        physics.drive(self.body, sideways, spin, self.hal.grabber(), dt);
        self.speeds = [0.0; 4];
        self.ms = 0;
    }

    /// Scale every wheel's strength, for a robot with weaker motors.
    pub fn weaken(&mut self, strength: f64) {
        for s in &mut self.hal.params.strength {
            *s *= strength;
        }
    }

    /// Where the robot is and faces.
    pub fn pose(&self, physics: &Physics) -> (DVec2, f64) {
        physics.robot_pose(self.body)
    }
}
