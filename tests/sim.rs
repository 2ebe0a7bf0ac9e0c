//! The simulator: whole matches with the production control loop, the
//! referee, drills and scenarios. Time is simulated: nothing here sleeps.

use std::f64::consts::FRAC_PI_2;
use std::path::Path;
use std::process::Command;

use glam::DVec2;
use tractor_crab::sim::game::{GoalSource, Match, MatchConfig, MatchStats};
use tractor_crab::sim::referee::Call;
use tractor_crab::world::{GameState, Side, Sides, Team, TeamColor};

fn plan(p: &str) -> tractor_crab::plan::Plan {
    tractor_crab::plan::load(Path::new(p)).unwrap().0
}

mod common;

fn config(seed: u64, ours: &str) -> MatchConfig {
    common::sim_config(seed, plan(ours))
}

fn run(m: &mut Match, seconds: f64) -> Vec<Call> {
    let ticks = (seconds * 1000.0 / f64::from(m.tick_ms())).ceil() as u32;
    (0..ticks).flat_map(|_| m.tick()).collect()
}

/// Everything but the wall-clock time spent in the control loops.
fn figures(s: &MatchStats) -> MatchStats {
    MatchStats {
        control_s: [0.0; 2],
        ..s.clone()
    }
}

#[test]
fn the_same_seed_plays_the_same_match() {
    let play = |seed| {
        let mut m = Match::new(config(seed, "plans/game.ron")).unwrap();
        run(&mut m, 40.0);
        (
            figures(&m.stats),
            m.physics.ball_at(),
            m.robots[1].pose(&m.physics),
        )
    };
    let a = play(7);
    assert_eq!(a, play(7));
    assert_ne!(a, play(8), "another seed, another match");
}

#[test]
fn every_kick_counts_and_only_a_kick_at_their_goal_is_a_shot() {
    use tractor_crab::world::PlateColor;
    let mut m = Match::new(config(3, "plans/game.ron")).unwrap();
    run(&mut m, 1.0);
    let before = (m.stats.kicks, m.stats.shots);
    let blue = m.slot(TeamColor::Blue, PlateColor::Pink);
    let yellow = m.slot(TeamColor::Yellow, PlateColor::Pink);
    // The ball as a kick leaves it, then one physics step for it to count.
    let kick = |m: &mut Match, slot: usize, vel: DVec2| {
        m.place_ball(DVec2::new(0.0, 0.0), vel);
        m.robots[slot].kicks += 1;
        m.tick();
    };
    // Blue attacks the right goal in the first half: a shot.
    kick(&mut m, blue, DVec2::new(2500.0, 100.0));
    // Blue across the pitch, and yellow at its own goal: kicks only.
    kick(&mut m, blue, DVec2::new(300.0, 2500.0));
    kick(&mut m, yellow, DVec2::new(2500.0, 0.0));
    let kicks = [
        m.stats.kicks[0] - before.0[0],
        m.stats.kicks[1] - before.0[1],
    ];
    let shots = [
        m.stats.shots[0] - before.1[0],
        m.stats.shots[1] - before.1[1],
    ];
    assert_eq!((kicks, shots), ([2, 1], [1, 0]), "{:?}", m.stats);
}

