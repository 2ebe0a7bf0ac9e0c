//! A simulated match: the physics, four robots on the firmware model, the
//! camera, the referee, and one production control app per team.
//!
//! Each team is an `App` with the project's own plugins (world model,
//! planner, radios), exactly as in a real match: its radios talk over
//! in-process channels, through the fault injector, to its robots'
//! firmware, and it sees what the simulated camera sees. Time moves in
//! fixed steps: one millisecond for the firmware, five for the physics, one
//! control tick (from `tick_rate`) for the apps. Everything random draws
//! from the seed, so a match is the same every time it is played.

use std::collections::BTreeMap;
use std::time::Duration;

use bevy_app::App;
use glam::DVec2;

use super::camera::{Camera, Seen};
pub use super::config::MatchConfig;
use super::physics::Physics;
use super::referee::{Call, Referee, heading_into_goal, index, other};
use super::robot::SimRobot;
pub use super::stats::{GoalRecord, GoalSource, GoalSources, MatchStats};
use super::touches::{GoalwardTouch, Step, TouchWatch};
use crate::app::{MatchSetup, add_match_plugins};
use crate::comms::faults::Faults;
use crate::comms::{ChannelEndpoint, Link, LinkConfig, Radio, Radios};
use crate::plan::reload::ActivePlan;
use crate::protocol::Address;
use crate::schedule::headless_app;
use crate::world::{
    GameState, Pitch, PlateColor, SetGameState, Side, StateSource, SwitchSides, Team, TeamColor,
};

/// Physics step, ms.
pub const PHYSICS_MS: u32 = 5;

/// Seconds between placing everything for a kickoff and calling it, so
/// that both teams have seen the ball on its spot before the restart
/// begins (a restart ends when the ball moves).
pub const PLACEMENT_S: f64 = 1.0;

/// One team's control app and its robots.
pub struct TeamRun {
    /// Its colour.
    pub color: TeamColor,
    /// The production control loop.
    pub app: App,
}

/// A match being played.
pub struct Match {
    /// The pitch in rapier.
    pub physics: Physics,
    /// Blue green, blue pink, yellow green, yellow pink.
    pub robots: Vec<SimRobot>,
    /// Ours first, then theirs.
    pub teams: Vec<TeamRun>,
    /// The camera.
    pub camera: Camera,
    /// The referee.
    pub referee: Referee,
    pitch: Pitch,
    plates: [(TeamColor, PlateColor); 4],
    playing: [bool; 4],
    refereed: bool,
    defender_plate: PlateColor,
    now_ms: u64,
    tick_ms: u32,
    /// The figures so far.
    pub stats: MatchStats,
    last_touch: Option<usize>,
    /// Whether the last touch was a kick.
    last_kicked: bool,
    /// Whether the ball was coming at the toucher's own goal as the last
    /// touch began.
    last_going_in: bool,
    kicks_seen: [u32; 4],
    /// A kickoff to call, when, and by whom.
    pending_kickoff: Option<(u64, TeamColor)>,
    /// A ball coming at the goal on this side, and whether it was saved.
    threat: Option<(Side, bool)>,
    /// Touches that turn the ball at the toucher's own goal.
    touch_watch: TouchWatch,
}

/// The robot slots: each team's green then pink plate.
const PLATES: [(TeamColor, PlateColor); 4] = [
    (TeamColor::Blue, PlateColor::Green),
    (TeamColor::Blue, PlateColor::Pink),
    (TeamColor::Yellow, PlateColor::Green),
    (TeamColor::Yellow, PlateColor::Pink),
];

