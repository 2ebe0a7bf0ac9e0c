//! Recording a match to MCAP: detections, the world, game state, decisions, radio, log lines and camera frames on one file, readable while it grows.
//!
//! [`mod@file`] is the writer and its rules (a chunk a second, a full disk
//! stops the recording and not the match), [`channels`] the topics and
//! their messages, [`scene`] the Foxglove 3D scene, [`plugin`] the
//! recorder and [`systems`] what it writes each tick; [`read`] reads a
//! recording back and [`replay`] feeds it through a plan; [`live`] serves
//! the same channels to the Foxglove app as they are written.
//! docs/recording.md is the user's page.

pub mod background;
pub mod channels;
pub mod file;
pub mod items;
pub mod live;
mod live_proxy;
pub mod logs;
pub mod plugin;
pub mod read;
pub mod replay;
pub mod scene;
pub mod systems;

pub use channels::Topic;
pub use file::{RecordError, Recording};
