//! What one of our robots' planner knows this tick, and whether each precondition holds.
//!
//! Assess writes a [`Situation`] per robot we control, once a tick, from the
//! world's components and the plan's beliefs ([`Situation::assess`]).
//! Decide, Act and the console read it and recompute nothing. Team frame:
//! our goal at -x.

use bevy_ecs::prelude::Component;
use glam::DVec2;

use super::geometry::{self, right_of, unit};
use super::logic::{Atom, Cond};
use super::params::Beliefs;
use super::spec::GameStateSpec;
use crate::world::Freshness;
use crate::world::geometry::wrap_angle;

/// A robot as the planner sees it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotFacts {
    /// Team-frame position, mm.
    pub at: DVec2,
    /// Team-frame heading, radians.
    pub heading: f64,
}

/// The ball as the planner sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallFacts {
    /// Team-frame position, mm.
    pub at: DVec2,
    /// Team-frame velocity, mm/s.
    pub velocity: DVec2,
}

/// A goal as the planner sees it (from its entity).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GoalFacts {
    /// The centre of its mouth, team frame, mm.
    pub centre: DVec2,
    /// The mouth's width, mm.
    pub mouth: f64,
}

/// What Assess sees of the world for one robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Seen {
    /// The game state.
    pub state: GameStateSpec,
    /// The robot, and how fresh its track is.
    pub me: RobotFacts,
    /// Its track's freshness.
    pub freshness: Freshness,
    /// Whether it believes its grabbers open.
    pub grabbers_open: bool,
    /// Its teammate, if seen.
    pub mate: Option<RobotFacts>,
    /// Whether it believes its teammate's grabbers open (true without one).
    pub mate_grabbers_open: bool,
    /// The ball, if seen.
    pub ball: Option<BallFacts>,
    /// Our goal.
    pub our_goal: GoalFacts,
    /// Theirs.
    pub their_goal: GoalFacts,
}

/// Every fact a precondition, an interrupt or an action reads.
#[derive(Debug, Clone, PartialEq, Component)]
pub struct Situation {
    /// The game state.
    pub state: GameStateSpec,
    /// The robot.
    pub me: RobotFacts,
    /// How fresh the robot's track is (a stale robot is braked, not decided for).
    pub freshness: Freshness,
    /// Whether it believes its grabbers open.
    pub grabbers_open: bool,
    /// Whether it believes it holds the ball: closed grabbers, and the ball
    /// unseen or within the catch zone's length plus the margin.
    pub has_ball: bool,
    /// Whether it believes its teammate holds the ball, by the same rule.
    pub mate_has_ball: bool,
    /// Its teammate, if seen.
    pub mate: Option<RobotFacts>,
    /// The opponents seen.
    pub opponents: Vec<RobotFacts>,
    /// The ball, if seen.
    pub ball: Option<BallFacts>,
    /// Whether the ball moves (at `ball_static` or faster).
    pub ball_moving: bool,
    /// Whether the ball is in the robot's catch zone.
    pub ball_in_catch_zone: bool,
    /// Our goal.
    pub our_goal: GoalFacts,
    /// Theirs.
    pub their_goal: GoalFacts,
    /// The defending point.
    pub defend_point: DVec2,
    /// No other robot reaches the ball sooner ([`Beliefs::time_to_reach`]).
    pub nearest_to_ball: bool,
    /// Whether the robot runs the extension instructions (its link allows them).
    pub extensions: bool,
    /// Half the pitch's length and width, mm (zero when unknown).
    pub field_half: DVec2,
    /// How much of another robot's open arm a shot must clear, mm
    /// (`shot_arm`).
    pub shot_arm: f64,
    /// How far inside each post a shot aims at most, mm (`post_margin`).
    pub post_margin: f64,
}

