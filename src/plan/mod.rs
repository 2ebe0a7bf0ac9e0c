//! Plans as data (spec section 7, appendix D): format, compiler, geometry.
//!
//! - [`spec`]: serde types mirroring `plans/*.ron`;
//! - [`compile`]: names resolved, units and coverage checked, the runtime plan;
//! - [`logic`]: compiled preconditions and the coverage checks;
//! - [`geometry`]: catch-points and rotation choice, the rotation threshold,
//!   the defending point, wiggle, interception, the pass scan.

pub mod compile;
pub mod geometry;
pub mod logic;
pub mod spec;

pub use compile::{Plan, Warning, compile};

/// Read and compile a plan file.
pub fn load(path: &std::path::Path) -> Result<(Plan, Vec<Warning>), crate::assets::AssetError> {
    compile(&crate::assets::read(path)?, &path.display().to_string())
}
