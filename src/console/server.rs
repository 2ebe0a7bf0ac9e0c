//! The console's HTTP and WebSocket server: axum on a thread of its own.
//!
//! - `GET /`: the page;
//! - `GET /api/state`: the latest snapshot, JSON;
//! - `POST /api/command` with `{"command": "kickoff us"}`: a game command,
//!   queued for the next tick (202), refused with 400 (not a command), 409
//!   (not now), 413 (too big) or 415/422 (not that JSON);
//! - `GET /ws`: a WebSocket sending the snapshot 20 times a second;
//! - `GET /camera.mjpg[?mask=COLOUR]`: the camera view as MJPEG (404
//!   without vision, 400 for a colour that is no marker's);
//! - `POST /api/calibrate/sample` with `{"colour": "red", "x": X, "y": Y}`:
//!   a 3x3 sample of the latest frame into that colour's range (the masks
//!   show it at once); `.../clear` with `{"colour": ...}` forgets a
//!   colour's samples; `.../save` writes the sampled ranges into the pitch
//!   file.
//!
//! With a token, every request must carry it, as `Authorization: Bearer
//! TOKEN` or `?token=TOKEN` (the page passes it on); without it, 401.
//!
//! Connections are accepted by [`super::listen`], under the timeouts and
//! the cap of [`super::limits`].

use std::net::SocketAddr;
use std::sync::{Arc, RwLock};
use std::time::Duration;

use axum::Router;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{DefaultBodyLimit, Request as HttpRequest, State};
use axum::http::{StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::{get, post};
use crossbeam_channel::Sender;

use super::control::{self, Control, Request};
use super::limits::{Beat, Heartbeat, Limits};
use super::listen::Busy;
use crate::world::GameState;

/// The page.
pub const PAGE: &str = include_str!("../../assets/console/index.html");

/// What the server shares with the control loop.
#[derive(Clone)]
pub struct Shared {
    /// The latest snapshot as JSON, and the game state it shows.
    pub latest: Arc<RwLock<(Arc<String>, GameState)>>,
    /// Requests for the next tick.
    pub requests: Sender<Control>,
    /// The token every request must carry, if any.
    pub token: Option<String>,
    /// The camera, when vision runs.
    pub camera: Arc<RwLock<Option<super::camera::CameraFeed>>>,
    /// How long clients may take, and how many there may be.
    pub limits: Limits,
}

fn json_error(status: StatusCode, reason: &str) -> Response {
    let body = serde_json::json!({ "error": crate::suggest::clip_quoted(reason) }).to_string();
    (status, [(header::CONTENT_TYPE, "application/json")], body).into_response()
}

async fn auth(State(s): State<Shared>, req: HttpRequest, next: Next) -> Response {
    let Some(token) = &s.token else {
        return next.run(req).await;
    };
    let authorization = req
        .headers()
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok());
    if super::request_carries(token, authorization, req.uri().query()) {
        next.run(req).await
    } else {
        json_error(
            StatusCode::UNAUTHORIZED,
            "this console wants its token: ?token=... or Authorization: Bearer ...",
        )
    }
}

async fn page() -> Html<&'static str> {
    Html(PAGE)
}

async fn state(State(s): State<Shared>) -> Response {
    let json = s
        .latest
        .read()
        .map(|l| l.0.clone())
        .unwrap_or_else(|p| p.into_inner().0.clone());
    (
        [(header::CONTENT_TYPE, "application/json")],
        json.as_str().to_string(),
    )
        .into_response()
}

