//! The planner over several decisions on one scene (a turn, then the move onto the kept catch-point), and `game.ron`'s shot past a robot in the line and its missed grab.

mod common;
mod planner_scenes;

use glam::DVec2;
use planner_scenes::*;
use tractor_crab::plan::decision::Memory;
use tractor_crab::protocol::{Address, Instruction};
use tractor_crab::world::{Controlled, Heading, Pose};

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
