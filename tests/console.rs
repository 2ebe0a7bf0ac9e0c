//! The operator console against a simulated run and a headless match:
//! snapshots over HTTP and WebSocket, game commands into the ECS, bad
//! requests refused without effect, and the token.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::time::Duration;

use tractor_crab::app::{MatchSetup, add_match_plugins, headless_app};
use tractor_crab::console::ConsoleConfig;
use tractor_crab::console::plugin::{Console, ConsolePlugin};
use tractor_crab::sim::game::{Match, MatchConfig};
use tractor_crab::sim::params::SimParams;
use tractor_crab::world::{GameState, Pitch, Side, Team, TeamColor, WorldParams};

fn console(token: Option<&str>) -> Console {
    let config =
        ConsoleConfig::new("127.0.0.1:0".parse().unwrap(), token.map(String::from)).unwrap();
    Console::start(&config).unwrap()
}

/// One HTTP/1.1 request; the status and the body.
fn http(addr: SocketAddr, method: &str, path: &str, headers: &[&str], body: &str) -> (u16, String) {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    let mut req = format!("{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n");
    for h in headers {
        req += &format!("{h}\r\n");
    }
    req += &format!("Content-Length: {}\r\n\r\n{body}", body.len());
    s.write_all(req.as_bytes()).unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).unwrap();
    let status = out[9..12].parse().unwrap();
    let body = out
        .split_once("\r\n\r\n")
        .map(|(_, b)| b.to_string())
        .unwrap_or_default();
    (status, body)
}

fn post(addr: SocketAddr, body: &str) -> (u16, String) {
    http(
        addr,
        "POST",
        "/api/command",
        &["Content-Type: application/json"],
        body,
    )
}

/// A headless match with our console, one tick in.
fn match_app(console: Console) -> bevy_app::App {
    let mut app = headless_app(Duration::from_millis(33));
    add_match_plugins(
        &mut app,
        MatchSetup::new(TeamColor::Blue, Side::Left, Pitch::built_in(0).unwrap()),
    );
    app.add_plugins(ConsolePlugin::new(console));
    app.update();
    app
}

fn state(app: &bevy_app::App) -> GameState {
    *app.world().resource::<GameState>()
}