async fn command(
    State(s): State<Shared>,
    body: Result<axum::Json<Request>, axum::extract::rejection::JsonRejection>,
) -> Response {
    let axum::Json(req) = match body {
        Ok(b) => b,
        Err(e) => return json_error(e.status(), &e.body_text()),
    };
    let current = s
        .latest
        .read()
        .map(|l| l.1)
        .unwrap_or_else(|p| p.into_inner().1);
    match control::read(&req.command).and_then(|c| control::allowed(current, c).map(|()| c)) {
        Ok(c) => {
            let _ = s.requests.send(c);
            let body = serde_json::json!({ "queued": req.command.trim() }).to_string();
            (
                StatusCode::ACCEPTED,
                [(header::CONTENT_TYPE, "application/json")],
                body,
            )
                .into_response()
        }
        Err(refusal) => json_error(
            StatusCode::from_u16(refusal.status).unwrap_or(StatusCode::BAD_REQUEST),
            &refusal.reason,
        ),
    }
}

/// `?mask=COLOUR` of the camera view.
#[derive(Debug, serde::Deserialize)]
struct CameraQuery {
    mask: Option<String>,
    #[allow(dead_code)]
    token: Option<String>,
}

async fn camera(
    State(s): State<Shared>,
    query: Result<axum::extract::Query<CameraQuery>, axum::extract::rejection::QueryRejection>,
) -> Response {
    let axum::extract::Query(q) = match query {
        Ok(q) => q,
        Err(e) => return json_error(StatusCode::BAD_REQUEST, &e.body_text()),
    };
    let mask = match super::camera::mask_of(q.mask.as_deref()) {
        Ok(m) => m,
        Err(why) => return json_error(StatusCode::BAD_REQUEST, &why),
    };
    let feed = s
        .camera
        .read()
        .map(|c| c.clone())
        .unwrap_or_else(|p| p.into_inner().clone());
    let Some(feed) = feed else {
        return json_error(
            StatusCode::NOT_FOUND,
            "no camera in this run: start crab with --camera (or --sim --camera-mode frames)",
        );
    };
    let (tx, rx) = tokio::sync::mpsc::channel(2);
    super::camera::stream(feed, mask, tx);
    let body = axum::body::Body::from_stream(tokio_stream::wrappers::ReceiverStream::new(rx));
    (
        [(
            header::CONTENT_TYPE,
            format!(
                "multipart/x-mixed-replace; boundary={}",
                super::camera::BOUNDARY
            ),
        )],
        body,
    )
        .into_response()
}

/// A calibration request: a sample at a frame pixel, or a colour to clear.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Calibration {
    colour: String,
    x: Option<i32>,
    y: Option<i32>,
}

fn feed(s: &Shared) -> Result<super::camera::CameraFeed, Response> {
    let feed = s
        .camera
        .read()
        .map(|c| c.clone())
        .unwrap_or_else(|p| p.into_inner().clone());
    feed.ok_or_else(|| {
        json_error(
            StatusCode::NOT_FOUND,
            "no camera in this run: start crab with --camera (or --sim --camera-mode frames)",
        )
    })
}

fn refused(r: super::camera::Refused) -> Response {
    json_error(
        StatusCode::from_u16(r.0).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR),
        &r.1,
    )
}

fn ok_json(value: serde_json::Value) -> Response {
    (
        [(header::CONTENT_TYPE, "application/json")],
        value.to_string(),
    )
        .into_response()
}

async fn calibrate(
    State(s): State<Shared>,
    axum::extract::Path(what): axum::extract::Path<String>,
    body: Result<axum::Json<Calibration>, axum::extract::rejection::JsonRejection>,
) -> Response {
    let feed = match feed(&s) {
        Ok(f) => f,
        Err(r) => return r,
    };
    if what == "save" {
        return match feed.save() {
            Ok(path) => ok_json(serde_json::json!({ "wrote": path.display().to_string() })),
            Err(r) => refused(r),
        };
    }
    let axum::Json(c) = match body {
        Ok(b) => b,
        Err(e) => return json_error(e.status(), &e.body_text()),
    };
    let colour = c.colour.to_ascii_lowercase();
    match (what.as_str(), c.x, c.y) {
        ("sample", Some(x), Some(y)) => match feed.sample(&colour, x, y) {
            Ok(((h0, s0, v0), (h1, s1, v1))) => ok_json(serde_json::json!({
                "colour": colour,
                "range": [[h0, s0, v0], [h1, s1, v1]],
            })),
            Err(r) => refused(r),
        },
        ("sample", _, _) => json_error(StatusCode::BAD_REQUEST, "a sample needs x and y"),
        ("clear", _, _) => match feed.clear(&colour) {
            Ok(()) => ok_json(serde_json::json!({ "cleared": colour })),
            Err(r) => refused(r),
        },
        _ => json_error(StatusCode::NOT_FOUND, "calibrate: sample, clear or save"),
    }
}

