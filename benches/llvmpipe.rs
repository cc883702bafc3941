//! shadelab and Mesa llvmpipe side by side, in one run: the same 1920×1080 frame (a 64×32 UV sphere covering ~80 % of
//! the frame, per-pixel Phong with m point lights with attenuation and a linear depth cue; flat
//! and Gouraud too) rendered by `shadelab_core::render` on 1 and 2 threads and by Mesa's llvmpipe
//! (tools/glref, OSMesa) with `LP_NUM_THREADS` = 0, 1 and 2. Throughput in frame pixels per
//! second. llvmpipe's time is what the harness measures itself (`glref --repeat K`: clear + draw +
//! glFinish per frame into the same framebuffer, after a warm-up frame), so process start,
//! parsing, shader compilation, upload and readback are excluded (tools/glref/README.md says
//! exactly what is timed). Ours likewise renders into the same buffers frame after frame
//! (`render_into`); `shadelab_fresh_t1` also times a plain `render`, which allocates them.
//!
//! Invariant: both renderers draw the same draw list of the same scene; the setup renders each
//! case once with both and prints how far the images differ, so a figure is never the speed of a
//! different picture. Without OSMesa or a C compiler the bench says why llvmpipe was skipped and
//! still benches our renderer. `SHADELAB_PAIRED_FRAMES=N` first times N interleaved pairs of
//! frames (ours, then llvmpipe) per configuration and prints the medians and the median per-pair
//! ratio, which drifting load on a shared machine disturbs less than criterion's one-after-the-other
//! runs.

#[path = "../tests/glref/harness.rs"]
mod harness;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use shadelab_core::{NO_PRIM, RenderOptions, RenderOutput, Renderer, Scene, Shading, render};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[path = "../crates/shadelab-core/benches/common/perf_scene.rs"]
mod perf_scene;

const WIDTH: u32 = 1920;
const HEIGHT: u32 = 1080;

/// docs/model.md §5 and tests/glref.rs: the two renderers agree within 1e-4 on pixels both cover.
const VALUE_TOL: f32 = 1e-4;

/// The compared cases: (shading, lights m, our thread counts).
const CASES: [(Shading, usize, &[usize]); 5] = [
    (Shading::Flat, 1, &[1]),
    (Shading::Gouraud, 1, &[1]),
    (Shading::Phong, 1, &[1, 2]),
    (Shading::Phong, 4, &[1, 2]),
    (Shading::Phong, 8, &[1, 2]),
];

/// `LP_NUM_THREADS` values: 0 rasterizes on the calling thread (no worker at all), 1 is one
/// rasterizer thread, 2 is both cores.
const LP_THREADS: [usize; 3] = [0, 1, 2];

/// The benchmark scene at 1920×1080 with the 64×32 sphere, as the core's benches build it.
fn scene(lights: usize, shading: Shading, threads: usize) -> (Scene, RenderOptions) {
    let (s, o) = perf_scene::scene(WIDTH, HEIGHT, 64, 32, lights, shading);
    (s, RenderOptions { threads, ..o })
}

fn case_name(shading: Shading, m: usize) -> String {
    format!("{}_m{m}", format!("{shading:?}").to_lowercase())
}

/// How the two images of one case compare.
struct Agreement {
    /// Pixels both renderers cover.
    both: usize,
    /// Of those, pixels where both show the same triangle (the values compared).
    same_tri: usize,
    /// Largest |ours − llvmpipe| over the compared values.
    max_abs: f32,
    /// Pixels only one renderer covers.
    coverage_diff: usize,
}

fn agreement(ours: &RenderOutput, gl: &harness::GlImage) -> Agreement {
    let fb = &ours.fb;
    let mut a = Agreement {
        both: 0,
        same_tri: 0,
        max_abs: 0.0,
        coverage_diff: 0,
    };
    for i in 0..fb.color.len() {
        let core_prim = (fb.prim[i] != NO_PRIM).then_some(fb.prim[i]);
        match (core_prim, gl.prim[i]) {
            (Some(cp), Some(gp)) => {
                a.both += 1;
                if cp == gp {
                    a.same_tri += 1;
                    a.max_abs = a
                        .max_abs
                        .max((fb.color[i] - gl.color[i]).abs().max_element());
                }
            }
            (None, None) => {}
            _ => a.coverage_diff += 1,
        }
    }
    a
}

/// The compiled harness, its scratch directory and the draw list of each case.
struct Gl {
    exe: PathBuf,
    lists: Vec<(PathBuf, PathBuf)>,
}

