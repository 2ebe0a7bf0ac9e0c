//! The planner on scenes: Figure 3's goal selection and appendix D's action
//! tables, through the planner's own systems (a catch-point over several
//! decisions and `game.ron`'s shots and missed grabs are in
//! `planner_moves.rs`; the ECS timing, interrupts and hot reload in
//! `planner_ecs.rs`).

mod planner_scenes;

use planner_scenes::*;
use tractor_crab::plan::Plan;
use tractor_crab::plan::spec::GameStateSpec;
use tractor_crab::protocol::Instruction;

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
