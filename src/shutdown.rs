//! Stopping a live run cleanly: on quit, end of input or a signal, brake every robot, wait briefly for the acks, then exit.
//!
//! Why it works as it does:
//! - Anything may ask for the stop, from any thread: the operator's input,
//!   the console, and the SIGINT and SIGTERM handlers. They all store a
//!   [`StopReason`] into one atomic ([`StopSwitch`]); a signal handler can do
//!   nothing else safely, and systems that only read a resource never
//!   conflict in the schedule.
//! - The stop is not an immediate `AppExit`: the robots would go on with
//!   their last instructions. [`begin_shutdown`] (in `Ingest`) notes the
//!   time; the radio's transmit system then sends every robot one BRAKE,
//!   ignores new instructions, and says whether the links have delivered
//!   it; [`finish_shutdown`] (in `Report`) exits once they have, or once
//!   the grace period is over, whichever comes first.
//! - The app's resources drop after the last tick, before `main` returns,
//!   so the vision thread is joined there, while OpenCV is still alive.
//! - A second SIGINT or SIGTERM during the grace period ends the process at
//!   once with status 1, as a user who presses Ctrl-C twice expects.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use bevy_app::{App, AppExit, Plugin, PostUpdate, PreUpdate};
use bevy_ecs::prelude::*;
use bevy_time::Time;

use crate::protocol::Instruction;
use crate::schedule::ControlSystems;

/// Why the run stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The operator typed `quit`.
    Quit,
    /// Standard input ended (Ctrl-D).
    InputEnded,
    /// SIGINT (Ctrl-C).
    Interrupt,
    /// SIGTERM.
    Terminate,
}

impl StopReason {
    const ALL: [StopReason; 4] = [
        StopReason::Quit,
        StopReason::InputEnded,
        StopReason::Interrupt,
        StopReason::Terminate,
    ];

    /// The atomic's value for this reason (0 means no stop asked).
    const fn code(self) -> usize {
        match self {
            StopReason::Quit => 1,
            StopReason::InputEnded => 2,
            StopReason::Interrupt => 3,
            StopReason::Terminate => 4,
        }
    }

    /// How the log says it.
    pub const fn describe(self) -> &'static str {
        match self {
            StopReason::Quit => "the operator quit",
            StopReason::InputEnded => "operator input ended",
            StopReason::Interrupt => "interrupted (SIGINT)",
            StopReason::Terminate => "terminated (SIGTERM)",
        }
    }
}

/// A request to stop, shared with every thread that may make it.
#[derive(Resource, Debug, Clone, Default)]
pub struct StopSwitch(Arc<AtomicUsize>);

impl StopSwitch {
    /// Ask for the stop; the first reason given is kept.
    pub fn request(&self, reason: StopReason) {
        let _ = self
            .0
            .compare_exchange(0, reason.code(), Ordering::AcqRel, Ordering::Acquire);
    }

    /// The reason asked for, if any.
    pub fn requested(&self) -> Option<StopReason> {
        let code = self.0.load(Ordering::Acquire);
        StopReason::ALL.into_iter().find(|r| r.code() == code)
    }

    /// Store `reason` on SIGINT or SIGTERM (the handler only stores an
    /// integer); a second signal while stopping exits with status 1.
    pub fn on_signals(&self) -> std::io::Result<()> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let stopping = Arc::new(std::sync::atomic::AtomicBool::new(false));
        for (signal, reason) in [
            (SIGINT, StopReason::Interrupt),
            (SIGTERM, StopReason::Terminate),
        ] {
            // Registered first, so it sees the flag as it was before this
            // signal set it: only a second signal ends the process.
            signal_hook::flag::register_conditional_shutdown(signal, 1, stopping.clone())?;
            signal_hook::flag::register(signal, stopping.clone())?;
            signal_hook::flag::register_usize(signal, self.0.clone(), reason.code())?;
        }
        Ok(())
    }
}

/// Where the stop stands.
#[derive(Resource, Debug, Clone)]
pub struct Shutdown {
    /// How long to wait for the robots to acknowledge the BRAKE.
    pub grace: Duration,
    /// What every robot we drive is sent when the run stops.
    pub brake: Instruction,
    /// When the stop began (app time) and why.
    pub since: Option<(Duration, StopReason)>,
    /// Whether the BRAKE has been handed to every link (set by the radio).
    pub braked: bool,
    /// Whether every link has delivered what it was given (set by the
    /// radio after each transmit while stopping).
    pub delivered: bool,
}

