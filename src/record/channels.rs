//! The recording's channels: each topic's name, message encoding and schema, and the JSON messages of ours.
//!
//! Foxglove's well-known schemas where one fits (`foxglove.SceneUpdate`,
//! `foxglove.Log`, `foxglove.CompressedImage`, protobuf, from the
//! `foxglove` crate); JSON with a JSON Schema generated from the types
//! below (schemars) for the rest. Times in the JSON messages are seconds
//! on the match's `Time` clock: `tick` is when the control tick ran,
//! `captured_at` when the camera took the frame (docs/recording.md).

use std::borrow::Cow;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use foxglove::Encode;

/// A channel of the recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Topic {
    /// Raw detections, one message a frame ([`DetectionsMsg`]).
    Detections,
    /// The smoothed world, one message a tick ([`WorldMsg`]).
    World,
    /// The game state at the start and every change ([`GameStateMsg`]).
    GameState,
    /// Every decision with its explanation ([`DecisionMsg`]).
    Decisions,
    /// Every radio line out and in, with the link's figures ([`RadioMsg`]).
    Radio,
    /// Log lines (`foxglove.Log`).
    Log,
    /// The pitch, robots, ball and plan marks (`foxglove.SceneUpdate`).
    Scene,
    /// Camera frames, JPEG (`foxglove.CompressedImage`).
    Camera,
}

/// A channel's schema, as MCAP stores it.
#[derive(Debug, Clone)]
pub struct SchemaData {
    /// Its name.
    pub name: String,
    /// `jsonschema` or `protobuf`.
    pub encoding: String,
    /// The schema itself.
    pub data: Cow<'static, [u8]>,
}

fn json_schema<T: JsonSchema>(name: &str) -> SchemaData {
    // Foxglove's and Lichtblick's schema readers take one type a field
    // (`"type": ["object", "null"]` makes them refuse the channel): a field
    // that may be null says so with `"nullable": true` instead.
    let settings = schemars::generate::SchemaSettings::draft07().with(|o| {
        o.inline_subschemas = true;
        o.transforms
            .push(Box::new(schemars::transform::AddNullable::default()));
    });
    let schema = settings.into_generator().into_root_schema_for::<T>();
    SchemaData {
        name: name.to_string(),
        encoding: "jsonschema".to_string(),
        data: Cow::Owned(serde_json::to_vec(&schema).unwrap_or_default()),
    }
}

fn foxglove_schema<T: Encode>() -> SchemaData {
    match T::get_schema() {
        Some(s) => SchemaData {
            name: s.name,
            encoding: s.encoding,
            data: s.data,
        },
        None => SchemaData {
            name: String::new(),
            encoding: String::new(),
            data: Cow::Borrowed(&[]),
        },
    }
}

impl Topic {
    /// Every channel, in the order they are added to a file.
    pub const ALL: [Topic; 8] = [
        Topic::Detections,
        Topic::World,
        Topic::GameState,
        Topic::Decisions,
        Topic::Radio,
        Topic::Log,
        Topic::Scene,
        Topic::Camera,
    ];

    /// The topic's name in the file.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Detections => "/detections",
            Topic::World => "/world",
            Topic::GameState => "/game_state",
            Topic::Decisions => "/decisions",
            Topic::Radio => "/radio",
            Topic::Log => "/log",
            Topic::Scene => "/scene",
            Topic::Camera => "/camera",
        }
    }

    /// The topic named `name`, if it is one of ours.
    pub fn named(name: &str) -> Option<Topic> {
        Topic::ALL.into_iter().find(|t| t.name() == name)
    }

    /// `json` or `protobuf`.
    pub fn message_encoding(self) -> &'static str {
        match self {
            Topic::Log | Topic::Scene | Topic::Camera => "protobuf",
            _ => "json",
        }
    }

    /// The schema.
    pub fn schema(self) -> SchemaData {
        use foxglove::messages as fx;
        match self {
            Topic::Detections => json_schema::<DetectionsMsg>("crab.Detections"),
            Topic::World => json_schema::<WorldMsg>("crab.World"),
            Topic::GameState => json_schema::<GameStateMsg>("crab.GameState"),
            Topic::Decisions => json_schema::<DecisionMsg>("crab.Decision"),
            Topic::Radio => json_schema::<RadioMsg>("crab.Radio"),
            Topic::Log => foxglove_schema::<fx::Log>(),
            Topic::Scene => foxglove_schema::<fx::SceneUpdate>(),
            Topic::Camera => foxglove_schema::<fx::CompressedImage>(),
        }
    }
}

