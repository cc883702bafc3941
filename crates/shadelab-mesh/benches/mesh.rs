//! Loading, vertex normals and topology of a 1M-triangle mesh, one core. The mesh is
//! `uv-sphere-1000x501` fan-triangulated (exactly 1,000,000 triangles, 499,002 vertices), written
//! once to a temporary OBJ without normals (so `load_obj` also computes its area-weighted
//! fallback normals, as it does for any scan without `vn` records). Target: the `pipeline`
//! figure (load + angle-weighted normals + topology) under 1.5 s.
//!
//! Two groups measure the same code: `wall` (criterion's wall clock) and `cpu` (this thread's
//! CPU time from /proc/thread-self/schedstat, which does not count time spent waiting for a core
//! on a shared machine: the "one core" figure). Results: benches/README.md.

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use shadelab_mesh::generate::uv_sphere;
use shadelab_mesh::normals::{Weighting, vertex_normals};
use shadelab_mesh::obj::{load_obj, obj_to_string};
use shadelab_mesh::topology::{TopologyOptions, topology};
use shadelab_mesh::triangulate::{Triangulation, triangulate};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::OnceLock;

const TRIANGLES: u64 = 1_000_000;

/// The bench OBJ, written once per process.
fn million_triangle_obj() -> &'static PathBuf {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        let g = uv_sphere(1000, 501).expect("valid parameters");
        let mut mesh = triangulate(&g.mesh, Triangulation::Fan).mesh;
        assert_eq!(mesh.face_count() as u64, TRIANGLES);
        mesh.normals.clear();
        let path =
            std::env::temp_dir().join(format!("shadelab-bench-1m-{}.obj", std::process::id()));
        std::fs::write(&path, obj_to_string(&mesh)).expect("writing the bench mesh");
        path
    })
}

/// CPU time of the calling thread, in nanoseconds (first field of /proc/thread-self/schedstat).
struct ThreadCpu;

fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .expect("/proc/thread-self/schedstat (Linux) gives the thread's CPU time")
}

struct Seconds;

impl ValueFormatter for Seconds {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (div, unit) = if typical >= 1e9 {
            (1e9, "s (cpu)")
        } else if typical >= 1e6 {
            (1e6, "ms (cpu)")
        } else {
            (1e3, "µs (cpu)")
        };
        values.iter_mut().for_each(|v| *v /= div);
        unit
    }
    fn scale_throughputs(&self, _typical: f64, t: &Throughput, values: &mut [f64]) -> &'static str {
        let n = match t {
            Throughput::Elements(n) | Throughput::Bytes(n) | Throughput::BytesDecimal(n) => *n,
            _ => 1,
        } as f64;
        values.iter_mut().for_each(|v| *v = n / (*v * 1e-9));
        "elem/s (cpu)"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

impl Measurement for ThreadCpu {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, i: u64) -> u64 {
        thread_cpu_ns().saturating_sub(i)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &Seconds
    }
}

fn bench<M: Measurement>(c: &mut Criterion<M>, clock: &str) {
    let path = million_triangle_obj();
    let mesh = load_obj(path).expect("bench mesh loads").mesh;
    let mut group = c.benchmark_group(format!("mesh-1m-triangles/{clock}"));
    group.sample_size(10).sampling_mode(SamplingMode::Flat);
    group.throughput(Throughput::Elements(TRIANGLES));
    group.bench_function("load_obj", |b| {
        b.iter(|| load_obj(black_box(path)).unwrap())
    });
    for w in Weighting::ALL {
        group.bench_function(format!("normals-{}", w.name()), |b| {
            b.iter(|| vertex_normals(black_box(&mesh), w))
        });
    }
    group.bench_function("topology", |b| {
        b.iter(|| topology(black_box(&mesh), &TopologyOptions::default()))
    });
    group.bench_function("pipeline", |b| {
        b.iter(|| {
            let m = load_obj(black_box(path)).unwrap().mesh;
            let n = vertex_normals(&m, Weighting::Angle);
            let t = topology(&m, &TopologyOptions::default());
            (n.zero_area_faces, t.t_junctions.len())
        })
    });
    group.finish();
}

fn bench_wall(c: &mut Criterion) {
    bench(c, "wall");
}

fn bench_cpu(c: &mut Criterion<ThreadCpu>) {
    bench(c, "cpu");
    let _ = std::fs::remove_file(million_triangle_obj());
}

criterion_group! {
    name = wall;
    // No plots: criterion's plotters would need a font registered with the process.
    config = Criterion::default().without_plots();
    targets = bench_wall
}
criterion_group! {
    name = cpu;
    config = Criterion::default().without_plots().with_measurement(ThreadCpu);
    targets = bench_cpu
}
criterion_main!(wall, cpu);
