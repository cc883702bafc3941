//! The handler bench's request (a 640×480 view of the 64×32 UV sphere with the per-view
//! measures) answered N times (default 10) through `App::handle`, for a profiler or an
//! instruction count, which a shared machine disturbs far less than a clock:
//!
//! ```text
//! perf stat -e instructions:u target/release/examples/view_requests 10
//! perf record target/release/examples/view_requests 20
//! ```

use shadelab_serve::view::Catalog;
use shadelab_serve::{App, Request};

const HOST: &str = "127.0.0.1:8017";
const QUERY: &str = "/api/view?mesh=uv-sphere-64x32&w=640&h=480&shading=gouraud&rot=10";

fn main() {
    let n: usize = match std::env::args().nth(1).map(|a| a.parse()) {
        None => 10,
        Some(Ok(n)) => n,
        Some(Err(e)) => {
            eprintln!("view_requests: expected a request count, got an error: {e}");
            std::process::exit(2);
        }
    };
    let mut app = App::new(Catalog::default());
    app.allow_address(HOST.parse().expect("an address"));
    let req = Request::get(QUERY, HOST);
    let mut bytes = 0;
    for _ in 0..n {
        let r = app.handle(&req);
        assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
        bytes += r.body.len();
    }
    println!("{n} requests, {bytes} bytes answered");
}
