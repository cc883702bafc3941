//! The hidden-geometry detector: every interior vertex of the corrugated strip, nothing on smooth
//! spheres and tori.

use crate::report_of;
use analyze_normals::{Config, HIDDEN_MAX_RATIO, HIDDEN_MIN_FACET_VARIATION_RAD, Input, analyze};
use shadelab_core::Mesh;
use shadelab_mesh::generate::generate;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// Angles computed from f32 positions through f64 atan2: a few f32 ULPs of a unit-sized normal.
const ANGLE_TOL_RAD: f64 = 1e-6;

/// The smooth generators the detector is required to pass, 16 to 64 segments.
const SMOOTH: &[&str] = &[
    "uv-sphere-16x8",
    "uv-sphere-32x16",
    "uv-sphere-64x32",
    "uv-sphere-16x16",
    "uv-sphere-64x16",
    "icosphere-1",
    "icosphere-2",
    "icosphere-3",
    "icosphere-4",
    "torus-16x8",
    "torus-32x16",
    "torus-64x32",
    "torus-16x16",
    "torus-64x16",
];

fn corrugated_columns_flagged(r: &analyze_normals::Report, n: u32) {
    // Vertices 2k (front) and 2k + 1 (back) are column k; columns 1..n-1 are interior.
    let expected: Vec<u32> = (2..2 * n).collect();
    let got: Vec<u32> = r.flagged.iter().map(|f| f.index).collect();
    assert_eq!(got, expected, "corrugated-{n}");
    assert_eq!(r.flagged_vertices, 2 * (n as usize - 1));
}

#[test]
fn analytic_corrugated_strip_flags_every_interior_vertex() {
    for n in [2, 3, 4, 8, 16, 64] {
        let r = report_of(&format!("corrugated-{n}"), &Config::DEFAULT);
        corrugated_columns_flagged(&r, n);
        for f in &r.flagged {
            // Facets (±1, 1, 0)/√2 meet at 90°, the stored normals are all +y.
            assert!((f.facet_variation_rad - FRAC_PI_2).abs() < ANGLE_TOL_RAD);
            assert!(f.normal_variation_rad < ANGLE_TOL_RAD);
            assert!((f.score - FRAC_PI_2).abs() < ANGLE_TOL_RAD);
        }
        // Spread: +y against either facet is 45°, everywhere (the end columns too).
        assert!((r.spread.max - FRAC_PI_4).abs() < ANGLE_TOL_RAD);
        assert!((r.spread.mean - FRAC_PI_4).abs() < ANGLE_TOL_RAD);
    }
}

#[test]
fn analytic_corrugated_strip_with_recomputed_normals_keeps_only_columns_away_from_the_ends() {
    // Recomputed normals are +y inside (symmetry) but the end columns get their one facet's
    // normal, 45° off: columns 1 and n-1 then see 45° of normal variation (ratio ½) and are not
    // flagged, columns 2..n-2 are.
    let cfg = Config {
        vertex_normals: analyze_normals::VertexNormals::Recomputed(
            shadelab_mesh::normals::Weighting::Angle,
        ),
        ..Config::DEFAULT
    };
    let r = report_of("corrugated-8", &cfg);
    let got: Vec<u32> = r.flagged.iter().map(|f| f.index).collect();
    assert_eq!(got, (4..14).collect::<Vec<u32>>());
}

#[test]
fn analytic_split_vertices_do_not_hide_the_strip() {
    // Give every face its own copies of its vertices (as a per-face OBJ export would): welding by
    // position must find the same stars.
    let g = generate("corrugated-8").unwrap().mesh;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut faces = Vec::new();
    for face in g.faces() {
        let base = positions.len() as u32;
        faces.push((0..face.len() as u32).map(|k| base + k).collect::<Vec<_>>());
        for &v in face {
            positions.push(g.positions[v as usize]);
            normals.push(g.normals[v as usize]);
        }
    }
    let mesh = Mesh::new(positions, &faces)
        .unwrap()
        .with_normals(normals)
        .unwrap();
    let r = analyze(
        &Input {
            name: "split corrugated-8".into(),
            mesh,
            surface: None,
        },
        &Config::DEFAULT,
    )
    .unwrap();
    assert_eq!(r.welded_vertices, 18);
    assert_eq!(r.flagged_vertices, 14);
    for f in &r.flagged {
        let x = f.position[0];
        assert!(x > -1.0 + 0.1 && x < 1.0 - 0.1, "end column flagged: {x}");
    }
}

