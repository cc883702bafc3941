//! Per-edge silhouette deviation (docs/model.md §4.2, "Per edge"): each contour edge's predicted deviation
//! against closed forms derived from the mesh's own vertices, and its measured deviation on the
//! rendered outline against the prediction.

use crate::scenes::{ORTHO_HEIGHT, R_PX, SIDE, input, pole_view};
use analyze_silhouette::{
    COVERAGE_AGREEMENT_PX, Config, CoverageSummary, EDGE_AGREEMENT_PX, EdgeRecord, Input, Report,
    analyze, analyze_rendered, extract::ContourKind,
};
use glam::{DVec3, Vec3};
use shadelab_core::Camera;
use std::f64::consts::PI;

/// How close a predicted deviation must be to its closed form (px): the prediction takes the
/// largest distance over points 0.25 px apart to the analytic outline (8192 chords a curve), so
/// it misses the peak by ~4 d δ²/L² (δ = 0.125 px: under 1e-4 px here) and the curve's chords
/// by 7e-5 px; the vertices are f32 (≈1e-5 px at these sizes).
const CLOSED_FORM_TOL_PX: f64 = 1e-3;

/// The widest coverage interval (px) allowed on an edge whose cracks span at least
/// [`NARROW_SPAN_PX`] and which is not axis-aligned on screen (an axis-aligned edge's cracks all
/// lie at the same two pixel centres across it, and bound its offset only to a pixel): the
/// offset is bound to about 1/L px and the direction to 1/L², so the deviation over the span to
/// about 1/L; measured up to 0.29 px on the 16-gon's 77 px chords, 0.46 px on 24 px ones.
const NARROW_WIDTH_PX: f64 = 0.5;

/// See [`NARROW_WIDTH_PX`].
const NARROW_SPAN_PX: f64 = 20.0;

/// Every coverage-compared edge of `r` has `expected(e)` (its closed form) within its coverage
/// interval, and its prediction too; at least `min_compared` are compared, and those spanning
/// [`NARROW_SPAN_PX`] (if `narrow`) are narrower than [`NARROW_WIDTH_PX`].
fn check_coverage(
    r: &Report,
    min_compared: usize,
    narrow: bool,
    expected: impl Fn(&EdgeRecord) -> f64,
) {
    let s = coverage(r);
    assert!(s.compared >= min_compared, "{s:?}");
    assert_eq!(s.within, s.compared, "{s:?}");
    assert!(s.max_outside_px <= COVERAGE_AGREEMENT_PX, "{s:?}");
    for e in r.edges.iter().filter(|e| e.coverage_compared) {
        let (lo, hi) = (e.coverage_lo_px.unwrap(), e.coverage_hi_px.unwrap());
        let x = expected(e);
        let tol = COVERAGE_AGREEMENT_PX + CLOSED_FORM_TOL_PX;
        assert!(
            x >= lo - tol && x <= hi + tol,
            "closed form {x} outside [{lo}, {hi}]: {e:?}"
        );
        if narrow && e.coverage_span_px.unwrap() >= NARROW_SPAN_PX {
            assert!(hi - lo <= NARROW_WIDTH_PX, "{e:?}");
        }
    }
}

/// The coverage part of `r`'s edge summary.
fn coverage(r: &Report) -> CoverageSummary {
    r.edge_summary
        .expect("the per-edge summary")
        .coverage
        .expect("the coverage summary")
}

fn edges(r: &Report) -> Vec<&EdgeRecord> {
    r.edges.iter().filter(|e| e.compared).collect()
}

fn position(i: &Input, v: u32) -> DVec3 {
    i.scene.meshes[0].positions[v as usize].as_dvec3()
}