/// The ball as the camera saw it in one frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BallSeen {
    /// Pixel position in the frame.
    pub px: [f64; 2],
    /// Pitch position, mm.
    pub mm: [f64; 2],
}

/// One plate as the camera saw it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlateSeen {
    /// `blue` or `yellow`.
    #[schemars(with = "String")]
    pub team: crate::world::TeamColor,
    /// `green` or `pink`.
    #[schemars(with = "String")]
    pub plate: crate::world::PlateColor,
    /// Pixel position of the plate centre.
    pub px: [f64; 2],
    /// Pitch position, mm, before the plate-height correction.
    pub mm: [f64; 2],
    /// Heading in the pitch frame, radians counter-clockwise from +x.
    pub heading: f64,
}

/// One frame's detections, as the world model took them in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DetectionsMsg {
    /// The tick that took them in, s.
    pub tick: f64,
    /// When the frame was captured, s.
    pub captured_at: f64,
    /// The ball, if seen.
    pub ball: Option<BallSeen>,
    /// The plates seen.
    pub robots: Vec<PlateSeen>,
}

impl DetectionsMsg {
    /// The message of `d`, taken in at `tick`.
    pub fn of(d: &crate::world::Detections, tick: f64) -> DetectionsMsg {
        DetectionsMsg {
            tick,
            captured_at: d.captured_at,
            ball: d.ball.map(|b| BallSeen {
                px: b.px.to_array(),
                mm: b.mm.to_array(),
            }),
            robots: d
                .robots
                .iter()
                .map(|r| PlateSeen {
                    team: r.team,
                    plate: r.plate,
                    px: r.px.to_array(),
                    mm: r.mm.to_array(),
                    heading: r.heading,
                })
                .collect(),
        }
    }

    /// The detections again, as the world model takes them in.
    pub fn detections(&self) -> crate::world::Detections {
        use glam::DVec2;
        crate::world::Detections {
            captured_at: self.captured_at,
            ball: self.ball.map(|b| crate::world::BallDetection {
                px: DVec2::from_array(b.px),
                mm: DVec2::from_array(b.mm),
            }),
            robots: self
                .robots
                .iter()
                .map(|r| crate::world::RobotDetection {
                    team: r.team,
                    plate: r.plate,
                    px: DVec2::from_array(r.px),
                    mm: DVec2::from_array(r.mm),
                    heading: r.heading,
                })
                .collect(),
        }
    }
}

/// A tracked object in the smoothed world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TrackMsg {
    /// `ball`, or the robot's team and plate (`blue green`).
    pub id: String,
    /// Smoothed position in the pitch frame, mm.
    pub at: [f64; 2],
    /// Velocity, mm/s.
    pub velocity: [f64; 2],
    /// Heading in the pitch frame, degrees (robots).
    pub heading_deg: Option<f64>,
    /// `unseen`, `fresh`, `stale` or `lost`.
    pub freshness: String,
}

/// The smoothed world after one tick.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct WorldMsg {
    /// The tick, s.
    pub tick: f64,
    /// The ball, then the robots.
    pub tracks: Vec<TrackMsg>,
}

