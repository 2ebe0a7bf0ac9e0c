//! Executing one low-level command: motor outputs and completion, as pure functions.
//!
//! Each loop the firmware asks [`drive`] what the outputs should be for the
//! running command given how long it has run and how far each wheel has
//! turned since it started, and whether it is finished. Time-based commands
//! finish when their time is up; STRAIT and SPIN when the odometry table says
//! the distance or angle is covered (or, as a safety net, after the
//! profile's move timeout).

use super::command::Op;
use super::hal::Wheel;
use super::profile::RobotProfile;

/// What the robot believes about its grabbers; not sensed, so moving them
/// by hand confuses it. Open at start-up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Grabbers {
    /// Open (the default position).
    #[default]
    Open,
    /// Closed.
    Closed,
}

impl Grabbers {
    /// The belief after starting `op`, which may move the grabbers.
    pub fn after(self, op: Op) -> Grabbers {
        match op {
            Op::GrabberOpen(_) => Grabbers::Open,
            Op::GrabberClose(_) | Op::GrabberForce(_) => Grabbers::Closed,
            _ => self,
        }
    }
}

/// The actuator settings for one loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Outputs {
    /// Wheel powers, in [`Wheel`] order.
    pub wheels: [i16; 4],
    /// Grabber motor power (positive opens).
    pub grabber: i16,
    /// Kicker solenoid.
    pub kicker: bool,
}

/// How far the running command has got.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Progress {
    /// Milliseconds since it started.
    pub elapsed_ms: u32,
    /// Encoder counts of each wheel since it started.
    pub deltas: [i32; 4],
}

impl Progress {
    /// The odometry input: the sum of the absolute counts of all four wheels.
    pub fn travel(&self) -> u32 {
        self.deltas.iter().map(|d| d.unsigned_abs()).sum()
    }

    /// Absolute counts of the front pair and of the back pair.
    pub fn pairs(&self) -> (u32, u32) {
        Wheel::ALL.iter().fold((0, 0), |(f, b), &w| {
            let d = self.deltas[w as usize].unsigned_abs();
            if w.is_front() { (f + d, b) } else { (f, b + d) }
        })
    }
}

/// Whether the command goes on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Still running: apply the outputs.
    Running,
    /// Finished.
    Done,
    /// A move abandoned after the profile's move timeout.
    TimedOut,
}

/// The outputs and status of `op` after `progress`.
pub fn drive(
    op: Op,
    progress: &Progress,
    profile: &RobotProfile,
    grabbers: Grabbers,
) -> (Outputs, Status) {
    let p = &profile.powers;
    let timed = |t: u16| {
        if progress.elapsed_ms >= u32::from(t) {
            Status::Done
        } else {
            Status::Running
        }
    };
    let off = Outputs::default();
    match op {
        Op::Nop => (off, Status::Done),
        Op::Wait(t) => (off, timed(t)),
        Op::Kick(t) => (
            Outputs {
                kicker: true,
                ..off
            },
            timed(t),
        ),
        Op::GrabberOpen(t) => (
            Outputs {
                grabber: p.grabber_open,
                ..off
            },
            timed(t),
        ),
        Op::GrabberClose(t) => (
            Outputs {
                grabber: -p.grabber_close,
                ..off
            },
            timed(t),
        ),
        Op::GrabberForce(t) => (
            Outputs {
                grabber: -p.grabber_force,
                ..off
            },
            timed(t),
        ),
        Op::Brake(t) => (
            Outputs {
                wheels: hold(progress, profile),
                ..off
            },
            timed(t),
        ),
        Op::Strait(mm) => {
            let covered = profile.distance.value(progress.travel());
            let status = moving(covered, f32::from(mm).abs(), progress, profile);
            (
                moving_outputs(mm.signum(), mm.signum(), progress, profile, grabbers),
                status,
            )
        }
        Op::Spin(arcmin) | Op::HoldSpin(arcmin) => {
            let covered = profile.rotation.value(progress.travel());
            let status = moving(covered, f32::from(arcmin).abs(), progress, profile);
            // Clockwise: the front pair pushes right, the back pair left.
            let mut out = moving_outputs(
                arcmin.signum(),
                -arcmin.signum(),
                progress,
                profile,
                grabbers,
            );
            if let Op::HoldSpin(_) = op {
                // The grabber motor closes on the ball, not the light hold.
                out.grabber = -p.grabber_close;
            }
            (out, status)
        }
        Op::SpdSet(_) => (off, Status::Done),
        Op::Arc { distance, radius } => {
            let covered = profile.distance.value(progress.travel());
            let status = moving(covered, f32::from(distance).abs(), progress, profile);
            let (front, back) = arc_ratio(radius);
            let dir = distance.signum();
            let hold = match grabbers {
                Grabbers::Open => p.grabber_hold,
                Grabbers::Closed => -p.grabber_hold,
            };
            let power = |share: f32| dir * libm::roundf(f32::from(p.drive) * share) as i16;
            (
                Outputs {
                    wheels: [power(front), power(front), power(back), power(back)],
                    grabber: hold,
                    kicker: false,
                },
                status,
            )
        }
    }
}