/// Every compared edge: measured within the bound of its prediction, and the crack points
/// (about a pixel apart) no farther below it than a peak missed by √2/2 px. Against a smooth
/// outline (`smooth`) the deviation along a chord is d(1 − (2x/L)²), which costs d (2δ/L)² =
/// 2d/L², plus the bound; against a polygon the distance has corners, and only the 1-Lipschitz
/// bound √2/2 px holds.
fn check_measured(r: &Report, smooth: bool) {
    let s = r
        .edge_summary
        .expect("an analytic reference gives the per-edge summary");
    assert!(s.compared > 0, "{s:?}");
    assert!(s.max_abs_difference_px <= EDGE_AGREEMENT_PX, "{s:?}");
    for e in edges(r) {
        assert!(
            (e.measured_px - e.predicted_px).abs() <= EDGE_AGREEMENT_PX,
            "{e:?}"
        );
        let slack = if smooth {
            2.0 * e.predicted_px / (e.length_px * e.length_px) + EDGE_AGREEMENT_PX
        } else {
            std::f64::consts::FRAC_1_SQRT_2
        };
        assert!(
            e.at_cracks_px <= e.measured_px + EDGE_AGREEMENT_PX
                && e.at_cracks_px >= e.measured_px - slack,
            "{e:?}"
        );
    }
}

/// Orthographic, along the pole: the outline edges are the equator's chords, each deviating by
/// its sagitta r(1 − cos(π/N)) at its middle.
#[test]
fn sphere_pole_view_each_equator_chord_deviates_by_its_sagitta() {
    for (name, n) in [("uv-sphere-16x8", 16u32), ("uv-sphere-48x24", 48)] {
        let i = pole_view(name);
        let r = analyze(&i, &Config::single()).unwrap();
        let es = edges(&r);
        assert_eq!(
            es.len(),
            n as usize,
            "{name}: every equator chord is compared"
        );
        let sagitta = R_PX * (1.0 - (PI / n as f64).cos());
        for e in es {
            assert_eq!(e.kind, ContourKind::Fold, "{e:?}");
            for v in e.vertices {
                assert!(
                    position(&i, v).y.abs() < 1e-6,
                    "{name}: an equator vertex {e:?}"
                );
            }
            assert!(
                (e.predicted_px - sagitta).abs() <= CLOSED_FORM_TOL_PX,
                "{name}: {} vs {sagitta}",
                e.predicted_px
            );
        }
        check_measured(&r, true);
        // Every chord bounded by both neighbours' lines (the 48-gon's chords a third of whose
        // neighbours meet them farther than 6 px beyond their cracks are left out).
        check_coverage(&r, n as usize / 2, true, |_| sagitta);
    }
}

/// Perspective, eye on the pole axis at distance D from the centre of the unit sphere: the limb
/// projects to a circle of radius f R/√(D² − R²) (f the focal length in px). The contour edges
/// are chords of a latitude ring at height z and radius ρ, which projects to a circle of radius
/// f ρ/(D − z) (its plane is perpendicular to the view axis, so the projection is a similarity);
/// the chord's middle lies at f ρ cos(π/N)/(D − z) from the centre, so the edge deviates by
/// f R/√(D² − R²) − f ρ cos(π/N)/(D − z): the sagitta on the limb circle, plus the ring's own
/// offset from the limb.
#[test]
fn sphere_perspective_axis_view_each_ring_chord_deviates_by_its_sagitta_on_the_limb() {
    let (d, fovy_deg, n) = (4.0f64, 40.0f64, 32u32);
    let i = input(
        "uv-sphere-32x16",
        Vec3::Y * d as f32,
        Some(fovy_deg as f32),
        ORTHO_HEIGHT,
    );
    let r = analyze(&i, &Config::single()).unwrap();
    let f = 0.5 * SIDE as f64 / (0.5 * fovy_deg.to_radians()).tan();
    let limb = f / (d * d - 1.0).sqrt();
    assert!(
        (r.radius_px - limb).abs() < 1e-2,
        "{} vs {limb}",
        r.radius_px
    );
    let es = edges(&r);
    assert_eq!(es.len(), n as usize);
    let expected = |e: &EdgeRecord| {
        let p = position(&i, e.vertices[0]);
        let rho = (p.x * p.x + p.z * p.z).sqrt();
        limb - f * rho * (PI / n as f64).cos() / (d - p.y)
    };
    check_coverage(&r, n as usize, true, expected);
    for e in es {
        let p = position(&i, e.vertices[0]);
        let q = position(&i, e.vertices[1]);
        assert!((p.y - q.y).abs() < 1e-6, "a ring chord {e:?}");
        let expected = expected(e);
        assert!(
            (e.predicted_px - expected).abs() <= CLOSED_FORM_TOL_PX,
            "{} vs {expected} ({e:?})",
            e.predicted_px
        );
    }
    check_measured(&r, true);
}

