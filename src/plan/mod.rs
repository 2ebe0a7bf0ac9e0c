//! Plans as data (spec section 7, appendix D), and the planner that runs them in the ECS stages.
//!
//! - [`spec`]: serde types mirroring `plans/*.ron`;
//! - [`files`], [`source`]: reading a plan and its `extends` chain, and positions in them;
//! - [`mod@compile`], [`resolve`]: names resolved, units and coverage checked, every value typed;
//! - [`vocabulary`], [`params`]: the actions and their arguments; the timing and beliefs;
//! - [`logic`]: compiled preconditions and the coverage checks;
//! - [`situation`]: what a robot's planner knows this tick, and which preconditions hold;
//! - [`hold`]: the has-ball belief kept through a frame or two of the ball seen beside the grabbers;
//! - [`decision`]: a decision's components and the planner's system sets;
//! - [`plugin`]: the planner's systems in Assess, Decide and Act;
//! - [`actions`]: one file and one system per action;
//! - [`sweep`]: no turn bats a loose ball towards our goal;
//! - [`walls`]: no move runs longer than the firmware lets it, or into a wall;
//! - [`reload`]: the plan in use, and hot reload off the control thread;
//! - [`scene`], [`explain`]: frozen moments, decided by the same systems;
//! - [`geometry`]: catch-points and rotation choice, the rotation threshold,
//!   the defending point, wiggle, interception, the pass scan.

pub mod actions;
pub mod aim;
pub mod compile;
pub mod decision;
pub mod explain;
pub mod files;
pub mod geometry;
pub mod hold;
pub mod keyed;
pub mod logic;
pub mod outline;
pub mod params;
pub mod path;
pub mod plugin;
pub mod reload;
pub mod replan;
pub mod resolve;
pub mod scene;
pub mod situation;
pub mod source;
pub mod spec;
pub mod sweep;
pub mod vocabulary;
pub mod walls;

use std::path::Path;

pub use compile::{Plan, Warning};
pub use vocabulary::Vocabulary;

use crate::assets::AssetError;

/// Read and compile a plan file and the files it extends, with the built-in actions.
pub fn load(path: &Path) -> Result<(Plan, Vec<Warning>), AssetError> {
    load_with(path, &actions::built_in_vocabulary())
}

/// Read and compile a plan file with a vocabulary of actions.
pub fn load_with(path: &Path, vocabulary: &Vocabulary) -> Result<(Plan, Vec<Warning>), AssetError> {
    compile::compile_files(&files::read_chain(path)?, vocabulary)
}

/// Read and compile a plan file with some params replaced, as if the plan
/// file itself set them: what `crab sim --sweep` plays. The names and units
/// are the caller's to check against the plan's own params.
pub fn load_overriding(
    path: &Path,
    overrides: &[(String, spec::Quantity)],
) -> Result<(Plan, Vec<Warning>), AssetError> {
    let mut chain = files::read_chain(path)?;
    if let Some(last) = chain.last_mut() {
        let at = last.spans.section("params");
        for (name, q) in overrides {
            last.spec.params.insert(name.clone(), *q);
            last.spans.params.entry(name.clone()).or_insert(at);
        }
    }
    compile::compile_files(&chain, &actions::built_in_vocabulary())
}

/// Compile a plan from its files' names and texts, base first, as a
/// recording keeps them: nothing is read from disk, and no file is watched.
pub fn compile_texts(files: &[(String, String)]) -> Result<(Plan, Vec<Warning>), AssetError> {
    let Some((origin, _)) = files.last() else {
        return Err(AssetError::Io {
            path: "the recorded plan".into(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "it has no files"),
        });
    };
    let mut chain = Vec::with_capacity(files.len());
    for (name, text) in files {
        if text.len() as u64 > files::MAX_PLAN_BYTES {
            return Err(AssetError::TooBig {
                path: origin.into(),
                limit: files::MAX_PLAN_BYTES,
            });
        }
        chain.push(files::parse(text.clone(), name.clone(), None)?);
    }
    compile::compile_files(&chain, &actions::built_in_vocabulary())
}

/// Compile plan text with the built-in actions; `origin` names it in
/// messages, and its `extends` is relative to `origin`'s folder.
pub fn compile(text: &str, origin: &str) -> Result<(Plan, Vec<Warning>), AssetError> {
    compile_with(text, origin, &actions::built_in_vocabulary())
}

/// Compile plan text with a vocabulary of actions.
pub fn compile_with(
    text: &str,
    origin: &str,
    vocabulary: &Vocabulary,
) -> Result<(Plan, Vec<Warning>), AssetError> {
    if text.len() as u64 > files::MAX_PLAN_BYTES {
        return Err(AssetError::TooBig {
            path: origin.into(),
            limit: files::MAX_PLAN_BYTES,
        });
    }
    let dir = Path::new(origin).parent().unwrap_or(Path::new("."));
    let mut chain = files::chain(text.to_string(), origin, Some(dir))?;
    // Text compiled in memory is not a file to watch.
    if let Some(last) = chain.last_mut() {
        last.path = None;
    }
    compile::compile_files(&chain, vocabulary)
}
