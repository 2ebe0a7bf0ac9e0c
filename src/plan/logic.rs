//! Compiled preconditions: evaluation, and the checks the compiler makes on them.
//!
//! The checks enumerate the truth values of the distinct atoms of a rule
//! list (with exactly one game state true), so "no rule applies in some
//! game state" and "this rule can never be chosen" are exact for
//! independent atoms. Atoms that the world ties together (holding the ball
//! and closed grabbers, say) are treated as independent, which errs on the
//! side of warning. Each case is judged by the first condition that holds
//! in it, so the work grows linearly with the list; past [`MAX_WORK`]
//! evaluations the checks are skipped.

use super::spec::GameStateSpec;

/// A precondition about the world, arguments in run-time units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Atom {
    /// The ball is in the robot's catch zone.
    CanCatchBall,
    /// The robot believes its grabbers open.
    GrabbersOpen,
    /// The robot holds the ball.
    HasBall,
    /// Its teammate holds the ball.
    MateHasBall,
    /// The ball moves and the robot is within this many mm of it.
    NearKickedBall(f64),
    /// The robot faces the defending point within this many radians.
    FacingDefendPoint(f64),
    /// The robot is further than this many mm from the defending point.
    FarFromDefendPoint(f64),
    /// The robot faces the ball within this many radians.
    FacingBall(f64),
    /// The ball moves slower than this many mm/s.
    BallStatic(f64),
    /// The ball is within this many mm of our goal centre.
    BallNearOurGoal(f64),
    /// The ball's direction is within this many radians of straight at our goal.
    BallHeadingToOurGoal(f64),
    /// No other robot is nearer the ball, nor nearer our goal than the ball.
    FastestToBall,
    /// The ball is in our half.
    BallInOurHalf,
    /// The ball has been seen recently.
    BallSeen,
    /// The ball is within this many mm of the robot.
    BallWithin(f64),
    /// An opponent is seen within this many mm of the robot's centre.
    OpponentWithin(f64),
    /// A shot at the open part of their goal clears every opponent by this many mm.
    ShotOpen(f64),
    /// The moving ball's path crosses our goal line within the mouth widened by this many mm each side.
    BallOnTarget(f64),
    /// The robot is nearer our goal's centre than the ball is, by this many mm.
    GoalSideOfBall(f64),
    /// The ball is within this many mm of their goal's centre.
    BallNearTheirGoal(f64),
}

/// A compiled precondition.
#[derive(Debug, Clone, PartialEq)]
pub enum Cond {
    /// Always true.
    Always,
    /// Negation.
    Not(Box<Cond>),
    /// Conjunction.
    All(Vec<Cond>),
    /// Disjunction.
    Any(Vec<Cond>),
    /// The game state.
    GameState(GameStateSpec),
    /// A fact about the world.
    Atom(Atom),
}

impl Cond {
    /// Evaluate with the game state and a judge of atoms.
    pub fn eval(&self, state: GameStateSpec, atom: &mut impl FnMut(&Atom) -> bool) -> bool {
        match self {
            Cond::Always => true,
            Cond::Not(c) => !c.eval(state, atom),
            Cond::All(list) => list.iter().all(|c| c.eval(state, atom)),
            Cond::Any(list) => list.iter().any(|c| c.eval(state, atom)),
            Cond::GameState(s) => *s == state,
            Cond::Atom(a) => atom(a),
        }
    }

    /// How many nodes it has.
    pub fn size(&self) -> usize {
        match self {
            Cond::Not(c) => 1 + c.size(),
            Cond::All(l) | Cond::Any(l) => 1 + l.iter().map(Cond::size).sum::<usize>(),
            _ => 1,
        }
    }

    fn atoms<'a>(&'a self, out: &mut Vec<&'a Atom>) {
        match self {
            Cond::Not(c) => c.atoms(out),
            Cond::All(l) | Cond::Any(l) => l.iter().for_each(|c| c.atoms(out)),
            Cond::Atom(a) if !out.contains(&a) => out.push(a),
            _ => {}
        }
    }
}

