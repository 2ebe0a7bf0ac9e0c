//! The robot's firmware on the PC: the no_std `crab-firmware` crate, plus loading its profile from RON.
//!
//! Everything that runs on a robot is the `crab-firmware` crate
//! (`crates/firmware`, re-exported here): no std, no heap, hardware only
//! through [`Hal`]. What only the PC does is here: [`profile::load`] and
//! [`profile::parse`] read and check a robot profile file, with errors that
//! name the file and, for syntax, the line and column.

pub use crab_firmware::*;

pub mod profile;

/// Errors loading a robot profile.
pub type FirmwareError = crate::assets::AssetError;
