//! The world model: entities, detections in, smoothed poses out, frames, game state.
//!
//! - [`pitch`]: the pitch asset (geometry, calibration, colours);
//! - [`geometry`]: homographies, parallax, angles;
//! - [`filter`]: Kalman filters, the jump gate, tracks;
//! - [`frames`]: the team frame (our goal at -x) and switching sides;
//! - [`game_state`]: stopped, normal, kickoff and penalty, and how they change;
//! - [`operator`]: the terminal commands of a live run;
//! - [`systems`]: the thin systems and the [`WorldPlugin`].

pub mod control;
pub mod filter;
pub mod frames;
pub mod game_state;
pub mod geometry;
pub mod operator;
pub mod pitch;
pub mod systems;
pub mod vision_params;

use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};

pub use filter::{Freshness, Track, TrackParams};
pub use frames::{Sides, SwitchSides};
pub use game_state::{GameState, GameStateChanged, SetGameState, StateSource, Team};
pub use pitch::Pitch;
pub use systems::{OurColor, WorldPlugin, WorldSystems};

/// The built-in world parameters.
pub const WORLD_PARAMS: &str = include_str!("../../assets/world.ron");

/// Errors loading world assets (pitch files, parameters).
pub type WorldError = crate::assets::AssetError;

pub use crate::assets::parse_ron;

/// A team's colour (the centre dot of its robots' plates).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum TeamColor {
    /// Blue (`b`).
    #[value(alias = "b")]
    Blue,
    /// Yellow (`y`).
    #[value(alias = "y")]
    Yellow,
}

impl TeamColor {
    /// The other team's colour.
    pub fn other(self) -> TeamColor {
        match self {
            TeamColor::Blue => TeamColor::Yellow,
            TeamColor::Yellow => TeamColor::Blue,
        }
    }
}

/// A robot's plate colour (the majority of its corner dots).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlateColor {
    /// Green corner dots.
    Green,
    /// Pink corner dots.
    Pink,
}

/// A side of the pitch as the camera sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// The left of the camera image (-x).
    Left,
    /// The right of the camera image (+x).
    Right,
}

impl Side {
    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// -1 for left, +1 for right: the sign of its goal line's x.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => -1.0,
            Side::Right => 1.0,
        }
    }

    /// `left` or `right`, as recordings name it.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }

    /// The side `name` names ([`Side::name`]).
    pub fn named(name: &str) -> Option<Side> {
        [Side::Left, Side::Right]
            .into_iter()
            .find(|s| s.name() == name)
    }
}

/// World parameters (`assets/world.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Resource)]
#[serde(deny_unknown_fields)]
pub struct WorldParams {
    /// Smoothing of the ball.
    pub ball: TrackParams,
    /// Smoothing of robots.
    pub robots: TrackParams,
    /// Seconds estimates are predicted past now.
    pub vision_delay: f64,
    /// A ball detection this close (mm) to a plate centre is a misdetection.
    pub ball_on_plate: f64,
    /// Distance (mm) the ball must move to end a kickoff or penalty.
    pub restart_moved: f64,
    /// Our defender's plate colour.
    pub defender_plate: PlateColor,
    /// Our attacker's plate colour.
    pub attacker_plate: PlateColor,
    /// Ticks per second of a live run.
    pub tick_rate: f64,
}

impl WorldParams {
    /// Parse and check parameters; `origin` names them in errors.
    pub fn parse(text: &str, origin: &str) -> Result<WorldParams, WorldError> {
        let p: WorldParams = parse_ron(text, origin)?;
        let invalid = |field: &'static str, reason: String| WorldError::Invalid {
            path: origin.to_string(),
            field,
            reason,
        };
        for (name, t) in [("ball", &p.ball), ("robots", &p.robots)] {
            let ok = [
                t.position.process,
                t.position.measurement,
                t.heading.process,
                t.heading.measurement,
                t.max_speed,
            ]
            .iter()
            .all(|v| v.is_finite() && *v > 0.0);
            if !ok {
                return Err(invalid(
                    if name == "ball" { "ball" } else { "robots" },
                    "noise figures and max_speed must be positive".into(),
                ));
            }
            if !(t.stale_after > 0.0 && t.lost_after > t.stale_after) {
                return Err(invalid(
                    if name == "ball" {
                        "ball.lost_after"
                    } else {
                        "robots.lost_after"
                    },
                    format!(
                        "need 0 < stale_after < lost_after, have {} and {}",
                        t.stale_after, t.lost_after
                    ),
                ));
            }
        }
        let scatter = p.robots.still_heading.and_then(|s| s.scatter);
        if let Some(s) = scatter.filter(|s| {
            !(s.times.is_finite() && s.times > 0.0 && s.window.is_finite() && s.window > 0.0)
        }) {
            return Err(invalid(
                "robots.still_heading.scatter",
                format!(
                    "times and window must be positive, have {} and {}",
                    s.times, s.window
                ),
            ));
        }
        if p.defender_plate == p.attacker_plate {
            return Err(invalid(
                "attacker_plate",
                "our two robots need different plate colours".into(),
            ));
        }
        if !(p.tick_rate.is_finite() && p.tick_rate > 0.0 && p.tick_rate <= 1000.0) {
            return Err(invalid(
                "tick_rate",
                format!("{} is not between 0 and 1000 per second", p.tick_rate),
            ));
        }
        if !(p.vision_delay >= 0.0 && p.ball_on_plate >= 0.0 && p.restart_moved >= 0.0) {
            return Err(invalid(
                "vision_delay",
                "delays and distances must not be negative".into(),
            ));
        }
        Ok(p)
    }
}

