//! The explorer in a real browser: `shadelab serve` on the loopback address, headless Chromium
//! driven over the DevTools protocol (`--remote-debugging-pipe`: JSON messages on file
//! descriptors 3 and 4, NUL-terminated) loads the page, changes the shading, tessellation,
//! light and rotation controls through the page's own DOM (the light by dragging on the image
//! with mouse events), and the page's image and numbers must then be the bytes and values the
//! CLI gives for the scene the page exports; then it runs the rotation-range sweep with the
//! page's button, follows its progress bar to the end, and compares the sweep's table with
//! `shadelab analyze rotation` on the same scene. Skips, saying so, without Chromium, unless
//! `SHADELAB_REQUIRE_BROWSER=1` (CI), when a missing Chromium fails. With
//! `SHADELAB_SERVE_SCREENSHOT=PATH` it also writes the page's screenshot there (the README's
//! `docs/serve.png`).

mod serve_common;

use serde_json::{Value, json};
use serve_common::{cli_truth, scratch, unbase64, worst_edge};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};

/// How long one DevTools command or one page update may take (generous: the machine is shared).
const TIMEOUT: Duration = Duration::from_secs(120);

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("SHADELAB_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|name| {
            Command::new("sh")
                .arg("-c")
                .arg(format!("command -v {name}"))
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .map(PathBuf::from)
}

/// Kills its process when dropped (the test's server and browser, never anything else).
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A DevTools session over Chromium's pipe.
struct Cdp {
    input: ChildStdin,
    messages: Receiver<Value>,
    next_id: u64,
    session: Option<String>,
}

impl Cdp {
    fn call(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({ "id": id, "method": method, "params": params });
        if let Some(s) = &self.session {
            msg["sessionId"] = json!(s);
        }
        let mut bytes = msg.to_string().into_bytes();
        bytes.push(0);
        self.input.write_all(&bytes).expect("writing to Chromium");
        let deadline = Instant::now() + TIMEOUT;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let m = self
                .messages
                .recv_timeout(left)
                .unwrap_or_else(|_| panic!("no answer from Chromium to {method}"));
            if m["id"] == json!(id) {
                assert!(m.get("error").is_none(), "{method}: {m}");
                return m["result"].clone();
            }
        }
    }

    /// Evaluate `js` in the page; its value (awaited if a promise).
    fn eval(&mut self, js: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({ "expression": js, "returnByValue": true, "awaitPromise": true }),
        );
        assert!(r.get("exceptionDetails").is_none(), "{js}: {r}");
        r["result"]["value"].clone()
    }

    /// Wait until the page has answered every change (its `data-state` is `idle`).
    fn settle(&mut self) {
        // A change event starts a request at once; give the page a turn to start it.
        std::thread::sleep(Duration::from_millis(100));
        let t = Instant::now();
        while self.eval("document.body && document.body.dataset.state") != json!("idle") {
            assert!(t.elapsed() < TIMEOUT, "the page did not settle");
            std::thread::sleep(Duration::from_millis(50));
        }
        let status = self.eval("document.getElementById('status').className");
        assert_ne!(
            status,
            json!("err"),
            "{}",
            self.eval("document.getElementById('status').textContent")
        );
    }

    /// Set control `id` to `value` as a user would, firing its `event`.
    fn set(&mut self, id: &str, value: &str, event: &str) {
        let js = format!(
            "(() => {{ const e = document.getElementById({id}); e.value = {value}; \
             e.dispatchEvent(new Event({event}, {{ bubbles: true }})); return e.value; }})()",
            id = json!(id),
            value = json!(value),
            event = json!(event)
        );
        assert_eq!(self.eval(&js), json!(value), "control {id}");
    }
}

fn http_get(base: &str, path: &str) -> Vec<u8> {
    let host = base
        .trim_start_matches("http://")
        .trim_end_matches('/')
        .to_string();
    let mut s = std::net::TcpStream::connect(&host).expect("connects to the server");
    write!(s, "GET {path} HTTP/1.1\r\nHost: {host}\r\n\r\n").unwrap();
    let mut out = Vec::new();
    s.read_to_end(&mut out).unwrap();
    let end = out
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a response head");
    assert!(
        out.starts_with(b"HTTP/1.1 200"),
        "{path}: {}",
        String::from_utf8_lossy(&out)
    );
    out[end + 4..].to_vec()
}