impl Default for Situation {
    fn default() -> Situation {
        Situation {
            state: GameStateSpec::Stopped,
            me: RobotFacts::default(),
            freshness: Freshness::Unseen,
            grabbers_open: true,
            has_ball: false,
            mate_has_ball: false,
            mate: None,
            opponents: Vec::new(),
            ball: None,
            ball_moving: false,
            ball_in_catch_zone: false,
            our_goal: GoalFacts::default(),
            their_goal: GoalFacts::default(),
            defend_point: DVec2::ZERO,
            nearest_to_ball: false,
            extensions: false,
            field_half: DVec2::ZERO,
            shot_arm: super::outline::ARM,
            post_margin: super::aim::POST_MARGIN,
        }
    }
}

/// Whether a robot at `r` whose grabbers are believed open or not holds
/// the ball: closed grabbers hold it when it is unseen (hidden between
/// them) or seen where a held ball sits: near, and ahead within the held
/// zone's width. A ball seen elsewhere after a close is a miss.
fn holds_ball(r: &RobotFacts, grabbers_open: bool, ball: Option<BallFacts>, b: &Beliefs) -> bool {
    !grabbers_open
        && ball.is_none_or(|ball| {
            let d = ball.at - r.at;
            let near = d.length() <= b.catch_zone_length + b.has_ball_margin;
            let ahead = d.dot(unit(r.heading)) >= 0.0 || b.has_ball_width >= 10_000.0;
            near && ahead && d.dot(right_of(r.heading)).abs() <= b.has_ball_width / 2.0
        })
}

impl Situation {
    /// Derive the facts from what is seen, with the plan's beliefs.
    pub fn assess(seen: Seen, opponents: Vec<RobotFacts>, b: &Beliefs) -> Situation {
        let Seen {
            state,
            me,
            freshness,
            grabbers_open,
            mate,
            mate_grabbers_open,
            ball,
            our_goal,
            their_goal,
        } = seen;
        let ball_in_catch_zone = ball.is_some_and(|ball| {
            let d = ball.at - me.at;
            let ahead = d.dot(unit(me.heading));
            let aside = d.dot(right_of(me.heading)).abs();
            (0.0..=b.catch_zone_length).contains(&ahead) && aside <= b.catch_zone_width / 2.0
        });
        let has_ball = holds_ball(&me, grabbers_open, ball, b);
        let mate_has_ball = mate.is_some_and(|m| holds_ball(&m, mate_grabbers_open, ball, b));
        let (at, v) = ball.map_or((their_goal.centre, DVec2::ZERO), |b| (b.at, b.velocity));
        let defend_point = geometry::defend_point(
            our_goal.centre,
            b.defend_radius,
            at,
            v,
            b.defend_angle_min,
            b.defend_angle_max,
        );
        let nearest_to_ball = ball.is_some_and(|ball| {
            let time = |r: &RobotFacts| b.time_to_reach(r.at, r.heading, ball.at);
            let mine = time(&me);
            mate.iter().chain(&opponents).all(|r| time(r) >= mine)
        });
        Situation {
            state,
            me,
            freshness,
            grabbers_open,
            has_ball,
            mate_has_ball,
            mate,
            opponents,
            ball,
            ball_moving: ball.is_some_and(|ball| ball.velocity.length() >= b.ball_static.max(1.0)),
            ball_in_catch_zone,
            our_goal,
            their_goal,
            defend_point,
            nearest_to_ball,
            extensions: false,
            field_half: DVec2::ZERO,
            shot_arm: b.shot_arm,
            post_margin: b.post_margin,
        }
    }

    /// How far `p` is inside the pitch's walls, mm (infinite when the pitch
    /// is unknown; negative outside).
    pub fn wall_distance(&self, p: DVec2) -> f64 {
        if self.field_half == DVec2::ZERO {
            return f64::INFINITY;
        }
        geometry::depth_inside(p, self.field_half)
    }

    /// The unit vector from the wall nearest `p` into the pitch.
    pub fn off_wall(&self, p: DVec2) -> DVec2 {
        if self.field_half.x - p.x.abs() < self.field_half.y - p.y.abs() {
            DVec2::new(-p.x.signum(), 0.0)
        } else {
            DVec2::new(0.0, -p.y.signum())
        }
    }

