//! The params every plan needs, typed: the delay model, stale braking, the rotation threshold, replanning and the beliefs.
//!
//! The compiler fills these from the plan's `params` (checking each one's
//! unit), so nothing reads a param by name at run time. The shipped
//! values (`plans/common.ron`) are the 2016 planner's.

use super::geometry::RotationThreshold;
use super::vocabulary::Kind;

/// When decisions come and how long each action is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// The first decision, after start-up, s.
    pub first_decision: f64,
    /// The delay after an action that sets none, and when no action applies, s.
    pub default_delay: f64,
    /// A turn's fixed part, s.
    pub turn_base: f64,
    /// A turn's part for every started 45 degrees, s.
    pub turn_per_45: f64,
    /// The delay of a turn action that needs no turn, s.
    pub no_turn: f64,
    /// A short move's delay, s.
    pub move_time: f64,
    /// Moves longer than this take `move_time_far`, mm.
    pub move_far: f64,
    /// A far move's delay, s.
    pub move_time_far: f64,
    /// Moves longer than this take `move_time_farthest`, mm.
    pub move_farthest: f64,
    /// The farthest moves' delay, s.
    pub move_time_farthest: f64,
    /// Opening the grabbers, s.
    pub open_time: f64,
    /// The whole close sequence, s.
    pub close_time: f64,
    /// The wait after a kick, on top of the turn before it, s.
    pub kick_wait: f64,
    /// A robot that is not seen is sent BRAKE for this long, s.
    pub stale_brake: f64,
    /// ... and again this often while it stays unseen, s.
    pub stale_every: f64,
    /// The rotation acceptance threshold at its start, radians.
    pub rotation_threshold: f64,
    /// Its growth after each miss, radians.
    pub rotation_threshold_step: f64,
    /// It grows only while below this, radians.
    pub rotation_threshold_max: f64,
}

