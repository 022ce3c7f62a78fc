//! `whiplash serve`: a local web server with the explorer page and a JSON API over the
//! command layer, so its numbers are the command line's to the last bit.
//!
//! A few worker threads each accept a connection, read one request (its head parsed by
//! `httparse`, its body by its `Content-Length`, at most [`BODY_LIMIT`]), answer it with a
//! function of its body ([`api`]) and close the connection: `GET /` the page, `POST
//! /api/simulate` and `POST /api/sensitivity` the documented API, `POST /api/view`,
//! `/api/tornado` and `/api/download/NAME` the page's. A body past the limit is answered 413
//! and not read; a bad request 400 with the command's message; the server keeps serving. It
//! writes no files.

pub mod api;
pub mod error;
pub mod page;
pub mod zip;

pub use api::{Answer, Defaults};
pub use error::ServeError;

use crate::command::simulate::SimulateRequest;
use std::io::{Read, Write};
use std::net::{IpAddr, Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// The largest request body the server reads (bytes), 64 KiB: a request of the API is a few
/// hundred bytes, a `set` of every parameter a few kilobytes.
pub const BODY_LIMIT: usize = 64 * 1024;

/// The largest request head (request line and headers) the server reads (bytes).
pub const HEAD_LIMIT: usize = 16 * 1024;

/// The worker threads that answer requests, each one connection at a time.
pub const WORKERS: usize = 4;

/// How long a worker waits for a client to send or take its bytes before it gives up on the
/// connection, so a client that stalls holds a worker no longer.
pub const TIMEOUT: Duration = Duration::from_secs(30);

/// A server bound to its address, not yet answering.
pub struct Server {
    listener: Arc<TcpListener>,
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
    /// Set when the workers are to stop.
    stop: AtomicBool,
}

impl Server {
    /// Bind `host:port` (`port` 0 picks a free one) for the model `model` (a compiled name or
    /// a file, the default model when `None`), which is loaded once here so that a bad one
    /// fails before the server starts.
    pub fn bind(host: &str, port: u16, model: Option<&str>) -> Result<Server, ServeError> {
        let request = SimulateRequest::from(crate::command::Scenario {
            model: model.map(str::to_string),
            ..Default::default()
        });
        let loaded = request.scenario().load()?;
        let source = request.scenario().source().to_string();
        let page = page::page(&loaded.model, &source);
        let bind_error = |message: String| ServeError::Bind {
            address: format!("{host}:{port}"),
            message,
        };
        let listener = TcpListener::bind((host, port)).map_err(|e| bind_error(e.to_string()))?;
        let address = listener
            .local_addr()
            .map_err(|e| bind_error(e.to_string()))?;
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
            listener: Arc::new(listener),
            shared: Arc::new(Shared {
                defaults: Defaults { model: source },
                page,
                hosts,
                stop: AtomicBool::new(false),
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
        for handle in self.spawn(workers) {
            let _ = handle.join();
        }
    }

    /// Answer requests on `workers` threads (at least one) in the background; they stop when
    /// the [`Running`] returned is dropped.
    pub fn start(self, workers: usize) -> Running {
        let shared = self.shared.clone();
        let address = self.address;
        let handles = self.spawn(workers);
        Running {
            shared,
            address,
            handles,
        }
    }

    fn spawn(self, workers: usize) -> Vec<std::thread::JoinHandle<()>> {
        (0..workers.max(1))
            .map(|_| {
                let listener = self.listener.clone();
                let shared = self.shared.clone();
                std::thread::spawn(move || {
                    while !shared.stop.load(Ordering::SeqCst) {
                        // a failed accept (the client gone, no descriptors left) is that
                        // client's: the next one is served
                        if let Ok((stream, _)) = listener.accept() {
                            if shared.stop.load(Ordering::SeqCst) {
                                break;
                            }
                            serve_connection(&shared, stream);
                        }
                    }
                })
            })
            .collect()
    }
}

/// A server answering in the background; dropped, it stops its workers.
pub struct Running {
    shared: Arc<Shared>,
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
        self.shared.stop.store(true, Ordering::SeqCst);
        // each worker waits in accept: a connection wakes it to see the flag
        for _ in &self.handles {
            let _ = TcpStream::connect(self.address);
        }
        for handle in self.handles.drain(..) {
            let _ = handle.join();
        }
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

/// A request as read from a connection: its method, path, `Host` and body, or the answer
/// that refuses it.
struct Request {
    method: String,
    path: String,
    host: Option<String>,
    body: Vec<u8>,
}

/// Read one request from `stream`: the head up to [`HEAD_LIMIT`], the body by its
/// `Content-Length` up to [`BODY_LIMIT`]; a body declared longer is refused before it is
/// read.
fn read_request(stream: &mut TcpStream) -> Result<Request, Answer> {
    let mut buffer = Vec::with_capacity(4096);
    let mut chunk = [0u8; 8192];
    let head_end = loop {
        if let Some(end) = buffer.windows(4).position(|w| w == b"\r\n\r\n") {
            break end + 4;
        }
        if buffer.len() > HEAD_LIMIT {
            return Err(Answer::error(
                431,
                &format!("the request head is larger than {HEAD_LIMIT} bytes"),
            ));
        }
        match stream.read(&mut chunk) {
            Ok(0) => return Err(Answer::error(400, "the request ended before its head did")),
            Ok(n) => buffer.extend_from_slice(&chunk[..n]),
            Err(e) => return Err(Answer::error(408, &format!("reading the request: {e}"))),
        }
    };
    let mut headers = [httparse::EMPTY_HEADER; 64];
    let mut parsed = httparse::Request::new(&mut headers);
    match parsed.parse(&buffer[..head_end]) {
        Ok(httparse::Status::Complete(_)) => {}
        Ok(httparse::Status::Partial) | Err(_) => {
            return Err(Answer::error(400, "the request is not HTTP/1.x"));
        }
    }
    let header = |name: &str| {
        parsed
            .headers
            .iter()
            .find(|h| h.name.eq_ignore_ascii_case(name))
            .map(|h| String::from_utf8_lossy(h.value).trim().to_string())
    };
    if header("Transfer-Encoding").is_some() {
        return Err(Answer::error(
            411,
            "send the request body with a Content-Length, not in chunks",
        ));
    }
    let length = match header("Content-Length") {
        None => 0,
        Some(text) => text
            .parse::<usize>()
            .map_err(|_| Answer::error(400, &format!("Content-Length `{text}` is not a length")))?,
    };
    if length > BODY_LIMIT {
        return Err(Answer::error(
            413,
            &format!("the request body is larger than {BODY_LIMIT} bytes"),
        ));
    }
    let mut body = buffer[head_end..].to_vec();
    body.truncate(length);
    while body.len() < length {
        match stream.read(&mut chunk) {
            Ok(0) => return Err(Answer::error(400, "the request ended before its body did")),
            Ok(n) => body.extend_from_slice(&chunk[..n.min(length - body.len())]),
            Err(e) => return Err(Answer::error(408, &format!("reading the request: {e}"))),
        }
    }
    Ok(Request {
        method: parsed.method.unwrap_or("GET").to_string(),
        path: parsed.path.unwrap_or("/").to_string(),
        host: header("Host"),
        body,
    })
}

/// Read one request from `stream`, answer it and close the connection.
fn serve_connection(shared: &Shared, mut stream: TcpStream) {
    // a client that stalls is given up after TIMEOUT
    let _ = stream.set_read_timeout(Some(TIMEOUT));
    let _ = stream.set_write_timeout(Some(TIMEOUT));
    let (answer, head_only, unread) = match read_request(&mut stream) {
        Err(answer) => (answer, false, true),
        Ok(request) => {
            let refused = match (&shared.hosts, &request.host) {
                (Some(hosts), Some(host)) if !hosts.iter().any(|h| h == host) => Some(host),
                _ => None,
            };
            let answer = match (refused, String::from_utf8(request.body)) {
                (Some(host), _) => Answer::error(
                    403,
                    &format!(
                        "host `{host}` is not this server's: open it as http://{}",
                        hosts_first(shared)
                    ),
                ),
                (None, Err(_)) => Answer::error(400, "the body is not UTF-8 text"),
                (None, Ok(body)) => answer(
                    &shared.defaults,
                    &shared.page,
                    &request.method,
                    &request.path,
                    &body,
                ),
            };
            (answer, request.method == "HEAD", false)
        }
    };
    let mut head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n",
        answer.status,
        reason(answer.status),
        answer.content_type,
        answer.body.len()
    );
    if let Some(name) = &answer.filename {
        head.push_str(&format!(
            "Content-Disposition: attachment; filename=\"{name}\"\r\n"
        ));
    }
    head.push_str("\r\n");
    // a client that went away is no reason to stop
    let _ = stream.write_all(head.as_bytes());
    if !head_only {
        let _ = stream.write_all(&answer.body);
    }
    let _ = stream.flush();
    let _ = stream.shutdown(Shutdown::Write);
    if !unread {
        return;
    }
    // Closing with unread bytes (a body refused unread) would reset the connection and could
    // lose the answer: having said we are done, take what is still coming for a moment, at
    // most a few limits' worth.
    let _ = stream.set_read_timeout(Some(Duration::from_millis(500)));
    let mut rest = [0u8; 8192];
    let mut taken = 0;
    while taken < 16 * BODY_LIMIT {
        match stream.read(&mut rest) {
            Ok(0) | Err(_) => break,
            Ok(n) => taken += n,
        }
    }
}

fn hosts_first(shared: &Shared) -> &str {
    shared
        .hosts
        .as_ref()
        .and_then(|h| h.first())
        .map_or("", String::as_str)
}

/// The reason phrase of the statuses the server answers with.
fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        411 => "Length Required",
        413 => "Content Too Large",
        431 => "Request Header Fields Too Large",
        _ => "Internal Server Error",
    }
}
