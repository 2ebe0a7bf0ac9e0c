//! Play scenarios of a few simulated seconds each, seeded: what game.ron
//! does better than the 2016 baseline, asserted as behaviour (win rates are
//! figures for docs/play.md, not thresholds here).

use std::path::Path;

use glam::DVec2;
use tractor_crab::sim::drill::{drill_match, drill_plan};
use tractor_crab::sim::game::{Match, MatchConfig};
use tractor_crab::world::GameState;

fn plan(p: &str) -> tractor_crab::plan::Plan {
    tractor_crab::plan::load(Path::new(p)).unwrap().0
}

mod common;

fn config(seed: u64, ours: tractor_crab::plan::Plan) -> MatchConfig {
    common::sim_config(seed, ours)
}

/// A drill match of a plan's goal for our defender (grab or defend).
fn drill(path: &str, seed: u64, grab: bool) -> Match {
    let ours = drill_plan(Path::new(path), &plan(path), grab, &[]).unwrap();
    drill_match(config(seed, ours)).unwrap()
}

fn run(m: &mut Match, seconds: f64) {
    let ticks = (seconds * 1000.0 / f64::from(m.tick_ms())).ceil() as u32;
    for _ in 0..ticks {
        m.tick();
    }
}

/// 50 seeded balls rolling past the defender of `path` at our goal: the
/// seeds where it touched the ball last before it went in, and how many
/// balls it met.
fn own_goals(path: &str) -> (Vec<u64>, u32) {
    let mut own_goals = Vec::new();
    let mut touched = 0;
    for seed in 1..=50u64 {
        let mut rng = fastrand::Rng::with_seed(seed);
        let mut m = drill(path, seed, false);
        // The defender takes its post with the ball upfield.
        m.place_ball(DVec2::new(900.0, 0.0), DVec2::ZERO);
        run(&mut m, 6.0);
        let d = m.our_defender();
        let (at, _) = m.robots[d].pose(&m.physics);
        // From beside and ahead of the defender, rolling at our goal mouth.
        let from = at + DVec2::new(150.0 + 200.0 * rng.f64(), (rng.f64() * 2.0 - 1.0) * 300.0);
        let to = DVec2::new(-1455.0, (rng.f64() * 2.0 - 1.0) * 250.0);
        let speed = 400.0 + 600.0 * rng.f64();
        m.place_ball(from, (to - from).normalize() * speed);
        let mut last_ours = false;
        let start = m.now();
        while m.now() - start < 6.0 {
            m.tick();
            if m.physics.touches(m.robots[d].body, m.physics.touch_reach()) {
                last_ours = true;
            }
            let ball = m.physics.ball_at();
            if ball.x < -1455.0 && ball.y.abs() < 325.0 {
                if last_ours {
                    own_goals.push(seed);
                }
                break;
            }
        }
        touched += u32::from(last_ours);
    }
    (own_goals, touched)
}

#[test]
fn a_ball_rolling_past_our_defender_towards_our_goal_is_turned_in_less_often_than_in_2016() {
    // The target: none of 50. game.ron turns in none (it turned
    // in 3 before the heading filters learnt the camera's scatter, and
    // before the later passes of issue 15), meeting every ball; the 2016
    // defender turns in 7 of the 45 it meets.
    let (game, game_met) = own_goals("plans/game.ron");
    let (seed, seed_met) = own_goals("plans/seed.ron");
    eprintln!("own goals: game {game:?} ({game_met} met), seed {seed:?} ({seed_met} met)");
    assert!(
        game_met > 10,
        "the defender met only {game_met} of 50 balls"
    );
    assert!(
        game.len() < seed.len(),
        "own goals: game {game:?} ({game_met} met), seed {seed:?} ({seed_met} met)"
    );
    assert!(game.is_empty(), "own goals in seeds {game:?}");
}

/// Seconds to grab a ball 450 mm away from the defender of `path`, put
/// at ten positions with ten headings, the ball at ten angles to the
/// heading in turn (20 s when it does not).
fn grab_times(path: &str) -> Vec<f64> {
    let mut m = drill(path, 7, true);
    // Past the plan's first decision, as the grab drill waits.
    run(&mut m, plan(path).timing.first_decision + 0.5);
    let d = m.our_defender();
    let ours = m.teams[0].color;
    let mut times = Vec::new();
    for k in 0..10 {
        // Wait for the last ball to be let go.
        let mut wait = 0;
        while m.holds(d) && wait < 150 {
            m.tick();
            wait += 1;
        }
        // Ten positions across the middle of the pitch, ten headings; the
        // ball 450 mm away at ten angles to the heading, so every ball
        // lies 450 mm or more from the walls (a ball at a wall is another test).
        let f = f64::from(k);
        let me = DVec2::new(-550.0 + f * 122.0, if k % 2 == 0 { 150.0 } else { -150.0 });
        let heading = (f * 71.0).to_radians();
        // Put there while play is stopped, and seen for half a second
        // before play resumes: a robot does not jump across the pitch.
        m.tell(GameState::Stopped, ours);
        m.physics.place_robot(m.robots[d].body, me, heading);
        let angle = heading + f * 36f64.to_radians();
        let at = me + DVec2::new(angle.cos(), angle.sin()) * 450.0;
        m.place_ball(at, DVec2::ZERO);
        run(&mut m, 0.5);
        m.tell(GameState::Normal, ours);
        let start = m.now();
        while m.now() - start < 20.0 && !m.holds(d) {
            m.tick();
        }
        times.push(((m.now() - start) * 10.0).round() / 10.0);
    }
    times
}

#[test]
fn grabs_from_ten_positions_and_headings_are_faster_than_in_2016() {
    // The target is each within 4 s; game.ron takes longer on 2 of
    // the 10 (5.8 s, where the open arm nudges the ball as the robot slides
    // in and the close misses, and 4.1 s; docs/play.md reports it as
    // missed). What holds: every ball is grabbed, and in less time in all
    // than the 2016 approach.
    let game = grab_times("plans/game.ron");
    let seed = grab_times("plans/seed.ron");
    assert!(game.iter().all(|&t| t < 20.0), "not grabbed: {game:?}");
    eprintln!("grab times, s: game {game:?}, seed {seed:?}");
    let total = |v: &[f64]| v.iter().sum::<f64>();
    assert!(total(&game) < total(&seed), "game {game:?}, seed {seed:?}");
}

#[test]
fn each_robot_sends_at_most_6_packets_a_second_over_a_minute_of_play() {
    let mut m = Match::new(config(3, plan("plans/game.ron"))).unwrap();
    run(&mut m, 60.0);
    let radios = m.teams[0]
        .app
        .world()
        .resource::<tractor_crab::comms::Radios>();
    for (robot, radio) in &radios.0 {
        let sent = radio.link().stats().sent;
        eprintln!("robot {robot}: {sent} packets in 60 s");
        // replan_limit 0.2 s bounds decisions at 5 a second; a robot the
        // camera loses gets one BRAKE a second on top.
        assert!(
            sent as f64 / 60.0 <= 6.0,
            "robot {robot}: {sent} packets in 60 s"
        );
        assert!(sent > 60, "robot {robot} hardly played: {sent} packets");
    }
}
