//! The simulator (docs/simulator.md): it replaces only the hardware
//! edge, camera, radio and robot bodies, so everything between runs as in a
//! real match.
//!
//! - [`params`]: the simulator's figures (`assets/sim.ron`);
//! - [`physics`]: the pitch in rapier2d: walls, goals, ball, robots, arms, kicker;
//! - [`robot`]: the firmware model driving a body through its `Hal`;
//! - [`camera`]: noisy, delayed detections of the true poses;
//! - [`referee`]: goals, halves, the final whistle;
//! - [`config`]: what a match is played with;
//! - [`game`]: a match: physics, robots, camera, referee and one control app per team;
//! - [`drill`]: the shots and grab drills;
//! - [`touches`]: touches that turn the ball at the toucher's own goal, and what it was doing;
//! - [`summary`]: many matches' figures, the win rate with its Wilson interval.

pub mod camera;
pub mod config;
pub mod drill;
pub mod game;
pub mod params;
pub mod physics;
pub mod referee;
pub mod robot;
pub mod stats;
pub mod summary;
pub mod touches;
