//! The console in a real browser: headless Chromium driven over WebDriver
//! (chromedriver) from the test. It loads the page, sees the pitch drawn,
//! clicks "Kickoff us" and sees the game state change in the ECS and on
//! the page, and saves a screenshot as `target/test-output/console.png`.
//! `make testdeps` installs Debian's chromium and chromium-driver; without
//! them the test fails, saying so.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use base64::Engine;
use serde_json::{Value, json};
use tractor_crab::app::{MatchSetup, add_match_plugins, headless_app};
use tractor_crab::console::ConsoleConfig;
use tractor_crab::console::plugin::{Console, ConsolePlugin};
use tractor_crab::world::{GameState, Pitch, Side, Team, TeamColor};

/// One JSON request to chromedriver.
fn call(addr: SocketAddr, method: &str, path: &str, body: Option<Value>) -> Value {
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    let req = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\
         Content-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    );
    s.write_all(req.as_bytes()).unwrap();
    // Read the head, then exactly Content-Length bytes (chromedriver may
    // keep the connection open).
    let mut raw = Vec::new();
    let mut byte = [0u8; 1];
    while !raw.ends_with(b"\r\n\r\n") {
        s.read_exact(&mut byte).unwrap();
        raw.push(byte[0]);
    }
    let head = String::from_utf8_lossy(&raw).to_string();
    let len = head
        .lines()
        .find_map(|l| {
            let (k, v) = l.split_once(':')?;
            k.eq_ignore_ascii_case("content-length")
                .then(|| v.trim().parse::<usize>().ok())?
        })
        .unwrap_or(0);
    let mut body = vec![0u8; len];
    s.read_exact(&mut body).unwrap();
    let v: Value = serde_json::from_slice(&body).unwrap_or(Value::Null);
    assert!(head.contains(" 200 "), "{method} {path}: {head}\n{v}");
    v["value"].clone()
}

/// Wait for `done` to give a value, failing after a deadline.
fn until<T>(what: &str, mut done: impl FnMut() -> Option<T>) -> T {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        if let Some(v) = done() {
            return v;
        }
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

struct Driver(Child);

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn have(tool: &str) -> bool {
    Command::new(tool)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn the_page_draws_the_pitch_and_its_kickoff_button_changes_the_game_state() {
    assert!(
        have("chromedriver") && have("chromium"),
        "this test needs chromium and chromium-driver (make testdeps installs them)"
    );
    // The match, with its console.
    let config = ConsoleConfig::new("127.0.0.1:0".parse().unwrap(), None).unwrap();
    let console = Console::start(&config).unwrap();
    let url = console.url(None);
    let mut app = headless_app(Duration::from_millis(33));
    add_match_plugins(
        &mut app,
        MatchSetup::new(TeamColor::Blue, Side::Left, Pitch::built_in(0).unwrap()),
    );
    app.add_plugins(ConsolePlugin::new(console));
    app.update();
    // chromedriver on a free port.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let _driver = Driver(
        Command::new("chromedriver")
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let wd: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
    until("chromedriver", || {
        TcpStream::connect(wd).ok()?;
        call(wd, "GET", "/status", None)["ready"]
            .as_bool()
            .filter(|r| *r)
    });
    let profile = std::env::temp_dir().join(format!("crab-chromium-{}", std::process::id()));
    let session = call(
        wd,
        "POST",
        "/session",
        Some(json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": "/usr/bin/chromium",
                "args": ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                         "--no-first-run", "--disable-background-networking",
                         "--disable-component-update", "--disable-sync",
                         "--window-size=1300,640",
                         format!("--user-data-dir={}", profile.display())],
            }
        }}})),
    );
    let id = session["sessionId"].as_str().unwrap().to_string();
    let path = |p: &str| format!("/session/{id}{p}");
    let script = |src: &str| {
        call(
            wd,
            "POST",
            &path("/execute/sync"),
            Some(json!({"script": src, "args": []})),
        )
    };
    call(wd, "POST", &path("/url"), Some(json!({ "url": url })));
    // The page gets the snapshot and draws the pitch: the centre line is
    // white, the grass around it green.
    until("the first snapshot", || {
        (script("return document.getElementById('state').textContent") == "stop").then_some(())
    });
    let pixel = |x: u32, y: u32| {
        script(&format!(
            "return Array.from(document.getElementById('pitch').getContext('2d')\
             .getImageData({x}, {y}, 1, 1).data)"
        ))
    };
    let line = pixel(380, 200);
    assert!(
        line[0].as_u64().unwrap() > 200 && line[3].as_u64().unwrap() > 200,
        "{line}"
    );
    assert_eq!(pixel(300, 200)[3], 0, "grass is the canvas background");
    // Click "Kickoff us".
    let button = call(
        wd,
        "POST",
        &path("/element"),
        Some(json!({"using": "css selector", "value": "button[data-command='kickoff us']"})),
    );
    let element = button
        .as_object()
        .and_then(|o| o.values().next())
        .and_then(Value::as_str)
        .unwrap()
        .to_string();
    call(
        wd,
        "POST",
        &path(&format!("/element/{element}/click")),
        Some(json!({})),
    );
    until("the game state to change", || {
        app.update();
        (*app.world().resource::<GameState>() == GameState::Kickoff(Team::Us)).then_some(())
    });
    until("the page to show it", || {
        app.update();
        (script("return document.getElementById('state').textContent") == "kickoff us")
            .then_some(())
    });
    let disabled = script(
        "return Array.from(document.querySelectorAll('#buttons button')).map(b => b.disabled)",
    );
    assert_eq!(
        disabled,
        json!([false, false, true, true, true, true, true])
    );
    // A screenshot for the record.
    let png = call(wd, "GET", &path("/screenshot"), None);
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(png.as_str().unwrap())
        .unwrap();
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/test-output");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("console.png"), &bytes).unwrap();
    assert!(bytes.starts_with(b"\x89PNG"));
    call(wd, "DELETE", &path(""), None);
    let _ = std::fs::remove_dir_all(&profile);
}