async fn ws(
    State(s): State<Shared>,
    busy: Option<axum::Extension<Arc<Busy>>>,
    upgrade: WebSocketUpgrade,
) -> Response {
    let busy = busy.map(|b| b.0);
    upgrade.on_upgrade(move |socket| stream(socket, s, busy))
}

/// Send the latest snapshot every 50 ms until the page goes, pinging it
/// and dropping it once it has been silent for `ws_patience`. `_busy`
/// keeps the connection's slot counted while the socket is open.
async fn stream(mut socket: WebSocket, s: Shared, _busy: Option<Arc<Busy>>) {
    let start = tokio::time::Instant::now();
    let mut heart = Heartbeat::new(Duration::ZERO, s.limits.ws_ping, s.limits.ws_patience);
    let every = Duration::from_millis(50);
    let mut next_send = Duration::ZERO;
    loop {
        let now = start.elapsed();
        if now >= next_send {
            next_send = now + every;
            let json = s
                .latest
                .read()
                .map(|l| l.0.clone())
                .unwrap_or_else(|p| p.into_inner().0.clone());
            if socket
                .send(Message::Text(json.as_str().to_string().into()))
                .await
                .is_err()
            {
                return;
            }
        }
        match heart.poll(start.elapsed()) {
            Beat::Drop => {
                tracing::debug!("console: a WebSocket client stopped answering; dropped");
                return;
            }
            Beat::Ping => {
                if socket
                    .send(Message::Ping(Default::default()))
                    .await
                    .is_err()
                {
                    return;
                }
            }
            Beat::Wait => {}
        }
        let until = start + next_send.min(heart.next());
        match tokio::time::timeout_at(until, socket.recv()).await {
            Err(_) => {}
            Ok(None | Some(Err(_)) | Some(Ok(Message::Close(_)))) => return,
            Ok(Some(Ok(_))) => heart.heard(start.elapsed()),
        }
    }
}

/// The routes, with the token check, a 4 KiB body limit and the body
/// timeout.
pub fn router(shared: Shared) -> Router {
    let body_timeout = tower_http::timeout::RequestBodyTimeoutLayer::new(shared.limits.body);
    Router::new()
        .route("/", get(page))
        .route("/api/state", get(state))
        .route("/api/command", post(command))
        .route("/ws", get(ws))
        .route("/camera.mjpg", get(camera))
        .route("/api/calibrate/{what}", post(calibrate))
        .layer(DefaultBodyLimit::max(4096))
        .layer(body_timeout)
        .layer(middleware::from_fn_with_state(shared.clone(), auth))
        .with_state(shared)
}

/// Serve on `listener` (already bound) on a thread of its own.
pub fn spawn(listener: std::net::TcpListener, shared: Shared) -> std::io::Result<SocketAddr> {
    let addr = listener.local_addr()?;
    listener.set_nonblocking(true)?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .enable_time()
        .build()?;
    std::thread::Builder::new()
        .name("console".into())
        .spawn(move || {
            runtime.block_on(async move {
                let limits = shared.limits;
                match tokio::net::TcpListener::from_std(listener) {
                    Ok(l) => super::listen::serve(l, router(shared), limits).await,
                    Err(e) => tracing::error!("console: {e}"),
                }
            });
        })?;
    Ok(addr)
}
