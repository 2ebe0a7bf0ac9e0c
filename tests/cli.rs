//! The `crab` binary as scripts and people use it: output forms and exit codes.

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn crab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(args)
        .output()
        .expect("crab runs")
}

fn crab_stdin(args: &[&str], input: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("crab runs");
    child.stdin.take().unwrap().write_all(input).unwrap();
    child.wait_with_output().unwrap()
}

/// `crab packet encode --to 1 --from c` followed by `rest`.
fn encode_1c(rest: &[&str]) -> Output {
    crab(&[&["packet", "encode", "--to", "1", "--from", "c"], rest].concat())
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn encode_prints_the_line_and_a_newline() {
    let o = encode_1c(&["GRABBER_OPEN"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), "1cBg08\n");
    // Unquoted words, a negative argument and degrees.
    let o = encode_1c(&["SPIN", "-90deg;", "KICK", "100"]);
    assert_eq!(stdout(&o), "1cA+jqBGQAHO\n", "{}", stderr(&o));
    let o = crab(&[
        "packet", "encode", "--to", "2", "--from", "c", "--hex", "02 38 ff",
    ]);
    assert_eq!(stdout(&o), "2cAjj/VA\n");
    let o = crab(&[
        "packet", "encode", "--to", "d", "--from", "1", "--text", "hi",
    ]);
    assert_eq!(stdout(&o), "d1aGkjz\n");
}

#[test]
fn encode_errors_exit_2_and_print_nothing() {
    for (to, from, rest) in [
        ("1", "c", &["STRAT 5"][..]),
        ("1", "c", &[]),
        ("1", "c", &["--hex", "06", "WAIT 1"]),
        ("x", "c", &["--hex", "06"]),
        ("1", "d", &["--hex", "06"]),
        ("1", "c", &["--hex", "0"]),
        ("1", "c", &["--hex", ""]),
        ("1", "c", &["--text", "hi"]),
        ("c", "1", &["WAIT 1"]),
    ] {
        let args = [&["packet", "encode", "--to", to, "--from", from], rest].concat();
        let o = crab(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{args:?}");
        assert!(!stderr(&o).is_empty(), "{args:?}");
    }
    let o = encode_1c(&["WAIT 1; STRAT 5"]);
    assert!(stderr(&o).contains("did you mean STRAIT"), "{}", stderr(&o));
}

#[test]
fn decode_json_is_one_object() {
    let o = crab(&["packet", "decode", "1cBgI4/wMYFQRkAAD6AAFkAAcBG", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(out.lines().count(), 1);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        v,
        serde_json::json!({
            "kind": "data", "target": "1", "source": "c",
            "payload_hex": "060238ff03181504640000fa0001640007", "checksum": "BG",
            "instructions": ["GRABBER_OPEN", "STRAIT -200", "SPIN 5400", "KICK 100",
                             "WAIT 250", "BRAKE 100", "GRABBER_CLOSE"]
        })
    );
    let v: serde_json::Value =
        serde_json::from_str(&stdout(&crab(&["packet", "decode", "--json", "c$08"]))).unwrap();
    assert_eq!(v["kind"], "ack");
    assert_eq!(v["target"], "c");
    assert_eq!(v["checksum"], "08");
    assert!(v.get("source").is_none());
    let v: serde_json::Value = serde_json::from_str(&stdout(&crab(&[
        "packet",
        "decode",
        "--json",
        "e2b3ZlcmZsb3ceZ",
    ])))
    .unwrap();
    assert_eq!(v["message"], "overflow");
    assert_eq!(v["source"], "2");
    assert!(v.get("instructions").is_none());
}

#[test]
fn decode_text_form_and_terminators() {
    let o = crab(&["packet", "decode", "2cAjj/VA\r\n"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("data packet to 2 (attacker) from c (computer)"),
        "{out}"
    );
    assert!(out.contains("instructions: STRAIT -200"), "{out}");
    assert!(crab(&["packet", "decode", "2cAjj/VA\n"]).status.success());
}

#[test]
fn invalid_lines_exit_1_with_a_one_line_reason() {
    for (line, reason) in [
        ("1cBg09", "bad checksum"),
        ("1c!g08", "bad character"),
        ("1cB", "too short"),
        ("1cBgsY8", "unknown opcode 0x0b at offset 1"),
        ("1cAgEx8", "truncated argument"),
        ("2cAjj/VA\r", "bad character"),
        ("", "too short"),
    ] {
        let o = crab(&["packet", "decode", line]);
        assert_eq!(o.status.code(), Some(1), "{line:?}: {}", stdout(&o));
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{line:?}: {err}");
        assert!(err.contains(reason), "{line:?}: {err}");
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn decode_reads_a_capture_from_stdin() {
    let o = crab_stdin(
        &["packet", "decode", "-", "--json"],
        b"1cBg08\r\nnoise\r\nc$08\r\n2cAjj/VA",
    );
    assert_eq!(o.status.code(), Some(1));
    let kinds: Vec<serde_json::Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(kinds.len(), 3);
    assert_eq!(kinds[2]["instructions"][0], "STRAIT -200");
    assert!(stderr(&o).contains("line 2: invalid"), "{}", stderr(&o));
    let o = crab_stdin(&["packet", "decode", "-"], b"1cBg08\nc$08\n");
    assert!(o.status.success());
}

#[test]
fn logging_levels_and_purple() {
    // An undecodable robot payload is encoded anyway, with a warning.
    let o = encode_1c(&["--hex", "ff"]);
    assert_eq!(stdout(&o), "1c/wKs\n");
    let err = stderr(&o);
    assert!(
        err.contains("WARN") && err.contains("unknown opcode"),
        "{err}"
    );
    assert!(!err.contains("\x1b["));
    let err = stderr(&encode_1c(&["--hex", "ff", "-z"]));
    assert!(
        err.starts_with("\x1b[35m") && err.contains("\x1b[0m"),
        "{err:?}"
    );
    let o = encode_1c(&["--hex", "ff", "-l", "error"]);
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
}

#[test]
fn bad_flags_and_missing_files_exit_2() {
    // Value checks are clap's (unit-tested in src/cli.rs); one shows the status.
    // Files are checked before anything runs.
    for args in [
        &["-c", "green"][..],
        &["--plan", "no_such_plan"],
        &["--pitch", "/no/such/pitch.ron"],
        &["-1", "/dev/no-such-tty"],
        &["packet", "decode"],
    ] {
        let o = crab(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    let o = crab(&["-2", "/dev/no-such-tty"]);
    assert!(stderr(&o).contains("attacker") && stderr(&o).contains("ls /dev/ttyACM*"));
}

#[test]
fn help_lists_every_appendix_c_flag() {
    let o = crab(&["--help"]);
    assert!(o.status.success());
    let help = stdout(&o);
    for flag in [
        "-h, --help",
        "-z, --visible",
        "-1, --defender",
        "-2, --attacker",
        "-l, --logging",
        "-c, --color",
        "-p, --plan",
        "-g, --goal",
        "--pitch",
        "packet",
    ] {
        assert!(help.contains(flag), "{flag} missing from:\n{help}");
    }
}

#[test]
fn a_checked_configuration_is_summarised() {
    let o = crab(&[
        "-c", "b", "-g", "left", "--pitch", "0", "-p", "game", "--camera", "none",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("blue") && stdout(&o).contains("room 3.D03"));
}

#[test]
fn explain_shows_low_level_commands() {
    let o = crab(&["packet", "explain", "1cBgI4/wMYFQRkAAbY"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.starts_with("packet to 1 from c: 4 instructions\nGRABBER_OPEN\n"),
        "{out}"
    );
    assert!(
        out.contains("825802   GRABBER_OPEN 600     uninterruptible"),
        "{out}"
    );
    assert!(
        out.contains("7f       NOP                  interruptible"),
        "{out}"
    );
    let o = crab(&["packet", "explain", "--hex", "07", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let commands: Vec<_> = v["instructions"][0]["commands"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["command"].as_str().unwrap().to_string(),
                c["uninterruptible"].as_bool().unwrap(),
            )
        })
        .collect();
    assert_eq!(v["instructions"][0]["instruction"], "GRABBER_CLOSE");
    assert_eq!(
        commands,
        [
            ("GRABBER_CLOSE 400".to_string(), true),
            ("GRABBER_OPEN 100".to_string(), true),
            ("GRABBER_FORCE 600".to_string(), true),
            ("GRABBER_CLOSE 200".to_string(), true),
            ("NOP".to_string(), false),
        ]
    );
    let o = crab(&["packet", "explain", "c$08"]);
    assert_eq!(o.status.code(), Some(1));
    let o = crab(&[
        "packet",
        "explain",
        "--hex",
        "06",
        "--profile",
        "/no/such.ron",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_live_run_takes_operator_commands_until_end_of_input() {
    let o = crab_stdin(
        &["-c", "y", "-g", "right", "--pitch", "1", "--camera", "none"],
        b"kickoff them\nswitch\nstop\nswitch\npenalty us\nkickof us\nplay\n",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (out, err) = (stdout(&o), stderr(&o));
    assert!(
        out.contains("control loop at 30 ticks a second on pitch 1"),
        "{out}"
    );
    assert!(out.contains("did you mean kickoff"), "{out}");
    // The console's guard: ends are changed only while stopped.
    assert!(
        out.contains("switch: not while the game is in their kickoff: stop first"),
        "{out}"
    );
    assert_eq!(err.matches("sides switched").count(), 1, "{err}");
    for line in [
        "game state: Stopped -> Kickoff(Them)",
        "game state: Kickoff(Them) -> Stopped",
        "game state: Stopped -> Penalty(Us)",
        "game state: Penalty(Us) -> Normal",
        "sides switched: our goal is now on the Left",
        "operator input ended",
    ] {
        assert!(err.contains(line), "{line} missing from:\n{err}");
    }
    let o = crab(&["--world", "Cargo.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("Cargo.toml:1:"), "{}", stderr(&o));
}

/// The subcommands `crab --help` lists, from the command line's definition.
fn subcommands() -> Vec<String> {
    use clap::CommandFactory;
    tractor_crab::cli::Cli::command()
        .get_subcommands()
        .map(|c| c.get_name().to_string())
        .collect()
}

fn read(path: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn the_readmes_command_table_is_crabs_subcommands() {
    let readme = read("README.md");
    let table = readme
        .split("## Commands")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("README.md has a Commands section");
    // `crab x` in the first column of each row, bar `crab` and `crab --sim`.
    let mut listed: Vec<String> = table
        .lines()
        .filter_map(|l| l.strip_prefix("| `crab "))
        .filter_map(|l| l.split('`').next())
        .filter(|c| !c.starts_with('-'))
        .map(str::to_string)
        .collect();
    listed.sort();
    let mut actual = subcommands();
    actual.sort();
    assert_eq!(
        listed, actual,
        "README.md's command table against crab --help"
    );
    // And `crab --help` itself lists them.
    let help = stdout(&crab(&["--help"]));
    for c in &actual {
        assert!(
            help.contains(&format!("  {c} ")),
            "{c} missing from crab --help"
        );
    }
}

#[test]
fn docs_cli_names_every_subcommand_and_long_flag() {
    use clap::CommandFactory;
    let doc = read("docs/cli.md");
    fn walk(cmd: &clap::Command, path: &str, doc: &str) {
        for arg in cmd.get_arguments() {
            if let Some(long) = arg.get_long() {
                assert!(
                    doc.contains(&format!("--{long}")),
                    "docs/cli.md does not name --{long} of `{path}`"
                );
            }
        }
        for sub in cmd.get_subcommands() {
            let name = format!("{path} {}", sub.get_name());
            assert!(
                doc.contains(&format!("`{name}`")),
                "docs/cli.md does not name `{name}`"
            );
            walk(sub, &name, doc);
        }
    }
    walk(&tractor_crab::cli::Cli::command(), "crab", &doc);
}

/// `crab sim ARGS --jobs JOBS`'s sweep table, without the header line
/// that names the jobs.
fn sweep_table(args: &[&str], jobs: &str) -> Vec<String> {
    let mut all = vec!["sim", "--plan", "plans/game.ron"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--jobs", jobs]);
    let o = crab(&all);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    stdout(&o)
        .lines()
        .skip_while(|l| !l.starts_with("values"))
        .map(String::from)
        .collect()
}

#[test]
fn a_sweep_is_the_same_table_with_one_job_or_two() {
    let args = [
        "--matches",
        "2",
        "--minutes",
        "0.3",
        "--sweep",
        "close_time=S(1.0)..S(1.3):2",
    ];
    let one = sweep_table(&args, "1");
    assert_eq!(one.len(), 3, "{one:?}");
    assert!(
        one.iter().any(|l| l.starts_with("close_time=S(1.3)")),
        "{one:?}"
    );
    assert_eq!(one, sweep_table(&args, "2"));
}

#[test]
fn a_drill_sweeps_a_param_ranked_by_what_it_drills() {
    let args = [
        "--drill",
        "grab",
        "--trials",
        "6",
        "--sweep",
        "catch_distance=Mm(200)..Mm(500):2",
    ];
    let one = sweep_table(&args, "1");
    assert_eq!(one.len(), 3, "{one:?}");
    assert!(
        one[0].contains("grabbed") && one[0].contains("median"),
        "{one:?}"
    );
    // The plan's own 200 mm grabs; from 500 mm the arms cannot reach, so
    // the param reached the drill's plan, and the better row comes first.
    assert!(one[1].starts_with("catch_distance=Mm(200)"), "{one:?}");
    assert!(one[1].contains("6/6"), "{one:?}");
    assert!(one[2].starts_with("catch_distance=Mm(500)"), "{one:?}");
    assert!(!one[2].contains("6/6"), "{one:?}");
    assert_eq!(one, sweep_table(&args, "2"));
}

#[test]
fn a_drill_refuses_what_only_matches_have() {
    for extra in [
        &["--matches", "3"][..],
        &["--opponent", "plans/opponents/rush.ron"],
        &["--record", "/tmp/crab-drill-record"],
    ] {
        let mut args = vec!["sim", "--plan", "plans/game.ron", "--drill", "grab"];
        args.extend_from_slice(extra);
        let o = crab(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("cannot be used with"),
            "{extra:?}: {}",
            stderr(&o)
        );
        assert!(!stdout(&o).contains("grab drill"), "{extra:?}: ran");
    }
    let o = crab(&[
        "sim",
        "--plan",
        "plans/game.ron",
        "--drill",
        "grab",
        "--sweep",
        "slow_sped=100..200:2",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("did you mean slow_speed"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_bad_sweep_exits_2_before_any_match() {
    for (arg, why) in [
        ("close_tme=S(1)..S(2):2", "did you mean close_time"),
        ("close_time=Mm(1)..Mm(2):2", "Time"),
        ("pass_margin=Mm(1)..Mm(2):2", "nothing in the plan reads"),
        ("close_time=S(2)..S(1):2", "low first"),
        ("close_time=S(1)..S(2):0", "1 to 1000"),
        ("close_time=S(1)..S(2):1001", "1 to 1000"),
    ] {
        let o = crab(&["sim", "--plan", "plans/game.ron", "--sweep", arg]);
        assert_eq!(o.status.code(), Some(2), "{arg}: {}", stderr(&o));
        assert!(stderr(&o).contains(why), "{arg}: {}", stderr(&o));
        assert!(!stdout(&o).contains("values"), "{arg}: played");
    }
}

#[test]
fn a_robot_profile_that_does_not_load_exits_2_before_the_run() {
    let o = crab(&[
        "--plan",
        "game",
        "--robot-profile",
        "/no/such/profile.ron",
        "--camera",
        "none",
        "--no-console",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("/no/such/profile.ron"),
        "{}",
        stderr(&o)
    );
}
