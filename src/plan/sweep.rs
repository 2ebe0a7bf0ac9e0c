//! Turning beside the ball: a turn that would swing the robot's arms into a loose ball and bat it towards our goal goes the other way round.
//!
//! Open, the grabber arms stand out sideways from the front corners, so a
//! turning robot sweeps a circle of about 270 mm radius round its centre,
//! and a ball in its way is batted off along the arm's motion, at up to
//! 1.5 m/s in the simulator. Near our goal that is an own goal waiting to
//! happen: of 33 own goals in 100 matches against `basic.ron`, six were a
//! robot turning beside a loose ball in our goal mouth (docs/play-history.md).
//!
//! A turn either way sweeps the same ball, but bats it in opposite
//! directions. So before a decision's instructions are recorded and sent,
//! [`clear_turns`] follows them from the robot's pose, the ball taken where
//! it is now and checked against the robot's outline every 2 degrees of
//! each turn; a turn that would meet the ball and bat it into our goal
//! (along the arm's motion, give or take 15 degrees for a glancing
//! contact, across our goal line between the posts) is sent the long way
//! round instead (an MV with such a turn is taken apart into SPIN, STRAIT,
//! SPIN for it). On our goal line both ways can bat it in; then the robot
//! first steps sideways away from the ball, out of reach of its own turn,
//! and turns there. The long way and the step take longer, so the
//! decision's delay grows to cover them. The check works on instructions,
//! not on actions, so every action, and any added from outside, gets it.
//!
//! Until issue 15's seventh pass the test was "towards our goal's centre"
//! (any push with a part towards it): that sent balls wide of a post the
//! long way for nothing, and let a ball on the goal line, batted along
//! it, count as safe when its slant took it in.
//!
//! Only a ball within `turn_sweep` of the robot and in our half is
//! checked (one batted towards our goal from their half is no danger); a
//! held ball turns with the robot and an unseen one is not known, so both
//! are left alone. `turn_sweep` 0 (`common.ron`, the 2016 planner) turns
//! the short way always.

use bevy_ecs::prelude::*;
use glam::DVec2;

use super::actions::{amend, spin, turn_of};
use super::decision::{Decided, DecisionClock};
use super::geometry::{ray_enters_our_goal, right_of, step_away};
use super::outline::{self, BALL_RADIUS, HALF};
use super::reload::ActivePlan;
use super::situation::{GoalFacts, Situation};
use crate::protocol::Instruction;
use crab_firmware::command::mv_parts;

/// The ball's radius and a margin for the camera's error, mm: how near
/// the outline (`plan::outline`) a ball counts as met.
const BALL_REACH: f64 = BALL_RADIUS + 10.0;

/// Whether a ball centred at `b` (robot frame) touches the outline.
fn touches(b: DVec2, open: bool) -> bool {
    outline::touches(b, open, BALL_REACH)
}

/// Whether turning by `turn` (counter-clockwise radians) from `heading`
/// at `at` swings the outline into the ball, checked every 2 degrees.
pub fn turn_sweeps(at: DVec2, heading: f64, ball: DVec2, turn: f64, open: bool) -> bool {
    let steps = (turn.abs().to_degrees() / 2.0).ceil().max(1.0) as usize;
    (0..=steps).any(|k| {
        let h = heading + turn * k as f64 / steps as f64;
        touches(outline::in_frame(ball, at, h), open)
    })
}

/// How far the radius from the robot's centre reaches when it turns: the
/// farthest point of its outline, and the ball's reach, mm.
fn turn_reach(open: bool) -> f64 {
    let [(_, tip), _] = outline::arms(open);
    tip.length().max(HALF * std::f64::consts::SQRT_2) + BALL_REACH
}

/// How far to either side of the arm's motion a batted ball may go,
/// radians: an arm's corner meets the ball at a slant, not on its tangent.
const PUSH_SPREAD: f64 = 0.26;

/// Whether a ball batted from `ball` along `push` may go into our goal
/// (`goal`): the push, or the push turned by [`PUSH_SPREAD`] either way,
/// crosses our goal line between the posts.
fn into_our_goal(ball: DVec2, push: DVec2, goal: &GoalFacts) -> bool {
    // The ball is in once its centre is within the mouth widened by it.
    let half = goal.mouth / 2.0 + BALL_RADIUS;
    [-PUSH_SPREAD, 0.0, PUSH_SPREAD].into_iter().any(|a| {
        let dir = DVec2::from_angle(a).rotate(push);
        ray_enters_our_goal(ball, dir, goal.centre, half)
    })
}

