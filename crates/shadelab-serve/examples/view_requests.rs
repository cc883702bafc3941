//! The handler bench's requests (a 640×480 view of the 64×32 UV sphere with the per-view
//! measures) answered N times (default 10) through `App::handle`, for a profiler or an
//! instruction count, which a shared machine disturbs far less than a clock:
//!
//! ```text
//! valgrind --tool=callgrind target/release/examples/view_requests 3 rotation
//! perf stat -e instructions:u target/release/examples/view_requests 10 light
//! ```
//!
//! The second argument says how the requests differ (as a drag moves one control):
//! `rotation` (the default) turns the object a step each request, which changes every input of
//! every measure, so none is kept from the one before; `light` moves the light a step, which
//! keeps the silhouette; `shading` switches between Gouraud and Phong shading, which keeps the
//! silhouette, highlights and perspective once both have been seen; `same` repeats one request
//! (every kept measure is reused); `cold` answers each request (the `rotation` one) with a new
//! server, which has nothing kept and has not built the mesh.

use shadelab_serve::view::Catalog;
use shadelab_serve::{App, Request};

const HOST: &str = "127.0.0.1:8017";

/// The `k`-th request of a drag of `control` (`rotation`, `light`, `shading`, `same` or
/// `cold`), or `None` for an unknown control. Steps repeat after 64 requests, far beyond what the server keeps.
fn query(control: &str, k: usize) -> Option<String> {
    let base = "/api/view?mesh=uv-sphere-64x32&w=640&h=480&shading=gouraud";
    let step = (k % 64) as f32;
    match control {
        "rotation" | "cold" => Some(format!("{base}&rot={}", 10.0 + 0.5 * step)),
        "light" => Some(format!(
            "{base}&rot=10&light={},0.5,0.768",
            -0.4 + 0.0125 * step
        )),
        "shading" => Some(format!(
            "/api/view?mesh=uv-sphere-64x32&w=640&h=480&shading={}&rot=10",
            ["gouraud", "phong"][k % 2]
        )),
        "same" => Some(format!("{base}&rot=10")),
        _ => None,
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = match args.next().map(|a| a.parse()) {
        None => 10,
        Some(Ok(n)) => n,
        Some(Err(e)) => {
            eprintln!("view_requests: expected a request count, got an error: {e}");
            std::process::exit(2);
        }
    };
    let control = args.next().unwrap_or_else(|| "rotation".into());
    if query(&control, 0).is_none() {
        eprintln!(
            "view_requests: expected rotation, light, shading, same or cold, got '{control}'"
        );
        std::process::exit(2);
    }
    let server = || {
        let mut app = App::new(Catalog::default());
        app.allow_address(HOST.parse().expect("an address"));
        app
    };
    let mut app = server();
    let mut bytes = 0;
    for k in 0..n {
        let req = Request::get(&query(&control, k).unwrap_or_default(), HOST);
        if control == "cold" {
            app = server();
        }
        let r = app.handle(&req);
        assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
        bytes += r.body.len();
    }
    println!("{n} requests ({control}), {bytes} bytes answered");
}
