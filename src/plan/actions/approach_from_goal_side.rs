//! `ApproachFromGoalSide`: to the ball's catch-point between it and our goal, going round the ball, never pushing it goalwards.

use glam::DVec2;

use super::motion::{
    FULL_SPEED_ARG, ON_LINE_ARG, SMALLEST_MOVE, SMALLEST_TURN, SlideIn, around_ball, go_to_pose,
    slide_in,
};
use super::move_to_catch_point::{
    LEAST_STEP_ARG, SLOW_DISTANCE_ARG, SLOW_SPEED_ARG, STAGING_ARG, TURN_CLEAR_ARG, TURN_ROOM_ARG,
    TurnRoom, sideways, step_before_turn,
};
use super::{
    Action, Args, CATCH_DISTANCE_ARG, Instruction, Memory, Order, Situation, Timing, turn_of,
};
use crate::plan::vocabulary::{ActionDef, ArgDef, Kind};
use crab_firmware::command::mv_parts;

/// For a ball near our goal: the catch-point on the line from the ball to
/// our goal's centre, facing out, so a grab or a touch sends the ball away
/// from our goal. When the way there passes the ball, the robot first goes
/// round it on its own side, so its sideways sweep never pushes the ball.
/// Nor does it turn with the ball within the open arms' sweep, where a
/// turn either way can bat a ball on our goal line in: it steps sideways
/// away from the ball first, as `MoveToCatchPoint` does (unless a wall
/// leaves no room for the step).
pub struct ApproachFromGoalSide;

const CATCH_DISTANCE: usize = 0;
const SLOW_DISTANCE: usize = 1;
const SLOW_SPEED: usize = 2;
const GOAL_SIDE_LINE: usize = 3;
const TURN_ROOM: usize = 4;
const TURN_CLEAR: usize = 5;
const STAGING: usize = 6;
const BALL_CLEARANCE: usize = 7;
const ROUND_MARGIN: usize = 8;
const LEAST_STEP: usize = 9;
const ON_LINE: usize = 10;
const FULL_SPEED: usize = 11;

impl Action for ApproachFromGoalSide {
    const DEF: ActionDef = ActionDef {
        name: "ApproachFromGoalSide",
        doc: "Onto the catch-point between the ball and our goal, facing out, by a path round the ball; the last `slow_distance` at SPD_SET `slow_speed`.",
        args: &[
            CATCH_DISTANCE_ARG,
            SLOW_DISTANCE_ARG,
            SLOW_SPEED_ARG,
            ArgDef::new(
                "goal_side_line",
                Kind::Length,
                "How far in front of our goal line the catch-point stays at least (the robot's centre).",
            ),
            TURN_ROOM_ARG,
            TURN_CLEAR_ARG,
            STAGING_ARG,
            ArgDef::new(
                "ball_clearance",
                Kind::Length,
                "How near the ball's centre the robot's path may pass (half a robot across its corner, the ball's radius and a margin); nearer, it goes first to a waypoint beside the ball, this and `round_margin` out.",
            ),
            ArgDef::new(
                "round_margin",
                Kind::Length,
                "How much further out than `ball_clearance` the waypoint beside the ball stands.",
            ),
            LEAST_STEP_ARG,
            ON_LINE_ARG,
            FULL_SPEED_ARG,
        ],
    };

    fn act(s: &Situation, args: &Args, timing: &Timing, memory: &mut Memory) -> Order {
        let ball = s.ball_or_their_goal();
        let goal = s.our_goal.centre;
        let out = (ball - goal).normalize_or(DVec2::X);
        let mut point = ball - out * args[CATCH_DISTANCE];
        // Never behind our goal line.
        let line = goal.x + args[GOAL_SIDE_LINE];
        point.x = point.x.max(line);
        let face = (ball - point).y.atan2((ball - point).x);
        memory.catch_point = None;
        // The way to the staging pose beside the point must clear the ball.
        let right = crate::plan::geometry::right_of(face);
        let side = if (point - s.me.at).dot(right) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let staging = point - right * args[STAGING] * side;
        let (target, order) = match around_ball(
            s.me.at,
            staging,
            ball,
            args[BALL_CLEARANCE],
            args[ROUND_MARGIN],
        ) {
            Some(waypoint) => {
                let waypoint = DVec2::new(waypoint.x.max(line), waypoint.y);
                (waypoint, go_to_pose(s, waypoint, face, timing))
            }
            None => {
                let how = SlideIn {
                    slow: args[SLOW_DISTANCE],
                    speed: args[SLOW_SPEED],
                    staging: args[STAGING],
                    on_line: args[ON_LINE],
                    full_speed: args[FULL_SPEED],
                };
                (point, slide_in(s, point, face, &how, timing))
            }
        };
        let room = TurnRoom {
            ball: args[TURN_CLEAR],
            wall: args[TURN_ROOM],
            least: args[LEAST_STEP],
        };
        // A wall in the way of the step leaves only the turn.
        if starts_with_turn(&order)
            && let Some(mm) = step_before_turn(s, room)
            && mm.abs() >= SMALLEST_MOVE
        {
            return sideways(s, mm, timing, memory);
        }
        memory.target = Some(target);
        order
    }
}

