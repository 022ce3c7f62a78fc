//! One HTTP/1.1 request read from a connection against its deadlines, and the checks of its
//! headers that a page of another site could forge (`Host`, `Origin`, `Content-Type`).
//!
//! The head (parsed by `httparse`) must arrive within its deadline and hold at most
//! [`HEAD_LIMIT`] bytes, the body by its `Content-Length` (at most [`BODY_LIMIT`]) within the
//! request's: each read waits only for what is left of the deadline, so a client sending a
//! byte at a time is answered 408 when it passes, however often it sends.

use super::api::Answer;
use std::io::{ErrorKind, Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

/// The largest request body the server reads (bytes), 64 KiB: a request of the API is a few
/// hundred bytes, a `set` of every parameter a few kilobytes.
pub const BODY_LIMIT: usize = 64 * 1024;

/// The largest request head (request line and headers) the server reads (bytes), 16 KiB.
pub const HEAD_LIMIT: usize = 16 * 1024;

/// A request as read from a connection: its method, path, headers and body.
#[derive(Debug)]
pub struct Request {
    /// `GET`, `POST`, `HEAD`, ….
    pub method: String,
    /// The path with its query.
    pub path: String,
    /// Each header's name (lowercase) and value (trimmed), in order.
    pub headers: Vec<(String, String)>,
    /// The body, `Content-Length` bytes.
    pub body: Vec<u8>,
}

impl Request {
    /// Every value of the header `name` (lowercase).
    fn values<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a str> + 'a {
        self.headers
            .iter()
            .filter(move |(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// The one value of the header `name` (lowercase), if given.
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// When a request must have arrived: its head by `head`, its body by `body`.
#[derive(Clone, Copy, Debug)]
pub struct Deadlines {
    /// The end of the head (request line and headers).
    pub head: Instant,
    /// The end of the body.
    pub body: Instant,
}

/// The answer to a request that did not arrive in time.
fn timed_out(what: &str) -> Answer {
    Answer::error(408, &format!("the request's {what} did not arrive in time"))
}

/// Read into `chunk` from `stream`, waiting no later than `deadline`: `Ok(0)` at the end,
/// the 408 when the deadline passes first.
fn read_by(
    stream: &mut TcpStream,
    chunk: &mut [u8],
    deadline: Instant,
    what: &str,
) -> Result<usize, Answer> {
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(timed_out(what));
        }
        // a zero timeout would mean none: the deadline is at least a millisecond away
        let _ = stream.set_read_timeout(Some(left.max(Duration::from_millis(1))));
        match stream.read(chunk) {
            Ok(n) => return Ok(n),
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                return Err(timed_out(what));
            }
            Err(e) => return Err(Answer::error(400, &format!("reading the request: {e}"))),
        }
    }
}

/// Read one request from `stream` by `deadlines`: the head up to [`HEAD_LIMIT`] (431 past
/// it), the body by its `Content-Length` up to [`BODY_LIMIT`] (413 past it, refused before it
/// is read); two `Host` headers or two different lengths are refused (400), and so is a body
/// in chunks (411).
pub fn read_request(stream: &mut TcpStream, deadlines: Deadlines) -> Result<Request, Answer> {
    let too_large = || {
        Answer::error(
            431,
            &format!("the request head is larger than {HEAD_LIMIT} bytes"),
        )
    };
    let mut buffer = Vec::with_capacity(4096);
    let mut chunk = [0u8; 8192];
    let head_end = loop {
        if let Some(end) = buffer.windows(4).position(|w| w == b"\r\n\r\n") {
            break end + 4;
        }
        if buffer.len() > HEAD_LIMIT {
            return Err(too_large());
        }
        match read_by(stream, &mut chunk, deadlines.head, "head")? {
            0 => return Err(Answer::error(400, "the request ended before its head did")),
            n => buffer.extend_from_slice(&chunk[..n]),
        }
    };
    if head_end > HEAD_LIMIT {
        return Err(too_large());
    }
    let mut slots = [httparse::EMPTY_HEADER; 64];
    let mut parsed = httparse::Request::new(&mut slots);
    match parsed.parse(&buffer[..head_end]) {
        Ok(httparse::Status::Complete(_)) => {}
        Err(httparse::Error::TooManyHeaders) => {
            return Err(Answer::error(431, "the request has more than 64 headers"));
        }
        Ok(httparse::Status::Partial) | Err(_) => {
            return Err(Answer::error(400, "the request is not HTTP/1.x"));
        }
    }
    let mut request = Request {
        method: parsed.method.unwrap_or("GET").to_string(),
        path: parsed.path.unwrap_or("/").to_string(),
        headers: parsed
            .headers
            .iter()
            .map(|h| {
                let value = String::from_utf8_lossy(h.value).trim().to_string();
                (h.name.to_ascii_lowercase(), value)
            })
            .collect(),
        body: Vec::new(),
    };
    if request.values("host").count() > 1 {
        return Err(Answer::error(
            400,
            "the request has more than one Host header",
        ));
    }
    if request.header("transfer-encoding").is_some() {
        return Err(Answer::error(
            411,
            "send the request body with a Content-Length, not in chunks",
        ));
    }
    let mut lengths: Vec<&str> = request.values("content-length").collect();
    lengths.dedup();
    let length = match lengths[..] {
        [] => 0,
        [text] => text
            .parse::<usize>()
            .map_err(|_| Answer::error(400, &format!("Content-Length `{text}` is not a length")))?,
        _ => {
            return Err(Answer::error(
                400,
                "the request has Content-Length headers that differ",
            ));
        }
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
        match read_by(stream, &mut chunk, deadlines.body, "body")? {
            0 => return Err(Answer::error(400, "the request ended before its body did")),
            n => body.extend_from_slice(&chunk[..n.min(length - body.len())]),
        }
    }
    request.body = body;
    Ok(request)
}

/// The names (lowercase, without a port) a request's `Host` may give for the server at
/// `port`, and that port: `Host: localhost:8080` is accepted when `localhost` is one of
/// them, and so is a `Host` without a port when the port is 80.
#[derive(Clone, Debug)]
pub struct Hosts {
    /// The names: `localhost`, `127.0.0.1`, `[::1]`, the address bound and those allowed.
    pub names: Vec<String>,
    /// The port bound.
    pub port: u16,
}

impl Hosts {
    /// Whether `host`, a `Host` header's value (`NAME[:PORT]`), names this server.
    pub fn accepts(&self, host: &str) -> bool {
        // an IPv6 literal keeps its colons inside its brackets
        let split = match host.rfind(':') {
            Some(at) if !host[at..].contains(']') => Some((&host[..at], &host[at + 1..])),
            _ => None,
        };
        let (name, port) = match split {
            Some((name, port)) => match port.parse::<u16>() {
                Ok(port) => (name, port),
                Err(_) => return false,
            },
            None => (host, 80),
        };
        port == self.port && self.names.iter().any(|n| n.eq_ignore_ascii_case(name))
    }

    /// The URL to open the server at, for a message.
    pub fn url(&self) -> String {
        let name = self.names.first().map_or("127.0.0.1", String::as_str);
        format!("http://{name}:{}/", self.port)
    }

    /// The refusal of `request` if a page of another site could have sent it: no `Host`
    /// (400), a `Host` not of this server (403, against DNS rebinding), an `Origin` not of
    /// this server (403), a POST whose body is not `application/json` (415, the type a page
    /// of another site cannot send without asking first).
    pub fn refuse(&self, request: &Request) -> Option<Answer> {
        let Some(host) = request.header("host") else {
            return Some(Answer::error(400, "the request has no Host header"));
        };
        if !self.accepts(host) {
            return Some(Answer::error(
                403,
                &format!(
                    "host `{host}` is not a name of this server: open it as {} (or start it \
                     with --allow-host NAME)",
                    self.url()
                ),
            ));
        }
        if let Some(origin) = request.header("origin") {
            let ours = origin
                .strip_prefix("http://")
                .is_some_and(|host| self.accepts(host));
            if !ours {
                return Some(Answer::error(
                    403,
                    &format!("origin `{origin}` is not this server's page"),
                ));
            }
        }
        if request.method == "POST" {
            let media = request
                .header("content-type")
                .and_then(|t| t.split(';').next())
                .map(str::trim);
            if !media.is_some_and(|m| m.eq_ignore_ascii_case("application/json")) {
                return Some(Answer::error(
                    415,
                    "send the request body as Content-Type: application/json",
                ));
            }
        }
        None
    }
}

/// Write `bytes` to `stream` by `deadline`, each write waiting only for what is left of it;
/// a client that takes its answer too slowly, or is gone, is given up.
pub fn write_by(stream: &mut TcpStream, bytes: &[u8], deadline: Instant) -> std::io::Result<()> {
    for piece in bytes.chunks(64 * 1024) {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(ErrorKind::TimedOut.into());
        }
        stream.set_write_timeout(Some(left.max(Duration::from_millis(1))))?;
        stream.write_all(piece)?;
    }
    stream.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(method: &str, headers: &[(&str, &str)]) -> Request {
        Request {
            method: method.into(),
            path: "/api/simulate".into(),
            headers: headers
                .iter()
                .map(|(n, v)| (n.to_string(), v.to_string()))
                .collect(),
            body: Vec::new(),
        }
    }

    #[test]
    fn a_host_names_the_server_with_its_port() {
        let hosts = Hosts {
            names: vec!["127.0.0.1".into(), "localhost".into(), "[::1]".into()],
            port: 8080,
        };
        for host in ["127.0.0.1:8080", "LOCALHOST:8080", "[::1]:8080"] {
            assert!(hosts.accepts(host), "{host}");
        }
        for host in [
            "127.0.0.1:8081",
            "localhost",
            "evil.example:8080",
            "[::1]",
            ":8080",
        ] {
            assert!(!hosts.accepts(host), "{host}");
        }
        let port_80 = Hosts { port: 80, ..hosts };
        assert!(port_80.accepts("localhost") && port_80.accepts("localhost:80"));
    }

    #[test]
    fn a_forged_request_is_refused_by_its_headers() {
        let hosts = Hosts {
            names: vec!["localhost".into()],
            port: 8080,
        };
        let json = ("content-type", "application/json; charset=utf-8");
        let status = |r: &Request| hosts.refuse(r).map(|a| a.status);
        assert_eq!(status(&request("POST", &[json])), Some(400));
        let host = ("host", "localhost:8080");
        assert_eq!(status(&request("POST", &[host, json])), None);
        assert_eq!(status(&request("GET", &[host])), None);
        assert_eq!(status(&request("POST", &[host])), Some(415));
        let plain = ("content-type", "text/plain");
        assert_eq!(status(&request("POST", &[host, plain])), Some(415));
        let ours = ("origin", "http://localhost:8080");
        assert_eq!(status(&request("POST", &[host, json, ours])), None);
        for origin in ["http://evil.example", "null", "https://localhost:8080"] {
            let theirs = ("origin", origin);
            assert_eq!(
                status(&request("POST", &[host, json, theirs])),
                Some(403),
                "{origin}"
            );
        }
        let foreign = ("host", "evil.example:8080");
        assert_eq!(status(&request("GET", &[foreign])), Some(403));
    }
}
