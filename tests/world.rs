//! The world model headless: synthetic detections in, smoothed components out,
//! with `Time` stepped by hand.

use std::time::Duration;

use bevy_app::{App, PostUpdate, PreUpdate, Update};
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings};
use bevy_time::Time;
use glam::DVec2;
use tractor_crab::app::headless_app;
use tractor_crab::comms::CommsPlugin;
use tractor_crab::world::{
    Ball, BallDetection, Controlled, Detections, Freshness, GameState, Goal, Heading, Pitch,
    PlateColor, Pose, Robot, RobotDetection, SetGameState, Side, SwitchSides, Team, TeamColor,
    Tracking, Velocity, WorldParams, WorldPlugin,
};

const FRAME: Duration = Duration::from_millis(40); // 25 frames a second

fn app(our_goal: Side) -> App {
    let mut app = headless_app(FRAME);
    // Estimates at the capture time, to compare with the truth.
    app.insert_resource(WorldParams {
        vision_delay: 0.0,
        ..WorldParams::default()
    });
    app.add_plugins(WorldPlugin {
        our_color: TeamColor::Blue,
        our_goal,
    });
    app.update();
    app
}

fn now(app: &App) -> f64 {
    app.world().resource::<Time>().elapsed_secs_f64()
}

/// Advance one frame, with a frame captured at the new time.
fn frame(app: &mut App, ball: Option<DVec2>, robots: Vec<RobotDetection>) {
    let captured_at = now(app) + FRAME.as_secs_f64();
    app.world_mut().write_message(Detections {
        captured_at,
        ball: ball.map(|mm| BallDetection {
            px: DVec2::ZERO,
            mm,
        }),
        robots,
    });
    app.update();
}

fn ball(app: &mut App) -> (Pose, Velocity, Freshness) {
    let mut q = app
        .world_mut()
        .query_filtered::<(&Pose, &Velocity, &Tracking), With<Ball>>();
    let (p, v, t) = q.single(app.world()).unwrap();
    (*p, *v, t.freshness)
}

fn robot(app: &mut App, team: TeamColor, plate: PlateColor) -> (Pose, Heading, Freshness) {
    let mut q = app
        .world_mut()
        .query::<(&Robot, &Pose, &Heading, &Tracking)>();
    q.iter(app.world())
        .find(|(r, ..)| r.team == team && r.plate == plate)
        .map(|(_, p, h, t)| (*p, *h, t.freshness))
        .unwrap()
}

fn plate(team: TeamColor, plate: PlateColor, mm: DVec2, heading: f64) -> RobotDetection {
    RobotDetection {
        team,
        plate,
        px: DVec2::ZERO,
        mm,
        heading,
    }
}

