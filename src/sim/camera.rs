//! The simulated camera: in `detections` mode the true poses plus noise,
//! dropouts and the occasional false ball; in `frames` mode rendered frames
//! through the real vision pipeline. Either is delivered after the vision
//! delay.
//!
//! Plates are reported where the camera sees them, pushed out from the
//! nadir by their height (the world model corrects that, as it does for a
//! real camera). Frames are taken at `camera_fps`; each is delivered
//! `vision_delay` later, stamped with its capture time.

use std::collections::VecDeque;

use glam::DVec2;

use super::params::SimParams;
use crate::vision::VisionError;
use crate::vision::pipeline::Pipeline;
use crate::vision::plugin::LatestFrame;
use crate::vision::render::{Drawing, DrawnRobot, Renderer};
use crate::world::{BallDetection, Detections, Pitch, PlateColor, RobotDetection, TeamColor};

/// A robot as the camera sees it: team, plate, plate centre (mm), heading.
pub type Seen = (TeamColor, PlateColor, DVec2, f64);

/// What the simulated camera hands to the control loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum CameraMode {
    /// The true poses plus noise.
    #[default]
    Detections,
    /// Frames rendered with the vision renderer and run through the real
    /// vision pipeline.
    Frames,
}

/// The renderer and pipeline of `frames` mode, and where the newest frame
/// is shared with a console, when one watches.
struct Optics {
    renderer: Renderer,
    pipeline: Pipeline,
    shared: Option<LatestFrame>,
}

/// The simulated camera.
pub struct Camera {
    optics: Option<Optics>,
    params: SimParams,
    rng: fastrand::Rng,
    next_frame: f64,
    queue: VecDeque<(f64, Detections)>,
    nadir: DVec2,
    parallax: f64,
    half: DVec2,
    /// Frames taken.
    pub frames: u64,
}

