//! The robot profile: odometry, sequence durations, powers and thresholds.
//!
//! [`RobotProfile::default`] is the Tractor Crab as its 2016 firmware drove
//! it, compiled in, as a robot without a file system needs; the PC side
//! reads the same figures from `assets/robots/tractor_crab.ron` (a test keeps
//! the two equal) and may load another profile from RON. [`RobotProfile::check`]
//! says what is wrong with a profile, as a typed [`Problem`].

use core::fmt;

use serde::{Deserialize, Serialize};

use crate::odometry::{DISTANCE_2016, ROTATION_2016, Table, TableProblem};

/// Durations (ms) and limits of the low-level sequences ABI instructions compile to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sequences {
    /// KICK: the GRABBER_FORCE that puts the ball in front of the kicker.
    pub kick_force: u16,
    /// KICK: the part-way GRABBER_OPEN before the kick.
    pub kick_open_part: u16,
    /// KICK: the GRABBER_OPEN that finishes opening.
    pub kick_open_rest: u16,
    /// GRABBER_OPEN.
    pub grabber_open: u16,
    /// GRABBER_CLOSE: the first, moderate close.
    pub close_first: u16,
    /// GRABBER_CLOSE: the quick part-way reopen.
    pub close_reopen: u16,
    /// GRABBER_CLOSE: the forceful close that resets the kicker.
    pub close_force: u16,
    /// GRABBER_CLOSE: the final close.
    pub close_again: u16,
    /// The BRAKE after each STRAIT and SPIN.
    pub move_brake: u16,
    /// The smallest SPIN in arc-minutes; smaller non-zero SPINs are raised to it.
    pub min_spin: i16,
    /// The BRAKE after each move of the extension instructions (MV,
    /// HOLD_SPIN, ARC): 100 ms in the final 2016 firmware.
    #[serde(default = "extension_brake")]
    pub extension_brake: u16,
}

const fn extension_brake() -> u16 {
    100
}

/// Motor powers, 0 to 255.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Powers {
    /// Wheels while moving or spinning.
    pub drive: i16,
    /// Grabber motor opening.
    pub grabber_open: i16,
    /// Grabber motor closing.
    pub grabber_close: i16,
    /// Grabber motor closing hard.
    pub grabber_force: i16,
    /// Grabber motor while the robot moves or spins.
    pub grabber_hold: i16,
    /// A braking wheel driven back to its position.
    pub brake_hold: i16,
}

/// One step of the auto-correction table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorrectionStep {
    /// Applies while the lead in counts is below this.
    pub below: u32,
    /// The leading pair's power.
    pub power: i16,
}

/// Auto-correction of the leading wheel pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Correction {
    /// Whether to correct at all.
    pub enabled: bool,
    /// Steps by increasing lead.
    pub steps: heapless::Vec<CorrectionStep, 8>,
    /// The leading pair's power for a lead beyond the last step.
    pub beyond: i16,
}

impl Correction {
    /// The power for a pair that leads by `lead` counts (0: no lead, full power).
    pub fn power(&self, lead: u32, full: i16) -> i16 {
        if !self.enabled || lead == 0 {
            return full;
        }
        let cut = self
            .steps
            .iter()
            .find(|s| lead < s.below)
            .map_or(self.beyond, |s| s.power);
        cut.min(full)
    }
}

/// Everything the firmware needs to know about one robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotProfile {
    /// A name for logs.
    pub name: heapless::String<32>,
    /// Encoder sum to millimetres.
    pub distance: Table,
    /// Encoder sum to arc-minutes.
    pub rotation: Table,
    /// Sequence durations.
    pub sequences: Sequences,
    /// Motor powers.
    pub powers: Powers,
    /// Counts a braking wheel may drift before it is driven back.
    pub brake_hold_counts: u32,
    /// Auto-correction.
    pub correction: Correction,
    /// Milliseconds after which an unfinished STRAIT or SPIN is abandoned.
    pub move_timeout: u32,
    /// Minimum milliseconds between two debug or error messages.
    pub message_interval: u32,
    /// Milliseconds within which a packet identical to the last one run is
    /// taken for a resend: acknowledged, not run again.
    pub repeat_window: u32,
    /// Whether the robot runs the final 2016 firmware's extension
    /// instructions (MV, HOLD_SPIN, SPD_SET, ARC). Off by default: a robot
    /// with the spec's firmware rejects them as unknown opcodes.
    #[serde(default)]
    pub extensions: bool,
}

impl Default for RobotProfile {
    /// The Tractor Crab (SDP 2016 Group 11): the figures of
    /// `assets/robots/tractor_crab.ron`.
    fn default() -> Self {
        fn table(points: &[(u32, f32)], beyond: f32) -> Table {
            Table {
                points: points
                    .iter()
                    .copied()
                    .take(crate::odometry::MAX_POINTS)
                    .collect(),
                beyond,
            }
        }
        RobotProfile {
            name: heapless::String::try_from("Tractor Crab").unwrap_or_default(),
            distance: table(&DISTANCE_2016, 0.68),
            rotation: table(&ROTATION_2016, 18.0),
            sequences: Sequences {
                kick_force: 100,
                kick_open_part: 300,
                kick_open_rest: 600,
                grabber_open: 600,
                close_first: 400,
                close_reopen: 100,
                close_force: 600,
                close_again: 200,
                move_brake: 200,
                min_spin: 300,
                extension_brake: extension_brake(),
            },
            powers: Powers {
                drive: 255,
                grabber_open: 255,
                grabber_close: 50,
                grabber_force: 255,
                grabber_hold: 30,
                brake_hold: 100,
            },
            brake_hold_counts: 3,
            correction: Correction {
                enabled: true,
                steps: [(2, 230), (4, 204), (10, 178)]
                    .into_iter()
                    .map(|(below, power)| CorrectionStep { below, power })
                    .collect(),
                beyond: 127,
            },
            move_timeout: 6000,
            message_interval: 100,
            repeat_window: 10000,
            extensions: false,
        }
    }
}

