//! The console against slow and silent clients: half-open connections up
//! to the cap do not keep the operator out, and headers, bodies and
//! WebSockets that never come are timed out.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

use tractor_crab::console::ConsoleConfig;
use tractor_crab::console::limits::Limits;
use tractor_crab::console::plugin::Console;

fn console(limits: Limits) -> Console {
    let mut config = ConsoleConfig::new("127.0.0.1:0".parse().unwrap(), None).unwrap();
    config.limits = limits;
    Console::start(&config).unwrap()
}

fn short() -> Limits {
    Limits {
        headers: Duration::from_millis(300),
        body: Duration::from_millis(300),
        ws_ping: Duration::from_millis(100),
        ws_patience: Duration::from_millis(300),
        ..Limits::default()
    }
}

/// A connection that sent half a request and nothing more.
fn half_open(addr: SocketAddr) -> TcpStream {
    let mut s = TcpStream::connect(addr).unwrap();
    s.write_all(b"GET /api/state HTTP/1.1\r\nHost: pitch\r\nX-Slow: ")
        .unwrap();
    s
}

/// Everything the server sends until it closes, or `None` if it is still
/// open after `patience`.
fn until_closed(s: &mut TcpStream, patience: Duration) -> Option<Vec<u8>> {
    s.set_read_timeout(Some(patience)).unwrap();
    let mut out = Vec::new();
    let mut buf = [0u8; 4096];
    loop {
        match s.read(&mut buf) {
            Ok(0) => return Some(out),
            Ok(n) => out.extend_from_slice(&buf[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => return Some(out),
            Err(_) => return None,
        }
    }
}

/// The operator's request, which must be answered within one second.
fn operator_request(addr: SocketAddr) -> String {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(1))).unwrap();
    s.write_all(b"GET /api/state HTTP/1.1\r\nHost: pitch\r\nConnection: close\r\n\r\n")
        .unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out)
        .expect("the operator is answered within 1 s");
    out
}

#[test]
fn the_operator_gets_in_while_the_cap_is_held_by_half_open_connections() {
    let limits = Limits::default();
    let c = console(limits);
    let mut held: Vec<TcpStream> = (0..limits.connections).map(|_| half_open(c.addr)).collect();
    let reply = operator_request(c.addr);
    assert!(reply.starts_with("HTTP/1.1 200"), "{reply}");
    // Room was made by closing the oldest half-open connection, not by the
    // header timeout (5 s, far off): the newest is still open.
    assert!(
        until_closed(&mut held[0], Duration::from_secs(2)).is_some(),
        "the oldest half-open connection was closed"
    );
    let newest = held.last_mut().unwrap();
    assert!(
        until_closed(newest, Duration::from_millis(200)).is_none(),
        "the newest half-open connection is still open"
    );
    // And again, now the cap is held by the rest.
    let reply = operator_request(c.addr);
    assert!(reply.starts_with("HTTP/1.1 200"), "{reply}");
}

#[test]
fn headers_that_never_finish_are_timed_out() {
    let c = console(short());
    let mut s = half_open(c.addr);
    let got = until_closed(&mut s, Duration::from_secs(10)).expect("closed");
    assert!(!String::from_utf8_lossy(&got).contains(" 200 "));
}

#[test]
fn an_idle_kept_alive_connection_is_closed() {
    let c = console(short());
    let mut s = TcpStream::connect(c.addr).unwrap();
    s.write_all(b"GET /api/state HTTP/1.1\r\nHost: pitch\r\n\r\n")
        .unwrap();
    let got = until_closed(&mut s, Duration::from_secs(10)).expect("closed when idle");
    assert!(String::from_utf8_lossy(&got).starts_with("HTTP/1.1 200"));
}

#[test]
fn a_body_that_never_comes_is_timed_out() {
    let c = console(short());
    let mut s = TcpStream::connect(c.addr).unwrap();
    s.write_all(
        b"POST /api/command HTTP/1.1\r\nHost: pitch\r\nContent-Type: application/json\r\n\
          Content-Length: 100\r\n\r\n{\"command\"",
    )
    .unwrap();
    let got = until_closed(&mut s, Duration::from_secs(10)).expect("closed");
    let text = String::from_utf8_lossy(&got);
    let status: u16 = text.get(9..12).and_then(|s| s.parse().ok()).unwrap_or(0);
    assert!((400..500).contains(&status), "{text}");
}

#[test]
fn a_websocket_client_that_stops_answering_is_dropped() {
    let c = console(short());
    // One that answers (tungstenite replies to pings as it reads) is kept
    // through 20 snapshots, a second, over three times its patience.
    let (mut good, _) = tungstenite::connect(format!("ws://{}/ws", c.addr)).unwrap();
    let mut snapshots = 0;
    let mut pings = 0;
    while snapshots < 20 {
        match good.read().unwrap() {
            tungstenite::Message::Text(_) => snapshots += 1,
            tungstenite::Message::Ping(_) => pings += 1,
            _ => {}
        }
    }
    assert!(pings >= 3, "{pings} pings in a second");
    // One that never reads never pongs: the server closes it.
    let (silent, _) = tungstenite::connect(format!("ws://{}/ws", c.addr)).unwrap();
    let mut raw = match silent.into_inner() {
        tungstenite::stream::MaybeTlsStream::Plain(s) => s,
        _ => unreachable!("ws:// is plain TCP"),
    };
    assert!(
        until_closed(&mut raw, Duration::from_secs(10)).is_some(),
        "the silent client was dropped"
    );
}
