//! The plan file, as written: serde types that mirror `plans/*.ron`.
//!
//! ```ron
//! (
//!     extends: "common.ron",          // params, roles, goals and robots to start from
//!     robots: { 1: "defender", 2: "attacker" },
//!     params: { "catch_distance": Mm(150), "facing_ball": Deg(12) },
//!     interrupts: [ (when: CanCatchBall, at_most_every: S(2.0)) ],
//!     roles: {
//!         "defender": [
//!             (when: GameState(Stopped), goal: "Hold"),
//!             (when: Always, goal: "Defend"),
//!         ],
//!     },
//!     goals: {
//!         "Defend": [
//!             (when: All([CanCatchBall, GrabbersOpen]), action: GrabBall),
//!             (when: Always, action: GoToStaticBall(catch_distance: Mm(120))),
//!         ],
//!     },
//! )
//! ```
//! The full language is in `docs/plans.md`.

use indexmap::IndexMap;

pub use super::keyed::Keyed;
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
    /// Its teammate holds the ball (the same belief, of the teammate).
    MateHasBall,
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
    /// The ball is within this distance of the robot.
    BallWithin(Arg),
    /// An opponent is seen within this distance of the robot's centre.
    OpponentWithin(Arg),
    /// A shot from the ball at the open part of their goal clears every
    /// opponent's line by this much.
    ShotOpen(Arg),
    /// The moving ball's path crosses our goal line within the mouth,
    /// widened by this much each side.
    BallOnTarget(Arg),
    /// The robot is nearer our goal's centre than the ball is, by this much.
    GoalSideOfBall(Arg),
    /// The ball is within this distance of their goal's centre.
    BallNearTheirGoal(Arg),
}

/// An action, as written: a name from the vocabulary, bare (`GrabBall`) or
/// with arguments (`GoToStaticBall(catch_distance: Mm(120))`).
#[derive(Debug, Clone, PartialEq)]
pub struct ActionCall {
    /// The action's name.
    pub name: String,
    /// The arguments written, by name.
    pub args: Keyed<String, Arg>,
}

impl<'de> Deserialize<'de> for ActionCall {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // Untagged, so that RON hands over the variant's name: a bare name
        // comes as a string, a call as a one-entry map of name to fields.
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Bare(String),
            Call(IndexMap<String, Keyed<String, Arg>>),
        }
        match Repr::deserialize(d).map_err(|_| {
            serde::de::Error::custom(
                "an action is a name, e.g. `GrabBall`, or a name with arguments, e.g. `GoToStaticBall(catch_distance: Mm(120))`",
            )
        })? {
            Repr::Bare(name) => Ok(ActionCall {
                name,
                args: Keyed::default(),
            }),
            Repr::Call(map) if map.len() == 1 => {
                let (name, args) = map.into_iter().next().expect("one entry");
                Ok(ActionCall { name, args })
            }
            Repr::Call(_) => Err(serde::de::Error::custom("an action has one name")),
        }
    }
}

impl Serialize for ActionCall {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.name)
    }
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
    pub action: ActionCall,
}

/// A condition on which a robot decides at once, before its delay runs out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InterruptSpec {
    /// When it fires.
    pub when: CondSpec,
    /// It fires only this long after the robot's last decision.
    pub at_most_every: Arg,
    /// The roles it applies to (all when left out).
    #[serde(default, deserialize_with = "some")]
    pub roles: Option<Vec<String>>,
}

/// A plan file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSpec {
    /// A plan file to start from, relative to this one; this file's entries
    /// replace its entries of the same name.
    #[serde(default, deserialize_with = "some")]
    pub extends: Option<String>,
    /// Which role each robot (radio target `1` or `2`) plays.
    #[serde(default)]
    pub robots: Keyed<u8, String>,
    /// Named tuning constants with units.
    #[serde(default)]
    pub params: Keyed<String, Quantity>,
    /// Early decisions (when left out: the extended file's).
    #[serde(default, deserialize_with = "some")]
    pub interrupts: Option<Vec<InterruptSpec>>,
    /// Goal selection per role: ordered rules, the first that holds wins.
    #[serde(default)]
    pub roles: Keyed<String, Vec<RuleSpec>>,
    /// Goals by name: ordered steps, the first whose preconditions hold is taken.
    #[serde(default)]
    pub goals: Keyed<String, Vec<StepSpec>>,
}

/// A value written plainly (`extends: "common.ron"`) for an optional field.
fn some<'de, D: serde::Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
) -> Result<Option<T>, D::Error> {
    T::deserialize(d).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(text: &str) -> StepSpec {
        ron::from_str(text).unwrap_or_else(|e| panic!("{text}: {e}"))
    }

    #[test]
    fn an_action_is_a_bare_name_or_a_call_with_arguments() {
        let s = step("(when: Always, action: GrabBall)");
        assert_eq!(s.action.name, "GrabBall");
        assert!(s.action.args.is_empty());
        let s = step(
            "(when: Always, action: GoToStaticBall(catch_distance: Mm(120), facing: \"turn\"))",
        );
        assert_eq!(s.action.name, "GoToStaticBall");
        assert_eq!(
            s.action.args.get("catch_distance"),
            Some(&Arg::Value(Quantity::Mm(120.0)))
        );
        assert_eq!(
            s.action.args.get("facing"),
            Some(&Arg::Param("turn".into()))
        );
    }

    #[test]
    fn a_malformed_action_says_what_an_action_looks_like() {
        let e = ron::from_str::<StepSpec>("(when: Always, action: [1, 2])").unwrap_err();
        assert!(e.to_string().contains("an action is a name"), "{e}");
    }
}
