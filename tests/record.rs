//! Recording: a simulated match recorded to MCAP reads back, with the mcap crate and with Python's mcap package, survives SIGKILL, and bad input exits 2.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use foxglove::Decode;
use foxglove::messages::SceneUpdate;

fn crab() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_crab"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("crab-record-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// One message read back: its schema's name and its bytes.
struct Msg {
    schema: String,
    data: Vec<u8>,
}

/// Messages by topic, up to the first record that does not read.
fn read(path: &Path) -> (BTreeMap<String, Vec<Msg>>, bool) {
    let bytes = std::fs::read(path).expect("recording");
    let mut out: BTreeMap<String, Vec<_>> = BTreeMap::new();
    let mut whole = true;
    let stream =
        mcap::MessageStream::new_with_options(&bytes, mcap::read::Options::IgnoreEndMagic.into())
            .expect("an MCAP file");
    for m in stream {
        match m {
            Ok(m) => out.entry(m.channel.topic.clone()).or_default().push(Msg {
                schema: m
                    .channel
                    .schema
                    .as_ref()
                    .map_or(String::new(), |s| s.name.clone()),
                data: m.data.into_owned(),
            }),
            Err(_) => {
                whole = false;
                break;
            }
        }
    }
    (out, whole)
}

fn json(m: &Msg) -> serde_json::Value {
    serde_json::from_slice(&m.data).expect("JSON")
}

/// One simulated match of `minutes`, recorded into `dir`.
fn record_sim(dir: &Path, minutes: &str, extra: &[&str]) -> PathBuf {
    let o = crab()
        .args(["sim", "--plan", "game", "--matches", "1", "--seed", "3"])
        .args(["--minutes", minutes, "--record"])
        .arg(dir)
        .args(extra)
        .output()
        .expect("crab sim");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir.join("seed-3.mcap")
}

#[test]
fn a_recorded_match_has_every_channel_the_plan_and_the_result() {
    let dir = scratch("channels");
    // A minute: seed 3 scores once in it.
    let file = record_sim(&dir, "1", &[]);
    let (topics, whole) = read(&file);
    assert!(whole, "a finished file reads to its end");
    for t in [
        "/detections",
        "/world",
        "/game_state",
        "/decisions",
        "/radio",
        "/scene",
        "/log",
    ] {
        assert!(
            topics.get(t).is_some_and(|m| !m.is_empty()),
            "{t}: {:?}",
            topics.keys()
        );
    }
    // Detections carry both clocks; the capture is before the tick.
    let d = json(&topics["/detections"][10]);
    assert!(d["captured_at"].as_f64().unwrap() <= d["tick"].as_f64().unwrap());
    // The game state starts, then changes with who changed it.
    let states: Vec<_> = topics["/game_state"].iter().map(json).collect();
    assert_eq!(states[0]["by"], "start");
    assert!(states.iter().any(|s| s["by"] == "referee"), "{states:?}");
    // A decision says what it considered and why each failed.
    let decision = json(&topics["/decisions"][5]);
    assert!(
        decision["considered"]
            .as_array()
            .is_some_and(|c| !c.is_empty())
    );
    assert!(decision["goal"].is_string() && decision["next_at"].is_number());
    // The radio: packets out, acks in.
    let kinds: Vec<_> = topics["/radio"]
        .iter()
        .map(|m| json(m)["kind"].clone())
        .collect();
    assert!(kinds.contains(&"packet".into()) && kinds.contains(&"ack".into()));
    // Metadata: the plan with its hash, and the result.
    let bytes = std::fs::read(&file).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let mut names = Vec::new();
    for index in &summary.metadata_indexes {
        let m = mcap::read::metadata(&bytes, index).unwrap();
        names.push(m.name.clone());
        if m.name == "plan" {
            assert_eq!(m.metadata["hash"].len(), 12);
            assert!(m.metadata.values().any(|v| v.ends_with("game.ron")));
        }
        if m.name == "result" {
            assert!(m.metadata.contains_key("goals_for"));
            // Each goal a line, with its time and the last touch.
            let goals = &m.metadata["goals"];
            let scored: u32 = ["goals_for", "goals_against"]
                .iter()
                .map(|k| m.metadata[*k].parse::<u32>().unwrap())
                .sum();
            assert!(scored >= 1, "{:?}", m.metadata);
            assert_eq!(goals.lines().count(), scored as usize, "{goals}");
            assert!(
                goals
                    .lines()
                    .all(|l| l.contains(" s ") && l.contains("last touch")),
                "{goals}"
            );
        }
    }
    assert_eq!(names, ["crab", "plan", "result"]);
    // What Foxglove's and Lichtblick's readers need: every chunk indexes
    // its messages, and every JSON schema gives each field one type and
    // no arrays of arrays.
    assert!(!summary.chunk_indexes.is_empty());
    for c in &summary.chunk_indexes {
        assert!(
            !c.message_index_offsets.is_empty(),
            "a chunk without messages: {c:?}"
        );
    }
    for schema in summary.schemas.values() {
        if schema.encoding != "jsonschema" {
            continue;
        }
        let value: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        plain_types(&value, &schema.name);
    }
}

