//! Robot profiles from RON: `assets/robots/tractor_crab.ron` and the user's own.
//!
//! The types are the `crab-firmware` crate's ([`crab_firmware::profile`]);
//! loading parses the file, then checks it with [`RobotProfile::check`].

use std::path::Path;

pub use crab_firmware::profile::*;

use super::FirmwareError;

/// The built-in profile's text: the same figures as [`RobotProfile::default`].
pub const TRACTOR_CRAB: &str = include_str!("../../assets/robots/tractor_crab.ron");

/// The same robot with the team's final 2016 firmware, which runs the four
/// extension instructions: [`final_firmware`].
pub const TRACTOR_CRAB_FINAL: &str = include_str!("../../assets/robots/tractor_crab_final.ron");

/// The built-in profile with the extensions enabled, as the team's final
/// 2016 firmware ran: the figures of `assets/robots/tractor_crab_final.ron`.
pub fn final_firmware() -> RobotProfile {
    RobotProfile {
        extensions: true,
        name: heapless::String::try_from("Tractor Crab (final firmware)").unwrap_or_default(),
        ..RobotProfile::default()
    }
}

/// Read and check a profile file.
pub fn load(path: &Path) -> Result<RobotProfile, FirmwareError> {
    parse(&crate::assets::read(path)?, &path.display().to_string())
}

/// Parse and check profile text; `origin` names it in errors.
pub fn parse(text: &str, origin: &str) -> Result<RobotProfile, FirmwareError> {
    let profile: RobotProfile = crate::assets::parse_ron(text, origin)?;
    profile.check().map_err(|problem| FirmwareError::Invalid {
        path: origin.to_string(),
        field: problem.field(),
        reason: problem.to_string(),
    })?;
    Ok(profile)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ron_file_holds_the_built_in_figures() {
        assert_eq!(
            parse(TRACTOR_CRAB, "tractor_crab.ron").unwrap(),
            RobotProfile::default()
        );
    }

    #[test]
    fn the_final_firmware_file_differs_only_by_the_extensions() {
        let p = parse(TRACTOR_CRAB_FINAL, "tractor_crab_final.ron").unwrap();
        assert_eq!(p, final_firmware());
        assert!(p.extensions && !RobotProfile::default().extensions);
    }

    #[test]
    fn syntax_errors_name_line_and_column() {
        let text = TRACTOR_CRAB.replacen("name: \"Tractor Crab\",", "name: \"Tractor Crab\"", 1);
        let err = parse(&text, "x.ron").unwrap_err().to_string();
        assert!(err.starts_with("x.ron:"), "{err}");
        let text = TRACTOR_CRAB.replacen("brake_hold_counts: 3", "brake_hold_cuonts: 3", 1);
        let err = parse(&text, "x.ron").unwrap_err();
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
        let err = parse(&text, "x.ron").unwrap_err().to_string();
        assert!(err.contains("powers.drive") && err.contains("300"), "{err}");
        let text = TRACTOR_CRAB.replacen("(50, 45.0)", "(10, 45.0)", 1);
        let err = parse(&text, "x.ron").unwrap_err().to_string();
        assert!(
            err.contains("distance") && err.contains("increase"),
            "{err}"
        );
        let text = TRACTOR_CRAB.replacen("(below: 4,", "(below: 1,", 1);
        assert!(parse(&text, "x.ron").is_err());
    }

    #[test]
    fn missing_files_are_io_errors() {
        let err = load(Path::new("/no/such/profile.ron")).unwrap_err();
        assert!(matches!(err, FirmwareError::Io { .. }));
        assert!(err.to_string().contains("/no/such/profile.ron"));
    }
}
