//! The radio in the ECS: `Ingest` reads what robots said, `Transmit` sends.
//!
//! Other stages ask for instructions to be sent with a [`SendInstructions`]
//! message; `transmit_instructions` hands them to the robot's link (the
//! newest wins) and lets resends out; `ingest_radios` drains what came back,
//! logs the robots' debug and error messages under their names, and keeps
//! the [`LinkStats`] resource up to date.

use std::collections::BTreeMap;

use bevy_app::{App, Plugin, PostUpdate, PreUpdate};
use bevy_ecs::prelude::*;
use bevy_time::Time;

use super::radio::{Radio, RadioEvent};
use super::stats;
use crate::protocol::{Address, Checksum, Instruction};
use crate::schedule::ControlSystems;
use crate::shutdown::Shutdown;

/// A request to send instructions to one of our robots.
#[derive(Debug, Clone, PartialEq, Eq, Message)]
pub struct SendInstructions {
    /// `1` or `2`.
    pub robot: Address,
    /// What to send.
    pub instructions: Vec<Instruction>,
}

/// Instructions handed to a robot's link.
#[derive(Debug, Clone, PartialEq, Eq, Message)]
pub struct InstructionsSent {
    /// The robot.
    pub robot: Address,
    /// The packet's checksum.
    pub checksum: Checksum,
    /// What was sent.
    pub instructions: Vec<Instruction>,
}

/// The radios of our robots, by address.
#[derive(Resource, Default)]
pub struct Radios(pub BTreeMap<Address, Radio>);

/// The link statistics of each robot, refreshed every tick.
#[derive(Resource, Debug, Default, Clone)]
pub struct LinkStats(pub BTreeMap<Address, stats::LinkStats>);

/// Adds the radio systems; insert [`Radios`] to give it robots to talk to.
#[derive(Debug, Clone, Copy, Default)]
pub struct CommsPlugin;

impl Plugin for CommsPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<Radios>()
            .init_resource::<LinkStats>()
            .add_message::<SendInstructions>()
            .add_message::<InstructionsSent>()
            .add_systems(PreUpdate, ingest_radios.in_set(ControlSystems::Ingest))
            .add_systems(
                PostUpdate,
                transmit_instructions.in_set(ControlSystems::Transmit),
            );
    }
}

/// Drain every radio, log what robots said, refresh the statistics.
pub fn ingest_radios(time: Res<Time>, mut radios: ResMut<Radios>, mut stats: ResMut<LinkStats>) {
    let now = time.elapsed();
    for (robot, radio) in radios.0.iter_mut() {
        for event in radio.ingest(now) {
            log_event(*robot, &event);
        }
        // Copy the statistics (their sample windows are large) only when
        // they moved on, not on every tick; comparing the windows every tick
        // was 2% of a simulated match.
        let now_stats = radio.link().stats();
        if stats
            .0
            .get(robot)
            .is_none_or(|s| now_stats.moved_on_from(s))
        {
            stats.0.insert(*robot, now_stats.clone());
        }
    }
}

/// Hand new instructions to the links, then let resends out. While the run
/// stops ([`Shutdown`]), every robot gets the stop's BRAKE once and nothing
/// else, and the shutdown learns whether the links have delivered it.
pub fn transmit_instructions(
    time: Res<Time>,
    mut requests: MessageReader<SendInstructions>,
    mut sent: MessageWriter<InstructionsSent>,
    mut radios: ResMut<Radios>,
    shutdown: Option<ResMut<Shutdown>>,
) {
    let now = time.elapsed();
    let mut shutdown = shutdown.filter(|s| s.stopping());
    // Only the newest request per robot matters: it would supersede the rest.
    let mut latest: BTreeMap<Address, &SendInstructions> = BTreeMap::new();
    for request in requests.read() {
        latest.insert(request.robot, request);
    }
    let mut newest: BTreeMap<Address, Vec<Instruction>> = latest
        .into_iter()
        .map(|(robot, r)| (robot, r.instructions.clone()))
        .collect();
    if let Some(shutdown) = shutdown.as_mut() {
        // Stopping: the BRAKE to every robot, once, instead of any request.
        newest.clear();
        if !shutdown.braked {
            newest.extend(radios.0.keys().map(|&robot| (robot, vec![shutdown.brake])));
            shutdown.braked = true;
        }
    }
    for (robot, instructions) in newest {
        let Some(radio) = radios.0.get_mut(&robot) else {
            tracing::warn!(
                "robot {robot} ({}) has no radio; instructions dropped",
                robot.name()
            );
            continue;
        };
        match radio.send(&instructions, now) {
            Ok(checksum) => {
                sent.write(InstructionsSent {
                    robot,
                    checksum,
                    instructions,
                });
            }
            Err(e) => tracing::error!("robot {robot} ({}): not sent: {e}", robot.name()),
        }
    }
    for radio in radios.0.values_mut() {
        radio.transmit(now);
    }
    if let Some(shutdown) = shutdown.as_mut() {
        // A robot whose RF stick is gone cannot be waited for.
        shutdown.delivered = radios
            .0
            .values()
            .all(|r| r.link().pending().is_none() || !r.connected());
    }
}

fn log_event(robot: Address, event: &RadioEvent) {
    let name = robot.name();
    match event {
        RadioEvent::Delivered(d) => tracing::debug!(
            "{name}: packet {} acknowledged after {:.1} ms ({} sends)",
            d.checksum,
            d.delivery.as_secs_f64() * 1e3,
            d.sends
        ),
        RadioEvent::Debug(text) => tracing::info!("{name} says: {text}"),
        RadioEvent::Error(text) => tracing::warn!("{name} reports an error: {text}"),
        RadioEvent::Corrupted(line) => {
            tracing::debug!("{name}: corrupted line {:?}", String::from_utf8_lossy(line))
        }
        RadioEvent::Lost(why) => tracing::error!(
            "{name}'s RF stick is gone ({why}); the match goes on, retrying every 500 ms"
        ),
        RadioEvent::Back => {
            tracing::info!("{name}'s RF stick is back; resending the newest packet")
        }
    }
}