impl Timing {
    /// The params, in the order of the fields.
    pub const PARAMS: [(&'static str, Kind); 18] = [
        ("first_decision", Kind::Time),
        ("default_delay", Kind::Time),
        ("turn_base", Kind::Time),
        ("turn_per_45", Kind::Time),
        ("no_turn", Kind::Time),
        ("move_time", Kind::Time),
        ("move_far", Kind::Length),
        ("move_time_far", Kind::Time),
        ("move_farthest", Kind::Length),
        ("move_time_farthest", Kind::Time),
        ("open_time", Kind::Time),
        ("close_time", Kind::Time),
        ("kick_wait", Kind::Time),
        ("stale_brake", Kind::Time),
        ("stale_every", Kind::Time),
        ("rotation_threshold", Kind::Angle),
        ("rotation_threshold_step", Kind::Angle),
        ("rotation_threshold_max", Kind::Angle),
    ];

    /// From values in the order of [`Timing::PARAMS`].
    pub fn from_values(v: [f64; 18]) -> Timing {
        Timing {
            first_decision: v[0],
            default_delay: v[1],
            turn_base: v[2],
            turn_per_45: v[3],
            no_turn: v[4],
            move_time: v[5],
            move_far: v[6],
            move_time_far: v[7],
            move_farthest: v[8],
            move_time_farthest: v[9],
            open_time: v[10],
            close_time: v[11],
            kick_wait: v[12],
            stale_brake: v[13],
            stale_every: v[14],
            rotation_threshold: v[15],
            rotation_threshold_step: v[16],
            rotation_threshold_max: v[17],
        }
    }

    /// A turn's delay: the fixed part plus a part for every started 45 degrees.
    pub fn turn_delay(&self, turn: f64) -> f64 {
        self.turn_base + self.turn_per_45 * (turn.abs().to_degrees() / 45.0).ceil()
    }

    /// A sideways move's delay, by its length.
    pub fn move_delay(&self, mm: f64) -> f64 {
        match mm.abs() {
            d if d > self.move_farthest => self.move_time_farthest,
            d if d > self.move_far => self.move_time_far,
            _ => self.move_time,
        }
    }

    /// A fresh rotation threshold.
    pub fn threshold(&self) -> RotationThreshold {
        RotationThreshold::new(
            self.rotation_threshold,
            self.rotation_threshold_step,
            self.rotation_threshold_max,
        )
    }
}

/// What Assess believes and derives, besides what it sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beliefs {
    /// The catch zone's length ahead of the robot, mm.
    pub catch_zone_length: f64,
    /// Its width, mm.
    pub catch_zone_width: f64,
    /// With closed grabbers, the ball counts as held within the catch
    /// zone's length plus this (or when it is not seen), mm.
    pub has_ball_margin: f64,
    /// The ball moves at this speed or more, mm/s.
    pub ball_static: f64,
    /// The defending semicircle's radius, mm.
    pub defend_radius: f64,
    /// The defending point's angle from the goal line, at least, radians.
    pub defend_angle_min: f64,
    /// ... and at most, radians.
    pub defend_angle_max: f64,
    /// With closed grabbers, a seen ball counts as held only when it is
    /// ahead of the robot and within half this of its forward axis, mm (the
    /// 2016 belief, distance only, is a width larger than the pitch).
    pub has_ball_width: f64,
    /// `FastestToBall` judges each robot's time to the ball: its distance
    /// at this speed, mm/s ...
    pub reach_speed: f64,
    /// ... plus this for every half turn it needs to face the ball, s (0,
    /// the 2016 rule, makes it the nearest robot).
    pub reach_half_turn: f64,
    /// A loose ball in our half this near a robot is checked against its
    /// outline through every turn it is sent, and a turn that would bat it
    /// towards our goal goes the long way round (`plan::sweep`), mm (0,
    /// the 2016 planner, turns the short way always).
    pub turn_sweep: f64,
    /// A sideways move stops with the robot's centre this far inside the
    /// pitch's lines (`plan::walls`), mm (0, the 2016 planner: anywhere).
    pub wall_clear: f64,
    /// A STRAIT longer than this goes in parts (`plan::walls`), mm (0, the
    /// 2016 planner: any length).
    pub longest_move: f64,
    /// A shot's line must clear another robot's outline with this much of
    /// each open arm counted (`plan::aim`), mm (0: the chassis alone).
    pub shot_arm: f64,
    /// A shot aims no nearer a post than this, mm (`plan::aim`).
    pub post_margin: f64,
    /// A ball the belief held counts as lost only once it has been seen
    /// outside the held zone this long, s: the world model's held ball
    /// jumps beside the arms for a frame or two. A ball never seen held
    /// after a close is a miss at once (0, the 2016 belief: lost at once).
    pub has_ball_lost: f64,
}

impl Beliefs {
    /// The params, in the order of the fields.
    pub const PARAMS: [(&'static str, Kind); 16] = [
        ("catch_zone_length", Kind::Length),
        ("catch_zone_width", Kind::Length),
        ("has_ball_margin", Kind::Length),
        ("ball_static", Kind::Speed),
        ("defend_radius", Kind::Length),
        ("defend_angle_min", Kind::Angle),
        ("defend_angle_max", Kind::Angle),
        ("has_ball_width", Kind::Length),
        ("reach_speed", Kind::Speed),
        ("reach_half_turn", Kind::Time),
        ("turn_sweep", Kind::Length),
        ("wall_clear", Kind::Length),
        ("longest_move", Kind::Length),
        ("shot_arm", Kind::Length),
        ("post_margin", Kind::Length),
        ("has_ball_lost", Kind::Time),
    ];

    /// From values in the order of [`Beliefs::PARAMS`].
    pub fn from_values(v: [f64; 16]) -> Beliefs {
        Beliefs {
            catch_zone_length: v[0],
            catch_zone_width: v[1],
            has_ball_margin: v[2],
            ball_static: v[3],
            defend_radius: v[4],
            defend_angle_min: v[5],
            defend_angle_max: v[6],
            has_ball_width: v[7],
            reach_speed: v[8],
            reach_half_turn: v[9],
            turn_sweep: v[10],
            wall_clear: v[11],
            longest_move: v[12],
            shot_arm: v[13],
            post_margin: v[14],
            has_ball_lost: v[15],
        }
    }

    /// A robot's time to the ball: travel at `reach_speed` plus its turn to
    /// face the ball at `reach_half_turn` a half turn, s.
    pub fn time_to_reach(&self, at: glam::DVec2, heading: f64, ball: glam::DVec2) -> f64 {
        let d = ball - at;
        let turn = crate::world::geometry::wrap_angle(d.y.atan2(d.x) - heading).abs();
        d.length() / self.reach_speed.max(1.0) + self.reach_half_turn * turn / std::f64::consts::PI
    }
}

/// When a robot decides before its delay runs out: the world departed from
/// what its last decision assumed. Each trigger is off at a length larger
/// than the pitch (the 2016 planner had none); none fires sooner than
/// `replan_limit` after the last decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Replanning {
    /// At most one decision per robot this often, s: its packet rate's bound.
    pub replan_limit: f64,
    /// Decide again when the ball is this far from where the last decision
    /// saw it, mm.
    pub replan_ball_moved: f64,
    /// ... when a robot comes within this of the robot's path to its
    /// target, having not been there at the decision, mm.
    pub replan_path_clearance: f64,
    /// ... when the robot is within this of its target: the action is done
    /// early, mm.
    pub replan_arrived: f64,
    /// ... when a turn-only action left the robot within this of its
    /// heading, and it has stopped turning, radians.
    pub replan_turned: f64,
    /// ... when a robot whose action moves or turns it has stood still
    /// this long (and twice this has passed since the decision), s.
    pub replan_still: f64,
    /// ... when the robot is further than this from the path its
    /// instructions trace, mm.
    pub replan_off_course: f64,
    /// While the grabbers open or close, nothing is news while the ball is
    /// within this of the robot (or unseen): the firmware finishes the
    /// grab or the release first, mm.
    pub replan_grab_reach: f64,
}

