//! The robot profile: odometry, sequence durations, powers and thresholds, from RON.
//!
//! `assets/robots/tractor_crab.ron` is built in as the default. Loading
//! checks everything the firmware relies on, with errors that name the file
//! and, for syntax, the line and column.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::FirmwareError;
use super::odometry::Table;

/// The built-in profile's text.
pub const TRACTOR_CRAB: &str = include_str!("../../assets/robots/tractor_crab.ron");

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
}

impl Default for RobotProfile {
    fn default() -> Self {
        // The built-in profile is tested to parse and validate.
        RobotProfile::parse(TRACTOR_CRAB, "built-in tractor_crab.ron")
            .unwrap_or_else(|e| panic!("the built-in robot profile is broken: {e}"))
    }
}

impl RobotProfile {
    /// Read and check a profile file.
    pub fn load(path: &Path) -> Result<RobotProfile, FirmwareError> {
        RobotProfile::parse(&crate::assets::read(path)?, &path.display().to_string())
    }

    /// Parse and check profile text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<RobotProfile, FirmwareError> {
        let profile: RobotProfile = crate::assets::parse_ron(text, origin)?;
        profile
            .check()
            .map_err(|(field, reason)| FirmwareError::Invalid {
                path: origin.to_string(),
                field,
                reason,
            })?;
        Ok(profile)
    }

    /// The first problem with the values, as (field, reason).
    fn check(&self) -> Result<(), (&'static str, String)> {
        if let Some(p) = self.distance.problem() {
            return Err(("distance", p));
        }
        if let Some(p) = self.rotation.problem() {
            return Err(("rotation", p));
        }
        let p = &self.powers;
        for (field, value) in [
            ("powers.drive", p.drive),
            ("powers.grabber_open", p.grabber_open),
            ("powers.grabber_close", p.grabber_close),
            ("powers.grabber_force", p.grabber_force),
            ("powers.grabber_hold", p.grabber_hold),
            ("powers.brake_hold", p.brake_hold),
            ("correction.beyond", self.correction.beyond),
        ] {
            if !(0..=super::MAX_POWER).contains(&value) {
                return Err((field, format!("{value} is not a power from 0 to 255")));
            }
        }
        if p.drive == 0 {
            return Err(("powers.drive", "0 would never move the robot".into()));
        }
        let mut below = 0;
        for step in &self.correction.steps {
            if step.below <= below {
                return Err((
                    "correction.steps",
                    format!("`below` must increase: {} follows {below}", step.below),
                ));
            }
            if !(0..=super::MAX_POWER).contains(&step.power) {
                return Err((
                    "correction.steps",
                    format!("{} is not a power from 0 to 255", step.power),
                ));
            }
            below = step.below;
        }
        if self.sequences.min_spin < 0 {
            return Err(("sequences.min_spin", "must not be negative".into()));
        }
        if self.move_timeout == 0 {
            return Err(("move_timeout", "0 would end every move at once".into()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_profile_has_the_reference_figures() {
        let p = RobotProfile::default();
        assert_eq!(p.name.as_str(), "Tractor Crab");
        assert_eq!(p.distance.points.len(), 11);
        assert_eq!(p.distance.value(750), 530.0);
        assert_eq!(p.rotation.value(700), 16200.0);
        assert_eq!(p.sequences.kick_open_part, 300);
        assert_eq!(p.powers.grabber_close, 50);
        assert_eq!(p.powers.grabber_hold, 30);
        assert_eq!(p.brake_hold_counts, 3);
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
    fn syntax_errors_name_line_and_column() {
        let text = TRACTOR_CRAB.replacen("name: \"Tractor Crab\",", "name: \"Tractor Crab\"", 1);
        let err = RobotProfile::parse(&text, "x.ron").unwrap_err().to_string();
        assert!(err.starts_with("x.ron:"), "{err}");
        let text = TRACTOR_CRAB.replacen("brake_hold_counts: 3", "brake_hold_cuonts: 3", 1);
        let err = RobotProfile::parse(&text, "x.ron").unwrap_err();
        let FirmwareError::Parse { line, .. } = err else {
            panic!("{err}")
        };
        let expected = TRACTOR_CRAB
            .lines()
            .position(|l| l.contains("brake_hold_counts: 3"))
            .unwrap()
            + 1;
        assert_eq!(line, expected);
    }

    #[test]
    fn bad_values_name_the_field() {
        let text = TRACTOR_CRAB.replacen("drive: 255", "drive: 300", 1);
        let err = RobotProfile::parse(&text, "x.ron").unwrap_err().to_string();
        assert!(err.contains("powers.drive") && err.contains("300"), "{err}");
        let text = TRACTOR_CRAB.replacen("(50, 45.0)", "(10, 45.0)", 1);
        let err = RobotProfile::parse(&text, "x.ron").unwrap_err().to_string();
        assert!(
            err.contains("distance") && err.contains("increase"),
            "{err}"
        );
        let text = TRACTOR_CRAB.replacen("(below: 4,", "(below: 1,", 1);
        assert!(RobotProfile::parse(&text, "x.ron").is_err());
    }

    #[test]
    fn missing_files_are_io_errors() {
        let err = RobotProfile::load(Path::new("/no/such/profile.ron")).unwrap_err();
        assert!(matches!(err, FirmwareError::Io { .. }));
        assert!(err.to_string().contains("/no/such/profile.ron"));
    }
}
