//! The simulator: whole matches with the production control loop.

use std::path::Path;

use tractor_crab::sim::game::{Match, MatchConfig};
use tractor_crab::sim::params::SimParams;
use tractor_crab::world::{Pitch, TeamColor, WorldParams};

fn plan(p: &str) -> tractor_crab::plan::Plan {
    tractor_crab::plan::load(Path::new(p)).unwrap().0
}

fn config(seed: u64, ours: &str) -> MatchConfig {
    MatchConfig {
        seed,
        ..MatchConfig::new(
            Pitch::built_in(0).unwrap(),
            WorldParams::default(),
            SimParams::default(),
            plan(ours),
            plan("plans/opponents/basic.ron"),
        )
    }
}

#[test]
fn explore() {
    let mut m = Match::new(config(1, "plans/game.ron")).unwrap();
    for k in 0..(120 * 30) {
        let calls = m.tick();
        if !calls.is_empty() {
            eprintln!("{:.1}: {calls:?}", m.now());
        }
        if k % 150 == 0 {
            let r: Vec<String> = m
                .robots
                .iter()
                .map(|r| {
                    let (a, h) = r.pose(&m.physics);
                    format!("({:.0},{:.0} {:.0}°)", a.x, a.y, h.to_degrees())
                })
                .collect();
            eprintln!(
                "t={:.1} ball={:.0?} state={:?} robots {}",
                m.now(),
                m.physics.ball_at(),
                m.our_state(),
                r.join(" ")
            );
        }
    }
    eprintln!("stats {:?}", m.stats);
    let s = tractor_crab::sim::drill::shots(config(2, "plans/defend_drill.ron"), 20).unwrap();
    eprintln!("shots {s:?}");
    let g = tractor_crab::sim::drill::grab(config(3, "plans/grab_drill.ron"), 10).unwrap();
    eprintln!("grab {g:?}");
}

#[test]
fn explore_grab() {
    use tractor_crab::plan::plugin::Planner;
    use tractor_crab::world::{Controlled, Heading, Pose};
    let mut c = config(3, "plans/grab_drill.ron");
    c.playing = [true, false, false, false];
    c.refereed = false;
    let mut m = Match::new(c).unwrap();
    m.playing_only(0);
    m.tell(tractor_crab::world::GameState::Normal, TeamColor::Blue);
    m.place_ball(glam::DVec2::new(500.0, 300.0), glam::DVec2::ZERO);
    for k in 0..(25 * 30) {
        m.tick();
        if k % 15 == 0 {
            let (a, h) = m.robots[0].pose(&m.physics);
            let w = m.teams[0].app.world_mut();
            let mut q = w.query::<(&Controlled, &Planner, &Pose, &Heading)>();
            let info: Vec<String> = q
                .iter(w)
                .filter(|(c, ..)| c.link == tractor_crab::protocol::Address::Defender)
                .map(|(_, p, pose, hd)| {
                    format!(
                        "est ({:.0},{:.0} {:.0}°) {:?}",
                        pose.pitch.x,
                        pose.pitch.y,
                        hd.pitch.to_degrees(),
                        p.explanation.as_ref().map(|e| (
                            e.goal.clone(),
                            e.action.clone(),
                            e.instructions.clone()
                        ))
                    )
                })
                .collect();
            eprintln!(
                "t={:.1} true ({:.0},{:.0} {:.0}°) arm {:.2} holds {} ball {:.0?} {}",
                m.now(),
                a.x,
                a.y,
                h.to_degrees(),
                m.physics.robots()[0].arm,
                m.holds(0),
                m.physics.ball_at(),
                info.join(" ")
            );
        }
    }
}

#[test]
fn explore_match() {
    use tractor_crab::plan::plugin::Planner;
    use tractor_crab::world::Controlled;
    let mut m = Match::new(config(5, "plans/game.ron")).unwrap();
    for k in 0..(90 * 30) {
        m.tick();
        if k % 45 == 0 {
            let mut line = format!(
                "t={:.1} ball {:.0?} holds {:?}",
                m.now(),
                m.physics.ball_at(),
                (0..4).map(|i| m.holds(i)).collect::<Vec<_>>()
            );
            for t in 0..2 {
                let color = m.teams[t].color;
                let w = m.teams[t].app.world_mut();
                let mut q = w.query::<(&Controlled, &Planner)>();
                for (c, p) in q.iter(w) {
                    line += &format!(
                        " | {:?}{:?} {:?}",
                        color,
                        c.link,
                        p.explanation.as_ref().map(|e| (
                            e.goal.clone(),
                            e.action.clone().unwrap_or_default(),
                            e.instructions.clone()
                        ))
                    );
                }
            }
            eprintln!("{line}");
        }
    }
}
