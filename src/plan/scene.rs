//! Scene files: a frozen moment of a match for `crab explain` and tests (decided by the planner in `plan/explain.rs`).
//!
//! ```ron
//! (
//!     state: Normal,           // Stopped, Normal, KickoffUs, KickoffThem, PenaltyUs, PenaltyThem
//!     our_color: blue,         // blue or yellow
//!     our_goal: left,          // left or right, as the camera sees it
//!     ball: Some((at: (-300, 200), velocity: (-800, 0))),   // pitch frame, mm and mm/s; or None
//!     robots: [
//!         // pitch frame: mm, heading in degrees counter-clockwise from +x
//!         (team: blue, plate: green, at: (-1100, 0), heading: 90, grabbers: open),
//!         (team: yellow, plate: pink, at: (500, -100), heading: 180),
//!     ],
//! )
//! ```
//! `grabbers` (default `open`) matters only for our robots: with closed
//! grabbers a robot holds the ball when it is close (the plan's beliefs).
//! Our defender wears the green plate, the attacker pink.

use serde::Deserialize;

use super::spec::GameStateSpec;
use crate::assets::AssetError;
use crate::world::{PlateColor, Side, TeamColor};

/// The ball in a scene.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneBall {
    /// Pitch-frame position, mm.
    pub at: (f64, f64),
    /// Pitch-frame velocity, mm/s.
    #[serde(default)]
    pub velocity: (f64, f64),
}

/// Believed grabber state in a scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SceneGrabbers {
    /// Open.
    #[default]
    Open,
    /// Closed.
    Closed,
}

/// A robot in a scene.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneRobot {
    /// Team colour.
    pub team: TeamColor,
    /// Plate colour.
    pub plate: PlateColor,
    /// Pitch-frame position, mm.
    pub at: (f64, f64),
    /// Pitch-frame heading, degrees counter-clockwise from +x.
    pub heading: f64,
    /// Believed grabbers.
    #[serde(default)]
    pub grabbers: SceneGrabbers,
}

/// A scene file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The game state.
    pub state: GameStateSpec,
    /// Our colour.
    pub our_color: TeamColor,
    /// Our goal's side.
    pub our_goal: Side,
    /// The ball, if seen.
    pub ball: Option<SceneBall>,
    /// The robots seen.
    pub robots: Vec<SceneRobot>,
}

impl Scene {
    /// Parse a scene; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Scene, AssetError> {
        crate::assets::parse_ron(text, origin)
    }

    /// Read a scene file.
    pub fn load(path: &std::path::Path) -> Result<Scene, AssetError> {
        Scene::parse(&crate::assets::read(path)?, &path.display().to_string())
    }
}
