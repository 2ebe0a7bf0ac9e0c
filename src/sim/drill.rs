//! Drills: shots at our goal for the defender to block, and balls placed
//! at random for it to grab. Each is a match with only our defender on the
//! pitch, no referee, the game in normal play, and the drill moving the ball.

use glam::DVec2;

use super::game::{Match, MatchConfig};
use crate::vision::VisionError;
use crate::world::{GameState, Side};

/// The shots drill's figures.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct ShotsReport {
    /// Shots fired.
    pub shots: u32,
    /// Shots that did not go in.
    pub blocked: u32,
    /// Shots the defender touched.
    pub touched: u32,
}

/// The grab drill's figures.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct GrabReport {
    /// Balls placed.
    pub trials: u32,
    /// Balls grabbed within the time allowed.
    pub grabbed: u32,
    /// Seconds from placing to holding, of each grab.
    pub times: Vec<f64>,
    /// Millimetres from the defender's centre to each ball as it was placed.
    pub distances: Vec<f64>,
}

/// Seconds a grab may take.
pub const GRAB_TIMEOUT: f64 = 30.0;

/// The goal of the plan a drill plays for our defender: `GetBall` for the
/// grab drill, `Defend` for the shots drill.
pub fn drill_goal(grab: bool) -> &'static str {
    if grab { "GetBall" } else { "Defend" }
}

/// The plan a drill plays: `plan`'s own goals, our defender given the
/// drill's goal throughout (releasing a held ball in the grab drill, so it
/// can repeat); robot 1's role is redefined, and the other robot does not
/// play. Any plan with that goal can be
/// drilled, the 2016 baseline as well as the game. `overrides` replace
/// params of the plan, as `crab sim --sweep` does (the caller checks
/// their names and units).
pub fn drill_plan(
    plan: &std::path::Path,
    compiled: &crate::plan::Plan,
    grab: bool,
    overrides: &[(String, crate::plan::spec::Quantity)],
) -> Result<crate::plan::Plan, String> {
    let goal = drill_goal(grab);
    let role = compiled
        .role_of(crate::protocol::Address::Defender)
        .map(|r| compiled.roles[r].name.clone())
        .ok_or_else(|| format!("{}: robot 1 plays no role to drill", plan.display()))?;
    let name = plan
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| format!("{}: not a plan file name", plan.display()))?;
    let release = if grab {
        r#"(when: HasBall, goal: "DrillRelease"),"#
    } else {
        ""
    };
    let mut params = String::new();
    for (param, q) in overrides {
        let q = ron::to_string(q).map_err(|e| format!("--sweep {param}: {e}"))?;
        params += &format!("{param:?}: {q}, ");
    }
    let text = format!(
        r#"(
            extends: "{name}",
            params: {{ {params} }},
            roles: {{
                "{role}": [(when: GameState(Stopped), goal: "DrillHold"), {release} (when: Always, goal: "{goal}")],
            }},
            goals: {{
                "DrillHold": [(when: Always, action: Brake)],
                "DrillRelease": [(when: Always, action: OpenGrabbers)],
            }},
        )"#
    );
    let dir = plan.parent().unwrap_or(std::path::Path::new("."));
    let origin = dir.join(format!("({goal} drill of {name})"));
    let compiled = crate::plan::compile(&text, &origin.to_string_lossy()).map_err(|e| {
        let e = e.to_string();
        if e.contains(&format!("`{goal}`")) || e.contains("unknown goal") {
            format!(
                "the {} drill plays the plan's `{goal}` goal, and {} has none",
                if grab { "grab" } else { "shots" },
                plan.display()
            )
        } else {
            e
        }
    })?;
    Ok(compiled.0)
}

/// A match with only our defender, in normal play, settled on its spot.
pub fn drill_match(mut config: MatchConfig) -> Result<Match, VisionError> {
    let ours = config.our_color;
    config.playing = [false; 4];
    config.refereed = false;
    let mut m = Match::new(config)?;
    let slot = m.our_defender();
    m.playing_only(slot);
    m.tell(GameState::Normal, ours);
    Ok(m)
}

