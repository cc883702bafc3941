//! The measured deviation against r(1 − cos(π/N)), the N needed for ε, turning angles, and the
//! order of convergence where no closed form applies.

use crate::scenes::{R_PX, input, oblique, pole_view};
use analyze_silhouette::{Config, ReferenceMesh, analyze, closed_form, n_needed};
use glam::Vec3;
use shadelab_mesh::generate::generate;

/// The required accuracy: within 0.5 px of R(1 − cos(π/N)).
const REQUIRED_TOL_PX: f64 = 0.5;

/// What the method actually achieves orthographically: outline points are exact crossings of
/// the unsnapped projected edges (the rasterizer's 1/256 px snapping moves coverage, not them),
/// sampled every 0.25 px, which misses the sagitta's peak by far less than 1e-3 px.
const EXACT_TOL_PX: f64 = 2e-3;

#[test]
fn analytic_uv_sphere_pole_view_deviation_is_the_sagitta_for_n_8_to_128() {
    let r = analyze(
        &pole_view("uv-sphere-32x16"),
        &Config {
            sweep_n: vec![8, 12, 16, 24, 32, 48, 64, 96, 128],
            target_eps_px: None,
            coverage: true,
        },
    )
    .unwrap();
    assert!(
        (r.radius_px - R_PX).abs() < 1e-3,
        "outline radius {}",
        r.radius_px
    );
    assert_eq!(r.sweep.len(), 9);
    for row in &r.sweep {
        let expected = closed_form(R_PX, row.n);
        let err = (row.max_deviation_px - expected).abs();
        assert!(
            err <= REQUIRED_TOL_PX,
            "N = {}: {} vs {expected}",
            row.n,
            row.max_deviation_px
        );
        assert!(
            err <= EXACT_TOL_PX,
            "N = {}: {} vs {expected}",
            row.n,
            row.max_deviation_px
        );
        // The closed form beside it uses the measured reference radius.
        assert!((row.closed_form_px - expected).abs() < 1e-4);
    }
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

#[test]
fn analytic_turning_angles_of_the_equator_polygon_are_360_over_n() {
    let r = analyze(&pole_view("uv-sphere-24x12"), &Config::single()).unwrap();
    assert_eq!(r.turning.count, 24);
    // Vertices are projected in f32 before the angle is taken: ~1e-4° of rounding.
    for c in &r.corners {
        assert!((c.turning_deg - 15.0).abs() < 1e-3, "{c:?}");
    }
    assert_eq!(r.turning.regular_polygon_deg, Some(15.0));
    // Both directions agree on a convex polygon inscribed in its circle.
    assert!((r.input_to_reference.max_px - r.reference_to_input.max_px).abs() < EXACT_TOL_PX);
}

#[test]
fn analytic_n_needed_for_eps_is_verified_by_rendering() {
    let r = analyze(
        &pole_view("uv-sphere-32x16"),
        &Config {
            sweep_n: vec![],
            target_eps_px: Some(0.5),
            coverage: true,
        },
    )
    .unwrap();
    let t = r.target.expect("a target check");
    // π / acos(1 − 0.5/204.8) = 44.96…
    assert_eq!(t.n_needed, n_needed(R_PX, 0.5));
    assert_eq!(t.n_needed, 45);
    assert!(t.meets_target && t.at_n.max_deviation_px <= 0.5);
    let below = t.at_n_minus_1.expect("N − 1 rendered");
    assert!(below.max_deviation_px > 0.5, "{below:?}");
}

/// Pixels per unit of the side views below: a 145 px image (odd: the centre is a pixel centre)
/// with 8.5 px beyond the unit radius on either side.
const SIDE_VIEW_PX_PER_UNIT: f64 = 64.0;

/// `name` from the horizontal direction at longitude `phi`, orthographic, at
/// [`SIDE_VIEW_PX_PER_UNIT`] in a 145 px square image.
fn side_view(name: &str, phi: f64) -> analyze_silhouette::Input {
    let mut i = input(name, Vec3::X, None, 1.0);
    let dir = Vec3::new(phi.cos() as f32, 0.0, phi.sin() as f32);
    let side = 145;
    square_orthographic(
        &mut i,
        4.0 * dir,
        Vec3::ZERO,
        SIDE_VIEW_PX_PER_UNIT,
        side,
        7.0,
    );
    i
}

/// `i`'s camera made an orthographic one at `eye` looking at `target` (up +y, near plane 1,
/// far plane `far`), on a `side` × `side` image of `px_per_unit` pixels per scene unit.
fn square_orthographic(
    i: &mut analyze_silhouette::Input,
    eye: Vec3,
    target: Vec3,
    px_per_unit: f64,
    side: u32,
    far: f32,
) {
    i.scene.camera = shadelab_core::Camera::new(
        eye,
        target,
        Vec3::Y,
        shadelab_core::Projection::Orthographic {
            height: (side as f64 / px_per_unit) as f32,
        },
        1.0,
        far,
    )
    .unwrap();
    i.scene.width = side;
    i.scene.height = side;
}

/// Seen from the side in the plane of facet 0 (longitudes 0 to 2π/N), a quarter turn from its
/// middle's normal: the facet is edge-on at the limb, its edge along the rim projects to a point
/// at the outline's corner, and the outline's straight side lies s(1 − cos(π/N)) inside the true
/// one. For the cylinder that is the largest distance both ways; for the cone it is the true
/// base corner's distance to the mesh's, while the mesh's outline lies within k H/(H + k) of the
/// true one (k = s(1 − cos(π/N)) cos β, cos β = 2/√5, H = 2s: docs/model.md §4.8). At the corner
/// the side's and the rim's outline pieces end at two vertices a few 1e-6 px apart on screen;
/// they must be followed to the corner, not joined by a chord between their last cracks (which
/// measured 0.600 px at N = 26 here).
#[test]
fn analytic_side_views_in_a_facet_plane_give_the_sagitta_at_the_corners_too() {
    let s = SIDE_VIEW_PX_PER_UNIT;
    for n in [16u32, 26, 27] {
        let phi = std::f64::consts::PI / n as f64 + std::f64::consts::FRAC_PI_2;
        let sagitta = closed_form(s, n);
        for family in ["cylinder", "cone"] {
            let name = format!("{family}-{n}");
            let r = analyze(&side_view(&name, phi), &Config::single()).unwrap();
            assert!(
                (r.max_deviation_px - sagitta).abs() < EXACT_TOL_PX,
                "{name}: {} vs {sagitta}",
                r.max_deviation_px
            );
            let to_true = if family == "cone" {
                let (k, h) = (sagitta * 2.0 / 5f64.sqrt(), 2.0 * s);
                k * h / (h + k)
            } else {
                sagitta
            };
            assert!(
                (r.input_to_reference.max_px - to_true).abs() < EXACT_TOL_PX,
                "{name}: {} vs {to_true}",
                r.input_to_reference.max_px
            );
        }
    }
}

#[test]
fn analytic_torus_top_view_outer_circle_sets_the_deviation() {
    // Outer radius 1.25 at ortho height 3: r = 1.25 · 512 / 3 px.
    let r = analyze(
        &input("torus-64x16", Vec3::Y * 4.0, None, 3.0),
        &Config::single(),
    )
    .unwrap();
    let r_px = 1.25 * 512.0 / 3.0;
    assert!((r.radius_px - r_px).abs() < 1e-3);
    assert!((r.max_deviation_px - closed_form(r_px, 64)).abs() < EXACT_TOL_PX);
    // Outer and inner circle: 64 vertices each.
    assert_eq!(r.turning.count, 128);
}

#[test]
fn analytic_perspective_pole_view_is_near_the_closed_form() {
    // In perspective the outline polygon is the ring nearest the true contour circle, whose
    // vertices lie slightly inside the true outline: the deviation exceeds the sagitta by that
    // offset, which shrinks as the rings get finer.
    let cfg = Config {
        sweep_n: vec![64, 128],
        target_eps_px: None,
        coverage: true,
    };
    let r = analyze(
        &input("uv-sphere-64x32", Vec3::Y * 4.0, Some(40.0), 0.0),
        &cfg,
    )
    .unwrap();
    for row in &r.sweep {
        let cf = closed_form(r.radius_px, row.n);
        assert!(row.max_deviation_px >= cf - EXACT_TOL_PX, "{row:?}");
        assert!(row.max_deviation_px - cf <= REQUIRED_TOL_PX, "{row:?}");
    }
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

/// Where no closed form applies (an oblique torus, a perspective cone), the deviation must still
/// fall like 1/N² (pbrt-style order check): about 4× per doubling of N.
#[test]
fn analytic_oblique_views_converge_quadratically() {
    let cfg = Config {
        sweep_n: vec![32, 64, 128],
        target_eps_px: None,
        coverage: true,
    };
    for inp in [
        input("torus-32x16", oblique(), None, 3.0),
        // Exactly side-on: the tube's end circles are whole contour circles (a degenerate view).
        input("torus-16x8", Vec3::X * 4.0, None, 3.0),
        input("cone-32-capped", oblique(), Some(50.0), 0.0),
        input("cylinder-32", oblique(), Some(50.0), 0.0),
    ] {
        let r = analyze(&inp, &cfg).unwrap();
        for w in r.sweep.windows(2) {
            let ratio = w[0].max_deviation_px / w[1].max_deviation_px;
            assert!(
                (2.5..6.0).contains(&ratio),
                "{}: {} → {}: ratio {ratio}",
                inp.name,
                w[0].max_deviation_px,
                w[1].max_deviation_px
            );
        }
    }
}

#[test]
fn analytic_reference_mesh_gives_the_same_answer_as_the_analytic_outline() {
    let mut inp = pole_view("uv-sphere-32x16");
    inp.reference = Some(ReferenceMesh {
        name: "uv-sphere-512x256".into(),
        mesh: generate("uv-sphere-512x256").unwrap().mesh,
    });
    let r = analyze(&inp, &Config::single()).unwrap();
    // The reference is itself a 512-gon: r(1 − cos(π/512)) = 0.004 px inside the circle.
    let expected = closed_form(R_PX, 32) - closed_form(R_PX, 512);
    assert!(
        (r.max_deviation_px - expected).abs() < 2.0 * EXACT_TOL_PX,
        "{}",
        r.max_deviation_px
    );
    assert!(r.coverage_iou.unwrap() > 0.99);
}

#[test]
fn analytic_arbitrary_mesh_against_itself_deviates_by_nothing() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/meshes/bunny.obj"
    );
    let bunny = shadelab_mesh::obj::load_obj(std::path::Path::new(path))
        .unwrap()
        .mesh;
    let mut inp = input("uv-sphere-8x4", oblique(), Some(40.0), 0.0);
    let (lo, hi) = bunny.bounds().unwrap();
    let (c, size) = (0.5 * (lo + hi), (hi - lo).length());
    inp.scene.camera = shadelab_core::Camera::new(
        c + Vec3::new(0.3, 0.2, 1.0).normalize() * 2.0 * size,
        c,
        Vec3::Y,
        shadelab_core::Projection::Perspective { fovy: 0.6 },
        0.1 * size,
        10.0 * size,
    )
    .unwrap();
    inp.scene.meshes[0] = bunny.clone();
    inp.name = "bunny.obj".into();
    inp.surface = None;
    inp.reference = Some(ReferenceMesh {
        name: "bunny.obj".into(),
        mesh: bunny,
    });
    let r = analyze(&inp, &Config::standard()).unwrap();
    // The same render twice: the same points, up to rounding of the distance computations.
    assert!(r.max_deviation_px < 1e-9, "{}", r.max_deviation_px);
    assert_eq!(r.coverage_iou, Some(1.0));
    assert!(r.outline.subpixel_cracks > 500);
    assert!(r.warnings.iter().any(|w| w.contains("no sweep")));
}