/// Each `type` a single word, and no array whose items are arrays.
fn plain_types(v: &serde_json::Value, name: &str) {
    match v {
        serde_json::Value::Object(o) => {
            if let Some(t) = o.get("type") {
                assert!(t.is_string(), "{name}: a type that is not one word: {t}");
                if t == "array" {
                    let item = o.get("items").and_then(|i| i.get("type"));
                    assert!(item != Some(&"array".into()), "{name}: an array of arrays");
                }
            }
            o.values().for_each(|x| plain_types(x, name));
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| plain_types(x, name)),
        _ => {}
    }
}

#[test]
fn the_scene_decodes_to_four_robots_and_a_ball_in_foxglove_terms() {
    let dir = scratch("scene");
    let file = record_sim(&dir, "0.2", &[]);
    let (topics, _) = read(&file);
    let scenes = &topics["/scene"];
    assert_eq!(scenes[0].schema, "foxglove.SceneUpdate");
    let last = SceneUpdate::decode(&scenes[scenes.len() - 1].data[..]).expect("protobuf");
    let ids: Vec<&str> = last.entities.iter().map(|e| e.id.as_str()).collect();
    for id in [
        "ball",
        "blue green",
        "blue pink",
        "yellow green",
        "yellow pink",
    ] {
        assert!(ids.contains(&id), "{id} in {ids:?}");
    }
    let robot = last.entities.iter().find(|e| e.id == "blue green").unwrap();
    assert_eq!(robot.cubes.len(), 1);
    assert_eq!(robot.arrows.len(), 1, "its heading");
    // The pitch comes at least once a second.
    let with_pitch = scenes
        .iter()
        .filter(|m| {
            SceneUpdate::decode(&m.data[..])
                .unwrap()
                .entities
                .iter()
                .any(|e| e.id == "pitch")
        })
        .count();
    assert!(with_pitch >= 12, "{with_pitch} in 12 s");
}

