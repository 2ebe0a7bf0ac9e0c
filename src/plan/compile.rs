//! Compiling a plan file: resolve names, check units and coverage, build the runtime plan.
//!
//! Every error names `file:line:column` and, for a misspelt name, the
//! nearest known one. A plan that does not compile is never half-applied.
//! Warnings (unreachable rules, goals whose steps can all be inapplicable at
//! once, goals no rule chooses) do not stop it.

use indexmap::IndexMap;

use super::logic::{self, Cond};
use super::spec::{ActionSpec, Arg, CondSpec, PlanSpec, Quantity, RuleSpec};
use crate::assets::AssetError;

/// What an argument or param measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// mm.
    Length,
    /// Degrees in the file, radians at run time.
    Angle,
    /// Seconds.
    Time,
    /// mm/s.
    Speed,
    /// A plain number.
    Count,
}

impl Kind {
    fn of(q: Quantity) -> (Kind, f64) {
        match q {
            Quantity::Mm(v) => (Kind::Length, v),
            Quantity::Deg(v) => (Kind::Angle, v.to_radians()),
            Quantity::S(v) => (Kind::Time, v),
            Quantity::MmPerS(v) => (Kind::Speed, v),
            Quantity::Count(v) => (Kind::Count, v),
        }
    }

    fn unit(self) -> &'static str {
        match self {
            Kind::Length => "a length (Mm)",
            Kind::Angle => "an angle (Deg)",
            Kind::Time => "a time (S)",
            Kind::Speed => "a speed (MmPerS)",
            Kind::Count => "a number (Count)",
        }
    }
}

/// The params each action reads, with their kinds.
pub fn action_params(action: ActionSpec) -> &'static [(&'static str, Kind)] {
    use ActionSpec::*;
    use Kind::*;
    match action {
        GrabBall | OpenGrabbers | Hold | Brake => &[],
        FollowBall | FollowBallOnGoalLine => &[("follow_distance", Length)],
        GoToDefendPoint | RotateToDefendPoint => {
            &[("defend_radius", Length), ("defend_reached", Length)]
        }
        FaceBall => &[("facing_ball", Angle)],
        Wiggle => &[("defend_radius", Length), ("wiggle_amplitude", Length)],
        GoToStaticBall | TurnToCatchPoint => {
            &[("catch_distance", Length), ("rotation_threshold", Angle)]
        }
        PassAction => &[
            ("pass_ray_length", Length),
            ("pass_clearance", Length),
            ("pass_margin", Length),
        ],
        Shoot | KickForward => &[("kick_time", Time)],
    }
}

/// The params every plan needs (timing and the rotation threshold's growth).
pub const COMMON_PARAMS: [(&str, Kind); 6] = [
    ("first_decision", Kind::Time),
    ("default_delay", Kind::Time),
    ("replan_limit", Kind::Time),
    ("rotation_threshold", Kind::Angle),
    ("rotation_threshold_step", Kind::Angle),
    ("rotation_threshold_max", Kind::Angle),
];

/// A goal-selection rule, compiled.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// When it applies.
    pub when: Cond,
    /// The index of its goal in [`Plan::goals`].
    pub goal: usize,
    /// Its line in the file, for explanations.
    pub line: usize,
}

/// One step of a goal, compiled.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// When it applies.
    pub when: Cond,
    /// What to do.
    pub action: ActionSpec,
}

/// A goal, compiled.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// Its name.
    pub name: String,
    /// Its steps in order.
    pub steps: Vec<Step>,
}

/// A plan ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Where it came from.
    pub origin: String,
    /// Params in run-time units (mm, radians, seconds, mm/s).
    pub params: IndexMap<String, f64>,
    /// The defender's rules.
    pub defender: Vec<Rule>,
    /// The attacker's rules.
    pub attacker: Vec<Rule>,
    /// The goals.
    pub goals: Vec<Goal>,
}

impl Plan {
    /// A param's value (the compiler checked that every param an action or
    /// the timing needs exists).
    pub fn param(&self, name: &str) -> f64 {
        self.params.get(name).copied().unwrap_or(0.0)
    }
}

