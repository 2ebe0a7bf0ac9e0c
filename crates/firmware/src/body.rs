//! A simple kinematic robot body: wheel powers become motion and encoder counts.
//!
//! It is the minimal [`Hal`] behind `crab robot` and the firmware's tests;
//! the simulator's rigid body comes later. Each wheel turns at a speed
//! proportional to its power (times its strength, so one side can be made
//! weaker), rolling along the robot's right axis. The front pair sits
//! `lever_mm` ahead of the centre and the back pair as far behind, so the
//! mean of the pairs moves the robot sideways and their difference spins it.
//! Deterministic: noise (`BodyParams::noise`, none by default) draws from
//! the body's seed. The simulator uses it as its robots' `Hal` and hands
//! the wheel speeds to a rigid body instead of this pose.

use super::hal::{Hal, MAX_POWER, Wheel};

/// A pose in the pitch frame: mm, and radians counter-clockwise from +x.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// x, mm.
    pub x: f64,
    /// y, mm.
    pub y: f64,
    /// The direction the robot faces.
    pub heading: f64,
}

/// Figures of the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyParams {
    /// Encoder counts per second of a wheel at full power.
    pub counts_per_s: f64,
    /// Millimetres a wheel rolls per encoder count.
    pub mm_per_count: f64,
    /// Distance of each wheel pair from the centre along the forward axis, mm.
    pub lever_mm: f64,
    /// Each wheel's strength (1.0 = nominal), in [`Wheel`] order.
    pub strength: [f64; 4],
    /// Each wheel's speed varies by up to this share, anew every step.
    pub noise: f64,
}

impl Default for BodyParams {
    /// Figures fitted to the Tractor Crab's odometry tables: 2.8 mm a wheel
    /// count puts a 500 mm STRAIT within 1% of the distance table, and a
    /// 100 mm lever every point of the rotation table from 45 to 270 degrees
    /// within 3 degrees. About 340 mm/s at full power.
    fn default() -> Self {
        BodyParams {
            counts_per_s: 120.0,
            mm_per_count: 2.8,
            lever_mm: 100.0,
            strength: [1.0; 4],
            noise: 0.0,
        }
    }
}

/// The body, its clock and its actuators.
#[derive(Debug, Clone)]
pub struct KinematicBody {
    /// Its figures.
    pub params: BodyParams,
    /// Where it is.
    pub pose: Pose,
    clock_us: u64,
    counts: [f64; 4],
    wheels: [i16; 4],
    grabber: i16,
    kicker: bool,
    rng: fastrand::Rng,
    moves: bool,
}

impl KinematicBody {
    /// A body at `pose`, clock at zero, motors off.
    pub fn new(params: BodyParams, pose: Pose) -> KinematicBody {
        KinematicBody::seeded(params, pose, 0)
    }

    /// A body whose noise draws from `seed`.
    pub fn seeded(params: BodyParams, pose: Pose, seed: u64) -> KinematicBody {
        KinematicBody {
            params,
            pose,
            clock_us: 0,
            counts: [0.0; 4],
            wheels: [0; 4],
            grabber: 0,
            kicker: false,
            rng: fastrand::Rng::with_seed(seed),
            moves: true,
        }
    }

    /// Move the clock on by `dt_us` microseconds, integrating the motion;
    /// returns each wheel's speed over the step, counts a second.
    pub fn advance(&mut self, dt_us: u64) -> [f64; 4] {
        let dt = dt_us as f64 / 1e6;
        let noise = self.params.noise;
        let speed: [f64; 4] = core::array::from_fn(|i| {
            let jitter = if noise > 0.0 {
                1.0 + noise * (2.0 * self.rng.f64() - 1.0)
            } else {
                1.0
            };
            f64::from(self.wheels[i]) / f64::from(MAX_POWER)
                * self.params.counts_per_s
                * self.params.strength[i]
                * jitter
        });
        for (count, v) in self.counts.iter_mut().zip(speed) {
            *count += v * dt;
        }
        if self.moves {
            self.move_pose(&speed, dt);
        }
        self.clock_us += dt_us;
        speed
    }