/// The side view's horizontal direction on screen for an eye at `eye` (y up).
fn across(eye: DVec3) -> DVec3 {
    DVec3::Y.cross(eye).normalize()
}

/// An eye on the horizon at an angle that puts no vertex of an N-gon exactly on the limb.
fn side_eye(n: u32) -> Vec3 {
    let psi = 0.3 * std::f32::consts::TAU / n as f32;
    Vec3::new(psi.cos(), 0.0, psi.sin()) * 4.0
}

/// Orthographic, side-on: the outline's long edges are the side edges nearest the limb lines,
/// at x = R cos δ on screen where the limb is at R; each deviates by R(1 − cos δ) along its
/// length (at its ends it meets the rims, which are edge-on lines on the outline).
#[test]
fn cylinder_side_view_each_side_edge_deviates_by_its_offset_from_the_limb() {
    let n = 16;
    let eye = side_eye(n);
    let i = input("cylinder-16", eye, None, ORTHO_HEIGHT);
    let r = analyze(&i, &Config::single()).unwrap();
    let u = across(eye.as_dvec3());
    let side: Vec<&EdgeRecord> = edges(&r)
        .into_iter()
        .filter(|e| e.kind == ContourKind::Fold)
        .collect();
    assert_eq!(side.len(), 2, "{:?}", r.edges);
    // The side edges are vertical on screen: their interval is a pixel wide (not narrowed).
    check_coverage(&r, 1, false, |e| cylinder_closed_form(&i, e, u));
    for e in side {
        let p = position(&i, e.vertices[0]);
        let expected = R_PX * (1.0 - p.dot(u).abs());
        // δ lies between 0 and π/N: the offset is at most the polygon's sagitta.
        assert!(expected > 0.01 && expected <= R_PX * (1.0 - (PI / n as f64).cos()));
        assert!(
            (e.predicted_px - expected).abs() <= CLOSED_FORM_TOL_PX,
            "{} vs {expected} ({e:?})",
            e.predicted_px
        );
    }
    check_measured(&r, true);
}

/// A cylinder side-on: a side edge (fold) deviates by R(1 − cos δ), a rim edge (edge-on, on the
/// outline) by 0.
fn cylinder_closed_form(i: &Input, e: &EdgeRecord, u: DVec3) -> f64 {
    if e.kind == ContourKind::Fold {
        R_PX * (1.0 - position(i, e.vertices[0]).dot(u).abs())
    } else {
        0.0
    }
}

/// `i` with its camera rolled by `deg` degrees about the view direction.
fn rolled(mut i: Input, deg: f32) -> Input {
    let c = i.scene.camera;
    let f = (c.target - c.eye).normalize();
    let up = glam::Quat::from_axis_angle(f, deg.to_radians()) * c.up;
    i.scene.camera = Camera::new(c.eye, c.target, up, c.projection, c.near, c.far).unwrap();
    i
}

