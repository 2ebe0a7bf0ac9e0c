//! The world model's thin systems and the [`WorldPlugin`] that adds them.
//!
//! `Smooth`: switch sides if asked, then feed each frame's detections to
//! the tracks and write every object's estimate (predicted to now plus the
//! vision delay) in both frames. `Assess`: apply game-state requests, then
//! end a kickoff or penalty once the ball has moved.

use bevy_app::{App, Plugin, Startup, Update};
use bevy_ecs::prelude::*;
use bevy_time::Time;
use glam::DVec2;

use super::filter::Freshness;
use super::frames::{Sides, SwitchSides};
use super::game_state::{
    self, GameState, GameStateChanged, RestartSpot, SetGameState, StateSource,
};
use super::{
    Ball, Controlled, Detections, Goal, Heading, Pitch, PlateColor, Pose, Robot, Side, TeamColor,
    Tracking, Velocity, WorldParams,
};
use crate::protocol::Address;
use crate::schedule::ControlSystems;

/// The world model: entities, smoothing, frames and game state.
///
/// Uses the [`Pitch`] and [`WorldParams`] resources if inserted before it,
/// else pitch 0 and the built-in parameters.
#[derive(Debug, Clone, Copy)]
pub struct WorldPlugin {
    /// Our team's colour.
    pub our_color: TeamColor,
    /// The side our goal is on at the start.
    pub our_goal: Side,
}

impl Plugin for WorldPlugin {
    fn build(&self, app: &mut App) {
        if !app.world().contains_resource::<Pitch>() {
            match Pitch::built_in(0) {
                Ok(p) => {
                    app.insert_resource(p);
                }
                Err(e) => panic!("the built-in pitch 0 is broken: {e}"),
            }
        }
        app.init_resource::<WorldParams>()
            .insert_resource(Sides {
                our_goal: self.our_goal,
            })
            .insert_resource(OurColor(self.our_color))
            .init_resource::<GameState>()
            .init_resource::<RestartSpot>()
            .add_message::<Detections>()
            .add_message::<SetGameState>()
            .add_message::<GameStateChanged>()
            .add_message::<SwitchSides>()
            .add_systems(Startup, spawn_world)
            .add_systems(
                Update,
                (switch_sides, smooth_detections)
                    .chain()
                    .in_set(WorldSystems::Smooth)
                    .in_set(ControlSystems::Smooth),
            )
            .add_systems(
                Update,
                (apply_game_state, end_restart_when_ball_moves)
                    .chain()
                    .in_set(WorldSystems::GameState)
                    .in_set(ControlSystems::Assess),
            );
    }
}

/// The world model's systems, for other plugins to order against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, SystemSet)]
pub enum WorldSystems {
    /// Smooth: sides switched, detections into tracks and estimates.
    Smooth,
    /// Assess: game-state requests applied, restarts ended.
    GameState,
}

/// Our team's colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Resource)]
pub struct OurColor(pub TeamColor);

/// Spawn the ball, the four robots and the two goals.
pub fn spawn_world(
    mut commands: Commands,
    pitch: Res<Pitch>,
    ours: Res<OurColor>,
    sides: Res<Sides>,
    params: Res<WorldParams>,
) {
    commands.spawn((
        Ball,
        Pose::default(),
        Velocity::default(),
        Tracking::default(),
    ));
    for team in [TeamColor::Blue, TeamColor::Yellow] {
        for plate in [PlateColor::Green, PlateColor::Pink] {
            let mut robot = commands.spawn((
                Robot { team, plate },
                Pose::default(),
                Velocity::default(),
                Heading::default(),
                Tracking::default(),
            ));
            if team == ours.0 {
                let link = if plate == params.defender_plate {
                    Address::Defender
                } else {
                    Address::Attacker
                };
                robot.insert(Controlled { link });
            }
        }
    }
    for side in [Side::Left, Side::Right] {
        commands.spawn(Goal::of(side, side == sides.our_goal, &pitch.spec));
    }
}

/// Change ends when asked to.
pub fn switch_sides(
    mut requests: MessageReader<SwitchSides>,
    mut sides: ResMut<Sides>,
    mut goals: Query<&mut Goal>,
) {
    for _ in requests.read() {
        *sides = sides.switched();
        tracing::info!(
            "sides switched: our goal is now on the {:?}",
            sides.our_goal
        );
        for mut goal in &mut goals {
            goal.ours = goal.side == sides.our_goal;
        }
    }
}

