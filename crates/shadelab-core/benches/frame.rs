//! Full frames (vertex stage + rasterize + depth test + shade): 1920×1080, a 64×32 UV sphere
//! covering ~80 % of the frame, Phong with m point lights (attenuation, linear depth cue) — the
//! configuration compared with llvmpipe — plus flat and Gouraud, 1 vs 2 threads, scaling
//! with triangle count and with resolution. Throughput in frame pixels per second. Frames render
//! with `Renderer::render_into` into reused buffers, except `phong_fresh`, which allocates them (`render`).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use shadelab_core::{PhongKernel, RenderOptions, Renderer, Scene, Shading, render};
use std::hint::black_box;

mod common;
use common::perf_scene::scene;

/// Time `Renderer::render_into` on reused buffers and setup tables (as repeated frames render);
/// the first frame allocates.
fn bench_frame(b: &mut criterion::Bencher<'_>, (s, o): &(Scene, RenderOptions)) {
    let mut r = Renderer::new();
    let mut out = r.render(s, o).unwrap();
    b.iter(|| {
        r.render_into(s, o, &mut out).unwrap();
        black_box(&out);
    })
}

fn frames(c: &mut Criterion) {
    let mut g = c.benchmark_group("frame/1080p");
    g.sample_size(10);
    g.throughput(Throughput::Elements(1920 * 1080));
    for (name, shading) in [("flat", Shading::Flat), ("gouraud", Shading::Gouraud)] {
        let s = scene(1920, 1080, 64, 32, 1, shading);
        g.bench_function(BenchmarkId::new(name, "m1_t1"), |b| bench_frame(b, &s));
    }
    for m in [1usize, 4, 8] {
        for threads in [1usize, 2] {
            let mut s = scene(1920, 1080, 64, 32, m, Shading::Phong);
            s.1.threads = threads;
            g.bench_function(BenchmarkId::new("phong", format!("m{m}_t{threads}")), |b| {
                bench_frame(b, &s)
            });
        }
        let mut s = scene(1920, 1080, 64, 32, m, Shading::Phong);
        s.1.kernel = PhongKernel::Scalar;
        g.bench_function(BenchmarkId::new("phong_scalar", format!("m{m}_t1")), |b| {
            bench_frame(b, &s)
        });
    }
    // The same frame into freshly allocated buffers (`render`): adds the allocation and the first
    // touch of ~60 MB of pages.
    let (s, o) = scene(1920, 1080, 64, 32, 1, Shading::Phong);
    g.bench_function(BenchmarkId::new("phong_fresh", "m1_t1"), |b| {
        b.iter(|| black_box(render(&s, &o).unwrap()))
    });
    g.finish();

    let mut g = c.benchmark_group("frame/triangles");
    g.sample_size(10);
    g.throughput(Throughput::Elements(960 * 540));
    for (seg, rings) in [
        (32u32, 16u32),
        (128, 64),
        (256, 128),
        (724, 362),
        (1024, 512),
    ] {
        let tris = 2 * seg as u64 * (rings as u64 - 1);
        for threads in [1usize, 2] {
            let mut s = scene(960, 540, seg, rings, 1, Shading::Phong);
            s.1.threads = threads;
            let name = if threads == 1 { "phong" } else { "phong_t2" };
            g.bench_function(BenchmarkId::new(name, format!("{tris}")), |b| {
                bench_frame(b, &s)
            });
        }
    }
    g.finish();

    let mut g = c.benchmark_group("frame/resolution");
    g.sample_size(10);
    for (w, h) in [(480u32, 270u32), (960, 540), (1920, 1080), (3840, 2160)] {
        let s = scene(w, h, 64, 32, 1, Shading::Phong);
        g.throughput(Throughput::Elements(w as u64 * h as u64));
        g.bench_function(BenchmarkId::new("phong", format!("{w}x{h}")), |b| {
            bench_frame(b, &s)
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = frames
}
criterion_main!(benches);
