//! Tractor Crab: robot football from an overhead camera.
//!
//! - [`protocol`]: packets, checksums, acks and the instruction ABI (spec §3);
//! - [`suggest`]: "did you mean" for misspelt names.

pub mod protocol;
pub mod suggest;
