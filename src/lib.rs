//! Tractor Crab: robot football from an overhead camera.
//!
//! `crab` watches a pitch with an overhead camera, keeps a smoothed model of
//! the world, picks goals and actions for our robots from plans written as
//! RON files, and radios instructions to the robots over a serial RF link.
//! The architecture is in `docs/architecture.md`, the user's guide in `docs/`.
//! The modules:
//!
//! - [`protocol`]: packets, checksums, acks and the instruction ABI (spec §3),
//!   on the no_std `crab-protocol` crate;
//! - [`firmware`]: the robot side: receive, compile, queue, execute (spec §4),
//!   the no_std `crab-firmware` crate plus profile loading;
//! - [`comms`]: the computer side of the radio: acked delivery, faults, plugin;
//! - [`schedule`]: the control stages in their order, and the headless app;
//! - [`app`]: the apps of a match, built from the feature plugins;
//! - [`shutdown`]: stopping a live run: brake every robot, then exit;
//! - [`world`]: entities, smoothing, frames and game state;
//! - [`plan`]: plans as data, their compiler and the planner;
//! - [`vision`]: the OpenCV pipeline and synthetic frames;
//! - [`sim`]: the simulator: physics, robots, camera, referee, matches;
//! - [`console`]: the operator's web console;
//! - [`cli`]: the command line of the spec's appendix C and the subcommands;
//! - [`logging`]: the `-l` level list and `-z` purple output;
//! - [`assets`]: loading RON asset files with file:line:column errors;
//! - [`suggest`]: "did you mean" for misspelt names, and long names cut;
//! - [`fuzzing`]: the fuzz targets' properties (`crates/fuzz`, `make fuzz`).

pub mod app;
pub mod assets;
pub mod cli;
pub mod comms;
pub mod console;
pub mod firmware;
pub mod fuzzing;
pub mod logging;
pub mod plan;
pub mod protocol;
pub mod record;
pub mod schedule;
pub mod shutdown;
pub mod sim;
pub mod suggest;
pub mod vision;
pub mod world;
