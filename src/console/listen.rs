//! The console's accept loop: hyper connections with timeouts, counted
//! against a cap that evicts the oldest idle connection.
//!
//! `axum::serve` has no timeouts and no cap, so the console accepts its own
//! connections and hands each to hyper's HTTP/1 connection with a
//! header-read timer (see [`super::limits`] for why each limit exists).
//! Every connection owns a [`Slot`] in the [`Table`]. A slot is *busy*
//! while a request is in flight, until its response body has been sent
//! (so a camera stream stays busy), and while a WebSocket it upgraded to
//! is open. At the cap, a new connection closes the oldest slot that is
//! not busy: a half-open connection, or one idle between requests.
//! When every slot is busy the new connection is the one closed.

use std::pin::Pin;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, Weak};
use std::task::{Context, Poll};

use axum::Router;
use axum::body::Body;
use hyper::body::{Frame, Incoming, SizeHint};
use hyper_util::rt::{TokioIo, TokioTimer};
use tokio::task::AbortHandle;
use tower::Service;

use super::limits::Limits;
use crate::logging::{Say, Throttle};

/// One connection's place in the table.
#[derive(Debug, Default)]
pub struct Slot {
    busy: AtomicUsize,
    task: Mutex<Option<AbortHandle>>,
}

impl Slot {
    fn is_busy(&self) -> bool {
        self.busy.load(Ordering::Acquire) > 0
    }

    fn close(&self) {
        if let Ok(task) = self.task.lock()
            && let Some(t) = task.as_ref()
        {
            t.abort();
        }
    }
}

/// Holds a slot busy while it lives: a request in flight, a response body
/// being sent, an open WebSocket.
#[derive(Debug)]
pub struct Busy(Arc<Slot>);

impl Busy {
    /// Mark `slot` busy until this is dropped.
    pub fn new(slot: Arc<Slot>) -> Busy {
        slot.busy.fetch_add(1, Ordering::AcqRel);
        Busy(slot)
    }

    /// Another hold on the same slot.
    pub fn again(&self) -> Busy {
        Busy::new(self.0.clone())
    }
}

impl Drop for Busy {
    fn drop(&mut self) {
        self.0.busy.fetch_sub(1, Ordering::AcqRel);
    }
}

/// What the table says to a new connection.
#[derive(Debug)]
pub enum Admit {
    /// Serve it in this slot.
    In(Arc<Slot>),
    /// Serve it in this slot; the oldest idle connection was closed for it.
    Evicted(Arc<Slot>),
    /// Every slot is busy: close the new connection.
    Full,
}

/// The open connections, oldest first, and the cap.
#[derive(Debug)]
pub struct Table {
    cap: usize,
    slots: Vec<Weak<Slot>>,
}

impl Table {
    /// An empty table with room for `cap` connections (at least one).
    pub fn new(cap: usize) -> Table {
        Table {
            cap: cap.max(1),
            slots: Vec::new(),
        }
    }

    /// Connections open now.
    pub fn open(&mut self) -> usize {
        self.slots.retain(|s| s.strong_count() > 0);
        self.slots.len()
    }

    /// A new connection: a slot for it, making room if the table is full.
    pub fn admit(&mut self) -> Admit {
        let evicted = if self.open() < self.cap {
            false
        } else {
            let victim = self
                .slots
                .iter()
                .position(|s| s.upgrade().is_some_and(|s| !s.is_busy()));
            let Some(i) = victim else {
                return Admit::Full;
            };
            if let Some(s) = self.slots.remove(i).upgrade() {
                s.close();
            }
            true
        };
        let slot = Arc::new(Slot::default());
        self.slots.push(Arc::downgrade(&slot));
        if evicted {
            Admit::Evicted(slot)
        } else {
            Admit::In(slot)
        }
    }
}

/// A response body that keeps its connection's slot busy until it is sent.
struct Guarded {
    body: Body,
    _busy: Busy,
}

impl hyper::body::Body for Guarded {
    type Data = axum::body::Bytes;
    type Error = axum::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<Frame<Self::Data>, Self::Error>>> {
        Pin::new(&mut self.body).poll_frame(cx)
    }

    fn is_end_stream(&self) -> bool {
        self.body.is_end_stream()
    }

    fn size_hint(&self) -> SizeHint {
        self.body.size_hint()
    }
}

