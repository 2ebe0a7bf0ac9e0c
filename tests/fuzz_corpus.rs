//! Every fuzz target on its committed corpus, on stable Rust: the
//! regression run of `make test` (`make fuzz` runs the long campaign).
//!
//! A target without a corpus fails: the corpus is the point.

use std::path::{Path, PathBuf};

use tractor_crab::firmware::body::{BodyParams, KinematicBody, Pose};
use tractor_crab::firmware::{Firmware, RobotProfile};
use tractor_crab::fuzzing::{TARGETS, feed_firmware};
use tractor_crab::protocol::Address;

fn corpus(target: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("crates/fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}; the corpus is committed", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{} holds no inputs", dir.display());
    files
}

#[test]
fn every_target_holds_its_property_on_its_corpus() {
    let mut failed = Vec::new();
    let mut ran = 0;
    for (name, property) in TARGETS {
        for path in corpus(name) {
            let data = std::fs::read(&path).expect("read an input");
            ran += 1;
            if std::panic::catch_unwind(|| property(&data)).is_err() {
                failed.push(format!("{name}: {}", path.display()));
            }
        }
    }
    assert!(
        failed.is_empty(),
        "properties failed on:\n{}",
        failed.join("\n")
    );
    assert!(ran >= 7 * 3, "{ran} inputs: each target has a few");
}

#[test]
fn the_firmware_receive_path_allocates_nothing_on_its_corpus() {
    for path in corpus("firmware_receive") {
        let data = std::fs::read(&path).expect("read an input");
        let mut fw = Firmware::new(Address::Defender, RobotProfile::default());
        let mut body = KinematicBody::new(BodyParams::default(), Pose::default());
        let mut acks = heapless::Vec::new();
        let info = allocation_counter::measure(|| {
            feed_firmware(&data, &mut fw, &mut body, &mut acks);
        });
        assert_eq!(info.count_total, 0, "{}: allocated", path.display());
        assert!(
            !acks.is_empty() || fw.stats().accepted == 0,
            "{}",
            path.display()
        );
    }
}

#[test]
fn every_target_has_its_cargo_fuzz_wrapper_and_is_in_the_campaign() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let makefile = std::fs::read_to_string(root.join("Makefile")).expect("Makefile");
    let campaign: Vec<&str> = makefile
        .lines()
        .find_map(|l| l.strip_prefix("FUZZ_TARGETS := "))
        .expect("FUZZ_TARGETS in the Makefile")
        .split_whitespace()
        .collect();
    let names: Vec<&str> = TARGETS.iter().map(|(n, _)| *n).collect();
    assert_eq!(campaign, names, "make fuzz runs every target");
    let manifest = std::fs::read_to_string(root.join("crates/fuzz/Cargo.toml")).expect("manifest");
    for name in names {
        let wrapper = root.join(format!("crates/fuzz/fuzz_targets/{name}.rs"));
        let text = std::fs::read_to_string(&wrapper)
            .unwrap_or_else(|e| panic!("{}: {e}", wrapper.display()));
        assert!(
            text.contains(&format!("tractor_crab::fuzzing::{name}(data)")),
            "{name}"
        );
        assert!(manifest.contains(&format!("name = \"{name}\"")), "{name}");
    }
}