#[test]
fn an_own_goal_from_a_ball_already_going_in_is_counted_apart() {
    let mut m = Match::new(config(3, "plans/game.ron")).unwrap();
    run(&mut m, 0.1);
    // Blue defends the left goal in the first half. Before the first
    // decision (4 s in), its defender stands side-on in front of it, and a
    // ball at 1.5 m/s on its way in glances off the defender's back and
    // still goes in: blue's touch last, but the ball was going in already.
    let l = m.pitch().spec.length / 2.0;
    let plate = tractor_crab::world::WorldParams::default().defender_plate;
    let defender = m.slot(TeamColor::Blue, plate);
    m.physics
        .place_robot(defender, DVec2::new(-l + 250.0, 298.0), FRAC_PI_2);
    m.place_ball(DVec2::new(-l + 450.0, 150.0), DVec2::new(-1500.0, 0.0));
    let calls = run(&mut m, 0.8);
    assert!(
        calls.contains(&Call::Goal {
            scorer: TeamColor::Yellow,
            into: Side::Left
        }),
        "{calls:?}, the ball at {}",
        m.physics.ball_at()
    );
    assert_eq!(m.stats.own_goals, [1, 0], "{:?}", m.stats);
    assert_eq!(m.stats.own_goals_by_defender, [1, 0]);
    assert_eq!(m.stats.own_goals_going_in, [1, 0]);
    // The goal is kept whole too, for finding it in a recording.
    let [goal] = &m.stats.goal_log[..] else {
        panic!("{:?}", m.stats.goal_log)
    };
    assert_eq!(
        (goal.scorer, goal.source, goal.last_touch, goal.going_in),
        (
            TeamColor::Yellow,
            GoalSource::OwnGoal,
            Some((TeamColor::Blue, plate)),
            true
        )
    );
    assert!(goal.t > 0.1 && goal.t < 0.9, "{}", goal.t);
    // Going in already, it was not turned at our goal by the touch.
    assert_eq!(m.stats.goalward_touches, []);
    // The same ball, the defender out of its way: yellow's goal, and no
    // own goal at all.
    let mut m = Match::new(config(3, "plans/game.ron")).unwrap();
    run(&mut m, 0.1);
    m.physics
        .place_robot(defender, DVec2::new(-l + 400.0, 600.0), FRAC_PI_2);
    m.place_ball(DVec2::new(-l + 600.0, 0.0), DVec2::new(-1500.0, 0.0));
    run(&mut m, 0.5);
    assert_eq!(m.stats.goals, [0, 1]);
    assert_eq!(m.stats.own_goals, [0, 0]);
    assert_eq!(m.stats.own_goals_going_in, [0, 0]);
    let sources: Vec<_> = m
        .stats
        .goal_log
        .iter()
        .map(|g| (g.source, g.last_touch))
        .collect();
    assert_eq!(sources, [(GoalSource::Untouched, None)]);
}

#[test]
fn a_touch_that_turns_the_ball_at_our_goal_is_kept_with_the_robots_action() {
    let mut m = Match::new(config(3, "plans/game.ron")).unwrap();
    // Past the first decisions, so each robot has a goal and an action.
    run(&mut m, 4.5);
    // A ball rolling out of our goal mouth meets our defender standing in
    // its way and bounces back towards our goal.
    let l = m.pitch().spec.length / 2.0;
    let plate = tractor_crab::world::WorldParams::default().defender_plate;
    let defender = m.slot(TeamColor::Blue, plate);
    m.physics
        .place_robot(defender, DVec2::new(-l + 700.0, 0.0), FRAC_PI_2);
    m.place_ball(DVec2::new(-l + 450.0, 0.0), DVec2::new(1500.0, 0.0));
    let calls = run(&mut m, 3.0);
    let ours: Vec<_> = m
        .stats
        .goalward_touches
        .iter()
        .filter(|t| t.team == TeamColor::Blue)
        .collect();
    let [touch] = ours[..] else {
        panic!("{:?}", m.stats.goalward_touches)
    };
    assert_eq!(touch.role, "defender");
    assert!(touch.t > 4.5 && touch.t < 5.0, "{}", touch.t);
    assert!(touch.speed >= 60.0, "{}", touch.speed);
    // The goal and action its last decision chose, from game.ron.
    let vocabulary = tractor_crab::plan::actions::built_in_vocabulary();
    assert!(vocabulary.find(&touch.action).is_some(), "{touch:?}");
    assert!(touch.goal != "-", "{touch:?}");
    // The ball goes in (an own goal), and the touch is marked for it.
    assert!(
        calls.contains(&Call::Goal {
            scorer: TeamColor::Yellow,
            into: Side::Left,
        }),
        "{calls:?}"
    );
    assert_eq!(m.stats.own_goals, [1, 0]);
    assert!(touch.own_goal, "{touch:?}");
}

