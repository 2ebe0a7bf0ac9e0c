//! The side-by-side table `make bench` ends with: our figures beside the
//! 2016 steps' and the targets, read from what the benchmarks before it
//! wrote (criterion's estimates under `target/criterion`, the latency
//! benchmark's `target/latency.json`).
//!
//! Run after `cargo bench --bench vision --bench sim --bench latency`; a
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

fn latency() -> Option<(f64, f64, f64)> {
    let text = std::fs::read_to_string("target/latency.json").ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some((
        v["p50_ms"].as_f64()?,
        v["p99_ms"].as_f64()?,
        v["max_ms"].as_f64()?,
    ))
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
            or_not_run(latency().map(|(a, b, c)| format!("{a:.2} / {b:.2} / {c:.2} ms"))),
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
    ];
    println!("\n| figure | crab | the 2016 steps | target |\n|---|---|---|---|");
    for (what, ours, seed, target) in rows {
        println!("| {what} | {ours} | {seed} | {target} |");
    }
}