/// The game state at the start of a recording, or a change of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GameStateMsg {
    /// The tick, s.
    pub tick: f64,
    /// The state before, in the operator's words (`None` at the start).
    pub from: Option<String>,
    /// The state now (`kickoff us`).
    pub to: String,
    /// Who changed it: `start`, `operator`, `console`, `referee` or
    /// `ball moved` (a restart that ended); `switch` when only the ends
    /// changed.
    pub by: String,
    /// The side our goal is on from now: `left` or `right`.
    pub our_goal: String,
}

/// One action a decision considered (an object, not a pair: Foxglove's
/// schema readers take no arrays of arrays).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ConsideredMsg {
    /// The action.
    pub action: String,
    /// The precondition that failed, or `None` for the action taken.
    pub failed: Option<String>,
}

/// One decision of one of our robots, with why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DecisionMsg {
    /// The tick, s.
    pub tick: f64,
    /// `1` or `2`.
    pub robot: String,
    /// Why it decided before its time, if it did (`the ball moved`).
    pub departure: Option<String>,
    /// The role.
    pub role: String,
    /// The goal.
    pub goal: String,
    /// The rule that chose the goal, from 1, its file and line.
    pub rule: usize,
    /// The rule's file.
    pub rule_file: String,
    /// The rule's line.
    pub rule_line: usize,
    /// The actions considered in order, each with the precondition that
    /// failed (`None` for the one taken).
    pub considered: Vec<ConsideredMsg>,
    /// The action taken, if any.
    pub action: Option<String>,
    /// The instructions sent, in the text syntax.
    pub instructions: String,
    /// When the next decision is due at the latest, s.
    pub next_at: f64,
}

/// One radio line, out or in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RadioMsg {
    /// The tick, s.
    pub tick: f64,
    /// `1` or `2`.
    pub robot: String,
    /// `out` or `in`.
    pub dir: String,
    /// `packet`, `resend`, `ack`, `debug`, `error` or `corrupted`.
    pub kind: String,
    /// The line, without its end (bytes that are not UTF-8 as `\xNN`).
    pub line: String,
    /// Packets sent on this link so far.
    pub sent: u64,
    /// Resends so far.
    pub resent: u64,
    /// Mean round trip, ms, once there is one.
    pub rtt_ms: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_topic_has_a_schema_and_a_unique_name() {
        let mut names = std::collections::BTreeSet::new();
        for t in Topic::ALL {
            let s = t.schema();
            assert!(!s.data.is_empty(), "{t:?}");
            assert!(!s.name.is_empty(), "{t:?}");
            assert!(names.insert(t.name()));
            assert_eq!(Topic::named(t.name()), Some(t));
        }
        assert_eq!(Topic::Scene.schema().name, "foxglove.SceneUpdate");
        assert_eq!(Topic::Log.schema().name, "foxglove.Log");
        assert_eq!(Topic::Camera.schema().name, "foxglove.CompressedImage");
        let world: serde_json::Value = serde_json::from_slice(&Topic::World.schema().data).unwrap();
        assert!(world["properties"]["tracks"].is_object(), "{world}");
    }

    #[test]
    fn detections_go_through_their_message_unchanged() {
        let d = crate::world::Detections {
            captured_at: 1.25,
            ball: Some(crate::world::BallDetection {
                px: glam::DVec2::new(100.5, 200.0),
                mm: glam::DVec2::new(-10.0, 33.3),
            }),
            robots: vec![crate::world::RobotDetection {
                team: crate::world::TeamColor::Yellow,
                plate: crate::world::PlateColor::Pink,
                px: glam::DVec2::new(1.0, 2.0),
                mm: glam::DVec2::new(3.0, 4.0),
                heading: -0.5,
            }],
        };
        let json = serde_json::to_string(&DetectionsMsg::of(&d, 1.3)).unwrap();
        let back: DetectionsMsg = serde_json::from_str(&json).unwrap();
        assert_eq!(back.detections(), d);
        assert_eq!(back.tick, 1.3);
    }
}