impl Default for Shutdown {
    fn default() -> Self {
        Shutdown {
            grace: Duration::from_secs(1),
            brake: Instruction::Brake(1000),
            since: None,
            braked: false,
            delivered: false,
        }
    }
}

impl Shutdown {
    /// Whether the run is stopping.
    pub fn stopping(&self) -> bool {
        self.since.is_some()
    }
}

/// What [`finish_shutdown`] does at `now`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Finish {
    /// Not stopping, or still waiting.
    Wait,
    /// Every robot acknowledged the BRAKE.
    Delivered,
    /// The grace period ran out first.
    GaveUp,
}

/// The pure rule: exit once delivered, or once the grace period is over.
pub fn finish(shutdown: &Shutdown, now: Duration) -> Finish {
    match shutdown.since {
        None => Finish::Wait,
        Some(_) if shutdown.braked && shutdown.delivered => Finish::Delivered,
        Some((since, _)) if now.saturating_sub(since) >= shutdown.grace => Finish::GaveUp,
        Some(_) => Finish::Wait,
    }
}

/// Adds the stop: the [`StopSwitch`], the [`Shutdown`] state and its two
/// systems; `signals` also registers SIGINT and SIGTERM (live runs only:
/// a test process must keep its own handlers).
#[derive(Debug, Clone, Default)]
pub struct ShutdownPlugin {
    /// Register the signal handlers.
    pub signals: bool,
    /// The switch to use (a clone is shared with other threads).
    pub switch: StopSwitch,
}

impl Plugin for ShutdownPlugin {
    fn build(&self, app: &mut App) {
        if self.signals
            && let Err(e) = self.switch.on_signals()
        {
            tracing::warn!("Ctrl-C and SIGTERM will not stop the run cleanly: {e}");
        }
        app.insert_resource(self.switch.clone())
            .init_resource::<Shutdown>()
            .add_systems(PreUpdate, begin_shutdown.in_set(ControlSystems::Ingest))
            .add_systems(PostUpdate, finish_shutdown.in_set(ControlSystems::Report));
    }
}

/// Note when a stop was asked for.
pub fn begin_shutdown(time: Res<Time>, switch: Res<StopSwitch>, mut shutdown: ResMut<Shutdown>) {
    if shutdown.since.is_none()
        && let Some(reason) = switch.requested()
    {
        tracing::info!("{}; braking the robots and stopping", reason.describe());
        shutdown.since = Some((time.elapsed(), reason));
    }
}

/// Exit once the robots have the BRAKE, or the grace period is over.
pub fn finish_shutdown(time: Res<Time>, shutdown: Res<Shutdown>, mut exit: MessageWriter<AppExit>) {
    match finish(&shutdown, time.elapsed()) {
        Finish::Wait => {}
        Finish::Delivered => {
            tracing::info!("every robot acknowledged the BRAKE; stopped");
            exit.write(AppExit::Success);
        }
        Finish::GaveUp => {
            tracing::warn!(
                "not every robot acknowledged the BRAKE within {:?}; stopped anyway",
                shutdown.grace
            );
            exit.write(AppExit::Success);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_reason_is_kept() {
        let s = StopSwitch::default();
        assert_eq!(s.requested(), None);
        s.request(StopReason::Terminate);
        s.request(StopReason::Quit);
        assert_eq!(s.requested(), Some(StopReason::Terminate));
    }

    #[test]
    fn it_exits_once_delivered_or_after_the_grace_period() {
        let mut s = Shutdown::default();
        let t = Duration::from_millis;
        assert_eq!(finish(&s, t(5000)), Finish::Wait);
        s.since = Some((t(1000), StopReason::Quit));
        assert_eq!(finish(&s, t(1100)), Finish::Wait);
        s.delivered = true;
        assert_eq!(finish(&s, t(1100)), Finish::Wait, "not braked yet");
        s.braked = true;
        assert_eq!(finish(&s, t(1100)), Finish::Delivered);
        s.delivered = false;
        assert_eq!(finish(&s, t(1999)), Finish::Wait);
        assert_eq!(finish(&s, t(2000)), Finish::GaveUp);
    }
}
