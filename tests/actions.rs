//! The planner's stages in a headless app: Assess writes the `Situation`
//! from synthetic detections, each action's system sends its instructions
//! and sets its delay, and an action only a test defines is added with one
//! registration.

mod common;

use std::path::Path;

use glam::DVec2;
use tractor_crab::plan::actions::{Action, AddAction};
use tractor_crab::plan::compile::Args;
use tractor_crab::plan::decision::{DecisionClock, LastDecision, Memory, Order};
use tractor_crab::plan::explain::{decide_now, scene_app};
use tractor_crab::plan::params::Timing;
use tractor_crab::plan::scene::Scene;
use tractor_crab::plan::situation::Situation;
use tractor_crab::plan::spec::GameStateSpec;
use tractor_crab::plan::vocabulary::{ActionDef, ArgDef, Kind};
use tractor_crab::plan::{self, Plan};
use tractor_crab::protocol::{Address, Instruction};
use tractor_crab::world::{
    BallDetection, Detections, Freshness, Pitch, PlateColor, RobotDetection, Side, TeamColor,
    WorldParams,
};

fn game() -> Plan {
    plan::load(Path::new("plans/game.ron")).unwrap().0
}

#[test]
fn assess_writes_each_robots_situation_from_detections() {
    // Yellow defends the right goal: the team frame is the pitch frame
    // turned half a turn.
    let mut app = common::planned_app(game(), None, TeamColor::Yellow, Side::Right);
    app.update();
    let pitch = app.world().resource::<Pitch>().clone();
    let k = (pitch.spec.camera.height - pitch.spec.camera.plate_height) / pitch.spec.camera.height;
    let seen_at = |p: DVec2| pitch.nadir + (p - pitch.nadir) / k;
    for _ in 0..10 {
        let t = app.world().resource::<bevy_time::Time>().elapsed_secs_f64() + 0.04;
        let plate = |team, plate, at: DVec2, heading| RobotDetection {
            team,
            plate,
            px: DVec2::ZERO,
            mm: seen_at(at),
            heading,
        };
        app.world_mut().write_message(Detections {
            captured_at: t,
            // 100 mm in front of our defender, which faces our own goal.
            ball: Some(BallDetection {
                px: DVec2::ZERO,
                mm: DVec2::new(900.0, 0.0),
            }),
            robots: vec![
                plate(
                    TeamColor::Yellow,
                    PlateColor::Green,
                    DVec2::new(1000.0, 0.0),
                    180f64.to_radians(),
                ),
                plate(
                    TeamColor::Yellow,
                    PlateColor::Pink,
                    DVec2::new(-300.0, 400.0),
                    0.0,
                ),
                plate(
                    TeamColor::Blue,
                    PlateColor::Green,
                    DVec2::new(-1000.0, 0.0),
                    0.0,
                ),
            ],
        });
        app.update();
    }
    let s = common::defender::<Situation>(&mut app);
    assert_eq!(s.state, GameStateSpec::Stopped);
    assert_eq!(s.freshness, Freshness::Fresh);
    // Team frame: our goal at -x.
    assert!(
        (s.me.at - DVec2::new(-1000.0, 0.0)).length() < 1.0,
        "{:?}",
        s.me
    );
    assert!(s.me.heading.abs() < 1e-6, "facing their goal in our frame");
    let ball = s.ball.unwrap();
    assert!((ball.at - DVec2::new(-900.0, 0.0)).length() < 1.0);
    assert!(s.ball_in_catch_zone && !s.has_ball && s.grabbers_open);
    assert!(s.nearest_to_ball);
    assert_eq!(s.opponents.len(), 1, "the one opponent seen");
    assert!((s.mate.unwrap().at - DVec2::new(300.0, -400.0)).length() < 1.0);
    // The goals come from their entities, in the team frame.
    assert_eq!(s.our_goal.centre, DVec2::new(-pitch.spec.length / 2.0, 0.0));
    assert_eq!(
        s.their_goal.centre,
        DVec2::new(pitch.spec.length / 2.0, 0.0)
    );
    assert_eq!(s.our_goal.mouth, pitch.spec.goal_mouth);
    // The defending point for a still ball: on the plan's semicircle
    // (`defend_radius`), on the line from our goal to the ball, clamped
    // to 20 degrees.
    let radius = game().params["defend_radius"].1;
    assert!(
        ((s.defend_point - s.our_goal.centre).length() - radius).abs() < 1e-6,
        "{} from our goal, not {radius}",
        (s.defend_point - s.our_goal.centre).length()
    );
}

