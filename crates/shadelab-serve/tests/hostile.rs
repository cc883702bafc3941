//! Hostile and malformed requests against a running server on the loopback address: each gets
//! its refusal (status and reason), and after all of them, many idle connections included, the
//! server still answers the page and a view.

use shadelab_serve::App;
use shadelab_serve::http::{MAX_HEAD_BYTES, ServeConfig, Server};
use shadelab_serve::view::Catalog;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

/// Connections the test server allows at once.
const MAX_CONNECTIONS: usize = 8;
/// Its head deadline: short, so that the idle connections are closed within the test.
const HEAD_TIMEOUT: Duration = Duration::from_millis(700);

fn start() -> SocketAddr {
    let config = ServeConfig {
        port: 0,
        max_connections: MAX_CONNECTIONS,
        head_timeout: HEAD_TIMEOUT,
        ..ServeConfig::default()
    };
    Server::bind(App::new(Catalog::default()), config)
        .expect("binds")
        .spawn()
        .expect("runs")
}

/// Send `bytes`, read the whole answer; the status code (0 when the server closed without one).
fn send(addr: SocketAddr, bytes: &[u8]) -> (u16, String) {
    let mut s = TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    let _ = s.write_all(bytes);
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    let text = String::from_utf8_lossy(&out).into_owned();
    let status = text
        .strip_prefix("HTTP/1.1 ")
        .and_then(|t| t.get(..3))
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (status, text)
}

fn get(addr: SocketAddr, target: &str, extra: &str) -> (u16, String) {
    send(
        addr,
        format!("GET {target} HTTP/1.1\r\nHost: {addr}\r\n{extra}\r\n").as_bytes(),
    )
}

fn assert_alive(addr: SocketAddr) {
    let (status, body) = get(addr, "/", "");
    assert_eq!(status, 200, "{body}");
    assert!(body.contains("shadelab explorer"));
    let (status, body) = get(addr, "/api/view?mesh=cube&w=64&h=48", "");
    assert_eq!(status, 200, "{body}");
    assert!(body.contains("\"png\""));
}

