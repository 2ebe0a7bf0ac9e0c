//! The live view's token gate: a TCP proxy in front of the Foxglove server that lets a connection through only when its HTTP request carries the token.
//!
//! The Foxglove WebSocket protocol has no authentication of its own, so
//! the gate reads each connection's request head (at most [`MAX_HEAD`]
//! bytes, within [`HEAD_TIMEOUT`]), looks for the token as the console
//! takes it (`?token=TOKEN`, or `Authorization: Bearer TOKEN`), and then
//! either answers `401` and closes, or hands the head and everything after
//! it to the server on loopback, both ways, untouched. At most
//! [`MAX_CLIENTS`] connections are open at once; more get `503`.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// The longest request head read, bytes.
pub const MAX_HEAD: usize = 8 * 1024;

/// How long a client may take to send its request head.
pub const HEAD_TIMEOUT: Duration = Duration::from_secs(5);

/// Connections open at once, at most.
pub const MAX_CLIENTS: usize = 16;

/// Whether the request head `head` carries `token`, in its URL's query or
/// as a bearer token, as the console takes it.
pub fn carries(head: &str, token: &str) -> bool {
    let mut lines = head.split("\r\n");
    let target = lines
        .next()
        .and_then(|l| l.split(' ').nth(1))
        .unwrap_or_default();
    let query = target.split_once('?').map(|(_, q)| q);
    let authorization = lines.find_map(|l| {
        let (name, value) = l.split_once(':')?;
        name.trim()
            .eq_ignore_ascii_case("authorization")
            .then_some(value)
    });
    crate::console::request_carries(token, authorization, query)
}

/// Serve `listener` on a thread of its own (until the process ends),
/// passing connections with `token` on to `inner`.
pub fn spawn(listener: TcpListener, inner: SocketAddr, token: String) -> std::io::Result<()> {
    let open = Arc::new(AtomicUsize::new(0));
    std::thread::Builder::new()
        .name("crab-foxglove-gate".into())
        .spawn(move || {
            for client in listener.incoming().flatten() {
                let (open, token) = (open.clone(), token.clone());
                if open.fetch_add(1, Ordering::AcqRel) >= MAX_CLIENTS {
                    open.fetch_sub(1, Ordering::AcqRel);
                    refuse(client, "503 Service Unavailable", "too many viewers");
                    continue;
                }
                let _ = std::thread::Builder::new()
                    .name("crab-foxglove-client".into())
                    .spawn(move || {
                        serve(client, inner, &token);
                        open.fetch_sub(1, Ordering::AcqRel);
                    });
            }
        })
        .map(drop)
}

fn refuse(mut client: TcpStream, status: &str, why: &str) {
    let _ = write!(
        client,
        "HTTP/1.1 {status}\r\nContent-Type: text/plain\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{why}",
        why.len()
    );
}

/// One connection: its head read and checked, then passed on both ways.
fn serve(mut client: TcpStream, inner: SocketAddr, token: &str) {
    let _ = client.set_read_timeout(Some(HEAD_TIMEOUT));
    let mut head = Vec::with_capacity(1024);
    let mut buf = [0u8; 1024];
    loop {
        match client.read(&mut buf) {
            Ok(0) | Err(_) => return,
            Ok(n) => head.extend_from_slice(&buf[..n]),
        }
        if head.windows(4).any(|w| w == b"\r\n\r\n") {
            break;
        }
        if head.len() > MAX_HEAD {
            refuse(
                client,
                "431 Request Header Fields Too Large",
                "request head too long",
            );
            return;
        }
    }
    if !carries(&String::from_utf8_lossy(&head), token) {
        refuse(
            client,
            "401 Unauthorized",
            "this Foxglove view wants its token: ws://HOST:PORT/?token=...",
        );
        return;
    }
    let Ok(mut server) = TcpStream::connect(inner) else {
        refuse(
            client,
            "502 Bad Gateway",
            "the Foxglove server is not there",
        );
        return;
    };
    let _ = client.set_read_timeout(None);
    if server.write_all(&head).is_err() {
        return;
    }
    let (Ok(mut client_back), Ok(mut server_back)) = (client.try_clone(), server.try_clone())
    else {
        return;
    };
    let up = std::thread::spawn(move || {
        let _ = std::io::copy(&mut client, &mut server);
        let _ = server.shutdown(std::net::Shutdown::Write);
    });
    let _ = std::io::copy(&mut server_back, &mut client_back);
    let _ = client_back.shutdown(std::net::Shutdown::Both);
    let _ = up.join();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_token_is_taken_from_the_query_or_a_bearer_header_and_only_whole() {
        let t = "pitch-side-42";
        assert!(carries(
            "GET /?token=pitch-side-42 HTTP/1.1\r\nHost: x\r\n\r\n",
            t
        ));
        assert!(carries("GET /?a=1&token=pitch-side-42 HTTP/1.1\r\n\r\n", t));
        assert!(carries(
            "GET / HTTP/1.1\r\nauthorization: Bearer pitch-side-42\r\n\r\n",
            t
        ));
        assert!(!carries("GET / HTTP/1.1\r\nHost: x\r\n\r\n", t));
        assert!(!carries("GET /?token=pitch-side-4 HTTP/1.1\r\n\r\n", t));
        assert!(!carries("GET /?token=pitch-side-421 HTTP/1.1\r\n\r\n", t));
        assert!(!carries("GET /?xtoken=pitch-side-42 HTTP/1.1\r\n\r\n", t));
        assert!(!carries("", t));
    }
}
