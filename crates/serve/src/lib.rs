//! gadrl's live page (`gadrl serve DIR`): a local, read-only web server over a study
//! directory (`gadrl run --out`) or a tune directory (`gadrl tune --out`), running or
//! finished.
//!
//! The page shows the plan and each unit's state (tunes: tuning, re-evaluating, done,
//! failed, missing; final runs: running, done, failed, missing; a unit cut short while no
//! `gadrl` process holds the directory: stopped), the time spent and an estimate of what is
//! left, each tune's fitness per evaluation with its best so far, its hyperparameters'
//! importances, slice and parallel-coordinate plots, each final run's test-success curve, and
//! the report's files once written. It polls `/api/study` every two seconds and redraws a
//! chart only when its files changed: no reload is needed while a study grows.
//!
//! It works offline: the charts are SVG drawn here by the report's plotting code
//! ([`gadrl_report::plot`]), the page and its few lines of script are compiled into the
//! binary, and nothing is fetched from elsewhere. It never writes into the directory, binds
//! 127.0.0.1 unless told otherwise, and answers only the URLs of [`routes`]: units are named
//! by number and report files by a plain name found in `report/`, so no request reaches a
//! file outside the directory.
//!
//! [`Server::bind`] opens a directory and an address, [`Server::run`] serves until the process
//! ends, [`Server::spawn`] serves on background threads (tests, embedding).
//!
//! The HTTP is hyper's on a small tokio runtime: a browser keeps about six connections open
//! between requests, and an idle one costs a task, not a thread. Charts are drawn on at most
//! [`WORKERS`] blocking threads, so a served study loses at most that much CPU to its page.
#![warn(missing_docs)]

mod cache;
mod error;
pub mod routes;
mod snapshot;
mod source;

use std::convert::Infallible;
use std::net::SocketAddr;
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use http_body_util::Full;
use hyper::body::{Bytes, Incoming};
use hyper::{Method, Request, Response};
use hyper_util::rt::TokioIo;

pub use error::ServeError;
pub use snapshot::{FinalRunUnit, FinalUnits, Range, Snapshot, TuneUnit};

use cache::FileCache;
use source::Source;

/// Requests answered (charts drawn) at once: a page asks for a few charts together.
pub const WORKERS: usize = 2;

/// What every request reads: the directory and the charts drawn from it so far.
struct App {
    source: Source,
    cache: FileCache,
}

/// A bound server over one directory.
pub struct Server {
    runtime: tokio::runtime::Runtime,
    listener: tokio::net::TcpListener,
    app: Arc<App>,
    addr: SocketAddr,
}

impl Server {
    /// Opens `dir` (a study or tune directory) and listens on `addr` (`127.0.0.1:8765`; port 0
    /// picks a free one).
    pub fn bind(dir: &Path, addr: &str) -> Result<Self, ServeError> {
        let source = Source::open(dir)?;
        let bind_error = |message: String| ServeError::Bind {
            addr: addr.to_string(),
            message,
        };
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .max_blocking_threads(WORKERS)
            .thread_name("gadrl-serve")
            .enable_io()
            .enable_time()
            .build()
            .map_err(|e| bind_error(format!("starting the server's threads: {e}")))?;
        let listener = std::net::TcpListener::bind(addr).map_err(|e| bind_error(e.to_string()))?;
        let local = listener
            .local_addr()
            .map_err(|e| bind_error(e.to_string()))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| bind_error(e.to_string()))?;
        let listener = {
            let _inside = runtime.enter();
            tokio::net::TcpListener::from_std(listener).map_err(|e| bind_error(e.to_string()))?
        };
        Ok(Self {
            runtime,
            listener,
            app: Arc::new(App {
                source,
                cache: FileCache::default(),
            }),
            addr: local,
        })
    }

    /// The address it listens on.
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's URL.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Serves until the process ends.
    pub fn run(self) {
        self.runtime.block_on(accept(self.listener, self.app));
    }

    /// Serves on background threads until the returned handle is dropped.
    pub fn spawn(self) -> Running {
        self.runtime.spawn(accept(self.listener, self.app));
        Running {
            runtime: Some(self.runtime),
            addr: self.addr,
        }
    }
}

/// A server running on background threads; dropping it stops them.
pub struct Running {
    runtime: Option<tokio::runtime::Runtime>,
    addr: SocketAddr,
}

impl Running {
    /// The address it listens on.
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(runtime) = self.runtime.take() {
            // A chart being drawn finishes first; nothing else is waited for.
            runtime.shutdown_timeout(Duration::from_secs(5));
        }
    }
}

/// Accepts connections for ever, each served on its own task.
async fn accept(listener: tokio::net::TcpListener, app: Arc<App>) {
    loop {
        let stream = match listener.accept().await {
            Ok((stream, _)) => stream,
            // Out of file descriptors and the like: wait, as a busy server does, then go on.
            Err(_) => {
                tokio::time::sleep(Duration::from_millis(100)).await;
                continue;
            }
        };
        let app = Arc::clone(&app);
        tokio::spawn(async move {
            let service = hyper::service::service_fn(move |request| {
                let app = Arc::clone(&app);
                async move { Ok::<_, Infallible>(respond(app, request).await) }
            });
            // A client that went away is no error of ours.
            let _ = hyper::server::conn::http1::Builder::new()
                .serve_connection(TokioIo::new(stream), service)
                .await;
        });
    }
}

/// One request's answer (hyper leaves out the body of a HEAD's).
async fn respond(app: Arc<App>, request: Request<Incoming>) -> Response<Full<Bytes>> {
    let reply = match *request.method() {
        Method::GET | Method::HEAD => {
            let url = request
                .uri()
                .path_and_query()
                .map_or("/", |p| p.as_str())
                .to_string();
            tokio::task::spawn_blocking(move || routes::answer(&app.source, &app.cache, &url))
                .await
                .unwrap_or_else(|_| routes::Reply {
                    status: 500,
                    content_type: "text/plain; charset=utf-8",
                    body: b"the answer could not be made\n".to_vec(),
                })
        }
        _ => routes::Reply {
            status: 405,
            content_type: "text/plain; charset=utf-8",
            body: b"read-only: only GET and HEAD\n".to_vec(),
        },
    };
    let mut response = Response::new(Full::new(Bytes::from(reply.body)));
    *response.status_mut() = hyper::StatusCode::from_u16(reply.status)
        .unwrap_or(hyper::StatusCode::INTERNAL_SERVER_ERROR);
    let headers = response.headers_mut();
    headers.insert(
        hyper::header::CONTENT_TYPE,
        hyper::header::HeaderValue::from_static(reply.content_type),
    );
    headers.insert(
        hyper::header::CACHE_CONTROL,
        hyper::header::HeaderValue::from_static("no-store"),
    );
    // Nothing but this server's own answers, and the page's inline script.
    headers.insert(
        hyper::header::CONTENT_SECURITY_POLICY,
        hyper::header::HeaderValue::from_static(
            "default-src 'self'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src 'self' data:",
        ),
    );
    response
}