/// Whether the order's first motion is a turn worth sending (a SPIN, or
/// an MV's first turn).
fn starts_with_turn(order: &Order) -> bool {
    let turn = order.instructions.iter().find_map(|i| match *i {
        Instruction::Spin(a) | Instruction::HoldSpin(a) => Some(turn_of(a)),
        Instruction::Mv { from, to } => Some(mv_parts(from, to).0),
        Instruction::Strait(_) | Instruction::Arc { .. } => Some(0.0),
        _ => None,
    });
    turn.is_some_and(|t| t.abs() >= SMALLEST_TURN)
}

#[cfg(test)]
mod tests {
    use super::super::testing::{memory, situation, timing};
    use super::*;
    use crate::plan::compile::Args;

    const ARGS: Args = Args::of(&[
        150.0, 100.0, 85.0, 130.0, 175.0, 310.0, 220.0, 200.0, 100.0, 40.0, 30.0, 340.0,
    ]);

    #[test]
    fn the_point_is_between_the_ball_and_our_goal_facing_out() {
        // Robot goal-side already, below the ball.
        let ball = DVec2::new(-1100.0, 100.0);
        let s = situation(DVec2::new(-1250.0, -400.0), 0.0, Some(ball));
        let mut m = memory();
        ApproachFromGoalSide::act(&s, &ARGS, &timing(), &mut m);
        let t = m.target.expect("target");
        assert!(t.x < ball.x, "goal side: {t}");
        assert!((t.distance(ball) - 150.0).abs() < 1.0);
    }

    #[test]
    fn no_turn_with_the_ball_within_the_arms_sweep_it_steps_away_first() {
        // The ball on our goal line 200 mm to the robot's left, the robot
        // facing up the pitch: reaching the goal side needs a turn, which
        // would swing an arm through the ball. It slides right first.
        let ball = DVec2::new(-1430.0, 100.0);
        let s = situation(DVec2::new(-1230.0, 100.0), 90.0, Some(ball));
        let mut m = memory();
        let order = ApproachFromGoalSide::act(&s, &ARGS, &timing(), &mut m);
        let [Instruction::Strait(mm)] = order.instructions[..] else {
            panic!("{:?}", order.instructions)
        };
        // Facing +y, right is +x: away from the ball, out of the sweep.
        assert!(mm > 0, "{mm}");
        assert!(f64::from(mm) + 200.0 >= ARGS[TURN_CLEAR] - 1.0, "{mm}");
        // Out of the sweep, the same robot turns and goes on.
        let s = situation(DVec2::new(-1100.0, 100.0), 90.0, Some(ball));
        let order = ApproachFromGoalSide::act(&s, &ARGS, &timing(), &mut m);
        assert!(starts_with_turn(&order), "{:?}", order.instructions);
    }

    #[test]
    fn a_robot_beyond_the_ball_goes_round_it_first() {
        // The robot is upfield of the ball: its straight way to the goal
        // side would sweep the ball into our goal.
        let ball = DVec2::new(-1100.0, 0.0);
        let s = situation(DVec2::new(-700.0, 20.0), 180.0, Some(ball));
        let mut m = memory();
        ApproachFromGoalSide::act(&s, &ARGS, &timing(), &mut m);
        let w = m.target.expect("waypoint");
        assert!(w.distance(ball) > 250.0, "round the ball: {w}");
        assert!(crate::plan::replan::distance_to_segment(ball, s.me.at, w) >= 150.0);
    }
}