fn run(m: &mut Match, seconds: f64) {
    let ticks = (seconds * 1000.0 / f64::from(m.tick_ms())).ceil() as u32;
    for _ in 0..ticks {
        m.tick();
    }
}

/// `shots` shots at our goal from random places in the other half, at
/// 0.8 to 1.6 m/s; a shot is blocked when it has not gone in once it stops,
/// turns back or 8 s pass.
pub fn shots(config: MatchConfig, shots: u32) -> Result<ShotsReport, VisionError> {
    let mut rng = fastrand::Rng::with_seed(config.seed ^ 0x5107);
    let ours = config.our_goal;
    let mut m = drill_match(config)?;
    let (l, w, g) = {
        let p = &m.pitch().spec;
        (p.length / 2.0, p.width / 2.0, p.goal_mouth / 2.0)
    };
    let s = if ours == Side::Left { 1.0 } else { -1.0 };
    let goal_x = -s * l;
    let defender = m.our_defender();
    let mut report = ShotsReport::default();
    // The ball waits in the other half while the defender takes its post.
    m.place_ball(DVec2::new(s * l * 0.6, 0.0), DVec2::ZERO);
    run(&mut m, 6.0);
    for _ in 0..shots {
        let from = DVec2::new(
            s * (l * 0.1 + rng.f64() * l * 0.7),
            (rng.f64() * 2.0 - 1.0) * (w - 250.0),
        );
        let to = DVec2::new(goal_x, (rng.f64() * 2.0 - 1.0) * (g - 40.0));
        let speed = 800.0 + rng.f64() * 800.0;
        // Seen still for a second, then shot.
        m.place_ball(from, DVec2::ZERO);
        run(&mut m, 1.0);
        m.place_ball(from, (to - from).normalize() * speed);
        report.shots += 1;
        let (mut scored, mut touched) = (false, false);
        let start = m.now();
        while m.now() - start < 8.0 {
            m.tick();
            let at = m.physics.ball_at();
            let vel = m.physics.ball_velocity();
            touched |= m
                .physics
                .touches(m.robots[defender].body, m.physics.touch_reach());
            if at.x * s < -l && at.y.abs() < g {
                scored = true;
                break;
            }
            if vel.length() < 30.0 || vel.x * s > 50.0 {
                break;
            }
        }
        report.blocked += u32::from(!scored);
        report.touched += u32::from(touched);
    }
    Ok(report)
}

/// `trials` balls placed at random, still; each is grabbed when our
/// defender holds it within [`GRAB_TIMEOUT`] seconds.
pub fn grab(config: MatchConfig, trials: u32) -> Result<GrabReport, VisionError> {
    let mut rng = fastrand::Rng::with_seed(config.seed ^ 0x62ab);
    // The first ball once the plan decides at all (`first_decision` after
    // start-up), so that its time is the grab's alone.
    let settle = config.ours.timing.first_decision + 0.5;
    let mut m = drill_match(config)?;
    let (l, w) = {
        let p = &m.pitch().spec;
        (p.length / 2.0, p.width / 2.0)
    };
    let defender = m.our_defender();
    let mut report = GrabReport::default();
    run(&mut m, settle);
    for _ in 0..trials {
        // Let go of the last ball first.
        let mut wait = 0;
        while m.holds(defender) && wait < 150 {
            m.tick();
            wait += 1;
        }
        let (me, _) = m.robots[defender].pose(&m.physics);
        let at = loop {
            let p = DVec2::new(
                (rng.f64() * 2.0 - 1.0) * (l - 300.0),
                (rng.f64() * 2.0 - 1.0) * (w - 300.0),
            );
            if (p - me).length() > 400.0 {
                break p;
            }
        };
        m.place_ball(at, DVec2::ZERO);
        report.trials += 1;
        report.distances.push((at - me).length());
        let start = m.now();
        while m.now() - start < GRAB_TIMEOUT {
            m.tick();
            if m.holds(defender) {
                report.grabbed += 1;
                report.times.push(m.now() - start);
                break;
            }
        }
    }
    Ok(report)
}
