//! `squatjump serve`: a local page on which changing a timing, the load or the contact reruns
//! the jump at once. It listens on 127.0.0.1 only, serves one page whose assets are in the
//! binary, and answers a small JSON API (`api`) from a fixed pool of worker threads, so
//! that the work in flight is bounded, with at most one search beside them (`jobs`); it
//! stops between requests when asked to.

pub mod api;
pub mod catalogue;
pub mod jobs;

use std::io::Read;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use crate::error::{Error, Result};

pub use api::{Api, Limits, Request, Response};
pub use catalogue::{Catalogue, ServedScene};

/// How often an idle worker looks at the stop flag.
const POLL: Duration = Duration::from_millis(100);

/// A bound server, not yet answering.
pub struct Server {
    http: tiny_http::Server,
    api: Api,
    addr: SocketAddr,
    workers: usize,
}

impl Server {
    /// Binds 127.0.0.1:`port` (0: a free port) for these scenes; `workers` requests are
    /// worked on at once, the others wait their turn.
    pub fn bind(catalogue: Catalogue, port: u16, workers: usize, limits: Limits) -> Result<Server> {
        let http = tiny_http::Server::http(("127.0.0.1", port)).map_err(|e| {
            Error::option("port", format!("cannot listen on 127.0.0.1:{port}: {e}"))
        })?;
        let addr = http
            .server_addr()
            .to_ip()
            .ok_or_else(|| Error::internal("the server has no IP address"))?;
        Ok(Server {
            http,
            api: Api::new(catalogue, limits, addr.port()),
            addr,
            workers: workers.max(1),
        })
    }

    /// The page's address, `http://127.0.0.1:PORT/`.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Answers requests until `stop` is set; the requests in flight are finished first.
    pub fn run(&self, stop: &AtomicBool) {
        std::thread::scope(|scope| {
            for _ in 0..self.workers {
                scope.spawn(|| {
                    while !stop.load(Ordering::Relaxed) {
                        match self.http.recv_timeout(POLL) {
                            Ok(Some(request)) => self.answer(request),
                            Ok(None) => {}
                            Err(_) => std::thread::sleep(POLL),
                        }
                    }
                });
            }
        });
    }

    /// Reads one request (its body bounded), answers it, and never panics on it.
    fn answer(&self, mut request: tiny_http::Request) {
        let header = |name: &str| {
            request
                .headers()
                .iter()
                .find(|h| h.field.as_str().as_str().eq_ignore_ascii_case(name))
                .map(|h| h.value.as_str().to_string())
        };
        let (host, origin) = (header("Host"), header("Origin"));
        let max = self.api.limits().max_body_bytes;
        let too_large = Response::error(413, format!("the request body is over {max} bytes"));
        let mut body = Vec::new();
        let response = if request.body_length().is_some_and(|n| n > max) {
            too_large
        } else {
            match request
                .as_reader()
                .take(max as u64 + 1)
                .read_to_end(&mut body)
            {
                Ok(_) if body.len() > max => too_large,
                Ok(_) => {
                    let (method, url) = (
                        request.method().as_str().to_string(),
                        request.url().to_string(),
                    );
                    let req = Request {
                        method: &method,
                        url: &url,
                        host: host.as_deref(),
                        origin: origin.as_deref(),
                        body: &body,
                    };
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.api.handle(&req)))
                        .unwrap_or_else(|_| {
                            Response::error(500, Error::internal("the request panicked"))
                        })
                }
                Err(e) => Response::error(400, format!("cannot read the request body: {e}")),
            }
        };
        let _ = request.respond(http_response(response));
    }
}

/// The wire form of an answer, with the page's security headers: no script, style or
/// request outside this server, no sniffing, no caching.
fn http_response(r: Response) -> tiny_http::Response<std::io::Cursor<Vec<u8>>> {
    let mut headers = vec![
        ("Content-Type", r.content_type.to_string()),
        (
            "Content-Security-Policy",
            "default-src 'self'; img-src 'self' data: blob:; connect-src 'self'; object-src 'none'; frame-ancestors 'none'; base-uri 'none'"
                .to_string(),
        ),
        ("X-Content-Type-Options", "nosniff".to_string()),
        ("Cache-Control", "no-store".to_string()),
    ];
    if let Some(name) = &r.filename {
        headers.push((
            "Content-Disposition",
            format!("attachment; filename=\"{name}\""),
        ));
    }
    let mut response = tiny_http::Response::from_data(r.body).with_status_code(r.status);
    for (field, value) in headers {
        if let Ok(h) = tiny_http::Header::from_bytes(field.as_bytes(), value.as_bytes()) {
            response.add_header(h);
        }
    }
    response
}
