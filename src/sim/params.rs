//! The simulator's figures: bodies, ball, motors, camera, radio and match.

use serde::{Deserialize, Serialize};

/// Everything the simulator needs besides the pitch and the plans; read
/// from `assets/sim.ron`, with these defaults for anything left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimParams {
    /// The robot's chassis, forward x sideways, mm.
    pub robot_size: (f64, f64),
    /// Robot mass, kg.
    pub robot_mass: f64,
    /// Length of each grabber arm, mm.
    pub arm_length: f64,
    /// Seconds for the grabbers to go from closed to open at full power.
    pub arm_travel_s: f64,
    /// Ball diameter, mm.
    pub ball_diameter: f64,
    /// Ball mass, kg.
    pub ball_mass: f64,
    /// Rolling friction: the ball's speed decays at this rate, 1/s.
    pub ball_damping: f64,
    /// Bounce off walls and robots.
    pub restitution: f64,
    /// Ball speed of a full kick (100 ms or more), mm/s.
    pub kick_speed: f64,
    /// Encoder counts per second of a wheel at full power.
    pub counts_per_s: f64,
    /// Millimetres a wheel rolls per encoder count.
    pub mm_per_count: f64,
    /// Distance of each wheel pair from the centre, mm.
    pub lever_mm: f64,
    /// Each robot's wheels are this much weaker or stronger, at most
    /// (drawn per robot from the seed).
    pub motor_asymmetry: f64,
    /// Relative noise on each wheel's speed, per millisecond.
    pub motor_noise: f64,
    /// Camera frames a second.
    pub camera_fps: f64,
    /// From capture to detections, s.
    pub vision_delay: f64,
    /// Position noise of a detection, mm (standard deviation).
    pub position_noise: f64,
    /// Heading noise of a detection, degrees (standard deviation).
    pub heading_noise: f64,
    /// Probability an object is missing from a frame.
    pub dropout: f64,
    /// Probability a frame shows a false ball instead of the real one.
    pub false_ball: f64,
    /// Probability a radio line is lost, each way.
    pub radio_loss: f64,
    /// Radio latency, ms.
    pub radio_latency_ms: u64,
    /// Length of a half, s.
    pub half_s: f64,
    /// Whether the simulated robots run the final 2016 firmware's extension
    /// instructions (MV, HOLD_SPIN, SPD_SET, ARC). Both teams' robots are
    /// the same; a plan that never sends them (`seed.ron`) plays as on the
    /// spec's firmware.
    pub extensions: bool,
    /// Whether the simulated robots' odometry tables are fitted to the
    /// simulated body, as a team calibrates its robot. The body is linear
    /// (no start-up slip), so the 2016 tables of `tractor_crab.ron` (false)
    /// make it go about 30% short on a 100 mm STRAIT and turn about 25% too
    /// far on a 25 degree SPIN.
    pub calibrated: bool,
    /// The wheel strength of our (defender, attacker), times the drawn
    /// asymmetry: `(0.8, 1.0)` makes our defender's motors 20% weaker.
    pub our_motor_strength: (f64, f64),
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            robot_size: (220.0, 220.0),
            robot_mass: 1.5,
            arm_length: 140.0,
            arm_travel_s: 0.6,
            ball_diameter: 50.0,
            ball_mass: 0.06,
            ball_damping: 0.5,
            restitution: 0.6,
            kick_speed: 2500.0,
            counts_per_s: 120.0,
            mm_per_count: 2.8,
            lever_mm: 100.0,
            motor_asymmetry: 0.05,
            motor_noise: 0.05,
            camera_fps: 25.0,
            vision_delay: 0.035,
            position_noise: 3.0,
            heading_noise: 2.0,
            dropout: 0.02,
            false_ball: 0.005,
            radio_loss: 0.03,
            radio_latency_ms: 10,
            half_s: 300.0,
            extensions: true,
            calibrated: true,
            our_motor_strength: (1.0, 1.0),
        }
    }
}

impl SimParams {
    /// Read a simulator file; errors carry `file:line:col`.
    pub fn parse(text: &str, origin: &str) -> Result<SimParams, crate::assets::AssetError> {
        let p: SimParams = crate::assets::parse_ron(text, origin)?;
        let bad = |field: &'static str, why: &str| {
            Err(crate::assets::AssetError::Invalid {
                path: origin.to_string(),
                field,
                reason: why.to_string(),
            })
        };
        let positive = [
            ("robot_mass", p.robot_mass),
            ("arm_length", p.arm_length),
            ("arm_travel_s", p.arm_travel_s),
            ("ball_diameter", p.ball_diameter),
            ("ball_mass", p.ball_mass),
            ("counts_per_s", p.counts_per_s),
            ("mm_per_count", p.mm_per_count),
            ("lever_mm", p.lever_mm),
            ("camera_fps", p.camera_fps),
            ("half_s", p.half_s),
            ("our_motor_strength", p.our_motor_strength.0),
            ("our_motor_strength", p.our_motor_strength.1),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, "must be a positive number");
            }
        }
        for (field, v) in [
            ("dropout", p.dropout),
            ("false_ball", p.false_ball),
            ("radio_loss", p.radio_loss),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return bad(field, "is a probability, from 0 to 1");
            }
        }
        Ok(p)
    }

    /// The profile the simulated robots run: the built-in one (with the
    /// extensions when `extensions`), its odometry fitted to the body when
    /// `calibrated`.
    pub fn robot_profile(&self) -> crate::firmware::RobotProfile {
        use crate::firmware::odometry::Table;
        let mut p = if self.extensions {
            crate::firmware::profile::final_firmware()
        } else {
            crate::firmware::RobotProfile::default()
        };
        if self.calibrated {
            // The encoder sum counts all four wheels; a spin turns each
            // wheel's travel over the lever.
            let mm = self.mm_per_count / 4.0;
            let linear = |per_count: f64| Table {
                points: [(0, 0.0)].into_iter().collect(),
                beyond: per_count as f32,
            };
            p.distance = linear(mm);
            p.rotation = linear((mm / self.lever_mm).to_degrees() * 60.0);
        }
        p
    }

    /// The shipped `assets/sim.ron`.
    pub fn built_in() -> SimParams {
        SimParams::parse(BUILT_IN, "assets/sim.ron").unwrap_or_default()
    }
}

/// The shipped simulator file.
pub const BUILT_IN: &str = include_str!("../../assets/sim.ron");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_file_is_the_defaults_and_typos_are_placed() {
        assert_eq!(
            SimParams::parse(BUILT_IN, "sim.ron").unwrap(),
            SimParams::default()
        );
        let e = SimParams::parse("(robot_mas: 1.0)", "x.ron")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.ron:1:") && e.contains("robot_mass"), "{e}");
        let e = SimParams::parse("(dropout: 2.0)", "x.ron")
            .unwrap_err()
            .to_string();
        assert!(e.contains("dropout"), "{e}");
    }
}