#[test]
fn an_independent_reader_python_mcap_reads_the_file() {
    let dir = scratch("python");
    let file = record_sim(&dir, "0.2", &[]);
    let o = Command::new("python3")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/tools/mcap_check.py"))
        .arg(&file)
        .output()
        .expect("python3");
    assert!(
        o.status.success(),
        "python's mcap package (make pydeps installs it): {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).expect("its JSON");
    assert!(
        report["counts"]["/world"].as_u64().unwrap() > 100,
        "{report}"
    );
    assert_eq!(report["schemas"]["/scene"], "foxglove.SceneUpdate");
    assert_eq!(report["schemas"]["/log"], "foxglove.Log");
    assert_eq!(
        report["metadata"],
        serde_json::json!(["crab", "plan", "result"])
    );
}

#[test]
fn frames_are_recorded_as_jpeg_at_the_rate_asked() {
    let dir = scratch("frames");
    let file = record_sim(
        &dir,
        "0.1",
        &["--camera-mode", "frames", "--record-frames", "2"],
    );
    let (topics, _) = read(&file);
    let frames = &topics["/camera"];
    // Six seconds at 2 a second.
    assert!((11..=13).contains(&frames.len()), "{}", frames.len());
    let image = foxglove::messages::CompressedImage::decode(&frames[0].data[..]).unwrap();
    assert_eq!(image.format, "jpeg");
    assert_eq!(&image.data[..2], &[0xff, 0xd8], "a JPEG's first bytes");
}

#[test]
fn a_run_killed_with_sigkill_leaves_a_file_that_reads_up_to_its_last_second() {
    let dir = scratch("kill");
    let file = dir.join("killed.mcap");
    let mut child = crab()
        .args(["--plan", "game", "--sim", "--no-console", "--minutes", "5"])
        .arg("--record")
        .arg(&file)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("crab --sim");
    // Wait (by reading the file, not by the clock) until two seconds of
    // the match can be read while it runs: chunks end on the clock, not
    // when they fill.
    let seen = read_ticks;
    let mut before = 0.0;
    for _ in 0..600 {
        before = seen(&file);
        if before >= 2.0 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(before >= 2.0, "read while running: {before} s");
    child.kill().expect("SIGKILL");
    child.wait().expect("ended");
    let (topics, _) = read(&file);
    let after = seen(&file);
    assert!(
        after >= before,
        "{after} s after the kill, {before} s before"
    );
    assert!(topics["/world"].len() > 50);
}

/// The last tick of `/world` that reads, s.
fn read_ticks(path: &Path) -> f64 {
    if !path.exists() {
        return 0.0;
    }
    let Ok(bytes) = std::fs::read(path) else {
        return 0.0;
    };
    let Ok(stream) =
        mcap::MessageStream::new_with_options(&bytes, mcap::read::Options::IgnoreEndMagic.into())
    else {
        return 0.0;
    };
    stream
        .map_while(Result::ok)
        .filter(|m| m.channel.topic == "/world")
        .filter_map(|m| serde_json::from_slice::<serde_json::Value>(&m.data).ok()?["tick"].as_f64())
        .fold(0.0, f64::max)
}

#[test]
fn bad_recording_flags_exit_2_with_a_message() {
    let dir = scratch("bad");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--record".into(), "/proc/no/such.mcap".into()],
            "cannot record to /proc/no/such.mcap",
        ),
        (
            vec!["--record".into(), "/dev/full".into()],
            "No space left on device",
        ),
        (
            vec!["--record".into(), dir.display().to_string()],
            "is a directory",
        ),
        (
            vec![
                "--record".into(),
                "a.mcap".into(),
                "--record".into(),
                "b.mcap".into(),
            ],
            "cannot be used multiple times",
        ),
        (
            vec![
                "--record".into(),
                "a.mcap".into(),
                "--record-frames".into(),
                "-1".into(),
            ],
            "-1 is out of range: give a number from 0 to 30",
        ),
    ];
    for (args, says) in cases {
        common::refused_before_a_sim_match(&args, says);
    }
    // crab sim --record names a directory; a file there is refused.
    let file = dir.join("a-file");
    std::fs::write(&file, b"").unwrap();
    let o = crab()
        .args(["sim", "--plan", "game", "--minutes", "0.01", "--record"])
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is not a directory"));
}

#[test]
fn replay_info_summarises_a_recording_and_reads_one_cut_short_with_a_warning() {
    let dir = scratch("info");
    let file = record_sim(&dir, "0.2", &[]);
    let o = crab()
        .args(["replay", "--info", "--json"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let info: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (topics, _) = read(&file);
    for (topic, msgs) in &topics {
        assert_eq!(info["channels"][topic], msgs.len() as u64, "{topic}");
    }
    let d = info["duration_s"].as_f64().unwrap();
    assert!((11.5..=12.1).contains(&d), "two six-second halves: {d}");
    assert_eq!(info["plan"][1].as_str().unwrap().len(), 12);
    assert!(info["result"]["goals_for"].is_string());
    assert_eq!(info["complete"], true);
    // Cut at bytes drawn from a seed: each reads up to its last chunk.
    let bytes = std::fs::read(&file).unwrap();
    let mut rng = fastrand::Rng::with_seed(17);
    for _ in 0..5 {
        let at = rng.usize(bytes.len() / 4..bytes.len() - 1);
        let cut = dir.join("cut.mcap");
        std::fs::write(&cut, &bytes[..at]).unwrap();
        let o = crab()
            .args(["replay", "--info", "--json"])
            .arg(&cut)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "cut at {at}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(
            err.matches("cut short").count(),
            1,
            "one warning, cut at {at}: {err}"
        );
        let cut_info: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(cut_info["complete"], false);
        let seen = cut_info["channels"]["/world"].as_u64().unwrap_or(0);
        assert!(seen <= info["channels"]["/world"].as_u64().unwrap());
    }
    // Not MCAP at all: exit 2, saying so.
    let o = crab()
        .args(["replay", "--info", "Cargo.toml"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not an MCAP file"));
}
