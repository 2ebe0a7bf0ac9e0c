//! What a simulated match is played with: the pitch, the parameters, both plans, colours, seed, camera mode and who plays.

use super::camera::CameraMode;
use super::params::SimParams;
use crate::plan::Plan;
use crate::world::{Pitch, Side, TeamColor, WorldParams};

/// What a match is played with.
#[derive(Clone)]
pub struct MatchConfig {
    /// The pitch.
    pub pitch: Pitch,
    /// World-model parameters of both teams.
    pub world: WorldParams,
    /// The simulator's figures.
    pub sim: SimParams,
    /// Our plan.
    pub ours: Plan,
    /// Our plan's file, watched for hot reload (none: the plan is fixed,
    /// as in headless matches, which must replay exactly).
    pub ours_path: Option<std::path::PathBuf>,
    /// The opponents' plan.
    pub theirs: Plan,
    /// Our colour.
    pub our_color: TeamColor,
    /// The side of our goal at kickoff.
    pub our_goal: Side,
    /// Everything random draws from this.
    pub seed: u64,
    /// What the camera hands over.
    pub camera: CameraMode,
    /// Which robot slots play (blue green, blue pink, yellow green, yellow
    /// pink); the others stand off the pitch, unseen.
    pub playing: [bool; 4],
    /// Whether the referee runs the match (drills score for themselves).
    pub refereed: bool,
}

impl MatchConfig {
    /// A refereed 2v2 match in `detections` mode, seed 1, blue defending
    /// the left goal.
    pub fn new(pitch: Pitch, world: WorldParams, sim: SimParams, ours: Plan, theirs: Plan) -> Self {
        MatchConfig {
            pitch,
            world,
            sim,
            ours,
            ours_path: None,
            theirs,
            our_color: TeamColor::Blue,
            our_goal: Side::Left,
            seed: 1,
            camera: CameraMode::Detections,
            playing: [true; 4],
            refereed: true,
        }
    }
}