#[test]
fn hostile_requests_are_refused_and_the_server_stays_up() {
    let addr = start();
    assert_alive(addr);
    let port = addr.port();
    let big = "9".repeat(40);
    let cases: Vec<(String, u16, &str)> = vec![
        // Paths never reach the file system: traversal is just an unknown page.
        (
            "GET /../../etc/passwd HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            404,
            "no such page",
        ),
        (
            "GET /%2e%2e/%2e%2e/etc/passwd HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            404,
            "no such page",
        ),
        (
            "GET /api/view?mesh=../../etc/passwd HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            400,
            "not allowed",
        ),
        (
            "GET /api/view?mesh=%2Fetc%2Fpasswd HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            400,
            "not allowed",
        ),
        (
            "GET /api/view?mesh=passwd.obj HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            400,
            "neither a generator",
        ),
        (
            "GET /api/view?mesh=file0 HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            400,
            "0 file(s)",
        ),
        // Oversized parameters: the CLI's limits.
        (
            format!("GET /api/view?w={big} HTTP/1.1\r\nHost: H\r\n\r\n"),
            400,
            "`w`",
        ),
        (
            "GET /api/view?w=32768&h=32768 HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            400,
            "exceeds the limit",
        ),
        (
            "GET /api/view?mesh=uv-sphere-99999x99999 HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            400,
            "limit",
        ),
        (
            "GET /api/view?n=1e30 HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            400,
            "`n`",
        ),
        (
            format!(
                "GET /api/view?mesh={} HTTP/1.1\r\nHost: H\r\n\r\n",
                "a".repeat(5000)
            ),
            400,
            "at most 64",
        ),
        (
            format!(
                "GET /?{} HTTP/1.1\r\nHost: H\r\n\r\n",
                "x".repeat(MAX_HEAD_BYTES + 10)
            ),
            431,
            "too large",
        ),
        // Foreign Host and Origin (DNS rebinding; a page elsewhere).
        (
            "GET / HTTP/1.1\r\nHost: evil.example:80\r\n\r\n".into(),
            403,
            "not this server",
        ),
        (
            format!("GET / HTTP/1.1\r\nHost: evil.example:{port}\r\n\r\n"),
            403,
            "not this server",
        ),
        ("GET / HTTP/1.1\r\n\r\n".into(), 400, "no Host"),
        (
            "GET / HTTP/1.1\r\nHost: H\r\nHost: H\r\n\r\n".into(),
            400,
            "more than one Host",
        ),
        (
            "GET /api/view HTTP/1.1\r\nHost: H\r\nOrigin: http://evil.example\r\n\r\n".into(),
            403,
            "another origin",
        ),
        (
            "GET /api/view HTTP/1.1\r\nHost: H\r\nOrigin: null\r\n\r\n".into(),
            403,
            "another origin",
        ),
        (
            "GET /api/view HTTP/1.1\r\nHost: H\r\nSec-Fetch-Site: cross-site\r\n\r\n".into(),
            403,
            "cross-site",
        ),
        // The rotation sweep's routes: the same validation, the same origin checks.
        (
            "GET /api/rotation?mesh=../../etc/passwd HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            400,
            "not allowed",
        ),
        (
            format!("GET /api/rotation?w={big} HTTP/1.1\r\nHost: H\r\n\r\n"),
            400,
            "`w`",
        ),
        (
            "GET /api/rotation/cancel HTTP/1.1\r\nHost: H\r\nOrigin: http://evil.example\r\n\r\n"
                .into(),
            403,
            "another origin",
        ),
        // Methods and bodies.
        (
            "POST /api/view HTTP/1.1\r\nHost: H\r\nContent-Length: 5\r\n\r\nhello".into(),
            413,
            "bodies",
        ),
        (
            "PUT / HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            405,
            "GET and HEAD",
        ),
        (
            "GET / HTTP/1.1\r\nHost: H\r\nTransfer-Encoding: chunked\r\n\r\n".into(),
            501,
            "bodies",
        ),
        // Garbage.
        ("\u{1}\u{2}\u{3}garbage\r\n\r\n".into(), 400, "request line"),
        (
            "GET / HTTP/9.9\r\nHost: H\r\n\r\n".into(),
            505,
            "HTTP/1.0 or HTTP/1.1",
        ),
        (
            "GET / HTTP/1.1\r\nno colon here\r\n\r\n".into(),
            400,
            "header line",
        ),
        (
            "GET  / HTTP/1.1\r\nHost: H\r\n\r\n".into(),
            400,
            "request line",
        ),
    ];
    for (req, status, why) in &cases {
        let req = req.replace("Host: H\r\n", &format!("Host: 127.0.0.1:{port}\r\n"));
        let (got, text) = send(addr, req.as_bytes());
        assert_eq!(got, *status, "{:?}: {text}", &req[..req.len().min(80)]);
        assert!(
            text.contains(why),
            "{:?}: {text}",
            &req[..req.len().min(80)]
        );
    }
    // Not UTF-8, and random bytes with no end of head (closed at the deadline).
    let (got, _) = send(addr, b"GET /\xff\xfe HTTP/1.1\r\nHost: x\r\n\r\n");
    assert_eq!(got, 400);
    let noise: Vec<u8> = (0..3000u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    let (got, _) = send(addr, &noise);
    assert!(matches!(got, 0 | 400 | 408 | 431), "{got}");
    assert_alive(addr);
}

#[test]
fn many_idle_connections_are_bounded_and_then_closed() {
    let addr = start();
    // Twice the bound, all idle: the first MAX_CONNECTIONS hold a slot until the head deadline,
    // the others are answered 503 at once.
    let idle: Vec<TcpStream> = (0..2 * MAX_CONNECTIONS)
        .map(|_| TcpStream::connect(addr).expect("connects"))
        .collect();
    std::thread::sleep(Duration::from_millis(100));
    let (status, body) = get(addr, "/", "");
    assert_eq!(status, 503, "{body}");
    // After the deadline the idle ones are closed and the server answers again.
    std::thread::sleep(HEAD_TIMEOUT + Duration::from_millis(500));
    for mut s in idle {
        s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        let mut buf = Vec::new();
        // Closed by the server: end of stream (possibly after a 503).
        let _ = s.read_to_end(&mut buf);
    }
    assert_alive(addr);
    // A client sending its head a byte at a time is cut off at the deadline, not held open.
    let mut slow = TcpStream::connect(addr).unwrap();
    let t = std::time::Instant::now();
    let mut closed = false;
    for b in b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Pad: "
        .iter()
        .cycle()
    {
        if slow.write_all(&[*b]).is_err() {
            closed = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
        if t.elapsed() > HEAD_TIMEOUT * 6 {
            break;
        }
    }
    let mut buf = Vec::new();
    slow.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let _ = slow.read_to_end(&mut buf);
    assert!(
        closed || String::from_utf8_lossy(&buf).starts_with("HTTP/1.1 408"),
        "the slow client was not cut off: {}",
        String::from_utf8_lossy(&buf)
    );
    assert_alive(addr);
}