/// The cylinder side-on, rolled 17° about the view direction so that no outline edge is
/// axis-aligned: the coverage then bounds the side edges' lines to a fraction of a pixel, and
/// their closed form R(1 − cos δ) (unchanged by the roll) lies within the interval.
#[test]
fn cylinder_rolled_side_view_coverage_interval_holds_the_closed_form() {
    let n = 16;
    let eye = side_eye(n);
    let i = rolled(input("cylinder-16", eye, None, ORTHO_HEIGHT), 17.0);
    let r = analyze(&i, &Config::single()).unwrap();
    let u = across(eye.as_dvec3());
    check_measured(&r, true);
    check_coverage(&r, 1, true, |e| cylinder_closed_form(&i, e, u));
    let side: Vec<&EdgeRecord> = r
        .edges
        .iter()
        .filter(|e| e.kind == ContourKind::Fold && e.coverage_compared)
        .collect();
    // The far limb's rim edges get no cracks of their own (their facets' pixels beside the
    // outline show faces bordered by two contour edges that both cross them), so its side edge
    // is open at both ends; the near one is compared.
    assert!(!side.is_empty(), "a side edge compared: {:?}", r.edges);
    for e in side {
        // 400 px of cracks at a slant: the line is bound to a few hundredths of a pixel.
        let w = e.coverage_hi_px.unwrap() - e.coverage_lo_px.unwrap();
        assert!(w < 0.05, "{w} {e:?}");
    }
}

/// Orthographic, side-on, apex up: a slant edge from the apex to the base vertex at x_b = R cos δ
/// (screen px, axis at 0) lies, at height y above the base, k (1 − y/H) from the limb line, with
/// k = (R − x_b) cos β and tan β = R/H (the limb line's angle to the axis), and y from the base
/// line (the base rim, edge-on). Its distance to the outline is the smaller of the two, largest
/// where they are equal: k H/(H + k).
#[test]
fn cone_side_view_each_slant_edge_deviates_by_its_closed_form() {
    let n = 16;
    let eye = side_eye(n);
    let i = input("cone-16", eye, None, ORTHO_HEIGHT);
    let r = analyze(&i, &Config::single()).unwrap();
    let u = across(eye.as_dvec3());
    let (radius, height) = (R_PX, 2.0 * R_PX);
    let cos_beta = height / height.hypot(radius);
    let slant: Vec<&EdgeRecord> = edges(&r)
        .into_iter()
        .filter(|e| e.length_px > 0.5 * height)
        .collect();
    assert_eq!(slant.len(), 2, "{:?}", r.edges);
    let mut with_interval = 0;
    for e in slant {
        let base = e
            .vertices
            .map(|v| position(&i, v))
            .into_iter()
            .find(|p| p.y < 0.0)
            .expect("a base vertex");
        let k = (radius - R_PX * base.dot(u).abs()) * cos_beta;
        let expected = k * height / (height + k);
        // The apex end is open (the other slant edge's facet covers no pixel centre beside the
        // outline), so no slant edge is coverage-compared; where the coverage bounds a line, the
        // peak a few pixels above the base corner is within the crack span, and the closed form
        // within the interval.
        if let (Some(lo), Some(hi)) = (e.coverage_lo_px, e.coverage_hi_px) {
            with_interval += 1;
            assert!(
                expected >= lo - COVERAGE_AGREEMENT_PX && expected <= hi + COVERAGE_AGREEMENT_PX,
                "{expected} outside [{lo}, {hi}]: {e:?}"
            );
            assert!(hi - lo < 0.05, "{e:?}");
        }
        assert!(
            (e.predicted_px - expected).abs() <= CLOSED_FORM_TOL_PX,
            "{} vs {expected} ({e:?})",
            e.predicted_px
        );
    }
    assert!(with_interval >= 1, "{:?}", r.edges);
    check_measured(&r, true);
}