impl Match {
    /// Set up a match: robots at their kickoff places, blue to kick off.
    pub fn new(config: MatchConfig) -> Result<Match, crate::vision::VisionError> {
        let MatchConfig {
            pitch,
            world,
            sim,
            ours,
            ours_path,
            theirs,
            our_color,
            our_goal,
            seed,
            camera,
            playing,
            refereed,
        } = config;
        let tick_ms = (1000.0 / world.tick_rate).round().max(1.0) as u32;
        let mut physics = Physics::new(&pitch, &sim, f64::from(PHYSICS_MS) / 1000.0);
        let profile = sim.robot_profile();
        let link_config = LinkConfig {
            extensions: sim.extensions,
            ..LinkConfig::default()
        };
        let faults = Faults {
            loss: sim.radio_loss,
            latency: Duration::from_millis(sim.radio_latency_ms),
            ..Faults::NONE
        };
        let mut robots = Vec::new();
        let mut teams = Vec::new();
        let left = if our_goal == Side::Left {
            our_color
        } else {
            other(our_color)
        };
        for (color, plan, path) in [
            (our_color, ours, ours_path),
            (other(our_color), theirs, None),
        ] {
            let goal = if color == left {
                Side::Left
            } else {
                Side::Right
            };
            let mut radios = BTreeMap::new();
            for (k, &(c, plate)) in PLATES.iter().enumerate() {
                if c != color {
                    continue;
                }
                let id = if plate == world.defender_plate {
                    Address::Defender
                } else {
                    Address::Attacker
                };
                let (pc, robot) = ChannelEndpoint::pair();
                let s = seed.wrapping_mul(31).wrapping_add(k as u64 * 7 + 1);
                let link = Link::new(id, link_config, s);
                radios.insert(
                    id,
                    Radio::new(link, Box::new(pc)).with_faults(faults, faults, s + 3),
                );
                let body = physics.add_robot(DVec2::ZERO, 0.0);
                let mut sim_robot = SimRobot::new(id, profile.clone(), body, robot, &sim, s + 5);
                if color == our_color {
                    let (defender, attacker) = sim.our_motor_strength;
                    sim_robot.weaken(if id == Address::Defender {
                        defender
                    } else {
                        attacker
                    });
                }
                robots.push((k, sim_robot));
            }
            let mut app = headless_app(Duration::from_millis(u64::from(tick_ms)));
            add_match_plugins(
                &mut app,
                MatchSetup {
                    params: world.clone(),
                    radios: Radios(radios),
                    plan: Some(ActivePlan::new(plan, path)),
                    ..MatchSetup::new(color, goal, pitch.clone())
                },
            );
            // The first update runs at time 0, as the simulation starts:
            // from then on both clocks move on by one tick together.
            app.update();
            teams.push(TeamRun { color, app });
        }
        robots.sort_by_key(|(k, _)| *k);
        let robots = robots.into_iter().map(|(_, r)| r).collect();
        let mut m = Match {
            physics,
            robots,
            teams,
            camera: Camera::new(&pitch, &sim, camera, seed.wrapping_add(99))?,
            playing,
            refereed,
            referee: Referee::new(&pitch, sim.half_s, left),
            plates: PLATES,
            defender_plate: world.defender_plate,
            pitch,
            now_ms: 0,
            tick_ms,
            stats: MatchStats::default(),
            last_touch: None,
            last_kicked: false,
            last_going_in: false,
            kicks_seen: [0; 4],
            pending_kickoff: None,
            threat: None,
            touch_watch: TouchWatch::default(),
        };
        m.kickoff(TeamColor::Blue);
        Ok(m)
    }

    /// Record our team's side of the match with `plugin`.
    pub fn record(&mut self, plugin: crate::record::plugin::RecordPlugin) {
        self.teams[0].app.add_plugins(plugin);
    }

