//! Topology: boundary and non-manifold edges after welding, duplicates, and T-junctions found
//! exactly where meshes were built to contain them.

use glam::Vec3;
use proptest::prelude::*;
use shadelab_core::Mesh;
use shadelab_mesh::generate::{EXAMPLE_NAMES, T_JUNCTION_VERTEX, generate};
use shadelab_mesh::normals::weld;
use shadelab_mesh::obj::load_obj;
use shadelab_mesh::topology::{
    EdgeAdjacency, TJunctionSearch, TopologyOptions, t_junctions_with, topology,
};
use std::path::PathBuf;

fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

#[test]
fn analytic_t_junction_patch_has_exactly_its_t_vertex() {
    let g = generate("t-junction-patch").unwrap();
    let r = topology(&g.mesh, &TopologyOptions::default());
    assert_eq!(r.t_junctions.len(), 1, "{:?}", r.t_junctions);
    let t = r.t_junctions[0];
    assert_eq!(t.vertex, T_JUNCTION_VERTEX);
    assert_eq!(t.edge, (1, 2));
    assert_eq!(t.t, 0.5);
    assert_eq!(t.position, Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(
        r.boundary_edges, 10,
        "the large quad's 4 edges (1-2 is shared with no face) and the small quads' 6 outer ones"
    );
}

#[test]
fn analytic_conforming_fixtures_have_no_t_junctions() {
    for name in EXAMPLE_NAMES.iter().filter(|n| **n != "t-junction-patch") {
        let g = generate(name).unwrap();
        let r = topology(&g.mesh, &TopologyOptions::default());
        assert!(r.t_junctions.is_empty(), "{name}: {:?}", r.t_junctions);
        assert_eq!(r.non_manifold_edges, 0, "{name}");
        let closed = [
            "uv-sphere",
            "icosphere",
            "cylinder-16-capped",
            "torus",
            "cube",
        ];
        if closed.iter().any(|c| name.starts_with(c)) {
            assert_eq!(r.boundary_edges, 0, "{name} is closed after welding");
        }
    }
    let cyl = topology(
        &generate("cylinder-16").unwrap().mesh,
        &TopologyOptions::default(),
    );
    assert_eq!(cyl.boundary_edges, 32);
    let capped = topology(
        &generate("cylinder-16-capped").unwrap().mesh,
        &TopologyOptions::default(),
    );
    assert_eq!(capped.duplicate_vertices, 32);
    let cone = topology(
        &generate("cone-16").unwrap().mesh,
        &TopologyOptions::default(),
    );
    assert_eq!(
        cone.duplicate_vertices, 15,
        "one apex per facet welds to one"
    );
    assert_eq!(cone.boundary_edges, 16, "the open base");
}

#[test]
fn golden_bunny_has_no_t_junctions() {
    let bunny = load_obj(&fixture("meshes/bunny.obj")).unwrap().mesh;
    let r = topology(&bunny, &TopologyOptions::default());
    assert!(r.t_junctions.is_empty(), "{:?}", r.t_junctions);
    assert_eq!(r.duplicate_vertices, 0);
    assert_eq!(r.non_manifold_edges, 0);
    assert_eq!((r.vertices, r.faces), (1839, 3674));
}

/// A 3×3 grid of unit quads whose centre cell is split into 2×2: the four midpoints of the
/// centre cell's sides are T-vertices on the neighbouring cells' edges.
fn grid_with_split_centre() -> (Mesh, Vec<u32>) {
    let mut positions: Vec<Vec3> = (0..16)
        .map(|i| Vec3::new((i % 4) as f32, (i / 4) as f32, 0.0))
        .collect();
    let v = |x: u32, y: u32| y * 4 + x;
    let mut faces = Vec::new();
    for y in 0..3 {
        for x in 0..3 {
            if (x, y) != (1, 1) {
                faces.push(vec![v(x, y), v(x + 1, y), v(x + 1, y + 1), v(x, y + 1)]);
            }
        }
    }
    let mut add = |p: Vec3| {
        positions.push(p);
        positions.len() as u32 - 1
    };
    let s = add(Vec3::new(1.5, 1.0, 0.0));
    let e = add(Vec3::new(2.0, 1.5, 0.0));
    let n = add(Vec3::new(1.5, 2.0, 0.0));
    let w = add(Vec3::new(1.0, 1.5, 0.0));
    let c = add(Vec3::new(1.5, 1.5, 0.0));
    faces.push(vec![v(1, 1), s, c, w]);
    faces.push(vec![s, v(2, 1), e, c]);
    faces.push(vec![c, e, v(2, 2), n]);
    faces.push(vec![w, c, n, v(1, 2)]);
    (Mesh::new(positions, &faces).unwrap(), vec![s, e, n, w])
}

#[test]
fn analytic_split_grid_has_its_four_t_vertices() {
    let (m, expected) = grid_with_split_centre();
    let r = topology(&m, &TopologyOptions::default());
    let mut found: Vec<u32> = r.t_junctions.iter().map(|t| t.vertex).collect();
    found.sort();
    let mut expected = expected;
    expected.sort();
    assert_eq!(found, expected);
    assert!(r.t_junctions.iter().all(|t| t.t == 0.5));
    // Triangulating keeps them (the big quads' edges are untouched by a fan).
    let tri =
        shadelab_mesh::triangulate::triangulate(&m, shadelab_mesh::triangulate::Triangulation::Fan);
    assert_eq!(
        topology(&tri.mesh, &TopologyOptions::default())
            .t_junctions
            .len(),
        4
    );
}

#[test]
fn analytic_non_manifold_fin_is_counted() {
    let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z];
    let m = Mesh::new(positions, &[vec![0, 1, 2], vec![1, 0, 3], vec![0, 1, 4]]).unwrap();
    let r = topology(&m, &TopologyOptions::default());
    assert_eq!(r.non_manifold_edges, 1);
    assert_eq!(r.boundary_edges, 6);
    let adj = EdgeAdjacency::new(&m);
    assert_eq!(adj.edges.len(), 7);
    assert_eq!(
        adj.faces_of(0),
        &[0, 1, 2],
        "edge (0,1) has all three faces"
    );
}

