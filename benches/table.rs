//! The side-by-side table `make bench` ends with: our figures beside the
//! 2016 steps' and the targets, read from what the benchmarks before it
//! wrote (criterion's estimates under `target/criterion`, the latency
//! benchmark's `target/latency.json`, the world benchmark's
//! `target/record_cost.json`).
//!
//! Run after `cargo bench --bench vision --bench sim --bench latency --bench world`; a
//! figure not measured yet shows as "not run". Under `cargo test` it only
//! checks that it runs.

use std::path::Path;

/// Criterion's median for benchmark `id`, ms (criterion keeps it under the
/// id with `/` as `_`).
fn median_ms(id: &str) -> Option<f64> {
    let path = Path::new("target/criterion")
        .join(id.replace('/', "_"))
        .join("new/estimates.json");
    let text = std::fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some(v["median"]["point_estimate"].as_f64()? / 1e6)
}

/// The figures `keys` of a benchmark's JSON file `path`.
fn figures<const N: usize>(path: &str, keys: [&str; N]) -> Option<[f64; N]> {
    let text = std::fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let mut out = [0.0; N];
    for (slot, key) in out.iter_mut().zip(keys) {
        *slot = v[key].as_f64()?;
    }
    Some(out)
}

/// The latency benchmark's p50, p99 and max, ms.
fn latency() -> Option<[f64; 3]> {
    figures("target/latency.json", ["p50_ms", "p99_ms", "max_ms"])
}

/// The world bench's paced ticks: without and with recording, us, and the cost.
fn record_cost() -> Option<[f64; 3]> {
    figures(
        "target/record_cost.json",
        ["planned_us", "recorded_us", "cost_pct"],
    )
}

fn or_not_run(f: Option<String>) -> String {
    f.unwrap_or_else(|| "not run".into())
}

fn main() {
    let ours = median_ms("vision/pipeline_640x480");
    let seed = median_ms("vision/seed_steps");
    let detections = median_ms("sim/one_simulated_second_detections");
    let frames = median_ms("sim/one_simulated_second_frames");
    let rows = [
        (
            "vision, one 640x480 frame (median)",
            or_not_run(ours.map(|o| format!("{o:.3} ms"))),
            or_not_run(seed.map(|s| format!("{s:.3} ms"))),
            "<= 0.5 ms".to_string(),
        ),
        (
            "vision, times faster than the seed's steps",
            or_not_run(ours.zip(seed).map(|(o, s)| format!("{:.1}x", s / o))),
            "1x".into(),
            ">= 10x".into(),
        ),
        (
            "frame to radio, p50 / p99 / max",
            or_not_run(latency().map(|[a, b, c]| format!("{a:.2} / {b:.2} / {c:.2} ms"))),
            "-".into(),
            "p99 <= 2 ms".into(),
        ),
        (
            "simulator, one second, detections mode",
            or_not_run(detections.map(|d| format!("{d:.2} ms ({:.0}x real time)", 1000.0 / d))),
            "-".into(),
            "<= 0.5 ms (2000x)".into(),
        ),
        (
            "simulator, one second, frames mode",
            or_not_run(frames.map(|f| format!("{f:.1} ms ({:.0}x real time)", 1000.0 / f))),
            "-".into(),
            ">= 30x".into(),
        ),
        (
            "recording, a tick's cost (ticks 1 ms apart, no frames)",
            or_not_run(record_cost().map(|[p, r, c]| format!("{p:.1} -> {r:.1} us ({c:+.1}%)"))),
            "-".into(),
            "<= 10%".into(),
        ),
    ];
    println!("\n| figure | crab | the 2016 steps | target |\n|---|---|---|---|");
    for (what, ours, seed, target) in rows {
        println!("| {what} | {ours} | {seed} | {target} |");
    }
}