/// Half the distance between the wheel pairs of the 2016 robot, mm: the
/// final firmware's ARC powers the pairs in the ratio `(r - 65) : (r + 65)`.
pub const ARC_HALF_TRACK_MM: f32 = 65.0;

/// The shares of full power of the front and back pairs on an arc of
/// `radius` mm (counter-clockwise positive): the larger is 1, the ratio
/// `(r - 65) : (r + 65)`; straight (1 : 1) for `|r| <= 65`.
pub fn arc_ratio(radius: i16) -> (f32, f32) {
    let r = f32::from(radius);
    if r.abs() <= ARC_HALF_TRACK_MM {
        return (1.0, 1.0);
    }
    // Beyond the half track both have the sign of r: the ratio is positive.
    let (front, back) = ((r - ARC_HALF_TRACK_MM).abs(), (r + ARC_HALF_TRACK_MM).abs());
    let big = front.max(back);
    (front / big, back / big)
}

fn moving(covered: f32, target: f32, progress: &Progress, profile: &RobotProfile) -> Status {
    if covered >= target {
        Status::Done
    } else if progress.elapsed_ms >= profile.move_timeout {
        Status::TimedOut
    } else {
        Status::Running
    }
}

/// Wheel powers for a move: the front pair in direction `front`, the back
/// pair in `back`, the leading pair throttled; the grabbers held.
fn moving_outputs(
    front: i16,
    back: i16,
    progress: &Progress,
    profile: &RobotProfile,
    grabbers: Grabbers,
) -> Outputs {
    let full = profile.powers.drive;
    let (f, b) = progress.pairs();
    let front_power = profile.correction.power(f.saturating_sub(b), full);
    let back_power = profile.correction.power(b.saturating_sub(f), full);
    let hold = profile.powers.grabber_hold;
    Outputs {
        wheels: [
            front * front_power,
            front * front_power,
            back * back_power,
            back * back_power,
        ],
        grabber: match grabbers {
            Grabbers::Open => hold,
            Grabbers::Closed => -hold,
        },
        kicker: false,
    }
}