/// A warning with its position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub column: usize,
    /// What is odd.
    pub message: String,
}

/// Where things are in the source, for messages.
struct Source<'a> {
    text: &'a str,
    origin: &'a str,
}

impl Source<'_> {
    fn position(&self, offset: usize) -> (usize, usize) {
        let before = &self.text[..offset.min(self.text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, column)
    }

    /// The offset of the `nth` occurrence (from 0) of `needle` as a whole
    /// word at or after `from`, or of the section start when not found.
    fn find(&self, needle: &str, from: usize, nth: usize) -> usize {
        let mut seen = 0;
        let mut at = from;
        while let Some(i) = self.text.get(at..).and_then(|t| t.find(needle)) {
            let start = at + i;
            let end = start + needle.len();
            let word = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
            let clean = !word(self.text[..start].chars().next_back())
                && !word(self.text[end..].chars().next());
            let line_start = self.text[..start].rfind('\n').map_or(0, |i| i + 1);
            let in_comment = self.text[line_start..start].contains("//");
            if clean && !in_comment {
                if seen == nth {
                    return start;
                }
                seen += 1;
            }
            at = end;
        }
        from
    }

    fn error(&self, offset: usize, reason: String) -> AssetError {
        let (line, column) = self.position(offset);
        AssetError::Parse {
            path: self.origin.to_string(),
            line,
            column,
            reason,
        }
    }

    fn warning(&self, offset: usize, message: String) -> Warning {
        let (line, column) = self.position(offset);
        Warning {
            line,
            column,
            message,
        }
    }
}

/// Parse and compile plan text; `origin` names it in messages.
pub fn compile(text: &str, origin: &str) -> Result<(Plan, Vec<Warning>), AssetError> {
    let spec: PlanSpec = crate::assets::parse_ron(text, origin)?;
    let src = Source { text, origin };
    let params_at = src.find("params", 0, 0);
    let mut params = IndexMap::new();
    let mut kinds = IndexMap::new();
    for (name, q) in &spec.params {
        let (kind, value) = Kind::of(*q);
        if !value.is_finite() {
            return Err(src.error(
                src.find(&format!("\"{name}\""), params_at, 0),
                format!("param `{name}` is not a number"),
            ));
        }
        params.insert(name.clone(), value);
        kinds.insert(name.clone(), kind);
    }
    let names: Vec<&str> = spec.goals.keys().map(String::as_str).collect();
    let mut counter = Counter::default();
    let mut compile_rules = |role: &str, rules: &[RuleSpec]| -> Result<Vec<Rule>, AssetError> {
        let section = src.find(role, 0, 0);
        let mut out = Vec::new();
        for (i, rule) in rules.iter().enumerate() {
            let goal = names.iter().position(|n| *n == rule.goal).ok_or_else(|| {
                let at = src.find(&format!("\"{}\"", rule.goal), section, 0);
                let hint = crate::suggest::nearest(&rule.goal, &names)
                    .map(|n| format!("; did you mean `{n}`?"))
                    .unwrap_or_default();
                src.error(
                    at,
                    format!("{role} rule {}: unknown goal `{}`{hint}", i + 1, rule.goal),
                )
            })?;
            let at = src.find("when", section, i);
            let when = resolve(&rule.when, &kinds, &params, &src, section, &mut counter)?;
            out.push(Rule {
                when,
                goal,
                line: src.position(at).0,
            });
        }
        Ok(out)
    };
    let defender = compile_rules("defender", &spec.roles.defender)?;
    let attacker = compile_rules("attacker", &spec.roles.attacker)?;
    let mut goals = Vec::new();
    for (name, steps) in &spec.goals {
        let section = src.find(&format!("\"{name}\""), src.find("goals", 0, 0), 0);
        let mut compiled = Vec::new();
        for step in steps {
            let when = resolve(&step.when, &kinds, &params, &src, section, &mut counter)?;
            for (param, kind) in action_params(step.action) {
                need(
                    param,
                    *kind,
                    &kinds,
                    &src,
                    src.find(&format!("{:?}", step.action), section, 0),
                    &format!("{:?}", step.action),
                )?;
            }
            compiled.push(super::compile::Step {
                when,
                action: step.action,
            });
        }
        goals.push(Goal {
            name: name.clone(),
            steps: compiled,
        });
    }
    for (param, kind) in COMMON_PARAMS {
        need(param, kind, &kinds, &src, params_at, "the planner's timing")?;
    }
    let plan = Plan {
        origin: origin.to_string(),
        params,
        defender,
        attacker,
        goals,
    };
    let mut warnings = Vec::new();
    for (role, rules) in [("defender", &plan.defender), ("attacker", &plan.attacker)] {
        let section = src.find(role, 0, 0);
        let conds: Vec<&Cond> = rules.iter().map(|r| &r.when).collect();
        if let Some(state) = logic::uncovered_state(&conds) {
            return Err(src.error(
                section,
                format!("{role}: no rule applies in game state {state:?}; add one, e.g. (when: GameState({state:?}), goal: ...)"),
            ));
        }
        for j in logic::unreachable(&conds) {
            warnings.push(src.warning(
                src.find("when", section, j),
                format!(
                    "{role} rule {} can never be chosen: earlier rules always apply first",
                    j + 1
                ),
            ));
        }
    }
    for (g, goal) in plan.goals.iter().enumerate() {
        let at = src.find(&format!("\"{}\"", goal.name), src.find("goals", 0, 0), 0);
        let conds: Vec<&Cond> = goal.steps.iter().map(|s| &s.when).collect();
        if logic::can_all_fail(&conds) {
            warnings.push(src.warning(at, format!("goal `{}`: all its actions can be inapplicable at once (then the robot does nothing)", goal.name)));
        }
        let chosen = plan
            .defender
            .iter()
            .chain(&plan.attacker)
            .any(|r| r.goal == g);
        if !chosen {
            warnings.push(src.warning(at, format!("goal `{}` is chosen by no rule", goal.name)));
        }
    }
    Ok((plan, warnings))
}

