//! One request of the page end to end, through `App::handle` as the HTTP edge calls it: a
//! 640×480 view of a 64×32 UV sphere with the per-view measures (render, Mach bands, highlights,
//! perspective, shared vertices, silhouette; PNG and JSON encoding), one thread. The rendering
//! alone is measured beside it. Results and the machine: benches/README.md.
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

fn handler(c: &mut Criterion) {
    let mut app = App::new(Catalog::default());
    app.allow_address(HOST.parse().unwrap());
    let req = Request::get(QUERY, HOST);
    assert_eq!(app.handle(&req).status, 200);
    let cpu = cpu_clock();
    let mut g = c.benchmark_group("serve");
    g.sample_size(20);
    g.bench_function("view_640x480_sphere_64x32_measures", |b| {
        b.iter_custom(|n| {
            timed(n, cpu, || {
                black_box(app.handle(black_box(&req)));
            })
        })
    });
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