    /// Finish the recording, if there is one, with the score and the goals
    /// each team scored against itself.
    pub fn finish_recording(&mut self) -> Result<(), crate::record::RecordError> {
        let ours = self.teams[0].color;
        let (us, them) = (
            super::referee::index(ours),
            super::referee::index(ours.other()),
        );
        let result = [
            ("goals_for", self.stats.goals[us]),
            ("goals_against", self.stats.goals[them]),
            ("own_goals", self.stats.own_goals[us]),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .chain([
            ("seconds".to_string(), format!("{:.2}", self.now())),
            (
                "goals".to_string(),
                super::stats::goal_lines(&self.stats.goal_log),
            ),
        ])
        .collect();
        crate::record::plugin::finish(&mut self.teams[0].app, result)
    }

    /// Simulated time, s.
    pub fn now(&self) -> f64 {
        self.now_ms as f64 / 1000.0
    }

    /// The control tick, ms.
    pub fn tick_ms(&self) -> u32 {
        self.tick_ms
    }

    /// Where robot slot `k` stands at a kickoff by `kicker`.
    fn kickoff_place(&self, k: usize, kicker: TeamColor) -> (DVec2, f64) {
        let (team, plate) = self.plates[k];
        let l = self.pitch.spec.length / 2.0;
        // Facing the other goal from the team's own half.
        let s = if self.referee.left == team { -1.0 } else { 1.0 };
        let heading = if s < 0.0 { 0.0 } else { std::f64::consts::PI };
        let at = if plate == self.defender_plate {
            DVec2::new(s * (l - 350.0), 0.0)
        } else if team == kicker {
            DVec2::new(s * 250.0, 0.0)
        } else {
            DVec2::new(s * 600.0, 300.0)
        };
        (at, heading)
    }

    /// Everything back in place, ball at the centre, play stopped; `kicker`
    /// kicks off [`PLACEMENT_S`] later.
    pub fn kickoff(&mut self, kicker: TeamColor) {
        for k in 0..self.robots.len() {
            let (at, h) = if self.playing[k] {
                self.kickoff_place(k, kicker)
            } else {
                // Off the pitch, out of everyone's way.
                (
                    DVec2::new(k as f64 * 400.0, self.pitch.spec.width + 1000.0),
                    0.0,
                )
            };
            self.physics.place_robot(self.robots[k].body, at, h);
        }
        self.physics.place_ball(DVec2::ZERO, DVec2::ZERO);
        self.tell(GameState::Stopped, kicker);
        self.pending_kickoff = Some((self.now_ms + (PLACEMENT_S * 1000.0) as u64, kicker));
    }

    /// Tell both teams the state, as `for_team` sees it.
    pub fn tell(&mut self, state: GameState, for_team: TeamColor) {
        let flip = |s: GameState| match s {
            GameState::Kickoff(Team::Us) => GameState::Kickoff(Team::Them),
            GameState::Kickoff(Team::Them) => GameState::Kickoff(Team::Us),
            GameState::Penalty(Team::Us) => GameState::Penalty(Team::Them),
            GameState::Penalty(Team::Them) => GameState::Penalty(Team::Us),
            s => s,
        };
        for t in &mut self.teams {
            let s = if t.color == for_team {
                state
            } else {
                flip(state)
            };
            t.app
                .world_mut()
                .write_message(SetGameState(s, StateSource::Referee));
        }
    }

    /// The true poses, as the camera would see them.
    fn seen(&self) -> Vec<Seen> {
        self.plates
            .iter()
            .zip(&self.robots)
            .zip(self.playing)
            .filter(|(_, playing)| *playing)
            .map(|((&(team, plate), r), _)| {
                let (at, h) = r.pose(&self.physics);
                (team, plate, at, h)
            })
            .collect()
    }

    /// Play one control tick; returns what the referee called.
    pub fn tick(&mut self) -> Vec<Call> {
        let mut calls = Vec::new();
        for _ in 0..self.tick_ms {
            for (r, _) in self.robots.iter_mut().zip(self.playing).filter(|(_, p)| *p) {
                r.tick_ms(&mut self.physics);
            }
            self.now_ms += 1;
            if self.now_ms.is_multiple_of(u64::from(PHYSICS_MS)) {
                let dt = f64::from(PHYSICS_MS) / 1000.0;
                for r in &mut self.robots {
                    r.drive(&mut self.physics, dt);
                }
                self.physics.step();
                self.watch(dt);
                let call = if self.refereed {
                    self.referee.observe(dt, self.physics.ball_at())
                } else {
                    None
                };
                if let Some(call) = call {
                    self.after(call);
                    calls.push(call);
                }
            }
            // The poses are gathered only for a frame (25 a second, not 1000).
            let now = self.now();
            if self.camera.due(now) {
                let seen = self.seen();
                self.camera.capture(now, self.physics.ball_at(), &seen);
            }
        }
        if let Some((due, kicker)) = self.pending_kickoff
            && self.now_ms >= due
        {
            self.pending_kickoff = None;
            self.tell(GameState::Kickoff(Team::Us), kicker);
        }
        let frames = self.camera.deliver(self.now());
        for t in &mut self.teams {
            for d in &frames {
                t.app.world_mut().write_message(d.clone());
            }
            let _team = tracing::info_span!("team", color = ?t.color).entered();
            let started = std::time::Instant::now();
            t.app.update();
            self.stats.control_s[index(t.color)] += started.elapsed().as_secs_f64();
        }
        self.stats.ticks += 1;
        calls
    }

    /// Touches, shots, saves and possession after a physics step.
    fn watch(&mut self, dt: f64) {
        let ball = self.physics.ball_at();
        let vel = self.physics.ball_velocity();
        let reach = self.physics.touch_reach();
        let l = self.pitch.spec.length / 2.0;
        let g = self.pitch.spec.goal_mouth / 2.0;
        for (k, r) in self.robots.iter().enumerate() {
            if r.kicks > self.kicks_seen[k] {
                let team = self.plates[k].0;
                self.stats.kicks[index(team)] += r.kicks - self.kicks_seen[k];
                // A shot is a kick at the other team's goal mouth.
                if heading_into_goal(ball, vel, l, g)
                    .is_some_and(|side| self.referee.defender_of(side) != team)
                {
                    self.stats.shots[index(team)] += 1;
                }
                self.kicks_seen[k] = r.kicks;
                self.last_touch = Some(k);
                self.last_kicked = true;
                self.last_going_in = false;
            } else if self.physics.touches(r.body, reach) {
                // A defender meeting a ball that came at its own goal saves it.
                if let Some((side, false)) = self.threat
                    && self.plates[k].1 == self.defender_plate
                    && self.referee.defender_of(side) == self.plates[k].0
                {
                    self.stats.saves[index(self.plates[k].0)] += 1;
                    self.threat = Some((side, true));
                }
                // Touching the ball just kicked is the same kick going on.
                if self.last_touch != Some(k) {
                    self.last_kicked = false;
                    // The threat is the last step's: the ball as it came.
                    self.last_going_in = self.threat.is_some_and(|(side, _)| {
                        self.referee.defender_of(side) == self.plates[k].0
                    });
                }
                self.last_touch = Some(k);
            }
        }
        self.watch_goalward(Step {
            t: self.now(),
            at: ball,
            vel,
        });
        // A ball moving fast at a goal mouth is a threat until it stops or turns.
        let held = self.physics.robots().iter().any(|r| r.holds);
        let coming = if held {
            None
        } else {
            heading_into_goal(ball, vel, l, g)
        };
        // One threat per approach: it stays saved until the ball stops coming.
        self.threat = match (coming, self.threat) {
            (Some(side), Some((was, saved))) if side == was => Some((side, saved)),
            (Some(side), _) => Some((side, false)),
            (None, _) => None,
        };
        if let Some(k) = self.last_touch {
            self.stats.possession_s[index(self.plates[k].0)] += dt;
        }
    }

    /// Keep each touch of this step that turned the ball at the
    /// toucher's own goal, with what the toucher was doing (touches.rs).
    fn watch_goalward(&mut self, step: Step) {
        let reach = self.physics.touch_reach();
        let (l, left) = (
            self.pitch.spec.length / 2.0,
            self.referee.defender_of(Side::Left),
        );
        let turned = self.touch_watch.watch(
            step,
            self.pitch.spec.goal_mouth / 2.0,
            |k| if self.plates[k].0 == left { -l } else { l },
            // A ball held (and turned with the robot) is not pushed.
            |k| self.physics.pushes(self.robots[k].body, reach),
        );
        for k in turned {
            let (team, _) = self.plates[k];
            let link = self.robots[k].firmware.id();
            if let Some(run) = self.teams.iter_mut().find(|t| t.color == team) {
                let touch = GoalwardTouch::of(step, team, link, &mut run.app);
                self.stats.goalward_touches.push(touch);
            }
        }
    }

    fn after(&mut self, call: Call) {
        match call {
            Call::Goal { scorer, into } => {
                let conceding = self.referee.defender_of(into);
                let source = match self.last_touch {
                    Some(k) if self.plates[k].0 == conceding => GoalSource::OwnGoal,
                    Some(_) if self.last_kicked => GoalSource::Shot,
                    Some(_) => GoalSource::Deflection,
                    None => GoalSource::Untouched,
                };
                let last_touch = self.last_touch.map(|k| self.plates[k]);
                let goal = GoalRecord {
                    t: self.now(),
                    scorer,
                    source,
                    last_touch,
                    going_in: source == GoalSource::OwnGoal && self.last_going_in,
                };
                let by_defender = last_touch.is_some_and(|(_, p)| p == self.defender_plate);
                self.stats.count_goal(goal, conceding, by_defender);
                self.last_touch = None;
                self.threat = None;
                self.kickoff(conceding);
            }
            Call::HalfTime => {
                for t in &mut self.teams {
                    t.app.world_mut().write_message(SwitchSides);
                }
                self.kickoff(TeamColor::Yellow);
            }
            Call::FullTime => self.tell(GameState::Stopped, TeamColor::Blue),
            Call::BallReplaced { to } => {
                self.physics.place_ball(to, DVec2::ZERO);
                self.last_touch = None;
            }
        }
    }

    /// The slot of `team`'s robot with `plate`.
    pub fn slot(&self, team: TeamColor, plate: PlateColor) -> usize {
        self.plates
            .iter()
            .position(|&p| p == (team, plate))
            .unwrap_or(0)
    }

    /// The slot of our defender.
    pub fn our_defender(&self) -> usize {
        self.slot(self.teams[0].color, self.defender_plate)
    }

    /// Only the robot in `slot` plays; the others go off the pitch.
    pub fn playing_only(&mut self, slot: usize) {
        self.playing = [false; 4];
        self.playing[slot] = true;
        for k in 0..self.robots.len() {
            let (at, h) = if k == slot {
                self.kickoff_place(k, self.plates[k].0)
            } else {
                (
                    DVec2::new(k as f64 * 400.0, self.pitch.spec.width + 1000.0),
                    0.0,
                )
            };
            self.physics.place_robot(self.robots[k].body, at, h);
        }
    }

    /// Whether the robot in `slot` holds the ball.
    pub fn holds(&self, slot: usize) -> bool {
        self.physics.robots()[self.robots[slot].body].holds
    }

    /// The pitch.
    pub fn pitch(&self) -> &Pitch {
        &self.pitch
    }

    /// Put the ball somewhere (mm, mm/s) for a drill.
    pub fn place_ball(&mut self, at: DVec2, vel: DVec2) {
        self.physics.place_ball(at, vel);
        self.last_touch = None;
    }

    /// Goals of `team`.
    pub fn goals(&self, team: TeamColor) -> u32 {
        self.referee.score[index(team)]
    }

    /// The game state in our control app.
    pub fn our_state(&self) -> GameState {
        self.teams[0]
            .app
            .world()
            .get_resource::<GameState>()
            .copied()
            .unwrap_or_default()
    }

    /// Whether the match is over.
    pub fn over(&self) -> bool {
        self.referee.over()
    }
}
