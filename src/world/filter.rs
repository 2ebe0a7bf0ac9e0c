//! Smoothing filters: constant-velocity Kalman filters, headings, the jump gate, tracks.
//!
//! A [`Track`] follows one object: detections pass the jump gate (a
//! detection implying an impossible speed is held as a candidate and only
//! accepted once it persists), then update a constant-velocity Kalman filter
//! for position (and one for heading, with wrap-around). Between detections
//! the state is predicted; it is marked stale, then lost, when detections
//! stop. Times are seconds on the bevy `Time` clock.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::geometry::wrap_angle;

/// Noise figures of one constant-velocity filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    /// Spectral density of the unmodelled acceleration (units/s^2)^2 s.
    pub process: f64,
    /// Standard deviation of one measurement (units).
    pub measurement: f64,
}

/// Innovations beyond this many standard deviations reset the velocity's uncertainty.
pub const MANEUVER: f64 = 4.0;

/// The velocity variance a filter starts from, and returns to on a maneuver
/// ((units/s)^2: 1000 units/s of standard deviation).
pub const VELOCITY_RESET: f64 = 1e6;

/// A constant-velocity Kalman filter of one coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cv1 {
    /// Position.
    pub x: f64,
    /// Velocity.
    pub v: f64,
    /// Covariance [[pp, pv], [pv, vv]].
    p: [f64; 3],
}

impl Cv1 {
    /// Start at `x` with unknown velocity.
    pub fn new(x: f64, noise: Noise) -> Cv1 {
        let r = noise.measurement * noise.measurement;
        Cv1 {
            x,
            v: 0.0,
            p: [r, 0.0, VELOCITY_RESET],
        }
    }

    /// Predict `dt` seconds ahead.
    pub fn predict(&mut self, dt: f64, noise: Noise) {
        if dt <= 0.0 {
            return;
        }
        let [pp, pv, vv] = self.p;
        let q = noise.process;
        self.x += self.v * dt;
        self.p = [
            pp + 2.0 * dt * pv + dt * dt * vv + q * dt.powi(3) / 3.0,
            pv + dt * vv + q * dt * dt / 2.0,
            vv + q * dt,
        ];
    }

    /// Correct with a measurement whose difference from the prediction is
    /// `innovation` (for angles, already wrapped).
    ///
    /// An innovation beyond [`MANEUVER`] standard deviations means the
    /// motion changed (a kick, a robot starting): the velocity is made
    /// uncertain again so the filter follows at once, while staying smooth
    /// for constant motion.
    pub fn correct(&mut self, innovation: f64, noise: Noise) {
        let r = noise.measurement * noise.measurement;
        if innovation * innovation > MANEUVER * MANEUVER * (self.p[0] + r) {
            self.p = [self.p[0] + r, 0.0, self.p[2].max(VELOCITY_RESET)];
        }
        let [pp, pv, vv] = self.p;
        let s = pp + r;
        let (kx, kv) = (pp / s, pv / s);
        self.x += kx * innovation;
        self.v += kv * innovation;
        self.p = [(1.0 - kx) * pp, (1.0 - kx) * pv, vv - kv * pv];
    }

    /// The state `dt` seconds ahead, without changing the filter.
    pub fn ahead(&self, dt: f64) -> f64 {
        self.x + self.v * dt.max(0.0)
    }
}

/// Figures of the smoothing, from the world parameters file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackParams {
    /// Position noise (mm).
    pub position: Noise,
    /// Heading noise (radians); unused for the ball.
    pub heading: Noise,
    /// A detection implying more than this speed (mm/s) is a jump.
    pub max_speed: f64,
    /// Consistent detections after which a jump is accepted.
    pub confirm: u32,
    /// Seconds without a detection after which the track is stale.
    pub stale_after: f64,
    /// Seconds without a detection after which it is lost.
    pub lost_after: f64,
}

/// How current a track is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Freshness {
    /// Never seen.
    #[default]
    Unseen,
    /// Seen recently.
    Fresh,
    /// Not seen for a while: predicted.
    Stale,
    /// Not seen for long: do not trust it.
    Lost,
}

