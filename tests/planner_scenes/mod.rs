//! Scenes for the planner's integration tests: a moment in the team frame as facts, built into a scene app with the project's plugins, and the decision our robot makes in it.

// Each test binary that includes this file uses only some of it.
#![allow(dead_code)]

use std::path::Path;

use glam::DVec2;
use tractor_crab::plan::decision::LastDecision;
use tractor_crab::plan::explain::{decide_now, scene_app};
use tractor_crab::plan::scene::{Scene, SceneBall, SceneGrabbers, SceneRobot};
use tractor_crab::plan::situation::{BallFacts, RobotFacts};
use tractor_crab::plan::spec::GameStateSpec;
use tractor_crab::plan::{self, Plan};
use tractor_crab::protocol::{Address, Instruction};
use tractor_crab::world::{Pitch, PlateColor, Side, TeamColor, WorldParams};

/// The 2016 behaviour these scenes check: `seed.ron`.
pub fn game() -> Plan {
    plan::load(Path::new("plans/seed.ron")).unwrap().0
}

/// Today's game, for what it does better.
pub fn play() -> Plan {
    plan::load(Path::new("plans/game.ron")).unwrap().0
}

pub fn robot(x: f64, y: f64, heading_deg: f64) -> RobotFacts {
    RobotFacts {
        at: DVec2::new(x, y),
        heading: heading_deg.to_radians(),
    }
}

/// Which of our robots a test asks about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Defender,
    Attacker,
}

/// A moment in the team frame (our goal at (-1455, 0)): the robot asked
/// about, its teammate, the opponents and the ball.
#[derive(Debug, Clone)]
pub struct Facts {
    pub state: GameStateSpec,
    pub me: RobotFacts,
    pub grabbers_open: bool,
    pub mate: Option<RobotFacts>,
    pub mate_grabbers_open: bool,
    pub opponents: Vec<RobotFacts>,
    pub ball: Option<BallFacts>,
}

pub fn facts(
    me: RobotFacts,
    ball: Option<(f64, f64, f64, f64)>,
    opponents: Vec<RobotFacts>,
) -> Facts {
    Facts {
        state: GameStateSpec::Normal,
        me,
        grabbers_open: true,
        mate: Some(robot(600.0, 600.0, 180.0)),
        mate_grabbers_open: true,
        opponents,
        ball: ball.map(|(x, y, vx, vy)| BallFacts {
            at: DVec2::new(x, y),
            velocity: DVec2::new(vx, vy),
        }),
    }
}

/// The facts as a scene: blue, our goal on the left (so the pitch frame is
/// the team frame); the robot asked about wears its role's plate.
pub fn scene(role: Role, f: &Facts) -> Scene {
    let params = WorldParams::default();
    let (mine, other) = match role {
        Role::Defender => (params.defender_plate, params.attacker_plate),
        Role::Attacker => (params.attacker_plate, params.defender_plate),
    };
    let at = |r: &RobotFacts| (r.at.x, r.at.y);
    let mut robots = vec![SceneRobot {
        team: TeamColor::Blue,
        plate: mine,
        at: at(&f.me),
        heading: f.me.heading.to_degrees(),
        grabbers: if f.grabbers_open {
            SceneGrabbers::Open
        } else {
            SceneGrabbers::Closed
        },
    }];
    robots.extend(f.mate.iter().map(|m| SceneRobot {
        team: TeamColor::Blue,
        plate: other,
        at: at(m),
        heading: m.heading.to_degrees(),
        grabbers: if f.mate_grabbers_open {
            SceneGrabbers::Open
        } else {
            SceneGrabbers::Closed
        },
    }));
    let plates = [PlateColor::Green, PlateColor::Pink];
    assert!(f.opponents.len() <= 2, "a side has two robots");
    robots.extend(f.opponents.iter().zip(plates).map(|(o, plate)| SceneRobot {
        team: TeamColor::Yellow,
        plate,
        at: at(o),
        heading: o.heading.to_degrees(),
        grabbers: SceneGrabbers::Open,
    }));
    Scene {
        state: f.state,
        our_color: TeamColor::Blue,
        our_goal: Side::Left,
        ball: f.ball.map(|b| SceneBall {
            at: (b.at.x, b.at.y),
            velocity: (b.velocity.x, b.velocity.y),
        }),
        robots,
    }
}

pub fn link(role: Role) -> Address {
    match role {
        Role::Defender => Address::Defender,
        Role::Attacker => Address::Attacker,
    }
}

pub fn app_for(role: Role, f: &Facts) -> bevy_app::App {
    app_with(&game(), role, f)
}

pub fn app_with(plan: &Plan, role: Role, f: &Facts) -> bevy_app::App {
    scene_app(
        plan,
        &scene(role, f),
        &Pitch::built_in(0).unwrap(),
        &WorldParams::default(),
    )
}

pub fn decision_of(app: &mut bevy_app::App, role: Role) -> LastDecision {
    decide_now(app)
        .into_iter()
        .find(|(a, _)| *a == link(role))
        .expect("our robot decided")
        .1
}

pub fn choice(role: Role, f: &Facts) -> (String, Option<String>, Vec<Instruction>) {
    choice_with(&game(), role, f)
}

pub fn choice_with(
    plan: &Plan,
    role: Role,
    f: &Facts,
) -> (String, Option<String>, Vec<Instruction>) {
    let d = decision_of(&mut app_with(plan, role, f), role);
    let e = d.explanation.expect("explained");
    (
        e.goal.to_string(),
        e.action.map(String::from),
        d.instructions,
    )
}

pub fn goal_and_action(role: Role, f: &Facts) -> (String, String) {
    let (g, a, _) = choice(role, f);
    (g, a.unwrap_or_default())
}

/// Our defender holding the ball just in front of it: closed grabbers and
/// the ball in reach is what Assess believes is holding it.
pub fn holding_ball() -> Facts {
    Facts {
        grabbers_open: false,
        ..facts(
            robot(-1000.0, 0.0, 0.0),
            Some((-920.0, 0.0, 0.0, 0.0)),
            vec![],
        )
    }
}

pub fn pair(g: &str, a: &str) -> (String, String) {
    (g.to_string(), a.to_string())
}