    /// The best shot at their goal from the ball (from the robot when the
    /// ball is hidden), clear of the opponents and the teammate.
    pub fn open_shot(&self) -> super::aim::Aim {
        self.open_shot_from(self.ball.map_or(self.me.at, |b| b.at))
    }

    /// The best shot at their goal from `from`.
    pub fn open_shot_from(&self, from: DVec2) -> super::aim::Aim {
        let robots: Vec<(DVec2, f64)> = self
            .opponents
            .iter()
            .chain(&self.mate)
            .map(|r| (r.at, r.heading))
            .collect();
        super::aim::open_aim(
            from,
            self.their_goal.centre,
            self.their_goal.mouth,
            &robots,
            self.shot_arm,
            self.post_margin,
        )
    }

    /// Where the ball's path crosses our goal line (its `y`), if it moves
    /// towards it.
    pub fn ball_crossing(&self) -> Option<f64> {
        let b = self.ball?;
        // A ball moving goalwards at 1 mm/s or more.
        if b.velocity.x >= -1.0 {
            return None;
        }
        geometry::our_line_crossing(b.at, b.velocity, self.our_goal.centre.x)
    }

    /// Where the ball is, or their goal when it is not seen.
    pub fn ball_or_their_goal(&self) -> DVec2 {
        self.ball.map_or(self.their_goal.centre, |b| b.at)
    }

    /// Whether `atom` holds.
    pub fn holds(&self, atom: &Atom) -> bool {
        let ball = self.ball;
        let me = self.me;
        match *atom {
            Atom::CanCatchBall => self.ball_in_catch_zone,
            Atom::GrabbersOpen => self.grabbers_open,
            Atom::HasBall => self.has_ball,
            Atom::MateHasBall => self.mate_has_ball,
            Atom::NearKickedBall(d) => {
                self.ball_moving && ball.is_some_and(|b| (b.at - me.at).length() <= d)
            }
            Atom::FacingDefendPoint(a) => turn_to_side(me, self.defend_point).abs() <= a,
            Atom::FarFromDefendPoint(d) => (self.defend_point - me.at).length() > d,
            Atom::FacingBall(a) => ball.is_some_and(|b| {
                let d = b.at - me.at;
                wrap_angle(d.y.atan2(d.x) - me.heading).abs() <= a
            }),
            Atom::BallStatic(v) => ball.is_some_and(|b| b.velocity.length() < v),
            Atom::BallNearOurGoal(d) => {
                ball.is_some_and(|b| (b.at - self.our_goal.centre).length() < d)
            }
            // Within `a` of straight at our goal line (-x).
            Atom::BallHeadingToOurGoal(a) => {
                self.ball_moving
                    && ball.is_some_and(|b| {
                        wrap_angle(b.velocity.y.atan2(b.velocity.x) - std::f64::consts::PI).abs()
                            <= a
                    })
            }
            Atom::FastestToBall => self.nearest_to_ball,
            Atom::BallInOurHalf => ball.is_some_and(|b| b.at.x < 0.0),
            Atom::BallSeen => ball.is_some(),
            Atom::BallWithin(d) => ball.is_some_and(|b| (b.at - me.at).length() <= d),
            Atom::OpponentWithin(d) => self.opponents.iter().any(|o| o.at.distance(me.at) <= d),
            Atom::ShotOpen(d) => self.open_shot().clearance >= d,
            Atom::BallNearTheirGoal(d) => {
                ball.is_some_and(|b| (b.at - self.their_goal.centre).length() < d)
            }
            Atom::GoalSideOfBall(d) => ball.is_some_and(|b| {
                let goal = self.our_goal.centre;
                b.at.distance(goal) - me.at.distance(goal) >= d
            }),
            Atom::BallOnTarget(d) => {
                self.ball_moving
                    && self.ball_crossing().is_some_and(|y| {
                        (y - self.our_goal.centre.y).abs() <= self.our_goal.mouth / 2.0 + d
                    })
            }
        }
    }

    /// Whether `cond` holds.
    pub fn check(&self, cond: &Cond) -> bool {
        cond.eval(self.state, &mut |a| self.holds(a))
    }

