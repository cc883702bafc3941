//! One request of the page end to end, through `App::handle` as the HTTP edge calls it: a
//! 640×480 view of a 64×32 UV sphere with the per-view measures (render, Mach bands, highlights,
//! perspective, shared vertices, silhouette; PNG and JSON encoding), one thread. Four cases:
//! `cold`, each request answered by a new server (nothing kept, the mesh not yet built); and
//! the next step of a drag of one control, never a repeat of the request before: `rotation`
//! (reuses no kept measure), `light` (keeps the silhouette), `shading` (Gouraud and Phong in
//! turn: keeps the silhouette, highlights and perspective). The rendering alone is measured
//! beside it. Results and the machine: benches/README.md.
//!
//! `SHADELAB_BENCH_CLOCK=cpu` times with this thread's CPU time instead of the wall clock: on a
//! shared machine the wall clock also counts the time other processes held the core (the
//! request runs on this one thread, so its CPU time is the one-core figure).

use criterion::{Criterion, criterion_group, criterion_main};
use shadelab_serve::view::{Catalog, Frames, View};
use shadelab_serve::{App, Request, params::Settings};
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Whether `SHADELAB_BENCH_CLOCK=cpu` asks for thread CPU time.
fn cpu_clock() -> bool {
    std::env::var("SHADELAB_BENCH_CLOCK").is_ok_and(|v| v == "cpu")
}

/// Time `iters` calls of `f` on the clock chosen by [`cpu_clock`].
fn timed(iters: u64, cpu: bool, mut f: impl FnMut()) -> Duration {
    let (cpu_t0, wall_t0) = (cpu.then(cpu_time::ThreadTime::now), Instant::now());
    for _ in 0..iters {
        f();
    }
    cpu_t0.map_or_else(|| wall_t0.elapsed(), |t| t.elapsed())
}

const HOST: &str = "127.0.0.1:8017";
const QUERY: &str = "/api/view?mesh=uv-sphere-64x32&w=640&h=480&shading=gouraud&rot=10";

/// The `k`-th request of a drag of `control`: each differs from the one before in that control
/// only, so the server never answers a repeat of the request before it. Steps repeat after 64
/// requests, far beyond the few views the server keeps measures for.
fn drag(control: &str, k: u64) -> Request {
    let step = (k % 64) as f32;
    let base = "/api/view?mesh=uv-sphere-64x32&w=640&h=480";
    let target = match control {
        "rotation" | "cold" => format!("{base}&shading=gouraud&rot={}", 10.0 + 0.5 * step),
        "shading" => format!(
            "{base}&shading={}&rot=10",
            ["gouraud", "phong"][k as usize % 2]
        ),
        _ => format!(
            "{base}&shading=gouraud&rot=10&light={},0.5,0.768",
            -0.4 + 0.0125 * step
        ),
    };
    Request::get(&target, HOST)
}

/// A new server, as the HTTP edge makes it.
fn server() -> App {
    let mut app = App::new(Catalog::default());
    app.allow_address(HOST.parse().unwrap());
    app
}

fn handler(c: &mut Criterion) {
    let cpu = cpu_clock();
    let mut g = c.benchmark_group("serve");
    g.sample_size(20);
    // Cold: every request to a new server, timed alone (the server is made and dropped
    // outside the clock).
    let mut k = 0u64;
    g.bench_function("view_640x480_sphere_64x32_measures_cold", |b| {
        b.iter_custom(|n| {
            let mut total = Duration::ZERO;
            for _ in 0..n {
                k += 1;
                let (app, req) = (server(), drag("cold", k));
                total += timed(1, cpu, || {
                    black_box(app.handle(black_box(&req)));
                });
            }
            total
        })
    });
    let app = server();
    assert_eq!(app.handle(&Request::get(QUERY, HOST)).status, 200);
    for control in ["rotation", "light", "shading"] {
        let mut k = 0u64;
        g.bench_function(
            format!("view_640x480_sphere_64x32_measures_{control}_step"),
            |b| {
                b.iter_custom(|n| {
                    let reqs: Vec<Request> = (0..n)
                        .map(|_| {
                            k += 1;
                            drag(control, k)
                        })
                        .collect();
                    let mut next = reqs.iter();
                    timed(n, cpu, || {
                        if let Some(req) = next.next() {
                            black_box(app.handle(black_box(req)));
                        }
                    })
                })
            },
        );
    }
    let catalog = Catalog::default();
    let settings = Settings::from_query(QUERY.split_once('?').unwrap().1).unwrap();
    let view = View::build(&catalog, &settings).unwrap();
    let mut frames = Frames::new();
    let cancel = AtomicBool::new(false);
    g.bench_function("image_only_640x480_sphere_64x32", |b| {
        b.iter_custom(|n| {
            timed(n, cpu, || {
                black_box(frames.png(&view, &cancel).unwrap());
            })
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = handler
}
criterion_main!(benches);
