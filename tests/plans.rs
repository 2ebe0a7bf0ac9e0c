//! Plan files: the shipped ones compile; broken ones fail with their message
//! and position; `crab check` reports them as people and scripts expect.

use std::path::Path;
use std::process::Command;

use tractor_crab::plan;

/// Every `.ron` file under `dir`, recursively.
fn ron_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            ron_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "ron") {
            out.push(path);
        }
    }
}

#[test]
fn every_shipped_plan_compiles_without_warnings() {
    let mut files = Vec::new();
    ron_files(Path::new("plans"), &mut files);
    files.sort();
    let mut roles_seen = 0;
    for path in &files {
        let (compiled, warnings) = plan::load(path).unwrap_or_else(|e| panic!("{e}"));
        assert!(warnings.is_empty(), "{}: {warnings:?}", path.display());
        // A base that others extend has no roles of its own; a plan has both.
        if !compiled.roles.is_empty() {
            // Each robot plays a role with rules (by any name: an opponent
            // may give both robots one role).
            for robot in [
                tractor_crab::protocol::Address::Defender,
                tractor_crab::protocol::Address::Attacker,
            ] {
                assert!(
                    compiled
                        .role_of(robot)
                        .is_some_and(|r| !compiled.roles[r].rules.is_empty()),
                    "{}: robot {robot}",
                    path.display()
                );
            }
            roles_seen += 1;
        }
    }
    let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    assert!(
        names.contains(&"plans/opponents/basic.ron".to_string()),
        "the walk goes into folders: {names:?}"
    );
    assert!(
        roles_seen >= 4,
        "game, both drills and the opponent: {names:?}"
    );
}

#[test]
fn the_seed_plan_follows_figure_3() {
    let (p, _) = plan::load(Path::new("plans/seed.ron")).unwrap();
    let goals: Vec<&str> = p
        .role("defender")
        .unwrap()
        .rules
        .iter()
        .map(|r| p.goals[r.goal].name.as_ref())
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
    // Params are typed and in run-time units: degrees became radians.
    assert!((p.timing.rotation_threshold - 0.1).abs() < 1e-3);
    assert_eq!(p.beliefs.defend_radius, 500.0);
    assert_eq!(p.timing.close_time, 1.3);
    let files: Vec<&str> = p.file_names.iter().map(|f| f.as_ref()).collect();
    assert_eq!(files, ["plans/common.ron", "plans/seed.ron"]);
    assert_eq!(p.interrupts.len(), 1);
    assert_eq!(p.interrupts[0].at_most_every, 2.0);
}

/// Each broken plan, the file and position of its error and words from its
/// message (the file is the plan's own unless it names another).
const INVALID: [(&str, &str, &str); 20] = [
    ("syntax_error", "8:9", "Expected comma"),
    ("unknown_action", "29:42", "did you mean `Wiggle`?"),
    (
        "unknown_precondition",
        "29:20",
        "did you mean `GrabbersOpen`?",
    ),
    (
        "wrong_argument_type",
        "28:29",
        "FacingBall takes an angle (Deg), not a length (Mm)",
    ),
    (
        "param_of_the_wrong_unit",
        "28:29",
        "FacingBall needs param `defend_radius` as an angle (Deg), but it is a length (Mm)",
    ),
    (
        "missing_game_state_coverage",
        "22:9",
        "attacker: no rule applies in game state Normal",
    ),
    (
        "unknown_param",
        "19:20",
        "needs param `idle_distnce`, a length (Mm), which is not in `params` (did you mean `idle_distance`?)",
    ),
    (
        "unknown_goal",
        "20:34",
        "unknown goal `Defnd`; did you mean `Defend`?",
    ),
    (
        "missing_param",
        "28:42",
        "Wiggle needs param `wiggle_amplitude`",
    ),
    (
        "interrupt_missing_param",
        "6:16",
        "interrupt 1: BallWithin needs param `close_by`",
    ),
    (
        "negative_time",
        "6:9",
        "param `replan_limit` is a negative time (-4); give 0 or more",
    ),
    (
        "zero_speed",
        "5:15",
        "param `reach_speed` is zero, and must be more: time to reach divides by it",
    ),
    (
        "negative_argument",
        "11:57",
        "GoToStaticBall argument `catch_distance` is a negative length (-150); give 0 or more",
    ),
    (
        "action_argument_unit",
        "11:57",
        "GoToStaticBall argument `catch_distance` takes a length (Mm), not an angle (Deg)",
    ),
    (
        "unknown_action_argument",
        "12:57",
        "GoToStaticBall has no argument `catch_distanse`; did you mean `catch_distance`?",
    ),
    (
        "extends_cycle",
        "cycle/back.ron:4:5",
        "`extends` makes a cycle: tests/plans/invalid/extends_cycle.ron extends tests/plans/invalid/cycle/back.ron extends tests/plans/invalid/extends_cycle.ron",
    ),
    (
        "extends_missing",
        "3:5",
        "extends `no_such_base.ron`: cannot read tests/plans/invalid/no_such_base.ron",
    ),
    (
        "role_without_robot",
        "8:9",
        "role `keeper` is played by no robot",
    ),
    (
        "param_changes_unit",
        "5:9",
        "param `replan_arrived` is a time (S) here, but tests/plans/base.ron:36:9 gives it as a length (Mm)",
    ),
    (
        "extended_file_error",
        "broken/base.ron:6:22",
        "Unexpected variant named `Sec` in enum `Quantity`",
    ),
];

