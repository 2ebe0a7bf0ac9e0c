//! Plans as data (spec section 7, appendix D): format, compiler, geometry.
//!
//! - [`spec`]: serde types mirroring `plans/*.ron`;
//! - [`compile`]: names resolved, units and coverage checked, the runtime plan;
//! - [`logic`]: compiled preconditions and the coverage checks;
//! - [`facts`]: what a decision knows, and which preconditions hold;
//! - [`decide`]: goal, action, instructions, delay and the explanation;
//! - [`scene`]: scene files, frozen moments for `crab explain` and tests;
//! - [`plugin`]: the planner in the ECS: timing, interrupts, hot reload;
//! - [`geometry`]: catch-points and rotation choice, the rotation threshold,
//!   the defending point, wiggle, interception, the pass scan.

pub mod compile;
pub mod decide;
pub mod facts;
pub mod geometry;
pub mod logic;
pub mod plugin;
pub mod scene;
pub mod spec;

pub use compile::{Plan, Warning, compile};

/// Read and compile a plan file.
pub fn load(path: &std::path::Path) -> Result<(Plan, Vec<Warning>), crate::assets::AssetError> {
    compile(&crate::assets::read(path)?, &path.display().to_string())
}