/// Occurrences of each precondition name seen so far per section, to find
/// the one an error is about.
#[derive(Default)]
struct Counter(std::collections::HashMap<(usize, String), usize>);

impl Counter {
    fn next(&mut self, section: usize, name: &str) -> usize {
        let n = self.0.entry((section, name.to_string())).or_insert(0);
        *n += 1;
        *n - 1
    }
}

fn need(
    param: &str,
    kind: Kind,
    kinds: &IndexMap<String, Kind>,
    src: &Source<'_>,
    at: usize,
    user: &str,
) -> Result<(), AssetError> {
    match kinds.get(param) {
        Some(k) if *k == kind => Ok(()),
        Some(k) => Err(src.error(
            at,
            format!(
                "param `{param}` (used by {user}) must be {}, not {}",
                kind.unit(),
                k.unit()
            ),
        )),
        None => Err(src.error(
            at,
            format!(
                "{user} needs param `{param}`, {}; add it to `params`",
                kind.unit()
            ),
        )),
    }
}

/// The kind each precondition's argument must be.
fn arg_kind(cond: &CondSpec) -> Option<(&'static str, Kind, &Arg)> {
    Some(match cond {
        CondSpec::NearKickedBall(a) => ("NearKickedBall", Kind::Length, a),
        CondSpec::FacingDefendPoint(a) => ("FacingDefendPoint", Kind::Angle, a),
        CondSpec::FarFromDefendPoint(a) => ("FarFromDefendPoint", Kind::Length, a),
        CondSpec::FacingBall(a) => ("FacingBall", Kind::Angle, a),
        CondSpec::BallStatic(a) => ("BallStatic", Kind::Speed, a),
        CondSpec::BallNearOurGoal(a) => ("BallNearOurGoal", Kind::Length, a),
        CondSpec::BallHeadingToOurGoal(a) => ("BallHeadingToOurGoal", Kind::Angle, a),
        _ => return None,
    })
}

