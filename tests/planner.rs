//! The planner on scenes: Figure 3's goal selection and appendix D's action
//! tables, through the planner's own systems (the ECS timing, interrupts and
//! hot reload are in `planner_ecs.rs`).

use std::path::Path;

use glam::DVec2;
use tractor_crab::plan::decision::{LastDecision, Memory};
use tractor_crab::plan::explain::{decide_now, scene_app};
use tractor_crab::plan::scene::{Scene, SceneBall, SceneGrabbers, SceneRobot};
use tractor_crab::plan::situation::{BallFacts, RobotFacts};
use tractor_crab::plan::spec::GameStateSpec;
use tractor_crab::plan::{self, Plan};
use tractor_crab::protocol::{Address, Instruction};
use tractor_crab::world::{
    Controlled, Heading, Pitch, PlateColor, Pose, Side, TeamColor, WorldParams,
};

mod common;

/// The 2016 behaviour these scenes check: `seed.ron`.
fn game() -> Plan {
    plan::load(Path::new("plans/seed.ron")).unwrap().0
}

/// Today's game, for what it does better.
fn play() -> Plan {
    plan::load(Path::new("plans/game.ron")).unwrap().0
}

fn robot(x: f64, y: f64, heading_deg: f64) -> RobotFacts {
    RobotFacts {
        at: DVec2::new(x, y),
        heading: heading_deg.to_radians(),
    }
}

/// Which of our robots a test asks about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Defender,
    Attacker,
}

/// A moment in the team frame (our goal at (-1455, 0)): the robot asked
/// about, its teammate, the opponents and the ball.
#[derive(Debug, Clone)]
struct Facts {
    state: GameStateSpec,
    me: RobotFacts,
    grabbers_open: bool,
    mate: Option<RobotFacts>,
    mate_grabbers_open: bool,
    opponents: Vec<RobotFacts>,
    ball: Option<BallFacts>,
}

