//! Plans as data (spec section 7, appendix D): the geometry of decisions.
//!
//! - [`geometry`]: catch-points and rotation choice, the rotation threshold,
//!   the defending point, wiggle, interception, the pass scan.

pub mod geometry;