/// A precondition about the world in words, with its argument in the file's units.
pub fn describe_atom(a: &Atom) -> String {
    let deg = |r: f64| format!("{:.1} deg", r.to_degrees());
    match *a {
        Atom::NearKickedBall(d) => format!("NearKickedBall({d} mm)"),
        Atom::FacingDefendPoint(r) => format!("FacingDefendPoint({})", deg(r)),
        Atom::FarFromDefendPoint(d) => format!("FarFromDefendPoint({d} mm)"),
        Atom::FacingBall(r) => format!("FacingBall({})", deg(r)),
        Atom::BallStatic(v) => format!("BallStatic({v} mm/s)"),
        Atom::BallNearOurGoal(d) => format!("BallNearOurGoal({d} mm)"),
        Atom::BallHeadingToOurGoal(r) => format!("BallHeadingToOurGoal({})", deg(r)),
        Atom::BallWithin(d) => format!("BallWithin({d} mm)"),
        Atom::OpponentWithin(d) => format!("OpponentWithin({d} mm)"),
        Atom::ShotOpen(d) => format!("ShotOpen({d} mm)"),
        Atom::BallOnTarget(d) => format!("BallOnTarget({d} mm)"),
        Atom::GoalSideOfBall(d) => format!("GoalSideOfBall({d} mm)"),
        Atom::BallNearTheirGoal(d) => format!("BallNearTheirGoal({d} mm)"),
        other => format!("{other:?}"),
    }
}

/// A condition in words.
pub fn describe(cond: &Cond) -> String {
    let list = |l: &[Cond]| l.iter().map(describe).collect::<Vec<_>>().join(", ");
    match cond {
        Cond::Always => "Always".into(),
        Cond::Not(c) => format!("Not({})", describe(c)),
        Cond::All(l) => format!("All([{}])", list(l)),
        Cond::Any(l) => format!("Any([{}])", list(l)),
        Cond::GameState(s) => format!("GameState({s:?})"),
        Cond::Atom(a) => describe_atom(a),
    }
}

/// What each node of a condition says when it is the part that fails, in
/// preorder: compiled once, so an explanation costs no formatting.
pub fn failure_labels(cond: &Cond) -> Vec<std::sync::Arc<str>> {
    fn walk(c: &Cond, out: &mut Vec<std::sync::Arc<str>>) {
        out.push(match c {
            Cond::Always => "never".into(),
            Cond::Not(inner) => format!("not {}", describe(inner)).into(),
            Cond::Any(_) => format!("none of {}", describe(c)).into(),
            Cond::All(_) => describe(c).into(),
            Cond::GameState(s) => format!("GameState({s:?})").into(),
            Cond::Atom(a) => describe_atom(a).into(),
        });
        match c {
            Cond::Not(inner) => walk(inner, out),
            Cond::All(l) | Cond::Any(l) => l.iter().for_each(|x| walk(x, out)),
            _ => {}
        }
    }
    let mut out = Vec::with_capacity(cond.size());
    walk(cond, &mut out);
    out
}

/// Beyond this many distinct atoms the checks are skipped (2^n cases).
const MAX_ATOMS: usize = 14;

/// Beyond this many condition evaluations the checks are skipped.
pub const MAX_WORK: usize = 20_000_000;

/// For every (game state, atom truth) case of a list of conditions, the
/// index of the first that holds (`None`: none holds); `None` overall when
/// the list is too big to check.
fn first_holding(conds: &[&Cond]) -> Option<Vec<Option<usize>>> {
    let mut atoms: Vec<&Atom> = Vec::new();
    for c in conds {
        c.atoms(&mut atoms);
        if atoms.len() > MAX_ATOMS {
            return None;
        }
    }
    let n = atoms.len() as u32;
    let cases = GameStateSpec::ALL.len() << n;
    if cases.saturating_mul(conds.len().max(1)) > MAX_WORK {
        return None;
    }
    let mut out = Vec::with_capacity(cases);
    for state in GameStateSpec::ALL {
        for bits in 0..1u32 << n {
            out.push(conds.iter().position(|c| eval_case(c, state, &atoms, bits)));
        }
    }
    Some(out)
}

