//! The pitch in rapier2d: walls with goal mouths, a rolling ball, robots
//! with grabber arms, the kicker, and a ball held between closed arms.
//!
//! The outside speaks millimetres and the pitch frame (`DVec2`, radians);
//! inside, rapier works in metres. Robots are dynamic bodies whose velocity
//! is set every step from their wheels (wheels that push against a wall
//! slip, as real ones do); the ball rolls freely with linear damping. One
//! fixed step, no sleeping, enhanced determinism: the same inputs give the
//! same world.

use glam::DVec2;
use rapier2d::prelude::*;

use super::params::SimParams;
use crate::world::Pitch;

const M: f64 = 1000.0;

fn v(p: DVec2) -> Vector {
    Vector::new((p.x / M) as f32, (p.y / M) as f32)
}

fn mm(p: Vector) -> DVec2 {
    DVec2::new(f64::from(p.x) * M, f64::from(p.y) * M)
}

/// Arm angles from the forward axis, radians, for the left arm (the right
/// one mirrors it): closed tips meet ahead of the front, open arms tuck to
/// the side.
const ARM_OPEN: f64 = 1.66;

/// One robot's body.
#[derive(Debug, Clone)]
pub struct RobotBody {
    body: RigidBodyHandle,
    arms: [ColliderHandle; 2],
    /// Grabber position: 0 closed, 1 open.
    pub arm: f64,
    /// Whether the ball is held between its closed arms.
    pub holds: bool,
}

/// The simulated pitch.
pub struct Physics {
    world: PhysicsWorld,
    ball: RigidBodyHandle,
    ball_collider: ColliderHandle,
    robots: Vec<RobotBody>,
    params: SimParams,
    arm_closed: f64,
}

impl std::fmt::Debug for Physics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Physics")
            .field("ball", &self.ball_at())
            .field("robots", &self.robots.len())
            .finish()
    }
}

/// A static wall from `a` to `b` (mm), 20 mm thick.
fn wall(world: &mut PhysicsWorld, a: DVec2, b: DVec2, restitution: f64) {
    let mid = (a + b) / 2.0;
    let d = b - a;
    let body = RigidBodyBuilder::fixed()
        .translation(v(mid))
        .rotation(d.y.atan2(d.x) as f32);
    // A goal's net (restitution near 0) takes the ball's bounce whatever
    // the ball's own restitution.
    let rule = if restitution < 0.2 {
        CoefficientCombineRule::Min
    } else {
        CoefficientCombineRule::Average
    };
    let collider = ColliderBuilder::cuboid((d.length() / 2.0 / M) as f32, 0.01)
        .restitution(restitution as f32)
        .restitution_combine_rule(rule)
        .friction(0.2);
    world.insert(body, collider);
}

impl Physics {
    /// The pitch's walls and goals, the ball at the centre, no robots.
    pub fn new(pitch: &Pitch, params: &SimParams, step_s: f64) -> Physics {
        let mut world = PhysicsWorld {
            gravity: Vector::ZERO,
            ..PhysicsWorld::default()
        };
        world.integration_parameters.dt = step_s as f32;
        let (l, w, g) = (
            pitch.spec.length / 2.0,
            pitch.spec.width / 2.0,
            pitch.spec.goal_mouth / 2.0,
        );
        let t = 10.0; // walls stand just outside the lines
        let e = params.restitution;
        let depth = 120.0;
        for s in [-1.0, 1.0] {
            wall(
                &mut world,
                DVec2::new(-l, s * (w + t)),
                DVec2::new(l, s * (w + t)),
                e,
            );
            // The end wall either side of the mouth, and the goal box.
            let x = s * (l + t);
            wall(&mut world, DVec2::new(x, g), DVec2::new(x, w + t), e);
            wall(&mut world, DVec2::new(x, -w - t), DVec2::new(x, -g), e);
            let back = s * (l + depth);
            wall(&mut world, DVec2::new(back, -g), DVec2::new(back, g), 0.05);
            for side in [-1.0, 1.0] {
                wall(
                    &mut world,
                    DVec2::new(s * l, side * (g + t)),
                    DVec2::new(back, side * (g + t)),
                    0.05,
                );
            }
        }
        let r = params.ball_diameter / 2.0;
        let ball = RigidBodyBuilder::dynamic()
            .linear_damping(params.ball_damping as f32)
            .ccd_enabled(true)
            .can_sleep(false);
        let collider = ColliderBuilder::ball((r / M) as f32)
            .mass(params.ball_mass as f32)
            .restitution(e as f32)
            .friction(0.1);
        let (ball, ball_collider) = world.insert(ball, collider);
        // Closed: the tips 10 mm off the centre line.
        let hy = params.robot_size.1 / 2.0;
        let arm_closed = -((hy - 10.0) / params.arm_length).clamp(-1.0, 1.0).asin();
        Physics {
            world,
            ball,
            ball_collider,
            robots: Vec::new(),
            params: params.clone(),
            arm_closed,
        }
    }

