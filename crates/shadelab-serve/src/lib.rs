//! `shadelab serve`: a local web server with one page, the explorer, that renders the current
//! view and measures it as the controls move. Three parts:
//!
//! - [`params`]: the query string validated into [`params::Settings`] with the CLI's limits;
//! - [`view`]: the scene for those settings, the scene file that reproduces it, the image (the
//!   bytes `shadelab render` writes for that file) and the measures (the values
//!   `shadelab analyze … --json` gives for it), through the same library calls as the CLI;
//! - [`http`]: the HTTP/1.1 edge on `std::net`, with bounded connections and request heads.
//!
//! [`App::handle`] decides every answer: only `GET`/`HEAD`, only the page's fixed routes, only a
//! `Host` naming the bound address and no foreign `Origin` (a page elsewhere cannot drive the
//! server through the loopback address, DNS rebinding included). No path ever comes from a
//! request: the meshes are generators and the files named at start-up ([`view::Catalog`]). One
//! view is worked on at a time; a newer view request cancels the one in progress (between the
//! renderer's tiles and between measures), so no queue of stale frames builds up.

pub mod http;
pub mod params;
pub mod summary;
pub mod view;

use params::Settings;
use serde_json::json;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use view::{Catalog, Frames, SweepProgress, View, ViewError};

/// The page, with its script and styles (no external assets).
pub const PAGE: &str = include_str!("page.html");

/// A parsed request head.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Request {
    /// The method (`GET`).
    pub method: String,
    /// The request target: path and query (`/api/view?mesh=cube`).
    pub target: String,
    /// Headers, names lower-cased, in order.
    pub headers: Vec<(String, String)>,
}

impl Request {
    /// A `GET` of `target` with `Host: host`, as a browser on the page sends it.
    pub fn get(target: &str, host: &str) -> Self {
        Self {
            method: "GET".into(),
            target: target.into(),
            headers: vec![("host".into(), host.into())],
        }
    }

    /// The value of header `name` (lower case), if given once; `Err` if given more than once.
    fn header(&self, name: &str) -> Result<Option<&str>, ()> {
        let mut found = self.headers.iter().filter(|(n, _)| n == name);
        let first = found.next().map(|(_, v)| v.as_str());
        if found.next().is_some() {
            return Err(());
        }
        Ok(first)
    }
}

/// A response.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Response {
    /// HTTP status.
    pub status: u16,
    /// Content type.
    pub content_type: &'static str,
    /// Body.
    pub body: Vec<u8>,
    /// Offered as a download with this file name.
    pub attachment: Option<String>,
}

impl Response {
    /// A plain-text response (errors carry their reason this way).
    pub fn text(status: u16, body: impl Into<String>) -> Self {
        Self {
            status,
            content_type: "text/plain; charset=utf-8",
            body: body.into().into_bytes(),
            attachment: None,
        }
    }

    fn json(status: u16, v: &serde_json::Value) -> Self {
        Self {
            status,
            content_type: "application/json",
            body: v.to_string().into_bytes(),
            attachment: None,
        }
    }
}

/// The explorer: what it may show, which hosts it answers, and its one renderer.
#[derive(Debug)]
pub struct App {
    catalog: Catalog,
    hosts: Vec<String>,
    /// The view's renderer, the stripe overlay's, the kept measures, and the renderers of the
    /// highlights and perspective analyses.
    frames: Mutex<(Frames, Frames, view::Memo, view::AnalyzerFrames)>,
    current: Mutex<Option<Arc<AtomicBool>>>,
    /// The latest rotation sweep (running or ended), for its progress and to stop it.
    rotation: Mutex<Option<Arc<SweepProgress>>>,
    /// Held while a rotation sweep runs: one at a time.
    rotation_work: Mutex<()>,
}

impl App {
    /// An app showing the generators and `catalog`'s files; it answers no `Host` until
    /// [`App::allow_address`] (the server calls it when it binds).
    pub fn new(catalog: Catalog) -> Self {
        Self {
            catalog,
            hosts: Vec::new(),
            frames: Mutex::new((
                Frames::for_views(),
                Frames::with_outputs(shadelab_core::Outputs {
                    color: false,
                    rgb8: false,
                    aux: true,
                }),
                view::Memo::new(),
                view::AnalyzerFrames::new(),
            )),
            current: Mutex::new(None),
            rotation: Mutex::new(None),
            rotation_work: Mutex::new(()),
        }
    }

    /// Answer requests whose `Host` names `addr`: `IP:PORT`, and for a loopback address also
    /// `localhost:PORT`.
    pub fn allow_address(&mut self, addr: SocketAddr) {
        let port = addr.port();
        let ip = match addr.ip() {
            std::net::IpAddr::V4(v4) => v4.to_string(),
            std::net::IpAddr::V6(v6) => format!("[{v6}]"),
        };
        self.hosts.push(format!("{ip}:{port}"));
        if addr.ip().is_loopback() {
            self.hosts.push(format!("localhost:{port}"));
        }
    }

