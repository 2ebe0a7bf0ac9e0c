//! Compiling a plan: its files merged, names resolved, units and coverage checked, every value typed.
//!
//! Every error names `file:line:column` (in the file that has the fault,
//! extended files included) and, for a misspelt name, the nearest known
//! one. Every param a precondition, interrupt, action or the timing reads is
//! resolved here into the compiled [`Plan`]; nothing reads a param by name
//! at run time. A plan that does not compile is never half-applied.
//! Warnings (unreachable rules, goals whose steps can all be inapplicable,
//! goals no rule chooses) do not stop it. The work is linear in the plan's
//! size ([`super::files`], [`super::logic`]).

use std::any::TypeId;
use std::path::PathBuf;
use std::sync::Arc;

use indexmap::IndexMap;

use super::files::PlanFile;
use super::logic::{self, Cond};
use super::params::{Beliefs, Replanning, Timing};
use super::resolve::{Ctx, From, kind_of, merge};
use super::spec::{InterruptSpec, RuleSpec, StepSpec};
use super::vocabulary::{Kind, MAX_ARGS, Vocabulary};
use crate::assets::AssetError;
use crate::protocol::Address;

/// A goal-selection rule, compiled.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// When it applies.
    pub when: Cond,
    /// The index of its goal in [`Plan::goals`].
    pub goal: usize,
    /// Its line, in the file [`Rule::file`] of [`Plan::files`].
    pub line: usize,
    /// Its file.
    pub file: usize,
}

/// An action's arguments in run-time units, in the order of its definition.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Args(pub [f64; MAX_ARGS]);

impl Args {
    /// The first arguments, in order; the rest 0.
    ///
    /// # Panics
    /// If there are more than [`MAX_ARGS`] (a programming error).
    pub const fn of(values: &[f64]) -> Args {
        assert!(values.len() <= MAX_ARGS, "more than MAX_ARGS arguments");
        let mut all = [0.0; MAX_ARGS];
        let mut i = 0;
        while i < values.len() {
            all[i] = values[i];
            i += 1;
        }
        Args(all)
    }
}

impl std::ops::Index<usize> for Args {
    type Output = f64;
    fn index(&self, i: usize) -> &f64 {
        &self.0[i]
    }
}

/// One step of a goal, compiled.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// When it applies.
    pub when: Cond,
    /// The action's name.
    pub action: &'static str,
    /// The Rust type whose system runs it.
    pub kind: TypeId,
    /// Its arguments.
    pub args: Args,
    /// What each node of `when` says when it is the part that fails (preorder).
    pub reasons: Vec<Arc<str>>,
}

/// A goal, compiled.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// Its name.
    pub name: Arc<str>,
    /// Its steps in order.
    pub steps: Vec<Step>,
}

/// A role: its name and its rules.
#[derive(Debug, Clone, PartialEq)]
pub struct Role {
    /// Its name, e.g. `defender`.
    pub name: Arc<str>,
    /// Its rules, first match wins.
    pub rules: Vec<Rule>,
}

/// An interrupt, compiled.
#[derive(Debug, Clone, PartialEq)]
pub struct Interrupt {
    /// When it fires.
    pub when: Cond,
    /// It fires only this long after the robot's last decision, s.
    pub at_most_every: f64,
    /// The roles (indices into [`Plan::roles`]) it applies to; `None`: all.
    pub roles: Option<Vec<usize>>,
}

impl Interrupt {
    /// Whether it applies to a role.
    pub fn applies_to(&self, role: usize) -> bool {
        self.roles.as_ref().is_none_or(|r| r.contains(&role))
    }
}

/// A plan ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Where it came from (the last file of its chain).
    pub origin: String,
    /// Every file it was read from, base first (hot reload watches them).
    pub files: Vec<PathBuf>,
    /// The files' names, base first, for explanations.
    pub file_names: Vec<Arc<str>>,
    /// The params, in run-time units (mm, radians, seconds, mm/s), as merged.
    pub params: IndexMap<String, (Kind, f64)>,
    /// The params that nothing in the plan reads: setting one changes
    /// nothing (an extended file's library entries, or a misspelling).
    pub unused: Vec<String>,
    /// The delay model, stale braking and the rotation threshold.
    pub timing: Timing,
    /// What Assess believes.
    pub beliefs: Beliefs,
    /// When a robot decides before its delay runs out.
    pub replanning: Replanning,
    /// The roles.
    pub roles: Vec<Role>,
    /// Which role (index into `roles`) each robot plays.
    pub robots: Vec<(Address, usize)>,
    /// The goals.
    pub goals: Vec<Goal>,
    /// The interrupts.
    pub interrupts: Vec<Interrupt>,
}

impl Plan {
    /// The role a robot plays, if any.
    pub fn role_of(&self, robot: Address) -> Option<usize> {
        self.robots
            .iter()
            .find(|(a, _)| *a == robot)
            .map(|(_, r)| *r)
    }

