//! The state the console's page is sent after every tick, as JSON.

use serde::Serialize;

use crate::world::{Freshness, GameState, Side, TeamColor};

/// A tracked object's position and how current it is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tracked {
    /// Smoothed position in the pitch frame, mm.
    pub at: [f64; 2],
    /// Velocity, mm/s.
    pub velocity: [f64; 2],
    /// The last raw detection, mm, if any.
    pub raw: Option<[f64; 2]>,
    /// `unseen`, `fresh`, `stale` or `lost`.
    pub freshness: &'static str,
}

/// One robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotView {
    /// `blue` or `yellow`.
    pub team: TeamColor,
    /// `green` or `pink`.
    pub plate: crate::world::PlateColor,
    /// Where it is.
    #[serde(flatten)]
    pub tracked: Tracked,
    /// Heading in the pitch frame, degrees counter-clockwise from +x.
    pub heading_deg: f64,
    /// Our robot's radio target (`1` or `2`), if ours.
    pub link: Option<String>,
    /// Our robot's goal, action, last instructions and why, if decided.
    pub decision: Option<Decision>,
    /// Where our robot means to catch the ball, mm, if it is going for it.
    pub catch_point: Option<[f64; 2]>,
}

/// What one of our robots decided last, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decision {
    /// When, s.
    pub at: Option<f64>,
    /// The rule, goal, actions considered and instructions.
    #[serde(flatten)]
    pub explanation: crate::plan::decision::Explanation,
}

/// The plan in use.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanView {
    /// Its file, if it has one.
    pub path: Option<String>,
    /// Why the last change to the file was not taken, if it was not.
    pub error: Option<String>,
}

/// One radio link's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkView {
    /// `1` or `2`.
    pub robot: String,
    /// Mean round-trip time, ms.
    pub rtt_ms: Option<f64>,
    /// Packets sent and resent.
    pub sent: u64,
    /// Resends.
    pub resent: u64,
    /// The robot's last debug and error messages.
    pub last_debug: Option<String>,
    /// The robot's last error message.
    pub last_error: Option<String>,
}

/// How long the newest frame took from capture to the radio, by stage, ms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Latency {
    /// From capture to the tick that took it in (camera, vision, waiting).
    pub vision_ms: f64,
    /// From then to the planner's actions (smoothing, assessing, deciding).
    pub control_ms: f64,
    /// From the actions to the radio write (encoding, the link).
    pub radio_ms: f64,
    /// All of it.
    pub total_ms: f64,
}

/// Everything the page shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Snapshot {
    /// Seconds since start.
    pub time: f64,
    /// The game state, as the operator's words (`kickoff us`).
    pub state: &'static str,
    /// Which buttons are enabled, in the order of `control::BUTTONS`.
    pub enabled: [bool; 7],
    /// Our colour.
    pub ours: TeamColor,
    /// The side our goal is on.
    pub our_goal: Side,
    /// Pitch length and width, mm.
    pub pitch: [f64; 2],
    /// Goal mouth width, mm.
    pub goal_mouth: f64,
    /// The ball.
    pub ball: Tracked,
    /// The four robots.
    pub robots: Vec<RobotView>,
    /// Our radio links.
    pub links: Vec<LinkView>,
    /// Our defending point, mm (as the plan's `defend_radius` puts it).
    pub defend_point: Option<[f64; 2]>,
    /// The plan in use, if any.
    pub plan: Option<PlanView>,
    /// The newest frame's latency, once a frame has come in.
    pub latency: Option<Latency>,
}

/// A freshness as the page names it.
pub fn freshness(f: Freshness) -> &'static str {
    match f {
        Freshness::Unseen => "unseen",
        Freshness::Fresh => "fresh",
        Freshness::Stale => "stale",
        Freshness::Lost => "lost",
    }
}

/// A game state in the operator's words.
pub fn state_words(s: GameState) -> &'static str {
    use crate::world::Team;
    match s {
        GameState::Stopped => "stop",
        GameState::Normal => "play",
        GameState::Kickoff(Team::Us) => "kickoff us",
        GameState::Kickoff(Team::Them) => "kickoff them",
        GameState::Penalty(Team::Us) => "penalty us",
        GameState::Penalty(Team::Them) => "penalty them",
    }
}
