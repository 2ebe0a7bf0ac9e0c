//! The planner in a headless match with Time stepped by hand: the timing of
//! decisions, a plan's own interrupts and their rate limit, deciding again
//! off the path, the has-ball belief kept through a moment of the ball seen
//! beside the grabbers, hot reload,
//! `crab explain` as a command, and stale braking.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use bevy_ecs::prelude::*;
use glam::DVec2;
use tractor_crab::comms::SendInstructions;
use tractor_crab::plan::decision::DecisionClock;
use tractor_crab::plan::reload::ActivePlan;
use tractor_crab::plan::{self, Plan};
use tractor_crab::protocol::{Address, Instruction};
use tractor_crab::world::{
    BallDetection, Controlled, Detections, Pitch, PlateColor, RobotDetection, Side, TeamColor,
};

#[derive(Resource, Default)]
struct Sent(Vec<(f64, Vec<Instruction>)>);

fn record(
    time: Res<bevy_time::Time>,
    mut msgs: MessageReader<SendInstructions>,
    mut sent: ResMut<Sent>,
) {
    for m in msgs.read() {
        sent.0
            .push((time.elapsed_secs_f64(), m.instructions.clone()));
    }
}

fn match_app(plan_path: Option<std::path::PathBuf>) -> bevy_app::App {
    let plan = plan::load(plan_path.as_deref().unwrap_or(Path::new("plans/seed.ron")))
        .unwrap()
        .0;
    playing(plan, plan_path)
}

/// Blue on the left playing `plan` in normal play, its sent instructions
/// recorded.
fn playing(plan: Plan, path: Option<std::path::PathBuf>) -> bevy_app::App {
    let mut app = common::planned_app(plan, path, TeamColor::Blue, Side::Left);
    app.init_resource::<Sent>().add_systems(
        bevy_app::PostUpdate,
        record.after(tractor_crab::app::ControlSystems::Transmit),
    );
    app.world_mut()
        .write_message(tractor_crab::world::SetGameState::operator(
            tractor_crab::world::GameState::Normal,
        ));
    app.update();
    app
}

fn see(app: &mut bevy_app::App, ball: DVec2, defender: (DVec2, f64)) {
    see_with_mate(app, ball, defender, None);
}

/// As [`see`], with our attacker seen too when `attacker` is given.
fn see_with_mate(
    app: &mut bevy_app::App,
    ball: DVec2,
    defender: (DVec2, f64),
    attacker: Option<(DVec2, f64)>,
) {
    let t = app.world().resource::<bevy_time::Time>().elapsed_secs_f64() + 0.04;
    // Plates are seen through parallax; give the position they appear at.
    let pitch = app.world().resource::<Pitch>().clone();
    let k = (pitch.spec.camera.height - pitch.spec.camera.plate_height) / pitch.spec.camera.height;
    let seen_at = |p: DVec2| pitch.nadir + (p - pitch.nadir) / k;
    app.world_mut().write_message(Detections {
        captured_at: t,
        ball: Some(BallDetection {
            px: DVec2::ZERO,
            mm: ball,
        }),
        robots: vec![
            RobotDetection {
                team: TeamColor::Blue,
                plate: PlateColor::Green,
                px: DVec2::ZERO,
                mm: seen_at(defender.0),
                heading: defender.1,
            },
            RobotDetection {
                team: TeamColor::Yellow,
                plate: PlateColor::Green,
                px: DVec2::ZERO,
                mm: seen_at(DVec2::new(1000.0, 500.0)),
                heading: 3.0,
            },
        ]
        .into_iter()
        .chain(attacker.map(|(at, heading)| RobotDetection {
            team: TeamColor::Blue,
            plate: PlateColor::Pink,
            px: DVec2::ZERO,
            mm: seen_at(at),
            heading,
        }))
        .collect(),
    });
    app.update();
}