/// What a detection did to a track.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observed {
    /// It updated the estimate.
    Accepted,
    /// It implied an impossible speed and is held as a candidate.
    Held,
    /// A held jump persisted and became the estimate.
    Jumped,
    /// It was older than the last one and was ignored.
    Old,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Candidate {
    at: DVec2,
    t: f64,
    count: u32,
}

/// One tracked object.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Track {
    axes: Option<[Cv1; 2]>,
    heading: Option<Cv1>,
    /// Time of the state in `axes` and `heading`.
    t: f64,
    last_seen: Option<f64>,
    candidate: Option<Candidate>,
}

impl Track {
    /// Feed a detection taken at time `t`.
    pub fn observe(
        &mut self,
        t: f64,
        at: DVec2,
        heading: Option<f64>,
        params: &TrackParams,
    ) -> Observed {
        let Some(axes) = self.axes else {
            self.reset(t, at, heading, params);
            return Observed::Accepted;
        };
        if t < self.t {
            return Observed::Old;
        }
        let dt = t - self.t;
        let predicted = DVec2::new(axes[0].ahead(dt), axes[1].ahead(dt));
        let since = (t - self.last_seen.unwrap_or(t)).max(1e-3);
        let plausible = (at - predicted).length()
            <= params.max_speed * since.max(dt) + 3.0 * params.position.measurement;
        if !plausible {
            let c = match self.candidate {
                Some(c)
                    if (at - c.at).length()
                        <= params.max_speed * (t - c.t).max(1e-3)
                            + 3.0 * params.position.measurement =>
                {
                    Candidate {
                        at,
                        t,
                        count: c.count + 1,
                    }
                }
                _ => Candidate { at, t, count: 1 },
            };
            if c.count >= params.confirm {
                self.reset(t, at, heading, params);
                return Observed::Jumped;
            }
            self.candidate = Some(c);
            return Observed::Held;
        }
        self.candidate = None;
        self.advance(t, params);
        if let Some(axes) = self.axes.as_mut() {
            for (axis, z) in axes.iter_mut().zip([at.x, at.y]) {
                let innovation = z - axis.x;
                axis.correct(innovation, params.position);
            }
        }
        if let Some(h) = heading {
            match self.heading.as_mut() {
                Some(f) => {
                    f.correct(wrap_angle(h - f.x), params.heading);
                    f.x = wrap_angle(f.x);
                }
                None => self.heading = Some(Cv1::new(h, params.heading)),
            }
        }
        self.last_seen = Some(t);
        Observed::Accepted
    }

    fn reset(&mut self, t: f64, at: DVec2, heading: Option<f64>, params: &TrackParams) {
        self.axes = Some([
            Cv1::new(at.x, params.position),
            Cv1::new(at.y, params.position),
        ]);
        self.heading = heading.map(|h| Cv1::new(wrap_angle(h), params.heading));
        self.t = t;
        self.last_seen = Some(t);
        self.candidate = None;
    }

    fn advance(&mut self, t: f64, params: &TrackParams) {
        let dt = t - self.t;
        if let Some(axes) = self.axes.as_mut() {
            for axis in axes {
                axis.predict(dt, params.position);
            }
        }
        if let Some(h) = self.heading.as_mut() {
            h.predict(dt, params.heading);
            h.x = wrap_angle(h.x);
        }
        self.t = t;
    }

    /// Position and velocity predicted to time `t`.
    pub fn position(&self, t: f64) -> Option<(DVec2, DVec2)> {
        let axes = self.axes?;
        let dt = t - self.t;
        Some((
            DVec2::new(axes[0].ahead(dt), axes[1].ahead(dt)),
            DVec2::new(axes[0].v, axes[1].v),
        ))
    }

    /// Heading predicted to time `t`, in (-pi, pi].
    pub fn heading(&self, t: f64) -> Option<f64> {
        self.heading.map(|h| wrap_angle(h.ahead(t - self.t)))
    }

