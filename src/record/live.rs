//! The live Foxglove view: the recording's channels served over the Foxglove WebSocket protocol as they are written, so the Foxglove app can watch a match as it happens.
//!
//! The server is the `foxglove` SDK's, on a context of its own with one
//! raw channel a topic (the same names, encodings and schemas as the
//! file). The recording thread logs each message it encodes to it, so
//! the view costs the tick nothing more than the recording does.
//!
//! It follows the console's rules: loopback needs nothing, and any other
//! address needs a token (8 to 128 letters, digits, `-` or `_`). The
//! Foxglove WebSocket protocol has no authentication, so with a token the
//! SDK's server listens on loopback only, on a port of its own, and a
//! small proxy on the address asked for lets a connection through only
//! when its request carries the token (`?token=TOKEN` in the URL, or
//! `Authorization: Bearer TOKEN`); any other gets `401` and is closed.

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::Arc;

use super::channels::Topic;

/// Why the live view could not start.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// A token that is not one.
    #[error("a token is 8 to 128 letters, digits, `-` or `_`")]
    BadToken,
    /// An address other than loopback without a token.
    #[error("{0} is not loopback: serving it needs a token")]
    NeedsToken(SocketAddr),
    /// The SDK's server would not start.
    #[error("the Foxglove server did not start: {0}")]
    Server(#[from] foxglove::FoxgloveError),
    /// The token proxy could not listen.
    #[error("cannot listen on {addr}: {source}")]
    Listen {
        /// Where.
        addr: SocketAddr,
        /// Why.
        #[source]
        source: std::io::Error,
    },
}

/// The live view's address and token.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LiveConfig {
    /// Where the Foxglove app connects.
    pub addr: SocketAddr,
    /// The token a connection must carry, if any.
    pub token: Option<String>,
}

/// The default address: the Foxglove app's own default connection.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

impl LiveConfig {
    /// `addr` with `token`, checked as the console checks its own.
    pub fn new(addr: SocketAddr, token: Option<String>) -> Result<LiveConfig, LiveError> {
        use crate::console::AccessRefused;
        crate::console::access(addr, token.as_deref()).map_err(|refused| match refused {
            AccessRefused::BadToken => LiveError::BadToken,
            AccessRefused::NeedsToken => LiveError::NeedsToken(addr),
        })?;
        Ok(LiveConfig { addr, token })
    }
}

/// The running live view.
pub struct Live {
    /// The SDK's context: the channels and the server's subscriptions
    /// live as long as it does.
    _ctx: Arc<foxglove::Context>,
    channels: BTreeMap<Topic, Arc<foxglove::RawChannel>>,
    server: Option<foxglove::WebSocketServerHandle>,
    addr: SocketAddr,
}

impl std::fmt::Debug for Live {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Live").field("addr", &self.addr).finish()
    }
}

impl Live {
    /// Start the server of `config`, with a channel for every topic.
    pub fn start(config: &LiveConfig) -> Result<Live, LiveError> {
        let ctx = foxglove::Context::new();
        let mut channels = BTreeMap::new();
        for topic in Topic::ALL {
            let s = topic.schema();
            let channel = ctx
                .channel_builder(topic.name())
                .message_encoding(topic.message_encoding())
                .schema(foxglove::Schema::new(s.name, s.encoding, s.data))
                .build_raw()?;
            channels.insert(topic, channel);
        }
        let (host, port) = match config.token {
            // Behind the proxy: loopback, a port of its own.
            Some(_) => ("127.0.0.1".to_string(), 0),
            None => (config.addr.ip().to_string(), config.addr.port()),
        };
        let server = ctx
            .websocket_server()
            .name(concat!("crab ", env!("CARGO_PKG_VERSION")))
            .bind(host, port)
            .start_blocking()?;
        let mut addr = config.addr;
        match &config.token {
            Some(token) => {
                let inner = SocketAddr::from(([127, 0, 0, 1], server.port()));
                let listener = std::net::TcpListener::bind(config.addr).map_err(|source| {
                    LiveError::Listen {
                        addr: config.addr,
                        source,
                    }
                })?;
                addr = listener.local_addr().unwrap_or(config.addr);
                super::live_proxy::spawn(listener, inner, token.clone()).map_err(|source| {
                    LiveError::Listen {
                        addr: config.addr,
                        source,
                    }
                })?;
            }
            None => addr.set_port(server.port()),
        }
        Ok(Live {
            _ctx: ctx,
            channels,
            server: Some(server),
            addr,
        })
    }

    /// Where the Foxglove app connects (the port, if 0 was asked for).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The address to give the Foxglove app.
    pub fn url(&self, token: Option<&str>) -> String {
        match token {
            Some(t) => format!("ws://{}/?token={t}", self.addr),
            None => format!("ws://{}", self.addr),
        }
    }

    /// Send one message to whoever watches its topic.
    pub fn log(&self, topic: Topic, log_ns: u64, data: &[u8]) {
        if let Some(c) = self.channels.get(&topic)
            && c.has_sinks()
        {
            c.log_with_meta(data, foxglove::PartialMetadata::with_log_time(log_ns));
        }
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        if let Some(server) = self.server.take() {
            let _ = server.stop();
        }
        for c in self.channels.values() {
            c.close();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_loopback_goes_without_a_token() {
        let a = |s: &str| s.parse::<SocketAddr>().unwrap();
        assert!(LiveConfig::new(a("127.0.0.1:8765"), None).is_ok());
        assert!(matches!(
            LiveConfig::new(a("0.0.0.0:8765"), None),
            Err(LiveError::NeedsToken(_))
        ));
        assert!(LiveConfig::new(a("0.0.0.0:8765"), Some("pitch-side-42".into())).is_ok());
        assert!(matches!(
            LiveConfig::new(a("0.0.0.0:8765"), Some("short".into())),
            Err(LiveError::BadToken)
        ));
    }
}
