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
use crate::firmware::hal::{Hal, MAX_POWER};
use crate::firmware::{Firmware, profile::RobotProfile};
use crate::protocol::Address;

/// The robot's hardware as the firmware sees it.
#[derive(Debug, Clone)]
pub struct SimHal {
    clock_us: u64,
    counts: [f64; 4],
    wheels: [i16; 4],
    grabber: i16,
    kicker: bool,
    strength: [f64; 4],
    noise: f64,
    counts_per_s: f64,
    rng: fastrand::Rng,
}

impl SimHal {
    /// Hardware with wheel strengths drawn within `asymmetry` of 1.
    pub fn new(params: &SimParams, seed: u64) -> SimHal {
        let mut rng = fastrand::Rng::with_seed(seed);
        let a = params.motor_asymmetry;
        let strength = std::array::from_fn(|_| 1.0 + a * (2.0 * rng.f64() - 1.0));
        SimHal {
            clock_us: 0,
            counts: [0.0; 4],
            wheels: [0; 4],
            grabber: 0,
            kicker: false,
            strength,
            noise: params.motor_noise,
            counts_per_s: params.counts_per_s,
            rng,
        }
    }

    /// Each wheel's strength.
    pub fn strength(&self) -> [f64; 4] {
        self.strength
    }

    /// One millisecond: the wheels turn (counts per second each), the clock moves on.
    pub fn advance_ms(&mut self) -> [f64; 4] {
        let mut speeds = [0.0; 4];
        for (i, s) in speeds.iter_mut().enumerate() {
            let jitter = 1.0 + self.noise * (2.0 * self.rng.f64() - 1.0);
            *s = f64::from(self.wheels[i]) / f64::from(MAX_POWER)
                * self.counts_per_s
                * self.strength[i]
                * jitter;
            self.counts[i] += *s / 1000.0;
        }
        self.clock_us += 1000;
        speeds
    }
}

impl Hal for SimHal {
    fn now_ms(&self) -> u32 {
        (self.clock_us / 1000) as u32
    }
    fn encoders(&self) -> [i32; 4] {
        self.counts.map(|c| c.trunc() as i32)
    }
    fn set_wheels(&mut self, powers: [i16; 4]) {
        self.wheels = powers.map(|p| p.clamp(-MAX_POWER, MAX_POWER));
    }
    fn set_grabber(&mut self, power: i16) {
        self.grabber = power.clamp(-MAX_POWER, MAX_POWER);
    }
    fn set_kicker(&mut self, on: bool) {
        self.kicker = on;
    }
}

/// One simulated robot.
pub struct SimRobot {
    /// Its firmware.
    pub firmware: Firmware,
    /// Its hardware.
    pub hal: SimHal,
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
            hal: SimHal::new(params, seed),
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
            let now = self.hal.now_ms();
            self.firmware.receive(&bytes, now);
        }
        let s = self.hal.advance_ms();
        for (acc, v) in self.speeds.iter_mut().zip(s) {
            *acc += v;
        }
        self.ms += 1;
        self.firmware.step(&mut self.hal);
        while let Some(line) = self.firmware.next_output() {
            self.radio.send_raw(line.to_vec());
        }
        while self.firmware.next_event().is_some() {}
        if self.hal.kicker && !self.kicker_was && physics.kick(self.body) {
            self.kicks += 1;
        }
        self.kicker_was = self.hal.kicker;
    }

    /// Hand the wheels' mean speeds since the last physics step to the body.
    pub fn drive(&mut self, physics: &mut Physics, dt: f64) {
        let n = f64::from(self.ms.max(1));
        let s = self.speeds.map(|v| v / n * self.mm_per_count);
        let (front, back) = ((s[0] + s[1]) / 2.0, (s[2] + s[3]) / 2.0);
        let sideways = (front + back) / 2.0;
        // Front faster than back to the right turns the robot clockwise.
        let spin = (back - front) / (2.0 * self.lever_mm);
        physics.drive(self.body, sideways, spin, self.hal.grabber, dt);
        self.speeds = [0.0; 4];
        self.ms = 0;
    }

    /// Where the robot is and faces.
    pub fn pose(&self, physics: &Physics) -> (DVec2, f64) {
        physics.robot_pose(self.body)
    }
}
