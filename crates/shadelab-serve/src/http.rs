//! The HTTP/1.1 edge on `std::net`: one thread per connection up to a bound, a deadline on the
//! request head, no request bodies, one response per connection (`Connection: close`). What a
//! request may ask is decided by [`crate::App::handle`]; this module only reads and writes bytes,
//! and never lets a malformed request or a panicking handler take the server down.

use crate::{App, Request, Response};
use std::io::{Read, Write};
use std::net::{IpAddr, SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Largest request head (request line and headers), bytes.
pub const MAX_HEAD_BYTES: usize = 16 * 1024;
/// Most header lines in a request.
pub const MAX_HEADERS: usize = 64;

/// How a server listens and what it allows.
#[derive(Clone, Debug)]
pub struct ServeConfig {
    /// Address to bind (loopback unless told otherwise).
    pub bind: IpAddr,
    /// Port (0: any free port).
    pub port: u16,
    /// Most connections open at once; more are answered 503 and closed.
    pub max_connections: usize,
    /// Time a client has to send its whole request head; an idle or slow connection is closed
    /// after it.
    pub head_timeout: Duration,
    /// Time a client has to take a response.
    pub write_timeout: Duration,
}

impl Default for ServeConfig {
    fn default() -> Self {
        Self {
            bind: IpAddr::from([127, 0, 0, 1]),
            port: 8017,
            max_connections: 32,
            head_timeout: Duration::from_secs(5),
            write_timeout: Duration::from_secs(10),
        }
    }
}

/// A bound server, not yet accepting.
#[derive(Debug)]
pub struct Server {
    listener: TcpListener,
    app: Arc<App>,
    config: ServeConfig,
}

impl Server {
    /// Bind `config`'s address; the app then accepts the `Host` names of that address and port.
    pub fn bind(mut app: App, config: ServeConfig) -> std::io::Result<Self> {
        let listener = TcpListener::bind(SocketAddr::new(config.bind, config.port))?;
        app.allow_address(listener.local_addr()?);
        Ok(Self {
            listener,
            app: Arc::new(app),
            config,
        })
    }

    /// The bound address (with the port chosen when asked for port 0).
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    /// Accept connections until the listener fails.
    pub fn run(self) -> std::io::Result<()> {
        let open = Arc::new(AtomicUsize::new(0));
        for stream in self.listener.incoming() {
            let Ok(mut stream) = stream else {
                // A connection that failed before accept finished (reset, out of descriptors):
                // drop it; the listener still works.
                continue;
            };
            if open.load(Ordering::Acquire) >= self.config.max_connections {
                let _ = stream.set_write_timeout(Some(Duration::from_millis(500)));
                let _ = write_response(
                    &mut stream,
                    &Response::text(503, "too many connections; try again"),
                    false,
                );
                continue;
            }
            open.fetch_add(1, Ordering::AcqRel);
            let guard = OpenGuard(open.clone());
            let app = self.app.clone();
            let config = self.config.clone();
            let spawned = std::thread::Builder::new()
                .name("shadelab-serve-conn".into())
                .spawn(move || {
                    let _guard = guard;
                    connection(&app, &config, stream);
                });
            // A thread that cannot start drops its guard (and the stream) with the closure.
            drop(spawned);
        }
        Ok(())
    }

    /// Run on a background thread; returns the address (for tests and the browser check).
    pub fn spawn(self) -> std::io::Result<SocketAddr> {
        let addr = self.local_addr()?;
        std::thread::Builder::new()
            .name("shadelab-serve-accept".into())
            .spawn(move || {
                let _ = self.run();
            })?;
        Ok(addr)
    }
}

/// Counts a connection as open until dropped.
struct OpenGuard(Arc<AtomicUsize>);

impl Drop for OpenGuard {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::AcqRel);
    }
}

fn connection(app: &App, config: &ServeConfig, mut stream: TcpStream) {
    let _ = stream.set_write_timeout(Some(config.write_timeout));
    let response = match read_head(&mut stream, config.head_timeout) {
        Ok(req) => {
            let head = req.method == "HEAD";
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| app.handle(&req)))
                .unwrap_or_else(|_| Response::text(500, "internal error"));
            (r, head)
        }
        Err(HeadError::Closed) => return,
        Err(HeadError::Bad(status, why)) => (Response::text(status, why), false),
    };
    let _ = write_response(&mut stream, &response.0, response.1);
    let _ = stream.shutdown(std::net::Shutdown::Write);
}