/// A scene for one defender, the ball and an opponent, blue on the left
/// (the team frame is the pitch frame).
fn scene(me: (f64, f64, f64), ball: (f64, f64, f64, f64), grabbers: &str, state: &str) -> Scene {
    Scene::parse(
        &format!(
            "(state: {state}, our_color: blue, our_goal: left,
              ball: Some((at: ({}, {}), velocity: ({}, {}))),
              robots: [
                (team: blue, plate: green, at: ({}, {}), heading: {}, grabbers: {grabbers}),
                (team: yellow, plate: green, at: (1200, 800), heading: 180),
              ])",
            ball.0, ball.1, ball.2, ball.3, me.0, me.1, me.2
        ),
        "scene",
    )
    .unwrap()
}

fn decide(plan: &Plan, scene: &Scene) -> LastDecision {
    decide_now(&mut scene_app(
        plan,
        scene,
        &Pitch::built_in(0).unwrap(),
        &WorldParams::default(),
    ))
    .into_iter()
    .find(|(a, _)| *a == Address::Defender)
    .unwrap()
    .1
}

/// A plan whose defender always takes `action`.
fn only(action: &str) -> Plan {
    only_with(action, "")
}

/// ... with these params set.
fn only_with(action: &str, params: &str) -> Plan {
    let text = format!(
        r#"(
    extends: "common.ron",
    params: {{ {params} }},
    robots: {{ 1: "defender", 2: "attacker" }},
    roles: {{ "defender": [(when: Always, goal: "Do")], "attacker": [(when: Always, goal: "Do")] }},
    goals: {{ "Do": [(when: Always, action: {action})] }},
)"#
    );
    plan::compile(&text, "plans/only.ron")
        .unwrap_or_else(|e| panic!("{action}: {e}"))
        .0
}

/// What an action is checked with: robot (x, y, heading), ball (x, y, vx,
/// vy), grabbers, what it must send, its delay.
type Row = (
    &'static str,
    (f64, f64, f64),
    (f64, f64, f64, f64),
    &'static str,
    fn(&[Instruction]) -> bool,
    f64,
);

