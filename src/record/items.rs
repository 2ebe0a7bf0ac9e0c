//! What the tick hands the recording thread: plain copies of the tick's facts, encoded (JSON, protobuf, JPEG) on that thread, not on the tick's.

use glam::DVec2;

use super::channels::{
    DecisionMsg, DetectionsMsg, GameStateMsg, RadioMsg, Topic, TrackMsg, WorldMsg,
};
use super::logs::LogLine;
use super::scene::{SceneView, scene, timestamp};
use crate::world::{Detections, Freshness, PlateColor, TeamColor};

/// Which tracked object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackId {
    /// The ball.
    Ball,
    /// A robot, by team and plate.
    Robot(TeamColor, PlateColor),
}

impl TrackId {
    /// Its name: `ball`, or `blue green`.
    pub fn name(self) -> &'static str {
        use PlateColor::{Green, Pink};
        use TeamColor::{Blue, Yellow};
        match self {
            TrackId::Ball => "ball",
            TrackId::Robot(Blue, Green) => "blue green",
            TrackId::Robot(Blue, Pink) => "blue pink",
            TrackId::Robot(Yellow, Green) => "yellow green",
            TrackId::Robot(Yellow, Pink) => "yellow pink",
        }
    }
}

/// One tracked object after a tick, pitch frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Which.
    pub id: TrackId,
    /// Where, mm.
    pub at: DVec2,
    /// Velocity, mm/s.
    pub velocity: DVec2,
    /// Heading, radians (robots).
    pub heading: Option<f64>,
    /// How current.
    pub freshness: Freshness,
}

/// A radio line with its link's figures.
#[derive(Debug, Clone, PartialEq)]
pub struct RadioLine {
    /// The robot.
    pub robot: crate::protocol::Address,
    /// What the line was.
    pub kind: crate::comms::radio::LineKind,
    /// The line.
    pub line: Vec<u8>,
    /// Packets sent so far.
    pub sent: u64,
    /// Resends so far.
    pub resent: u64,
    /// Mean round trip, ms.
    pub rtt_ms: Option<f64>,
}

/// One thing to record, stamped with its tick (s on the match clock).
pub enum Item {
    /// A frame's detections.
    Detections(f64, Detections),
    /// The game state at the start, or a change.
    GameState(GameStateMsg),
    /// A decision.
    Decision(DecisionMsg),
    /// A radio line.
    Radio(f64, RadioLine),
    /// The world after a tick: the ball, then up to four robots.
    World(f64, [Option<Track>; 5]),
    /// The scene.
    Scene(f64, SceneView),
    /// A log line.
    Log(f64, LogLine),
    /// A camera frame, to encode as JPEG.
    Frame(f64, opencv::core::Mat),
}

/// `x` to `places` decimal places: the world and the scene are for
/// people, and 0.1 mm is far below the camera's noise (the detections,
/// which replay feeds back, are kept exact).
fn round(x: f64, places: i32) -> f64 {
    let k = 10f64.powi(places);
    (x * k).round() / k
}

/// Nanoseconds on the recording's clock of `s` seconds on the match's.
pub fn ns(epoch_ns: u64, s: f64) -> u64 {
    epoch_ns + (s.max(0.0) * 1e9).round() as u64
}

fn json(v: &impl serde::Serialize) -> Option<Vec<u8>> {
    // Room for a tick's world at once, not grown in steps.
    let mut out = Vec::with_capacity(1024);
    serde_json::to_writer(&mut out, v).ok().map(|()| out)
}

fn proto(v: &impl foxglove::Encode) -> Option<Vec<u8>> {
    let mut data = Vec::new();
    v.encode(&mut data).ok().map(|_| data)
}

fn jpeg(mat: &opencv::core::Mat) -> Option<Vec<u8>> {
    use opencv::core::{Vector, VectorToVec};
    let mut buf = Vector::<u8>::new();
    let params = Vector::<i32>::from_slice(&[opencv::imgcodecs::IMWRITE_JPEG_QUALITY, 80]);
    opencv::imgcodecs::imencode(".jpg", mat, &mut buf, &params)
        .ok()
        .filter(|&ok| ok)
        .map(|_| buf.to_vec())
}

