//! The plan file, as written: serde types that mirror `plans/*.ron`.
//!
//! ```ron
//! (
//!     params: { "catch_distance": Mm(150), "facing": Deg(12) },
//!     roles: (
//!         defender: [
//!             (when: GameState(Stopped), goal: "Hold"),
//!             (when: HasBall, goal: "Pass"),
//!             (when: Always, goal: "Defend"),
//!         ],
//!         attacker: [ ... ],
//!     ),
//!     goals: {
//!         "Defend": [
//!             (when: All([CanCatchBall, GrabbersOpen]), action: GrabBall),
//!             (when: Always, action: Wiggle),
//!         ],
//!     },
//! )
//! ```

use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

/// A quantity with its unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Quantity {
    /// Millimetres.
    Mm(f64),
    /// Degrees.
    Deg(f64),
    /// Seconds.
    S(f64),
    /// Millimetres per second.
    MmPerS(f64),
    /// A plain number (a count or a factor).
    Count(f64),
}

/// A numeric argument: a quantity, or the name of a param.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Arg {
    /// A param's name.
    Param(String),
    /// A quantity written in place.
    Value(Quantity),
}

/// A game state a rule can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum GameStateSpec {
    /// No play.
    Stopped,
    /// Normal play.
    Normal,
    /// Our kickoff.
    KickoffUs,
    /// Their kickoff.
    KickoffThem,
    /// Our penalty.
    PenaltyUs,
    /// Their penalty.
    PenaltyThem,
}

impl GameStateSpec {
    /// Every state, for coverage checks.
    pub const ALL: [GameStateSpec; 6] = [
        GameStateSpec::Stopped,
        GameStateSpec::Normal,
        GameStateSpec::KickoffUs,
        GameStateSpec::KickoffThem,
        GameStateSpec::PenaltyUs,
        GameStateSpec::PenaltyThem,
    ];
}

/// A precondition, as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum CondSpec {
    /// Always true.
    Always,
    /// True when the inner one is false.
    Not(Box<CondSpec>),
    /// True when all hold.
    All(Vec<CondSpec>),
    /// True when any holds.
    Any(Vec<CondSpec>),
    /// The game is in this state.
    GameState(GameStateSpec),
    /// The ball is in this robot's catch zone.
    CanCatchBall,
    /// The robot believes its grabbers open.
    GrabbersOpen,
    /// The robot holds the ball.
    HasBall,
    /// The ball is moving and the robot is within this distance of it.
    NearKickedBall(Arg),
    /// The robot faces the defending point within this angle.
    FacingDefendPoint(Arg),
    /// The robot is further than this from the defending point.
    FarFromDefendPoint(Arg),
    /// The robot faces the ball within this angle.
    FacingBall(Arg),
    /// The ball moves slower than this.
    BallStatic(Arg),
    /// The ball is within this distance of our goal centre.
    BallNearOurGoal(Arg),
    /// The ball's direction is within this angle of straight at our goal.
    BallHeadingToOurGoal(Arg),
    /// No other robot is nearer the ball, nor nearer our goal than the ball.
    FastestToBall,
    /// The ball is in our half.
    BallInOurHalf,
    /// The ball has been seen recently.
    BallSeen,
}

/// An action, as written (the fixed vocabulary; each reads its figures
/// from the plan's params).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ActionSpec {
    /// Close the grabbers on the ball.
    GrabBall,
    /// Move sideways to stay in the path of a kicked ball.
    FollowBall,
    /// Move sideways to the defending point.
    GoToDefendPoint,
    /// Turn so that moving sideways leads to the defending point.
    RotateToDefendPoint,
    /// Turn to face the ball.
    FaceBall,
    /// Oscillate around the defending point.
    Wiggle,
    /// Open the grabbers.
    OpenGrabbers,
    /// Move sideways to the catch-point of a still ball.
    GoToStaticBall,
    /// Turn for the chosen catch-point.
    TurnToCatchPoint,
    /// Turn to the pass direction and kick.
    PassAction,
    /// Turn towards the opponents' goal and kick.
    Shoot,
    /// Do nothing (the robot stays where it is).
    Hold,
    /// Brake and hold position.
    Brake,
    /// Kick the ball forward (our kickoff, as the rules require).
    KickForward,
    /// Stay on the goal line, level with the ball (defending a penalty).
    FollowBallOnGoalLine,
}

/// One goal-selection rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleSpec {
    /// When it applies.
    pub when: CondSpec,
    /// The goal it chooses.
    pub goal: String,
}

/// One step of a goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepSpec {
    /// When it applies.
    pub when: CondSpec,
    /// What to do.
    pub action: ActionSpec,
}

/// The rules of each role.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RolesSpec {
    /// The defender's rules, first match wins.
    pub defender: Vec<RuleSpec>,
    /// The attacker's rules, first match wins.
    pub attacker: Vec<RuleSpec>,
}

/// A plan file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSpec {
    /// Named tuning constants with units.
    pub params: IndexMap<String, Quantity>,
    /// Goal selection per role.
    pub roles: RolesSpec,
    /// Goals by name: ordered steps, the first whose preconditions hold is taken.
    pub goals: IndexMap<String, Vec<StepSpec>>,
}
