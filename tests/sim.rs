//! The simulator: whole matches with the production control loop.

use std::path::Path;

use tractor_crab::sim::game::{Match, MatchConfig};
use tractor_crab::sim::params::SimParams;
use tractor_crab::world::{Pitch, Side, TeamColor, WorldParams};

fn config(seed: u64) -> MatchConfig {
    let plan = |p: &str| tractor_crab::plan::load(Path::new(p)).unwrap().0;
    MatchConfig {
        pitch: Pitch::built_in(0).unwrap(),
        world: WorldParams::default(),
        sim: SimParams::default(),
        ours: plan("plans/game.ron"),
        theirs: plan("plans/opponents/basic.ron"),
        our_color: TeamColor::Blue,
        our_goal: Side::Left,
        seed,
    }
}

#[test]
fn explore() {
    let mut m = Match::new(config(1));
    for k in 0..(60 * 30) {
        let calls = m.tick();
        if !calls.is_empty() { eprintln!("{:.1}: {calls:?}", m.now()); }
        if k % 60 == 0 {
            let r: Vec<String> = m.robots.iter().map(|r| { let (a, h) = r.pose(&m.physics); format!("({:.0},{:.0} {:.0}°)", a.x, a.y, h.to_degrees()) }).collect();
            eprintln!("t={:.1} ball={:.0?} state={:?} robots {}", m.now(), m.physics.ball_at(), m.state, r.join(" "));
        }
    }
    eprintln!("score {} - {}", m.goals(TeamColor::Blue), m.goals(TeamColor::Yellow));
}