    /// Integrate the pose over `dt` seconds at the wheel speeds `speed`.
    fn move_pose(&mut self, speed: &[f64; 4], dt: f64) {
        let pair = |front: bool| {
            Wheel::ALL
                .iter()
                .filter(|w| w.is_front() == front)
                .map(|&w| speed[w as usize])
                .sum::<f64>()
                / 2.0
                * self.params.mm_per_count
        };
        let (front, back) = (pair(true), pair(false));
        let sideways = (front + back) / 2.0;
        // Front faster than back to the right turns the robot clockwise.
        let omega = (back - front) / (2.0 * self.params.lever_mm);
        // Integrate at the mid-point heading for accuracy over long steps.
        let mid = self.pose.heading + omega * dt / 2.0;
        self.pose.x += sideways * dt * libm::sin(mid);
        self.pose.y -= sideways * dt * libm::cos(mid);
        self.pose.heading = crate::geometry::wrap_angle(self.pose.heading + omega * dt);
    }

    /// The same body with its pose left where it is: `advance` then only
    /// counts the encoders and returns the wheel speeds, for a host that
    /// moves the robot itself (the simulator's rigid body). It saves the
    /// pose's trigonometry on every step.
    pub fn wheels_only(mut self) -> KinematicBody {
        self.moves = false;
        self
    }

    /// The body's clock in microseconds.
    pub fn clock_us(&self) -> u64 {
        self.clock_us
    }

    /// The wheel powers last set.
    pub fn wheels(&self) -> [i16; 4] {
        self.wheels
    }

    /// The grabber power last set.
    pub fn grabber(&self) -> i16 {
        self.grabber
    }

    /// Whether the kicker is on.
    pub fn kicker(&self) -> bool {
        self.kicker
    }
}

/// Run `firmware` on `body` for `ms` milliseconds of body time, one main
/// loop per millisecond, feeding it nothing.
pub fn run_for(firmware: &mut super::Firmware, body: &mut KinematicBody, ms: u32) {
    for _ in 0..ms {
        body.advance(1000);
        firmware.step(body);
    }
}

impl Hal for KinematicBody {
    fn now_ms(&self) -> u32 {
        // Wraps like millis() does.
        (self.clock_us / 1000) as u32
    }

    fn encoders(&self) -> [i32; 4] {
        self.counts.map(|c| libm::trunc(c) as i32)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_power_moves_right_and_counts_up() {
        let mut body = KinematicBody::new(BodyParams::default(), Pose::default());
        body.set_wheels([255; 4]);
        body.advance(1_000_000);
        assert_eq!(body.encoders(), [120; 4]);
        // Facing +x, the robot's right is -y.
        assert!((body.pose.y + 336.0).abs() < 1e-6, "{:?}", body.pose);
        assert!(body.pose.x.abs() < 1e-9);
        assert_eq!(body.now_ms(), 1000);
    }

    #[test]
    fn a_wheels_only_body_counts_the_same_and_stays_put() {
        let params = BodyParams {
            noise: 0.05,
            ..BodyParams::default()
        };
        let mut moving = KinematicBody::seeded(params, Pose::default(), 7);
        let mut still = KinematicBody::seeded(params, Pose::default(), 7).wheels_only();
        for b in [&mut moving, &mut still] {
            b.set_wheels([255, 200, -100, 50]);
        }
        for _ in 0..500 {
            assert_eq!(moving.advance(1000), still.advance(1000));
        }
        assert_eq!(moving.encoders(), still.encoders());
        assert_ne!(moving.pose, Pose::default());
        assert_eq!(still.pose, Pose::default());
    }

    #[test]
    fn front_pushing_right_spins_clockwise() {
        let mut body = KinematicBody::new(BodyParams::default(), Pose::default());
        body.set_wheels([255, 255, -255, -255]);
        body.advance(100_000);
        assert!(body.pose.heading < 0.0);
        // 12 counts a wheel: 12 * 2.8 mm / 100 mm radians.
        assert!((body.pose.heading + 12.0 * 2.8 / 100.0).abs() < 1e-9);
        assert!(body.pose.x.abs() < 1e-9 && body.pose.y.abs() < 1e-9);
    }

    #[test]
    fn powers_are_clamped() {
        let mut body = KinematicBody::new(BodyParams::default(), Pose::default());
        body.set_wheels([1000, -1000, 0, 0]);
        assert_eq!(body.wheels(), [255, -255, 0, 0]);
    }
}
