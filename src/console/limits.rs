//! The console's limits on its clients, and the WebSocket heartbeat: what
//! keeps a slow or silent client from holding the operator out.
//!
//! Why these and not others: a client costs the console a file descriptor
//! and a task for as long as its connection is open, whatever it sends.
//! So every state a connection can sit in has a clock on it:
//!
//! - waiting for request headers, and waiting idle for the next request
//!   on a kept-alive connection: hyper's header-read timeout, which hyper
//!   starts whenever it waits for a request head, so it serves both;
//! - waiting for a request body: tower-http's body timeout;
//! - a WebSocket: a ping every few seconds, and a client that has said
//!   nothing (not even the pong every WebSocket client sends by itself)
//!   for longer than `ws_patience` is dropped ([`Heartbeat`]).
//!
//! And the count of connections is capped (see `listen`): at the cap a new
//! connection closes the oldest one that is not in the middle of a
//! request, so an operator's request gets in even while the cap is held
//! by half-open connections, long before their timeouts run out.

use std::time::Duration;

/// How long the console waits for a client, and how many it keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Connections open at once; at the cap, the oldest idle one is closed.
    pub connections: usize,
    /// A request's headers must arrive within this; a kept-alive
    /// connection is closed after this long idle.
    pub headers: Duration,
    /// A request's body must arrive within this.
    pub body: Duration,
    /// A WebSocket is pinged this often.
    pub ws_ping: Duration,
    /// A WebSocket client silent for this long is dropped.
    pub ws_patience: Duration,
}

impl Default for Limits {
    /// 64 connections (a browser opens about six); 5 s for headers and for
    /// idle keep-alive, 5 s for a body of at most 4 KiB; a ping every 5 s and
    /// 15 s of patience.
    fn default() -> Limits {
        Limits {
            connections: 64,
            headers: Duration::from_secs(5),
            body: Duration::from_secs(5),
            ws_ping: Duration::from_secs(5),
            ws_patience: Duration::from_secs(15),
        }
    }
}

/// What the heartbeat wants done now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Beat {
    /// Nothing yet.
    Wait,
    /// Send a ping.
    Ping,
    /// The client has been silent too long: close.
    Drop,
}

/// A WebSocket's heartbeat, as a pure state machine over the caller's
/// clock (`Duration` since any start), so tests drive it by hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Heartbeat {
    every: Duration,
    patience: Duration,
    heard: Duration,
    next_ping: Duration,
}

impl Heartbeat {
    /// A heartbeat starting at `now`: the client counts as just heard.
    pub fn new(now: Duration, every: Duration, patience: Duration) -> Heartbeat {
        Heartbeat {
            every,
            patience,
            heard: now,
            next_ping: now + every,
        }
    }

    /// The client sent something (a pong, or any message) at `now`.
    pub fn heard(&mut self, now: Duration) {
        self.heard = self.heard.max(now);
    }

    /// What to do at `now`; a `Ping` is due once per period.
    pub fn poll(&mut self, now: Duration) -> Beat {
        if now.saturating_sub(self.heard) > self.patience {
            Beat::Drop
        } else if now >= self.next_ping {
            self.next_ping = now + self.every;
            Beat::Ping
        } else {
            Beat::Wait
        }
    }

    /// When [`Heartbeat::poll`] next has something to say.
    pub fn next(&self) -> Duration {
        self.next_ping
            .min(self.heard + self.patience + Duration::from_millis(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: fn(u64) -> Duration = Duration::from_secs;

    #[test]
    fn a_heard_client_is_pinged_each_period_and_kept() {
        let mut h = Heartbeat::new(S(0), S(5), S(15));
        assert_eq!(h.poll(S(1)), Beat::Wait);
        assert_eq!(h.poll(S(5)), Beat::Ping);
        assert_eq!(h.poll(S(6)), Beat::Wait);
        h.heard(S(6));
        assert_eq!(h.poll(S(10)), Beat::Ping);
        h.heard(S(10));
        assert_eq!(h.poll(S(15)), Beat::Ping);
        assert_eq!(
            h.poll(S(25)),
            Beat::Ping,
            "15 s since 10 is not past patience"
        );
    }

    #[test]
    fn a_silent_client_is_dropped_after_its_patience() {
        let mut h = Heartbeat::new(S(0), S(5), S(15));
        assert_eq!(h.poll(S(5)), Beat::Ping);
        assert_eq!(h.poll(S(10)), Beat::Ping);
        assert_eq!(h.poll(S(15)), Beat::Ping);
        assert_eq!(h.poll(S(15) + Duration::from_millis(1)), Beat::Drop);
        assert!(h.next() <= S(15) + Duration::from_millis(1));
    }

    #[test]
    fn hearing_late_never_moves_the_clock_back() {
        let mut h = Heartbeat::new(S(10), S(5), S(15));
        h.heard(S(3));
        assert_eq!(h.poll(S(25)), Beat::Ping);
        assert_eq!(h.poll(S(26)), Beat::Drop);
    }
}