#[test]
fn a_goal_is_scored_and_the_conceding_team_kicks_off() {
    let mut m = Match::new(config(3, "plans/game.ron")).unwrap();
    run(&mut m, 1.0);
    // A ball rolling into the right goal, which yellow defends: blue scores.
    let l = m.pitch().spec.length / 2.0;
    m.place_ball(DVec2::new(l - 200.0, 0.0), DVec2::new(1500.0, 0.0));
    let calls = run(&mut m, 0.5);
    assert_eq!(
        calls,
        vec![Call::Goal {
            scorer: TeamColor::Blue,
            into: Side::Right
        }]
    );
    assert_eq!(
        (m.goals(TeamColor::Blue), m.goals(TeamColor::Yellow)),
        (1, 0)
    );
    assert_eq!(m.stats.goals, [1, 0]);
    // The ball is back on the spot and play stops; a second later yellow
    // kicks off, and both teams know it.
    assert!(
        m.physics.ball_at().length() < 1.0,
        "{}",
        m.physics.ball_at()
    );
    assert_eq!(m.our_state(), GameState::Stopped);
    run(&mut m, 1.0);
    assert_eq!(m.our_state(), GameState::Kickoff(Team::Them));
    let theirs = *m.teams[1].app.world().resource::<GameState>();
    assert_eq!(theirs, GameState::Kickoff(Team::Us));
    // Yellow's attacker stands at the ball, ours back in our half.
    let (yellow_attacker, _) = m.robots[3].pose(&m.physics);
    let (blue_attacker, _) = m.robots[1].pose(&m.physics);
    assert!(yellow_attacker.x > 0.0 && yellow_attacker.length() < 300.0);
    assert!(blue_attacker.x < -500.0);
}

#[test]
fn half_time_switches_sides_for_both_teams() {
    let mut c = config(4, "plans/game.ron");
    c.sim.half_s = 3.0;
    let mut m = Match::new(c).unwrap();
    let calls = run(&mut m, 3.2);
    assert!(calls.contains(&Call::HalfTime), "{calls:?}");
    assert_eq!(m.referee.left, TeamColor::Yellow);
    let sides = |m: &Match, t: usize| m.teams[t].app.world().resource::<Sides>().our_goal;
    assert_eq!((sides(&m, 0), sides(&m, 1)), (Side::Right, Side::Left));
    // Yellow, which did not kick off the first half, kicks off the second.
    assert_eq!(m.our_state(), GameState::Stopped);
    run(&mut m, 1.0);
    assert_eq!(m.our_state(), GameState::Kickoff(Team::Them));
    let (blue_defender, _) = m.robots[0].pose(&m.physics);
    assert!(
        blue_defender.x > 800.0,
        "our defender went to the right: {blue_defender}"
    );
    let calls = run(&mut m, 2.0);
    assert!(calls.contains(&Call::FullTime), "{calls:?}");
    assert!(m.over());
}

/// Only our defender on the pitch, in normal play, settled on its post.
fn drill(ours: &str, seed: u64) -> Match {
    let mut c = config(seed, ours);
    c.refereed = false;
    let mut m = Match::new(c).unwrap();
    let d = m.our_defender();
    m.playing_only(d);
    m.tell(GameState::Normal, TeamColor::Blue);
    m
}

#[test]
fn the_defender_blocks_a_straight_shot_at_the_goal() {
    let mut m = drill("plans/defend_drill.ron", 5);
    let l = m.pitch().spec.length / 2.0;
    m.place_ball(DVec2::new(600.0, 0.0), DVec2::ZERO);
    run(&mut m, 8.0);
    // From the centre circle straight at the middle of our goal, 1.5 m/s
    // (it still rolls at about 0.7 m/s when it reaches the defender).
    m.place_ball(DVec2::new(600.0, 0.0), DVec2::new(-1500.0, 0.0));
    let mut min_x = f64::MAX;
    for _ in 0..(6 * 30) {
        m.tick();
        min_x = min_x.min(m.physics.ball_at().x);
    }
    assert!(
        min_x > -l,
        "the ball reached {min_x}, the goal line is at {}",
        -l
    );
    assert!(m.stats.saves[0] >= 1, "counted as a save: {:?}", m.stats);
}

