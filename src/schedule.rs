//! The control stages in their one fixed order, and a headless app that runs them.
//!
//! One tick runs `PreUpdate: Ingest`, then `Update: Smooth, Assess, Decide,
//! Act`, then `PostUpdate: Transmit, Report` (docs/architecture.md). Feature
//! plugins add systems only into these sets; they are chained here and
//! nowhere else. This module imports no plugin, so every plugin can import
//! it; `app.rs` builds apps from the plugins. Logic reads bevy `Time`: live
//! runs advance it from the real clock, tests and the simulator by fixed
//! steps ([`headless_app`]).

use std::time::Duration;

use bevy_app::{App, First, MainScheduleOrder, Plugin, PostUpdate, PreUpdate, Update};
use bevy_ecs::message::{MessageRegistry, ShouldUpdateMessages};
use bevy_ecs::schedule::{IntoScheduleConfigs, ScheduleLabel, SystemSet};
use bevy_time::{TimePlugin, TimeUpdateStrategy};

/// The stages of one control tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, SystemSet)]
pub enum ControlSystems {
    /// Drain channels (radio, vision) into components and messages.
    Ingest,
    /// Detections into smoothed poses.
    Smooth,
    /// Derived facts of the world.
    Assess,
    /// Goal and action choice.
    Decide,
    /// Actions into ABI instructions.
    Act,
    /// Instructions onto the radio links.
    Transmit,
    /// What the tick did, to those watching (the console).
    Report,
}

/// Orders the control stages.
#[derive(Debug, Clone, Copy, Default)]
pub struct StagesPlugin;

impl Plugin for StagesPlugin {
    fn build(&self, app: &mut App) {
        // A tick runs only the schedules the stages use (and `First`, where
        // time and messages move on). bevy's fixed-step loop, scene spawning
        // and `Last` are empty here, yet running them cost more than half
        // of an idle update (7.6 against 3.1 us).
        let kept = [
            First.intern(),
            PreUpdate.intern(),
            Update.intern(),
            PostUpdate.intern(),
        ];
        let world = app.world_mut();
        world
            .resource_mut::<MainScheduleOrder>()
            .labels
            .retain(|label| kept.contains(label));
        // With a fixed-step loop, bevy clears old messages only after a fixed
        // step has run; without one, it must clear them every tick, or every
        // message ever written stays in memory.
        if let Some(mut registry) = world.get_resource_mut::<MessageRegistry>() {
            registry.should_update = ShouldUpdateMessages::Always;
        }
        app.configure_sets(PreUpdate, ControlSystems::Ingest)
            .configure_sets(
                Update,
                (
                    ControlSystems::Smooth,
                    ControlSystems::Assess,
                    ControlSystems::Decide,
                    ControlSystems::Act,
                )
                    .chain(),
            )
            .configure_sets(
                PostUpdate,
                (ControlSystems::Transmit, ControlSystems::Report).chain(),
            );
    }
}

/// An app with time and the stages, whose `Time` moves on by `step` on
/// every `update()`: for tests and the simulator.
pub fn headless_app(step: Duration) -> App {
    let mut app = App::new();
    app.add_plugins((TimePlugin, StagesPlugin))
        .insert_resource(TimeUpdateStrategy::ManualDuration(step));
    app
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy_ecs::prelude::*;
    use bevy_time::Time;

    #[derive(Resource, Default)]
    struct Order(Vec<&'static str>);

    fn mark(name: &'static str) -> impl FnMut(ResMut<Order>) {
        move |mut order: ResMut<Order>| order.0.push(name)
    }

    #[test]
    fn stages_run_in_their_order() {
        let mut app = headless_app(Duration::from_millis(10));
        app.init_resource::<Order>();
        // Added in scrambled order on purpose.
        app.add_systems(
            PostUpdate,
            mark("transmit").in_set(ControlSystems::Transmit),
        )
        .add_systems(Update, mark("act").in_set(ControlSystems::Act))
        .add_systems(Update, mark("smooth").in_set(ControlSystems::Smooth))
        .add_systems(Update, mark("decide").in_set(ControlSystems::Decide))
        .add_systems(PreUpdate, mark("ingest").in_set(ControlSystems::Ingest))
        .add_systems(Update, mark("assess").in_set(ControlSystems::Assess));
        app.update();
        assert_eq!(
            app.world().resource::<Order>().0,
            ["ingest", "smooth", "assess", "decide", "act", "transmit"]
        );
    }

    #[test]
    fn a_tick_runs_only_the_schedules_the_stages_use() {
        let mut app = headless_app(Duration::from_millis(10));
        app.init_resource::<Order>();
        app.add_systems(First, mark("first"))
            .add_systems(bevy_app::FixedUpdate, mark("fixed"))
            .add_systems(bevy_app::Last, mark("last"))
            .add_systems(Update, mark("update"));
        // 100 ms: a fixed step (64 Hz) would be due several times over.
        for _ in 0..10 {
            app.update();
        }
        let order = &app.world().resource::<Order>().0;
        assert_eq!(order.iter().filter(|&&m| m == "first").count(), 10);
        assert_eq!(order.iter().filter(|&&m| m == "update").count(), 10);
        assert!(
            !order.contains(&"fixed") && !order.contains(&"last"),
            "{order:?}"
        );
    }

    #[derive(Message)]
    struct Ping;

    #[test]
    fn old_messages_are_cleared_without_a_fixed_step() {
        let mut app = headless_app(Duration::from_millis(10));
        app.add_message::<Ping>().add_systems(
            Update,
            |mut pings: MessageWriter<Ping>, mut n: Local<u32>| {
                *n += 1;
                if *n == 1 {
                    pings.write(Ping);
                }
            },
        );
        app.update();
        assert_eq!(app.world().resource::<Messages<Ping>>().len(), 1);
        // A message lives for two updates, then it is gone.
        for _ in 0..3 {
            app.update();
        }
        assert_eq!(app.world().resource::<Messages<Ping>>().len(), 0);
    }

    #[test]
    fn time_moves_by_the_step() {
        let mut app = headless_app(Duration::from_millis(10));
        app.update();
        app.update();
        app.update();
        let elapsed = app.world().resource::<Time>().elapsed();
        // The first update starts the clock; each later one adds a step.
        assert_eq!(elapsed, Duration::from_millis(20));
    }
}
