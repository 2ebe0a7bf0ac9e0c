//! Helpers shared by integration tests: simulated robots on in-process channels, a planned match app.

// Each test binary that includes this file uses only some of it.
#![allow(dead_code)]

use tractor_crab::comms::{ChannelEndpoint, Link, LinkConfig, Radio, Radios};
use tractor_crab::firmware::{Firmware, RobotProfile};
use tractor_crab::protocol::Address;

/// A robot's firmware on the far end of a channel.
pub struct ChannelRobot {
    /// The robot's end of the channel.
    pub end: ChannelEndpoint,
    /// Its firmware.
    pub fw: Firmware,
}

impl ChannelRobot {
    /// Take in what the PC sent, then send back what the firmware says
    /// (acks and messages), unless `answer` is false (a robot whose replies
    /// are all lost).
    pub fn serve(&mut self, now_ms: u32, answer: bool) {
        while let Some(line) = self.end.recv_raw() {
            self.fw.receive(&line, now_ms);
        }
        while let Some(out) = self.fw.next_output() {
            if answer {
                self.end.send_raw(out.to_vec());
            }
        }
    }

    /// The payloads the firmware ran since the last call.
    pub fn runs(&mut self) -> Vec<Vec<u8>> {
        std::iter::from_fn(|| self.fw.next_event())
            .filter_map(|e| e.ran().map(<[u8]>::to_vec))
            .collect()
    }
}

/// A radio for each of `robots`, each on its own channel to a robot of its own.
pub fn radios(robots: &[Address]) -> (Radios, Vec<ChannelRobot>) {
    let mut radios = Radios::default();
    let mut far = Vec::new();
    for (i, &id) in robots.iter().enumerate() {
        let (pc, end) = ChannelEndpoint::pair();
        radios.0.insert(
            id,
            Radio::new(Link::new(id, LinkConfig::default(), i as u64), Box::new(pc)),
        );
        far.push(ChannelRobot {
            end,
            fw: Firmware::new(id, RobotProfile::default()),
        });
    }
    (radios, far)
}

/// A headless match app (40 ms ticks, no vision delay) of `color`
/// defending the `goal` side on pitch 0, playing `plan`; not yet updated.
pub fn planned_app(
    plan: tractor_crab::plan::Plan,
    path: Option<std::path::PathBuf>,
    color: tractor_crab::world::TeamColor,
    goal: tractor_crab::world::Side,
) -> bevy_app::App {
    use tractor_crab::app::{MatchSetup, add_match_plugins, headless_app};
    let mut app = headless_app(std::time::Duration::from_millis(40));
    add_match_plugins(
        &mut app,
        MatchSetup {
            params: tractor_crab::world::WorldParams {
                vision_delay: 0.0,
                ..Default::default()
            },
            plan: Some(tractor_crab::plan::reload::ActivePlan::new(plan, path)),
            ..MatchSetup::new(
                color,
                goal,
                tractor_crab::world::Pitch::built_in(0).expect("the built-in pitch"),
            )
        },
    );
    app
}

/// A component of our defender's entity as the last update left it (its
/// `Situation`, `DecisionClock`, planner `Memory`, ...).
pub fn defender<C: bevy_ecs::component::Component + Clone>(app: &mut bevy_app::App) -> C {
    ours(app, Address::Defender)
}

/// The same, of the robot of ours at `link`.
pub fn ours<C: bevy_ecs::component::Component + Clone>(
    app: &mut bevy_app::App,
    link: Address,
) -> C {
    use tractor_crab::world::Controlled;
    let world = app.world_mut();
    world
        .query::<(&Controlled, &C)>()
        .iter(world)
        .find(|(c, _)| c.link == link)
        .map(|(_, x)| x.clone())
        .unwrap_or_else(|| panic!("our {link} has a {}", std::any::type_name::<C>()))
}

/// A refereed match of `ours` against `plans/opponents/basic.ron` on pitch
/// 0 with the default figures, seed `seed`.
pub fn sim_config(
    seed: u64,
    ours: tractor_crab::plan::Plan,
) -> tractor_crab::sim::game::MatchConfig {
    tractor_crab::sim::game::MatchConfig {
        seed,
        ..tractor_crab::sim::game::MatchConfig::new(
            tractor_crab::world::Pitch::built_in(0).unwrap(),
            tractor_crab::world::WorldParams::default(),
            tractor_crab::sim::params::SimParams::default(),
            ours,
            tractor_crab::plan::load(std::path::Path::new("plans/opponents/basic.ron"))
                .unwrap()
                .0,
        )
    }
}

/// `crab --plan game --sim` with `args` exits 2 before the match, saying
/// `says` on stderr.
pub fn refused_before_a_sim_match<S: AsRef<std::ffi::OsStr> + std::fmt::Debug>(
    args: &[S],
    says: &str,
) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_crab"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "--plan",
            "game",
            "--sim",
            "--no-console",
            "--minutes",
            "0.01",
        ])
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(says), "{args:?}: {err}");
    assert!(
        !String::from_utf8_lossy(&o.stdout).contains("simulated match"),
        "{args:?}: refused before the match"
    );
}
