//! `mesh-info` and `lint` of a 1M-triangle OBJ, wall clock on every core the machine has (the
//! loader and lint run in parallel). The file is what a user's exporter writes for a
//! `uv-sphere-1024x512` (524,288 faces, 1,046,528 triangles, 523,266 vertices) with a normal per
//! vertex (`v//vn` corners, 69 MB), written once with `obj_to_string`. Target: `mesh-info` and
//! `lint` (load included) under 1 s on two cores. Results: benches/README.md.

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use shadelab_lint::{LintConfig, lint_obj};
use shadelab_mesh::generate::generate;
use shadelab_mesh::obj::{load_obj, obj_to_string};
use shadelab_mesh::topology::{TopologyOptions, topology};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The bench OBJ, written once per process.
fn million_triangle_obj() -> &'static PathBuf {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        let mesh = generate("uv-sphere-1024x512").expect("generator").mesh;
        assert_eq!(mesh.triangle_count(), 1_046_528);
        let path =
            std::env::temp_dir().join(format!("shadelab-bench-obj1m-{}.obj", std::process::id()));
        std::fs::write(&path, obj_to_string(&mesh)).expect("writing the bench mesh");
        path
    })
}

fn bench(c: &mut Criterion) {
    let path = million_triangle_obj();
    let loaded = load_obj(path).expect("bench mesh loads");
    let triangles = loaded.mesh.triangle_count() as u64;
    let mut group = c.benchmark_group("obj-1m-triangles");
    group.sample_size(10).sampling_mode(SamplingMode::Flat);
    group.throughput(Throughput::Elements(triangles));
    group.bench_function("load_obj", |b| {
        b.iter(|| load_obj(black_box(path)).unwrap())
    });
    group.bench_function("topology", |b| {
        b.iter(|| topology(black_box(&loaded.mesh), &TopologyOptions::default()))
    });
    group.bench_function("lint_obj", |b| {
        b.iter(|| lint_obj(black_box(&loaded), &LintConfig::DEFAULT))
    });
    group.bench_function("mesh-info", |b| {
        b.iter(|| {
            let l = load_obj(black_box(path)).unwrap();
            topology(&l.mesh, &TopologyOptions::default())
        })
    });
    group.bench_function("lint", |b| {
        b.iter(|| {
            let l = load_obj(black_box(path)).unwrap();
            lint_obj(&l, &LintConfig::DEFAULT)
        })
    });
    group.finish();
    let _ = std::fs::remove_file(path);
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotters would need a font registered with the process.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