    /// Whether a view or sweep point is being worked on now.
    pub fn busy(&self) -> bool {
        self.frames.try_lock().is_err()
    }

    /// The `Host` values answered.
    pub fn hosts(&self) -> &[String] {
        &self.hosts
    }

    /// Answer one request.
    pub fn handle(&self, req: &Request) -> Response {
        let Ok(host) = req.header("host") else {
            return Response::text(400, "more than one Host header");
        };
        let Some(host) = host else {
            return Response::text(400, "no Host header");
        };
        if !self.hosts.iter().any(|h| h.eq_ignore_ascii_case(host)) {
            return Response::text(
                403,
                format!(
                    "Host {:?} is not this server's address ({}): refused, so that a page \
                     elsewhere cannot reach it through a name that resolves to it",
                    host.chars().take(80).collect::<String>(),
                    self.hosts.join(", ")
                ),
            );
        }
        match req.header("origin") {
            Err(()) => return Response::text(400, "more than one Origin header"),
            Ok(Some(origin))
                if !self
                    .hosts
                    .iter()
                    .any(|h| origin.eq_ignore_ascii_case(&format!("http://{h}"))) =>
            {
                return Response::text(
                    403,
                    "requests from another origin are refused (the page must come from this server)",
                );
            }
            Ok(_) => {}
        }
        if let Ok(Some(site)) = req.header("sec-fetch-site")
            && site.eq_ignore_ascii_case("cross-site")
        {
            return Response::text(403, "cross-site requests are refused");
        }
        if req.method != "GET" && req.method != "HEAD" {
            return Response::text(405, "GET and HEAD only");
        }
        let (path, query) = req.target.split_once('?').unwrap_or((&req.target, ""));
        match path {
            "/" => Response {
                status: 200,
                content_type: "text/html; charset=utf-8",
                body: PAGE.as_bytes().to_vec(),
                attachment: None,
            },
            "/api/catalog" => Response::json(200, &self.catalog_json()),
            "/api/view" => self.view(query),
            "/api/rotation" => self.rotation(query),
            "/api/rotation/progress" => Response::json(200, &self.rotation_progress()),
            "/api/rotation/cancel" => {
                let sweep = self
                    .rotation
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .clone();
                let running = sweep.is_some_and(|s| {
                    s.stop.store(true, Ordering::Relaxed);
                    !s.ended.load(Ordering::Relaxed)
                });
                Response::json(200, &json!({ "cancelled": running }))
            }
            "/api/scene.toml" | "/api/mesh.obj" => self.export(path, query),
            _ => Response::text(404, "no such page (the explorer is at /)"),
        }
    }

    fn catalog_json(&self) -> serde_json::Value {
        let files: Vec<serde_json::Value> = self
            .catalog
            .entries
            .iter()
            .enumerate()
            .map(|(k, e)| {
                json!({
                    "id": format!("file{k}"),
                    "name": e.name(),
                    "kind": match e { view::Entry::Mesh { .. } => "mesh", view::Entry::Scene { .. } => "scene" },
                })
            })
            .collect();
        json!({
            "files": files,
            "generators": shadelab_mesh::generate::NAME_FORMS,
            "initial": Settings::initial().to_query(),
        })
    }

    fn view(&self, query: &str) -> Response {
        let settings = match Settings::from_query(query) {
            Ok(s) => s,
            Err(e) => return Response::text(400, e.0),
        };
        answer_response(self.answer(&settings))
    }

    fn rotation(&self, query: &str) -> Response {
        let settings = match Settings::from_query(query) {
            Ok(s) => s,
            Err(e) => return Response::text(400, e.0),
        };
        answer_response(self.rotation_sweep(&settings))
    }

    /// The latest rotation sweep's progress: `{"running", "done", "total"}` (all zero before
    /// the first).
    pub fn rotation_progress(&self) -> serde_json::Value {
        let sweep = self
            .rotation
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone();
        match sweep {
            None => json!({ "running": false, "done": 0, "total": 0 }),
            Some(s) => json!({
                "running": !s.ended.load(Ordering::Relaxed),
                "done": s.done.load(Ordering::Relaxed),
                "total": s.total.load(Ordering::Relaxed),
            }),
        }
    }

