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
#![warn(missing_docs)]

mod cache;
mod error;
pub mod routes;
mod snapshot;
mod source;

use std::net::SocketAddr;
use std::path::Path;
use std::sync::Arc;
use std::thread::JoinHandle;

pub use error::ServeError;
pub use snapshot::{FinalRunUnit, FinalUnits, Range, Snapshot, TuneUnit, LIVE_HEARTBEAT_S};

use cache::FileCache;
use source::Source;

/// Requests answered at once: a page asks for a few charts together.
const WORKERS: usize = 2;

/// A bound server over one directory.
pub struct Server {
    http: Arc<tiny_http::Server>,
    source: Arc<Source>,
    cache: Arc<FileCache>,
    addr: SocketAddr,
}

impl Server {
    /// Opens `dir` (a study or tune directory) and listens on `addr` (`127.0.0.1:8765`; port 0
    /// picks a free one).
    pub fn bind(dir: &Path, addr: &str) -> Result<Self, ServeError> {
        let source = Source::open(dir)?;
        let http = tiny_http::Server::http(addr).map_err(|e| ServeError::Bind {
            addr: addr.to_string(),
            message: e.to_string(),
        })?;
        let addr = http.server_addr().to_ip().ok_or_else(|| ServeError::Bind {
            addr: addr.to_string(),
            message: "not an IP address".into(),
        })?;
        Ok(Self {
            http: Arc::new(http),
            source: Arc::new(source),
            cache: Arc::new(FileCache::default()),
            addr,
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
        let mut running = self.spawn();
        for w in std::mem::take(&mut running.workers) {
            let _ = w.join();
        }
    }

    /// Serves on background threads until the returned handle is dropped.
    pub fn spawn(self) -> Running {
        let workers = (0..WORKERS)
            .map(|_| {
                let (http, source, cache) = (
                    Arc::clone(&self.http),
                    Arc::clone(&self.source),
                    Arc::clone(&self.cache),
                );
                std::thread::spawn(move || serve_requests(&http, &source, &cache))
            })
            .collect();
        Running {
            http: self.http,
            workers,
            addr: self.addr,
        }
    }
}

/// A server running on background threads; dropping it stops them.
pub struct Running {
    http: Arc<tiny_http::Server>,
    workers: Vec<JoinHandle<()>>,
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
        for _ in &self.workers {
            self.http.unblock();
        }
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

fn serve_requests(http: &tiny_http::Server, source: &Source, cache: &FileCache) {
    while let Ok(request) = http.recv() {
        let reply = match request.method() {
            tiny_http::Method::Get | tiny_http::Method::Head => {
                routes::answer(source, cache, request.url())
            }
            _ => routes::Reply {
                status: 405,
                content_type: "text/plain; charset=utf-8",
                body: b"read-only: only GET and HEAD\n".to_vec(),
            },
        };
        let header = |name: &str, value: &str| {
            tiny_http::Header::from_bytes(name.as_bytes(), value.as_bytes()).ok()
        };
        let mut response =
            tiny_http::Response::from_data(reply.body).with_status_code(reply.status);
        for h in [
            header("Content-Type", reply.content_type),
            header("Cache-Control", "no-store"),
            // Nothing but this server's own answers, and the page's inline script.
            header(
                "Content-Security-Policy",
                "default-src 'self'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src 'self' data:",
            ),
        ]
        .into_iter()
        .flatten()
        {
            response.add_header(h);
        }
        // A client that went away is no error of ours.
        let _ = request.respond(response);
    }
}
