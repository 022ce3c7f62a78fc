//! `whiplash serve`: a local web server with the explorer page and a JSON API over the
//! command layer, so its numbers are the command line's to the last bit.
//!
//! One thread accepts connections and gives each a thread of its own that reads its request
//! against the connection's deadlines ([`http`]), refuses what a page of another site could
//! forge, and hands a complete request to the few workers that compute ([`api`]): `GET /`
//! the page, `POST /api/simulate` and `POST /api/sensitivity` the documented API, `POST
//! /api/view`, `/api/tornado` and `/api/download/NAME` the page's. A slow client so holds
//! only its own thread, never a worker; past [`ServerConfig::connections`] a connection is
//! answered 503. A panic while answering is caught and answered 500, the worker kept. A
//! request names only compiled models and files under the server's data directories
//! ([`access`]), and its runs are bounded by the server's [`RunLimits`], smaller than the
//! command line's. The server writes no files.

pub mod access;
pub mod api;
pub mod error;
pub mod http;
pub mod page;
pub mod zip;

pub use access::Access;
pub use api::{Answer, Defaults};
pub use error::ServeError;
pub use http::{BODY_LIMIT, HEAD_LIMIT};

use crate::command::simulate::SimulateRequest;
use http::{Deadlines, Hosts, Request};
use std::io::Read;
use std::net::{IpAddr, Shutdown, SocketAddr, TcpListener, TcpStream};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use whiplash_spec::limits::RunLimits;

/// The worker threads that compute answers, each one request at a time.
pub const WORKERS: usize = 4;

/// The server's limits on a run, smaller than the command line's: an output grid of at most
/// 100 000 intervals (10 kHz over 10 s; the default scenario has 3 000), so an answer of
/// `/api/simulate` stays under some 100 MB, and local sensitivities of at most 50 000 000
/// values (some 400 MB while they are computed; the default scenario's against every
/// parameter hold some 10 600 000).
pub const SERVER_LIMITS: RunLimits = RunLimits {
    output_intervals: 1e5,
    sensitivity_values: 5e7,
};

/// How a server answers: its workers, its connections and their deadlines, the files a
/// request may name, the names it is reached by and the limits of a run. Tests shorten the
/// deadlines.
#[derive(Clone, Debug)]
pub struct ServerConfig {
    /// The threads that compute answers (at least one).
    pub workers: usize,
    /// The most connections read or answered at once; one more is answered 503.
    pub connections: usize,
    /// How long after it connects a client has to send its request's head.
    pub head_timeout: Duration,
    /// How long after it connects a client has to send its whole request.
    pub request_timeout: Duration,
    /// How long a client has to take its answer.
    pub write_timeout: Duration,
    /// The directories whose files a request may name (`--data`).
    pub data: Vec<PathBuf>,
    /// Names besides `localhost`, `127.0.0.1`, `[::1]` and the address bound that a request's
    /// `Host` may give (`--allow-host`), for a server bound to every interface.
    pub allow_hosts: Vec<String>,
    /// The limits of a run.
    pub limits: RunLimits,
    /// Called with each request's method and path before it is answered, on the worker that
    /// answers it: a test's way to inject a fault.
    pub hook: Option<fn(&str, &str)>,
}

impl Default for ServerConfig {
    fn default() -> ServerConfig {
        ServerConfig {
            workers: WORKERS,
            connections: 128,
            head_timeout: Duration::from_secs(10),
            request_timeout: Duration::from_secs(30),
            write_timeout: Duration::from_secs(30),
            data: Vec::new(),
            allow_hosts: Vec::new(),
            limits: SERVER_LIMITS,
            hook: None,
        }
    }
}

/// A server bound to its address, not yet answering.
pub struct Server {
    listener: TcpListener,
    shared: Arc<Shared>,
    address: SocketAddr,
}

/// A complete request for a worker, and where its answer goes.
struct Job {
    request: Request,
    reply: mpsc::Sender<Answer>,
}

/// What every thread reads.
struct Shared {
    defaults: Defaults,
    page: String,
    config: ServerConfig,
    /// The names a request's `Host` and `Origin` may give.
    hosts: Hosts,
    /// The connections open.
    open: AtomicUsize,
    /// Set when the threads are to stop.
    stop: AtomicBool,
}

