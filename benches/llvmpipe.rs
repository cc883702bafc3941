//! shadelab and Mesa llvmpipe side by side, in one run, on the benches' frame (benches/README.md,
//! "Reproducing"): 1920×1080, a UV sphere covering ~80 % of the frame, per-pixel Phong with m
//! point lights with attenuation and a linear depth cue (flat and Gouraud too), with the 64×32
//! sphere (3 968 triangles) and with the 1024×512 sphere (1 046 528 triangles); the Phong m = 1
//! frames also with back faces culled by both renderers (`_cull`: `Cull::Back` against
//! `GL_CULL_FACE`, the same image of the closed sphere).
//!
//! Each renderer is timed in the configuration a user would pick for the output asked: for a PNG,
//! ours produces only the 8-bit image (`Outputs::PNG`) and llvmpipe draws into an RGBA8 target;
//! for an EXR, ours produces the f32 colour buffer (`Outputs::EXR`) and llvmpipe draws into
//! RGBA32F. llvmpipe's shaders are specialised per draw list (no run-time switches;
//! tools/glref/README.md), and for the Phong frames the fragment shader is the model written as a
//! GL application would (`glref --plain`: no guards for degenerate vectors). "One thread" is our `threads = 1` against `LP_NUM_THREADS=0`
//! (rasterization on the calling thread), two threads against `LP_NUM_THREADS=2`. Both render
//! into buffers reused from frame to frame (ours: `Renderer::render_into`; llvmpipe: its FBO, after
//! one untimed warm-up frame, timed by the harness itself: clear + draw + glFinish).
//!
//! Measured as interleaved pairs (the figures benches/README.md quotes): per configuration one
//! `glref --serve` process holds the context, and `SHADELAB_PAIRED_FRAMES` (default 11) times one
//! frame of ours, then one llvmpipe frame, in turn; the medians and the median per-pair speed
//! ratio are printed. Drifting load on a shared machine disturbs a pair far less than criterion's
//! one-configuration-after-another runs, which follow (`SHADELAB_CRITERION=0` skips them).
//!
//! Invariants: both renderers draw the same draw list of the same scene (`tests/glref/harness.rs`);
//! the bench panics unless both cover the same number of pixels within 0.1 % in every timed
//! configuration (counted on the image each llvmpipe server leaves after its timed frames), and
//! prints how far the RGBA32F images differ, so a figure is never the speed of a different picture.
//! Without OSMesa or a C compiler it says why llvmpipe was skipped and still benches ours.

// The bench uses part of the tests' harness (it drives `glref --serve` itself).
#[allow(dead_code)]
#[path = "../tests/glref/harness.rs"]
mod harness;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use shadelab_core::{
    Cull, NO_PRIM, Outputs, RenderOptions, RenderOutput, Renderer, Scene, Shading,
};
use std::hint::black_box;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

#[path = "../crates/shadelab-core/benches/common/perf_scene.rs"]
mod perf_scene;

const WIDTH: u32 = 1920;
const HEIGHT: u32 = 1080;

/// docs/model.md §5 and tests/glref.rs: the two renderers agree within 1e-4 on pixels both cover.
const VALUE_TOL: f32 = 1e-4;

/// Largest relative difference of the covered pixel counts.
const COVER_TOL: f64 = 1e-3;

/// A compared frame: shading, lights m, sphere segments × rings, and whether both renderers
/// cull back faces (`Cull::Back` and `GL_CULL_FACE`: the same image of the closed sphere, the
/// configuration a user drawing a closed mesh would pick).
#[derive(Clone, Copy)]
struct Case {
    shading: Shading,
    lights: usize,
    seg: u32,
    rings: u32,
    cull: bool,
}

const fn case(shading: Shading, lights: usize, seg: u32, rings: u32) -> Case {
    Case {
        shading,
        lights,
        seg,
        rings,
        cull: false,
    }
}

const fn culled(c: Case) -> Case {
    Case { cull: true, ..c }
}

const CASES: [Case; 8] = [
    case(Shading::Flat, 1, 64, 32),
    case(Shading::Gouraud, 1, 64, 32),
    case(Shading::Phong, 1, 64, 32),
    case(Shading::Phong, 4, 64, 32),
    case(Shading::Phong, 8, 64, 32),
    case(Shading::Phong, 1, 1024, 512),
    culled(case(Shading::Phong, 1, 64, 32)),
    culled(case(Shading::Phong, 1, 1024, 512)),
];

/// The output a user asks for, and the matching llvmpipe target.
#[derive(Clone, Copy, PartialEq)]
enum Target {
    /// PNG: ours the 8-bit image only, llvmpipe RGBA8.
    Png,
    /// EXR: ours the f32 colour buffer (and coverage), llvmpipe RGBA32F.
    Exr,
}

impl Target {
    fn name(self) -> &'static str {
        match self {
            Target::Png => "rgba8",
            Target::Exr => "rgba32f",
        }
    }
    fn outputs(self) -> Outputs {
        match self {
            Target::Png => Outputs::PNG,
            Target::Exr => Outputs::EXR,
        }
    }
}