/// Accept connections on `listener` for ever, serving `router` under
/// `limits`.
pub async fn serve(listener: tokio::net::TcpListener, router: Router, limits: Limits) {
    let mut table = Table::new(limits.connections);
    let mut at_cap = Throttle::new(60.0);
    let mut accept_failed = Throttle::new(10.0);
    let start = tokio::time::Instant::now();
    loop {
        let stream = match listener.accept().await {
            Ok((stream, _)) => stream,
            Err(e) => {
                // Out of file descriptors, most likely: wait for some to close.
                if accept_failed.note(start.elapsed().as_secs_f64()) != Say::Quiet {
                    tracing::warn!("console: cannot accept a connection: {e}");
                }
                tokio::time::sleep(std::time::Duration::from_millis(50)).await;
                continue;
            }
        };
        let slot = match table.admit() {
            Admit::In(slot) => slot,
            Admit::Evicted(slot) => {
                cap_reached(&mut at_cap, start, limits.connections, true);
                slot
            }
            Admit::Full => {
                cap_reached(&mut at_cap, start, limits.connections, false);
                continue;
            }
        };
        let task = tokio::spawn(connection(stream, router.clone(), limits, slot.clone()));
        if let Ok(mut t) = slot.task.lock() {
            *t = Some(task.abort_handle());
        }
    }
}

fn cap_reached(throttle: &mut Throttle, start: tokio::time::Instant, cap: usize, evicted: bool) {
    let what = if evicted {
        "closing the oldest idle one for each new one"
    } else {
        "all are busy, so new ones are closed"
    };
    match throttle.note(start.elapsed().as_secs_f64()) {
        Say::First => tracing::warn!("console: {cap} connections open, the cap: {what}"),
        Say::Again { times } => {
            tracing::warn!("console: at the cap of {cap} connections {times} times more: {what}")
        }
        Say::Quiet => {}
    }
}

/// Serve one connection in `slot`.
async fn connection(
    stream: tokio::net::TcpStream,
    router: Router,
    limits: Limits,
    slot: Arc<Slot>,
) {
    let held = slot.clone();
    let service = hyper::service::service_fn(move |mut req: hyper::Request<Incoming>| {
        let busy = Busy::new(held.clone());
        req.extensions_mut().insert(Arc::new(busy.again()));
        let mut router = router.clone();
        async move {
            let response = match router.call(req.map(Body::new)).await {
                Ok(r) => r,
                Err(never) => match never {},
            };
            Ok::<_, std::convert::Infallible>(response.map(|body| Guarded { body, _busy: busy }))
        }
    });
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(limits.headers)
        .max_buf_size(64 * 1024);
    let conn = http
        .serve_connection(TokioIo::new(stream), service)
        .with_upgrades();
    if let Err(e) = conn.await {
        tracing::debug!("console: connection: {e}");
    }
    drop(slot);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn under_the_cap_every_connection_gets_in() {
        let mut t = Table::new(2);
        let a = t.admit();
        let b = t.admit();
        assert!(matches!(a, Admit::In(_)) && matches!(b, Admit::In(_)));
        assert_eq!(t.open(), 2);
        drop(a);
        assert_eq!(t.open(), 1, "a closed connection frees its slot");
    }

    #[test]
    fn at_the_cap_the_oldest_idle_connection_makes_room() {
        let mut t = Table::new(3);
        let Admit::In(oldest) = t.admit() else {
            panic!()
        };
        let Admit::In(idle) = t.admit() else { panic!() };
        let Admit::In(third) = t.admit() else {
            panic!()
        };
        let _working = Busy::new(oldest.clone());
        let Admit::Evicted(_new) = t.admit() else {
            panic!("a full table with an idle slot makes room")
        };
        let open: Vec<_> = t.slots.iter().filter_map(Weak::upgrade).collect();
        assert!(open.iter().any(|s| Arc::ptr_eq(s, &oldest)), "busy stays");
        assert!(
            !open.iter().any(|s| Arc::ptr_eq(s, &idle)),
            "oldest idle goes"
        );
        assert!(open.iter().any(|s| Arc::ptr_eq(s, &third)));
    }

    #[test]
    fn a_table_of_busy_connections_turns_the_new_one_away() {
        let mut t = Table::new(1);
        let Admit::In(only) = t.admit() else { panic!() };
        let busy = Busy::new(only.clone());
        let again = busy.again();
        assert!(matches!(t.admit(), Admit::Full));
        drop(busy);
        assert!(matches!(t.admit(), Admit::Full), "still held by the other");
        drop(again);
        assert!(matches!(t.admit(), Admit::Evicted(_)));
    }
}