/// A standard normal draw (Box-Muller).
pub fn gauss(rng: &mut fastrand::Rng) -> f64 {
    let u = rng.f64().max(1e-12);
    let v = rng.f64();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

impl Camera {
    /// A camera over `pitch` in `mode`, drawing its noise from `seed`.
    pub fn new(
        pitch: &Pitch,
        params: &SimParams,
        mode: CameraMode,
        seed: u64,
    ) -> Result<Camera, VisionError> {
        let c = &pitch.spec.camera;
        let optics = match mode {
            CameraMode::Detections => None,
            CameraMode::Frames => Some(Optics {
                renderer: Renderer::new(pitch, None)?,
                pipeline: Pipeline::new(pitch)?,
                shared: None,
            }),
        };
        Ok(Camera {
            optics,
            params: params.clone(),
            rng: fastrand::Rng::with_seed(seed),
            next_frame: 0.0,
            queue: VecDeque::new(),
            nadir: pitch.nadir,
            parallax: c.height / (c.height - c.plate_height),
            half: DVec2::new(pitch.spec.length / 2.0, pitch.spec.width / 2.0),
            frames: 0,
        })
    }

    /// A rendered frame of the true poses through the vision pipeline.
    fn through_optics(&mut self, now: f64, ball: DVec2, robots: &[Seen]) -> Option<Detections> {
        let optics = self.optics.as_mut()?;
        let drawing = Drawing {
            ball: Some((ball, 1.0)),
            robots: robots
                .iter()
                .map(|&(team, plate, at, heading)| DrawnRobot {
                    team,
                    plate,
                    at: self.nadir + (at - self.nadir) * self.parallax,
                    heading,
                    scale: 1.0,
                })
                .collect(),
        };
        let seen = optics
            .renderer
            .render(&drawing, self.frames)
            .and_then(|frame| {
                let seen = optics.pipeline.process(&frame)?;
                if let Some(shared) = &optics.shared
                    && let Ok(mut latest) = shared.lock()
                {
                    *latest = Some((frame, seen.clone()));
                }
                Ok(seen)
            });
        match seen {
            Ok(seen) => Some(Detections {
                captured_at: now,
                ball: seen.ball,
                robots: seen.robots,
            }),
            Err(e) => {
                tracing::warn!("simulated camera: {e}");
                None
            }
        }
    }

    /// In `frames` mode, where each rendered frame and what vision saw in
    /// it are left for a console's camera view; `None` in `detections`
    /// mode, which renders nothing.
    pub fn share_frames(&mut self) -> Option<LatestFrame> {
        let optics = self.optics.as_mut()?;
        Some(
            optics
                .shared
                .get_or_insert_with(LatestFrame::default)
                .clone(),
        )
    }

    /// Whether a frame is due at `now` (s).
    pub fn due(&self, now: f64) -> bool {
        now + 1e-9 >= self.next_frame
    }

    /// Take a frame at `now` (s) if one is due.
    pub fn capture(&mut self, now: f64, ball: DVec2, robots: &[Seen]) {
        if !self.due(now) {
            return;
        }
        self.next_frame += 1.0 / self.params.camera_fps;
        self.frames += 1;
        if self.optics.is_some() {
            if let Some(d) = self.through_optics(now, ball, robots) {
                self.queue.push_back((now + self.params.vision_delay, d));
            }
            return;
        }
        let p = self.params.clone();
        let rng = &mut self.rng;
        let noisy = |at: DVec2, rng: &mut fastrand::Rng| {
            at + DVec2::new(gauss(rng), gauss(rng)) * p.position_noise
        };
        let ball = if rng.f64() < p.false_ball {
            let h = self.half;
            Some(DVec2::new(
                (rng.f64() * 2.0 - 1.0) * h.x,
                (rng.f64() * 2.0 - 1.0) * h.y,
            ))
        } else if rng.f64() < p.dropout {
            None
        } else {
            Some(noisy(ball, rng))
        };
        let mut seen = Vec::new();
        for &(team, plate, at, heading) in robots {
            if rng.f64() < p.dropout {
                continue;
            }
            let appears = self.nadir + (at - self.nadir) * self.parallax;
            seen.push(RobotDetection {
                team,
                plate,
                px: DVec2::ZERO,
                mm: noisy(appears, rng),
                heading: crate::world::geometry::wrap_angle(
                    heading + gauss(rng) * p.heading_noise.to_radians(),
                ),
            });
        }
        self.queue.push_back((
            now + p.vision_delay,
            Detections {
                captured_at: now,
                ball: ball.map(|mm| BallDetection {
                    px: DVec2::ZERO,
                    mm,
                }),
                robots: seen,
            },
        ));
    }

    /// The frames whose vision delay is over by `now`.
    pub fn deliver(&mut self, now: f64) -> Vec<Detections> {
        let mut out = Vec::new();
        while self.queue.front().is_some_and(|(at, _)| *at <= now + 1e-9) {
            if let Some((_, d)) = self.queue.pop_front() {
                out.push(d);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_come_at_the_frame_rate_after_the_delay_with_noise() {
        let pitch = Pitch::built_in(0).unwrap();
        let p = SimParams {
            dropout: 0.0,
            false_ball: 0.0,
            ..SimParams::default()
        };
        let mut cam = Camera::new(&pitch, &p, CameraMode::Detections, 7).unwrap();
        let robots = [(TeamColor::Blue, PlateColor::Green, pitch.nadir, 0.5)];
        let mut got = Vec::new();
        let mut errors = Vec::new();
        for ms in 0..1000 {
            let now = f64::from(ms) / 1000.0;
            cam.capture(now, DVec2::new(100.0, 50.0), &robots);
            for d in cam.deliver(now) {
                assert!((now - d.captured_at - 0.035).abs() < 0.0015, "{now} {d:?}");
                errors.push((d.ball.unwrap().mm - DVec2::new(100.0, 50.0)).length());
                got.push(d);
            }
        }
        assert_eq!(cam.frames, 25);
        assert_eq!(
            got.len(),
            25,
            "the last, taken at 0.96 s, is out at 0.995 s"
        );
        let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
        assert!(rms > 2.0 && rms < 7.0, "about 3 mm a coordinate: {rms}");
        // At the nadir a plate shows no parallax.
        assert!((got[0].robots[0].mm - pitch.nadir).length() < 20.0);
    }
}