#[test]
fn each_action_system_sends_its_instructions_and_sets_its_delay() {
    use Instruction::*;
    let still = (0.0, 0.0, 0.0, 0.0);
    let here = (-955.0, -600.0, 0.0);
    let rows: [Row; 15] = [
        (
            "GrabBall",
            here,
            still,
            "open",
            |i| i == [GrabberClose],
            1.3,
        ),
        (
            "OpenGrabbers",
            here,
            still,
            "closed",
            |i| i == [GrabberOpen],
            0.5,
        ),
        ("Hold", here, still, "open", |i| i.is_empty(), 1.0),
        ("Brake", here, still, "open", |i| i == [Brake(1000)], 1.0),
        (
            "Brake(brake_time: S(0.25))",
            here,
            still,
            "open",
            |i| i == [Brake(250)],
            1.0,
        ),
        // Defending point (-955, 0): 600 mm to the left of a robot facing +x.
        (
            "GoToDefendPoint",
            here,
            still,
            "open",
            |i| i == [Strait(-600)],
            1.5,
        ),
        // Facing +y, the point straight ahead: a quarter turn to put it aside.
        (
            "RotateToDefendPoint",
            (-955.0, -600.0, 90.0),
            still,
            "open",
            |i| matches!(i, [Spin(_)]),
            1.25,
        ),
        (
            "FaceBall",
            (-955.0, 0.0, 90.0),
            still,
            "open",
            |i| i == [Spin(5400)],
            1.25,
        ),
        // Wiggle: 75 mm to the right of the point first.
        (
            "Wiggle",
            (-955.0, 0.0, 0.0),
            still,
            "open",
            |i| i == [Strait(75)],
            1.0,
        ),
        (
            "Wiggle(wiggle_amplitude: Mm(40))",
            (-955.0, 0.0, 0.0),
            still,
            "open",
            |i| i == [Strait(40)],
            1.0,
        ),
        // A ball rolling at 300 mm/s along y = 300 past a robot facing +y.
        (
            "FollowBall",
            (-1000.0, 0.0, 90.0),
            (-800.0, 300.0, -300.0, 0.0),
            "open",
            |i| matches!(i, [Strait(_)]),
            1.0,
        ),
        // 200 mm off our goal line (-1255), level with the ball at y = 300.
        (
            "FollowBallOnGoalLine",
            (-1255.0, 0.0, 0.0),
            (0.0, 300.0, 0.0, 0.0),
            "open",
            |i| i == [Strait(-300)],
            1.0,
        ),
        // Facing their goal already: no turn, then the kick; 0.25 s + 0.5 s.
        (
            "Shoot",
            (0.0, 0.0, 0.0),
            (80.0, 0.0, 0.0, 0.0),
            "closed",
            |i| i == [Spin(0), Kick(100)],
            0.75,
        ),
        (
            "KickForward(kick_time: S(0.2))",
            (0.0, 0.0, 90.0),
            (0.0, 80.0, 0.0, 0.0),
            "closed",
            |i| i == [Spin(5400), Kick(200)],
            1.75,
        ),
        // No teammate seen: the pass goes towards their goal.
        (
            "PassAction",
            (0.0, 0.0, 0.0),
            (80.0, 0.0, 0.0, 0.0),
            "closed",
            |i| i == [Spin(0), Kick(100)],
            0.75,
        ),
    ];
    for (action, me, ball, grabbers, check, delay) in rows {
        let d = decide(&only(action), &scene(me, ball, grabbers, "Normal"));
        let e = d.explanation.clone().unwrap();
        assert!(check(&d.instructions), "{action}: {:?}", d.instructions);
        assert!(
            (e.delay - delay).abs() < 1e-9,
            "{action}: delay {} not {delay}",
            e.delay
        );
    }
}

/// An action only this test defines: spin on the spot for `turns` turns.
struct Celebrate;

impl Action for Celebrate {
    const DEF: ActionDef = ActionDef {
        name: "Celebrate",
        doc: "Spin on the spot.",
        args: &[ArgDef::new("turns", Kind::Count, "How many whole turns.")],
    };

    fn act(_: &Situation, args: &Args, timing: &Timing, _: &mut Memory) -> Order {
        Order {
            instructions: vec![Instruction::Spin((args[0] * -21600.0) as i16)],
            delay: timing.default_delay * 2.0,
        }
    }
}

#[test]
fn an_action_from_outside_is_one_type_and_one_registration() {
    let text = r#"(
    extends: "common.ron",
    robots: { 1: "defender", 2: "attacker" },
    roles: { "defender": [(when: Always, goal: "Party")], "attacker": [(when: Always, goal: "Party")] },
    goals: { "Party": [(when: Always, action: Celebrate(turns: Count(1)))] },
)"#;
    // The built-in vocabulary does not know it ...
    let err = plan::compile(text, "plans/party.ron")
        .unwrap_err()
        .to_string();
    assert!(err.contains("unknown action `Celebrate`"), "{err}");
    // ... a vocabulary with it compiles the plan, with its argument checked.
    let mut vocabulary = tractor_crab::plan::actions::built_in_vocabulary();
    vocabulary.add(Celebrate::DEF, std::any::TypeId::of::<Celebrate>());
    let err = plan::compile_with(
        &text.replace("Count(1)", "Mm(1)"),
        "plans/party.ron",
        &vocabulary,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("Celebrate argument `turns` takes a number (Count)"),
        "{err}"
    );
    let (p, _) = plan::compile_with(text, "plans/party.ron", &vocabulary).unwrap();
    // The app gets its system with one registration.
    let mut app = scene_app(
        &p,
        &scene((0.0, 0.0, 0.0), (500.0, 0.0, 0.0, 0.0), "open", "Normal"),
        &Pitch::built_in(0).unwrap(),
        &WorldParams::default(),
    );
    app.add_action::<Celebrate>();
    let d = decide_now(&mut app)
        .into_iter()
        .find(|(a, _)| *a == Address::Defender)
        .unwrap()
        .1;
    assert_eq!(d.instructions, vec![Instruction::Spin(-21600)]);
    assert_eq!(d.explanation.unwrap().delay, 2.0);
    let world = app.world_mut();
    assert!(
        world
            .query::<&DecisionClock>()
            .iter(world)
            .all(|c| c.last_at.is_some())
    );
}

