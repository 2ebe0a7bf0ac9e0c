//! Builds the apps of a match from the feature plugins: live, or headless for tests and the simulator.
//!
//! The stages themselves are [`crate::schedule`]'s; this module only puts
//! the plugins together ([`add_match_plugins`], [`live_app`]), so no plugin
//! imports it. Every system of a match, by stage (docs/architecture.md
//! says what each does):
//!
//! | stage | systems (plugin) |
//! |---|---|
//! | Ingest | `ingest_radios` (comms), `ingest_vision` (vision), `apply_operator_commands` (operator), `apply_console_requests` (console), `reload_plan` (plan), `begin_shutdown` (shutdown) |
//! | Smooth | `switch_sides`, `smooth_detections` (world), `note_frames` (console) |
//! | Assess | `apply_game_state`, `end_restart_when_ball_moves` (world), `assess_situations` (plan) |
//! | Decide | `decision_due`, `select_goals`, `select_actions` (plan) |
//! | Act | `run_action::<A>` for each action, `record_decisions`, `send_actions` (plan), `note_actions` (console) |
//! | Transmit | `transmit_instructions` (comms) |
//! | Report | `publish_snapshot` (console), `finish_shutdown` (shutdown) |
//!
//! Not in a stage: the plan's `attach_planner` observer gives a robot its
//! planner components when it becomes ours.

use std::time::Duration;

use bevy_app::{App, ScheduleRunnerPlugin};
use bevy_time::TimePlugin;

pub use crate::schedule::{ControlSystems, StagesPlugin, headless_app};

/// Everything a live match needs besides the stages.
pub struct MatchSetup {
    /// Our team's colour.
    pub color: crate::world::TeamColor,
    /// The side our goal is on at the start.
    pub goal: crate::world::Side,
    /// The pitch.
    pub pitch: crate::world::Pitch,
    /// World parameters (smoothing, timing, tick rate).
    pub params: crate::world::WorldParams,
    /// Our robots' radios.
    pub radios: crate::comms::Radios,
    /// The plan, if the robots are to play (no plan: nothing is decided).
    pub plan: Option<crate::plan::reload::ActivePlan>,
    /// Vision on the camera or other frame source (none: nothing is seen).
    pub camera: Option<crate::vision::plugin::VisionPlugin>,
}

impl MatchSetup {
    /// A match of `color` defending the `goal` side on `pitch`, with the
    /// built-in world parameters and nothing else: no radios, no plan, no
    /// camera (set those with struct update syntax).
    pub fn new(
        color: crate::world::TeamColor,
        goal: crate::world::Side,
        pitch: crate::world::Pitch,
    ) -> MatchSetup {
        MatchSetup {
            color,
            goal,
            pitch,
            params: crate::world::WorldParams::default(),
            radios: crate::comms::Radios::default(),
            plan: None,
            camera: None,
        }
    }
}

/// The plugins of a match, on any app: world model, radios and, given a
/// plan, the planner.
pub fn add_match_plugins(app: &mut App, setup: MatchSetup) {
    let vision = setup.camera;
    app.insert_resource(setup.pitch)
        .insert_resource(setup.params)
        .add_plugins((
            crate::world::WorldPlugin {
                our_color: setup.color,
                our_goal: setup.goal,
            },
            crate::comms::CommsPlugin,
        ))
        .insert_resource(setup.radios);
    if let Some(plan) = setup.plan {
        app.insert_resource(plan)
            .add_plugins(crate::plan::plugin::PlanPlugin);
    }
    if let Some(vision) = vision {
        app.add_plugins(vision);
    }
}

/// A live match: time from the real clock, one tick every `1 / tick_rate`
/// seconds, operator commands from standard input; `run()` returns when the
/// operator quits, input ends or a SIGINT or SIGTERM comes, once every robot
/// has been braked ([`crate::shutdown`]).
pub fn live_app(setup: MatchSetup) -> App {
    let period = Duration::from_secs_f64(1.0 / setup.params.tick_rate);
    let mut app = App::new();
    app.add_plugins((
        TimePlugin,
        StagesPlugin,
        ScheduleRunnerPlugin::run_loop(period),
    ));
    add_match_plugins(&mut app, setup);
    app.add_plugins((
        crate::shutdown::ShutdownPlugin {
            signals: true,
            ..Default::default()
        },
        crate::world::operator::OperatorPlugin,
    ));
    app
}
