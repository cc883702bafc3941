//! Lint checks on meshes built with known defects, each found exactly, and clean meshes clean.

use glam::Vec3;
use shadelab_core::Mesh;
use shadelab_lint::{Check, LintConfig, LintReport, Severity, lint};
use shadelab_mesh::generate::generate;

fn count(r: &LintReport, check: Check) -> usize {
    r.counts
        .iter()
        .find(|c| c.check == check)
        .map_or(0, |c| c.count)
}

fn mesh(p: &[[f32; 3]], faces: &[Vec<u32>]) -> Mesh {
    Mesh::new(p.iter().map(|&a| Vec3::from_array(a)).collect(), faces).unwrap()
}

#[test]
fn analytic_t_junction_patch_reports_one_t_junction_and_one_open_loop() {
    let g = generate("t-junction-patch").unwrap();
    let r = lint(&g.mesh, &LintConfig::default());
    assert_eq!(count(&r, Check::TJunction), 1);
    let f = r
        .findings
        .iter()
        .find(|f| f.check == Check::TJunction)
        .unwrap();
    assert_eq!(
        f.headline(),
        "warning[t-junction]: vertex 7 lies on edge 2–3 of face 1 (t = 0.500)"
    );
    assert_eq!(
        (f.vertices.clone(), f.faces.clone()),
        (vec![6, 1, 2], vec![0])
    );
    // A generated mesh numbers its vertices and faces from 1 beside the internal ids.
    assert_eq!(
        (f.vertex_records.clone(), f.face_numbers.clone(), f.line),
        (vec![7, 2, 3], vec![1], None)
    );
    // The outer boundary is one loop of 7 edges; the T-edge and its two pieces are not in it.
    assert_eq!(count(&r, Check::BoundaryLoop), 1);
    let b = r
        .findings
        .iter()
        .find(|f| f.check == Check::BoundaryLoop)
        .unwrap();
    assert_eq!(b.value, Some(7.0));
    assert_eq!(r.boundary_edges, 10);
    assert_eq!((r.errors, r.warnings, r.notes), (0, 1, 1));
    assert_eq!(r.worst(), Some(Severity::Warning));
    assert!(!r.reaches(Severity::Error) && r.reaches(Severity::Warning));
}

#[test]
fn analytic_degenerate_faces_are_found_exactly() {
    // 0: a good triangle; 1: collinear corners (zero area); 2: a 0.5° sliver; 3: a square with
    // a midpoint on its first edge, whose fan from corner 0 starts with a zero-area triangle.
    let s = (0.5f32).to_radians();
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [10.0, 0.0, 0.0],
        [11.0, 0.0, 0.0],
        [12.0, 0.0, 0.0],
        [20.0, 0.0, 0.0],
        [21.0, 0.0, 0.0],
        [20.0 + s.cos(), s.sin(), 0.0],
        [30.0, 0.0, 0.0],
        [30.5, 0.0, 0.0],
        [31.0, 0.0, 0.0],
        [31.0, 1.0, 0.0],
        [30.0, 1.0, 0.0],
    ];
    let m = mesh(
        &p,
        &[
            vec![0, 1, 2],
            vec![3, 4, 5],
            vec![6, 7, 8],
            vec![9, 10, 11, 12, 13],
        ],
    );
    let r = lint(&m, &LintConfig::default());
    assert_eq!(count(&r, Check::ZeroAreaFace), 1);
    assert_eq!(count(&r, Check::SliverFace), 1);
    assert_eq!(count(&r, Check::DegenerateFan), 1);
    let by = |c| r.findings.iter().find(|f| f.check == c).unwrap();
    assert_eq!(by(Check::ZeroAreaFace).faces, vec![1]);
    assert_eq!(by(Check::DegenerateFan).faces, vec![3]);
    let sl = by(Check::SliverFace);
    assert_eq!(sl.faces, vec![2]);
    // Smallest angle 0.5° (f32 corner positions: within 1e-4°).
    assert!((sl.value.unwrap() - 0.5).abs() < 1e-4, "{sl:?}");
}