#[test]
fn analytic_smooth_spheres_and_tori_flag_nothing() {
    let mut least_ratio = f64::INFINITY;
    for name in SMOOTH {
        let cfg = Config {
            per_vertex: true,
            ..Config::DEFAULT
        };
        let r = report_of(name, &cfg);
        assert_eq!(r.flagged_vertices, 0, "{name}: {:?}", r.flagged.first());
        // The margin: the least G/F among stars whose facets vary enough to be considered.
        let ratio = r
            .vertices_detail
            .iter()
            .filter(|v| v.facet_variation_rad >= 0.5 * HIDDEN_MIN_FACET_VARIATION_RAD)
            .map(|v| v.normal_variation_rad / v.facet_variation_rad)
            .fold(f64::INFINITY, f64::min);
        let ratio_all = r
            .vertices_detail
            .iter()
            .filter(|v| v.facet_variation_rad > 0.0)
            .map(|v| v.normal_variation_rad / v.facet_variation_rad)
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "{name}: F max {:.2}°, least G/F {ratio:.3} (F ≥ 10°), {ratio_all:.3} (all)",
            r.facet_variation.max.to_degrees()
        );
        least_ratio = least_ratio.min(ratio_all);
        // The ratio alone keeps them unflagged, whatever the facet threshold.
        let low = Config {
            min_facet_variation_rad: 1e-3,
            ..Config::DEFAULT
        };
        assert_eq!(
            report_of(name, &low).flagged_vertices,
            0,
            "{name}, low threshold"
        );
    }
    // The default ratio is far below what smooth tessellations show (see HIDDEN_MAX_RATIO).
    assert!(least_ratio > 4.0 * HIDDEN_MAX_RATIO, "{least_ratio}");
}

#[test]
fn analytic_flat_and_faceted_shapes_flag_nothing() {
    // A plane has no facet variation; the cube's corner diagonals vary by 70.5° over a star whose
    // facets span 90° (ratio 0.78): Gouraud shades it wrongly, but not flat.
    for name in [
        "plane-8x8",
        "cube",
        "cylinder-16",
        "cylinder-16-capped",
        "cone-16",
    ] {
        let r = report_of(name, &Config::DEFAULT);
        assert_eq!(r.flagged_vertices, 0, "{name}: {:?}", r.flagged.first());
    }
}

#[test]
fn analytic_bad_thresholds_are_refused() {
    let g = generate("cube").unwrap();
    let input = Input {
        name: g.name,
        mesh: g.mesh,
        surface: None,
    };
    for (cfg, field) in [
        (
            Config {
                min_facet_variation_rad: f64::NAN,
                ..Config::DEFAULT
            },
            "min_facet_variation_rad",
        ),
        (
            Config {
                min_facet_variation_rad: 0.0,
                ..Config::DEFAULT
            },
            "min_facet_variation_rad",
        ),
        (
            Config {
                max_ratio: 1.5,
                ..Config::DEFAULT
            },
            "max_ratio",
        ),
        (
            Config {
                max_ratio: f64::INFINITY,
                ..Config::DEFAULT
            },
            "max_ratio",
        ),
        (
            Config {
                weld_rel_tol: -1.0,
                ..Config::DEFAULT
            },
            "weld_rel_tol",
        ),
    ] {
        let e = analyze(&input, &cfg).unwrap_err();
        assert!(e.to_string().starts_with(field), "{e}");
    }
}