/// Build the harness, write each case's draw list, check once that both images agree and that
/// `LP_NUM_THREADS` takes effect; `Err` says why llvmpipe cannot be benched.
fn set_up_llvmpipe() -> Result<Gl, String> {
    let exe = harness::build().map_err(|harness::Unavailable(why)| why)?;
    let dir = exe.parent().expect("harness in a directory").to_path_buf();
    let mut lists = Vec::new();
    for (shading, m, _) in CASES {
        let (s, o) = scene(m, shading, 2);
        let name = case_name(shading, m);
        let ours = render(&s, &o).expect("rendering the benchmark scene");
        let tris = harness::world_triangles(&s, &ours.instances);
        assert!(
            harness::same_order(&tris, &ours.primitives),
            "{name}: the draw list's triangles are not the core's primitive table"
        );
        let list = harness::draw_list(&s, &o, &tris);
        let gl = harness::run(
            &exe,
            &dir,
            &format!("llvmpipe_{name}_check"),
            &list,
            WIDTH,
            HEIGHT,
        )
        .map_err(|harness::Unavailable(why)| why)?;
        let a = agreement(&ours, &gl);
        let verdict = if a.max_abs <= VALUE_TOL {
            "agree"
        } else {
            "DISAGREE"
        };
        eprintln!(
            "llvmpipe check {name}: {verdict}: max |ours − llvmpipe| = {:.2e} (limit {VALUE_TOL:e}) \
             on {} pixels showing the same triangle; {} covered by both, {} by one only",
            a.max_abs, a.same_tri, a.both, a.coverage_diff
        );
        let paths = harness::write_list(&dir, &format!("llvmpipe_{name}"), &list);
        for t in LP_THREADS {
            let ft = harness::time_frames(&exe, &paths.0, &paths.1, 3, Some(t))
                .map_err(|harness::Unavailable(why)| why)?;
            if t == LP_THREADS[0] && shading == CASES[0].0 {
                eprintln!("llvmpipe: {}, {}", ft.renderer, ft.version);
            }
            eprintln!(
                "llvmpipe check {name} LP_NUM_THREADS={t}: median of 3 frames {:.1} ms, \
                 {:.2} cores busy (CPU / wall time)",
                ft.median_ns as f64 / 1e6,
                ft.cpu_ns as f64 / ft.total_ns.max(1) as f64
            );
        }
        lists.push(paths);
    }
    Ok(Gl { exe, lists })
}

/// Time `iters` llvmpipe frames of the draw list at `paths` as the harness measured them.
fn llvmpipe_frames(exe: &Path, paths: &(PathBuf, PathBuf), iters: u64, threads: usize) -> Duration {
    match harness::time_frames(exe, &paths.0, &paths.1, iters, Some(threads)) {
        Ok(t) => Duration::from_nanos(t.total_ns),
        // The setup ran the same harness on the same list: losing the context now is a bug.
        Err(harness::Unavailable(why)) => panic!("llvmpipe became unavailable mid-run: {why}"),
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Interleaved pairs (`SHADELAB_PAIRED_FRAMES=N`): N times one frame of ours, then one llvmpipe
/// frame (its own `--repeat 1` time) with as many threads, and the median of the per-pair speed
/// ratios. Criterion measures one configuration after the other, so on a shared machine the load
/// drifts between them; a pair is measured within about a second.
fn paired(gl: &Gl, pairs: usize) {
    let pix = WIDTH as f64 * HEIGHT as f64;
    for (k, (shading, m, our_threads)) in CASES.into_iter().enumerate() {
        let name = case_name(shading, m);
        for &t in our_threads {
            let (s, o) = scene(m, shading, t);
            let mut r = Renderer::new();
            let mut out = r.render(&s, &o).unwrap();
            let (mut ours, mut theirs, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
            for _ in 0..pairs {
                let t0 = Instant::now();
                r.render_into(&s, &o, &mut out).unwrap();
                black_box(&out);
                let a = t0.elapsed().as_secs_f64();
                let b = llvmpipe_frames(&gl.exe, &gl.lists[k], 1, t).as_secs_f64();
                ours.push(a);
                theirs.push(b);
                ratio.push(b / a);
            }
            let (a, b) = (median(&mut ours), median(&mut theirs));
            eprintln!(
                "paired {name} t{t} ({pairs} pairs, LP_NUM_THREADS={t}): shadelab {:.1} ms = \
                 {:.1} Mpix/s, llvmpipe {:.1} ms = {:.1} Mpix/s (medians); median per-pair \
                 speed ratio shadelab / llvmpipe {:.2}",
                a * 1e3,
                pix / a / 1e6,
                b * 1e3,
                pix / b / 1e6,
                median(&mut ratio)
            );
        }
    }
}

fn side_by_side(c: &mut Criterion) {
    let gl = match set_up_llvmpipe() {
        Ok(gl) => Some(gl),
        Err(why) => {
            eprintln!(
                "llvmpipe: SKIPPED (run `bash tools/glref/install.sh` to enable it), benching \
                 shadelab only: {}",
                why.replace('\n', " ")
            );
            None
        }
    };
    let pairs = std::env::var("SHADELAB_PAIRED_FRAMES").map_or(0, |v| {
        v.parse()
            .unwrap_or_else(|_| panic!("SHADELAB_PAIRED_FRAMES: expected a count, found '{v}'"))
    });
    if let (Some(gl), true) = (&gl, pairs > 0) {
        paired(gl, pairs);
    }
    let mut g = c.benchmark_group("llvmpipe/1080p");
    g.sample_size(10);
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(WIDTH as u64 * HEIGHT as u64));
    for (k, (shading, m, our_threads)) in CASES.into_iter().enumerate() {
        let name = case_name(shading, m);
        for &t in our_threads {
            let (s, o) = scene(m, shading, t);
            g.bench_function(BenchmarkId::new(&name, format!("shadelab_t{t}")), |b| {
                let mut r = Renderer::new();
                let mut out = r.render(&s, &o).unwrap();
                b.iter(|| {
                    r.render_into(&s, &o, &mut out).unwrap();
                    black_box(&out);
                })
            });
            if t == 1 {
                // Into fresh buffers: what one `render` call costs (the allocation's page faults
                // included), which llvmpipe's timed frames do not pay.
                g.bench_function(BenchmarkId::new(&name, "shadelab_fresh_t1"), |b| {
                    b.iter(|| black_box(render(&s, &o).unwrap()))
                });
            }
        }
        if let Some(gl) = &gl {
            for t in LP_THREADS {
                g.bench_function(BenchmarkId::new(&name, format!("llvmpipe_t{t}")), |b| {
                    b.iter_custom(|iters| llvmpipe_frames(&gl.exe, &gl.lists[k], iters, t))
                });
            }
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = side_by_side
}
criterion_main!(benches);
