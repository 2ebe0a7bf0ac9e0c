//! The production app's schedule has no order ambiguities: every plugin of
//! a live match (world, radios, planner with every action, vision, shutdown,
//! operator input) and the console, built as `crab --plan game` builds it,
//! with bevy's ambiguity checker set to fail.

use std::time::Duration;

use bevy_app::{PostUpdate, PreUpdate, Update};
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, ScheduleLabel};
use tractor_crab::app::{MatchSetup, live_app};
use tractor_crab::console::ConsoleConfig;
use tractor_crab::console::plugin::{Console, ConsolePlugin};
use tractor_crab::plan::reload::ActivePlan;
use tractor_crab::vision::VisionError;
use tractor_crab::vision::plugin::VisionPlugin;
use tractor_crab::world::{Pitch, Side, TeamColor};

#[test]
fn the_whole_live_app_has_no_order_ambiguities() {
    let (plan, _) = tractor_crab::plan::load(std::path::Path::new("plans/game.ron")).unwrap();
    let mut app = live_app(MatchSetup {
        plan: Some(ActivePlan::new(plan, None)),
        // A camera that never opens: the vision plugin's systems are all there.
        camera: Some(VisionPlugin::with_opener(
            Box::new(|| Err(VisionError::CameraClosed("none".into()))),
            Duration::from_secs(60),
        )),
        ..MatchSetup::new(TeamColor::Blue, Side::Left, Pitch::built_in(0).unwrap())
    });
    let config = ConsoleConfig::new("127.0.0.1:0".parse().unwrap(), None).unwrap();
    app.add_plugins(ConsolePlugin::new(Console::start(&config).unwrap()));
    let strict = || ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    };
    for label in [PreUpdate.intern(), Update.intern(), PostUpdate.intern()] {
        app.edit_schedule(label, |s| {
            s.set_build_settings(strict());
        });
    }
    // Building the schedules runs the checker; an ambiguity panics here.
    app.update();
    app.update();
    // The planner's systems are in: its robots got planners.
    let world = app.world_mut();
    assert_eq!(
        world
            .query::<&tractor_crab::plan::decision::DecisionClock>()
            .iter(world)
            .count(),
        2
    );
}