impl Default for WorldParams {
    fn default() -> Self {
        // The built-in parameters are tested to parse and validate.
        WorldParams::parse(WORLD_PARAMS, "built-in world.ron")
            .unwrap_or_else(|e| panic!("the built-in world parameters are broken: {e}"))
    }
}

/// What the camera saw of the ball in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallDetection {
    /// Pixel position in the input frame.
    pub px: DVec2,
    /// Pitch position, mm.
    pub mm: DVec2,
}

/// What the camera saw of one robot's plate in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotDetection {
    /// The team colour of the centre dot.
    pub team: TeamColor,
    /// The plate colour (majority of the corner dots).
    pub plate: PlateColor,
    /// Pixel position of the plate centre in the input frame.
    pub px: DVec2,
    /// Pitch position of the plate centre, mm, not yet corrected for the
    /// plate's height (the world model does that).
    pub mm: DVec2,
    /// Heading in the pitch frame, radians.
    pub heading: f64,
}

/// One frame's detections: the contract between vision and the world model.
#[derive(Debug, Clone, PartialEq, Message)]
pub struct Detections {
    /// When the frame was captured, seconds on the bevy `Time` clock.
    pub captured_at: f64,
    /// The ball, if seen.
    pub ball: Option<BallDetection>,
    /// The plates seen.
    pub robots: Vec<RobotDetection>,
}

/// The ball.
#[derive(Debug, Clone, Copy, Default, Component)]
pub struct Ball;

/// A robot, by team colour and plate colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Component)]
pub struct Robot {
    /// Its team's colour.
    pub team: TeamColor,
    /// Its plate colour.
    pub plate: PlateColor,
}

/// One of our robots, and the radio target it answers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Component)]
pub struct Controlled {
    /// `1` (defender) or `2` (attacker).
    pub link: crate::protocol::Address,
}

/// A goal, with its mouth's geometry.
#[derive(Debug, Clone, Copy, PartialEq, Component)]
pub struct Goal {
    /// The side of the image it is on.
    pub side: Side,
    /// Whether we defend it.
    pub ours: bool,
    /// The centre of its mouth, pitch frame, mm.
    pub centre: DVec2,
    /// The mouth's width, mm.
    pub mouth: f64,
}

impl Goal {
    /// The goal on `side` of a pitch.
    pub fn of(side: Side, ours: bool, pitch: &pitch::PitchSpec) -> Goal {
        Goal {
            side,
            ours,
            centre: DVec2::new(side.sign() * pitch.length / 2.0, 0.0),
            mouth: pitch.goal_mouth,
        }
    }
}

/// Where something is, in the pitch frame and in the team frame, mm.
#[derive(Debug, Clone, Copy, PartialEq, Default, Component)]
pub struct Pose {
    /// Pitch frame.
    pub pitch: DVec2,
    /// Team frame (our goal at -x).
    pub team: DVec2,
}

/// How fast it moves, mm/s, in both frames.
#[derive(Debug, Clone, Copy, PartialEq, Default, Component)]
pub struct Velocity {
    /// Pitch frame.
    pub pitch: DVec2,
    /// Team frame.
    pub team: DVec2,
}

/// Which way a robot faces, radians in (-pi, pi], in both frames.
#[derive(Debug, Clone, Copy, PartialEq, Default, Component)]
pub struct Heading {
    /// Pitch frame.
    pub pitch: f64,
    /// Team frame.
    pub team: f64,
}

/// The filter state of a tracked object, its freshness and last raw detection.
#[derive(Debug, Clone, Default, Component)]
pub struct Tracking {
    /// The filter.
    pub track: Track,
    /// How current it is.
    pub freshness: Freshness,
    /// The last detection (mm, pitch frame, corrected), for the console.
    pub raw: Option<DVec2>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_parameters_load() {
        let p = WorldParams::default();
        assert_eq!(p.ball.max_speed, 3000.0);
        assert_eq!(p.defender_plate, PlateColor::Green);
        assert_eq!(p.tick_rate, 30.0);
        let still = p.robots.still_heading.unwrap();
        assert!(still.scatter.is_some(), "the heading's noise is learnt");
    }

    #[test]
    fn bad_parameters_are_refused_with_the_field() {
        let text = WORLD_PARAMS.replacen("attacker_plate: pink", "attacker_plate: green", 1);
        let err = WorldParams::parse(&text, "w.ron").unwrap_err().to_string();
        assert!(err.contains("attacker_plate"), "{err}");
        let text = WORLD_PARAMS.replacen("lost_after: 2.0", "lost_after: 0.1", 1);
        assert!(
            WorldParams::parse(&text, "w.ron")
                .unwrap_err()
                .to_string()
                .contains("lost_after")
        );
        let text = WORLD_PARAMS.replacen("times: 3.0", "times: 0.0", 1);
        let err = WorldParams::parse(&text, "w.ron").unwrap_err().to_string();
        assert!(err.contains("robots.still_heading.scatter"), "{err}");
        let text = WORLD_PARAMS.replacen("tick_rate: 30.0", "tick_rate: 30.0 x", 1);
        assert!(
            WorldParams::parse(&text, "w.ron")
                .unwrap_err()
                .to_string()
                .starts_with("w.ron:")
        );
    }
}