    /// Add a robot at `at` facing `heading`, grabbers open; returns its index.
    pub fn add_robot(&mut self, at: DVec2, heading: f64) -> usize {
        let p = &self.params;
        let (hx, hy) = (p.robot_size.0 / 2.0 / M, p.robot_size.1 / 2.0 / M);
        let body = RigidBodyBuilder::dynamic()
            .translation(v(at))
            .rotation(heading as f32)
            .can_sleep(false);
        let chassis = ColliderBuilder::cuboid(hx as f32, hy as f32)
            .mass(p.robot_mass as f32)
            .restitution(0.3)
            .friction(0.3);
        let (body, _) = self.world.insert(body, chassis);
        let arm = || {
            ColliderBuilder::cuboid((p.arm_length / 2.0 / M) as f32, 0.005)
                .mass(0.02)
                .restitution(0.2)
        };
        let arms = [
            self.world.insert_collider(arm(), Some(body)),
            self.world.insert_collider(arm(), Some(body)),
        ];
        self.robots.push(RobotBody {
            body,
            arms,
            arm: 1.0,
            holds: false,
        });
        let i = self.robots.len() - 1;
        self.place_arms(i);
        i
    }

    fn place_arms(&mut self, i: usize) {
        let p = &self.params;
        let (hx, hy) = (p.robot_size.0 / 2.0, p.robot_size.1 / 2.0);
        let r = &self.robots[i];
        let a = self.arm_closed + (ARM_OPEN - self.arm_closed) * r.arm;
        for (k, s) in [(0, 1.0), (1, -1.0)] {
            let angle = s * a;
            let dir = DVec2::new(angle.cos(), angle.sin());
            let centre = DVec2::new(hx, s * hy) + dir * (p.arm_length / 2.0);
            if let Some(c) = self.world.colliders.get_mut(r.arms[k]) {
                c.set_position_wrt_parent(Pose::new(v(centre), angle as f32));
            }
        }
    }

    /// The robots added so far.
    pub fn robots(&self) -> &[RobotBody] {
        &self.robots
    }

    /// Where robot `i` is (mm) and where it faces.
    pub fn robot_pose(&self, i: usize) -> (DVec2, f64) {
        let b = &self.world.bodies[self.robots[i].body];
        (mm(b.translation()), f64::from(b.rotation().angle()))
    }

    /// Where the ball is, mm.
    pub fn ball_at(&self) -> DVec2 {
        mm(self.world.bodies[self.ball].translation())
    }

    /// The ball's velocity, mm/s.
    pub fn ball_velocity(&self) -> DVec2 {
        mm(self.world.bodies[self.ball].linvel())
    }

    /// Put the ball at `at` with velocity `vel` (mm, mm/s), held by nobody.
    pub fn place_ball(&mut self, at: DVec2, vel: DVec2) {
        for r in &mut self.robots {
            r.holds = false;
        }
        let b = &mut self.world.bodies[self.ball];
        b.set_translation(v(at), true);
        b.set_linvel(v(vel), true);
        b.set_angvel(0.0, true);
    }

    /// Put robot `i` at `at` facing `heading`, at rest.
    pub fn place_robot(&mut self, i: usize, at: DVec2, heading: f64) {
        let b = &mut self.world.bodies[self.robots[i].body];
        b.set_position(Pose::new(v(at), heading as f32), true);
        b.set_linvel(Vector::ZERO, true);
        b.set_angvel(0.0, true);
    }

