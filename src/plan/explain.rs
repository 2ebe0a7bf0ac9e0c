//! One decision for each of our robots in a scene, made by the planner's own systems in a headless app.
//!
//! `crab explain` and the planner tests use [`explain_scene`]: the scene's
//! ball, robots and goals are spawned as the world model would have them,
//! the planner's systems run (Assess, Decide, Act), and each robot's
//! [`LastDecision`] is read back. There is no second decision path.

use std::time::Duration;

use bevy_app::App;
use glam::DVec2;

use super::compile::Plan;
use super::decision::{DecisionClock, Grabbers, LastDecision};
use super::plugin::PlanPlugin;
use super::reload::ActivePlan;
use super::scene::{Scene, SceneGrabbers};
use super::spec::GameStateSpec;
use crate::protocol::Address;
use crate::world::{
    Ball, Controlled, Freshness, GameState, Goal, Heading, OurColor, Pitch, Pose, Robot, Side,
    Sides, Team, Tracking, Velocity, WorldParams,
};

/// The world state of a game-state name.
pub fn game_state(spec: GameStateSpec) -> GameState {
    match spec {
        GameStateSpec::Stopped => GameState::Stopped,
        GameStateSpec::Normal => GameState::Normal,
        GameStateSpec::KickoffUs => GameState::Kickoff(Team::Us),
        GameStateSpec::KickoffThem => GameState::Kickoff(Team::Them),
        GameStateSpec::PenaltyUs => GameState::Penalty(Team::Us),
        GameStateSpec::PenaltyThem => GameState::Penalty(Team::Them),
    }
}

fn fresh() -> Tracking {
    Tracking {
        freshness: Freshness::Fresh,
        ..Default::default()
    }
}

/// A headless app holding the scene as the world model would, with the
/// planner of `plan`; a caller may add actions of its own (`AddAction`)
/// before deciding. Nothing has been decided yet.
pub fn scene_app(plan: &Plan, scene: &Scene, pitch: &Pitch, params: &WorldParams) -> App {
    let mut app = crate::schedule::headless_app(Duration::from_millis(10));
    let sides = Sides {
        our_goal: scene.our_goal,
    };
    app.insert_resource(ActivePlan::new(plan.clone(), None))
        .insert_resource(game_state(scene.state))
        .insert_resource(sides)
        .insert_resource(OurColor(scene.our_color))
        .insert_resource(params.clone())
        .insert_resource(pitch.clone())
        .add_plugins(PlanPlugin);
    let world = app.world_mut();
    let (ball_at, ball_v) = scene.ball.map_or((DVec2::ZERO, DVec2::ZERO), |b| {
        (
            DVec2::new(b.at.0, b.at.1),
            DVec2::new(b.velocity.0, b.velocity.1),
        )
    });
    world.spawn((
        Ball,
        Pose {
            pitch: ball_at,
            team: sides.to_team(ball_at),
        },
        Velocity {
            pitch: ball_v,
            team: sides.to_team(ball_v),
        },
        if scene.ball.is_some() {
            fresh()
        } else {
            Tracking::default()
        },
    ));
    for r in &scene.robots {
        let at = DVec2::new(r.at.0, r.at.1);
        let h = r.heading.to_radians();
        let mut robot = world.spawn((
            Robot {
                team: r.team,
                plate: r.plate,
            },
            Pose {
                pitch: at,
                team: sides.to_team(at),
            },
            Velocity::default(),
            Heading {
                pitch: crate::world::geometry::wrap_angle(h),
                team: sides.heading_to_team(h),
            },
            fresh(),
        ));
        if r.team == scene.our_color {
            let link = if r.plate == params.defender_plate {
                Address::Defender
            } else {
                Address::Attacker
            };
            robot.insert((
                Controlled { link },
                Grabbers {
                    open: r.grabbers == SceneGrabbers::Open,
                },
            ));
        }
    }
    for side in [Side::Left, Side::Right] {
        world.spawn(Goal::of(side, side == scene.our_goal, &pitch.spec));
    }
    app
}

/// Run one decision for every robot of ours in an app from [`scene_app`]:
/// the planners are attached, made due, and the stages run once.
pub fn decide_now(app: &mut App) -> Vec<(Address, LastDecision)> {
    app.update();
    let world = app.world_mut();
    let mut clocks = world.query::<&mut DecisionClock>();
    for mut clock in clocks.iter_mut(world) {
        // Due now, and not held back by `replan_limit` since the last one.
        clock.next_at = f64::NEG_INFINITY;
        clock.last_at = None;
    }
    app.update();
    let world = app.world_mut();
    let mut decisions: Vec<(Address, LastDecision)> = world
        .query::<(&Controlled, &LastDecision)>()
        .iter(world)
        .map(|(c, d)| (c.link, d.clone()))
        .collect();
    decisions.sort_by_key(|(a, _)| a.as_byte());
    decisions
}

/// One decision for each of our robots in the scene.
pub fn explain_scene(
    plan: &Plan,
    scene: &Scene,
    pitch: &Pitch,
    params: &WorldParams,
) -> Vec<(Address, LastDecision)> {
    decide_now(&mut scene_app(plan, scene, pitch, params))
}