fn eval_case(cond: &Cond, state: GameStateSpec, atoms: &[&Atom], bits: u32) -> bool {
    cond.eval(state, &mut |a| {
        atoms
            .iter()
            .position(|x| *x == a)
            .is_some_and(|i| bits & (1 << i) != 0)
    })
}

/// A game state in which, for some truth of the atoms, no condition holds.
pub fn uncovered_state(conds: &[&Cond]) -> Option<GameStateSpec> {
    let firsts = first_holding(conds)?;
    let per_state = firsts.len() / GameStateSpec::ALL.len();
    GameStateSpec::ALL
        .into_iter()
        .enumerate()
        .find(|(i, _)| firsts[i * per_state..(i + 1) * per_state].contains(&None))
        .map(|(_, s)| s)
}

/// The indices of conditions that are never the first to hold.
pub fn unreachable(conds: &[&Cond]) -> Vec<usize> {
    let Some(firsts) = first_holding(conds) else {
        return Vec::new();
    };
    let mut reached = vec![false; conds.len()];
    for i in firsts.into_iter().flatten() {
        reached[i] = true;
    }
    (0..conds.len()).filter(|&j| !reached[j]).collect()
}

/// Whether, for some game state and truth of the atoms, no condition holds.
pub fn can_all_fail(conds: &[&Cond]) -> bool {
    first_holding(conds).is_some_and(|f| f.contains(&None))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gs(s: GameStateSpec) -> Cond {
        Cond::GameState(s)
    }

    #[test]
    fn coverage_needs_a_rule_that_holds_in_every_case() {
        let has = Cond::Atom(Atom::HasBall);
        let conds = [gs(GameStateSpec::Stopped), has.clone()];
        let refs: Vec<&Cond> = conds.iter().collect();
        assert_eq!(uncovered_state(&refs), Some(GameStateSpec::Normal));
        let conds = [gs(GameStateSpec::Stopped), has.clone(), Cond::Always];
        let refs: Vec<&Cond> = conds.iter().collect();
        assert_eq!(uncovered_state(&refs), None);
        let both = [has.clone(), Cond::Not(Box::new(has))];
        let refs: Vec<&Cond> = both.iter().collect();
        assert_eq!(uncovered_state(&refs), None, "complementary rules cover");
    }

    #[test]
    fn rules_after_a_catch_all_are_unreachable() {
        let conds = [
            Cond::Atom(Atom::HasBall),
            Cond::Always,
            Cond::Atom(Atom::CanCatchBall),
        ];
        let refs: Vec<&Cond> = conds.iter().collect();
        assert_eq!(unreachable(&refs), vec![2]);
    }

    #[test]
    fn a_goal_whose_steps_can_all_fail_is_found() {
        let open = Cond::Atom(Atom::GrabbersOpen);
        let steps = [
            Cond::All(vec![Cond::Atom(Atom::CanCatchBall), open.clone()]),
            open.clone(),
        ];
        let refs: Vec<&Cond> = steps.iter().collect();
        assert!(can_all_fail(&refs));
        let steps = [open.clone(), Cond::Not(Box::new(open))];
        let refs: Vec<&Cond> = steps.iter().collect();
        assert!(!can_all_fail(&refs));
    }

    #[test]
    fn evaluation_follows_the_connectives() {
        let c = Cond::All(vec![
            Cond::Any(vec![
                gs(GameStateSpec::Normal),
                gs(GameStateSpec::KickoffUs),
            ]),
            Cond::Not(Box::new(Cond::Atom(Atom::HasBall))),
        ]);
        assert!(c.eval(GameStateSpec::Normal, &mut |_| false));
        assert!(!c.eval(GameStateSpec::Normal, &mut |_| true));
        assert!(!c.eval(GameStateSpec::Stopped, &mut |_| false));
    }
}