#[test]
fn broken_plans_fail_with_their_message_and_position() {
    let mut files: Vec<String> = std::fs::read_dir("tests/plans/invalid")
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().is_file())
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
        let place = if at.contains(".ron:") {
            format!("tests/plans/invalid/{at}: ")
        } else {
            format!("{path}:{at}: ")
        };
        assert!(err.starts_with(&place), "{name}: {err}");
        assert!(err.contains(words), "{name}: {err}");
    }
}

#[test]
fn a_plan_over_the_size_limit_is_refused_without_reading_it_all() {
    // /dev/zero never ends: reading it whole would exhaust memory. It is
    // no regular file, so it is not read at all.
    let err = plan::load(Path::new("/dev/zero")).unwrap_err().to_string();
    assert!(err.contains("is not a regular file (a device)"), "{err}");
    // A regular file over the limit is refused unread.
    let path = std::env::temp_dir().join(format!("crab-big-plan-{}.ron", std::process::id()));
    std::fs::write(&path, "x".repeat((1 << 20) + 1)).expect("write");
    let err = plan::load(&path).unwrap_err().to_string();
    std::fs::remove_file(&path).expect("remove");
    assert!(
        err.contains("longer than the 1048576 bytes allowed"),
        "{err}"
    );
    let big = format!("(params: {{}}) // {}", "x".repeat(1 << 20));
    let err = plan::compile(&big, "big.ron").unwrap_err().to_string();
    assert!(err.starts_with("big.ron: longer than"), "{err}");
}

#[test]
fn a_missing_param_is_an_error_not_zero() {
    // Before params were resolved at compile time, a plan without
    // `heading_to_goal` checked as ok and its interrupt read 0 degrees.
    let text = std::fs::read_to_string("plans/common.ron")
        .unwrap()
        .replace("\"heading_to_goal\": Deg(22.92),", "");
    let err = plan::compile(&text, "plans/common-without.ron")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("interrupt 1: BallHeadingToOurGoal needs param `heading_to_goal`"),
        "{err}"
    );
}

#[test]
fn a_planner_param_of_the_wrong_unit_is_an_error_at_its_entry() {
    // The planner fixes the units of its own params (timing, beliefs,
    // replanning): the error points where the value is written, not at
    // the start of `params`.
    let text = std::fs::read_to_string("plans/common.ron")
        .unwrap()
        .replace("\"replan_arrived\": Mm(0),", "\"replan_arrived\": S(0.5),");
    let line = text
        .lines()
        .position(|l| l.contains("\"replan_arrived\""))
        .expect("the entry")
        + 1;
    let err = plan::compile(&text, "plans/common-seconds.ron")
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with(&format!("plans/common-seconds.ron:{line}:9: ")),
        "{err}"
    );
    assert!(
        err.contains("the planner's replanning needs param `replan_arrived` as a length (Mm), but it is a time (S)"),
        "{err}"
    );
}

