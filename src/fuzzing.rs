//! The fuzz targets' properties: one function per input path, which panics
//! when the property fails for the bytes it is given.
//!
//! The same functions serve two drivers. `crates/fuzz` wraps each in a
//! cargo-fuzz (libFuzzer) target for `make fuzz`, and `tests/fuzz_corpus.rs`
//! runs each on its committed corpus (`crates/fuzz/corpus/TARGET/`) on
//! stable Rust in `make test`, so every input that once failed stays fixed.
//! Each checks more than "no panic": what is parsed and emitted parses back
//! the same, the firmware never acknowledges a line whose checksum is
//! wrong, errors point inside the text they are about.

use std::sync::{Arc, OnceLock, RwLock};

use crate::firmware::body::{BodyParams, KinematicBody, Pose};
use crate::firmware::{Firmware, Hal, RobotProfile};
use crate::plan::Plan;
use crate::plan::scene::Scene;
use crate::protocol::{Address, Checksum, LineSplitter, Message, abi, decode, text};
use crate::world::{GameState, Pitch, WorldParams};

/// A property over one input.
pub type Property = fn(&[u8]);

/// Every target, by name, as the corpus directories and `make fuzz` name
/// them.
pub const TARGETS: [(&str, Property); 7] = [
    ("packet_line", packet_line),
    ("text_syntax", text_syntax),
    ("firmware_receive", firmware_receive),
    ("plan_loader", plan_loader),
    ("scene_loader", scene_loader),
    ("pitch_loader", pitch_loader),
    ("console_json", console_json),
];

/// The packet line parser: every line the splitter cuts from `data`, and
/// `data` itself, either is refused or decodes to a message that encodes
/// to a line decoding to the same message.
pub fn packet_line(data: &[u8]) {
    let mut lines: Vec<Vec<u8>> = vec![data.to_vec()];
    let mut splitter = LineSplitter::<64>::default();
    for &b in data {
        if let Some(crate::protocol::Frame::Line(line)) = splitter.push(b) {
            lines.push(line.to_vec());
        }
    }
    for line in lines {
        let Ok(message) = decode(&line) else { continue };
        let again = match &message {
            Message::Data(p) => decode(p.encode().as_bytes()),
            Message::Ack(a) => {
                let bytes = a.line_bytes();
                decode(crate::protocol::lines::strip_terminator(&bytes))
            }
        };
        assert_eq!(
            again.as_ref(),
            Ok(&message),
            "{:?}",
            String::from_utf8_lossy(&line)
        );
    }
}

/// The text instruction syntax: what parses formats to text that parses to
/// the same instructions, and those go through the ABI unchanged.
pub fn text_syntax(data: &[u8]) {
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(instructions) = text::parse(source) else {
        return;
    };
    let written = text::format(&instructions);
    let again = text::parse(&written)
        .unwrap_or_else(|e| panic!("{source:?} formats as {written:?}, which fails: {e}"));
    assert_eq!(again, instructions, "{source:?} -> {written:?}");
    let payload = abi::encode(&instructions);
    assert_eq!(abi::decode(&payload), Ok(instructions), "{source:?}");
}

/// Bytes into the firmware in chunks (the first byte sets their size),
/// with the main loop run between them: the robot's outputs, without
/// touching the heap (`tests/fuzz_corpus.rs` counts).
pub fn feed_firmware(
    data: &[u8],
    fw: &mut Firmware,
    body: &mut KinematicBody,
    acks: &mut heapless::Vec<Checksum, 1024>,
) {
    let size = data.first().map_or(1, |b| usize::from(b % 64) + 1);
    for chunk in data.get(1..).unwrap_or_default().chunks(size) {
        fw.receive(chunk, body.now_ms());
        body.advance(1000);
        fw.step(body);
        while let Some(line) = fw.next_output() {
            if let [b'c', b'$', a, b, ..] = line[..] {
                let _ = acks.push(Checksum([a, b]));
            }
        }
        while fw.next_event().is_some() {}
    }
}

/// The firmware's receive path: every ack it sends is for a line of the
/// input addressed to it whose checksum is right, computed here apart from
/// the parser.
pub fn firmware_receive(data: &[u8]) {
    let me = Address::Defender;
    let good: Vec<[u8; 2]> = data
        .get(1..)
        .unwrap_or_default()
        .split(|&b| b == b'\n')
        .map(|l| l.strip_suffix(b"\r").unwrap_or(l))
        .filter(|l| l.len() >= 6 && l[0] == me.as_byte())
        .filter(|l| Checksum::of(&l[..l.len() - 2]).0 == l[l.len() - 2..])
        .map(|l| [l[l.len() - 2], l[l.len() - 1]])
        .collect();
    let mut fw = Firmware::new(me, RobotProfile::default());
    let mut body = KinematicBody::new(BodyParams::default(), Pose::default());
    let mut acks = heapless::Vec::new();
    feed_firmware(data, &mut fw, &mut body, &mut acks);
    for ack in &acks {
        assert!(
            good.contains(&ack.0),
            "acked {:?}, which no line with a right checksum carries",
            ack
        );
    }
    assert!(acks.len() <= good.len() + fw.stats().repeats as usize);
}

/// Where an `origin:line:col:` error points, if it names `origin`.
fn position(message: &str, origin: &str) -> Option<(usize, usize)> {
    let rest = message.strip_prefix(origin)?.strip_prefix(':')?;
    let mut parts = rest.splitn(3, ':');
    Some((parts.next()?.parse().ok()?, parts.next()?.parse().ok()?))
}