    /// Drive robot `i` this step: `sideways` mm/s to its right, `spin`
    /// rad/s counter-clockwise, and its grabber motor at `grabber` (-255
    /// closes, 255 opens).
    pub fn drive(&mut self, i: usize, sideways: f64, spin: f64, grabber: i16, dt: f64) {
        let travel = f64::from(grabber) / 255.0 * dt / self.params.arm_travel_s;
        let r = &mut self.robots[i];
        let was = r.arm;
        r.arm = (r.arm + travel).clamp(0.0, 1.0);
        if r.arm > 0.3 {
            r.holds = false;
        }
        let b = &mut self.world.bodies[r.body];
        let h = f64::from(b.rotation().angle());
        let right = DVec2::new(h.sin(), -h.cos());
        b.set_linvel(v(right * sideways), true);
        b.set_angvel(spin as f32, true);
        if r.arm != was {
            self.place_arms(i);
        }
    }

    /// The ball in robot `i`'s frame (x forward from its centre), mm.
    fn ball_in_frame(&self, i: usize) -> DVec2 {
        let (at, h) = self.robot_pose(i);
        let d = self.ball_at() - at;
        DVec2::new(
            d.x * h.cos() + d.y * h.sin(),
            -d.x * h.sin() + d.y * h.cos(),
        )
    }

    /// How far from a robot's centre, along each of its axes, the ball's
    /// centre is when the two touch (with 15 mm to spare).
    pub fn touch_reach(&self) -> DVec2 {
        let r = self.params.ball_diameter / 2.0 + 15.0;
        DVec2::new(
            self.params.robot_size.0 / 2.0,
            self.params.robot_size.1 / 2.0,
        ) + r
    }

    /// Whether robot `i` touches the ball without holding it (a push, a
    /// kick), by `touches`.
    pub fn pushes(&self, i: usize, reach: DVec2) -> bool {
        !self.robots[i].holds && self.touches(i, reach)
    }

    /// Whether the ball touches robot `i`: its chassis grown by `reach`,
    /// either grabber arm in contact with it in the last step, or the ball
    /// held between the arms.
    pub fn touches(&self, i: usize, reach: DVec2) -> bool {
        let b = self.ball_in_frame(i);
        let r = &self.robots[i];
        (b.x.abs() <= reach.x && b.y.abs() <= reach.y)
            || r.holds
            || r.arms.iter().any(|&arm| {
                self.world
                    .contact_pair(arm, self.ball_collider)
                    .is_some_and(|c| c.has_any_active_contact())
            })
    }

    /// Fire robot `i`'s kicker: a ball in front of it leaves at the kick
    /// speed along its heading. Returns whether it was kicked.
    pub fn kick(&mut self, i: usize) -> bool {
        let hx = self.params.robot_size.0 / 2.0;
        let b = self.ball_in_frame(i);
        if !(b.x >= hx - 5.0 && b.x <= hx + 150.0 && b.y.abs() < 40.0) {
            return false;
        }
        let (_, h) = self.robot_pose(i);
        let speed = DVec2::new(h.cos(), h.sin()) * self.params.kick_speed;
        let at = self.ball_at();
        self.robots[i].holds = false;
        self.place_ball(at, speed);
        true
    }