#[test]
fn analytic_duplicates_split_vertices_and_non_manifold_edges() {
    // Two triangles over the same square diagonal, with their own copies of the diagonal's
    // ends: vertex 3 duplicates 0 exactly; vertex 4 is at 2's position with another normal.
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let mut n = vec![Vec3::Z; 6];
    n[4] = Vec3::new(0.0, 0.6, 0.8);
    let m = mesh(&p, &[vec![0, 1, 2], vec![3, 4, 5]])
        .with_normals(n)
        .unwrap();
    let r = lint(&m, &LintConfig::default());
    assert_eq!(count(&r, Check::DuplicateVertex), 1);
    assert_eq!(count(&r, Check::SplitVertex), 1);
    let by = |c| r.findings.iter().find(|f| f.check == c).unwrap();
    assert_eq!(by(Check::DuplicateVertex).vertices, vec![3, 0]);
    assert_eq!(by(Check::SplitVertex).vertices, vec![4, 2]);

    // Three triangles on one edge (a "book" of three pages).
    let p = [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let m = mesh(&p, &[vec![0, 1, 2], vec![1, 0, 3], vec![0, 1, 4]]);
    let r = lint(&m, &LintConfig::default());
    assert_eq!(count(&r, Check::NonManifoldEdge), 1);
    let f = r
        .findings
        .iter()
        .find(|f| f.check == Check::NonManifoldEdge)
        .unwrap();
    assert_eq!(
        (f.vertices.clone(), f.faces.clone()),
        (vec![0, 1], vec![0, 1, 2])
    );
}

#[test]
fn analytic_normal_checks_find_zero_flipped_and_unrepresentative_normals() {
    let g = generate("plane-2x2").unwrap();
    let mut n = g.mesh.normals.clone();
    n[0] = Vec3::ZERO;
    n[4] = -Vec3::Z;
    n[8] = Vec3::new(0.0, 0.8, 0.6); // 53.1° from +z
    let m = g.mesh.clone().with_normals(n).unwrap();
    let r = lint(&m, &LintConfig::default());
    assert_eq!(count(&r, Check::ZeroNormal), 1);
    assert_eq!(count(&r, Check::FlippedNormal), 1);
    assert_eq!(count(&r, Check::UnrepresentativeNormal), 1);
    let by = |c| r.findings.iter().find(|f| f.check == c).unwrap();
    assert_eq!(by(Check::ZeroNormal).vertices, vec![0]);
    assert_eq!(by(Check::FlippedNormal).vertices, vec![4]);
    let u = by(Check::UnrepresentativeNormal);
    assert_eq!(u.vertices, vec![8]);
    assert!((u.value.unwrap() - 0.6f64.acos().to_degrees()).abs() < 1e-4);
    assert_eq!(r.worst(), Some(Severity::Error));

    // The lecture's cases: the corrugated strip (+y normals on 45° facets, every vertex) and a
    // cube with shared corners (54.7° at every corner) are flagged at the 40° default.
    let c = generate("corrugated-8").unwrap().mesh;
    let r = lint(&c, &LintConfig::default());
    assert_eq!(count(&r, Check::UnrepresentativeNormal), c.positions.len());
    let cube = generate("cube").unwrap().mesh;
    let r = lint(&cube, &LintConfig::default());
    assert_eq!(count(&r, Check::UnrepresentativeNormal), 8);
    // A smooth sphere's averaged normals are representative.
    let s = generate("uv-sphere-32x16").unwrap().mesh;
    let r = lint(&s, &LintConfig::default());
    assert_eq!(count(&r, Check::UnrepresentativeNormal), 0);
}

#[test]
fn analytic_faceting_of_a_prism_is_the_regular_polygon_closed_form() {
    // Adjacent side faces of an N-sided prism turn by 2π/N: deviation r (1 − cos(π/N)).
    for n in [8u32, 16, 64] {
        let m = generate(&format!("cylinder-{n}")).unwrap().mesh;
        for r_px in [64.0, 256.0] {
            let cfg = LintConfig {
                screen_radius_px: r_px,
                ..LintConfig::default()
            };
            let r = lint(&m, &cfg);
            let f = &r.faceting;
            let closed = r_px * (1.0 - (std::f64::consts::PI / n as f64).cos());
            // f32 vertex positions: the facet normals' angle is exact to ~1e-6 rad.
            assert!(
                (f.max_turn_deg - 360.0 / n as f64).abs() < 1e-4,
                "N = {n}: turn {}",
                f.max_turn_deg
            );
            assert!((f.max_deviation_px - closed).abs() < 1e-3 * closed.max(1.0));
            let flagged = count(&r, Check::Faceting) > 0;
            assert_eq!(flagged, closed > 0.5, "N = {n}, r = {r_px}: {closed} px");
            // Turns up to the reported limit give exactly the tolerance.
            let ok = f.max_turn_ok_deg.to_radians();
            assert!((r_px * (1.0 - (0.5 * ok).cos()) - 0.5).abs() < 1e-9);
        }
    }
}

#[test]
fn analytic_unused_vertices_and_listing_cap() {
    let g = generate("plane-8x8").unwrap();
    let mut m = g.mesh.clone();
    m.positions.push(Vec3::new(5.0, 5.0, 5.0));
    m.normals.push(Vec3::Z);
    let r = lint(&m, &LintConfig::default());
    assert_eq!(count(&r, Check::UnusedVertex), 1);
    // Every vertex normal flipped: 81 findings counted, 3 listed.
    let mut f = g.mesh.clone();
    for n in &mut f.normals {
        *n = -*n;
    }
    let cfg = LintConfig {
        max_listed: 3,
        ..LintConfig::default()
    };
    let r = lint(&f, &cfg);
    let c = r
        .counts
        .iter()
        .find(|c| c.check == Check::FlippedNormal)
        .unwrap();
    assert_eq!((c.count, c.listed), (81, 3));
    assert_eq!(r.errors, 81);
}

#[test]
fn analytic_closed_smooth_meshes_are_clean() {
    for name in ["uv-sphere-32x16", "icosphere-3", "torus-32x16"] {
        let r = lint(&generate(name).unwrap().mesh, &LintConfig::default());
        let bad: Vec<_> = r
            .counts
            .iter()
            .filter(|c| c.check != Check::Faceting && c.check != Check::SplitVertex)
            .collect();
        assert!(bad.is_empty(), "{name}: {bad:?}");
    }
}