/// The sideways move, mm to the right, that takes the robot at `at`
/// facing `heading` far enough from the ball that no turn there sweeps it,
/// moving away from the ball; `None` when that move would meet the ball on
/// the way (a ball between the arms) or is longer than the reach itself.
fn step_clear(at: DVec2, heading: f64, ball: DVec2, open: bool) -> Option<f64> {
    // In the robot's frame: x ahead, y to its left.
    let DVec2 { x: ahead, y: left } = outline::in_frame(ball, at, heading);
    let reach = turn_reach(open);
    let step = step_away(ahead, -left, reach + 10.0, 0.0);
    let meets = (0..=20).any(|k| {
        let moved = step * f64::from(k) / 20.0;
        touches(DVec2::new(ahead, left + moved), open)
    });
    (step.abs() > 1.0 && step.abs() <= reach && !meets).then_some(step)
}

/// What to do instead of a turn that would bat the ball into our goal.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fix {
    /// Turn the other way round, by this much (counter-clockwise radians).
    Long(f64),
    /// Both ways would: first step this far to the right (mm) clear of
    /// the ball, then turn.
    StepFirst(f64),
}

/// Appends `turn` from the pose (`at`, `heading`) as `fix` says (the long
/// way round, or after a step clear; as it is with no fix), and moves the
/// pose on.
fn push_turn(
    fix: Option<Fix>,
    turn: f64,
    at: &mut DVec2,
    heading: &mut f64,
    out: &mut Vec<Instruction>,
) {
    let turn = match fix {
        Some(Fix::Long(long)) => long,
        Some(Fix::StepFirst(step)) => {
            *at += right_of(*heading) * step;
            out.push(Instruction::Strait(step.round() as i16));
            turn
        }
        None => turn,
    };
    if turn.abs() > 1e-3 {
        out.push(spin(turn));
    }
    *heading += turn;
}

/// Where a turn first meets the ball: the direction it pushes the ball
/// (the arm's motion at the ball), or `None` when it never meets it.
fn push_of(at: DVec2, heading: f64, ball: DVec2, turn: f64, open: bool) -> Option<DVec2> {
    turn_sweeps(at, heading, ball, turn, open).then(|| {
        let r = ball - at;
        DVec2::new(-r.y, r.x).normalize_or_zero() * turn.signum()
    })
}

/// `instructions` from a robot at `at` facing `heading` with the ball at
/// `ball` (only a ball within `sweep` is checked, against the outline with
/// grabbers `open` or not), with every turn that would bat the ball into
/// `goal` (ours) sent the long way round, or, when that would too, made
/// after a sideways step clear of the ball; `None` when no turn needs it.
pub fn clear_turns(
    at: DVec2,
    heading: f64,
    ball: DVec2,
    sweep: f64,
    goal: &GoalFacts,
    open: bool,
    instructions: &[Instruction],
) -> Option<Vec<Instruction>> {
    use std::f64::consts::TAU;
    // What to do instead, when this turn bats the ball goalwards.
    let instead = |p: DVec2, h: f64, turn: f64| {
        let goalwards = |t: f64| {
            push_of(p, h, ball, t, open).is_some_and(|push| into_our_goal(ball, push, goal))
        };
        if turn == 0.0 || p.distance(ball) >= sweep || !goalwards(turn) {
            return None;
        }
        let long = turn - TAU * turn.signum();
        if !goalwards(long) {
            return Some(Fix::Long(long));
        }
        step_clear(p, h, ball, open).map(Fix::StepFirst)
    };
    let (mut at, mut heading) = (at, heading);
    let mut changed = false;
    let mut out = Vec::with_capacity(instructions.len() + 2);
    for &i in instructions {
        match i {
            Instruction::Spin(a) => match instead(at, heading, turn_of(a)) {
                None => {
                    heading += turn_of(a);
                    out.push(i);
                }
                fix => {
                    changed = true;
                    push_turn(fix, turn_of(a), &mut at, &mut heading, &mut out);
                }
            },
            Instruction::Strait(d) | Instruction::Arc { distance: d, .. } => {
                at += right_of(heading) * f64::from(d);
                out.push(i);
            }
            Instruction::Mv { from, to } => {
                let (first, signed, last) = mv_parts(from, to);
                let new_first = instead(at, heading, first);
                if new_first.is_none() {
                    let end = at + right_of(heading + first) * signed;
                    if instead(end, heading + first, last).is_none() {
                        out.push(i);
                        at = end;
                        heading += first + last;
                        continue;
                    }
                }
                // Taken apart, each turn judged where it is made.
                changed = true;
                push_turn(new_first, first, &mut at, &mut heading, &mut out);
                at += right_of(heading) * signed;
                out.push(Instruction::Strait(signed.round() as i16));
                let new_last = instead(at, heading, last);
                push_turn(new_last, last, &mut at, &mut heading, &mut out);
            }
            _ => out.push(i),
        }
    }
    changed.then_some(out)
}