#[test]
fn get_ball_grabs_a_static_ball_within_25_s() {
    let mut m = drill("plans/grab_drill.ron", 3);
    m.place_ball(DVec2::new(500.0, 300.0), DVec2::ZERO);
    let d = m.our_defender();
    let mut grabbed = None;
    for _ in 0..(25 * 30) {
        m.tick();
        if m.holds(d) {
            grabbed = Some(m.now());
            break;
        }
    }
    let t = grabbed.expect("the ball was grabbed");
    eprintln!("grabbed after {t:.1} s");
}

#[test]
fn the_idle_rule_keeps_the_defender_off_a_ball_at_our_goal() {
    let mut m = drill("plans/game.ron", 6);
    let l = m.pitch().spec.length / 2.0;
    // The ball sits just in front of our goal, inside the idle distance.
    let ball = DVec2::new(-l + 120.0, 60.0);
    m.place_ball(ball, DVec2::ZERO);
    let mut closest = f64::MAX;
    for _ in 0..(20 * 30) {
        m.tick();
        let (at, _) = m.robots[m.our_defender()].pose(&m.physics);
        closest = closest.min((at - ball).length());
        assert!(m.physics.ball_at().x > -l, "own goal at {:.1} s", m.now());
    }
    assert!(
        (m.physics.ball_at() - ball).length() < 30.0,
        "nobody touched it"
    );
    assert!(closest > 200.0, "the defender kept away: {closest:.0} mm");
}