proptest! {
    /// A vertex inserted at parameter t on one edge of one triangle of a strip, splitting only
    /// the triangle on the other side, is found with that t and is the only T-junction.
    #[test]
    fn prop_t_junction_found_at_its_parameter(t in 0.01f32..0.99, h in 0.1f32..3.0) {
        // Two triangles sharing edge (1, 2): the left one keeps the edge whole, the right one is
        // split at C = 1 + t (2 - 1) into two triangles.
        let p1 = Vec3::new(1.0, 0.0, 0.0);
        let p2 = Vec3::new(1.0, h, 0.0);
        let c = p1.lerp(p2, t);
        let positions = vec![Vec3::ZERO, p1, p2, Vec3::new(2.0, 0.5 * h, 0.0), c];
        let m = Mesh::new(positions, &[vec![0, 1, 2], vec![1, 3, 4], vec![4, 3, 2]]).unwrap();
        let r = topology(&m, &TopologyOptions::default());
        prop_assert_eq!(r.t_junctions.len(), 1);
        let j = r.t_junctions[0];
        prop_assert_eq!(j.vertex, 4);
        prop_assert_eq!(j.edge, (1, 2));
        prop_assert!((j.t - t).abs() < 1e-5);
    }
}

#[test]
fn analytic_open_edge_search_equals_the_exhaustive_one() {
    let (grid, _) = grid_with_split_centre();
    let meshes = vec![
        grid,
        generate("t-junction-patch").unwrap().mesh,
        generate("cylinder-16-capped").unwrap().mesh,
        load_obj(&fixture("meshes/bunny.obj")).unwrap().mesh,
    ];
    for m in meshes {
        let w = weld(&m, 1e-6).mesh;
        let adj = EdgeAdjacency::new(&w);
        let open = t_junctions_with(&w, &adj, 1e-4, TJunctionSearch::OpenEdges);
        let all = t_junctions_with(&w, &adj, 1e-4, TJunctionSearch::AllEdges);
        assert_eq!(open, all);
    }
}

#[test]
fn analytic_weld_finds_pairs_across_grid_cells() {
    // Pairs of points 0.5 tol apart placed across every multiple of a small step, so some pairs
    // straddle the weld grid's cell boundaries wherever they fall.
    let m = generate("plane-64x64").unwrap().mesh;
    let mut positions = m.positions.clone();
    let diag = 2.0f32 * 2f32.sqrt();
    let tol = 1e-6 * diag;
    let n = positions.len();
    for i in 0..n {
        let d = [
            glam::Vec3::X,
            glam::Vec3::Y,
            glam::Vec3::new(1.0, 1.0, 0.0).normalize(),
        ][i % 3];
        positions.push(positions[i] + 0.5 * tol * d);
    }
    let faces: Vec<Vec<u32>> = m
        .faces()
        .map(|f| f.iter().map(|&v| v + n as u32).collect())
        .collect();
    let mut all_faces: Vec<Vec<u32>> = m.faces().map(|f| f.to_vec()).collect();
    all_faces.extend(faces);
    let doubled = Mesh::new(positions, &all_faces).unwrap();
    let w = weld(&doubled, 1e-6);
    assert_eq!(w.merged_vertices, n, "every copy merges into its original");
    assert!(
        w.remap[n..]
            .iter()
            .enumerate()
            .all(|(i, &r)| r as usize == i)
    );
}

#[test]
fn face_edges_join_faces_across_split_vertices() {
    // Two unit squares sharing the edge x = 1, stored with duplicated vertices on it.
    let p = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(2.0, 1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
    ];
    let m = Mesh::new(p, &[vec![0, 1, 2, 3], vec![4, 5, 6, 7]]).unwrap();
    let fe =
        shadelab_mesh::topology::FaceEdges::new(&m, shadelab_mesh::normals::DEFAULT_WELD_REL_TOL);
    assert_eq!(fe.canon, vec![0, 1, 2, 3, 1, 5, 6, 2]);
    assert_eq!(fe.shared_edges(0, 1).collect::<Vec<_>>(), vec![(1, 2)]);
    assert_eq!(fe.face_edges[1], vec![(1, 2), (1, 5), (2, 6), (5, 6)]);
}
