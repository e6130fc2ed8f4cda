//! The web server (axum on a runtime of its own): the page and its script and style, compiled
//! into the binary (no CDN: it works offline); `/events`, server-sent events — a snapshot of
//! everything first, then each change, and a fresh snapshot for a page that fell behind or
//! came back; `/api/state`, the snapshot as JSON.

use std::convert::Infallible;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};

use axum::Router;
use axum::extract::State;
use axum::http::header;
use axum::response::sse::{Event as SseEvent, KeepAlive, Sse};
use axum::response::{Html, IntoResponse};
use axum::routing::get;
use futures_util::stream::Stream;
use tokio::sync::broadcast;

use crate::state::{DashState, Event};

const INDEX: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const APP_CSS: &str = include_str!("../assets/app.css");

/// Events waiting for a slow page before it is sent a snapshot instead.
const BACKLOG: usize = 4096;

/// The state and the pages listening to it.
pub struct Shared {
    state: Mutex<DashState>,
    tx: broadcast::Sender<Arc<str>>,
}

impl std::fmt::Debug for Shared {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Shared").finish_non_exhaustive()
    }
}

impl Shared {
    pub fn new(state: DashState) -> Shared {
        Shared {
            state: Mutex::new(state),
            tx: broadcast::channel(BACKLOG).0,
        }
    }

    /// Applies a change that makes any number of events, and sends them.
    pub fn apply_all(&self, f: impl FnOnce(&mut DashState) -> Vec<Event>) {
        let events = match self.state.lock() {
            Ok(mut s) => f(&mut s),
            Err(_) => return,
        };
        for e in events {
            if let Ok(text) = serde_json::to_string(&e) {
                // No page listening is not an error.
                let _ = self.tx.send(text.into());
            }
        }
    }

    /// Reads the state.
    pub fn read<T>(&self, f: impl FnOnce(&DashState) -> T) -> T
    where
        T: Default,
    {
        self.state.lock().map(|s| f(&s)).unwrap_or_default()
    }

    fn snapshot_json(&self) -> String {
        let snapshot = self.state.lock().map(|s| Event::Snapshot(s.snapshot()));
        snapshot
            .ok()
            .and_then(|s| serde_json::to_string(&s).ok())
            .unwrap_or_else(|| "{}".to_owned())
    }
}

/// The router of the page and its streams.
pub fn router(shared: Arc<Shared>) -> Router {
    Router::new()
        .route("/", get(|| async { Html(INDEX) }))
        .route(
            "/app.js",
            get(|| async { ([(header::CONTENT_TYPE, "text/javascript")], APP_JS) }),
        )
        .route(
            "/app.css",
            get(|| async { ([(header::CONTENT_TYPE, "text/css")], APP_CSS) }),
        )
        .route("/api/state", get(state))
        .route("/events", get(events))
        .with_state(shared)
}

async fn state(State(shared): State<Arc<Shared>>) -> impl IntoResponse {
    (
        [(header::CONTENT_TYPE, "application/json")],
        shared.snapshot_json(),
    )
}

async fn events(
    State(shared): State<Arc<Shared>>,
) -> Sse<impl Stream<Item = Result<SseEvent, Infallible>>> {
    // Subscribed before the snapshot is taken: nothing falls between them (a change may come
    // twice, and the page's updates are idempotent).
    let rx = shared.tx.subscribe();
    let first = shared.snapshot_json();
    let stream = futures_util::stream::unfold(
        (rx, Some(first), shared),
        |(mut rx, first, shared)| async move {
            if let Some(text) = first {
                return Some((Ok(SseEvent::default().data(text)), (rx, None, shared)));
            }
            let text = match rx.recv().await {
                Ok(text) => text.to_string(),
                Err(broadcast::error::RecvError::Lagged(_)) => shared.snapshot_json(),
                Err(broadcast::error::RecvError::Closed) => return None,
            };
            Some((Ok(SseEvent::default().data(text)), (rx, None, shared)))
        },
    );
    Sse::new(stream).keep_alive(KeepAlive::default())
}

/// Where the server listens.
pub type Addr = SocketAddr;