#[test]
fn a_turn_that_would_bat_a_loose_ball_towards_our_goal_goes_the_long_way() {
    use Instruction::Spin;
    // Facing +x, the ball 200 mm to the right: FaceBall turns a quarter
    // right, and the open right arm would bat the ball towards -x, our goal.
    let s = scene(
        (-1100.0, 200.0, 0.0),
        (-1100.0, 0.0, 0.0, 0.0),
        "open",
        "Normal",
    );
    let short = decide(&only("FaceBall"), &s);
    assert_eq!(short.instructions, [Spin(5400)], "the 2016 turn");
    let guarded = only_with("FaceBall", r#""turn_sweep": Mm(300)"#);
    let long = decide(&guarded, &s);
    assert_eq!(long.instructions, [Spin(-16200)], "three quarters left");
    // The decision waits for the longer turn: 0.25 s + 0.5 s per 45 degrees.
    let delay = long.explanation.unwrap().delay;
    assert!((delay - (0.25 + 0.5 * 6.0)).abs() < 1e-9, "{delay}");
    // With the ball in their half nothing changes.
    let far = scene(
        (1100.0, 200.0, 0.0),
        (1100.0, 0.0, 0.0, 0.0),
        "open",
        "Normal",
    );
    assert_eq!(decide(&guarded, &far).instructions, [Spin(5400)]);
}

#[test]
fn a_slide_that_would_drive_into_a_wall_stops_short_and_a_long_one_goes_in_parts() {
    use Instruction::Strait;
    // Facing +y (right is +x), a ball rolling nearly along +x: its path
    // crosses the robot's sideways line 11 m away, and FollowBall slides
    // there.
    let s = scene(
        (-1000.0, 0.0, 90.0),
        (-600.0, -100.0, 900.0, 8.0),
        "open",
        "Normal",
    );
    let plain = decide(&only("FollowBall"), &s);
    let [Strait(far)] = plain.instructions[..] else {
        panic!("{:?}", plain.instructions);
    };
    assert!(far > 10_000, "the 2016 slide: {far}");
    // Kept on the pitch: along it, where the goal mouths open, the robot's
    // centre stops on the end line (pitch 0 is 2910 mm long), 2455 mm
    // away, in two parts.
    let kept = only_with(
        "FollowBall",
        r#""wall_clear": Mm(110), "longest_move": Mm(1800)"#,
    );
    let d = decide(&kept, &s);
    assert_eq!(d.instructions, [Strait(1228), Strait(1227)]);
    // Only the wall: one slide of 2455 mm.
    let walls = only_with("FollowBall", r#""wall_clear": Mm(110)"#);
    assert_eq!(decide(&walls, &s).instructions, [Strait(2455)]);
    // Across the pitch the side line is closed: facing +x (right is -y),
    // a ball rolling nearly along -y crosses 9 m off; the robot stops
    // 110 mm inside the side line (pitch 0 is 2130 mm wide), 955 mm away.
    let across = scene(
        (-1000.0, 0.0, 0.0),
        (-600.0, 100.0, -8.0, -900.0),
        "open",
        "Normal",
    );
    let [Strait(far)] = decide(&only("FollowBall"), &across).instructions[..] else {
        panic!("one slide");
    };
    assert!(far > 5_000, "the 2016 slide: {far}");
    assert_eq!(decide(&walls, &across).instructions, [Strait(955)]);
}
