//! Plan files: the shipped ones compile; broken ones fail with their message
//! and position; `crab check` reports them as people and scripts expect.

use std::path::Path;
use std::process::Command;

use tractor_crab::plan;

#[test]
fn every_shipped_plan_compiles_without_warnings() {
    let mut seen = 0;
    for entry in std::fs::read_dir("plans").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let (compiled, warnings) = plan::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(warnings.is_empty(), "{}: {warnings:?}", path.display());
            assert!(!compiled.defender.is_empty() && !compiled.attacker.is_empty());
            seen += 1;
        }
    }
    assert!(seen >= 3, "game, defend_drill and grab_drill");
}

#[test]
fn the_game_plan_follows_figure_3() {
    let (p, _) = plan::load(Path::new("plans/game.ron")).unwrap();
    let goals: Vec<&str> = p
        .defender
        .iter()
        .map(|r| p.goals[r.goal].name.as_str())
        .collect();
    assert_eq!(
        goals,
        [
            "Hold",
            "Hold",
            "Hold",
            "PenaltyDefend",
            "Hold",
            "Pass",
            "Idle",
            "GetBall",
            "Defend"
        ]
    );
    // Params are in run-time units: degrees became radians.
    assert!((p.param("rotation_threshold") - 0.1).abs() < 1e-3);
    assert_eq!(p.param("defend_radius"), 500.0);
}

/// Each broken plan, the position of its error and words from its message.
const INVALID: [(&str, &str, &str); 9] = [
    ("syntax_error", "6:9", "Expected comma"),
    ("unknown_action", "28:42", "did you mean `Wiggle`?"),
    (
        "unknown_precondition",
        "28:20",
        "did you mean `GrabbersOpen`?",
    ),
    (
        "wrong_argument_type",
        "27:29",
        "FacingBall takes an angle (Deg), not a length (Mm)",
    ),
    (
        "param_of_the_wrong_unit",
        "27:29",
        "param `defend_radius` is a length (Mm)",
    ),
    (
        "missing_game_state_coverage",
        "21:9",
        "attacker: no rule applies in game state Normal",
    ),
    (
        "unknown_param",
        "18:20",
        "unknown param `idle_distnce`; did you mean `idle_distance`?",
    ),
    (
        "unknown_goal",
        "19:34",
        "unknown goal `Defnd`; did you mean `Defend`?",
    ),
    (
        "missing_param",
        "27:42",
        "Wiggle needs param `wiggle_amplitude`",
    ),
];

#[test]
fn broken_plans_fail_with_their_message_and_position() {
    let mut files: Vec<String> = std::fs::read_dir("tests/plans/invalid")
        .unwrap()
        .map(|e| {
            e.unwrap()
                .path()
                .file_stem()
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    files.sort();
    let mut named: Vec<&str> = INVALID.iter().map(|(n, ..)| *n).collect();
    named.sort();
    assert_eq!(files, named, "every file has an expectation");
    for (name, at, words) in INVALID {
        let path = format!("tests/plans/invalid/{name}.ron");
        let err = plan::load(Path::new(&path)).unwrap_err().to_string();
        assert!(err.starts_with(&format!("{path}:{at}: ")), "{name}: {err}");
        assert!(err.contains(words), "{name}: {err}");
    }
}

#[test]
fn warnings_do_not_stop_a_plan() {
    let (_, warnings) = plan::load(Path::new("tests/plans/warnings.ron")).unwrap();
    let texts: Vec<String> = warnings
        .iter()
        .map(|w| format!("{}:{}: {}", w.line, w.column, w.message))
        .collect();
    assert!(
        texts
            .iter()
            .any(|t| t.contains("defender rule 4 can never be chosen")),
        "{texts:?}"
    );
    assert!(
        texts
            .iter()
            .any(|t| t.contains("goal `Defend`: all its actions can be inapplicable")),
        "{texts:?}"
    );
    assert!(
        texts
            .iter()
            .any(|t| t.contains("goal `Unused` is chosen by no rule")),
        "{texts:?}"
    );
}

#[test]
fn crab_check_prints_summaries_or_errors() {
    let crab = env!("CARGO_BIN_EXE_crab");
    let o = Command::new(crab)
        .args(["check", "game", "plans/defend_drill.ron", "grab_drill"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("plans/game.ron: ok: 22 params; defender 9 rules, attacker 8 rules; 10 goals"),
        "{out}"
    );
    assert_eq!(out.lines().count(), 3);
    let o = Command::new(crab)
        .args([
            "check",
            "game",
            "tests/plans/invalid/unknown_goal.ron",
            "no_such_plan",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("tests/plans/invalid/unknown_goal.ron:19:34: defender rule 3: unknown goal"),
        "{err}"
    );
    assert!(
        err.contains("plans/no_such_plan.ron: no such plan file"),
        "{err}"
    );
    let o = Command::new(crab)
        .args(["check", "tests/plans/warnings.ron"])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("warnings.ron:21:14: warning: defender rule 4")
    );
    // A match run refuses a broken plan before anything runs.
    let o = Command::new(crab)
        .args(["--plan", "tests/plans/invalid/unknown_param.ron"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown_param.ron:18:20:"));
}
