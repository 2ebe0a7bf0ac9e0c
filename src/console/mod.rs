//! The operator console: a web page served by `crab` itself to run a match
//! and watch the pitch (spec section 2.1's game-state buttons, grown up).
//!
//! - [`control`]: what a request may ask for, and when it is allowed;
//! - [`snapshot`]: the state the page is sent, built from the world;
//! - [`server`]: the HTTP and WebSocket server (axum, its own thread);
//! - [`listen`]: its accept loop: timeouts, and a cap on connections;
//! - [`limits`]: those limits, and the WebSocket heartbeat;
//! - [`camera`]: the camera view, with overlays or one colour's mask;
//! - [`plugin`]: the ECS side: publish snapshots, apply requests.
//!
//! The server never blocks a tick: the ECS publishes a snapshot after each
//! tick into shared memory and drains the requests the server queued.

pub mod camera;
pub mod control;
pub mod limits;
pub mod listen;
pub mod plugin;
pub mod server;
pub mod snapshot;

use std::net::SocketAddr;

use thiserror::Error;

/// Where the console listens, and the token it wants.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConsoleConfig {
    /// The address to bind.
    pub addr: SocketAddr,
    /// Every request must carry this, when set.
    pub token: Option<String>,
    /// The pitch file colour calibration saves to, if any.
    pub pitch_file: Option<std::path::PathBuf>,
    /// Timeouts and the connection cap.
    pub limits: limits::Limits,
}

/// The default address: loopback only.
pub const DEFAULT_ADDR: &str = "127.0.0.1:7878";

/// What can go wrong with the console.
#[derive(Debug, Error)]
pub enum ConsoleError {
    /// A non-loopback address without a token.
    #[error("{0} is reachable from other machines and needs a token")]
    NeedsToken(SocketAddr),
    /// A token that cannot be typed into a URL or header.
    #[error("a console token is 8 to 128 letters, digits, `-` or `_`")]
    BadToken,
    /// The address cannot be bound.
    #[error("the console cannot listen on {addr}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// Why.
        #[source]
        source: std::io::Error,
    },
}

impl ConsoleConfig {
    /// Check the settings: any address but loopback needs a token.
    pub fn new(addr: SocketAddr, token: Option<String>) -> Result<ConsoleConfig, ConsoleError> {
        access(addr, token.as_deref()).map_err(|refused| match refused {
            AccessRefused::BadToken => ConsoleError::BadToken,
            AccessRefused::NeedsToken => ConsoleError::NeedsToken(addr),
        })?;
        Ok(ConsoleConfig {
            addr,
            token,
            pitch_file: None,
            limits: limits::Limits::default(),
        })
    }
}

/// Why an address and token are refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AccessRefused {
    /// The token is not one [`token_is_valid`] takes.
    BadToken,
    /// An address other than loopback without a token.
    NeedsToken,
}

/// The rule of every server crab runs (the console, the Foxglove live
/// view): loopback may go without a token, any other address needs one,
/// and a token given must be valid.
pub fn access(addr: SocketAddr, token: Option<&str>) -> Result<(), AccessRefused> {
    if token.is_some_and(|t| !token_is_valid(t)) {
        return Err(AccessRefused::BadToken);
    }
    if !addr.ip().is_loopback() && token.is_none() {
        return Err(AccessRefused::NeedsToken);
    }
    Ok(())
}

/// Whether `t` can be a token: 8 to 128 letters, digits, `-` or `_` (it
/// goes in URLs as it is).
pub fn token_is_valid(t: &str) -> bool {
    (8..=128).contains(&t.len())
        && t.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// Whether a request carries `token`: as `Bearer TOKEN` in its
/// `Authorization` header (`authorization`, the header's value) or as
/// `token=TOKEN` in its `query`. The comparison does not stop at the first
/// byte that differs, so its time does not tell how much of a guess was
/// right.
pub fn request_carries(token: &str, authorization: Option<&str>, query: Option<&str>) -> bool {
    let same = |given: &str| {
        given.len() == token.len()
            && given
                .bytes()
                .zip(token.bytes())
                .fold(0u8, |acc, (a, b)| acc | (a ^ b))
                == 0
    };
    let bearer = authorization
        .and_then(|v| v.trim().strip_prefix("Bearer "))
        .is_some_and(same);
    let in_query = query.is_some_and(|q| {
        q.split('&')
            .filter_map(|kv| kv.strip_prefix("token="))
            .any(same)
    });
    bearer || in_query
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_loopback_goes_without_a_token() {
        let a = |s: &str| s.parse::<SocketAddr>().unwrap();
        assert!(ConsoleConfig::new(a("127.0.0.1:7878"), None).is_ok());
        assert!(ConsoleConfig::new(a("[::1]:7878"), None).is_ok());
        let e = ConsoleConfig::new(a("0.0.0.0:7878"), None).unwrap_err();
        assert!(matches!(e, ConsoleError::NeedsToken(_)), "{e}");
        assert!(
            !e.to_string().contains("--"),
            "no flags in a library error: {e}"
        );
        assert!(ConsoleConfig::new(a("0.0.0.0:7878"), Some("s3cret-token".into())).is_ok());
        assert!(ConsoleConfig::new(a("127.0.0.1:1"), Some("short".into())).is_err());
        assert!(ConsoleConfig::new(a("127.0.0.1:1"), Some("has space in".into())).is_err());
    }
}