#[test]
fn snapshots_of_a_simulated_match_arrive_over_http_and_websocket() {
    let plan = |p: &str| tractor_crab::plan::load(Path::new(p)).unwrap().0;
    let mut m = Match::new(MatchConfig::new(
        Pitch::built_in(0).unwrap(),
        WorldParams::default(),
        SimParams::default(),
        plan("plans/game.ron"),
        plan("plans/opponents/basic.ron"),
    ))
    .unwrap();
    let c = console(None);
    let addr = c.addr;
    m.teams[0].app.add_plugins(ConsolePlugin::new(c));
    // Past the first decision (4 s).
    for _ in 0..150 {
        m.tick();
    }
    let (status, body) = http(addr, "GET", "/api/state", &[], "");
    assert_eq!(status, 200, "{body}");
    let v: serde_json::Value = serde_json::from_str(&body).unwrap();
    assert_eq!(v["ours"], "blue");
    assert_eq!(v["robots"].as_array().unwrap().len(), 4);
    assert!(v["time"].as_f64().unwrap() > 4.9, "{}", v["time"]);
    assert_eq!(v["ball"]["freshness"], "fresh");
    assert_eq!(v["pitch"][0], 2910.0);
    let ours = v["robots"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| !r["link"].is_null())
        .count();
    assert_eq!(ours, 2, "our two robots carry their radio target");
    assert!(
        v["defend_point"][0].as_f64().unwrap() < -900.0,
        "before our goal: {}",
        v["defend_point"]
    );
    assert_eq!(v["plan"]["error"], serde_json::Value::Null);
    let decided: Vec<&serde_json::Value> = v["robots"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| !r["decision"].is_null())
        .collect();
    assert!(!decided.is_empty(), "decisions after 2 s: {v}");
    assert!(decided[0]["decision"]["considered"].is_array());
    assert!(decided[0]["decision"]["goal"].is_string());
    // The newest frame's way to the radio, by stage: the simulated camera
    // delivers 35 ms after capture, and every stage takes its time.
    let l = &v["latency"];
    let (vision, control, radio, total) = (
        l["vision_ms"].as_f64().unwrap(),
        l["control_ms"].as_f64().unwrap(),
        l["radio_ms"].as_f64().unwrap(),
        l["total_ms"].as_f64().unwrap(),
    );
    assert!((35.0..100.0).contains(&vision), "{l}");
    assert!(control >= 0.0 && radio >= 0.0, "{l}");
    assert!((total - (vision + control + radio)).abs() < 1e-6, "{l}");
    // The WebSocket streams the snapshot as the match goes on.
    let (mut ws, _) = tungstenite::connect(format!("ws://{addr}/ws")).unwrap();
    let first: serde_json::Value =
        serde_json::from_str(&ws.read().unwrap().into_text().unwrap()).unwrap();
    for _ in 0..30 {
        m.tick();
    }
    let later = loop {
        let v: serde_json::Value =
            serde_json::from_str(&ws.read().unwrap().into_text().unwrap()).unwrap();
        if v["time"] != first["time"] {
            break v;
        }
    };
    assert!(later["time"].as_f64() > first["time"].as_f64());
    // The operator stops the simulated match from the console.
    assert_ne!(m.our_state(), GameState::Stopped);
    let (status, body) = post(addr, r#"{"command": "stop"}"#);
    assert_eq!(status, 202, "{body}");
    m.tick();
    assert_eq!(m.our_state(), GameState::Stopped);
    // The page itself.
    let (status, page) = http(addr, "GET", "/", &[], "");
    assert_eq!(status, 200);
    assert!(page.contains("<title>crab console</title>"));
}

#[test]
fn a_command_changes_the_game_state_on_the_next_tick() {
    let c = console(None);
    let addr = c.addr;
    let mut app = match_app(c);
    assert_eq!(state(&app), GameState::Stopped);
    let (status, body) = post(addr, r#"{"command": "kickoff us"}"#);
    assert_eq!(status, 202, "{body}");
    app.update();
    assert_eq!(state(&app), GameState::Kickoff(Team::Us));
    app.update();
    let (_, body) = http(addr, "GET", "/api/state", &[], "");
    let v: serde_json::Value = serde_json::from_str(&body).unwrap();
    assert_eq!(v["state"], "kickoff us");
    assert_eq!(
        v["enabled"],
        serde_json::json!([true, true, false, false, false, false, false])
    );
}

#[test]
fn bad_requests_get_a_4xx_and_change_nothing() {
    let c = console(None);
    let addr = c.addr;
    let mut app = match_app(c);
    post(addr, r#"{"command": "play"}"#);
    app.update();
    app.update();
    assert_eq!(state(&app), GameState::Normal);
    for (body, want) in [
        (r#"{"command": "kickof us"}"#, 400),
        (r#"{"command": "quit"}"#, 400),
        (r#"{"command": "switch"}"#, 409),
        (r#"{"command": "penalty us"}"#, 409),
        (r#"{"comand": "stop"}"#, 422),
        (r#"{"command": 7}"#, 422),
        ("not json at all", 400),
        (&format!(r#"{{"command": "{}"}}"#, "x".repeat(5000)), 413),
    ] {
        let (status, reply) = post(addr, body);
        assert_eq!(status, want, "{body:.60}: {reply}");
        if status != 413 {
            let v: serde_json::Value = serde_json::from_str(&reply).unwrap_or_default();
            assert!(v["error"].is_string() || status == 415, "{reply}");
        }
    }
    let (status, _) = http(addr, "POST", "/api/command", &[], r#"{"command": "stop"}"#);
    assert_eq!(status, 415, "without a JSON content type");
    app.update();
    assert_eq!(state(&app), GameState::Normal, "nothing changed");
    let (status, _) = http(addr, "GET", "/no/such/page", &[], "");
    assert_eq!(status, 404);
}

#[test]
fn with_a_token_every_request_must_carry_it() {
    let c = console(Some("pitch-side-42"));
    let addr = c.addr;
    let mut app = match_app(c);
    app.update();
    assert_eq!(http(addr, "GET", "/api/state", &[], "").0, 401);
    assert_eq!(http(addr, "GET", "/", &[], "").0, 401);
    assert_eq!(
        http(addr, "GET", "/api/state?token=wrong-token", &[], "").0,
        401
    );
    assert_eq!(
        http(addr, "GET", "/api/state?token=pitch-side-42", &[], "").0,
        200
    );
    let bearer = "Authorization: Bearer pitch-side-42";
    assert_eq!(http(addr, "GET", "/api/state", &[bearer], "").0, 200);
    let (status, _) = post(addr, r#"{"command": "play"}"#);
    assert_eq!(status, 401);
    app.update();
    assert_eq!(
        state(&app),
        GameState::Stopped,
        "refused requests change nothing"
    );
    assert!(tungstenite::connect(format!("ws://{addr}/ws")).is_err());
    assert!(tungstenite::connect(format!("ws://{addr}/ws?token=pitch-side-42")).is_ok());
}

fn crab(args: &[&str], stdin: &str) -> std::process::Output {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(args)
        .args(["--camera", "none"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn the_match_prints_the_consoles_address_and_refuses_an_open_one_without_a_token() {
    let o = crab(&["--plan", "game", "--console", "127.0.0.1:0"], "quit\n");
    assert!(o.status.success(), "{o:?}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("operator console: http://127.0.0.1:"), "{out}");
    let o = crab(&["--plan", "game", "--console", "0.0.0.0:0"], "quit\n");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--console-token"), "{err}");
    let o = crab(
        &[
            "--plan",
            "game",
            "--console",
            "0.0.0.0:0",
            "--console-token",
            "pitch-side-42",
        ],
        "quit\n",
    );
    assert!(o.status.success(), "{o:?}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("?token=pitch-side-42"));
    let o = crab(
        &["--plan", "game", "--no-console", "--console", "127.0.0.1:0"],
        "",
    );
    assert_eq!(o.status.code(), Some(2), "clap refuses both");
    let o = crab(&["--plan", "game", "--no-console"], "quit\n");
    assert!(!String::from_utf8_lossy(&o.stdout).contains("operator console"));
}

/// Read from an HTTP/1.1 response with a chunked body until `enough` says
/// the body so far suffices; the head and the body.
fn read_chunked(s: &mut TcpStream, enough: impl Fn(&[u8]) -> bool) -> (String, Vec<u8>) {
    let mut byte = [0u8; 1];
    let mut line = |s: &mut TcpStream| {
        let mut l = Vec::new();
        while !l.ends_with(b"\r\n") {
            s.read_exact(&mut byte).unwrap();
            l.push(byte[0]);
        }
        String::from_utf8_lossy(&l[..l.len() - 2]).to_string()
    };
    let mut head = String::new();
    loop {
        let l = line(s);
        if l.is_empty() {
            break;
        }
        head += &l;
        head += "\n";
    }
    let mut body = Vec::new();
    while !enough(&body) {
        let size = usize::from_str_radix(line(s).trim(), 16).unwrap();
        let mut chunk = vec![0u8; size + 2];
        s.read_exact(&mut chunk).unwrap();
        body.extend_from_slice(&chunk[..size]);
    }
    (head, body)
}

/// The first JPEG of an MJPEG body, once it is all there.
fn first_jpeg(body: &[u8]) -> Option<Vec<u8>> {
    let text = String::from_utf8_lossy(body);
    let len_at = text.find("Content-Length: ")? + 16;
    let len: usize = text[len_at..].split("\r\n").next()?.parse().ok()?;
    let start = body.windows(4).position(|w| w == b"\r\n\r\n")? + 4;
    (body.len() >= start + len).then(|| body[start..start + len].to_vec())
}

#[test]
fn the_camera_view_streams_the_frame_and_each_colours_mask() {
    use glam::DVec2;
    use opencv::prelude::*;
    use tractor_crab::vision::VisionError;
    use tractor_crab::vision::plugin::{VisionInput, VisionPlugin};
    use tractor_crab::vision::render::{Drawing, Renderer};
    use tractor_crab::vision::source::FrameSource;
    struct Still(opencv::core::Mat);
    impl FrameSource for Still {
        fn next_frame(&mut self) -> Result<Option<opencv::core::Mat>, VisionError> {
            std::thread::sleep(Duration::from_millis(40));
            Ok(Some(self.0.clone()))
        }
        fn describe(&self) -> String {
            "a still".into()
        }
    }
    let pitch = Pitch::built_in(0).unwrap();
    let renderer = Renderer::new(&pitch, None).unwrap();
    let ball = DVec2::new(300.0, -200.0);
    let frame = renderer
        .render(
            &Drawing {
                ball: Some((ball, 1.0)),
                robots: vec![],
            },
            1,
        )
        .unwrap();
    let dir = std::env::temp_dir().join(format!("crab-console-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let pitch_file = dir.join("pitch0.ron");
    std::fs::copy("assets/pitches/pitch0.ron", &pitch_file).unwrap();
    let mut config = ConsoleConfig::new("127.0.0.1:0".parse().unwrap(), None).unwrap();
    config.pitch_file = Some(pitch_file.clone());
    let c = Console::start(&config).unwrap();
    let addr = c.addr;
    let mut app = headless_app(Duration::from_millis(33));
    add_match_plugins(
        &mut app,
        MatchSetup::new(TeamColor::Blue, Side::Left, pitch.clone()),
    );
    let still = frame.clone();
    app.add_plugins(VisionPlugin::with_opener(
        Box::new(move || Ok(Box::new(Still(still.clone())) as Box<dyn FrameSource>)),
        Duration::from_millis(10),
    ));
    app.add_plugins(ConsolePlugin::new(c));
    app.update();
    let status = app.world().resource::<VisionInput>().status.clone();
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    while status.read() == 0 {
        assert!(std::time::Instant::now() < deadline, "no frame read");
        std::thread::yield_now();
    }
    let view = |query: &str| {
        let mut s = TcpStream::connect(addr).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
        write!(
            s,
            "GET /camera.mjpg{query} HTTP/1.1\r\nHost: {addr}\r\n\r\n"
        )
        .unwrap();
        let (head, body) = read_chunked(&mut s, |b| first_jpeg(b).is_some());
        assert!(head.contains(" 200 "), "{head}");
        assert!(
            head.contains("multipart/x-mixed-replace; boundary=frame"),
            "{head}"
        );
        let jpeg = first_jpeg(&body).unwrap();
        let flags = if query.is_empty() {
            opencv::imgcodecs::IMREAD_COLOR
        } else {
            opencv::imgcodecs::IMREAD_GRAYSCALE
        };
        opencv::imgcodecs::imdecode(&opencv::core::Vector::<u8>::from_slice(&jpeg), flags).unwrap()
    };
    let annotated = view("");
    assert_eq!((annotated.cols(), annotated.rows()), (640, 480));
    let red = view("?mask=red");
    let at = renderer.pixel(ball);
    let (x, y) = (at.x.round() as i32, at.y.round() as i32);
    assert!(
        *red.at_2d::<u8>(y, x).unwrap() > 200,
        "the ball is in the red mask"
    );
    assert!(
        *red.at_2d::<u8>(240, 100).unwrap() < 50,
        "the carpet is not"
    );
    let blue = view("?mask=blue");
    assert!(
        *blue.at_2d::<u8>(y, x).unwrap() < 50,
        "nor is the ball blue, yet"
    );
    let (status, body) = http(addr, "GET", "/camera.mjpg?mask=purple", &[], "");
    assert_eq!(status, 400, "{body}");
    // Calibrate blue on the ball: the blue mask takes it in at once, and
    // saving writes that range into the pitch file.
    let calibrate = |what: &str, body: &str| {
        http(
            addr,
            "POST",
            &format!("/api/calibrate/{what}"),
            &["Content-Type: application/json"],
            body,
        )
    };
    assert_eq!(calibrate("save", "").0, 409, "nothing sampled yet");
    let (status, reply) = calibrate(
        "sample",
        &format!(r#"{{"colour": "blue", "x": {x}, "y": {y}}}"#),
    );
    assert_eq!(status, 200, "{reply}");
    let range: serde_json::Value =
        serde_json::from_str::<serde_json::Value>(&reply).unwrap()["range"].clone();
    let blue = view("?mask=blue");
    assert!(
        *blue.at_2d::<u8>(y, x).unwrap() > 200,
        "the ball is now in the blue range"
    );
    assert_eq!(
        calibrate("sample", r#"{"colour": "purple", "x": 10, "y": 10}"#).0,
        400
    );
    assert_eq!(
        calibrate("sample", r#"{"colour": "red", "x": 900, "y": 10}"#).0,
        400
    );
    // The frame's last pixel is in it, as `crab calibrate colours` says;
    // one past it is not. (Was: (639, 479) refused.)
    for (x, y, want) in [(639, 479, 200), (0, 0, 200), (640, 479, 400), (0, -1, 400)] {
        let body = format!(r#"{{"colour": "pink", "x": {x}, "y": {y}}}"#);
        assert_eq!(calibrate("sample", &body).0, want, "({x}, {y})");
    }
    assert_eq!(calibrate("sample", r#"{"colour": "red"}"#).0, 400);
    assert_eq!(calibrate("sample", r#"{"colour": "red", "x": "a"}"#).0, 422);
    let (status, reply) = calibrate("save", "");
    assert_eq!(status, 200, "{reply}");
    let saved = Pitch::parse(&std::fs::read_to_string(&pitch_file).unwrap(), "x").unwrap();
    let ((h0, s0, v0), (h1, s1, v1)) = saved.spec.hsv.blue;
    assert_eq!(serde_json::json!([[h0, s0, v0], [h1, s1, v1]]), range);
    assert_eq!(
        saved.spec.hsv.red, pitch.spec.hsv.red,
        "unsampled colours stay"
    );
    let _ = std::fs::remove_dir_all(&dir);
    // A run without vision has no camera view.
    let plain = console(None);
    let plain_addr = plain.addr;
    let _other = match_app(plain);
    assert_eq!(http(plain_addr, "GET", "/camera.mjpg", &[], "").0, 404);
}

#[test]
fn the_console_shows_the_simulated_cameras_frames_in_frames_mode() {
    // Was: no camera view in `--sim --camera-mode frames`, though the docs
    // said there was one.
    use tractor_crab::sim::camera::CameraMode;
    let plan = |p: &str| tractor_crab::plan::load(Path::new(p)).unwrap().0;
    let mut config = MatchConfig::new(
        Pitch::built_in(0).unwrap(),
        WorldParams::default(),
        SimParams::default(),
        plan("plans/game.ron"),
        plan("plans/opponents/basic.ron"),
    );
    config.camera = CameraMode::Frames;
    let mut m = Match::new(config).unwrap();
    let frames = m.camera.share_frames().expect("frames mode renders frames");
    let c = console(None);
    let addr = c.addr;
    m.teams[0]
        .app
        .insert_resource(tractor_crab::vision::plugin::FrameFeed(frames));
    m.teams[0].app.add_plugins(ConsolePlugin::new(c));
    for _ in 0..10 {
        m.tick();
    }
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    write!(s, "GET /camera.mjpg HTTP/1.1\r\nHost: {addr}\r\n\r\n").unwrap();
    let (head, body) = read_chunked(&mut s, |b| first_jpeg(b).is_some());
    assert!(head.contains(" 200 "), "{head}");
    let jpeg = first_jpeg(&body).expect("a frame");
    let frame = opencv::imgcodecs::imdecode(
        &opencv::core::Vector::<u8>::from_slice(&jpeg),
        opencv::imgcodecs::IMREAD_COLOR,
    )
    .unwrap();
    use opencv::prelude::*;
    assert_eq!((frame.cols(), frame.rows()), (640, 480));
    // In detections mode there is nothing rendered to show.
    let plain = Match::new(MatchConfig::new(
        Pitch::built_in(0).unwrap(),
        WorldParams::default(),
        SimParams::default(),
        plan("plans/game.ron"),
        plan("plans/opponents/basic.ron"),
    ))
    .unwrap()
    .camera
    .share_frames();
    assert!(plain.is_none());
}