/// The params a precondition reads besides its argument.
fn cond_params(cond: &CondSpec) -> (&'static str, &'static [(&'static str, Kind)]) {
    match cond {
        CondSpec::CanCatchBall => (
            "CanCatchBall",
            &[
                ("catch_zone_length", Kind::Length),
                ("catch_zone_width", Kind::Length),
            ],
        ),
        CondSpec::NearKickedBall(_) => ("NearKickedBall", &[("ball_static", Kind::Speed)]),
        CondSpec::BallHeadingToOurGoal(_) => {
            ("BallHeadingToOurGoal", &[("ball_static", Kind::Speed)])
        }
        CondSpec::FacingDefendPoint(_) => ("FacingDefendPoint", &[("defend_radius", Kind::Length)]),
        CondSpec::FarFromDefendPoint(_) => {
            ("FarFromDefendPoint", &[("defend_radius", Kind::Length)])
        }
        _ => ("", &[]),
    }
}

fn resolve(
    cond: &CondSpec,
    kinds: &IndexMap<String, Kind>,
    params: &IndexMap<String, f64>,
    src: &Source<'_>,
    section: usize,
    counter: &mut Counter,
) -> Result<Cond, AssetError> {
    use logic::Atom;
    let (name, needed) = cond_params(cond);
    if !needed.is_empty() {
        // Found without counting: the argument check below counts this occurrence.
        let at = src.find(name, section, 0);
        for (param, kind) in needed {
            need(param, *kind, kinds, src, at, name)?;
        }
    }
    let mut go = |c: &CondSpec| resolve(c, kinds, params, src, section, counter);
    Ok(match cond {
        CondSpec::Always => Cond::Always,
        CondSpec::Not(inner) => Cond::Not(Box::new(go(inner)?)),
        CondSpec::All(list) => Cond::All(list.iter().map(&mut go).collect::<Result<_, _>>()?),
        CondSpec::Any(list) => Cond::Any(list.iter().map(&mut go).collect::<Result<_, _>>()?),
        CondSpec::GameState(s) => Cond::GameState(*s),
        CondSpec::CanCatchBall => Cond::Atom(Atom::CanCatchBall),
        CondSpec::GrabbersOpen => Cond::Atom(Atom::GrabbersOpen),
        CondSpec::HasBall => Cond::Atom(Atom::HasBall),
        CondSpec::FastestToBall => Cond::Atom(Atom::FastestToBall),
        CondSpec::BallInOurHalf => Cond::Atom(Atom::BallInOurHalf),
        CondSpec::BallSeen => Cond::Atom(Atom::BallSeen),
        other => {
            let Some((name, kind, arg)) = arg_kind(other) else {
                unreachable!("every precondition without an argument is matched above")
            };
            let at = src.find(name, section, counter.next(section, name));
            let value = match arg {
                Arg::Param(p) => match (kinds.get(p), params.get(p)) {
                    (Some(k), Some(v)) if *k == kind => *v,
                    (Some(k), _) => {
                        return Err(src.error(
                            at,
                            format!(
                                "{name} takes {}, but param `{p}` is {}",
                                kind.unit(),
                                k.unit()
                            ),
                        ));
                    }
                    _ => {
                        let known: Vec<&str> = kinds.keys().map(String::as_str).collect();
                        let hint = crate::suggest::nearest(p, &known)
                            .map(|n| format!("; did you mean `{n}`?"))
                            .unwrap_or_default();
                        return Err(src.error(at, format!("{name}: unknown param `{p}`{hint}")));
                    }
                },
                Arg::Value(q) => {
                    let (k, v) = Kind::of(*q);
                    if k != kind {
                        return Err(src.error(
                            at,
                            format!("{name} takes {}, not {}", kind.unit(), k.unit()),
                        ));
                    }
                    v
                }
            };
            Cond::Atom(match other {
                CondSpec::NearKickedBall(_) => Atom::NearKickedBall(value),
                CondSpec::FacingDefendPoint(_) => Atom::FacingDefendPoint(value),
                CondSpec::FarFromDefendPoint(_) => Atom::FarFromDefendPoint(value),
                CondSpec::FacingBall(_) => Atom::FacingBall(value),
                CondSpec::BallStatic(_) => Atom::BallStatic(value),
                CondSpec::BallNearOurGoal(_) => Atom::BallNearOurGoal(value),
                _ => Atom::BallHeadingToOurGoal(value),
            })
        }
    })
}