impl Server {
    /// Bind `host:port` (`port` 0 picks a free one) for the model `model` (a compiled name or
    /// a file, the default model when `None`), which is loaded once here so that a bad one
    /// fails before the server starts, and so are data directories that are not ones.
    pub fn bind(
        host: &str,
        port: u16,
        model: Option<&str>,
        config: ServerConfig,
    ) -> Result<Server, ServeError> {
        let request = SimulateRequest::from(crate::command::Scenario {
            model: model.map(str::to_string),
            ..Default::default()
        });
        let loaded = request.scenario().load()?;
        let source = request.scenario().source().to_string();
        let access = Access::new(&config.data, &source)?;
        let page = page::page(&loaded.model, &source);
        let bind_error = |message: String| ServeError::Bind {
            address: format!("{host}:{port}"),
            message,
        };
        let listener = TcpListener::bind((host, port)).map_err(|e| bind_error(e.to_string()))?;
        let address = listener
            .local_addr()
            .map_err(|e| bind_error(e.to_string()))?;
        let mut names: Vec<String> = ["127.0.0.1", "localhost", "[::1]"]
            .iter()
            .map(|n| n.to_string())
            .collect();
        // the address bound, unless it is every interface's, which no Host names
        if !address.ip().is_unspecified() {
            names.push(match address.ip() {
                IpAddr::V6(ip) => format!("[{ip}]"),
                IpAddr::V4(ip) => ip.to_string(),
            });
            names.push(host.to_string());
        }
        names.extend(config.allow_hosts.iter().cloned());
        Ok(Server {
            listener,
            shared: Arc::new(Shared {
                defaults: Defaults {
                    model: source,
                    access,
                    limits: config.limits,
                },
                page,
                hosts: Hosts {
                    names,
                    port: address.port(),
                },
                config,
                open: AtomicUsize::new(0),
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

    /// Answer requests until the process ends.
    pub fn run(self) {
        for handle in self.spawn() {
            let _ = handle.join();
        }
    }

    /// Answer requests in the background; the server stops when the [`Running`] returned is
    /// dropped.
    pub fn start(self) -> Running {
        let shared = self.shared.clone();
        let address = self.address;
        let handles = self.spawn();
        Running {
            shared,
            address,
            handles,
        }
    }

    /// The accepting thread and the workers.
    fn spawn(self) -> Vec<std::thread::JoinHandle<()>> {
        let workers = self.shared.config.workers.max(1);
        let (jobs, queue) = mpsc::sync_channel::<Job>(self.shared.config.connections.max(1));
        let queue = Arc::new(Mutex::new(queue));
        let mut handles: Vec<_> = (0..workers)
            .map(|_| {
                let (shared, queue) = (self.shared.clone(), queue.clone());
                std::thread::spawn(move || work(&shared, &queue))
            })
            .collect();
        let shared = self.shared;
        let listener = self.listener;
        handles.push(std::thread::spawn(move || {
            accept(&shared, &listener, &jobs)
        }));
        handles
    }
}

/// Accept connections until stopped, each read and answered on a thread of its own.
fn accept(shared: &Arc<Shared>, listener: &TcpListener, jobs: &SyncSender<Job>) {
    while !shared.stop.load(Ordering::SeqCst) {
        // a failed accept (the client gone, no descriptors left) is that client's: the next
        // one is served
        let Ok((mut stream, _)) = listener.accept() else {
            continue;
        };
        if shared.stop.load(Ordering::SeqCst) {
            break;
        }
        let accepted = Instant::now();
        if shared.open.fetch_add(1, Ordering::SeqCst) >= shared.config.connections {
            shared.open.fetch_sub(1, Ordering::SeqCst);
            let busy = Answer::error(503, "the server has too many connections open");
            let deadline = accepted + Duration::from_secs(1);
            respond(&mut stream, &busy, false, deadline);
            continue;
        }
        let (own, jobs) = (shared.clone(), jobs.clone());
        let spawned = std::thread::Builder::new().spawn(move || {
            connection(&own, stream, accepted, &jobs);
            own.open.fetch_sub(1, Ordering::SeqCst);
        });
        if spawned.is_err() {
            // no thread for it: the connection is dropped, and so is its count
            shared.open.fetch_sub(1, Ordering::SeqCst);
        }
    }
}

/// Compute the answers of the requests queued until stopped, a panic answered 500.
fn work(shared: &Shared, queue: &Mutex<Receiver<Job>>) {
    loop {
        let job = {
            let Ok(queue) = queue.lock() else { return };
            queue.recv_timeout(Duration::from_millis(100))
        };
        match job {
            Ok(job) => {
                let answered = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    if let Some(hook) = shared.config.hook {
                        hook(&job.request.method, &job.request.path);
                    }
                    answer_request(shared, &job.request)
                }));
                let answer = answered.unwrap_or_else(|_| {
                    Answer::error(500, "the server failed answering this request")
                });
                // a connection given up waiting is no reason to stop
                let _ = job.reply.send(answer);
            }
            Err(RecvTimeoutError::Timeout) if !shared.stop.load(Ordering::SeqCst) => {}
            Err(_) => return,
        }
    }
}

/// The answer to a complete request that passed the checks of its headers.
fn answer_request(shared: &Shared, request: &Request) -> Answer {
    match std::str::from_utf8(&request.body) {
        Err(_) => Answer::error(400, "the body is not UTF-8 text"),
        Ok(body) => answer(
            &shared.defaults,
            &shared.page,
            &request.method,
            &request.path,
            body,
        ),
    }
}

/// Read one request from `stream` by its deadlines, have a worker answer it, write the
/// answer and close the connection.
fn connection(shared: &Shared, mut stream: TcpStream, accepted: Instant, jobs: &SyncSender<Job>) {
    let config = &shared.config;
    let deadlines = Deadlines {
        head: accepted + config.head_timeout,
        body: accepted + config.request_timeout,
    };
    let (answer, head_only, unread) = match http::read_request(&mut stream, deadlines) {
        Err(answer) => (answer, false, true),
        Ok(request) => {
            let head_only = request.method == "HEAD";
            let answer = match shared.hosts.refuse(&request) {
                Some(refused) => refused,
                None => ask(shared, request, jobs),
            };
            (answer, head_only, false)
        }
    };
    respond(
        &mut stream,
        &answer,
        head_only,
        Instant::now() + config.write_timeout,
    );
    if unread {
        drain(&mut stream);
    }
}

/// The answer of a worker to `request`, or a 503 when the server stops first.
fn ask(shared: &Shared, request: Request, jobs: &SyncSender<Job>) -> Answer {
    let stopping = || Answer::error(503, "the server is stopping");
    let (reply, answer) = mpsc::channel();
    if jobs.send(Job { request, reply }).is_err() {
        return stopping();
    }
    loop {
        match answer.recv_timeout(Duration::from_millis(200)) {
            Ok(answer) => return answer,
            Err(RecvTimeoutError::Timeout) if !shared.stop.load(Ordering::SeqCst) => {}
            Err(_) => return stopping(),
        }
    }
}

/// Write `answer` (its head only for a `HEAD`) by `deadline` and say the connection is done.
fn respond(stream: &mut TcpStream, answer: &Answer, head_only: bool, deadline: Instant) {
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
    // a client that went away, or takes too long, is no reason to stop
    let written = http::write_by(stream, head.as_bytes(), deadline);
    if written.is_ok() && !head_only {
        let _ = http::write_by(stream, &answer.body, deadline);
    }
    let _ = stream.shutdown(Shutdown::Write);
}

/// Closing with unread bytes (a body refused unread) would reset the connection and could
/// lose the answer: having said we are done, take what is still coming for a moment, at most
/// a few limits' worth.
fn drain(stream: &mut TcpStream) {
    let until = Instant::now() + Duration::from_millis(500);
    let mut rest = [0u8; 8192];
    let mut taken = 0;
    while taken < 16 * BODY_LIMIT {
        let left = until.saturating_duration_since(Instant::now());
        if left.is_zero() || stream.set_read_timeout(Some(left)).is_err() {
            break;
        }
        match stream.read(&mut rest) {
            Ok(0) | Err(_) => break,
            Ok(n) => taken += n,
        }
    }
}

/// A server answering in the background; dropped, it stops its threads.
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
        // the accepting thread waits in accept: a connection wakes it to see the flag
        let _ = TcpStream::connect(self.address);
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
        415 => "Unsupported Media Type",
        431 => "Request Header Fields Too Large",
        503 => "Service Unavailable",
        _ => "Internal Server Error",
    }
}