/// `frames` frames of our defender on the defending point, facing a still
/// ball far away (no interrupt): it wiggles.
fn at_the_defending_point(app: &mut bevy_app::App, frames: usize) {
    for _ in 0..frames {
        see(app, DVec2::new(200.0, 0.0), (DVec2::new(-955.0, 0.0), 0.0));
    }
}

#[test]
fn decisions_wait_for_the_first_delay_then_follow_each_actions_delay() {
    let mut app = match_app(None);
    // Far from the ball (no interrupt), at the defending point, facing it: Wiggle, 1 s apart.
    at_the_defending_point(&mut app, 200);
    let sent = &app.world().resource::<Sent>().0;
    assert!(sent.len() >= 3, "{sent:?}");
    assert!(
        (sent[0].0 - 4.04).abs() < 0.05,
        "first decision after 4 s: {}",
        sent[0].0
    );
    for w in sent.windows(2) {
        assert!(
            (w[1].0 - w[0].0 - 1.0).abs() < 0.05,
            "wiggles 1 s apart: {sent:?}"
        );
    }
    assert!(matches!(sent[0].1[..], [Instruction::Strait(_)]));
}

fn last_decision(app: &mut bevy_app::App) -> Option<f64> {
    common::defender::<DecisionClock>(app).last_at
}

/// A plan in which every robot holds still, with `params` and
/// `interrupts` (RON, without their brackets) on top of `common.ron`.
fn waiting_plan(params: &str, interrupts: &str, name: &str) -> Plan {
    let text = format!(
        r#"(
    extends: "common.ron",
    robots: {{ 1: "defender", 2: "attacker" }},
    params: {{ {params} }},
    interrupts: [{interrupts}],
    roles: {{
        "defender": [(when: Always, goal: "Wait")],
        "attacker": [(when: Always, goal: "Wait")],
    }},
    goals: {{ "Wait": [(when: Always, action: Hold)] }},
)"#
    );
    plan::compile(&text, name).unwrap().0
}

/// A plan whose only interrupt is its own: the ball within 400 mm, for
/// the roles given, at most every 2 s; otherwise robots decide every 5 s.
fn interrupt_plan(roles: &str) -> Plan {
    waiting_plan(
        r#""default_delay": S(5.0)"#,
        &format!("(when: BallWithin(Mm(400)), at_most_every: S(2.0), roles: [{roles}])"),
        "plans/interrupt-test.ron",
    )
}

/// The defender's first `n` decisions under `plan`, each frame showing
/// the ball and the defender where `scene` puts them: `scene(false)`
/// until half a second after the first decision, `scene(true)` from then.
fn first_decisions(
    plan: Plan,
    n: usize,
    scene: impl Fn(bool) -> (DVec2, (DVec2, f64)),
) -> Vec<f64> {
    let mut app = playing(plan, None);
    let mut decisions = Vec::new();
    for _ in 0..400 {
        let now = app.world().resource::<bevy_time::Time>().elapsed_secs_f64();
        let later = decisions.first().is_some_and(|&first| now >= first + 0.5);
        let (ball, me) = scene(later);
        see(&mut app, ball, me);
        if let Some(t) = last_decision(&mut app)
            && decisions.last() != Some(&t)
        {
            decisions.push(t);
        }
        if decisions.len() >= n {
            break;
        }
    }
    decisions
}

/// The defender's first three decisions under `plan`, with the ball put
/// next to it (and kept there) half a second after its first decision.
fn decisions_with_the_ball_close(plan: Plan) -> Vec<f64> {
    let me = (DVec2::new(-600.0, -700.0), 90f64.to_radians());
    first_decisions(plan, 3, |later| {
        let ball = if later {
            me.0 + DVec2::new(0.0, 300.0)
        } else {
            DVec2::new(600.0, 600.0)
        };
        (ball, me)
    })
}