/// Where the closed form's N does not meet ε when rendered (an odd N of the uv-sphere family,
/// whose outline is not symmetric about the view axis), the search goes on to an N that does,
/// and N − 1 is rendered and does not.
#[test]
fn analytic_target_search_returns_an_n_that_meets_eps() {
    let r = analyze(
        &pole_view("uv-sphere-24x12"),
        &Config {
            sweep_n: vec![],
            target_eps_px: Some(0.5),
            coverage: true,
        },
    )
    .unwrap();
    let t = r.target.expect("a target check");
    assert_eq!(t.closed_form_n, n_needed(R_PX, 0.5));
    assert!(t.meets_target && t.at_n.max_deviation_px <= 0.5, "{t:?}");
    assert!(t.n_needed >= t.closed_form_n);
    assert_eq!(t.at_n.n, t.n_needed);
    if t.n_needed > t.closed_form_n {
        let below = t.at_n_minus_1.as_ref().expect("N − 1 rendered");
        assert!(below.max_deviation_px > 0.5, "{below:?}");
    }
    assert!(!t.trivial);
}

/// An ε of at least r/2 (a triangle's deviation) is met by every N: the check says so.
#[test]
fn analytic_target_at_least_half_the_radius_is_trivial() {
    let r = analyze(
        &pole_view("uv-sphere-32x16"),
        &Config {
            sweep_n: vec![],
            target_eps_px: Some(R_PX),
            coverage: true,
        },
    )
    .unwrap();
    let t = r.target.expect("a target check");
    assert!(t.trivial && t.meets_target && t.n_needed == 3, "{t:?}");
    assert!(
        r.warnings.iter().any(|w| w.contains("every N meets it")),
        "{:?}",
        r.warnings
    );
}