#[test]
fn the_explorer_in_chromium_shows_the_cli_values_for_its_exported_scene() {
    let Some(browser) = chromium() else {
        assert!(
            std::env::var_os("SHADELAB_REQUIRE_BROWSER").is_none_or(|v| v != "1"),
            "SHADELAB_REQUIRE_BROWSER=1 but no Chromium is installed (bash tools/browser/install.sh)"
        );
        eprintln!("skipped: no Chromium (bash tools/browser/install.sh installs Debian's)");
        return;
    };
    let dir = scratch("browser");
    let mut server = Killed(
        Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .args(["-q", "serve", "--port", "0"])
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("starting shadelab serve"),
    );
    let mut line = String::new();
    BufReader::new(server.0.stdout.take().unwrap())
        .read_line(&mut line)
        .expect("the server's address");
    let base = line.trim().to_string();
    assert!(base.starts_with("http://127.0.0.1:"), "{base}");

    let profile = dir.join("profile");
    std::fs::create_dir_all(&profile).unwrap();
    // Chromium's pipe is its descriptors 3 (commands in) and 4 (messages out): the shell maps
    // them onto our stdin and stdout.
    let cmd = "exec \"$0\" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
         --disable-background-networking --disable-component-update --disable-sync \
         --disable-extensions --window-size=1400,900 --user-data-dir=\"$1\" \
         --remote-debugging-pipe about:blank 3<&0 4>&1 0</dev/null 1>/dev/null";
    let mut chrome = Killed(
        Command::new("sh")
            .arg("-c")
            .arg(cmd)
            .arg(&browser)
            .arg(&profile)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("starting Chromium"),
    );
    let (tx, messages) = channel();
    let mut out = chrome.0.stdout.take().unwrap();
    std::thread::spawn(move || {
        let mut buf = Vec::new();
        let mut chunk = [0u8; 65536];
        while let Ok(n) = out.read(&mut chunk) {
            if n == 0 {
                break;
            }
            buf.extend_from_slice(&chunk[..n]);
            while let Some(i) = buf.iter().position(|&b| b == 0) {
                let msg: Vec<u8> = buf.drain(..=i).collect();
                if let Ok(v) = serde_json::from_slice::<Value>(&msg[..msg.len() - 1])
                    && tx.send(v).is_err()
                {
                    return;
                }
            }
        }
    });
    let mut cdp = Cdp {
        input: chrome.0.stdin.take().unwrap(),
        messages,
        next_id: 0,
        session: None,
    };
    let targets = cdp.call("Target.getTargets", json!({}));
    let page = targets["targetInfos"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["type"] == json!("page"))
        .expect("a page target")["targetId"]
        .clone();
    let attached = cdp.call(
        "Target.attachToTarget",
        json!({ "targetId": page, "flatten": true }),
    );
    cdp.session = Some(attached["sessionId"].as_str().unwrap().to_string());
    cdp.call("Page.enable", json!({}));
    cdp.call("Runtime.enable", json!({}));
    cdp.call("Page.navigate", json!({ "url": base }));
    cdp.settle();
    let first_png = cdp.eval("document.getElementById('view').src");

    // The controls, through the page's DOM.
    cdp.set("shading", "phong", "change");
    cdp.set("seg-a", "48", "change");
    cdp.set("seg-b", "24", "change");
    cdp.set("rotation", "25", "input");
    cdp.settle();
    assert_ne!(cdp.eval("document.getElementById('view').src"), first_png);
    // The light: a drag across the image with the mouse.
    let rect = cdp.eval(
        "(() => { const b = document.getElementById('view').getBoundingClientRect(); \
         return [b.left, b.top, b.width, b.height]; })()",
    );
    let r: Vec<f64> = rect
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let (x0, y0) = (r[0] + 0.3 * r[2], r[1] + 0.3 * r[3]);
    let (x1, y1) = (r[0] + 0.62 * r[2], r[1] + 0.41 * r[3]);
    for (kind, x, y) in [
        ("mousePressed", x0, y0),
        ("mouseMoved", 0.5 * (x0 + x1), 0.5 * (y0 + y1)),
        ("mouseMoved", x1, y1),
        ("mouseReleased", x1, y1),
    ] {
        cdp.call(
            "Input.dispatchMouseEvent",
            json!({ "type": kind, "x": x, "y": y, "button": "left", "buttons": 1, "clickCount": 1 }),
        );
    }
    cdp.settle();
    let light = cdp.eval("document.getElementById('light').value");
    assert_ne!(light, json!("-0.4,0.5,0.768"), "the drag moved the light");

    // What the page shows now.
    let src = cdp.eval("document.getElementById('view').src");
    let png = unbase64(
        src.as_str()
            .unwrap()
            .strip_prefix("data:image/png;base64,")
            .expect("a PNG data URL"),
    );
    let cells = cdp.eval(
        "Object.fromEntries([...document.querySelectorAll('#measures td[data-value]')]\
         .map((c) => [c.id, c.dataset.value]))",
    );
    let export = cdp
        .eval("document.getElementById('export').getAttribute('href')")
        .as_str()
        .unwrap()
        .to_string();
    let mesh_href = cdp
        .eval("document.getElementById('export-mesh').getAttribute('href')")
        .as_str()
        .unwrap()
        .to_string();
    assert!(export.contains("shading=phong") && export.contains("uv-sphere-48x24"));
    assert!(export.contains("rot=25") && export.contains(light.as_str().unwrap()));
    if let Some(path) = std::env::var_os("SHADELAB_SERVE_SCREENSHOT") {
        let shot = cdp.call("Page.captureScreenshot", json!({ "format": "png" }));
        std::fs::write(&path, unbase64(shot["data"].as_str().unwrap())).unwrap();
        eprintln!("wrote {}", PathBuf::from(path).display());
    }

    // The CLI on the exported scene.
    let toml = String::from_utf8(http_get(&base, &export)).unwrap();
    let obj = String::from_utf8(http_get(&base, &mesh_href)).unwrap();
    let ppd: f64 = cdp
        .eval("document.getElementById('ppd').value")
        .as_str()
        .unwrap()
        .parse()
        .unwrap();
    let truth = cli_truth(&dir, &toml, Some(("uv-sphere-48x24.obj", &obj)), ppd);
    assert!(
        png == truth.png,
        "the page's image ({} bytes) is not `shadelab render`'s ({} bytes)",
        png.len(),
        truth.png.len()
    );
    // The worst edge, named as the exported mesh file numbers its records.
    let shown = cdp.eval("document.getElementById('m-mach_bands-worst_edge').textContent");
    let (_, mb) = truth.reports.iter().find(|r| r.0 == "mach_bands").unwrap();
    let worst = worst_edge(mb.as_ref().unwrap()).expect("a Mach-band edge");
    let want: Vec<String> = worst["vertices_in_file"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| format!("v{}", r["v"]))
        .collect();
    assert_eq!(shown, json!(want.join(" – ")), "the worst edge's records");
    let cells = cells.as_object().expect("the measures table");
    let mut compared = 0;
    for (key, cli) in &truth.reports {
        let cli = cli.as_ref().expect("the CLI measures this view");
        let prefix = format!("m-{key}-");
        for (id, shown) in cells.iter().filter(|(id, _)| id.starts_with(&prefix)) {
            let field = &id[prefix.len()..];
            let shown: Value = serde_json::from_str(shown.as_str().unwrap()).unwrap();
            let cli = cli.get(field).unwrap_or(&Value::Null);
            // A browser's number is an f64 (JSON 0.0 reads back as 0): compared as f64, exactly.
            match (shown.as_f64(), cli.as_f64()) {
                (Some(a), Some(b)) => assert!(
                    a == b,
                    "{key}.{field}: the page's full-precision value {a:e} against the CLI's {b:e}"
                ),
                _ => assert_eq!(&shown, cli, "{key}.{field}: the page against the CLI"),
            }
            compared += 1;
        }
    }
    assert!(compared >= 15, "only {compared} numbers compared");

    // The rotation range, on request: the button starts the server's sweep of this view, the
    // progress bar follows it to its last frame, and the table's numbers are those of
    // `shadelab analyze rotation` on the same exported scene.
    cdp.eval("document.getElementById('rotation-sweep').click()");
    let t = Instant::now();
    let mut progressed = 0.0f64;
    loop {
        let state = cdp.eval(
            "[document.body.dataset.rotation, document.getElementById('rotation-progress').value,              document.getElementById('rotation-progress').max,              document.getElementById('rotation-status').textContent]",
        );
        progressed = progressed.max(state[1].as_f64().unwrap_or(0.0));
        if state[0] == json!("done") {
            assert_eq!(state[1], state[2], "the progress bar ends full");
            break;
        }
        assert_ne!(
            state[0],
            json!("stopped"),
            "the sweep stopped: {}",
            state[3]
        );
        assert!(
            t.elapsed() < TIMEOUT,
            "the rotation sweep did not end: {state}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let frames = 3 * analyze_rotation::Config::DEFAULT.angles;
    assert_eq!(
        progressed, frames as f64,
        "the progress bar reached every frame"
    );
    let cells = cdp.eval(
        "Object.fromEntries([...document.querySelectorAll('#rotation-table td[data-value]')]\
         .map((c) => [c.id, c.dataset.value]))",
    );
    let o = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["-q", "analyze", "rotation"])
        .arg(dir.join("view.toml"))
        .args(["--json", "-"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cli: Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut compared = 0;
    for (id, shown) in cells.as_object().expect("the rotation table") {
        let shown: Value = serde_json::from_str(shown.as_str().unwrap()).unwrap();
        let want = if id == "rot-split_disagreement" {
            &cli["split_disagreement"]
        } else {
            let (mode, field) = id
                .strip_prefix("rot-")
                .and_then(|r| r.split_once('-'))
                .expect("rot-MODE-FIELD");
            let m = cli["modes"]
                .as_array()
                .unwrap()
                .iter()
                .find(|m| m["mode"] == json!(mode))
                .unwrap_or_else(|| panic!("mode {mode} in the CLI's report"));
            &m[field]
        };
        assert_eq!(
            shown.as_f64(),
            want.as_f64(),
            "{id}: the page against the CLI"
        );
        compared += 1;
    }
    assert_eq!(compared, 3 * 3 + 1, "the rotation table's numbers");
    drop(cdp);
}
