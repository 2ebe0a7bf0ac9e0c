//! The hostile-input pass's findings, each reproduced as it was reported, with the behaviour that replaces it.

use std::process::{Command, Output};

fn crab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(args)
        .output()
        .expect("run crab")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `plans/opponents/rush.ron`, extending `plans/common.ron` by its full
/// path, so that a copy of it works from any directory.
fn rush_plan() -> String {
    let plan = std::fs::read_to_string("plans/opponents/rush.ron").expect("rush");
    plan.replace(
        "../common.ron",
        &format!("{}/plans/common.ron", env!("CARGO_MANIFEST_DIR")),
    )
}

#[test]
fn a_tiny_or_negative_speed_is_a_range_error_before_anything_runs() {
    // Was: exit 101, "cannot convert float seconds to Duration".
    for speed in ["1e-300", "1e-15", "-1", "NaN"] {
        let o = crab(&[
            "--plan",
            "game",
            "--sim",
            "--no-console",
            "--speed",
            speed,
            "--minutes",
            "0.01",
        ]);
        assert_eq!(o.status.code(), Some(2), "--speed {speed}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("give a number from 0.01 to 100000"),
            "--speed {speed}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn four_billion_matches_are_refused_with_the_range_not_an_allocation() {
    // Was: an abort allocating 378 GB.
    let o = crab(&[
        "sim",
        "--plan",
        "game",
        "--matches",
        "4294967295",
        "--minutes",
        "1e-9",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("give a whole number from 1 to 100000"),
        "{err}"
    );
    let o = crab(&["sim", "--plan", "game", "--minutes", "1e-9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("from 0.01 to 600"), "{}", stderr(&o));
    for flag in ["--trials", "--shots", "--jobs"] {
        let o = crab(&["sim", "--plan", "game", flag, "0"]);
        assert_eq!(o.status.code(), Some(2), "{flag}");
    }
}

#[test]
fn a_fifo_a_device_a_directory_or_a_symlink_loop_is_named_for_what_it_is() {
    let dir = std::env::temp_dir().join(format!("crab-hardening-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let fifo = dir.join("fifo");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .expect("mkfifo")
            .success()
    );
    let (a, b) = (dir.join("loop-a"), dir.join("loop-b"));
    std::os::unix::fs::symlink(&b, &a).expect("symlink");
    std::os::unix::fs::symlink(&a, &b).expect("symlink");
    let fifo = fifo.to_str().expect("utf-8");
    let cases = [
        (
            vec!["--plan", "game", "--sim", "--no-console", "--pitch", fifo],
            "is not a regular file (a FIFO)",
        ),
        (
            vec!["--plan", fifo, "--sim"],
            "is not a regular file (a FIFO)",
        ),
        (
            vec!["--plan", "/dev/zero", "--sim"],
            "is not a regular file (a device)",
        ),
        (
            vec!["--plan", dir.to_str().expect("utf-8"), "--sim"],
            "is a directory",
        ),
        (
            vec!["--plan", a.to_str().expect("utf-8"), "--sim"],
            "symbolic links",
        ),
        (
            vec!["check", "/dev/zero"],
            "is not a regular file (a device)",
        ),
        (
            vec!["sim", "--plan", "game", "--sim-file", "/dev/zero"],
            "is not a regular file (a device)",
        ),
    ];
    for (args, want) in cases {
        // A FIFO used to hang the run: a timeout turns a hang into a failure.
        let o = Command::new("timeout")
            .arg("20")
            .arg(env!("CARGO_BIN_EXE_crab"))
            .args(&args)
            .output()
            .expect("run crab");
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("not found"), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn a_pitch_asking_for_a_huge_blur_is_refused_with_the_range() {
    // Was: `crab vision` ran for over a minute and grew to 843 MB.
    let dir = std::env::temp_dir().join(format!("crab-blur-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let pitch = std::fs::read_to_string("assets/pitches/pitch0.ron").expect("pitch0");
    assert!(pitch.contains("blur: 3"), "the shipped pitch sets blur: 3");
    let path = dir.join("pitch.ron");
    std::fs::write(&path, pitch.replace("blur: 3", "blur: 100001")).expect("write");
    let pitch = path.to_str().expect("utf-8");
    let image = "tests/data/backgrounds/pitch0-room-3D03.png";
    for args in [
        vec![
            "vision", "--pitch", pitch, "--source", image, "--frames", "1",
        ],
        vec![
            "--plan",
            "game",
            "--sim",
            "--no-console",
            "--minutes",
            "0.01",
            "--pitch",
            pitch,
        ],
    ] {
        let o = crab(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("vision.blur: must be an odd kernel from 1 to 31 px, not 100001"),
            "{args:?}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn a_plan_with_a_bom_or_cr_line_ends_reads_as_the_same_plan() {
    // Was: a bare "Expected opening (".
    let dir = std::env::temp_dir().join(format!("crab-bom-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let plan = rush_plan();
    let bom = dir.join("bom.ron");
    std::fs::write(&bom, format!("\u{feff}{plan}")).expect("write");
    let cr = dir.join("cr.ron");
    std::fs::write(&cr, plan.replace('\n', "\r")).expect("write");
    for path in [&bom, &cr] {
        let o = crab(&["check", path.to_str().expect("utf-8")]);
        assert!(o.status.success(), "{}: {}", path.display(), stderr(&o));
    }
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn packet_decode_of_a_line_that_is_not_utf8_is_an_invalid_line() {
    // Was: exit 2 with the argument parser's message; the docs promise 1.
    use std::os::unix::ffi::OsStrExt as _;
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["packet", "decode"])
        .arg(std::ffi::OsStr::from_bytes(b"\xff\xfe"))
        .output()
        .expect("run crab");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("invalid line: bad character 0xff at offset 0"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_negative_time_in_a_plan_is_refused_where_it_is_written() {
    // Was: `crab check` accepted `replan_limit: S(-4.0)`.
    let o = crab(&["check", "tests/plans/invalid/negative_time.ron"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("negative_time.ron:6:9: param `replan_limit` is a negative time (-4)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_huge_chessboard_is_a_range_error_not_an_opencv_abort() {
    // Was: `std::bad_alloc` from inside OpenCV, and an abort.
    let o = crab(&[
        "calibrate",
        "camera",
        "--images",
        "tests/data/chessboard-pitch1/*.png",
        "--board",
        "100000x100000",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("2 to 50 inner corners each way"), "{err}");
}

#[test]
fn long_names_and_numbers_are_cut_in_errors() {
    // Was: a 500,000-character goal name echoed whole in a one-line error.
    let dir = std::env::temp_dir().join(format!("crab-long-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let plan = rush_plan();
    let path = dir.join("long.ron");
    let name = "G".repeat(500_000);
    let rule = "(when: Always, goal: \"GetBall\")";
    assert!(plan.contains(rule));
    std::fs::write(&path, plan.replace(rule, &rule.replace("GetBall", &name))).expect("write");
    let o = crab(&["check", path.to_str().expect("utf-8")]);
    std::fs::remove_dir_all(&dir).expect("clean up");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{}", &err[..err.len().min(300)]);
    assert!(err.len() < 400, "{} bytes: {}", err.len(), &err[..300]);
    assert!(err.contains("unknown goal `GGGG"), "{err}");
    assert!(err.contains("… (500,000 bytes)`"), "{err}");
    // A 5,000-digit number on the command line.
    let o = crab(&["sim", "--plan", "game", "--matches", &"9".repeat(5000)]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{}", &err[..err.len().min(300)]);
    assert!(err.len() < 400 && err.contains("(5,000 bytes)"), "{err}");
}

#[test]
fn a_wrongly_sized_frame_says_what_to_do_without_opencv_codes() {
    use tractor_crab::vision::pipeline::Pipeline;
    let pitch = tractor_crab::world::Pitch::built_in(0).expect("pitch 0");
    let mut p = Pipeline::new(&pitch).expect("pipeline");
    let small = opencv::core::Mat::new_rows_cols_with_default(
        240,
        320,
        opencv::core::CV_8UC3,
        opencv::core::Scalar::all(0.0),
    )
    .expect("mat");
    let e = p.process(&small).expect_err("wrong size").to_string();
    assert!(
        e.contains("a 320x240 frame; the pitch wants 640x480"),
        "{e}"
    );
    assert!(!e.contains("type 16"), "{e}");
    let grey = opencv::core::Mat::new_rows_cols_with_default(
        480,
        640,
        opencv::core::CV_8UC1,
        opencv::core::Scalar::all(0.0),
    )
    .expect("mat");
    let e = p.process(&grey).expect_err("grey").to_string();
    assert!(e.contains("a 1-channel 8-bit frame"), "{e}");
}