/// The message of `item`: its topic, log and publish times, and bytes.
pub fn encode(item: Item, epoch_ns: u64) -> Option<(Topic, u64, u64, Vec<u8>)> {
    let at = |s| ns(epoch_ns, s);
    Some(match item {
        Item::Detections(tick, d) => {
            let data = json(&DetectionsMsg::of(&d, tick))?;
            (Topic::Detections, at(tick), at(d.captured_at), data)
        }
        Item::GameState(m) => (Topic::GameState, at(m.tick), at(m.tick), json(&m)?),
        Item::Decision(m) => (Topic::Decisions, at(m.tick), at(m.tick), json(&m)?),
        Item::Radio(tick, r) => {
            let msg = RadioMsg {
                tick,
                robot: r.robot.to_string(),
                dir: if r.kind.outbound() { "out" } else { "in" }.to_string(),
                kind: r.kind.name().to_string(),
                line: String::from_utf8_lossy(r.line.trim_ascii_end()).into_owned(),
                sent: r.sent,
                resent: r.resent,
                rtt_ms: r.rtt_ms,
            };
            (Topic::Radio, at(tick), at(tick), json(&msg)?)
        }
        Item::World(tick, tracks) => {
            let tracks = tracks
                .iter()
                .flatten()
                .map(|t| TrackMsg {
                    id: t.id.name().to_string(),
                    at: t.at.to_array().map(|x| round(x, 1)),
                    velocity: t.velocity.to_array().map(|x| round(x, 0)),
                    heading_deg: t.heading.map(|h| round(h.to_degrees(), 2)),
                    freshness: crate::console::snapshot::freshness(t.freshness).to_string(),
                })
                .collect();
            let data = json(&WorldMsg { tick, tracks })?;
            (Topic::World, at(tick), at(tick), data)
        }
        Item::Scene(tick, view) => (
            Topic::Scene,
            at(tick),
            at(tick),
            proto(&scene(&view, at(tick)))?,
        ),
        Item::Log(tick, line) => {
            use foxglove::messages::log::Level as L;
            let level = match line.level {
                tracing::Level::ERROR => L::Error,
                tracing::Level::WARN => L::Warning,
                tracing::Level::INFO => L::Info,
                _ => L::Debug,
            };
            let msg = foxglove::messages::Log {
                timestamp: Some(timestamp(at(tick))),
                level: level as i32,
                message: line.message,
                name: line.target,
                file: line.scope,
                line: 0,
            };
            (Topic::Log, at(tick), at(tick), proto(&msg)?)
        }
        Item::Frame(tick, mat) => {
            let msg = foxglove::messages::CompressedImage {
                timestamp: Some(timestamp(at(tick))),
                frame_id: "camera".to_string(),
                data: jpeg(&mat)?.into(),
                format: "jpeg".to_string(),
            };
            (Topic::Camera, at(tick), at(tick), proto(&msg)?)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_world_is_rounded_for_people_and_named_by_team_and_plate() {
        let tracks = [
            Some(Track {
                id: TrackId::Ball,
                at: DVec2::new(1.23456, -2.0),
                velocity: DVec2::new(10.6, 0.0),
                heading: None,
                freshness: Freshness::Fresh,
            }),
            Some(Track {
                id: TrackId::Robot(TeamColor::Yellow, PlateColor::Pink),
                at: DVec2::ZERO,
                velocity: DVec2::ZERO,
                heading: Some(std::f64::consts::FRAC_PI_2),
                freshness: Freshness::Stale,
            }),
            None,
            None,
            None,
        ];
        let (topic, log, _, data) = encode(Item::World(2.5, tracks), 1_000).unwrap();
        assert_eq!(topic, Topic::World);
        assert_eq!(log, 2_500_001_000);
        let v: serde_json::Value = serde_json::from_slice(&data).unwrap();
        assert_eq!(v["tracks"][0]["at"][0], 1.2);
        assert_eq!(v["tracks"][0]["velocity"][0], 11.0);
        assert_eq!(v["tracks"][1]["id"], "yellow pink");
        assert_eq!(v["tracks"][1]["heading_deg"], 90.0);
        assert_eq!(v["tracks"][1]["freshness"], "stale");
    }
}