impl Replanning {
    /// The params, in the order of the fields.
    pub const PARAMS: [(&'static str, Kind); 8] = [
        ("replan_limit", Kind::Time),
        ("replan_ball_moved", Kind::Length),
        ("replan_path_clearance", Kind::Length),
        ("replan_arrived", Kind::Length),
        ("replan_turned", Kind::Angle),
        ("replan_still", Kind::Time),
        ("replan_off_course", Kind::Length),
        ("replan_grab_reach", Kind::Length),
    ];

    /// From values in the order of [`Replanning::PARAMS`].
    pub fn from_values(v: [f64; 8]) -> Replanning {
        Replanning {
            replan_limit: v[0],
            replan_ball_moved: v[1],
            replan_path_clearance: v[2],
            replan_arrived: v[3],
            replan_turned: v[4],
            replan_still: v[5],
            replan_off_course: v[6],
            replan_grab_reach: v[7],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seed() -> Timing {
        let mut v = [0.0; 18];
        let given = [
            4.0, 1.0, 0.25, 0.5, 0.25, 1.0, 500.0, 1.5, 750.0, 2.0, 0.5, 1.3, 0.5, 1.0, 1.0, 0.1,
            0.07, 0.3,
        ];
        v.copy_from_slice(&given);
        Timing::from_values(v)
    }

    #[test]
    fn the_time_to_reach_counts_the_turn() {
        let mut v = [0.0; Beliefs::PARAMS.len()];
        v[8] = 300.0;
        let nearest = Beliefs::from_values(v);
        let ball = glam::DVec2::new(600.0, 0.0);
        // The 2016 rule: distance only.
        assert_eq!(nearest.time_to_reach(glam::DVec2::ZERO, 3.0, ball), 2.0);
        v[9] = 1.0;
        let timed = Beliefs::from_values(v);
        let facing = timed.time_to_reach(glam::DVec2::ZERO, 0.0, ball);
        let away = timed.time_to_reach(glam::DVec2::ZERO, std::f64::consts::PI, ball);
        assert_eq!((facing, away), (2.0, 3.0));
    }

    #[test]
    fn the_seed_delays_follow_section_7_1() {
        let t = seed();
        assert_eq!(t.turn_delay(0.0), 0.25);
        assert_eq!(t.turn_delay(10f64.to_radians()), 0.75);
        assert_eq!(t.turn_delay(-50f64.to_radians()), 1.25);
        assert_eq!(t.move_delay(100.0), 1.0);
        assert_eq!(t.move_delay(-600.0), 1.5);
        assert_eq!(t.move_delay(800.0), 2.0);
        assert_eq!(t.threshold().value, 0.1);
    }
}
