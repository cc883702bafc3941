//! Per-pixel shading kernel alone: a G-buffer of position and normal → colour, for m = 1, 4, 8
//! point lights with attenuation and a linear depth cue (the llvmpipe comparison's configuration), against the
//! exact scalar model. Throughput in pixels per second. Two G-buffers of 64 Ki pixels:
//! `lanes` holds random points of a hemisphere in random order (the worst case for the kernel's
//! per-chunk skips: every chunk mixes lit, unlit and highlight pixels); `lanes-frame` holds the
//! pixels of the 1080p benchmark sphere frame in scanline order from its middle rows (what the
//! renderer hands the kernel: neighbouring pixels, highlights confined to a small area).
//!
//! `SHADELAB_BENCH_CLOCK=cpu` times with this thread's CPU time instead of the wall clock: on a
//! shared machine the wall clock also counts the time other processes held the core, while the
//! CPU time counts only the kernel's own running time (caches and frequency still vary).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use shadelab_core::shade::{self as kernel, GBuf, Out, Viewer};
use shadelab_core::{
    Attenuation, AttenuationClamp, Camera, DepthCue, Light, Lighting, Material, Projection,
    Specular,
};
use std::hint::black_box;
use std::time::{Duration, Instant};

mod common;
use common::perf_scene;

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

/// The lane kernel over the G-buffer `cols` (position x, y, z, normal x, y, z) into `out`.
fn shade_lanes(l: &Lighting, m: &Material, cam: &Camera, cols: &[Vec<f32>; 6], out: Out<'_>) {
    kernel::shade(
        l,
        m,
        Viewer::of(cam),
        GBuf {
            p: [&cols[0], &cols[1], &cols[2]],
            n: [&cols[3], &cols[4], &cols[5]],
        },
        Vec3::Z,
        out,
    );
}

/// Pixels in the G-buffer: 64 Ki pixels (2.3 MB of inputs and outputs), which stays in cache as
/// the renderer's per-band G-buffer does; a whole 1080p G-buffer (60 MB) measures DRAM instead.
const N_PIXELS: usize = 65_536;

fn lighting(m: usize) -> Lighting {
    let lights = (0..m)
        .map(|i| {
            let a = i as f32 * 0.7;
            Light {
                attenuation: Attenuation::new([1.0, 0.05, 0.01], AttenuationClamp::None).unwrap(),
                ..Light::point(
                    Vec3::new(4.0 * a.cos(), 3.0, 4.0 + a.sin()),
                    Vec3::splat(1.0 / m as f32 + 0.2),
                )
            }
        })
        .collect();
    Lighting {
        ambient: Vec3::splat(0.1),
        lights,
        specular: Specular::Phong,
        depth_cue: Some(DepthCue::new(2.0, 10.0, 1.0, 0.0, Vec3::splat(0.5)).unwrap()),
    }
}

/// A seeded G-buffer of points on a unit sphere facing the camera, with their normals.
fn gbuffer() -> [Vec<f32>; 6] {
    let mut cols: [Vec<f32>; 6] = Default::default();
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    for _ in 0..N_PIXELS {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let u = (s >> 40) as f32 / (1u64 << 24) as f32;
        let v = ((s >> 16) & 0xff_ffff) as f32 / (1u64 << 24) as f32;
        let th = u * std::f32::consts::TAU;
        let z = v;
        let r = (1.0 - z * z).sqrt();
        let p = Vec3::new(r * th.cos(), r * th.sin(), z);
        for k in 0..3 {
            cols[k].push(p[k]);
            cols[k + 3].push(p[k] * 1.01);
        }
    }
    cols
}

/// The G-buffer the renderer builds for the 1920×1080 frame of the unit sphere (ray-traced
/// analytically: the same pixels and normals as the 64×32 tessellation up to its faceting),
/// `N_PIXELS` covered pixels in scanline order starting at the middle row.
fn gbuffer_frame() -> [Vec<f32>; 6] {
    let (w, h) = (1920u32, 1080u32);
    let cam = perf_scene::camera();
    let clip_from_world = cam.clip_from_world(w, h);
    let world_from_clip = clip_from_world.inverse();
    let mut cols: [Vec<f32>; 6] = Default::default();
    'rows: for y in h / 2 - 20..h {
        for x in 0..w {
            if cols[0].len() == N_PIXELS {
                break 'rows;
            }
            let ndc_x = (x as f32 + 0.5) / w as f32 * 2.0 - 1.0;
            let ndc_y = 1.0 - (y as f32 + 0.5) / h as f32 * 2.0;
            let far = world_from_clip.project_point3(Vec3::new(ndc_x, ndc_y, 1.0));
            let d = (far - cam.eye).normalize();
            // |eye + t d| = 1: t² + 2 (eye·d) t + |eye|² − 1 = 0, nearest root.
            let b = cam.eye.dot(d);
            let disc = b * b - (cam.eye.length_squared() - 1.0);
            if disc < 0.0 {
                continue;
            }
            let p = cam.eye + d * (-b - disc.sqrt());
            for k in 0..3 {
                cols[k].push(p[k]);
                cols[k + 3].push(p[k]);
            }
        }
    }
    assert_eq!(cols[0].len(), N_PIXELS, "the sphere covers enough pixels");
    cols
}

fn bench(c: &mut Criterion) {
    let cols = gbuffer();
    let frame_cols = gbuffer_frame();
    let cam = Camera::new(
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective { fovy: 0.7 },
        0.1,
        100.0,
    )
    .unwrap();
    let frame_cam = perf_scene::camera();
    let m = Material::PLASTIC;
    let cpu = cpu_clock();
    let mut group = c.benchmark_group("kernel/phong");
    group.throughput(Throughput::Elements(N_PIXELS as u64));
    group.sample_size(20);
    let (mut r, mut g, mut b) = (
        vec![0.0; N_PIXELS],
        vec![0.0; N_PIXELS],
        vec![0.0; N_PIXELS],
    );
    for lights in [1usize, 4, 8] {
        let l = lighting(lights);
        for (id, cam, cols) in [
            ("lanes", &cam, &cols),
            ("lanes-frame", &frame_cam, &frame_cols),
        ] {
            group.bench_with_input(BenchmarkId::new(id, lights), &lights, |bch, _| {
                bch.iter_custom(|iters| {
                    timed(iters, cpu, || {
                        let out = Out {
                            c: [&mut r, &mut g, &mut b],
                        };
                        shade_lanes(&l, &m, cam, cols, out);
                        black_box(&r);
                    })
                })
            });
        }
        group.bench_with_input(BenchmarkId::new("scalar", lights), &lights, |bch, _| {
            bch.iter_custom(|iters| {
                timed(iters, cpu, || {
                    for i in 0..N_PIXELS {
                        let p = Vec3::new(cols[0][i], cols[1][i], cols[2][i]);
                        let n = Vec3::new(cols[3][i], cols[4][i], cols[5][i]).normalize();
                        let c = l.shade(&m, p, n, cam.to_viewer(p), cam.eye_depth(p));
                        r[i] = c.x;
                        g[i] = c.y;
                        b[i] = c.z;
                    }
                    black_box(&r);
                })
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
