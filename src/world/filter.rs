//! Smoothing filters: constant-velocity Kalman filters, headings, the jump gate, tracks.
//!
//! A [`Track`] follows one object: detections pass the jump gate (a
//! detection implying an impossible speed is held as a candidate and only
//! accepted once it persists), then update a constant-velocity Kalman filter
//! for position (and one for heading, with wrap-around, beside a second one
//! for a robot that is not turning: [`StillHeading`], both told the
//! camera's own heading scatter: [`Scatter`]). Between detections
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

    /// Correct an angle filter with the measured angle `angle`: the
    /// innovation and the state wrapped into (-pi, pi].
    pub fn correct_angle(&mut self, angle: f64, noise: Noise) {
        self.correct(wrap_angle(angle - self.x), noise);
        self.x = wrap_angle(self.x);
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
    /// A second heading filter for a robot that is not turning; none: the
    /// one filter throughout.
    #[serde(default)]
    pub still_heading: Option<StillHeading>,
    /// A detection implying more than this speed (mm/s) is a jump.
    pub max_speed: f64,
    /// Consistent detections after which a jump is accepted.
    pub confirm: u32,
    /// Seconds without a detection after which the track is stale.
    pub stale_after: f64,
    /// Seconds without a detection after which it is lost.
    pub lost_after: f64,
}

/// The heading of a robot that is not turning, from a filter that
/// expects no turn: a sliding robot keeps its heading, and a filter quick
/// enough to follow a spin passes the camera's noise on (and, predicted
/// ahead, its rate's noise too). While the quick filter's rate is under
/// `turning` and the two agree within `agree`, the heading is this
/// filter's; otherwise it starts again from the quick one's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StillHeading {
    /// Spectral density of the unmodelled turning ((rad/s^2)^2 s): small.
    pub process: f64,
    /// Above this rate (rad/s) the robot is turning.
    pub turning: f64,
    /// The filters disagree beyond this (radians).
    pub agree: f64,
    /// Measure the camera's heading scatter while the robot is not
    /// turning, and tell both filters that instead of `heading.measurement`;
    /// none: the figure in the file throughout.
    #[serde(default)]
    pub scatter: Option<Scatter>,
}

/// The heading's measurement noise learnt from the camera: the mean square
/// of the still filter's innovations (a robot that is not turning has the
/// same heading frame to frame, so what differs is the camera's scatter),
/// averaged over `window` seconds, times `times`, and never below the
/// file's `heading.measurement`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scatter {
    /// The measurement figure is this many times the innovations' root mean square.
    pub times: f64,
    /// Seconds the mean square is averaged over (exponentially).
    pub window: f64,
}