/// A plan that loads, and its warnings as `line:col: message`.
fn with_warnings(path: &str) -> (tractor_crab::plan::Plan, Vec<String>) {
    let (plan, warnings) = plan::load(Path::new(path)).unwrap();
    let texts = warnings
        .iter()
        .map(|w| format!("{}:{}: {}", w.line, w.column, w.message))
        .collect();
    (plan, texts)
}

#[test]
fn warnings_do_not_stop_a_plan() {
    let (_, texts) = with_warnings("tests/plans/warnings.ron");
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
    // Nothing reads the misspelt param; its warning is at its entry and
    // names the param it meant. The base's params this plan leaves unread
    // are a library's, and say nothing.
    let unread: Vec<&String> = texts
        .iter()
        .filter(|t| t.contains("read by nothing"))
        .collect();
    assert_eq!(
        unread,
        [
            "17:9: param `defend_radus` is read by nothing in this plan, so it changes nothing (did you mean `defend_radius`?)"
        ],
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
        out.contains("plans/game.ron (with plans/common.ron): ok: 88 params; defender 11 rules, attacker 8 rules; 10 goals; 1 interrupts"),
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
        err.contains("tests/plans/invalid/unknown_goal.ron:20:34: defender rule 3: unknown goal"),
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
        String::from_utf8_lossy(&o.stdout).contains("warnings.ron:24:14: warning: defender rule 4")
    );
    // A match run refuses a broken plan before anything runs.
    let o = Command::new(crab)
        .args(["--plan", "tests/plans/invalid/unknown_param.ron"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown_param.ron:19:20:"));
}

#[test]
fn the_plan_reference_names_every_action_argument_and_planner_param() {
    let doc = std::fs::read_to_string("docs/plans.md").unwrap();
    for entry in tractor_crab::plan::actions::built_in_vocabulary().entries() {
        assert!(
            doc.contains(&format!("`{}`", entry.def.name)),
            "{}",
            entry.def.name
        );
        for arg in entry.def.args {
            assert!(
                doc.contains(&format!("`{}`", arg.name)),
                "{}: {}",
                entry.def.name,
                arg.name
            );
        }
    }
    let planner = tractor_crab::plan::params::Timing::PARAMS
        .iter()
        .chain(&tractor_crab::plan::params::Beliefs::PARAMS);
    for (name, _) in planner {
        assert!(doc.contains(&format!("`{name}`")), "{name}");
    }
}

#[test]
fn a_key_written_twice_is_a_warning_where_it_is_repeated() {
    // Was: `crab check` accepted a repeated param key without a word.
    let (plan, texts) = with_warnings("tests/plans/repeated.ron");
    for want in [
        "8:9: params: `first_decision` is written twice; the last one counts",
        "13:9: roles: `attacker` is written twice",
        "21:9: goals: `Hold` is written twice",
        "robots: robot 1's role is written twice",
        "goal `GetBall` step 1: GoToStaticBall's argument `catch_distance` is written twice",
    ] {
        assert!(texts.iter().any(|t| t.contains(want)), "{want}: {texts:?}");
    }
    // The last one counts, as RON reads it.
    let first = plan.params.get("first_decision").expect("param");
    assert!(format!("{first:?}").contains("2.0"), "{first:?}");
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["check", "tests/plans/repeated.ron"])
        .output()
        .unwrap();
    assert!(o.status.success(), "warnings do not fail the check");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(
            "tests/plans/repeated.ron:8:9: warning: params: `first_decision` is written twice"
        ),
        "{out}"
    );
    // A match names the file the warning is in, not the plan that
    // extends it (it named the plan's own path).
    let dir = std::env::temp_dir().join(format!("crab-warned-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let leaf = dir.join("leaf.ron");
    let base = std::fs::canonicalize("tests/plans/repeated.ron").unwrap();
    std::fs::write(
        &leaf,
        format!("(extends: {:?})", base.display().to_string()),
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["sim", "--plan", &leaf.to_string_lossy()])
        .args(["--matches", "1", "--minutes", "0.02"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("repeated.ron:8:9: params: `first_decision` is written twice")
            && !err.contains("leaf.ron:8:9"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