    /// A role by name.
    pub fn role(&self, name: &str) -> Option<&Role> {
        self.roles.iter().find(|r| &*r.name == name)
    }
}

/// A warning with its position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// The file.
    pub file: String,
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub column: usize,
    /// What is odd.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}:{}:{}: warning: {}",
            self.file, self.line, self.column, self.message
        )
    }
}

/// Compile a plan's files (base first, as [`super::files::chain`] returns them).
pub fn compile_files(
    files: &[PlanFile],
    vocabulary: &Vocabulary,
) -> Result<(Plan, Vec<Warning>), AssetError> {
    let last = files.len() - 1;
    let mut ctx = Ctx {
        files,
        params: IndexMap::new(),
        used: Default::default(),
    };
    for (file, f) in files.iter().enumerate() {
        for (name, q) in &f.spec.params {
            let (kind, value) = kind_of(*q);
            if !value.is_finite() {
                return Err(ctx.error(
                    file,
                    f.spans.params[name],
                    format!("param `{name}` is not a number"),
                ));
            }
            if let Some(why) =
                super::resolve::negative(kind, value).or_else(|| super::resolve::zero(name, value))
            {
                return Err(ctx.error(file, f.spans.params[name], format!("param `{name}` {why}")));
            }
            // An extending file replaces a param's value, never its unit:
            // every use was written for the unit the base gave it.
            if let Some(&(was, _, base)) = ctx.params.get(name.as_str())
                && was != kind
            {
                let there = files[base].source.place(files[base].spans.params[name]);
                return Err(ctx.error(
                    file,
                    f.spans.params[name],
                    format!(
                        "param `{name}` is {} here, but {there} gives it as {}; a plan that extends another keeps each param's unit",
                        kind.unit(),
                        was.unit()
                    ),
                ));
            }
            ctx.params.insert(name.as_str(), (kind, value, file));
        }
    }
    let params_at = files[last].spans.section("params");
    let mut timing = [0.0; 18];
    for (slot, (name, kind)) in timing.iter_mut().zip(Timing::PARAMS) {
        *slot = ctx.need_own(name, kind, last, params_at, "the planner's timing")?;
    }
    let mut beliefs = [0.0; Beliefs::PARAMS.len()];
    for (slot, (name, kind)) in beliefs.iter_mut().zip(Beliefs::PARAMS) {
        *slot = ctx.need_own(name, kind, last, params_at, "the planner's beliefs")?;
    }
    let mut replanning = [0.0; Replanning::PARAMS.len()];
    for (slot, (name, kind)) in replanning.iter_mut().zip(Replanning::PARAMS) {
        *slot = ctx.need_own(name, kind, last, params_at, "the planner's replanning")?;
    }

    let goal_specs = merge(files, |f| &f.spec.goals);
    let names: Vec<&str> = goal_specs.keys().map(String::as_str).collect();
    let mut goals = Vec::with_capacity(goal_specs.len());
    for (name, from) in &goal_specs {
        goals.push(compile_goal(&ctx, vocabulary, name, from)?);
    }

    let role_specs = merge(files, |f| &f.spec.roles);
    let role_names: Vec<&str> = role_specs.keys().map(String::as_str).collect();
    let mut roles = Vec::with_capacity(role_specs.len());
    for (name, from) in &role_specs {
        roles.push(compile_role(&ctx, &names, name, from)?);
    }

    let robot_specs = merge(files, |f| &f.spec.robots);
    let mut robots = Vec::new();
    for (digit, from) in &robot_specs {
        let spans = &files[from.file].spans;
        let at = ctx.find(
            from.file,
            &format!("\"{}\"", from.value),
            spans.section("robots"),
        );
        let address = match digit {
            1 => Address::Defender,
            2 => Address::Attacker,
            _ => {
                return Err(ctx.error(
                    from.file,
                    spans.section("robots"),
                    format!("robots: `{digit}` is not a robot's radio target; use 1 or 2"),
                ));
            }
        };
        let Some(role) = role_names.iter().position(|r| r == from.value) else {
            let hint = crate::suggest::nearest(from.value, &role_names)
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            return Err(ctx.error(
                from.file,
                at,
                format!("robot {digit} plays unknown role `{}`{hint}", from.value),
            ));
        };
        robots.push((address, role));
    }
    for (r, (name, from)) in role_specs.iter().enumerate() {
        if !robots.iter().any(|(_, role)| *role == r) {
            return Err(ctx.error(
                from.file,
                files[from.file].spans.roles[name].0,
                format!(
                    "role `{name}` is played by no robot; add it to `robots`, e.g. robots: {{ 1: \"{name}\" }}"
                ),
            ));
        }
    }

    let interrupts = match files
        .iter()
        .enumerate()
        .rev()
        .find(|(_, f)| f.spec.interrupts.is_some())
    {
        Some((file, f)) => f
            .spec
            .interrupts
            .iter()
            .flatten()
            .enumerate()
            .map(|(i, spec)| compile_interrupt(&ctx, &role_names, file, i, spec))
            .collect::<Result<Vec<_>, _>>()?,
        None => Vec::new(),
    };

    let plan = Plan {
        origin: files[last].source.origin.clone(),
        files: files.iter().filter_map(|f| f.path.clone()).collect(),
        file_names: files
            .iter()
            .map(|f| Arc::from(f.source.origin.as_str()))
            .collect(),
        params: ctx
            .params
            .iter()
            .map(|(n, (k, v, _))| (n.to_string(), (*k, *v)))
            .collect(),
        unused: {
            let used = ctx.used.borrow();
            ctx.params
                .keys()
                .filter(|n| !used.contains(**n))
                .map(|n| n.to_string())
                .collect()
        },
        timing: Timing::from_values(timing),
        beliefs: Beliefs::from_values(beliefs),
        replanning: Replanning::from_values(replanning),
        roles,
        robots,
        goals,
        interrupts,
    };
    let mut warnings = check(&ctx, &plan, &role_specs, &goal_specs)?;
    if !plan.roles.is_empty() {
        for robot in [Address::Defender, Address::Attacker] {
            if plan.role_of(robot).is_none() {
                let at = files[last].spans.section("robots");
                let (line, column) = files[last].source.position(at);
                warnings.push(Warning {
                    file: files[last].source.origin.clone(),
                    line,
                    column,
                    message: format!(
                        "robot {robot} plays no role, so it is sent nothing; give it one in `robots`"
                    ),
                });
            }
        }
    }
    Ok((plan, warnings))
}

