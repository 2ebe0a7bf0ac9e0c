//! `crab check` and `crab explain`: plans checked, and one decision explained by the planner's own systems.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::Args;

use super::PlanRef;
use crate::plan::decision::{Explanation, LastDecision};
use crate::plan::scene::Scene;

/// Arguments of `crab check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Plans: paths, or bare names such as `game` for `plans/game.ron`.
    #[arg(value_name = "PLAN", required = true, value_parser = super::ranges::Clipped(PlanRef::parse))]
    pub plans: Vec<PlanRef>,
}

/// Run `crab check`: every plan is checked; exit 2 if any has an error.
pub fn check(args: &CheckArgs) -> Result<ExitCode> {
    let mut failed = false;
    for plan in &args.plans {
        let path = match find(plan) {
            Ok(path) => path,
            Err(e) => {
                eprintln!("{}", crate::suggest::clip_quoted(&format!("{e:#}")));
                failed = true;
                continue;
            }
        };
        match crate::plan::load(&path) {
            Ok((compiled, warnings)) => {
                for w in &warnings {
                    println!("{w}");
                }
                let roles: Vec<String> = compiled
                    .roles
                    .iter()
                    .map(|r| format!("{} {} rules", r.name, r.rules.len()))
                    .collect();
                let extends = if compiled.file_names.len() > 1 {
                    format!(
                        " (with {})",
                        compiled.file_names[..compiled.file_names.len() - 1].join(", ")
                    )
                } else {
                    String::new()
                };
                println!(
                    "{}{extends}: ok: {} params; {}; {} goals; {} interrupts; {} warnings",
                    path.display(),
                    compiled.params.len(),
                    roles.join(", "),
                    compiled.goals.len(),
                    compiled.interrupts.len(),
                    warnings.len()
                );
            }
            Err(e) => {
                eprintln!("{}", crate::suggest::clip_quoted(&e.to_string()));
                failed = true;
            }
        }
    }
    Ok(if failed {
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    })
}

/// Find a plan file from its name or path.
fn find(plan: &PlanRef) -> Result<PathBuf> {
    plan.refuse_non_file()?;
    let tried = plan.candidates();
    match tried.iter().find(|p| p.is_file()) {
        Some(p) => Ok(p.clone()),
        None => bail!("{}: no such plan file", tried[0].display()),
    }
}

/// Arguments of `crab explain`.
#[derive(Debug, Args)]
pub struct ExplainArgs {
    /// The plan: a path, or a bare name such as `game`.
    #[arg(long, value_name = "PLAN", value_parser = super::ranges::Clipped(PlanRef::parse))]
    pub plan: PlanRef,
    /// The scene file (see docs/plans.md for the scene format).
    #[arg(long, value_name = "SCENE")]
    pub scene: PathBuf,
    /// Print a JSON array, one object per robot.
    #[arg(long)]
    pub json: bool,
}

/// Run `crab explain`: one decision for each of our robots in the scene.
pub fn explain(args: &ExplainArgs) -> Result<ExitCode> {
    let path = find(&args.plan)?;
    let (plan, _) = crate::plan::load(&path)?;
    let scene = Scene::load(&args.scene)?;
    let pitch = crate::world::Pitch::built_in(0)?;
    let decisions: Vec<LastDecision> = crate::plan::explain::explain_scene(
        &plan,
        &scene,
        &pitch,
        &crate::world::WorldParams::default(),
    )
    .into_iter()
    .map(|(_, d)| d)
    .collect();
    if decisions.is_empty() {
        bail!(
            "{}: none of our robots ({:?}) is in the scene",
            args.scene.display(),
            scene.our_color
        );
    }
    if args.json {
        let list: Vec<_> = decisions
            .iter()
            .filter_map(|d| d.explanation.as_ref())
            .collect();
        println!("{}", serde_json::to_string(&list)?);
    } else {
        for e in decisions.iter().filter_map(|d| d.explanation.as_ref()) {
            print!("{}", render(e));
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The text form of an explanation.
pub fn render(e: &Explanation) -> String {
    let mut out = format!(
        "{}: goal {} (rule {}, {} line {})\n",
        e.role, e.goal, e.rule, e.rule_file, e.rule_line
    );
    for c in &e.considered {
        match &c.failed {
            Some(why) => out += &format!("  {:<20} skipped: {why}\n", c.action),
            None => out += &format!("  {:<20} taken\n", c.action),
        }
    }
    if e.action.is_none() {
        out += "  no action applies\n";
    }
    out += &format!(
        "  sends: {}\n  next decision in {:.2} s\n",
        e.instructions, e.delay
    );
    out
}
