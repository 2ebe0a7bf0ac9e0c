//! The vision figures of a pitch file: marker sizes, tolerances, filters.
//!
//! Plain data of the pitch file, kept with it in the world so that the
//! world never imports vision; the pipeline reads it as `vision::params`.

use serde::{Deserialize, Serialize};

/// Sizes in millimetres; the pipeline accepts markers within
/// `size_tolerance` of them (both ways).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VisionParams {
    /// The black top plate's side.
    pub plate: f64,
    /// The team-colour centre dot's diameter.
    pub centre_dot: f64,
    /// Each corner dot's diameter.
    pub corner_dot: f64,
    /// How far the corner dots' centres sit from the plate centre along each axis.
    pub corner_offset: f64,
    /// The ball's diameter.
    pub ball: f64,
    /// Accepted relative size error of markers (0.3: +-30%).
    pub size_tolerance: f64,
    /// Gaussian blur kernel, pixels (odd).
    pub blur: i32,
    /// The heading is the direction from the odd corner dot to the centre
    /// turned this many degrees counter-clockwise.
    pub heading_offset: f64,
    /// The least a blob's area may fill of its enclosing circle to be the ball.
    pub ball_roundness: f64,
    /// Millimetres per pixel, roughly, for turning sizes into pixel areas.
    pub mm_per_px: f64,
    /// Hysteresis for the corner dots (green, pink): a dot is the pixels
    /// inside its colour's range with the V minimum scaled by this,
    /// connected to at least one pixel inside the range itself, so a small
    /// dot softened by the lens keeps its size (1: no hysteresis). Only the
    /// plate search uses corner dots, and its geometry checks keep out what
    /// the wider range lets in.
    pub hysteresis: f64,
}

impl Default for VisionParams {
    fn default() -> Self {
        VisionParams {
            plate: 110.0,
            centre_dot: 40.0,
            corner_dot: 30.0,
            corner_offset: 35.0,
            ball: 50.0,
            size_tolerance: 0.3,
            blur: 3,
            heading_offset: 45.0,
            ball_roundness: 0.5,
            mm_per_px: 5.0,
            hysteresis: 0.85,
        }
    }
}