/// BRAKE: each wheel more than the allowed counts off its position is
/// driven back towards it.
fn hold(progress: &Progress, profile: &RobotProfile) -> [i16; 4] {
    let limit = i64::from(profile.brake_hold_counts);
    progress.deltas.map(|d| {
        if i64::from(d).abs() > limit {
            -(d.signum() as i16) * profile.powers.brake_hold
        } else {
            0
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(elapsed_ms: u32, deltas: [i32; 4]) -> Progress {
        Progress { elapsed_ms, deltas }
    }

    fn run(op: Op, progress: Progress) -> (Outputs, Status) {
        drive(op, &progress, &RobotProfile::default(), Grabbers::Open)
    }

    #[test]
    fn timed_commands_end_on_time() {
        assert_eq!(run(Op::Wait(100), at(99, [0; 4])).1, Status::Running);
        assert_eq!(run(Op::Wait(100), at(100, [0; 4])).1, Status::Done);
        let (out, status) = run(Op::Kick(50), at(10, [0; 4]));
        assert!(out.kicker);
        assert_eq!(status, Status::Running);
        assert_eq!(run(Op::GrabberOpen(10), at(0, [0; 4])).0.grabber, 255);
        assert_eq!(run(Op::GrabberClose(10), at(0, [0; 4])).0.grabber, -50);
        assert_eq!(run(Op::GrabberForce(10), at(0, [0; 4])).0.grabber, -255);
        assert_eq!(run(Op::Nop, at(0, [0; 4])).1, Status::Done);
    }

    #[test]
    fn strait_ends_when_the_table_says_so() {
        // 100 mm is 100 counts of travel: 25 a wheel.
        assert_eq!(
            run(Op::Strait(100), at(500, [24, 25, 25, 25])).1,
            Status::Running
        );
        assert_eq!(
            run(Op::Strait(100), at(500, [25, 25, 25, 25])).1,
            Status::Done
        );
        assert_eq!(
            run(Op::Strait(-100), at(500, [-25, -25, -25, -25])).1,
            Status::Done
        );
        assert_eq!(run(Op::Strait(100), at(6000, [0; 4])).1, Status::TimedOut);
        assert_eq!(run(Op::Strait(0), at(0, [0; 4])).1, Status::Done);
    }

    #[test]
    fn spin_ends_on_the_rotation_table() {
        // 90 degrees = 5400 arc-minutes: between (120, 2700) and (450, 10800).
        let (out, status) = run(Op::Spin(5400), at(10, [56, 56, -56, -56]));
        assert_eq!(status, Status::Running);
        assert_eq!(out.wheels, [255, 255, -255, -255]);
        assert_eq!(
            run(Op::Spin(5400), at(10, [58, 58, -58, -58])).1,
            Status::Done
        );
        let (out, _) = run(Op::Spin(-5400), at(10, [0; 4]));
        assert_eq!(out.wheels, [-255, -255, 255, 255]);
    }

    #[test]
    fn the_leading_pair_is_throttled() {
        let (out, _) = run(Op::Strait(500), at(10, [10, 10, 10, 10]));
        assert_eq!(out.wheels, [255; 4]);
        let (out, _) = run(Op::Strait(500), at(10, [11, 10, 10, 10]));
        assert_eq!(out.wheels, [230, 230, 255, 255]);
        let (out, _) = run(Op::Strait(-500), at(10, [-10, -10, -12, -11]));
        assert_eq!(out.wheels, [-255, -255, -204, -204]);
        let (out, _) = run(Op::Strait(500), at(10, [20, 20, 10, 10]));
        assert_eq!(out.wheels, [127, 127, 255, 255]);
        let mut profile = RobotProfile::default();
        profile.correction.enabled = false;
        let (out, _) = drive(
            Op::Strait(500),
            &at(10, [20, 20, 10, 10]),
            &profile,
            Grabbers::Open,
        );
        assert_eq!(out.wheels, [255; 4]);
    }

    #[test]
    fn grabbers_are_held_while_moving() {
        let p = RobotProfile::default();
        let open = drive(Op::Strait(50), &at(0, [0; 4]), &p, Grabbers::Open).0;
        let closed = drive(Op::Spin(500), &at(0, [0; 4]), &p, Grabbers::Closed).0;
        assert_eq!((open.grabber, closed.grabber), (30, -30));
        assert_eq!(run(Op::Wait(10), at(0, [0; 4])).0.grabber, 0);
    }

    #[test]
    fn the_extension_commands_drive_as_the_final_firmware() {
        // HOLD_SPIN turns as SPIN does, closing on the ball.
        let (out, status) = run(Op::HoldSpin(5400), at(10, [56, 56, -56, -56]));
        assert_eq!((out.wheels, out.grabber), ([255, 255, -255, -255], -50));
        assert_eq!(status, Status::Running);
        assert_eq!(run(Op::SpdSet(10), at(0, [0; 4])).1, Status::Done);
        // ARC r = 195: (130 : 260), the back pair at full power.
        let (out, _) = run(
            Op::Arc {
                distance: 300,
                radius: 195,
            },
            at(10, [0; 4]),
        );
        assert_eq!(out.wheels, [128, 128, 255, 255]);
        let (out, _) = run(
            Op::Arc {
                distance: -300,
                radius: -195,
            },
            at(10, [0; 4]),
        );
        assert_eq!(out.wheels, [-255, -255, -128, -128]);
        assert_eq!(arc_ratio(65), (1.0, 1.0));
        assert_eq!(arc_ratio(-30), (1.0, 1.0));
        // Ends on the distance table, as STRAIT does.
        let arc = Op::Arc {
            distance: 100,
            radius: 400,
        };
        assert_eq!(run(arc, at(500, [25, 25, 25, 25])).1, Status::Done);
        assert_eq!(run(arc, at(500, [20, 20, 25, 25])).1, Status::Running);
    }

    #[test]
    fn brake_drives_drifting_wheels_back() {
        let (out, _) = run(Op::Brake(100), at(5, [3, -3, 4, -9]));
        assert_eq!(out.wheels, [0, 0, -100, 100]);
    }

    #[test]
    fn grabber_belief_follows_grabber_commands() {
        let g = Grabbers::default();
        assert_eq!(g, Grabbers::Open);
        assert_eq!(g.after(Op::GrabberClose(1)), Grabbers::Closed);
        assert_eq!(Grabbers::Closed.after(Op::Strait(5)), Grabbers::Closed);
        assert_eq!(Grabbers::Closed.after(Op::GrabberOpen(5)), Grabbers::Open);
    }
}
