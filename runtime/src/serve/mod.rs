//! `whiplash serve`: a local web server with the explorer page and a JSON API over the
//! command layer, so its numbers are the command line's to the last bit.
//!
//! One synchronous HTTP server (`tiny_http`), a few worker threads taking requests from it,
//! each request answered by a function of its body ([`api`]): `GET /` the page, `POST
//! /api/simulate` and `POST /api/sensitivity` the documented API, `POST /api/view`,
//! `/api/tornado` and `/api/download/NAME` the page's. A body past [`BODY_LIMIT`] is answered
//! 413 unread; a bad request 400 with the command's message; the server keeps serving. It
//! writes no files.

pub mod api;
pub mod error;
pub mod page;
pub mod zip;

pub use api::{Answer, Defaults};
pub use error::ServeError;

use crate::command::simulate::SimulateRequest;
use std::io::Read;
use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;

/// The largest request body the server reads (bytes), 64 KiB: a request of the API is a few
/// hundred bytes, a `set` of every parameter a few kilobytes.
pub const BODY_LIMIT: usize = 64 * 1024;

/// The worker threads that answer requests, each one request at a time.
pub const WORKERS: usize = 4;

/// A server bound to its address, not yet answering.
pub struct Server {
    http: Arc<tiny_http::Server>,
    shared: Arc<Shared>,
    address: SocketAddr,
}

/// What every worker reads.
struct Shared {
    defaults: Defaults,
    page: String,
    /// The `Host` headers accepted, when bound to a loopback address: a page of another site
    /// that a name resolving to 127.0.0.1 brought here (DNS rebinding) is refused.
    hosts: Option<Vec<String>>,
}

impl Server {
    /// Bind `host:port` (`port` 0 picks a free one) for the model `model` (a compiled name or
    /// a file, the default model when `None`), which is loaded once here so that a bad one
    /// fails before the server starts.
    pub fn bind(host: &str, port: u16, model: Option<&str>) -> Result<Server, ServeError> {
        let request = SimulateRequest {
            model: model.map(str::to_string),
            ..SimulateRequest::default()
        };
        let loaded = request.scenario().load()?;
        let source = request.scenario().source().to_string();
        let page = page::page(&loaded.model, &source);
        let address = format!("{host}:{port}");
        let bind_error = |message: String| ServeError::Bind {
            address: address.clone(),
            message,
        };
        let http = tiny_http::Server::http(&address).map_err(|e| bind_error(e.to_string()))?;
        let address = match http.server_addr() {
            tiny_http::ListenAddr::IP(address) => address,
            #[allow(unreachable_patterns)]
            _ => return Err(bind_error("not an IP address".into())),
        };
        let hosts = address.ip().is_loopback().then(|| {
            let port = address.port();
            vec![
                format!("127.0.0.1:{port}"),
                format!("localhost:{port}"),
                format!("[::1]:{port}"),
                address.to_string(),
            ]
        });
        Ok(Server {
            http: Arc::new(http),
            shared: Arc::new(Shared {
                defaults: Defaults { model: source },
                page,
                hosts,
            }),
            address,
        })
    }

    /// The address bound, with the port chosen.
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// The page's URL.
    pub fn url(&self) -> String {
        match self.address.ip() {
            IpAddr::V6(ip) => format!("http://[{ip}]:{}/", self.address.port()),
            IpAddr::V4(ip) => format!("http://{ip}:{}/", self.address.port()),
        }
    }

    /// Answer requests on `workers` threads until the process ends.
    pub fn run(self, workers: usize) {
        let handles = self.spawn(workers);
        for handle in handles {
            let _ = handle.join();
        }
    }

    /// Answer requests on `workers` threads (at least one) in the background; they stop when
    /// the server is unblocked, which [`Running`] does when dropped.
    pub fn start(self, workers: usize) -> Running {
        let http = self.http.clone();
        let address = self.address;
        let handles = self.spawn(workers);
        Running {
            http,
            address,
            handles,
        }
    }

    fn spawn(self, workers: usize) -> Vec<std::thread::JoinHandle<()>> {
        (0..workers.max(1))
            .map(|_| {
                let http = self.http.clone();
                let shared = self.shared.clone();
                std::thread::spawn(move || {
                    // `recv` fails only once the server is unblocked
                    while let Ok(request) = http.recv() {
                        respond(&shared, request);
                    }
                })
            })
            .collect()
    }
}