#[test]
fn a_plan_declared_interrupt_fires_no_sooner_than_its_rate_limit() {
    let decisions = decisions_with_the_ball_close(interrupt_plan(r#""defender""#));
    assert!((decisions[0] - 4.0).abs() < 0.05, "{decisions:?}");
    // The ball came close 0.5 s after the first decision, but the interrupt
    // waits for its 2 s; then it fires every 2 s while the ball stays,
    // well before the 5 s delay.
    assert_eq!(decisions.len(), 3, "{decisions:?}");
    for w in decisions.windows(2) {
        assert!(
            w[1] - w[0] >= 2.0 - 1e-9 && w[1] - w[0] < 2.1,
            "{decisions:?}"
        );
    }
    // The same interrupt for the attacker only: the defender waits its 5 s.
    let decisions = decisions_with_the_ball_close(interrupt_plan(r#""attacker""#));
    assert_eq!(decisions.len(), 3, "{decisions:?}");
    for w in decisions.windows(2) {
        assert!((w[1] - w[0] - 5.0).abs() < 0.05, "{decisions:?}");
    }
}

/// The defender's first two decisions wiggling under `replan_off_course`
/// `mm`, when half a second after its first decision the camera sees it
/// 150 mm ahead of where it stood: off the sideways path its STRAIT
/// traces, as after a turn stopped short or a push.
fn decisions_pushed_off_the_path(mm: f64) -> Vec<f64> {
    let text = format!(
        r#"(
    extends: "common.ron",
    robots: {{ 1: "defender", 2: "attacker" }},
    params: {{ "replan_off_course": Mm({mm}) }},
    roles: {{
        "defender": [(when: Always, goal: "Wait")],
        "attacker": [(when: Always, goal: "Wait")],
    }},
    goals: {{ "Wait": [(when: Always, action: Wiggle)] }},
)"#
    );
    let plan = plan::compile(&text, "plans/off-course-test.ron").unwrap().0;
    // Facing +x: the wiggle slides along y.
    first_decisions(plan, 2, |later| {
        let x = if later { -450.0 } else { -600.0 };
        (DVec2::new(600.0, 600.0), (DVec2::new(x, -300.0), 0.0))
    })
}

#[test]
fn a_robot_seen_off_the_path_its_instructions_trace_decides_again() {
    let d = decisions_pushed_off_the_path(60.0);
    assert_eq!(d.len(), 2, "{d:?}");
    // Seen off its path 0.5 s after the decision (the camera's frame
    // later): it decides again at once, before the wiggle's delay.
    let gap = d[1] - d[0];
    assert!((0.5..0.65).contains(&gap), "{d:?}");
    // With the trigger off (the 2016 planner) it waits out the delay.
    let d = decisions_pushed_off_the_path(0.0);
    assert_eq!(d.len(), 2, "{d:?}");
    assert!(d[1] - d[0] >= 0.95, "{d:?}");
}

#[test]
fn a_changed_plan_is_swapped_in_and_a_broken_one_keeps_the_old() {
    let dir = std::env::temp_dir().join(format!("crab-reload-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.ron");
    let original = std::fs::read_to_string("plans/seed.ron").unwrap();
    std::fs::write(&path, &original).unwrap();
    let common = std::fs::read_to_string("plans/common.ron").unwrap();
    std::fs::write(dir.join("common.ron"), &common).unwrap();
    let mut app = match_app(Some(path.clone()));
    let radius = |app: &bevy_app::App| {
        app.world()
            .resource::<ActivePlan>()
            .plan
            .beliefs
            .defend_radius
    };
    // The compile runs on its own thread; tick until it has been taken in
    // (bounded: a reload that never comes fails the test).
    let settle = |app: &mut bevy_app::App, reloads: u64, errors: bool| {
        let start = std::time::Instant::now();
        let mut seen_compiling = false;
        loop {
            app.update();
            let active = app.world().resource::<ActivePlan>();
            // The tick that starts the compile returns before it is done:
            // the old plan is still in use while the compile runs.
            if active.compiling() {
                assert_eq!(active.reloads, reloads, "swapped in only by a later tick");
                seen_compiling = true;
            }
            let done = active.reloads > reloads || (errors && active.last_error.is_some());
            if done && !active.compiling() {
                assert!(seen_compiling, "the compile ran off the tick");
                break;
            }
            assert!(start.elapsed() < Duration::from_secs(20), "no reload came");
            std::thread::yield_now();
        }
    };
    assert_eq!(radius(&app), 500.0);
    // Make sure the modification time moves on.
    std::thread::sleep(Duration::from_millis(20));
    // A change in the extended file counts: it is watched too.
    std::fs::write(
        dir.join("common.ron"),
        common.replace("\"defend_radius\": Mm(500)", "\"defend_radius\": Mm(600)"),
    )
    .unwrap();
    settle(&mut app, 0, false);
    assert_eq!(radius(&app), 600.0, "reloaded");
    std::thread::sleep(Duration::from_millis(20));
    std::fs::write(&path, original.replace("action: Wiggle", "action: Wigle")).unwrap();
    settle(&mut app, 1, true);
    let active = app.world().resource::<ActivePlan>();
    assert_eq!(
        active.plan.beliefs.defend_radius, 600.0,
        "the old plan stays"
    );
    let err = active.last_error.clone().unwrap();
    assert!(
        err.contains("plan.ron:") && err.contains("did you mean `Wiggle`"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
    // Planners were attached to our two robots.
    let world = app.world_mut();
    assert_eq!(world.query::<&DecisionClock>().iter(world).count(), 2);
}

#[test]
fn crab_explain_prints_each_robots_decision() {
    let crab = env!("CARGO_BIN_EXE_crab");
    let o = Command::new(crab)
        .args([
            "explain",
            "--plan",
            "seed",
            "--scene",
            "tests/scenes/defend_shot.ron",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.starts_with("defender: goal Defend (rule 9, plans/seed.ron line 21)"),
        "{out}"
    );
    assert!(
        out.contains("GrabBall             skipped: CanCatchBall"),
        "{out}"
    );
    assert!(out.contains("RotateToDefendPoint  taken"), "{out}");
    assert!(out.contains("attacker: goal Support"), "{out}");
    let o = Command::new(crab)
        .args([
            "explain",
            "--plan",
            "seed",
            "--scene",
            "tests/scenes/pass.ron",
            "--json",
        ])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v[0]["goal"], "Pass");
    assert_eq!(v[0]["action"], "PassAction");
    assert!(v[0]["instructions"].as_str().unwrap().ends_with("KICK 100"));
    let o = Command::new(crab)
        .args(["explain", "--plan", "game", "--scene", "Cargo.toml"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("Cargo.toml:1:"));
}

#[test]
fn our_robot_brakes_when_the_world_goes_stale() {
    let mut app = match_app(None);
    at_the_defending_point(&mut app, 125);
    let last_seen = app.world().resource::<bevy_time::Time>().elapsed_secs_f64();
    let before = app.world().resource::<Sent>().0.len();
    // The camera stops: nothing more comes in.
    for _ in 0..60 {
        app.update();
    }
    let sent = &app.world().resource::<Sent>().0[before..];
    let brakes: Vec<f64> = sent
        .iter()
        .filter(|(_, i)| i == &vec![Instruction::Brake(1000)])
        .map(|(t, _)| *t)
        .collect();
    assert!(!brakes.is_empty(), "{sent:?}");
    // The first brake comes once the robot is stale (0.3 s), and nothing
    // but brakes is sent while it is not seen.
    assert!(
        brakes[0] - last_seen >= 0.3 - 1e-9 && brakes[0] - last_seen < 0.4,
        "{brakes:?} after {last_seen}"
    );
    assert!(
        sent.iter()
            .all(|(t, i)| *t < last_seen + 0.3 || i == &vec![Instruction::Brake(1000)]),
        "{sent:?}"
    );
    assert!(brakes.len() >= 2, "again every second: {brakes:?}");
}

/// A plan that only holds still, its has-ball belief as `game.ron`'s but
/// for `has_ball_lost`.
fn holding_plan(lost: f64) -> Plan {
    waiting_plan(
        &format!(r#""has_ball_width": Mm(150), "has_ball_lost": S({lost})"#),
        "",
        "plans/holding-test.ron",
    )
}

/// Our defender at (-500, 0) facing +x with closed grabbers, the ball
/// seen at each of `aside` in turn, 140 mm ahead and that far to its
/// side, our attacker seen standing upfield: for each frame, whether the
/// Situation's ball lies outside the held zone, whether the belief holds
/// it, and whether the attacker believes its mate holds it.
fn held_beliefs(lost: f64, aside: &[f64]) -> Vec<(f64, bool, bool, bool)> {
    use tractor_crab::plan::decision::Grabbers;
    use tractor_crab::plan::situation::Situation;
    let mut app = playing(holding_plan(lost), None);
    let me = (DVec2::new(-500.0, 0.0), 0.0);
    let mate = Some((DVec2::new(300.0, -600.0), 2.0));
    see_with_mate(&mut app, DVec2::new(-360.0, 0.0), me, mate);
    let world = app.world_mut();
    for (c, mut g) in world
        .query::<(&Controlled, &mut Grabbers)>()
        .iter_mut(world)
    {
        if c.link == Address::Defender {
            g.open = false;
        }
    }
    let mut out = Vec::new();
    for &y in aside {
        see_with_mate(&mut app, DVec2::new(-360.0, y), me, mate);
        let t = app.world().resource::<bevy_time::Time>().elapsed_secs_f64();
        let s = common::defender::<Situation>(&mut app);
        let ball = s.ball.expect("the ball is seen").at - s.me.at;
        let outside = ball.y.abs() > 75.0 || ball.x < 0.0;
        let attacker = common::ours::<Situation>(&mut app, Address::Attacker);
        assert!(attacker.mate.is_some(), "the attacker sees its mate");
        out.push((t, outside, s.has_ball, attacker.mate_has_ball));
    }
    out
}

#[test]
fn a_held_ball_seen_beside_the_grabbers_for_a_moment_stays_held() {
    // Held for a second, then a blip: out to 120 mm beside and back, at
    // speeds the world model believes at once.
    let mut blip: Vec<f64> = vec![0.0; 25];
    blip.extend([40.0, 80.0, 120.0, 120.0, 80.0, 40.0]);
    blip.extend([0.0; 10]);
    let game = held_beliefs(0.2, &blip);
    assert!(
        game.iter().any(|f| f.1),
        "the blip is seen outside: {game:?}"
    );
    assert!(
        game.iter().all(|f| f.2),
        "game.ron's belief lost it: {game:?}"
    );
    // The attacker believes what its mate believes, blip and all.
    assert!(
        game.iter().all(|f| f.3),
        "the mate's ball read as loose: {game:?}"
    );
    // The 2016 belief (lost at once) reads the same blip as a miss.
    let seed = held_beliefs(0.0, &blip);
    assert!(seed.iter().any(|f| f.1 && !f.2), "{seed:?}");
    assert!(seed.iter().all(|f| f.3 == f.2), "{seed:?}");

    // The ball gone for good: lost 0.2 s after it is first seen outside.
    let mut gone: Vec<f64> = vec![0.0; 25];
    gone.extend((1..=10).map(|k| f64::from(k) * 20.0));
    gone.extend([200.0; 15]);
    for (lost, frames) in [
        (0.2, held_beliefs(0.2, &gone)),
        (0.0, held_beliefs(0.0, &gone)),
    ] {
        let out = frames.iter().find(|f| f.1).expect("seen outside").0;
        let lost_at = frames.iter().find(|f| !f.2).expect("lost").0;
        assert!(
            lost_at - out >= lost - 1e-9 && lost_at - out <= lost + 0.04 + 1e-9,
            "has_ball_lost {lost}: outside at {out}, lost at {lost_at}: {frames:?}"
        );
        assert!(
            frames.iter().skip_while(|f| f.2).all(|f| !f.2),
            "{frames:?}"
        );
    }
}