/// The timed configurations of a case: (target, our threads); llvmpipe gets `LP_NUM_THREADS` 0
/// for our one thread and 2 for our two.
const CONFIGS: [(Target, usize); 3] = [(Target::Png, 1), (Target::Png, 2), (Target::Exr, 1)];

fn lp_threads(ours: usize) -> usize {
    if ours == 1 { 0 } else { ours }
}

fn scene(c: Case, threads: usize) -> (Scene, RenderOptions) {
    let (s, o) = perf_scene::scene(WIDTH, HEIGHT, c.seg, c.rings, c.lights, c.shading);
    let cull = if c.cull { Cull::Back } else { Cull::None };
    (s, RenderOptions { threads, cull, ..o })
}

fn case_name(c: Case) -> String {
    let base = format!(
        "{}_m{}",
        format!("{:?}", c.shading).to_lowercase(),
        c.lights
    );
    let base = if (c.seg, c.rings) == (64, 32) {
        base
    } else {
        format!("{base}_sphere{}x{}", c.seg, c.rings)
    };
    if c.cull { format!("{base}_cull") } else { base }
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
    for i in 0..fb.prim.len() {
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

/// One `glref --serve` process: the draw list parsed, uploaded and drawn once (warm-up); each
/// request draws frames timed by the harness.
struct Server {
    child: Child,
    stdin: Option<ChildStdin>,
    stdout: BufReader<ChildStdout>,
    out_path: PathBuf,
    banner: String,
}

impl Server {
    fn start(exe: &Path, list: &Path, out: &Path, target: Target, lp: usize) -> Self {
        let mut child = Command::new(exe)
            .arg(list)
            .arg(out)
            .args(["--serve", "--plain", "--format", target.name()])
            .env("LIBGL_ALWAYS_SOFTWARE", "1")
            .env("LP_NUM_THREADS", lp.to_string())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("starting glref --serve");
        let stdin = child.stdin.take();
        let mut stdout = BufReader::new(child.stdout.take().expect("piped stdout"));
        let mut banner = String::new();
        loop {
            let mut line = String::new();
            let n = stdout.read_line(&mut line).expect("reading glref --serve");
            assert!(n > 0, "glref --serve exited before it was ready: {banner}");
            if line.trim_end() == "ready" {
                break;
            }
            banner.push_str(line.trim_end());
            banner.push_str("; ");
        }
        Self {
            child,
            stdin,
            stdout,
            out_path: out.to_path_buf(),
            banner,
        }
    }

    /// Draw `k` frames; the harness's own wall time of each.
    fn frames(&mut self, k: u64) -> Vec<Duration> {
        let stdin = self.stdin.as_mut().expect("server still open");
        writeln!(stdin, "{k}")
            .and_then(|()| stdin.flush())
            .expect("writing to glref --serve");
        let mut times = Vec::with_capacity(k as usize);
        loop {
            let mut line = String::new();
            let n = self
                .stdout
                .read_line(&mut line)
                .expect("reading glref --serve");
            assert!(n > 0, "glref --serve exited mid-run");
            let line = line.trim_end();
            if line == "done" {
                break;
            }
            let ns = line
                .strip_prefix("frame_ns: ")
                .and_then(|v| v.parse().ok())
                .unwrap_or_else(|| panic!("glref --serve: unexpected line '{line}'"));
            times.push(Duration::from_nanos(ns));
        }
        assert_eq!(times.len() as u64, k, "glref --serve frame count");
        times
    }

    /// End the server; the image of its last frame.
    fn finish(mut self) -> harness::GlImage {
        drop(self.stdin.take());
        let status = self.child.wait().expect("waiting for glref --serve");
        assert!(status.success(), "glref --serve failed: {status}");
        harness::read_image(&self.out_path, WIDTH, HEIGHT)
    }
}

/// The compiled harness and each case's draw list.
struct Gl {
    exe: PathBuf,
    dir: PathBuf,
    lists: Vec<PathBuf>,
}

/// Build the harness, write each case's draw list and check once, on RGBA32F, that both images
/// agree; `Err` says why llvmpipe cannot be benched.
fn set_up_llvmpipe() -> Result<Gl, String> {
    let exe = harness::build().map_err(|harness::Unavailable(why)| why)?;
    let dir = exe.parent().expect("harness in a directory").to_path_buf();
    let mut lists = Vec::new();
    for c in CASES {
        let (s, o) = scene(c, 2);
        let name = case_name(c);
        // The draw list holds every triangle (GL culls for itself), in the order of the
        // unculled primitive table; a culled render's pixels are mapped back to it.
        let all = RenderOptions {
            cull: Cull::None,
            ..o
        };
        let every = Renderer::new()
            .render(&s, &all)
            .expect("rendering the benchmark scene");
        let tris = harness::world_triangles(&s, &every.instances);
        assert!(
            harness::same_order(&tris, &every.primitives),
            "{name}: the draw list's triangles are not the core's primitive table"
        );
        let mut ours = Renderer::new()
            .render(&s, &o)
            .expect("rendering the benchmark scene");
        harness::prims_as_draw_list(&mut ours, &tris);
        drop(every);
        let list = harness::draw_list(&s, &o, &tris);
        let (list_path, out_path) = harness::write_list(&dir, &format!("llvmpipe_{name}"), &list);
        drop(list);
        let server = Server::start(&exe, &list_path, &out_path, Target::Exr, 0);
        if lists.is_empty() {
            eprintln!("llvmpipe: {}", server.banner);
        }
        let gl = server.finish();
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
        lists.push(list_path);
    }
    Ok(Gl { exe, dir, lists })
}

/// Panics unless the two covered pixel counts agree within [`COVER_TOL`].
fn check_cover(what: &str, ours: usize, gl: &harness::GlImage) -> usize {
    let theirs = gl.prim.iter().filter(|p| p.is_some()).count();
    let rel = (ours as f64 - theirs as f64).abs() / ours.max(1) as f64;
    assert!(
        rel <= COVER_TOL,
        "{what}: shadelab covers {ours} pixels, llvmpipe {theirs} ({:.3} %, limit {} %): not the \
         same frame",
        rel * 100.0,
        COVER_TOL * 100.0
    );
    theirs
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

/// Interleaved pairs: per case and configuration, `pairs` times one frame of ours, then one
/// llvmpipe frame (as the harness timed it), and the median of the per-pair speed ratios.
fn paired(gl: &Gl, pairs: usize) {
    let pix = WIDTH as f64 * HEIGHT as f64;
    eprintln!(
        "paired: case | target | threads (ours / LP_NUM_THREADS) | shadelab ms, Mpix/s | llvmpipe \
         ms, Mpix/s | median per-pair ratio shadelab / llvmpipe | covered pixels ours / llvmpipe"
    );
    for (k, c) in CASES.into_iter().enumerate() {
        let name = case_name(c);
        for (target, t) in CONFIGS {
            let lp = lp_threads(t);
            let (s, o) = scene(c, t);
            let mut r = Renderer::with_outputs(target.outputs());
            let mut out = r.render(&s, &o).unwrap();
            let img = gl
                .dir
                .join(format!("llvmpipe_{name}_{}_lp{lp}.f32", target.name()));
            let mut server = Server::start(&gl.exe, &gl.lists[k], &img, target, lp);
            let (mut ours, mut theirs, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
            for _ in 0..pairs {
                let t0 = Instant::now();
                r.render_into(&s, &o, &mut out).unwrap();
                black_box(&out);
                let a = t0.elapsed().as_secs_f64();
                let b = server.frames(1)[0].as_secs_f64();
                ours.push(a);
                theirs.push(b);
                ratio.push(b / a);
            }
            let covered = out.fb.covered_pixels();
            let what = format!("{name} {} t{t}", target.name());
            let theirs_covered = check_cover(&what, covered, &server.finish());
            let (a, b) = (median(&mut ours), median(&mut theirs));
            eprintln!(
                "paired {name} {} t{t}/LP{lp} ({pairs} pairs): shadelab {:.1} ms = {:.1} Mpix/s, \
                 llvmpipe {:.1} ms = {:.1} Mpix/s (medians); median per-pair speed ratio \
                 shadelab / llvmpipe {:.2}; covered {covered} / {theirs_covered}",
                target.name(),
                a * 1e3,
                pix / a / 1e6,
                b * 1e3,
                pix / b / 1e6,
                median(&mut ratio)
            );
        }
    }
}

fn env_count(name: &str, default: usize) -> usize {
    std::env::var(name).map_or(default, |v| {
        v.parse()
            .unwrap_or_else(|_| panic!("{name}: expected a count, found '{v}'"))
    })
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
    let pairs = env_count("SHADELAB_PAIRED_FRAMES", 11);
    if let (Some(gl), true) = (&gl, pairs > 0) {
        paired(gl, pairs);
    }
    if env_count("SHADELAB_CRITERION", 1) == 0 {
        return;
    }
    let mut g = c.benchmark_group("llvmpipe/1080p");
    g.sample_size(10);
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(WIDTH as u64 * HEIGHT as u64));
    for (k, case) in CASES.into_iter().enumerate() {
        let name = case_name(case);
        for (target, t) in CONFIGS {
            let (s, o) = scene(case, t);
            let id = format!("{}_shadelab_t{t}", target.name());
            g.bench_function(BenchmarkId::new(&name, id), |b| {
                let mut r = Renderer::with_outputs(target.outputs());
                let mut out = r.render(&s, &o).unwrap();
                b.iter(|| {
                    r.render_into(&s, &o, &mut out).unwrap();
                    black_box(&out);
                })
            });
            if let Some(gl) = &gl {
                let lp = lp_threads(t);
                let id = format!("{}_llvmpipe_lp{lp}", target.name());
                let img = gl.dir.join(format!("llvmpipe_{name}_{id}.f32"));
                let mut server = Server::start(&gl.exe, &gl.lists[k], &img, target, lp);
                g.bench_function(BenchmarkId::new(&name, id), |b| {
                    b.iter_custom(|iters| server.frames(iters).into_iter().sum())
                });
                server.finish();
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
