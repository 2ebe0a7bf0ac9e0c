//! The live Foxglove view: a simulated match served over the Foxglove WebSocket protocol advertises every channel and streams scenes that decode to four robots and a ball; any address but loopback needs a token, and the token gate refuses connections without it.

mod common;

use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};

use foxglove::Decode;
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket, stream::MaybeTlsStream};

/// A simulated match served live, and the URL it prints.
fn serve(extra: &[&str]) -> (Child, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_crab"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["--plan", "game", "--sim", "--no-console", "--minutes", "2"])
        .args(["--foxglove", "127.0.0.1:0"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("crab --sim");
    let out = child.stdout.take().unwrap();
    let mut lines = BufReader::new(out).lines();
    let url = loop {
        let line = lines
            .next()
            .expect("crab says where the view is")
            .expect("a line");
        if let Some(rest) = line.strip_prefix("Foxglove live view: ") {
            break rest.split(' ').next().unwrap().to_string();
        }
    };
    // Keep reading so the match never blocks on a full pipe.
    std::thread::spawn(move || for _ in lines {});
    (child, url)
}

type Ws = WebSocket<MaybeTlsStream<TcpStream>>;

fn connect(url: &str) -> Result<Ws, tungstenite::Error> {
    let mut req = url.into_client_request().unwrap();
    req.headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    tungstenite::connect(req).map(|(ws, _)| ws)
}

/// The next JSON message with this `op`.
fn next_op(ws: &mut Ws, op: &str) -> serde_json::Value {
    loop {
        if let Message::Text(t) = ws.read().expect("a message") {
            let v: serde_json::Value = serde_json::from_str(&t).unwrap();
            if v["op"] == op {
                return v;
            }
        }
    }
}

#[test]
fn a_live_match_advertises_every_channel_and_streams_scenes_of_four_robots_and_a_ball() {
    let (mut child, url) = serve(&[]);
    let mut ws = connect(&url).expect("the view takes a connection on loopback");
    let info = next_op(&mut ws, "serverInfo");
    assert!(info["name"].as_str().unwrap().starts_with("crab"), "{info}");
    let ad = next_op(&mut ws, "advertise");
    let channels = ad["channels"].as_array().unwrap();
    let mut topics: Vec<&str> = channels
        .iter()
        .map(|c| c["topic"].as_str().unwrap())
        .collect();
    topics.sort_unstable();
    assert_eq!(
        topics,
        [
            "/camera",
            "/decisions",
            "/detections",
            "/game_state",
            "/log",
            "/radio",
            "/scene",
            "/world"
        ]
    );
    let scene = channels.iter().find(|c| c["topic"] == "/scene").unwrap();
    assert_eq!(scene["schemaName"], "foxglove.SceneUpdate");
    let sub = serde_json::json!({
        "op": "subscribe",
        "subscriptions": [{"id": 7, "channelId": scene["id"]}],
    });
    ws.send(Message::Text(sub.to_string().into())).unwrap();
    // MessageData: opcode 1, subscription id (u32), log time (u64), payload.
    let mut robots_and_ball = false;
    for _ in 0..200 {
        let Message::Binary(b) = ws.read().unwrap() else {
            continue;
        };
        assert_eq!(b[0], 1, "message data");
        assert_eq!(u32::from_le_bytes(b[1..5].try_into().unwrap()), 7);
        let update = foxglove::messages::SceneUpdate::decode(&b[13..]).expect("a SceneUpdate");
        let ids: Vec<&str> = update.entities.iter().map(|e| e.id.as_str()).collect();
        let robots = ids.iter().filter(|i| i.contains(' ')).count();
        if robots == 4 && ids.contains(&"ball") {
            robots_and_ball = true;
            break;
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(robots_and_ball, "a scene with four robots and the ball");
}

#[test]
fn with_a_token_the_gate_refuses_a_connection_without_it() {
    let token = "pitch-side-42";
    let (mut child, url) = serve(&["--foxglove-token", token]);
    assert!(url.ends_with(&format!("/?token={token}")), "{url}");
    let bare = url.split("/?").next().unwrap().to_string();
    let refused = connect(&bare);
    assert!(
        matches!(&refused, Err(tungstenite::Error::Http(r)) if r.status() == 401),
        "{refused:?}"
    );
    let wrong = connect(&format!("{bare}/?token=pitch-side-43"));
    assert!(wrong.is_err());
    let mut ws = connect(&url).expect("the token lets it through");
    let info = next_op(&mut ws, "serverInfo");
    assert!(info["name"].as_str().unwrap().starts_with("crab"));
    let _ = child.kill();
    let _ = child.wait();
}

#[test]
fn an_address_but_loopback_without_a_token_exits_2_before_the_match() {
    for (args, says) in [
        (vec!["--foxglove", "0.0.0.0:0"], "needs a token"),
        (
            vec!["--foxglove", "127.0.0.1:0", "--foxglove-token", "short"],
            "--foxglove-token",
        ),
        (vec!["--foxglove-token", "pitch-side-42"], "--foxglove"),
        (
            vec!["--record-frames", "2"],
            "give --record FILE or --foxglove too",
        ),
    ] {
        common::refused_before_a_sim_match(&args, says);
    }
}

#[test]
fn the_shipped_layout_shows_only_channels_a_recording_has_and_places_every_panel() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/foxglove/crab.json");
    let layout: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("assets/foxglove/crab.json"))
            .expect("JSON");
    let ours: Vec<&str> = tractor_crab::record::Topic::ALL
        .iter()
        .map(|t| t.name())
        .collect();
    // Every topic a panel names, as a value or as a key.
    fn topics<'a>(v: &'a serde_json::Value, out: &mut Vec<&'a str>) {
        match v {
            serde_json::Value::String(s) if s.starts_with('/') => out.push(s),
            serde_json::Value::Object(m) => {
                for (k, v) in m {
                    if k.starts_with('/') {
                        out.push(k);
                    }
                    topics(v, out);
                }
            }
            serde_json::Value::Array(a) => a.iter().for_each(|v| topics(v, out)),
            _ => {}
        }
    }
    let mut named = Vec::new();
    topics(&layout["configById"], &mut named);
    for t in ["/scene", "/decisions", "/radio", "/log", "/camera"] {
        assert!(named.contains(&t), "the layout shows {t}");
    }
    for t in &named {
        assert!(ours.contains(t), "{t} is not a channel of ours");
    }
    // The panels configured are the panels laid out.
    fn leaves<'a>(v: &'a serde_json::Value, out: &mut Vec<&'a str>) {
        match v {
            serde_json::Value::String(s) => out.push(s),
            serde_json::Value::Object(m) => {
                leaves(&m["first"], out);
                leaves(&m["second"], out);
            }
            _ => panic!("a layout node is a panel id or a split: {v}"),
        }
    }
    let mut placed = Vec::new();
    leaves(&layout["layout"], &mut placed);
    placed.sort_unstable();
    let mut configured: Vec<&str> = layout["configById"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    configured.sort_unstable();
    assert_eq!(placed, configured);
}