fn compile_goal(
    ctx: &Ctx<'_>,
    vocabulary: &Vocabulary,
    name: &str,
    from: &From<'_, Vec<StepSpec>>,
) -> Result<Goal, AssetError> {
    let (file, spans) = (from.file, &ctx.files[from.file].spans.goals[name].1);
    let mut steps = Vec::with_capacity(from.value.len());
    for (i, (step, &(when_at, action_at))) in from.value.iter().zip(spans).enumerate() {
        let user = format!("goal `{name}` step {}", i + 1);
        let when = ctx.resolve(&step.when, file, when_at, &user)?;
        let call = &step.action;
        let at = ctx.find(file, &call.name, action_at);
        let Some(entry) = vocabulary.find(&call.name) else {
            let hint = crate::suggest::nearest(&call.name, &vocabulary.names())
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            return Err(ctx.error(
                file,
                at,
                format!("{user}: unknown action `{}`{hint}", call.name),
            ));
        };
        let def = entry.def;
        for written in call.args.keys() {
            if !def.args.iter().any(|a| a.name == written) {
                let known: Vec<&str> = def.args.iter().map(|a| a.name).collect();
                let hint = match crate::suggest::nearest(written, &known) {
                    Some(n) => format!("; did you mean `{n}`?"),
                    None if known.is_empty() => format!("; {} takes none", def.name),
                    None => format!("; it takes {}", known.join(", ")),
                };
                return Err(ctx.error(
                    file,
                    ctx.find(file, written, at),
                    format!("{user}: {} has no argument `{written}`{hint}", def.name),
                ));
            }
        }
        let mut args = Args::default();
        for (slot, a) in args.0.iter_mut().zip(def.args) {
            let who = format!("{user}: {}", def.name);
            *slot = match call.args.get(a.name) {
                Some(arg) => ctx.arg(
                    arg,
                    a.kind,
                    file,
                    ctx.find(file, a.name, at),
                    &format!("{who} argument `{}`", a.name),
                )?,
                None => ctx.need(a.name, a.kind, file, at, &who)?,
            };
        }
        steps.push(Step {
            reasons: logic::failure_labels(&when),
            when,
            action: def.name,
            kind: entry.kind,
            args,
        });
    }
    Ok(Goal {
        name: name.into(),
        steps,
    })
}

fn compile_role(
    ctx: &Ctx<'_>,
    goals: &[&str],
    name: &str,
    from: &From<'_, Vec<RuleSpec>>,
) -> Result<Role, AssetError> {
    let file = from.file;
    let spans = &ctx.files[file].spans.roles[name].1;
    let mut rules = Vec::with_capacity(from.value.len());
    for (i, (rule, &at)) in from.value.iter().zip(spans).enumerate() {
        let user = format!("{name} rule {}", i + 1);
        let goal = goals.iter().position(|g| *g == rule.goal).ok_or_else(|| {
            let hint = crate::suggest::nearest(&rule.goal, goals)
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            ctx.error(
                file,
                ctx.find(file, &format!("\"{}\"", rule.goal), at),
                format!("{user}: unknown goal `{}`{hint}", rule.goal),
            )
        })?;
        rules.push(Rule {
            when: ctx.resolve(&rule.when, file, at, &user)?,
            goal,
            line: ctx.files[file].source.position(at).0,
            file,
        });
    }
    Ok(Role {
        name: name.into(),
        rules,
    })
}

