//! Shared fixtures for the action files' unit tests: the seed's timing and a situation.

use glam::DVec2;

use super::{Memory, Situation, Timing};
use crate::plan::situation::{BallFacts, GoalFacts, RobotFacts};
use crate::world::Freshness;

/// The 2016 timing (plans/common.ron).
pub fn timing() -> Timing {
    Timing::from_values([
        4.0, 1.0, 0.25, 0.5, 0.25, 1.0, 500.0, 1.5, 750.0, 2.0, 0.5, 1.3, 0.5, 1.0, 1.0, 0.1, 0.07,
        0.3,
    ])
}

/// A fresh memory with the 2016 rotation threshold.
pub fn memory() -> Memory {
    Memory {
        catch_point: None,
        threshold: timing().threshold(),
        wiggle_right: true,
        target: None,
        slowed: false,
    }
}

/// Our robot at `at` facing `heading_deg`, a still ball, a 2910 mm pitch.
pub fn situation(at: DVec2, heading_deg: f64, ball: Option<DVec2>) -> Situation {
    Situation {
        me: RobotFacts {
            at,
            heading: heading_deg.to_radians(),
        },
        freshness: Freshness::Fresh,
        ball: ball.map(|at| BallFacts {
            at,
            velocity: DVec2::ZERO,
        }),
        our_goal: GoalFacts {
            centre: DVec2::new(-1455.0, 0.0),
            mouth: 600.0,
        },
        their_goal: GoalFacts {
            centre: DVec2::new(1455.0, 0.0),
            mouth: 600.0,
        },
        ..Situation::default()
    }
}