    /// The part of `cond` that makes it false, as its index in the
    /// condition's nodes in preorder (the compiled step's `reasons` name it).
    pub fn failing(&self, cond: &Cond) -> Option<usize> {
        // Each node is judged once: an `All` by its children, in order.
        match cond {
            Cond::All(list) => {
                let mut at = 1;
                for c in list {
                    if let Some(i) = self.failing(c) {
                        return Some(at + i);
                    }
                    at += c.size();
                }
                None
            }
            _ => (!self.check(cond)).then_some(0),
        }
    }
}

/// The smaller turn that puts `target` on the robot's sideways axis.
pub fn turn_to_side(me: RobotFacts, target: DVec2) -> f64 {
    let d = target - me.at;
    let towards = d.y.atan2(d.x);
    let a = wrap_angle(towards - std::f64::consts::FRAC_PI_2 - me.heading);
    let b = wrap_angle(towards + std::f64::consts::FRAC_PI_2 - me.heading);
    if a.abs() <= b.abs() { a } else { b }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beliefs() -> Beliefs {
        Beliefs {
            catch_zone_length: 250.0,
            catch_zone_width: 175.0,
            has_ball_margin: 100.0,
            ball_static: 50.0,
            defend_radius: 500.0,
            defend_angle_min: 20f64.to_radians(),
            defend_angle_max: 160f64.to_radians(),
            has_ball_width: 100_000.0,
            reach_speed: 340.0,
            reach_half_turn: 0.0,
            turn_sweep: 0.0,
            wall_clear: 0.0,
            longest_move: 0.0,
            shot_arm: 140.0,
            post_margin: 80.0,
            has_ball_lost: 0.0,
        }
    }

    fn seen(me: DVec2, heading: f64, ball: Option<DVec2>, open: bool) -> Seen {
        Seen {
            state: GameStateSpec::Normal,
            me: RobotFacts { at: me, heading },
            freshness: Freshness::Fresh,
            grabbers_open: open,
            mate: None,
            mate_grabbers_open: true,
            ball: ball.map(|at| BallFacts {
                at,
                velocity: DVec2::ZERO,
            }),
            our_goal: GoalFacts {
                centre: DVec2::new(-1455.0, 0.0),
                mouth: 600.0,
            },
            their_goal: GoalFacts {
                centre: DVec2::new(1455.0, 0.0),
                mouth: 600.0,
            },
        }
    }

    #[test]
    fn the_catch_zone_is_ahead_within_its_length_and_width() {
        let b = beliefs();
        let s = Situation::assess(
            seen(DVec2::ZERO, 0.0, Some(DVec2::new(200.0, 50.0)), true),
            vec![],
            &b,
        );
        assert!(s.ball_in_catch_zone);
        let s = Situation::assess(
            seen(DVec2::ZERO, 0.0, Some(DVec2::new(-100.0, 0.0)), true),
            vec![],
            &b,
        );
        assert!(!s.ball_in_catch_zone, "behind");
        let s = Situation::assess(
            seen(DVec2::ZERO, 0.0, Some(DVec2::new(200.0, 100.0)), true),
            vec![],
            &b,
        );
        assert!(!s.ball_in_catch_zone, "aside");
    }

    #[test]
    fn the_ball_is_held_with_closed_grabbers_near_it_or_unseen() {
        let b = beliefs();
        let near = Some(DVec2::new(340.0, 0.0));
        assert!(Situation::assess(seen(DVec2::ZERO, 0.0, near, false), vec![], &b).has_ball);
        assert!(!Situation::assess(seen(DVec2::ZERO, 0.0, near, true), vec![], &b).has_ball);
        let far = Some(DVec2::new(360.0, 0.0));
        assert!(!Situation::assess(seen(DVec2::ZERO, 0.0, far, false), vec![], &b).has_ball);
        assert!(Situation::assess(seen(DVec2::ZERO, 0.0, None, false), vec![], &b).has_ball);
    }

    #[test]
    fn the_teammate_holds_the_ball_by_the_same_rule() {
        let b = beliefs();
        let ball = Some(DVec2::new(500.0, 0.0));
        let with_mate = |open: bool, mate_at: DVec2| {
            let mut seen = seen(DVec2::ZERO, 0.0, ball, true);
            seen.mate = Some(RobotFacts {
                at: mate_at,
                heading: 0.0,
            });
            seen.mate_grabbers_open = open;
            Situation::assess(seen, vec![], &b)
        };
        let s = with_mate(false, DVec2::new(380.0, 0.0));
        assert!(s.mate_has_ball && s.holds(&Atom::MateHasBall) && !s.has_ball);
        assert!(
            !with_mate(true, DVec2::new(380.0, 0.0)).mate_has_ball,
            "open"
        );
        assert!(
            !with_mate(false, DVec2::new(0.0, 600.0)).mate_has_ball,
            "a miss"
        );
        let alone = Situation::assess(seen(DVec2::ZERO, 0.0, ball, true), vec![], &b);
        assert!(!alone.mate_has_ball, "no teammate");
    }

    #[test]
    fn an_opponent_is_within_a_distance_of_the_robots_centre() {
        let b = beliefs();
        let with = |at: DVec2| {
            let opponent = RobotFacts { at, heading: 0.0 };
            Situation::assess(seen(DVec2::ZERO, 0.0, None, true), vec![opponent], &b)
        };
        let near = Atom::OpponentWithin(400.0);
        assert!(with(DVec2::new(300.0, 200.0)).holds(&near));
        assert!(!with(DVec2::new(300.0, 300.0)).holds(&near), "424 mm off");
        let alone = Situation::assess(seen(DVec2::ZERO, 0.0, None, true), vec![], &b);
        assert!(!alone.holds(&near), "no opponent seen");
    }

    #[test]
    fn a_ball_is_on_target_when_its_path_enters_our_goal() {
        let b = beliefs();
        let rolling = |at: DVec2, v: DVec2| {
            let mut seen = seen(DVec2::ZERO, 0.0, Some(at), true);
            seen.ball.as_mut().expect("ball").velocity = v;
            Situation::assess(seen, vec![], &b)
        };
        let on = Atom::BallOnTarget(100.0);
        // From the centre spot towards the post at y = 300: on target.
        assert!(rolling(DVec2::ZERO, DVec2::new(-1455.0, 350.0)).holds(&on));
        // Wide of the post by more than the margin, or going away: not.
        assert!(!rolling(DVec2::ZERO, DVec2::new(-1455.0, 500.0)).holds(&on));
        assert!(!rolling(DVec2::ZERO, DVec2::new(1000.0, 0.0)).holds(&on));
        // A still ball is on target of nothing.
        assert!(!rolling(DVec2::new(-1000.0, 0.0), DVec2::ZERO).holds(&on));
    }

    #[test]
    fn goal_side_and_near_their_goal_measure_from_the_goal_centres() {
        let b = beliefs();
        let s = Situation::assess(
            seen(
                DVec2::new(-1200.0, 0.0),
                0.0,
                Some(DVec2::new(-1000.0, 0.0)),
                true,
            ),
            vec![],
            &b,
        );
        assert!(s.holds(&Atom::GoalSideOfBall(100.0)));
        assert!(!s.holds(&Atom::GoalSideOfBall(300.0)));
        assert!(!s.holds(&Atom::BallNearTheirGoal(2000.0)));
        assert!(s.holds(&Atom::BallNearTheirGoal(2500.0)));
    }

    #[test]
    fn the_nearest_robot_to_the_ball_is_known() {
        let b = beliefs();
        let ball = Some(DVec2::new(500.0, 0.0));
        let them = vec![RobotFacts {
            at: DVec2::new(1100.0, 0.0),
            heading: 0.0,
        }];
        assert!(
            Situation::assess(seen(DVec2::ZERO, 0.0, ball, true), them.clone(), &b).nearest_to_ball
        );
        let close = vec![RobotFacts {
            at: DVec2::new(600.0, 0.0),
            heading: 0.0,
        }];
        assert!(!Situation::assess(seen(DVec2::ZERO, 0.0, ball, true), close, &b).nearest_to_ball);
    }
}
