//! Loading, vertex normals and topology of a 1M-triangle mesh, one core. The mesh is
//! `uv-sphere-1000x501` fan-triangulated (exactly 1,000,000 triangles, 499,002 vertices), written
//! once to a temporary OBJ without normals (so `load_obj` also computes its area-weighted
//! fallback normals, as it does for any scan without `vn` records). Target: the `pipeline`
//! figure (load + angle-weighted normals + topology) under 1.5 s. Results: benches/README.md.

use criterion::{Criterion, criterion_group, criterion_main};
use shadelab_mesh::generate::uv_sphere;
use shadelab_mesh::normals::{Weighting, vertex_normals};
use shadelab_mesh::obj::{load_obj, obj_to_string};
use shadelab_mesh::topology::{TopologyOptions, topology};
use shadelab_mesh::triangulate::{Triangulation, triangulate};
use std::hint::black_box;
use std::path::PathBuf;

fn million_triangle_obj() -> PathBuf {
    let g = uv_sphere(1000, 501).expect("valid parameters");
    let mut mesh = triangulate(&g.mesh, Triangulation::Fan).mesh;
    assert_eq!(mesh.face_count(), 1_000_000);
    mesh.normals.clear();
    let path = std::env::temp_dir().join(format!("shadelab-bench-1m-{}.obj", std::process::id()));
    std::fs::write(&path, obj_to_string(&mesh)).expect("writing the bench mesh");
    path
}

fn bench(c: &mut Criterion) {
    let path = million_triangle_obj();
    let mesh = load_obj(&path).expect("bench mesh loads").mesh;
    let mut group = c.benchmark_group("mesh-1m-triangles");
    group.sample_size(10);
    group.bench_function("load_obj", |b| {
        b.iter(|| load_obj(black_box(&path)).unwrap())
    });
    for w in Weighting::ALL {
        group.bench_function(format!("normals/{}", w.name()), |b| {
            b.iter(|| vertex_normals(black_box(&mesh), w))
        });
    }
    group.bench_function("topology", |b| {
        b.iter(|| topology(black_box(&mesh), &TopologyOptions::default()))
    });
    group.bench_function("pipeline", |b| {
        b.iter(|| {
            let m = load_obj(black_box(&path)).unwrap().mesh;
            let n = vertex_normals(&m, Weighting::Angle);
            let t = topology(&m, &TopologyOptions::default());
            (n.zero_area_faces, t.t_junctions.len())
        })
    });
    group.finish();
    let _ = std::fs::remove_file(&path);
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotters would need a registered font (ECOSYSTEM.md).
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
