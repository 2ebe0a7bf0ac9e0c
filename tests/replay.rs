//! Replay: a recorded match fed again through the world model and a plan finds no difference with its own plan, finds and lists them with another, is deterministic, reads a file cut short with one warning, and refuses what it cannot replay with exit 2.

use std::path::{Path, PathBuf};
use std::process::Command;

fn crab() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_crab"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("crab-replay-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// One simulated match of `minutes` with `plan`, recorded into `dir`.
fn record_sim(dir: &Path, plan: &str, minutes: &str) -> PathBuf {
    let o = crab()
        .args(["sim", "--plan", plan, "--matches", "1", "--seed", "5"])
        .args(["--minutes", minutes, "--record-frames", "0", "--record"])
        .arg(dir)
        .output()
        .expect("crab sim");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir.join("seed-5.mcap")
}

/// `crab replay FILE --json ARGS`: the exit status, the summary and stderr.
fn replay(file: &Path, args: &[&str]) -> (Option<i32>, serde_json::Value, String) {
    let o = crab()
        .arg("replay")
        .arg(file)
        .arg("--json")
        .args(args)
        .output()
        .expect("crab replay");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let out = serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
    (o.status.code(), out, err)
}

#[test]
fn replay_with_the_recorded_plan_finds_no_difference_and_is_deterministic() {
    let dir = scratch("same");
    let file = record_sim(&dir, "game", "1");
    let (code, first, err) = replay(&file, &["--fast"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(first["differences"], 0, "{first}");
    let decisions = first["decisions"].as_u64().unwrap();
    assert!(decisions > 100, "a minute of play decides often: {first}");
    assert_eq!(first["decisions"], first["recorded"], "{first}");
    assert_eq!(first["list"], serde_json::json!([]));
    let d = first["duration_s"].as_f64().unwrap();
    assert!((59.0..=60.1).contains(&d), "{d}");
    assert_eq!(first["complete"], true);
    // The recorded plan is the default; naming the same file changes nothing.
    let (_, named, _) = replay(&file, &["--fast", "--plan", "game"]);
    assert_eq!(named["differences"], 0, "{named}");
    // Twice the same.
    let (_, again, _) = replay(&file, &[]);
    assert_eq!(again, first);
}

#[test]
fn replay_with_another_catch_distance_finds_and_lists_the_differences() {
    let dir = scratch("other");
    let file = record_sim(&dir, "game", "0.5");
    let game = Path::new(env!("CARGO_MANIFEST_DIR")).join("plans/game.ron");
    let other = dir.join("far_catch.ron");
    std::fs::write(
        &other,
        format!(
            "(extends: {:?}, params: {{ \"catch_distance\": Mm(320) }})",
            game.display().to_string()
        ),
    )
    .unwrap();
    let (code, out, err) = replay(&file, &["--plan", other.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let n = out["differences"].as_u64().unwrap();
    assert!(n > 0, "{out}");
    let list = out["list"].as_array().unwrap();
    assert_eq!(list.len() as u64, n);
    // Each names its time and robot, and the two choices (one may be none).
    for d in list {
        assert!(d["t"].as_f64().unwrap() > 0.0, "{d}");
        assert!(["1", "2"].contains(&d["robot"].as_str().unwrap()), "{d}");
        assert!(
            d["recorded"].is_object() || d["replayed"].is_object(),
            "{d}"
        );
        assert_ne!(d["recorded"], d["replayed"], "{d}");
    }
    assert!(out["plan"].as_str().unwrap().ends_with("far_catch.ron"));
    // The text form prints one line each and the summary.
    let o = crab()
        .arg("replay")
        .arg(&file)
        .args(["--plan", other.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains(&format!("{n} differences in ")), "{text}");
    assert!(text.contains("recorded "), "{text}");
    assert!(text.contains(" now "), "{text}");
}

#[test]
fn a_recording_cut_short_replays_up_to_its_last_chunk_with_one_warning() {
    let dir = scratch("cut");
    let file = record_sim(&dir, "game", "0.5");
    let (_, whole, _) = replay(&file, &[]);
    let bytes = std::fs::read(&file).unwrap();
    let mut rng = fastrand::Rng::with_seed(23);
    for _ in 0..3 {
        let at = rng.usize(bytes.len() / 3..bytes.len() - 1);
        let cut = dir.join("cut.mcap");
        std::fs::write(&cut, &bytes[..at]).unwrap();
        let (code, out, err) = replay(&cut, &[]);
        assert_eq!(code, Some(0), "cut at {at}: {err}");
        assert_eq!(err.matches("cut short").count(), 1, "cut at {at}: {err}");
        assert_eq!(out["complete"], false);
        // What it read is the match's start, decided the same way.
        assert_eq!(out["differences"], 0, "cut at {at}: {out}");
        assert!(out["duration_s"].as_f64() <= whole["duration_s"].as_f64());
        assert!(out["decisions"].as_u64() <= whole["decisions"].as_u64());
    }
}

#[test]
fn what_cannot_be_replayed_exits_2_naming_what_is_missing() {
    let dir = scratch("bad");
    // Not MCAP.
    let (code, _, err) = replay(Path::new("Cargo.toml"), &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("not an MCAP file"), "{err}");
    // MCAP, but not a match: no channels, no metadata.
    let empty = dir.join("empty.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&empty).unwrap(),
    ))
    .unwrap();
    w.finish().unwrap();
    drop(w);
    let (code, _, err) = replay(&empty, &[]);
    assert_eq!(code, Some(2), "{err}");
    for lacks in [
        "/detections channel",
        "/game_state channel",
        "/world channel",
    ] {
        assert!(err.contains(lacks), "{lacks}: {err}");
    }
    // A plan that is not there.
    let file = record_sim(&dir, "game", "0.1");
    let (code, _, err) = replay(&file, &["--plan", "no-such-plan"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("plan not found"), "{err}");
    // Flags out of range or that contradict each other.
    for (args, says) in [
        (vec!["--speed", "0"], "out of range"),
        (vec!["--speed", "2", "--fast"], "cannot be used with"),
        (vec!["--info", "--plan", "game"], "cannot be used with"),
    ] {
        let (code, _, err) = replay(&file, &args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

#[test]
fn the_console_shows_the_pitch_and_the_decisions_during_a_replay() {
    use std::io::{BufRead, BufReader, Read, Write};
    let dir = scratch("console");
    let file = record_sim(&dir, "game", "0.5");
    // At 4x real time the half-minute recording lasts 7.5 s, its first
    // decision (after the kickoff's wait) 1 s in.
    let mut child = crab()
        .arg("replay")
        .arg(&file)
        .args(["--console", "127.0.0.1:0", "--speed", "4"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let url = loop {
        let line = lines.next().expect("the console's address").unwrap();
        if let Some(u) = line.strip_prefix("operator console: http://") {
            break u.trim_end_matches('/').to_string();
        }
    };
    std::thread::spawn(move || for _ in lines {});
    // The snapshot, until a decision shows or the replay ends.
    let mut seen = serde_json::Value::Null;
    while child.try_wait().unwrap().is_none() {
        let Ok(mut s) = std::net::TcpStream::connect(&url) else {
            break;
        };
        write!(
            s,
            "GET /api/state HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"
        )
        .unwrap();
        let mut body = String::new();
        s.read_to_string(&mut body).unwrap();
        let json = body.split("\r\n\r\n").nth(1).unwrap_or_default();
        seen = serde_json::from_str(json).unwrap_or(serde_json::Value::Null);
        let decided = seen["robots"]
            .as_array()
            .is_some_and(|r| r.iter().any(|r| r["decision"]["goal"].is_string()));
        if decided {
            break;
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    assert_eq!(seen["pitch"][0], 2910.0, "{seen}");
    let robots = seen["robots"].as_array().expect("robots");
    let ours: Vec<_> = robots.iter().filter(|r| r["link"].is_string()).collect();
    assert_eq!(ours.len(), 2, "{seen}");
    assert!(
        ours.iter().any(|r| r["decision"]["considered"].is_array()),
        "a decision with its explanation: {seen}"
    );
}