/// Act, after the actions: each order with a turn that would bat a loose
/// ball in our half towards our goal turns the other way ([`clear_turns`]),
/// its delay grown to cover the longer turn.
pub fn clear_turns_of_orders(
    plan: Res<ActivePlan>,
    mut robots: Query<(&DecisionClock, &Situation, &mut Decided)>,
) {
    let sweep = plan.plan.beliefs.turn_sweep;
    if sweep <= 0.0 {
        return;
    }
    let timing = &plan.plan.timing;
    for (clock, s, mut decided) in &mut robots {
        let (Some(ball), false, true) = (s.ball, s.has_ball, clock.due) else {
            continue;
        };
        if ball.at.distance(s.our_goal.centre) > ball.at.distance(s.their_goal.centre) {
            continue;
        }
        let Some(order) = decided.order.as_mut() else {
            continue;
        };
        let me = s.me;
        let Some(cleared) = clear_turns(
            me.at,
            me.heading,
            ball.at,
            sweep,
            &s.our_goal,
            s.grabbers_open,
            &order.instructions,
        ) else {
            continue;
        };
        amend(order, cleared, timing);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::abi::AbiPose;
    use std::f64::consts::{FRAC_PI_2, PI};

    const SWEEP: f64 = 300.0;
    const HOME: GoalFacts = GoalFacts {
        centre: DVec2::new(-1500.0, 0.0),
        mouth: 650.0,
    };

    fn pose(x: i16, y: i16, deg: f64) -> AbiPose {
        AbiPose {
            x,
            y,
            angle: (-deg * 60.0) as i16,
        }
    }

    fn turn(i: &Instruction) -> f64 {
        match *i {
            Instruction::Spin(a) => turn_of(a),
            ref other => panic!("not a SPIN: {other:?}"),
        }
    }

    #[test]
    fn a_turn_that_would_bat_the_ball_towards_our_goal_goes_the_long_way() {
        // Facing +x, the ball 200 mm to the left: a quarter turn to the
        // left swings the left arm into it and bats it towards -x, our goal.
        let ball = DVec2::new(0.0, 200.0);
        let out = clear_turns(
            DVec2::ZERO,
            0.0,
            ball,
            SWEEP,
            &HOME,
            true,
            &[spin(FRAC_PI_2)],
        )
        .expect("changed");
        assert_eq!(out.len(), 1);
        assert!((turn(&out[0]) + 3.0 * FRAC_PI_2).abs() < 1e-3, "{out:?}");
        // That way round, the right arm bats it towards +x: away.
        assert!(
            push_of(DVec2::ZERO, 0.0, ball, turn(&out[0]), true)
                .unwrap()
                .x
                > 0.9
        );
        // Our goal on the other side: the short way is the one that bats
        // it away, and it is kept.
        let east = GoalFacts {
            centre: DVec2::new(1500.0, 0.0),
            mouth: 650.0,
        };
        assert_eq!(
            clear_turns(
                DVec2::ZERO,
                0.0,
                ball,
                SWEEP,
                &east,
                true,
                &[spin(FRAC_PI_2)]
            ),
            None
        );
    }

    #[test]
    fn a_ball_batted_wide_of_our_posts_is_no_danger() {
        // Facing +x, the ball 200 mm to the left, 800 mm off the centre
        // line: a left turn bats it towards -x, but wide of the post.
        let (at, ball) = (DVec2::new(-1000.0, 600.0), DVec2::new(-1000.0, 800.0));
        assert!(turn_sweeps(at, 0.0, ball, FRAC_PI_2, true));
        assert_eq!(
            clear_turns(at, 0.0, ball, SWEEP, &HOME, true, &[spin(FRAC_PI_2)]),
            None
        );
        // Level with the goal instead, the same turn would bat it in.
        let (at, ball) = (DVec2::new(-1000.0, -200.0), DVec2::ZERO.with_x(-1000.0));
        assert!(clear_turns(at, 0.0, ball, SWEEP, &HOME, true, &[spin(FRAC_PI_2)]).is_some());
    }

    #[test]
    fn a_ball_that_either_turn_would_bat_in_is_stepped_away_from_first() {
        // The ball on our goal line, 150 mm behind the robot's left side
        // (the robot faces up the line): a turn either way swings a corner
        // into it and bats it along the line, into the mouth.
        let (at, heading) = (DVec2::new(-1310.0, 0.0), FRAC_PI_2);
        let ball = DVec2::new(-1460.0, 0.0);
        let order = [spin(FRAC_PI_2)];
        let out = clear_turns(at, heading, ball, SWEEP, &HOME, true, &order).expect("changed");
        // A step to the right (+x, away from the ball and the line), then
        // the same turn, which no longer meets the ball.
        let Instruction::Strait(step) = out[0] else {
            panic!("{out:?}")
        };
        assert!((150..=200).contains(&step), "{step}");
        assert_eq!(out[1..], order);
        let from = at + DVec2::X * f64::from(step);
        assert!(!turn_sweeps(from, heading, ball, FRAC_PI_2, true));
        assert!(!turn_sweeps(from, heading, ball, -FRAC_PI_2, true));
    }

    #[test]
    fn a_turn_that_misses_the_ball_or_a_ball_out_of_reach_is_left_alone() {
        // The ball dead ahead at the catch distance: a 20 degree turn
        // keeps the arms, out at the sides, clear of it.
        let ahead = DVec2::new(200.0, 0.0);
        assert!(!turn_sweeps(DVec2::ZERO, 0.0, ahead, 0.35, true));
        assert_eq!(
            clear_turns(DVec2::ZERO, 0.0, ahead, SWEEP, &HOME, true, &[spin(0.35)]),
            None
        );
        // ... but a half turn swings an arm through it.
        assert!(turn_sweeps(DVec2::ZERO, 0.0, ahead, PI, true));
        // Farther than the sweep: never checked.
        let far = DVec2::new(0.0, 400.0);
        assert_eq!(
            clear_turns(
                DVec2::ZERO,
                0.0,
                far,
                SWEEP,
                &HOME,
                true,
                &[spin(FRAC_PI_2)]
            ),
            None
        );
        // Closed arms reach ahead, not out: a ball 260 mm off at the side
        // is swept open, clear closed.
        let side = DVec2::new(0.0, 260.0);
        assert!(turn_sweeps(DVec2::ZERO, 0.0, side, FRAC_PI_2, true));
        assert!(!turn_sweeps(DVec2::ZERO, 0.0, side, FRAC_PI_2, false));
    }

    #[test]
    fn a_turn_after_a_move_is_judged_where_the_move_ends() {
        // Slide 300 mm right (to y = -300), then turn right: the ball at
        // (0, -500), 200 mm to the right of the end, would be batted
        // towards -x. From the start it is 500 mm away.
        let ball = DVec2::new(0.0, -500.0);
        let order = [Instruction::Strait(300), spin(-FRAC_PI_2)];
        let out = clear_turns(DVec2::ZERO, 0.0, ball, SWEEP, &HOME, true, &order).expect("changed");
        assert_eq!(out[0], Instruction::Strait(300));
        assert!((turn(&out[1]) - 3.0 * FRAC_PI_2).abs() < 1e-3, "{out:?}");
    }

    #[test]
    fn an_mv_whose_last_turn_would_bat_the_ball_in_is_taken_apart() {
        // From the origin facing +x to (0, -300) facing -y: a plain right
        // slide, then a quarter turn right, whose right arm would meet the
        // ball 200 mm behind and to the right and bat it towards -x.
        let order = [Instruction::Mv {
            from: pose(0, 0, 0.0),
            to: pose(0, -300, -90.0),
        }];
        let end = DVec2::new(0.0, -300.0);
        let ball =
            end + DVec2::new((-100f64).to_radians().cos(), (-100f64).to_radians().sin()) * 200.0;
        let out = clear_turns(DVec2::ZERO, 0.0, ball, SWEEP, &HOME, true, &order).expect("changed");
        assert_eq!(out[0], Instruction::Strait(300));
        assert!((turn(&out[1]) - 3.0 * FRAC_PI_2).abs() < 1e-3, "{out:?}");
        assert_eq!(out.len(), 2);
        // With the ball far from both ends it goes as it is.
        let far = DVec2::new(800.0, 800.0);
        assert_eq!(
            clear_turns(DVec2::ZERO, 0.0, far, SWEEP, &HOME, true, &order),
            None
        );
    }
}