fn crab(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn crab_sim_flag_plays_a_match_to_the_end() {
    let o = crab(&[
        "--plan",
        "game",
        "--sim",
        "--speed",
        "1000",
        "--minutes",
        "0.3",
        "--seed",
        "2",
    ]);
    assert!(o.status.success(), "{o:?}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("simulated match: ") && out.contains("seed 2"),
        "{out}"
    );
    assert!(
        out.contains("half time") && out.contains("full time"),
        "{out}"
    );
    assert!(
        out.contains("won / drawn / lost") && out.contains("matches                      1"),
        "{out}"
    );
}

#[test]
fn crab_sim_is_the_same_with_one_job_or_two() {
    let dir = std::env::temp_dir().join(format!("crab-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |jobs: &str| {
        let file = dir.join(format!("jobs{jobs}.json"));
        let o = crab(&[
            "sim",
            "--plan",
            "game",
            "--matches",
            "3",
            "--minutes",
            "0.5",
            "--seed",
            "10",
            "--jobs",
            jobs,
            "--json",
            &file.to_string_lossy(),
        ]);
        assert!(o.status.success(), "{o:?}");
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        let table: String = String::from_utf8_lossy(&o.stdout)
            .lines()
            .filter(|l| {
                !l.starts_with("mean decision latency")
                    && !l.contains(" at a time")
                    && !l.starts_with("wrote ")
            })
            .collect::<Vec<_>>()
            .join("\n");
        for m in v.as_array_mut().unwrap() {
            m["stats"]["control_s"] = serde_json::Value::Null;
        }
        (v, table)
    };
    let (one, table_one) = run("1");
    let (two, table_two) = run("2");
    assert_eq!(one.as_array().unwrap().len(), 3);
    assert_eq!(one[2]["seed"], 12);
    assert_eq!(one, two);
    assert_eq!(table_one, table_two);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn crab_sim_drills_report_their_shares() {
    let o = crab(&[
        "sim",
        "--drill",
        "shots",
        "--plan",
        "defend_drill",
        "--shots",
        "4",
        "--seed",
        "3",
    ]);
    assert!(o.status.success(), "{o:?}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("shots drill: ") && out.contains(" of 4 shots blocked"),
        "{out}"
    );
    let o = crab(&[
        "sim",
        "--drill",
        "grab",
        "--plan",
        "grab_drill",
        "--trials",
        "2",
        "--seed",
        "3",
    ]);
    assert!(o.status.success(), "{o:?}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("grab drill: ") && out.contains(" of 2 balls grabbed"),
        "{out}"
    );
}

#[test]
fn bad_simulation_flags_exit_2_with_what_to_do() {
    let o = crab(&["--plan", "game", "--sim", "-1", "/dev/null"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("leave out -1, -2 and --camera"));
    let o = crab(&["--plan", "game", "--sim", "--opponent", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("plan not found"));
    let o = crab(&["--sim"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--plan"));
    let o = crab(&["--plan", "game", "--seed", "3"]);
    assert_eq!(o.status.code(), Some(2), "--seed needs --sim");
    let o = crab(&["sim", "--plan", "game", "--matches", "0"]);
    assert_eq!(o.status.code(), Some(2));
    let dir = std::env::temp_dir().join(format!("crab-simfile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("sim.ron");
    std::fs::write(&bad, "(\n  robot_mas: 1.0,\n)\n").unwrap();
    let o = crab(&[
        "sim",
        "--plan",
        "game",
        "--sim-file",
        &bad.to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("sim.ron:2:") && err.contains("robot_mass"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn in_frames_mode_the_teams_see_through_the_vision_pipeline() {
    use tractor_crab::sim::camera::CameraMode;
    use tractor_crab::world::{Freshness, Robot, Tracking};
    let mut c = config(9, "plans/game.ron");
    c.camera = CameraMode::Frames;
    let mut m = Match::new(c).unwrap();
    run(&mut m, 2.0);
    let expected = (m.now() * 25.0).floor() as u64 + 1;
    assert_eq!(m.camera.frames, expected, "25 frames a second, from 0 s");
    for t in 0..2 {
        let w = m.teams[t].app.world_mut();
        let mut q = w.query::<(&Robot, &Tracking)>();
        let fresh = q
            .iter(w)
            .filter(|(_, k)| k.freshness == Freshness::Fresh)
            .count();
        assert_eq!(fresh, 4, "team {t} sees all four plates");
    }
    // What a team believes matches the truth within a couple of centimetres.
    let truth = m.robots[0].pose(&m.physics).0;
    let w = m.teams[0].app.world_mut();
    let mut q = w.query::<(&Robot, &tractor_crab::world::Pose)>();
    let seen = q
        .iter(w)
        .find(|(r, _)| {
            r.team == TeamColor::Blue && r.plate == tractor_crab::world::PlateColor::Green
        })
        .map(|(_, p)| p.pitch)
        .unwrap();
    assert!((seen - truth).length() < 25.0, "seen {seen}, truth {truth}");
}

#[test]
fn the_teams_clocks_are_the_simulated_clock() {
    let mut m = Match::new(config(1, "plans/game.ron")).unwrap();
    for _ in 0..3 {
        m.tick();
    }
    for t in 0..2 {
        let app_time = m.teams[t]
            .app
            .world()
            .resource::<bevy_time::Time>()
            .elapsed_secs_f64();
        assert!(
            (app_time - m.now()).abs() < 1e-9,
            "team {t}: {app_time} against {}",
            m.now()
        );
    }
}

#[test]
fn a_simulated_match_takes_in_an_edited_plan() {
    // `crab --plan P --sim` watches P (and what it extends), as a real
    // match does; headless matches keep theirs fixed.
    let dir = std::env::temp_dir().join(format!("crab-sim-reload-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.ron");
    std::fs::copy("plans/common.ron", dir.join("common.ron")).unwrap();
    std::fs::copy("plans/seed.ron", &path).unwrap();
    let mut c = config(1, "plans/seed.ron");
    c.ours = plan(path.to_str().unwrap());
    c.ours_path = Some(path.clone());
    let mut m = Match::new(c).unwrap();
    run(&mut m, 1.0);
    let active = |m: &Match| {
        let a = m.teams[0]
            .app
            .world()
            .resource::<tractor_crab::plan::reload::ActivePlan>();
        (a.reloads, a.plan.beliefs.defend_radius)
    };
    assert_eq!(active(&m), (0, 500.0));
    std::thread::sleep(std::time::Duration::from_millis(20));
    let text = std::fs::read_to_string(dir.join("common.ron"))
        .unwrap()
        .replace("\"defend_radius\": Mm(500)", "\"defend_radius\": Mm(650)");
    std::fs::write(dir.join("common.ron"), text).unwrap();
    // The compile runs beside the match; simulated time goes on meanwhile.
    let start = std::time::Instant::now();
    while active(&m).0 == 0 {
        run(&mut m, 0.5);
        assert!(start.elapsed().as_secs() < 20, "no reload came");
    }
    assert_eq!(active(&m), (1, 650.0));
    let _ = std::fs::remove_dir_all(&dir);
}