/// A planted error the coverage measurement must see: the frame is rendered with the camera
/// moved 0.3 px to the side (screen x), the prediction made with the camera unmoved. The
/// predictions of the chords facing that way then lie outside their coverage intervals; the
/// unmoved render (the same scene) puts every one inside.
#[test]
fn a_sub_pixel_camera_shift_puts_predictions_outside_the_coverage_intervals() {
    let i = input("uv-sphere-32x16", Vec3::Y * 4.0, Some(40.0), ORTHO_HEIGHT);
    let c = i.scene.camera;
    // One pixel at the sphere's centre depth, in world units, along the screen's x axis.
    let f = 0.5 * SIDE as f32 / (0.5 * 40f32.to_radians()).tan();
    let right = (c.target - c.eye).normalize().cross(c.up).normalize();
    let d = right * (0.3 * c.eye.length() / f);
    let mut moved = i.clone();
    moved.scene.camera =
        Camera::new(c.eye + d, c.target + d, c.up, c.projection, c.near, c.far).unwrap();
    let out = shadelab_core::render(&moved.scene, &moved.options).unwrap();
    let r = analyze_rendered(&i, &Config::single(), &out).unwrap();
    let s = coverage(&r);
    assert!(s.compared >= 8, "{s:?}");
    let outside = s.compared - s.within;
    assert!(
        outside * 4 >= s.compared,
        "{outside} of {}: {s:?}",
        s.compared
    );
    assert!(s.max_outside_px >= 0.1, "{s:?}");
    let same = shadelab_core::render(&i.scene, &i.options).unwrap();
    let r = analyze_rendered(&i, &Config::single(), &same).unwrap();
    let s = coverage(&r);
    assert_eq!(s.within, s.compared, "{s:?}");
}

/// Without the coverage intervals ([`Config::coverage`] off) the report is the one with them
/// but for the intervals and what is read from them.
#[test]
fn without_the_coverage_intervals_every_other_value_is_the_same() {
    let i = pole_view("uv-sphere-16x8");
    let with = analyze(&i, &Config::single()).unwrap();
    let without = analyze(
        &i,
        &Config {
            coverage: false,
            ..Config::single()
        },
    )
    .unwrap();
    assert!(coverage(&with).compared >= 16, "{:?}", with.edge_summary);
    let mut expected = with.clone();
    for e in &mut expected.edges {
        e.coverage_extent_px = None;
        e.coverage_lo_px = None;
        e.coverage_hi_px = None;
        e.coverage_compared = false;
        e.coverage_outside_px = None;
    }
    if let Some(es) = &mut expected.edge_summary {
        es.coverage = None;
    }
    assert_eq!(without, expected);
}

/// The crack attribution agrees with the raster: on a sphere seen along its pole, most cracks
/// on an equator chord have a covered pixel showing one of the chord's two faces (the others
/// show a face farther in where the chord's own face is under a pixel wide on screen).
#[test]
fn crack_attribution_agrees_with_the_primitive_ids() {
    let r = analyze(&pole_view("uv-sphere-32x16"), &Config::single()).unwrap();
    let (on, all) = r
        .edges
        .iter()
        .fold((0, 0), |(a, b), e| (a + e.cracks_on_faces, b + e.cracks));
    assert!(all > 0 && on * 2 > all, "{on} of {all}");
}

/// Against a finer reference mesh the list is there too, and the coarse mesh's equator chords
/// deviate from the fine one's outline by their sagitta less the fine one's.
#[test]
fn a_reference_mesh_gives_the_per_edge_list() {
    let mut i = pole_view("uv-sphere-16x8");
    i.reference = Some(analyze_silhouette::ReferenceMesh {
        name: "uv-sphere-64x32".into(),
        mesh: shadelab_mesh::generate::generate("uv-sphere-64x32")
            .unwrap()
            .mesh,
    });
    let r = analyze(&i, &Config::single()).unwrap();
    let es = edges(&r);
    assert_eq!(es.len(), 16);
    let expected = R_PX * ((PI / 64.0).cos() - (PI / 16.0).cos());
    for e in es {
        // The fine polygon's vertices are 4 per coarse chord: the largest distance from the
        // coarse chord's middle is to the fine chords beside it, within their sagitta.
        let fine = R_PX * (1.0 - (PI / 64.0).cos());
        assert!(
            e.predicted_px >= expected - CLOSED_FORM_TOL_PX
                && e.predicted_px <= expected + fine + CLOSED_FORM_TOL_PX,
            "{} vs {expected} ({e:?})",
            e.predicted_px
        );
    }
    check_measured(&r, false);
}