/// Feed detections to the tracks, then write every estimate.
#[allow(clippy::type_complexity)]
pub fn smooth_detections(
    time: Res<Time>,
    mut frames: MessageReader<Detections>,
    params: Res<WorldParams>,
    pitch: Res<Pitch>,
    sides: Res<Sides>,
    mut balls: Query<(&mut Tracking, &mut Pose, &mut Velocity), (With<Ball>, Without<Robot>)>,
    mut robots: Query<
        (
            &Robot,
            &mut Tracking,
            &mut Pose,
            &mut Velocity,
            &mut Heading,
        ),
        Without<Ball>,
    >,
) {
    for frame in frames.read() {
        let plates: Vec<DVec2> = frame.robots.iter().map(|r| pitch.parallax(r.mm)).collect();
        for (det, at) in frame.robots.iter().zip(&plates) {
            for (robot, mut tracking, ..) in &mut robots {
                if robot.team == det.team && robot.plate == det.plate {
                    tracking.track.observe(
                        frame.captured_at,
                        *at,
                        Some(det.heading),
                        &params.robots,
                    );
                    tracking.raw = Some(*at);
                }
            }
        }
        if let Some(ball) = frame.ball {
            let near = |p: &DVec2| (*p - ball.mm).length() < params.ball_on_plate;
            let estimates: Vec<DVec2> = robots
                .iter()
                .filter(|(_, t, ..)| t.freshness == Freshness::Fresh)
                .map(|(.., pose, _, _)| pose.pitch)
                .collect();
            if plates.iter().any(near) || estimates.iter().any(near) {
                tracing::debug!("ball detection on a plate at {:?} ignored", ball.mm);
            } else {
                for (mut tracking, ..) in &mut balls {
                    tracking
                        .track
                        .observe(frame.captured_at, ball.mm, None, &params.ball);
                    tracking.raw = Some(ball.mm);
                }
            }
        }
    }
    let now = time.elapsed_secs_f64();
    let at = now + params.vision_delay;
    for (mut tracking, mut pose, mut velocity) in &mut balls {
        update(
            &mut tracking,
            &mut pose,
            &mut velocity,
            None,
            now,
            at,
            &params.ball,
            &sides,
        );
    }
    for (_, mut tracking, mut pose, mut velocity, mut heading) in &mut robots {
        update(
            &mut tracking,
            &mut pose,
            &mut velocity,
            Some(&mut heading),
            now,
            at,
            &params.robots,
            &sides,
        );
    }
}

#[allow(clippy::too_many_arguments)]
fn update(
    tracking: &mut Tracking,
    pose: &mut Pose,
    velocity: &mut Velocity,
    heading: Option<&mut Heading>,
    now: f64,
    at: f64,
    params: &super::TrackParams,
    sides: &Sides,
) {
    tracking.freshness = tracking.track.freshness(now, params);
    if let Some((p, v)) = tracking.track.position(at) {
        *pose = Pose {
            pitch: p,
            team: sides.to_team(p),
        };
        *velocity = Velocity {
            pitch: v,
            team: sides.to_team(v),
        };
    }
    if let (Some(h), Some(heading)) = (tracking.track.heading(at), heading) {
        *heading = Heading {
            pitch: h,
            team: sides.heading_to_team(h),
        };
    }
}

/// Apply game-state requests, remembering where the ball was for restarts.
pub fn apply_game_state(
    mut requests: MessageReader<SetGameState>,
    mut changed: MessageWriter<GameStateChanged>,
    mut state: ResMut<GameState>,
    mut spot: ResMut<RestartSpot>,
    balls: Query<(&Pose, &Tracking), With<Ball>>,
) {
    for &SetGameState(next, by) in requests.read() {
        if next != *state {
            tracing::info!("game state: {:?} -> {next:?}", *state);
            changed.write(GameStateChanged {
                from: *state,
                to: next,
                by,
            });
        }
        *state = next;
        spot.0 = balls
            .iter()
            .find(|(_, t)| t.freshness != Freshness::Unseen)
            .map(|(p, _)| p.pitch);
    }
}

/// A kickoff or penalty becomes normal play once the ball has moved.
pub fn end_restart_when_ball_moves(
    mut changed: MessageWriter<GameStateChanged>,
    mut state: ResMut<GameState>,
    mut spot: ResMut<RestartSpot>,
    params: Res<WorldParams>,
    balls: Query<(&Pose, &Tracking), With<Ball>>,
) {
    if !state.is_restart() {
        return;
    }
    let ball = balls
        .iter()
        .find(|(_, t)| matches!(t.freshness, Freshness::Fresh | Freshness::Stale))
        .map(|(p, _)| p.pitch);
    if spot.0.is_none() {
        spot.0 = ball;
    }
    let next = game_state::after_ball_moved(*state, spot.0, ball, params.restart_moved);
    if next != *state {
        tracing::info!("game state: {:?} -> {next:?} (the ball moved)", *state);
        changed.write(GameStateChanged {
            from: *state,
            to: next,
            by: StateSource::BallMoved,
        });
        *state = next;
        spot.0 = None;
    }
}