/// An error about `text` from `origin` points inside it.
fn points_inside(message: &str, origin: &str, text: &str) {
    if let Some((line, column)) = position(message, origin) {
        let lines = text.split('\n').count();
        assert!(line >= 1 && line <= lines, "{message}: {lines} lines");
        assert!(column >= 1, "{message}");
    }
}

/// The plan loader and compiler: an error points inside the text; a plan
/// compiles the same twice, and its warnings point inside it.
pub fn plan_loader(data: &[u8]) {
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    match crate::plan::compile(source, "fuzz.ron") {
        Err(e) => points_inside(&e.to_string(), "fuzz.ron", source),
        Ok((plan, warnings)) => {
            for w in warnings.iter().filter(|w| w.file == "fuzz.ron") {
                points_inside(
                    &format!("fuzz.ron:{}:{}: x", w.line, w.column),
                    "fuzz.ron",
                    source,
                );
            }
            let (again, _) = crate::plan::compile(source, "fuzz.ron").expect("compiles twice");
            assert_eq!(format!("{plan:?}"), format!("{again:?}"), "deterministic");
        }
    }
}

fn game_plan() -> &'static Plan {
    static PLAN: OnceLock<Plan> = OnceLock::new();
    PLAN.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/plans/game.ron");
        crate::plan::load(std::path::Path::new(path))
            .expect("plans/game.ron loads")
            .0
    })
}

/// The scene loader, and `crab explain` on what it loads: decisions only
/// for our robots in the scene, each sending instructions the ABI carries
/// unchanged.
pub fn scene_loader(data: &[u8]) {
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    let scene = match Scene::parse(source, "scene.ron") {
        Ok(s) => s,
        Err(e) => return points_inside(&e.to_string(), "scene.ron", source),
    };
    let pitch = Pitch::built_in(0).expect("pitch 0");
    let decisions =
        crate::plan::explain::explain_scene(game_plan(), &scene, &pitch, &WorldParams::default());
    let ours = scene
        .robots
        .iter()
        .filter(|r| r.team == scene.our_color)
        .count();
    assert!(
        decisions.len() <= ours,
        "{} decisions for {ours} of our robots",
        decisions.len()
    );
    for (robot, d) in decisions {
        assert!(
            matches!(robot, Address::Defender | Address::Attacker),
            "a decision for {robot:?}"
        );
        let payload = abi::encode(&d.instructions);
        assert_eq!(abi::decode(&payload).as_ref(), Ok(&d.instructions));
    }
}

/// The pitch loader: an error points inside the text; a pitch that loads
/// keeps its ranges, and its homography takes each corner to the pitch and
/// back.
pub fn pitch_loader(data: &[u8]) {
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    let pitch = match Pitch::parse(source, "pitch.ron") {
        Ok(p) => p,
        Err(e) => return points_inside(&e.to_string(), "pitch.ron", source),
    };
    let blur = pitch.spec.vision.blur;
    assert!((1..=crate::world::pitch::MAX_BLUR).contains(&blur) && blur % 2 == 1);
    assert!(crate::world::pitch::FPS.contains(&pitch.spec.capture.fps));
    for &(x, y) in &pitch.spec.corners {
        let at = glam::DVec2::new(x, y);
        let back = pitch.to_image.apply(pitch.to_pitch.apply(at));
        if at.is_finite() && at.length() < 1e6 && back.is_finite() {
            assert!(
                (back - at).length() < 1e-3 * (1.0 + at.length()),
                "{at} -> {back}"
            );
        }
    }
}

/// The console's server, for [`console_json`]: its router, and a runtime.
struct ConsoleBench {
    runtime: tokio::runtime::Runtime,
    router: axum::Router,
}

fn console_bench() -> &'static ConsoleBench {
    static BENCH: OnceLock<ConsoleBench> = OnceLock::new();
    BENCH.get_or_init(|| {
        let (requests, _) = crossbeam_channel::unbounded();
        let shared = crate::console::server::Shared {
            latest: Arc::new(RwLock::new((Arc::new("{}".into()), GameState::Stopped))),
            requests,
            token: None,
            camera: Arc::new(RwLock::new(None)),
            limits: crate::console::limits::Limits::default(),
        };
        ConsoleBench {
            runtime: tokio::runtime::Builder::new_current_thread()
                .enable_time()
                .build()
                .expect("a runtime"),
            router: crate::console::server::router(shared),
        }
    })
}

/// The console's JSON bodies, through its real router: a command body is
/// queued (202) or refused with a 4xx and a short JSON reason; nothing is
/// ever a 5xx.
pub fn console_json(data: &[u8]) {
    use tower::Service;
    let bench = console_bench();
    for path in ["/api/command", "/api/calibrate/sample"] {
        let request = axum::http::Request::post(path)
            .header("content-type", "application/json")
            .body(axum::body::Body::from(data.to_vec()))
            .expect("a request");
        let mut router = bench.router.clone();
        let (status, body) = bench.runtime.block_on(async move {
            let response = match router.call(request).await {
                Ok(r) => r,
                Err(never) => match never {},
            };
            let status = response.status();
            let body = axum::body::to_bytes(response.into_body(), 1 << 20)
                .await
                .unwrap_or_default();
            (status, body)
        });
        assert!(!status.is_server_error(), "{path}: {status}");
        if status.is_client_error() {
            let reason: serde_json::Value =
                serde_json::from_slice(&body).unwrap_or_else(|e| panic!("{path}: {e}"));
            let text = reason["error"]
                .as_str()
                .unwrap_or_else(|| panic!("{reason}"));
            assert!(text.len() < 400, "{path}: {} bytes of reason", text.len());
        } else {
            assert_eq!(status.as_u16(), 202, "{path}");
        }
    }
}
