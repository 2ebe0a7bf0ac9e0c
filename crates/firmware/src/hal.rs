//! The hardware the firmware drives, behind one trait.
//!
//! Four wheel motors, the grabber motor, the kicker solenoid, the four wheel
//! encoders and a millisecond clock: nothing else of the robot is touched by
//! the firmware. The simulator implements [`Hal`] with a physical body,
//! `crab robot` with a kinematic one, tests with whatever they need.

/// The wheels, in the order of every `[_; 4]` array of powers and counts.
///
/// All four wheels roll along the robot's right axis (the crab moves
/// sideways); the front pair sits ahead of the centre, the back pair behind
/// it, so driving the pairs against each other spins the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wheel {
    /// Front left.
    FrontLeft = 0,
    /// Front right.
    FrontRight = 1,
    /// Back left.
    BackLeft = 2,
    /// Back right.
    BackRight = 3,
}

impl Wheel {
    /// Every wheel, in array order.
    pub const ALL: [Wheel; 4] = [
        Wheel::FrontLeft,
        Wheel::FrontRight,
        Wheel::BackLeft,
        Wheel::BackRight,
    ];

    /// Whether the wheel belongs to the front pair.
    pub const fn is_front(self) -> bool {
        matches!(self, Wheel::FrontLeft | Wheel::FrontRight)
    }
}

/// The largest motor power; powers run from `-MAX_POWER` to `MAX_POWER`.
pub const MAX_POWER: i16 = 255;

/// The robot's hardware.
///
/// Signs: a positive wheel power pushes the robot to its right and makes
/// that wheel's encoder count up; a positive grabber power opens the
/// grabbers, a negative one closes them.
pub trait Hal {
    /// Milliseconds since start-up; wraps around like the Arduino's `millis()`.
    fn now_ms(&self) -> u32;
    /// The encoder counts of the four wheels.
    fn encoders(&self) -> [i32; 4];
    /// Set the four wheel motor powers.
    fn set_wheels(&mut self, powers: [i16; 4]);
    /// Set the grabber motor power.
    fn set_grabber(&mut self, power: i16);
    /// Switch the kicker solenoid on or off.
    fn set_kicker(&mut self, on: bool);
}