/// The innovations' mean square after one more `innovation` at `t`,
/// starting from the file's measurement figure.
fn learn_scatter(
    was: Option<(f64, f64)>,
    t: f64,
    innovation: f64,
    scatter: Scatter,
    params: &TrackParams,
) -> (f64, f64) {
    let (ms, since) = was.unwrap_or_else(|| {
        let r = params.heading.measurement / scatter.times;
        (r * r, t)
    });
    let weight = 1.0 - (-(t - since).max(0.0) / scatter.window).exp();
    (ms + weight * (innovation * innovation - ms), t)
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
    /// The heading while not turning ([`StillHeading`]).
    still: Option<Cv1>,
    /// Time of the state in `axes` and `heading`.
    t: f64,
    last_seen: Option<f64>,
    candidate: Option<Candidate>,
    /// The still filter's innovations' mean square (rad^2) and when it
    /// was last fed ([`Scatter`]); kept across resets, as it is the camera's.
    scatter: Option<(f64, f64)>,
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
            let noise = self.heading_noise(params);
            match self.heading.as_mut() {
                Some(f) => f.correct_angle(h, noise),
                None => self.heading = Some(Cv1::new(h, noise)),
            }
            self.still_heading(t, h, params, noise);
        }
        self.last_seen = Some(t);
        Observed::Accepted
    }

    /// The heading's measurement noise: the file's, or the one learnt
    /// from the camera ([`Scatter`]).
    fn heading_noise(&self, params: &TrackParams) -> Noise {
        let times = params
            .still_heading
            .and_then(|s| s.scatter)
            .map(|s| s.times);
        match (times, self.scatter) {
            (Some(times), Some((ms, _))) => Noise {
                measurement: (times * ms.sqrt()).max(params.heading.measurement),
                ..params.heading
            },
            _ => params.heading,
        }
    }

    /// The still filter after a heading `h` seen at `t` (the quick one
    /// already has it).
    fn still_heading(&mut self, t: f64, h: f64, params: &TrackParams, noise: Noise) {
        let (Some(still), Some(quick)) = (params.still_heading, self.heading) else {
            self.still = None;
            return;
        };
        let turning = quick.v.abs() > still.turning;
        match self.still.as_mut() {
            Some(f) if !turning && wrap_angle(f.x - quick.x).abs() <= still.agree => {
                let innovation = wrap_angle(h - f.x);
                f.correct_angle(h, noise);
                // No turn expected: its rate stays nil.
                f.v = 0.0;
                if let Some(s) = still.scatter {
                    self.scatter = Some(learn_scatter(self.scatter, t, innovation, s, params));
                }
            }
            _ => self.still = (!turning).then(|| Cv1::new(quick.x, noise)),
        }
    }

    fn reset(&mut self, t: f64, at: DVec2, heading: Option<f64>, params: &TrackParams) {
        self.axes = Some([
            Cv1::new(at.x, params.position),
            Cv1::new(at.y, params.position),
        ]);
        let noise = self.heading_noise(params);
        self.heading = heading.map(|h| Cv1::new(wrap_angle(h), noise));
        self.still = None;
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
        if let (Some(f), Some(still)) = (self.still.as_mut(), params.still_heading) {
            let noise = Noise {
                process: still.process,
                ..params.heading
            };
            f.predict(dt, noise);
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

    /// Heading predicted to time `t`, in (-pi, pi]: the still filter's
    /// while the robot is not turning.
    pub fn heading(&self, t: f64) -> Option<f64> {
        let quick = self.heading?;
        Some(match self.still {
            Some(still) => still.x,
            None => wrap_angle(quick.ahead(t - self.t)),
        })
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
            still_heading: None,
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

    /// `frames` headings 0.04 s apart from `truth`, each with up to
    /// `noise` rad of seeded noise; the track's error (rad) after each.
    fn errors(p: &TrackParams, frames: u32, noise: f64, truth: impl Fn(f64) -> f64) -> Vec<f64> {
        let mut rng = fastrand::Rng::with_seed(7);
        let mut track = Track::default();
        (0..frames)
            .map(|i| {
                let t = f64::from(i) * 0.04;
                let seen = truth(t) + (rng.f64() * 2.0 - 1.0) * noise;
                track.observe(t, DVec2::ZERO, Some(wrap_angle(seen)), p);
                wrap_angle(track.heading(t).unwrap() - truth(t)).abs()
            })
            .collect()
    }

    fn still() -> TrackParams {
        TrackParams {
            still_heading: Some(StillHeading {
                process: 0.1,
                turning: 1.0,
                agree: 0.1,
                scatter: None,
            }),
            ..params()
        }
    }

    fn mean(v: &[f64]) -> f64 {
        v.iter().sum::<f64>() / v.len() as f64
    }

    #[test]
    fn a_robot_that_does_not_turn_keeps_a_steady_heading() {
        let truth = |_| 0.7;
        let quick = errors(&params(), 100, 0.06, truth);
        let steady = errors(&still(), 100, 0.06, truth);
        // After the first second, the still filter's error is a fraction of
        // the quick one's.
        let (q, s) = (mean(&quick[25..]), mean(&steady[25..]));
        assert!(s < 0.5 * q, "still {s} against quick {q}");
        assert!(s < 0.015, "{s}");
    }

    #[test]
    fn a_spin_is_followed_as_quickly_as_without_the_still_filter() {
        // Still for a second, a spin at 3 rad/s for a second, still again.
        let truth = |t: f64| 3.0 * (t - 1.0).clamp(0.0, 1.0);
        let quick = errors(&params(), 100, 0.03, truth);
        let steady = errors(&still(), 100, 0.03, truth);
        // During the spin, and from 0.3 s after it, the same or better.
        for (name, range) in [("spinning", 30..50), ("after", 58..100)] {
            let (q, s) = (mean(&quick[range.clone()]), mean(&steady[range]));
            assert!(s <= q + 0.005, "{name}: still {s} against quick {q}");
        }
        assert!(
            steady[60..].iter().all(|e| *e < 0.05),
            "{:?}",
            &steady[60..]
        );
    }

    fn learning(times: f64) -> TrackParams {
        let mut p = still();
        if let Some(s) = p.still_heading.as_mut() {
            s.scatter = Some(Scatter { times, window: 5.0 });
        }
        p
    }

    /// The heading's measurement figure after `frames` headings of a robot
    /// that does not turn, each with up to `noise` rad of seeded noise.
    fn learnt(p: &TrackParams, frames: u32, noise: f64) -> f64 {
        let mut rng = fastrand::Rng::with_seed(3);
        let mut track = Track::default();
        for i in 0..frames {
            let seen = 0.7 + (rng.f64() * 2.0 - 1.0) * noise;
            track.observe(f64::from(i) * 0.04, DVec2::ZERO, Some(seen), p);
        }
        track.heading_noise(p).measurement
    }

    #[test]
    fn the_camera_s_heading_scatter_is_learnt_while_the_robot_does_not_turn() {
        // Uniform noise of +-0.2 rad has a standard deviation of 0.115 rad;
        // 20 s of it, averaged over 5 s, give about twice that with `times` 2.
        let m = learnt(&learning(2.0), 500, 0.2);
        assert!((m - 0.23).abs() < 0.04, "{m}");
        // A quieter camera than the file's figure leaves the figure.
        assert_eq!(learnt(&learning(2.0), 500, 0.01), 0.05);
        // Without `scatter`, the file's figure throughout.
        assert_eq!(learnt(&still(), 500, 0.2), 0.05);
    }

    #[test]
    fn with_a_noisy_camera_the_learnt_figure_steadies_the_heading() {
        let truth = |_| 0.7;
        let fixed = errors(&still(), 500, 0.2, truth);
        let learnt = errors(&learning(2.0), 500, 0.2, truth);
        let (f, l) = (mean(&fixed[250..]), mean(&learnt[250..]));
        assert!(l < 0.8 * f, "learnt {l} against fixed {f}");
    }
}
