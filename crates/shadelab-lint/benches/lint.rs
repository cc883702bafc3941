//! Lint of 1M-triangle meshes (criterion), deterministic inputs:
//! - `uv-sphere-1000x501`: 1,000,000 triangles, closed (the T-junction search has no open edge);
//! - `quadtree-500`: a 500 × 500 grid of quads with every third cell split into 2×2 (1,000,004
//!   triangles after fan triangulation; 83,334 refined cells, most with four T-vertices: the
//!   search, the boundary grouping and the listing all work).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use shadelab_core::Mesh;
use shadelab_lint::{LintConfig, lint};
use std::collections::HashMap;
use std::hint::black_box;

/// `n` × `n` unit quads, every third cell (in row-major order) refined into 2×2 quads.
fn quadtree(n: i32) -> Mesh {
    let mut index: HashMap<(i32, i32), u32> = HashMap::new();
    let mut positions = Vec::new();
    let mut v = |x: i32, y: i32| -> u32 {
        *index.entry((x, y)).or_insert_with(|| {
            positions.push(Vec3::new(x as f32 * 0.5, y as f32 * 0.5, 0.0));
            positions.len() as u32 - 1
        })
    };
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (2 * i, 2 * j);
            if (j * n + i) % 3 == 0 {
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let (x, y) = (x + dx, y + dy);
                    faces.push(vec![v(x, y), v(x + 1, y), v(x + 1, y + 1), v(x, y + 1)]);
                }
            } else {
                faces.push(vec![v(x, y), v(x + 2, y), v(x + 2, y + 2), v(x, y + 2)]);
            }
        }
    }
    let normals = vec![Vec3::Z; positions.len()];
    Mesh::new(positions, &faces)
        .expect("valid grid")
        .with_normals(normals)
        .expect("one normal per vertex")
}

fn bench_lint(c: &mut Criterion) {
    let sphere = shadelab_mesh::generate::generate("uv-sphere-1000x501")
        .expect("generator")
        .mesh;
    let grid = quadtree(500);
    let mut group = c.benchmark_group("lint");
    group.sample_size(10);
    for (name, mesh) in [("uv-sphere-1000x501", &sphere), ("quadtree-500", &grid)] {
        group.throughput(Throughput::Elements(mesh.triangle_count() as u64));
        group.bench_function(name, |b| {
            b.iter(|| lint(black_box(mesh), &LintConfig::DEFAULT))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotters would need a registered font.
    config = Criterion::default().without_plots();
    targets = bench_lint
}
criterion_main!(benches);