/// A server answering in the background; dropped, it stops its workers.
pub struct Running {
    http: Arc<tiny_http::Server>,
    address: SocketAddr,
    handles: Vec<std::thread::JoinHandle<()>>,
}

impl Running {
    /// The address bound.
    pub fn address(&self) -> SocketAddr {
        self.address
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        for _ in &self.handles {
            self.http.unblock();
        }
        for handle in self.handles.drain(..) {
            let _ = handle.join();
        }
    }
}

/// How a request's body was read.
enum Body {
    Text(String),
    TooLarge,
    Unreadable(String),
}

/// The body of `request`, at most [`BODY_LIMIT`] bytes: one past the limit (declared or
/// sent) is not read further.
fn read_body(request: &mut tiny_http::Request) -> Body {
    if request.body_length().is_some_and(|n| n > BODY_LIMIT) {
        return Body::TooLarge;
    }
    let mut bytes = Vec::new();
    let reader = request.as_reader();
    match reader.take(BODY_LIMIT as u64 + 1).read_to_end(&mut bytes) {
        Ok(n) if n > BODY_LIMIT => Body::TooLarge,
        Ok(_) => match String::from_utf8(bytes) {
            Ok(text) => Body::Text(text),
            Err(_) => Body::Unreadable("the body is not UTF-8 text".into()),
        },
        Err(e) => Body::Unreadable(format!("reading the body: {e}")),
    }
}

/// The answer to `method` on `path` with `body`: what every worker calls.
pub fn answer(defaults: &Defaults, page: &str, method: &str, path: &str, body: &str) -> Answer {
    let path = path.split('?').next().unwrap_or(path);
    let post = |answer: fn(&str, &Defaults) -> Answer| match method {
        "POST" => answer(body, defaults),
        _ => Answer::error(405, &format!("{path} answers POST with a JSON body")),
    };
    match path {
        "/" | "/index.html" => match method {
            "GET" | "HEAD" => Answer {
                status: 200,
                content_type: "text/html; charset=utf-8",
                body: page.as_bytes().to_vec(),
                filename: None,
            },
            _ => Answer::error(405, "/ answers GET"),
        },
        "/api/simulate" => post(api::api_simulate),
        "/api/sensitivity" => post(api::api_sensitivity),
        "/api/view" => post(api::api_view),
        "/api/tornado" => post(api::api_tornado),
        _ => match path.strip_prefix("/api/download/") {
            Some(name) if method == "POST" => api::api_download(name, body, defaults),
            Some(_) => Answer::error(405, &format!("{path} answers POST with a JSON body")),
            None => Answer::error(404, &format!("no page {path}")),
        },
    }
}

fn respond(shared: &Shared, mut request: tiny_http::Request) {
    let host = request
        .headers()
        .iter()
        .find(|h| h.field.equiv("Host"))
        .map(|h| h.value.as_str().to_string());
    let method = request.method().as_str().to_string();
    let path = request.url().to_string();
    let answer = match (&shared.hosts, &host) {
        (Some(hosts), Some(host)) if !hosts.iter().any(|h| h == host) => Answer::error(
            403,
            &format!(
                "host `{host}` is not this server's: open it as http://{}",
                hosts[0]
            ),
        ),
        _ => match read_body(&mut request) {
            Body::TooLarge => Answer::error(
                413,
                &format!("the request body is larger than {BODY_LIMIT} bytes"),
            ),
            Body::Unreadable(message) => Answer::error(400, &message),
            Body::Text(body) => answer(&shared.defaults, &shared.page, &method, &path, &body),
        },
    };
    let mut headers = vec![
        header("Content-Type", answer.content_type),
        header("Cache-Control", "no-store"),
    ];
    if let Some(name) = &answer.filename {
        headers.push(header(
            "Content-Disposition",
            &format!("attachment; filename=\"{name}\""),
        ));
    }
    let length = answer.body.len();
    let mut response = tiny_http::Response::new(
        tiny_http::StatusCode(answer.status),
        headers.into_iter().flatten().collect(),
        std::io::Cursor::new(answer.body),
        Some(length),
        None,
    )
    // the length is known: say it, rather than chunk a large body
    .with_chunked_threshold(usize::MAX);
    if answer.status == 413 {
        // the unread body would be taken for the next request
        if let Some(close) = header("Connection", "close") {
            response.add_header(close);
        }
    }
    // a client that went away is no reason to stop
    let _ = request.respond(response);
}

fn header(name: &str, value: &str) -> Option<tiny_http::Header> {
    tiny_http::Header::from_bytes(name.as_bytes(), value.as_bytes()).ok()
}