fn facts(me: RobotFacts, ball: Option<(f64, f64, f64, f64)>, opponents: Vec<RobotFacts>) -> Facts {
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
fn scene(role: Role, f: &Facts) -> Scene {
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

fn link(role: Role) -> Address {
    match role {
        Role::Defender => Address::Defender,
        Role::Attacker => Address::Attacker,
    }
}

fn app_for(role: Role, f: &Facts) -> bevy_app::App {
    app_with(&game(), role, f)
}

fn app_with(plan: &Plan, role: Role, f: &Facts) -> bevy_app::App {
    scene_app(
        plan,
        &scene(role, f),
        &Pitch::built_in(0).unwrap(),
        &WorldParams::default(),
    )
}

fn decision_of(app: &mut bevy_app::App, role: Role) -> LastDecision {
    decide_now(app)
        .into_iter()
        .find(|(a, _)| *a == link(role))
        .expect("our robot decided")
        .1
}

fn choice(role: Role, f: &Facts) -> (String, Option<String>, Vec<Instruction>) {
    choice_with(&game(), role, f)
}

fn choice_with(plan: &Plan, role: Role, f: &Facts) -> (String, Option<String>, Vec<Instruction>) {
    let d = decision_of(&mut app_with(plan, role, f), role);
    let e = d.explanation.expect("explained");
    (
        e.goal.to_string(),
        e.action.map(String::from),
        d.instructions,
    )
}

fn goal_and_action(role: Role, f: &Facts) -> (String, String) {
    let (g, a, _) = choice(role, f);
    (g, a.unwrap_or_default())
}

/// Our defender holding the ball just in front of it: closed grabbers and
/// the ball in reach is what Assess believes is holding it.
fn holding_ball() -> Facts {
    Facts {
        grabbers_open: false,
        ..facts(
            robot(-1000.0, 0.0, 0.0),
            Some((-920.0, 0.0, 0.0, 0.0)),
            vec![],
        )
    }
}

fn pair(g: &str, a: &str) -> (String, String) {
    (g.to_string(), a.to_string())
}

#[test]
fn figure_3_goal_selection_for_the_defender() {
    // Holding the ball: pass.
    let f = holding_ball();
    assert_eq!(
        goal_and_action(Role::Defender, &f),
        pair("Pass", "PassAction")
    );
    // The ball too close to our goal: idle.
    let f = facts(
        robot(-900.0, 300.0, 0.0),
        Some((-1200.0, 0.0, 0.0, 0.0)),
        vec![],
    );
    assert_eq!(goal_and_action(Role::Defender, &f).0, "Idle");
    // Not coming at our goal and we are nearest: get the ball.
    let f = facts(
        robot(-600.0, 0.0, 90.0),
        Some((0.0, 0.0, 0.0, 0.0)),
        vec![robot(800.0, 0.0, 180.0)],
    );
    assert_eq!(goal_and_action(Role::Defender, &f).0, "GetBall");
    // Coming at our goal: defend, even when we are nearest.
    let f = facts(
        robot(-600.0, 0.0, 90.0),
        Some((0.0, 0.0, -800.0, 0.0)),
        vec![robot(800.0, 0.0, 180.0)],
    );
    assert_eq!(goal_and_action(Role::Defender, &f).0, "Defend");
    // Someone else nearer the ball: defend.
    let f = facts(
        robot(-600.0, 0.0, 90.0),
        Some((0.0, 0.0, 0.0, 0.0)),
        vec![robot(100.0, 0.0, 180.0)],
    );
    assert_eq!(goal_and_action(Role::Defender, &f).0, "Defend");
}

#[test]
fn game_states_come_first() {
    let base = facts(robot(-600.0, 0.0, 0.0), Some((0.0, 0.0, 0.0, 0.0)), vec![]);
    for (state, defender, attacker) in [
        (GameStateSpec::Stopped, "Hold", "Hold"),
        (GameStateSpec::KickoffUs, "Hold", "Kickoff"),
        (GameStateSpec::KickoffThem, "Hold", "Hold"),
        (GameStateSpec::PenaltyUs, "Hold", "PenaltyShoot"),
        (GameStateSpec::PenaltyThem, "PenaltyDefend", "Hold"),
    ] {
        let f = Facts {
            state,
            ..base.clone()
        };
        assert_eq!(goal_and_action(Role::Defender, &f).0, defender, "{state:?}");
        assert_eq!(goal_and_action(Role::Attacker, &f).0, attacker, "{state:?}");
    }
    let (_, action, sent) = choice(
        Role::Defender,
        &Facts {
            state: GameStateSpec::Stopped,
            ..base
        },
    );
    assert_eq!(
        (action.as_deref(), sent),
        (Some("Brake"), vec![Instruction::Brake(1000)])
    );
}

/// Defend scenes: an opponent stands nearer the ball than our defender.
#[test]
fn appendix_d1_defend_rows() {
    // The defending point for a still ball at the centre is (-955, 0).
    let near_ball = |x, y| vec![robot(x, y, 180.0)];
    let rows: Vec<(&str, Facts)> = vec![
        (
            "GrabBall",
            facts(
                robot(-1000.0, 0.0, 0.0),
                Some((-900.0, 0.0, 0.0, 0.0)),
                near_ball(-880.0, 0.0),
            ),
        ),
        (
            "FollowBall",
            facts(
                robot(-1000.0, 0.0, 90.0),
                Some((-800.0, 300.0, 300.0, 0.0)),
                near_ball(-790.0, 300.0),
            ),
        ),
        (
            "GoToDefendPoint",
            facts(
                robot(-955.0, -600.0, 0.0),
                Some((0.0, 0.0, 0.0, 0.0)),
                near_ball(50.0, 0.0),
            ),
        ),
        (
            "RotateToDefendPoint",
            facts(
                robot(-955.0, -600.0, 90.0),
                Some((0.0, 0.0, 0.0, 0.0)),
                near_ball(50.0, 0.0),
            ),
        ),
        (
            "FaceBall",
            facts(
                robot(-955.0, 50.0, 90.0),
                Some((0.0, 0.0, 0.0, 0.0)),
                near_ball(50.0, 0.0),
            ),
        ),
        (
            "Wiggle",
            facts(
                robot(-955.0, 0.0, 0.0),
                Some((0.0, 0.0, 0.0, 0.0)),
                near_ball(50.0, 0.0),
            ),
        ),
        (
            "OpenGrabbers",
            Facts {
                grabbers_open: false,
                ..facts(
                    robot(-955.0, 0.0, 0.0),
                    Some((0.0, 0.0, 0.0, 0.0)),
                    near_ball(50.0, 0.0),
                )
            },
        ),
    ];
    for (action, f) in rows {
        assert_eq!(
            goal_and_action(Role::Defender, &f),
            pair("Defend", action),
            "{action}"
        );
    }
    // What they send.
    let f = facts(
        robot(-955.0, -600.0, 0.0),
        Some((0.0, 0.0, 0.0, 0.0)),
        near_ball(50.0, 0.0),
    );
    assert_eq!(
        choice(Role::Defender, &f).2,
        vec![Instruction::Strait(-600)],
        "600 mm to the left, onto the point"
    );
    let f = facts(
        robot(-1000.0, 0.0, 0.0),
        Some((-900.0, 0.0, 0.0, 0.0)),
        near_ball(-880.0, 0.0),
    );
    assert_eq!(
        choice(Role::Defender, &f).2,
        vec![Instruction::GrabberClose]
    );
}

/// `game.ron`'s defender follows a kicked ball, but not one our attacker
/// holds in their half: following it there, the defender pushed the
/// attacker along and blocked its turns with the ball. In our half it
/// still follows (it stays by a ball the attacker may lose near our
/// goal); the 2016 plan follows either.
#[test]
fn the_defender_does_not_follow_a_ball_its_teammate_carries_in_their_half() {
    // The ball rolling past 360 mm from the defender, in their half.
    let loose = facts(
        robot(300.0, 0.0, 90.0),
        Some((500.0, 300.0, 300.0, 0.0)),
        vec![],
    );
    // Our attacker just behind the ball, facing it: about to catch it, or
    // (grabbers closed) carrying it.
    let catching = Facts {
        mate: Some(robot(500.0, 180.0, 90.0)),
        ..loose.clone()
    };
    let carried = Facts {
        mate_grabbers_open: false,
        ..catching.clone()
    };
    let action = |plan: &Plan, f: &Facts| choice_with(plan, Role::Defender, f).1;
    let follow = Some("FollowBall".to_string());
    assert_eq!(action(&play(), &loose), follow);
    assert_eq!(action(&play(), &catching), follow);
    let (goal, act, _) = choice_with(&play(), Role::Defender, &carried);
    assert_eq!(goal, "Defend");
    assert!(act.is_some() && act != follow, "{act:?}");
    assert_eq!(action(&game(), &carried), follow, "the seed follows it");
    // The same 900 mm further back, in our half (and over 900 mm from our
    // goal, where game.ron's defender would go for the ball itself).
    let back = |f: &Facts| {
        let mut f = f.clone();
        f.me.at.x -= 900.0;
        f.mate.as_mut().expect("mate").at.x -= 900.0;
        f.ball.as_mut().expect("ball").at.x -= 900.0;
        f
    };
    assert_eq!(action(&play(), &back(&carried)), follow, "in our half");
}

#[test]
fn appendix_d2_and_d3_rows() {
    let f = holding_ball();
    let (_, action, sent) = choice(Role::Defender, &f);
    assert_eq!(action.as_deref(), Some("PassAction"));
    assert!(
        matches!(sent[..], [Instruction::Spin(_), Instruction::Kick(100)]),
        "{sent:?}"
    );
    // GetBall: we are nearest, the ball is not coming at our goal.
    let far = vec![robot(1200.0, 0.0, 180.0)];
    let rows: Vec<(&str, Facts)> = vec![
        (
            "GrabBall",
            facts(
                robot(-300.0, 0.0, 0.0),
                Some((-200.0, 0.0, 0.0, 0.0)),
                far.clone(),
            ),
        ),
        (
            "GoToStaticBall",
            facts(
                robot(-600.0, 0.0, 0.0),
                Some((0.0, 0.0, 0.0, 0.0)),
                far.clone(),
            ),
        ),
        (
            "TurnToCatchPoint",
            facts(
                robot(-600.0, 0.0, 90.0),
                Some((0.0, 0.0, 0.0, 0.0)),
                far.clone(),
            ),
        ),
        (
            "OpenGrabbers",
            Facts {
                grabbers_open: false,
                ..facts(robot(-600.0, 0.0, 90.0), Some((0.0, 0.0, 0.0, 0.0)), far)
            },
        ),
    ];
    for (action, f) in rows {
        assert_eq!(
            goal_and_action(Role::Defender, &f),
            pair("GetBall", action),
            "{action}"
        );
    }
}

/// The catch-point our defender's planner keeps.
fn kept_catch_point(app: &mut bevy_app::App) -> DVec2 {
    common::defender::<Memory>(app)
        .catch_point
        .expect("a catch-point kept")
        .0
}

/// Moves our defender (team frame = pitch frame here) in an app.
fn put_defender(app: &mut bevy_app::App, at: DVec2, heading: f64) {
    let world = app.world_mut();
    let mut robots = world.query::<(&Controlled, &mut Pose, &mut Heading)>();
    for (c, mut pose, mut h) in robots.iter_mut(world) {
        if c.link == Address::Defender {
            *pose = Pose {
                pitch: at,
                team: at,
            };
            *h = Heading {
                pitch: heading,
                team: heading,
            };
        }
    }
}

#[test]
fn turning_to_a_catch_point_then_moving_onto_it() {
    let f = facts(
        robot(-600.0, 0.0, 90.0),
        Some((0.0, 0.0, 0.0, 0.0)),
        vec![robot(1200.0, 0.0, 180.0)],
    );
    let mut app = app_for(Role::Defender, &f);
    // Appendix D.3: not facing the ball, so TurnToCatchPoint. Tangent
    // points from (-600, 0) to the 150 mm circle face the ball at +-75.5
    // degrees; from 90 the nearer is +75.5: a 14.5 degree clockwise turn
    // (SPIN is clockwise positive), and only the turn.
    let d = decision_of(&mut app, Role::Defender);
    assert_eq!(
        d.explanation.as_ref().unwrap().action,
        Some("TurnToCatchPoint")
    );
    let [Instruction::Spin(spin)] = d.instructions[..] else {
        panic!("{:?}", d.instructions)
    };
    assert!((spin - 869).abs() <= 2, "{spin}");
    assert_eq!(d.explanation.unwrap().delay, 0.75);
    // Turned: the heading is accepted, so it moves sideways onto the point.
    let point = kept_catch_point(&mut app);
    let face = (DVec2::ZERO - point).to_angle();
    put_defender(&mut app, DVec2::new(-600.0, 0.0), face);
    let d = decision_of(&mut app, Role::Defender);
    let [Instruction::Strait(s)] = d.instructions[..] else {
        panic!("{:?}", d.instructions)
    };
    assert!((s.abs() - 581).abs() <= 2, "{s}");
    // An overshoot: the robot went 120 mm too far. It no longer faces the
    // ball from there, but the kept catch-point's heading is still its
    // own: no turn, and it moves back onto the same point.
    let beyond = point + tractor_crab::plan::geometry::right_of(face) * 120.0;
    put_defender(&mut app, beyond, face);
    let d2 = decision_of(&mut app, Role::Defender);
    assert_eq!(d2.instructions, vec![Instruction::Strait(-120)]);
    // From further away (1000 mm) the same: a turn, then, once the heading
    // is accepted, the sideways move onto the point, sqrt(1000^2 - 150^2)
    // = 989 mm. Turned for its catch-point the robot does not face the ball
    // (it moves across it), so appendix D.3's GoToStaticBall, which needs
    // FacingBall, does not apply here (its unit tests cover it).
    let far = Facts {
        mate: None,
        ..facts(
            robot(-1000.0, 0.0, 90.0),
            Some((0.0, 0.0, 0.0, 0.0)),
            vec![robot(1200.0, 0.0, 180.0)],
        )
    };
    let mut app = app_for(Role::Defender, &far);
    let d = decision_of(&mut app, Role::Defender);
    assert!(
        matches!(d.instructions[..], [Instruction::Spin(_)]),
        "{:?}",
        d.instructions
    );
    let point = kept_catch_point(&mut app);
    put_defender(
        &mut app,
        DVec2::new(-1000.0, 0.0),
        (DVec2::ZERO - point).to_angle(),
    );
    let d3 = decision_of(&mut app, Role::Defender);
    assert_eq!(d3.explanation.unwrap().action, Some("TurnToCatchPoint"));
    let [Instruction::Strait(s)] = d3.instructions[..] else {
        panic!("{:?}", d3.instructions)
    };
    assert!((s.abs() - 989).abs() <= 2, "{s}");
}

#[test]
fn with_a_robot_in_the_shot_line_the_attacker_does_not_shoot_into_it() {
    // Our attacker holds the ball facing their goal; an opponent stands
    // straight ahead of it, a keeper on the line.
    let blocked = Facts {
        grabbers_open: false,
        ..facts(
            robot(600.0, 0.0, 0.0),
            Some((740.0, 0.0, 0.0, 0.0)),
            vec![robot(950.0, 0.0, 180.0), robot(1400.0, 0.0, 180.0)],
        )
    };
    let (goal, action, sent) = choice_with(&play(), Role::Attacker, &blocked);
    assert_eq!(goal, "Attack");
    assert_eq!(action.as_deref(), Some("Reposition"), "{sent:?}");
    assert!(
        !sent.iter().any(|i| matches!(i, Instruction::Kick(_))),
        "{sent:?}"
    );
    // The same with only the keeper, off centre: it shoots, away from it:
    // first a turn (clockwise, down), with no kick in the packet; facing
    // there, the kick alone.
    let open = |heading_deg: f64| Facts {
        grabbers_open: false,
        ..facts(
            robot(600.0, 0.0, heading_deg),
            Some((
                600.0 + 140.0 * heading_deg.to_radians().cos(),
                140.0 * heading_deg.to_radians().sin(),
                0.0,
                0.0,
            )),
            vec![robot(1400.0, 120.0, 180.0)],
        )
    };
    let (_, action, sent) = choice_with(&play(), Role::Attacker, &open(0.0));
    assert_eq!(action.as_deref(), Some("ShootOpen"));
    // (A robot without the extensions: a plain SPIN.)
    let [Instruction::Spin(a) | Instruction::HoldSpin(a)] = sent[..] else {
        panic!("{sent:?}")
    };
    assert!(a > 0, "{sent:?}");
    let (_, action, sent) = choice_with(&play(), Role::Attacker, &open(-f64::from(a) / 60.0));
    assert_eq!(action.as_deref(), Some("ShootOpen"));
    assert!(matches!(sent[..], [Instruction::Kick(_)]), "{sent:?}");
    // The 2016 plan shoots at the centre regardless.
    let (_, action, _) = choice(Role::Attacker, &blocked);
    assert_eq!(action.as_deref(), Some("Shoot"));
}

#[test]
fn a_missed_grab_beside_the_robot_reads_as_a_miss_in_the_game_not_a_held_ball() {
    // Closed grabbers, the ball seen 150 mm to the robot's side: the 2016
    // belief (distance only) holds it; game.ron's has_ball_width does not,
    // and the defender goes for the ball again, opening first.
    let beside = Facts {
        grabbers_open: false,
        ..facts(
            robot(-500.0, 0.0, 0.0),
            Some((-480.0, -150.0, 0.0, 0.0)),
            vec![],
        )
    };
    assert_eq!(goal_and_action(Role::Defender, &beside).0, "Pass");
    let (goal, _, sent) = choice_with(&play(), Role::Defender, &beside);
    assert_ne!(goal, "Clear", "{sent:?}");
    assert_eq!(
        sent.first(),
        Some(&Instruction::GrabberOpen),
        "{goal}: {sent:?}"
    );
}