fn compile_interrupt(
    ctx: &Ctx<'_>,
    roles: &[&str],
    file: usize,
    i: usize,
    spec: &InterruptSpec,
) -> Result<Interrupt, AssetError> {
    let at = ctx.files[file].spans.interrupts[i];
    let user = format!("interrupt {}", i + 1);
    let every_at = ctx.find(file, "at_most_every", at);
    let at_most_every = ctx.arg(
        &spec.at_most_every,
        Kind::Time,
        file,
        every_at,
        &format!("{user}: at_most_every"),
    )?;
    let roles = match &spec.roles {
        None => None,
        Some(names) => Some(
            names
                .iter()
                .map(|n| {
                    roles.iter().position(|r| r == n).ok_or_else(|| {
                        ctx.error(
                            file,
                            ctx.find(file, &format!("\"{n}\""), at),
                            format!("{user}: unknown role `{n}`"),
                        )
                    })
                })
                .collect::<Result<Vec<_>, _>>()?,
        ),
    };
    Ok(Interrupt {
        when: ctx.resolve(&spec.when, file, at, &user)?,
        at_most_every,
        roles,
    })
}

/// Coverage (an error) and the warnings.
fn check(
    ctx: &Ctx<'_>,
    plan: &Plan,
    roles: &IndexMap<String, From<'_, Vec<RuleSpec>>>,
    goals: &IndexMap<String, From<'_, Vec<StepSpec>>>,
) -> Result<Vec<Warning>, AssetError> {
    let warning = |file: usize, at: usize, message: String| {
        let (line, column) = ctx.files[file].source.position(at);
        Warning {
            file: ctx.files[file].source.origin.clone(),
            line,
            column,
            message,
        }
    };
    let mut warnings = Vec::new();
    for (f, file) in ctx.files.iter().enumerate() {
        for (at, message) in &file.spans.repeats {
            warnings.push(warning(f, *at, message.clone()));
        }
    }
    // A param of an extended file is a library entry: it may go unused.
    // One the plan's own file sets and nothing reads is most often a
    // misspelling, which would leave the base's value in play unsaid.
    // A base with no roles of its own is all library.
    let last = ctx.files.len() - 1;
    let used = ctx.used.borrow();
    let read: Vec<&str> = used.iter().map(String::as_str).collect();
    let own = if plan.roles.is_empty() {
        &[][..]
    } else {
        &plan.unused[..]
    };
    for name in own {
        if let Some(&at) = ctx.files[last].spans.params.get(name) {
            let hint = crate::suggest::nearest(name, &read)
                .map(|n| format!(" (did you mean `{n}`?)"))
                .unwrap_or_default();
            warnings.push(warning(
                last,
                at,
                format!(
                    "param `{name}` is read by nothing in this plan, so it changes nothing{hint}"
                ),
            ));
        }
    }
    for (role, (name, from)) in plan.roles.iter().zip(roles) {
        let spans = &ctx.files[from.file].spans.roles[name];
        let conds: Vec<&Cond> = role.rules.iter().map(|r| &r.when).collect();
        if let Some(state) = logic::uncovered_state(&conds) {
            return Err(ctx.error(
                from.file,
                spans.0,
                format!("{name}: no rule applies in game state {state:?}; add one, e.g. (when: GameState({state:?}), goal: ...)"),
            ));
        }
        for j in logic::unreachable(&conds) {
            warnings.push(warning(
                from.file,
                spans.1[j],
                format!(
                    "{name} rule {} can never be chosen: earlier rules always apply first",
                    j + 1
                ),
            ));
        }
    }
    for (g, (goal, (name, from))) in plan.goals.iter().zip(goals).enumerate() {
        let at = ctx.files[from.file].spans.goals[name].0;
        let conds: Vec<&Cond> = goal.steps.iter().map(|s| &s.when).collect();
        if logic::can_all_fail(&conds) {
            warnings.push(warning(from.file, at, format!("goal `{name}`: all its actions can be inapplicable at once (then the robot does nothing)")));
        }
        // A goal of an extended file is a library entry: it may go unused.
        let own = from.file == last;
        if own
            && !plan
                .roles
                .iter()
                .flat_map(|r| &r.rules)
                .any(|r| r.goal == g)
        {
            warnings.push(warning(
                from.file,
                at,
                format!("goal `{name}` is chosen by no rule"),
            ));
        }
    }
    Ok(warnings)
}