/// Gaussian noise from a seeded generator (Box-Muller).
fn gauss(rng: &mut fastrand::Rng, sigma: f64) -> f64 {
    let (u, v) = (rng.f64().max(1e-12), rng.f64());
    sigma * (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[test]
fn entities_are_spawned_with_our_robots_on_their_links() {
    let mut app = app(Side::Left);
    let world = app.world_mut();
    assert_eq!(world.query::<&Ball>().iter(world).count(), 1);
    assert_eq!(world.query::<&Robot>().iter(world).count(), 4);
    let ours: Vec<_> = world
        .query::<(&Robot, &Controlled)>()
        .iter(world)
        .map(|(r, c)| (r.plate, c.link))
        .collect();
    assert_eq!(ours.len(), 2);
    assert!(ours.contains(&(PlateColor::Green, tractor_crab::protocol::Address::Defender)));
    assert!(ours.contains(&(PlateColor::Pink, tractor_crab::protocol::Address::Attacker)));
    let goals: Vec<_> = world.query::<&Goal>().iter(world).copied().collect();
    let pitch = Pitch::built_in(0).unwrap();
    let half = pitch.spec.length / 2.0;
    // Each goal carries its mouth: centre on its goal line, the pitch's width.
    assert!(goals.contains(&Goal {
        side: Side::Left,
        ours: true,
        centre: DVec2::new(-half, 0.0),
        mouth: pitch.spec.goal_mouth,
    }));
    assert!(goals.contains(&Goal {
        side: Side::Right,
        ours: false,
        centre: DVec2::new(half, 0.0),
        mouth: pitch.spec.goal_mouth,
    }));
}

#[test]
fn a_jump_is_rejected_at_first_and_accepted_once_it_persists() {
    let mut app = app(Side::Left);
    for _ in 0..10 {
        frame(&mut app, Some(DVec2::new(100.0, 100.0)), vec![]);
    }
    let far = DVec2::new(1200.0, -500.0);
    frame(&mut app, Some(far), vec![]);
    assert!(
        (ball(&mut app).0.pitch - DVec2::new(100.0, 100.0)).length() < 5.0,
        "rejected at first"
    );
    frame(&mut app, Some(far), vec![]);
    frame(&mut app, Some(far), vec![]);
    assert!(
        (ball(&mut app).0.pitch - far).length() < 1.0,
        "accepted after 3 frames"
    );
}

#[test]
fn noise_on_a_still_ball_barely_moves_the_estimate() {
    let mut app = app(Side::Left);
    let mut rng = fastrand::Rng::with_seed(7);
    let truth = DVec2::new(-300.0, 250.0);
    let (mut worst, mut squares, mut n): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut raw = 0.0;
    for i in 0..200 {
        // 2 px of noise at 5 mm a pixel, on each axis.
        let seen = truth + DVec2::new(gauss(&mut rng, 10.0), gauss(&mut rng, 10.0));
        frame(&mut app, Some(seen), vec![]);
        if i >= 25 {
            let e = (ball(&mut app).0.pitch - truth).length();
            worst = worst.max(e);
            squares += e * e;
            raw += (seen - truth).length_squared();
            n += 1.0;
        }
    }
    let (rms, raw_rms) = ((squares / n).sqrt(), (raw / n).sqrt());
    eprintln!(
        "still ball, 10 mm noise a axis: estimate rms {rms:.1} mm (detections {raw_rms:.1}), worst {worst:.1} mm"
    );
    // Measured: rms 6.8 mm against 13.5 mm for the raw detections, worst 13.6 mm.
    assert!(rms < 8.0 && rms < raw_rms / 1.8, "{rms}");
    assert!(worst < 20.0, "{worst}");
}

#[test]
fn parallax_moves_a_plate_at_the_image_edge_towards_the_nadir() {
    let mut app = app(Side::Left);
    let pitch = app.world().resource::<Pitch>().clone();
    // A plate at the right edge of the image (x = 640 px) on pitch 0.
    let seen = pitch.to_pitch.apply(DVec2::new(640.0, 242.62));
    assert!((seen.x - 1565.0).abs() < 1e-6);
    frame(
        &mut app,
        None,
        vec![plate(TeamColor::Yellow, PlateColor::Pink, seen, 0.0)],
    );
    let (pose, ..) = robot(&mut app, TeamColor::Yellow, PlateColor::Pink);
    // 40.95 + (1565 - 40.95) * (2550 - 230) / 2550 = 1427.53 mm.
    assert!((pose.pitch.x - 1427.53).abs() < 0.01, "{}", pose.pitch);
    assert!(
        (pose.pitch.y - seen.y).abs() < 0.01,
        "no shift along y at the nadir's height"
    );
}

fn rolling_velocity(noise: f64, frames: u32) -> DVec2 {
    let mut app = app(Side::Left);
    let mut rng = fastrand::Rng::with_seed(3);
    let v = DVec2::new(1000.0, -400.0);
    let start = DVec2::new(-1000.0, 300.0);
    for _ in 0..frames {
        let t = now(&app) + FRAME.as_secs_f64();
        let seen = start + v * t + DVec2::new(gauss(&mut rng, noise), gauss(&mut rng, noise));
        frame(&mut app, Some(seen), vec![]);
    }
    ball(&mut app).1.pitch
}

#[test]
fn velocity_of_a_rolling_ball_is_within_5_percent() {
    let truth = DVec2::new(1000.0, -400.0);
    // Without noise: within 5% after 5 frames (0.2 s).
    let clean = rolling_velocity(0.0, 5);
    assert!((clean - truth).length() < 0.05 * truth.length(), "{clean}");
    // With 2 px (10 mm) of noise: within 5% after 25 frames (1 s).
    let noisy = rolling_velocity(10.0, 25);
    eprintln!(
        "rolling ball: {clean} without noise after 5 frames, {noisy} with 10 mm noise after 25"
    );
    assert!((noisy - truth).length() < 0.05 * truth.length(), "{noisy}");
}

#[test]
fn stale_then_lost_when_detections_stop() {
    let mut app = app(Side::Left);
    frame(&mut app, Some(DVec2::ZERO), vec![]);
    assert_eq!(ball(&mut app).2, Freshness::Fresh);
    let seen = now(&app);
    let mut stale_at = None;
    let mut lost_at = None;
    for _ in 0..60 {
        app.update();
        let f = ball(&mut app).2;
        if f == Freshness::Stale && stale_at.is_none() {
            stale_at = Some(now(&app) - seen);
        }
        if f == Freshness::Lost && lost_at.is_none() {
            lost_at = Some(now(&app) - seen);
        }
    }
    // Stale from 0.3 s, lost from 2 s (40 ms ticks).
    assert!((stale_at.unwrap() - 0.32).abs() < 1e-6, "{stale_at:?}");
    assert!((lost_at.unwrap() - 2.0).abs() < 1e-6, "{lost_at:?}");
}

#[test]
fn headings_wrap_at_plus_minus_180_degrees() {
    let mut app = app(Side::Left);
    let mut a = 170.0f64;
    for _ in 0..20 {
        let h = tractor_crab::world::geometry::wrap_angle(a.to_radians());
        frame(
            &mut app,
            None,
            vec![plate(TeamColor::Blue, PlateColor::Green, DVec2::ZERO, h)],
        );
        a += 1.0;
    }
    let (_, heading, _) = robot(&mut app, TeamColor::Blue, PlateColor::Green);
    // 189 degrees is -171: near it, not near +9 or 0. A turn this slow
    // (30 degrees a second) reads as not turning, and the still heading
    // follows it within its `agree` of 0.1 rad (assets/world.ron).
    let err = tractor_crab::world::geometry::wrap_angle(heading.pitch - 189f64.to_radians());
    assert!(err.abs() < 0.1, "{}", heading.pitch.to_degrees());
    assert!(heading.pitch < 0.0);
}

#[test]
fn a_still_robot_seen_either_side_of_180_degrees_reads_180() {
    let mut app = app(Side::Left);
    for k in 0..20 {
        let a: f64 = if k % 2 == 0 { 178.0 } else { -178.0 };
        frame(
            &mut app,
            None,
            vec![plate(
                TeamColor::Blue,
                PlateColor::Green,
                DVec2::ZERO,
                a.to_radians(),
            )],
        );
    }
    let (_, heading, _) = robot(&mut app, TeamColor::Blue, PlateColor::Green);
    // The mean of 178 and -178 is 180, not 0.
    let err = tractor_crab::world::geometry::wrap_angle(heading.pitch - std::f64::consts::PI);
    assert!(
        err.abs() < 1f64.to_radians(),
        "{}",
        heading.pitch.to_degrees()
    );
}

#[test]
fn team_frame_mirrors_for_each_goal_side_and_after_a_switch() {
    for (side, sign) in [(Side::Left, 1.0), (Side::Right, -1.0)] {
        let mut app = app(side);
        frame(
            &mut app,
            Some(DVec2::new(500.0, 200.0)),
            vec![plate(
                TeamColor::Blue,
                PlateColor::Green,
                DVec2::new(40.95, -28.1),
                0.5,
            )],
        );
        let (pose, ..) = ball(&mut app);
        assert!(
            (pose.team - sign * DVec2::new(500.0, 200.0)).length() < 1e-6,
            "{side:?}"
        );
        let (_, heading, _) = robot(&mut app, TeamColor::Blue, PlateColor::Green);
        let expected = if side == Side::Left {
            0.5
        } else {
            0.5 - std::f64::consts::PI
        };
        assert!(
            (heading.team - expected).abs() < 1e-6,
            "{side:?}: {}",
            heading.team
        );
        // Half time.
        app.world_mut().write_message(SwitchSides);
        frame(&mut app, Some(DVec2::new(500.0, 200.0)), vec![]);
        let (pose, ..) = ball(&mut app);
        assert!(
            (pose.team + sign * DVec2::new(500.0, 200.0)).length() < 1e-6,
            "{side:?} switched"
        );
        let world = app.world_mut();
        let ours: Vec<Side> = world
            .query::<&Goal>()
            .iter(world)
            .filter(|g| g.ours)
            .map(|g| g.side)
            .collect();
        assert_eq!(ours, vec![side.other()]);
    }
}

#[test]
fn kickoff_becomes_normal_once_the_ball_moves() {
    let mut app = app(Side::Left);
    frame(&mut app, Some(DVec2::ZERO), vec![]);
    assert_eq!(*app.world().resource::<GameState>(), GameState::Stopped);
    app.world_mut()
        .write_message(SetGameState::operator(GameState::Kickoff(Team::Us)));
    frame(&mut app, Some(DVec2::ZERO), vec![]);
    assert_eq!(
        *app.world().resource::<GameState>(),
        GameState::Kickoff(Team::Us)
    );
    frame(&mut app, Some(DVec2::new(20.0, 0.0)), vec![]);
    assert_eq!(
        *app.world().resource::<GameState>(),
        GameState::Kickoff(Team::Us),
        "20 mm is not enough"
    );
    for x in [40.0, 60.0, 80.0] {
        frame(&mut app, Some(DVec2::new(x, 0.0)), vec![]);
    }
    assert_eq!(*app.world().resource::<GameState>(), GameState::Normal);
}

#[test]
fn a_ball_on_a_plate_is_a_misdetection() {
    let mut app = app(Side::Left);
    let at = DVec2::new(300.0, 0.0);
    let r = plate(TeamColor::Yellow, PlateColor::Green, at, 0.0);
    let corrected = app.world().resource::<Pitch>().parallax(at);
    frame(&mut app, Some(corrected + DVec2::new(10.0, 0.0)), vec![r]);
    assert_eq!(ball(&mut app).2, Freshness::Unseen);
    frame(&mut app, Some(DVec2::new(-800.0, 0.0)), vec![r]);
    assert_eq!(ball(&mut app).2, Freshness::Fresh);
}

fn strict(app: &mut App) {
    let settings = || ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    };
    app.edit_schedule(PreUpdate, |s| {
        s.set_build_settings(settings());
    });
    app.edit_schedule(Update, |s| {
        s.set_build_settings(settings());
    });
    app.edit_schedule(PostUpdate, |s| {
        s.set_build_settings(settings());
    });
}

#[test]
fn the_schedule_has_no_order_ambiguities() {
    let mut app = headless_app(FRAME);
    app.add_plugins((
        WorldPlugin {
            our_color: TeamColor::Yellow,
            our_goal: Side::Right,
        },
        CommsPlugin,
        tractor_crab::shutdown::ShutdownPlugin::default(),
    ));
    strict(&mut app);
    app.update();
    app.update();
}

#[derive(Resource, Default)]
struct Shared(u32);

#[test]
#[should_panic]
fn the_ambiguity_check_catches_an_ambiguity() {
    let mut app = headless_app(FRAME);
    app.init_resource::<Shared>();
    app.add_systems(
        Update,
        (
            |mut s: ResMut<Shared>| s.0 += 1,
            |mut s: ResMut<Shared>| s.0 *= 2,
        ),
    );
    strict(&mut app);
    app.update();
}

#[test]
fn estimates_are_predicted_past_now_by_the_vision_delay() {
    let mut app = headless_app(FRAME);
    app.add_plugins(WorldPlugin {
        our_color: TeamColor::Blue,
        our_goal: Side::Left,
    });
    app.update();
    let delay = app.world().resource::<WorldParams>().vision_delay;
    assert_eq!(delay, 0.1);
    let v = DVec2::new(800.0, 0.0);
    for _ in 0..10 {
        let t = now(&app) + FRAME.as_secs_f64();
        frame(&mut app, Some(v * t), vec![]);
    }
    let expected = v * (now(&app) + delay);
    let (pose, ..) = ball(&mut app);
    assert!(
        (pose.pitch - expected).length() < 2.0,
        "{} vs {expected}",
        pose.pitch
    );
}