/// How close both directions' largest distances must come to the tube's sagitta in the torus
/// side view below. Both are the distance between the tube's R-gon and its circle at a chord's
/// middle: the input's chords (0.38 px) are sampled at their middles (two steps of at most 0.25
/// px), and the reference's 8192-gon lies 7e-7 px inside the circle with samples 0.007 px apart;
/// what is left is the outline's own rounding, far below this. It is advise's absolute term.
const TUBE_SAGITTA_TOL_PX: f64 = 1e-4;

/// torus-158x158 seen from the side along z, in the plane of segment ring 0, orthographically at
/// 38.4 px per unit in a 113 px image aimed a quarter pixel off the centre (the view of
/// `shadelab advise torus --size 96`, docs/model.md §4.8): the outline is the tube's 158-gon at
/// both ends and the flat band of edge-on faces at its top and bottom, all s a (1 − cos(π/R))
/// inside the true outline. The tube's contour edges are 0.38 px long and most get no crack.
/// Here a ring vertex lies 0.005 px from the two cracks of one uncovered pixel: each crack
/// belongs to the vertex's edge that crosses it, not to the other one extended to it, or the
/// chain from a crack's edge to the next crack's passes an edge with a piece of its own, which is
/// not bridged, and a chord across the 1.2 px between the cracks cuts the tube by L²/8ρ
/// (0.01844 px measured one way, 0.01908 px the other).
#[test]
fn analytic_torus_side_view_tube_deviation_is_its_sagitta() {
    let s = 38.4;
    let (side, minor) = (113u32, 0.25);
    let mut i = input("torus-158x158", Vec3::Z, None, 1.0);
    let dir = Vec3::Z;
    let target = (0.25 / s) as f32 * (Vec3::Y + dir.cross(Vec3::Y).normalize());
    square_orthographic(&mut i, target + 4.5 * dir, target, s, side, 8.0);
    let r = analyze(&i, &Config::single()).unwrap();
    let expected = closed_form(s * minor, 158);
    for (what, got) in [
        ("input → reference", r.input_to_reference.max_px),
        ("reference → input", r.reference_to_input.max_px),
    ] {
        assert!(
            (got - expected).abs() <= TUBE_SAGITTA_TOL_PX,
            "{what}: {got} px, sagitta {expected} px"
        );
    }
}