    /// Advance one step: take hold of a ball the closing arms reach (it is
    /// swept into the pocket), keep a held ball there, and integrate.
    pub fn step(&mut self) {
        let hx = self.params.robot_size.0 / 2.0;
        let r = self.params.ball_diameter / 2.0;
        for i in 0..self.robots.len() {
            // The curved arms sweep in a ball anywhere they reach ahead.
            let b = self.ball_in_frame(i);
            let reach = hx + self.params.arm_length + r / 2.0;
            let half = self.params.robot_size.1 / 2.0 - 10.0;
            let in_pocket = b.x >= hx - 10.0 && b.x <= reach && b.y.abs() < half;
            if self.robots[i].arm < 0.2 && in_pocket && !self.robots.iter().any(|o| o.holds) {
                self.robots[i].holds = true;
            }
            if self.robots[i].holds {
                let body = &self.world.bodies[self.robots[i].body];
                let (at, h) = (mm(body.translation()), f64::from(body.rotation().angle()));
                let f = DVec2::new(h.cos(), h.sin());
                let pocket = at + f * (hx + r + 3.0);
                let omega = f64::from(body.angvel());
                let lin = mm(body.linvel());
                let arm = pocket - at;
                let vel = lin + DVec2::new(-arm.y, arm.x) * omega;
                let ball = &mut self.world.bodies[self.ball];
                ball.set_translation(v(pocket), true);
                ball.set_linvel(v(vel), true);
            }
        }
        self.world.step();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn physics() -> Physics {
        Physics::new(&Pitch::built_in(0).unwrap(), &SimParams::default(), 0.005)
    }

    #[test]
    fn a_rolling_ball_slows_and_bounces_off_the_side_wall() {
        let mut p = physics();
        p.place_ball(DVec2::new(0.0, 0.0), DVec2::new(0.0, 1500.0));
        let mut max_y: f64 = 0.0;
        for _ in 0..400 {
            p.step();
            max_y = max_y.max(p.ball_at().y);
        }
        let w = Pitch::built_in(0).unwrap().spec.width / 2.0;
        assert!(
            max_y < w && max_y > w - 60.0,
            "reached {max_y}, wall at {w}"
        );
        assert!(
            p.ball_velocity().y < 0.0,
            "bounced back: {}",
            p.ball_velocity()
        );
        assert!(p.ball_velocity().length() < 1500.0 * 0.6);
    }

    #[test]
    fn a_ball_goes_into_the_goal_through_the_mouth_only() {
        let mut p = physics();
        let l = Pitch::built_in(0).unwrap().spec.length / 2.0;
        p.place_ball(DVec2::new(l - 300.0, 0.0), DVec2::new(2000.0, 0.0));
        for _ in 0..200 {
            p.step();
        }
        assert!(p.ball_at().x > l, "in the goal: {}", p.ball_at());
        let mut p = physics();
        p.place_ball(DVec2::new(l - 300.0, 400.0), DVec2::new(2000.0, 0.0));
        for _ in 0..200 {
            p.step();
        }
        assert!(p.ball_at().x < l, "off the end wall: {}", p.ball_at());
    }

    #[test]
    fn closed_arms_hold_the_ball_and_the_kicker_sends_it_off() {
        let mut p = physics();
        let i = p.add_robot(DVec2::ZERO, 0.0);
        p.place_ball(DVec2::new(90.0 + 30.0, 0.0), DVec2::ZERO);
        for _ in 0..200 {
            p.drive(i, 0.0, 0.0, -255, 0.005);
            p.step();
        }
        assert!(p.robots()[i].holds, "held after closing");
        // Spin a quarter turn: the ball comes along.
        for _ in 0..200 {
            p.drive(i, 0.0, 1.571, -30, 0.005);
            p.step();
        }
        let (_, h) = p.robot_pose(i);
        let b = p.ball_at();
        assert!((b.y.atan2(b.x) - h).abs() < 0.1, "ball {b} heading {h}");
        // Open part way and kick.
        for _ in 0..60 {
            p.drive(i, 0.0, 0.0, 255, 0.005);
            p.step();
        }
        assert!(!p.robots()[i].holds);
        assert!(p.kick(i));
        p.step();
        let vel = p.ball_velocity();
        assert!(vel.length() > 2000.0, "{vel}");
        assert!((vel.y.atan2(vel.x) - h).abs() < 0.1);
    }

    #[test]
    fn a_ball_meeting_an_open_arm_touches_the_robot() {
        // The open left arm stands out from the front corner (110, 110) to
        // about (98, 250); a ball rolling onto its middle is beyond the
        // chassis' reach (150 mm sideways) but touches the robot.
        let mut p = physics();
        let i = p.add_robot(DVec2::ZERO, 0.0);
        p.place_ball(DVec2::new(104.0, 300.0), DVec2::new(0.0, -400.0));
        let reach = p.touch_reach();
        let mut touched = false;
        for _ in 0..100 {
            p.step();
            let b = p.ball_at();
            if b.y > reach.y + 10.0 {
                touched |= p.touches(i, reach);
            }
        }
        assert!(touched, "the arm's touch counts");
        assert!(p.ball_velocity().y > 0.0, "it bounced off the arm");
    }

    #[test]
    fn the_same_inputs_give_the_same_world() {
        let run = || {
            let mut p = physics();
            let a = p.add_robot(DVec2::new(-300.0, 0.0), 0.0);
            let b = p.add_robot(DVec2::new(300.0, 50.0), 3.0);
            p.place_ball(DVec2::new(0.0, 20.0), DVec2::new(-800.0, 100.0));
            for k in 0..500 {
                p.drive(a, 200.0, 0.5, -255, 0.005);
                p.drive(b, -150.0, -0.2, 255, 0.005);
                if k == 250 {
                    p.kick(a);
                }
                p.step();
            }
            (p.ball_at(), p.robot_pose(a), p.robot_pose(b))
        };
        assert_eq!(run(), run());
    }
}
