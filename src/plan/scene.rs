//! Scene files: a frozen moment of a match for `crab explain` and tests.
//!
//! ```ron
//! (
//!     state: Normal,           // Stopped, Normal, KickoffUs, KickoffThem, PenaltyUs, PenaltyThem
//!     our_color: blue,         // blue or yellow
//!     our_goal: left,          // left or right, as the camera sees it
//!     ball: Some((at: (-300, 200), velocity: (-800, 0))),   // pitch frame, mm and mm/s; or None
//!     robots: [
//!         // pitch frame: mm, heading in degrees counter-clockwise from +x
//!         (team: blue, plate: green, at: (-1100, 0), heading: 90, grabbers: open, has_ball: false),
//!         (team: yellow, plate: pink, at: (500, -100), heading: 180),
//!     ],
//! )
//! ```
//! `grabbers` (default `open`) and `has_ball` (default `false`) matter only
//! for our robots; our defender wears the green plate, the attacker pink.

use glam::DVec2;
use serde::Deserialize;

use super::decide::Role;
use super::facts::{BallFacts, Facts, RobotFacts};
use super::spec::GameStateSpec;
use crate::assets::AssetError;
use crate::world::{PlateColor, Side, Sides, TeamColor, WorldParams};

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
    /// Whether it holds the ball.
    #[serde(default)]
    pub has_ball: bool,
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

    /// The facts of each of our robots in the scene, with its role.
    pub fn facts(&self, pitch_length: f64, params: &WorldParams) -> Vec<(Role, Facts)> {
        let sides = Sides {
            our_goal: self.our_goal,
        };
        let robot = |r: &SceneRobot| RobotFacts {
            at: sides.to_team(DVec2::new(r.at.0, r.at.1)),
            heading: sides.heading_to_team(r.heading.to_radians()),
        };
        let ball = self.ball.map(|b| BallFacts {
            at: sides.to_team(DVec2::new(b.at.0, b.at.1)),
            velocity: sides.to_team(DVec2::new(b.velocity.0, b.velocity.1)),
        });
        let mut out = Vec::new();
        for (role, plate) in [
            (Role::Defender, params.defender_plate),
            (Role::Attacker, params.attacker_plate),
        ] {
            let Some(me) = self
                .robots
                .iter()
                .find(|r| r.team == self.our_color && r.plate == plate)
            else {
                continue;
            };
            let mate = self
                .robots
                .iter()
                .find(|r| r.team == self.our_color && r.plate != plate)
                .map(robot);
            out.push((
                role,
                Facts {
                    state: self.state,
                    me: robot(me),
                    grabbers_open: me.grabbers == SceneGrabbers::Open,
                    has_ball: me.has_ball,
                    mate,
                    opponents: self
                        .robots
                        .iter()
                        .filter(|r| r.team != self.our_color)
                        .map(robot)
                        .collect(),
                    ball,
                    pitch_length,
                },
            ));
        }
        out
    }
}