    /// The rotation sweep of the view `settings` give (the values `shadelab analyze rotation`
    /// gives for its exported scene). It stops the sweep in progress, if any, and runs once that
    /// one has stopped (at its next frame); it is itself stopped (`Superseded`) by a newer sweep
    /// or `/api/rotation/cancel`. Views are answered meanwhile: the sweep renders with its own
    /// renderer.
    pub fn rotation_sweep(&self, settings: &Settings) -> Result<serde_json::Value, ViewError> {
        let view = View::build(&self.catalog, settings)?;
        let sweep = Arc::new(SweepProgress::default());
        if let Some(prev) = self
            .rotation
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .replace(sweep.clone())
        {
            prev.stop.store(true, Ordering::Relaxed);
        }
        let result = {
            let _work = self.rotation_work.lock().unwrap_or_else(|e| e.into_inner());
            if sweep.stop.load(Ordering::Relaxed) {
                Err(ViewError::Superseded)
            } else {
                view::rotation(&view, &sweep)
            }
        };
        sweep.ended.store(true, Ordering::Relaxed);
        Ok(json!({
            "query": settings.to_query(),
            "mesh": view.name,
            "rotation": result?,
        }))
    }
}

/// The HTTP answer for a view's or a sweep's result.
fn answer_response(result: Result<serde_json::Value, ViewError>) -> Response {
    match result {
        Ok(v) => Response::json(200, &v),
        Err(ViewError::Bad(e)) => Response::text(400, e.0),
        Err(ViewError::Render(e)) => Response::text(400, e.to_string()),
        Err(ViewError::Superseded) => Response::json(409, &json!({ "superseded": true })),
        Err(ViewError::Internal(e)) => Response::text(500, e),
    }
}

impl App {
    /// The page's answer for `settings`: the image (base64 PNG) and the measures; a sweep point
    /// (`only=silhouette`) has the silhouette alone and does not supersede the view.
    pub fn answer(&self, settings: &Settings) -> Result<serde_json::Value, ViewError> {
        let view = View::build(&self.catalog, settings)?;
        if settings.silhouette_only {
            let _work = self.frames.lock().unwrap_or_else(|e| e.into_inner());
            return Ok(json!({
                "query": settings.to_query(),
                "mesh": view.name,
                "silhouette": view::silhouette(&view),
            }));
        }
        let cancel = Arc::new(AtomicBool::new(false));
        if let Some(prev) = self
            .current
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .replace(cancel.clone())
        {
            prev.store(true, Ordering::Relaxed);
        }
        let mut frames = self.frames.lock().unwrap_or_else(|e| e.into_inner());
        if cancel.load(Ordering::Relaxed) {
            return Err(ViewError::Superseded);
        }
        let (shown, overlay, memo, renders) = &mut *frames;
        let stripes = if settings.stripes {
            Some(base64(&view::stripes_png(overlay, &view, &cancel)?))
        } else {
            None
        };
        // One render of the view: the page's image and the measures that read that render.
        let prepared = view::frame_scene(&view);
        let frame = shown.frame(&prepared.scene, &view.options, &cancel)?;
        let png = view::png_of(frame)?;
        let measures = view::measures(&view, settings, frame, &prepared, memo, renders, &cancel)?;
        Ok(json!({
            "query": settings.to_query(),
            "mesh": view.name,
            "width": view.scene.width,
            "height": view.scene.height,
            "exportable": view.export.is_some(),
            "png": base64(&png),
            "stripes": stripes,
            "measures": measures,
        }))
    }

    fn export(&self, path: &str, query: &str) -> Response {
        let settings = match Settings::from_query(query) {
            Ok(s) => s,
            Err(e) => return Response::text(400, e.0),
        };
        let view = match View::build(&self.catalog, &settings) {
            Ok(v) => v,
            Err(e) => return Response::text(400, e.0),
        };
        let Some(export) = view.export else {
            return Response::text(
                404,
                "a scene file named on the command line is its own export: use it with the \
                 page's shading, interpolation and size as the CLI's overrides",
            );
        };
        if path == "/api/scene.toml" {
            return Response {
                status: 200,
                content_type: "application/toml; charset=utf-8",
                body: export.toml.into_bytes(),
                attachment: Some("view.toml".into()),
            };
        }
        match export.obj {
            Some(obj) => Response {
                status: 200,
                content_type: "model/obj; charset=utf-8",
                body: obj.into_bytes(),
                attachment: Some(export.mesh_file),
            },
            None => Response::text(
                404,
                "this mesh is a file named on the command line; the exported scene names it",
            ),
        }
    }
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The page loads nothing from elsewhere: every `src`/`href` is this server's or inline, no
    /// stylesheet imports or CSS `url(…)`, and the only absolute URL is the SVG namespace name.
    #[test]
    fn the_page_has_no_external_assets() {
        for key in ["src=\"", "href=\""] {
            for (i, _) in PAGE.match_indices(key) {
                let v = &PAGE[i + key.len()..];
                assert!(
                    v.starts_with('/') || v.starts_with("data:") || v.starts_with('"'),
                    "{}",
                    &v[..40.min(v.len())]
                );
            }
        }
        assert!(!PAGE.contains("@import") && !PAGE.contains("url("));
        let absolute: Vec<_> = PAGE.match_indices("://").collect();
        assert_eq!(absolute.len(), 1);
        assert!(PAGE.contains("\"http://www.w3.org/2000/svg\""));
    }

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }
}