    /// How current the track is at time `now`.
    pub fn freshness(&self, now: f64, params: &TrackParams) -> Freshness {
        match self.last_seen {
            None => Freshness::Unseen,
            Some(seen) if now - seen >= params.lost_after => Freshness::Lost,
            Some(seen) if now - seen >= params.stale_after => Freshness::Stale,
            Some(_) => Freshness::Fresh,
        }
    }

    /// When the object was last seen.
    pub fn last_seen(&self) -> Option<f64> {
        self.last_seen
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> TrackParams {
        TrackParams {
            position: Noise {
                process: 1.0e6,
                measurement: 5.0,
            },
            heading: Noise {
                process: 10.0,
                measurement: 0.05,
            },
            max_speed: 3000.0,
            confirm: 3,
            stale_after: 0.3,
            lost_after: 2.0,
        }
    }

    #[test]
    fn a_jump_is_held_then_accepted_when_it_persists() {
        let p = params();
        let mut t = Track::default();
        for i in 0..10 {
            assert_eq!(
                t.observe(f64::from(i) * 0.04, DVec2::ZERO, None, &p),
                Observed::Accepted
            );
        }
        let far = DVec2::new(2000.0, 0.0);
        assert_eq!(t.observe(0.40, far, None, &p), Observed::Held);
        assert!(
            t.position(0.40).unwrap().0.length() < 1.0,
            "the estimate stays"
        );
        assert_eq!(t.observe(0.44, far, None, &p), Observed::Held);
        assert_eq!(t.observe(0.48, far, None, &p), Observed::Jumped);
        assert!((t.position(0.48).unwrap().0 - far).length() < 1e-9);
    }

    #[test]
    fn a_single_sporadic_detection_is_forgotten() {
        let p = params();
        let mut t = Track::default();
        for i in 0..5 {
            t.observe(f64::from(i) * 0.04, DVec2::ZERO, None, &p);
        }
        assert_eq!(
            t.observe(0.20, DVec2::new(0.0, 1500.0), None, &p),
            Observed::Held
        );
        assert_eq!(
            t.observe(0.24, DVec2::new(1.0, 0.0), None, &p),
            Observed::Accepted
        );
        assert_eq!(
            t.observe(0.28, DVec2::new(0.0, 1500.0), None, &p),
            Observed::Held,
            "the chain restarts"
        );
    }

    #[test]
    fn velocity_of_a_constant_motion_is_learnt() {
        let p = params();
        let mut t = Track::default();
        for i in 0..25 {
            let s = f64::from(i) * 0.04;
            t.observe(s, DVec2::new(500.0 * s, -200.0 * s), None, &p);
        }
        let (_, v) = t.position(0.96).unwrap();
        assert!((v - DVec2::new(500.0, -200.0)).length() < 5.0, "{v}");
    }

    #[test]
    fn headings_wrap_through_plus_minus_pi() {
        let p = params();
        let mut t = Track::default();
        let mut a = 3.0f64;
        for i in 0..20 {
            t.observe(f64::from(i) * 0.04, DVec2::ZERO, Some(wrap_angle(a)), &p);
            a += 0.02;
        }
        let h = t.heading(0.76).unwrap();
        // 3.0 + 19 * 0.02 = 3.38 rad, which is -2.903 after wrapping.
        assert!((wrap_angle(h - 3.38)).abs() < 0.03, "{h}");
        assert!(h > -std::f64::consts::PI && h <= std::f64::consts::PI);
    }

    #[test]
    fn freshness_follows_the_last_detection() {
        let p = params();
        let mut t = Track::default();
        assert_eq!(t.freshness(0.0, &p), Freshness::Unseen);
        t.observe(1.0, DVec2::ZERO, None, &p);
        assert_eq!(t.freshness(1.29, &p), Freshness::Fresh);
        assert_eq!(t.freshness(1.30, &p), Freshness::Stale);
        assert_eq!(t.freshness(3.0, &p), Freshness::Lost);
        assert_eq!(t.observe(0.5, DVec2::ZERO, None, &p), Observed::Old);
    }
}
