//! The report page in a real browser: headless Chromium loads `index.html` from disk (no server)
//! and the page's own check script counts images that failed to load and in-page links with no
//! target; every relative file link is checked on disk. Skips, saying so, when no Chromium is
//! installed (tools/browser/install.sh installs Debian's), unless `SHADELAB_REQUIRE_BROWSER=1`
//! (CI), when a missing Chromium fails.

use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("shadelab-browser-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("SHADELAB_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        let ok = Command::new("sh")
            .arg("-c")
            .arg(format!("command -v {name}"))
            .output()
            .is_ok_and(|o| o.status.success());
        if ok {
            return Some(PathBuf::from(name));
        }
    }
    None
}

/// Chromium with the flags that keep it off the network and out of the user's profile.
fn headless(browser: &Path, profile: &Path) -> Command {
    let mut c = Command::new(browser);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--allow-file-access-from-files",
    ])
    .arg(format!("--user-data-dir={}", profile.display()));
    c
}

fn attr(body: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let i = body.find(&key)? + key.len();
    let j = body[i..].find('"')? + i;
    Some(body[i..j].to_string())
}

/// Relative `href`/`src` targets of the page (not anchors, not URLs with a scheme).
fn relative_links(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for key in ["href=\"", "src=\""] {
        let mut rest = html;
        while let Some(i) = rest.find(key) {
            rest = &rest[i + key.len()..];
            let j = rest.find('"').unwrap_or(rest.len());
            let link = &rest[..j];
            if !link.starts_with('#') && !link.contains(':') && !link.is_empty() {
                out.push(link.replace("%20", " "));
            }
        }
    }
    out
}

#[test]
fn cli_report_page_loads_every_image_in_headless_chromium() {
    let Some(browser) = chromium() else {
        assert!(
            std::env::var_os("SHADELAB_REQUIRE_BROWSER").is_none_or(|v| v != "1"),
            "SHADELAB_REQUIRE_BROWSER=1 but no Chromium is installed (bash tools/browser/install.sh)"
        );
        eprintln!(
            "SKIPPED cli_report_page_loads_every_image_in_headless_chromium: no Chromium found \
             (run tools/browser/install.sh, or set SHADELAB_CHROMIUM)"
        );
        return;
    };
    let root = scratch("page");
    let out = root.join("report");
    let run = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["report", "--quick", "--threads", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "report failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let index = out.join("index.html");
    let html = std::fs::read_to_string(&index).unwrap();
    for link in relative_links(&html) {
        assert!(
            out.join(&link).is_file(),
            "the page links to {link}, which is missing"
        );
    }
    let profile = root.join("profile");
    let dom = headless(&browser, &profile)
        .arg("--dump-dom")
        .arg(format!("file://{}", index.display()))
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&dom.stdout).into_owned();
    let body_start = dom.find("<body").expect("the browser returned a page");
    let body = &dom[body_start..body_start + dom[body_start..].find('>').unwrap()];
    assert_eq!(
        attr(body, "data-checked").as_deref(),
        Some("yes"),
        "the page's check script did not run: {body}"
    );
    let images: usize = attr(body, "data-images").unwrap().parse().unwrap();
    assert!(images > 10, "only {images} images on the page");
    assert_eq!(
        attr(body, "data-broken-images").as_deref(),
        Some("0"),
        "{body}"
    );
    assert_eq!(
        attr(body, "data-broken-links").as_deref(),
        Some("0"),
        "{body}"
    );
    // Each section id in the contents exists (also checked by the page; this names the id).
    for id in dom.match_indices("href=\"#").map(|(i, _)| {
        let s = &dom[i + 7..];
        s[..s.find('"').unwrap()].to_string()
    }) {
        assert!(
            dom.contains(&format!("id=\"{id}\"")),
            "no section with id {id}"
        );
    }
    let shot = root.join("page.png");
    let s = headless(&browser, &profile)
        .arg(format!("--screenshot={}", shot.display()))
        .arg("--window-size=1280,2000")
        .arg(format!("file://{}", index.display()))
        .output()
        .unwrap();
    assert!(
        shot.is_file() && std::fs::metadata(&shot).unwrap().len() > 10_000,
        "no screenshot: {}",
        String::from_utf8_lossy(&s.stderr)
    );
    std::fs::remove_dir_all(&root).unwrap();
}