enum HeadError {
    /// The client went away or timed out before sending a request.
    Closed,
    /// A malformed request: the status and why.
    Bad(u16, &'static str),
}

/// Read and parse the request head within `timeout` (a deadline for the whole head, so a client
/// sending a byte at a time cannot hold the connection).
fn read_head(stream: &mut TcpStream, timeout: Duration) -> Result<Request, HeadError> {
    let deadline = Instant::now() + timeout;
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0u8; 2048];
    let end = loop {
        if let Some(i) = find(&buf, b"\r\n\r\n") {
            break i;
        }
        if buf.len() > MAX_HEAD_BYTES {
            return Err(HeadError::Bad(431, "request head too large"));
        }
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(if buf.is_empty() {
                HeadError::Closed
            } else {
                HeadError::Bad(408, "request head not received in time")
            });
        }
        if stream.set_read_timeout(Some(left)).is_err() {
            return Err(HeadError::Closed);
        }
        match stream.read(&mut chunk) {
            Ok(0) => {
                return Err(if buf.is_empty() {
                    HeadError::Closed
                } else {
                    HeadError::Bad(400, "connection closed inside the request head")
                });
            }
            Ok(n) => buf.extend_from_slice(&chunk[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(_) if buf.is_empty() => return Err(HeadError::Closed),
            Err(_) => return Err(HeadError::Bad(408, "request head not received in time")),
        }
    };
    if end > MAX_HEAD_BYTES {
        return Err(HeadError::Bad(431, "request head too large"));
    }
    parse_head(&buf[..end])
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn parse_head(head: &[u8]) -> Result<Request, HeadError> {
    let text =
        std::str::from_utf8(head).map_err(|_| HeadError::Bad(400, "request head is not UTF-8"))?;
    let mut lines = text.split("\r\n");
    let line = lines.next().unwrap_or("");
    let parts: Vec<&str> = line.split(' ').collect();
    let [method, target, version] = parts.as_slice() else {
        return Err(HeadError::Bad(400, "malformed request line"));
    };
    if method.is_empty() || !method.bytes().all(|b| b.is_ascii_uppercase()) {
        return Err(HeadError::Bad(400, "malformed method"));
    }
    if !target.starts_with('/') || target.bytes().any(|b| b <= b' ' || b == 0x7f) {
        return Err(HeadError::Bad(400, "malformed request target"));
    }
    if *version != "HTTP/1.1" && *version != "HTTP/1.0" {
        return Err(HeadError::Bad(505, "HTTP/1.0 or HTTP/1.1 only"));
    }
    let mut headers = Vec::new();
    for l in lines {
        if headers.len() >= MAX_HEADERS {
            return Err(HeadError::Bad(431, "too many header lines"));
        }
        let (name, value) = l
            .split_once(':')
            .ok_or(HeadError::Bad(400, "malformed header line"))?;
        if name.is_empty() || name.bytes().any(|b| b <= b' ' || b == 0x7f) {
            return Err(HeadError::Bad(400, "malformed header name"));
        }
        let name = name.to_ascii_lowercase();
        let value = value.trim().to_string();
        if name == "transfer-encoding" {
            return Err(HeadError::Bad(501, "request bodies are not accepted"));
        }
        if name == "content-length" && value != "0" {
            return Err(HeadError::Bad(413, "request bodies are not accepted"));
        }
        headers.push((name, value));
    }
    Ok(Request {
        method: method.to_string(),
        target: target.to_string(),
        headers,
    })
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        409 => "Conflict",
        413 => "Content Too Large",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        501 => "Not Implemented",
        503 => "Service Unavailable",
        505 => "HTTP Version Not Supported",
        _ => "Unknown",
    }
}

fn write_response(stream: &mut TcpStream, r: &Response, head_only: bool) -> std::io::Result<()> {
    let mut out = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nConnection: close\r\n\
         Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nX-Frame-Options: DENY\r\n\
         Referrer-Policy: no-referrer\r\nCross-Origin-Resource-Policy: same-origin\r\n\
         Content-Security-Policy: default-src 'none'; img-src 'self' data:; style-src 'unsafe-inline'; \
         script-src 'unsafe-inline'; connect-src 'self'; base-uri 'none'; form-action 'none'; \
         frame-ancestors 'none'\r\n",
        r.status,
        reason(r.status),
        r.content_type,
        r.body.len()
    );
    if let Some(name) = &r.attachment {
        out.push_str(&format!(
            "Content-Disposition: attachment; filename=\"{name}\"\r\n"
        ));
    }
    out.push_str("\r\n");
    stream.write_all(out.as_bytes())?;
    if !head_only {
        stream.write_all(&r.body)?;
    }
    stream.flush()
}