/// What is wrong with a profile, with the field it is about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Problem {
    /// An odometry table that cannot be used.
    Table {
        /// `distance` or `rotation`.
        field: &'static str,
        /// What is wrong with it.
        problem: TableProblem,
    },
    /// A power outside 0-255.
    Power {
        /// The field.
        field: &'static str,
        /// Its value.
        value: i16,
    },
    /// A drive power of 0, which would never move the robot.
    NoDrive,
    /// Correction steps whose `below` does not increase.
    StepsNotIncreasing {
        /// The step's `below`.
        below: u32,
        /// The `below` it follows.
        after: u32,
    },
    /// A negative smallest spin.
    NegativeMinSpin,
    /// A move timeout of 0, which would end every move at once.
    NoMoveTimeout,
}

impl Problem {
    /// The profile field the problem is about.
    pub fn field(&self) -> &'static str {
        match self {
            Problem::Table { field, .. } | Problem::Power { field, .. } => field,
            Problem::NoDrive => "powers.drive",
            Problem::StepsNotIncreasing { .. } => "correction.steps",
            Problem::NegativeMinSpin => "sequences.min_spin",
            Problem::NoMoveTimeout => "move_timeout",
        }
    }
}

impl fmt::Display for Problem {
    /// What is wrong, without the field's name.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::Table { problem, .. } => problem.fmt(f),
            Problem::Power { value, .. } => write!(f, "{value} is not a power from 0 to 255"),
            Problem::NoDrive => f.write_str("0 would never move the robot"),
            Problem::StepsNotIncreasing { below, after } => {
                write!(f, "`below` must increase: {below} follows {after}")
            }
            Problem::NegativeMinSpin => f.write_str("must not be negative"),
            Problem::NoMoveTimeout => f.write_str("0 would end every move at once"),
        }
    }
}

impl RobotProfile {
    /// The first problem with the values, if any.
    pub fn check(&self) -> Result<(), Problem> {
        for (field, table) in [("distance", &self.distance), ("rotation", &self.rotation)] {
            if let Some(problem) = table.problem() {
                return Err(Problem::Table { field, problem });
            }
        }
        let p = &self.powers;
        let power = |field, value: i16| {
            if (0..=crate::MAX_POWER).contains(&value) {
                Ok(())
            } else {
                Err(Problem::Power { field, value })
            }
        };
        for (field, value) in [
            ("powers.drive", p.drive),
            ("powers.grabber_open", p.grabber_open),
            ("powers.grabber_close", p.grabber_close),
            ("powers.grabber_force", p.grabber_force),
            ("powers.grabber_hold", p.grabber_hold),
            ("powers.brake_hold", p.brake_hold),
            ("correction.beyond", self.correction.beyond),
        ] {
            power(field, value)?;
        }
        if p.drive == 0 {
            return Err(Problem::NoDrive);
        }
        let mut after = 0;
        for step in &self.correction.steps {
            if step.below <= after {
                return Err(Problem::StepsNotIncreasing {
                    below: step.below,
                    after,
                });
            }
            power("correction.steps", step.power)?;
            after = step.below;
        }
        if self.sequences.min_spin < 0 {
            return Err(Problem::NegativeMinSpin);
        }
        if self.move_timeout == 0 {
            return Err(Problem::NoMoveTimeout);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_profile_has_the_reference_figures_and_checks() {
        let p = RobotProfile::default();
        assert_eq!(p.name.as_str(), "Tractor Crab");
        assert_eq!(p.distance.points.len(), 11);
        assert_eq!(p.distance.value(750), 530.0);
        assert_eq!(p.rotation.value(700), 16200.0);
        assert_eq!(p.sequences.kick_open_part, 300);
        assert_eq!(p.powers.grabber_close, 50);
        assert_eq!(p.powers.grabber_hold, 30);
        assert_eq!(p.brake_hold_counts, 3);
        assert_eq!(p.check(), Ok(()));
    }

    #[test]
    fn correction_steps_follow_the_reference() {
        let c = RobotProfile::default().correction;
        assert_eq!(c.power(0, 255), 255);
        assert_eq!(c.power(1, 255), 230);
        assert_eq!(c.power(3, 255), 204);
        assert_eq!(c.power(9, 255), 178);
        assert_eq!(c.power(10, 255), 127);
        assert_eq!(c.power(500, 255), 127);
        assert_eq!(c.power(1, 200), 200);
    }

    #[test]
    fn bad_values_name_the_field() {
        let mut p = RobotProfile::default();
        p.powers.drive = 300;
        assert_eq!(
            p.check(),
            Err(Problem::Power {
                field: "powers.drive",
                value: 300
            })
        );
        let mut p = RobotProfile::default();
        p.powers.drive = 0;
        assert_eq!(p.check().map_err(|e| e.field()), Err("powers.drive"));
        let mut p = RobotProfile::default();
        p.correction.steps[1].below = 1;
        assert_eq!(
            p.check(),
            Err(Problem::StepsNotIncreasing { below: 1, after: 2 })
        );
        let mut p = RobotProfile::default();
        p.distance.points[1].0 = 10;
        let e = p.check().unwrap_err();
        assert_eq!(e.field(), "distance");
        assert!(std::string::ToString::to_string(&e).contains("increase"));
    }
}
