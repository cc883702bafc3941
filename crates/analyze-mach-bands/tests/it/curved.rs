//! Curved profiles against closed forms: the measured jumps must be within the larger of
//! `PREDICTION_REL_TOL` (2 %) and `PREDICTION_ABS_FLOOR` (1e-5) of the exact ones
//! (docs/model.md §4.1), for Phong and Gouraud, orthographic and perspective, both
//! interpolations.
//!
//! The cylinder (radius 1 about y, vertex j at longitude φ_j = 2πj/N, normals radial) under a
//! directional light in its cross-section at θ_L: the shaded value depends on the normal's
//! longitude ψ alone, I(ψ) = k_a I_a + k_d max(0, cos(ψ − θ_L)) + k_s max(0, R·V)^n with, for the
//! orthographic V = +z, R·V = 2 cos(ψ − θ_L) sin ψ − sin θ_L. On the facet from vertex j toward
//! its neighbour k, with t = 0 at j and 1 at k:
//!
//! - Phong interpolates the normal linearly in t and normalises it; its longitude moves at
//!   dψ/dt = sin Δφ / |n(t)|², which is ± sin Δφ at t = 0, so dI/dt = I′(φ_j) · ± sin Δφ;
//! - Gouraud interpolates the vertex values linearly in t: dI/dt = c_k − c_j;
//! - t is affine in screen x under affine interpolation or an orthographic camera,
//!   dt/dx = 1/(x_k − x_j); under perspective-correct interpolation t is the object-space
//!   parameter, and with the eye at (0, 0, d) looking down −z, screen x = W/2 (1 + g X(t)/D(t)),
//!   D = d − Z, g = 1/tan(fovy/2), so dx/dt = W/2 · g (X′D − X D′)/D² at t = 0.
//!
//! The slope jump at vertex j along +x is the derivative on the side of larger x (toward j − 1,
//! whose longitude is smaller) minus that on the side toward j + 1.

use super::{lighting, ortho_camera, scene};
use analyze_mach_bands::{
    COMPARE_MIN_SIDE_PX, Config, Crossing, Input, PREDICTION_ABS_FLOOR, Report, Signal, analyze,
    prediction_bound,
};
use glam::Vec3;
use shadelab_core::{Camera, Interpolation, Material, Projection, Shading};
use shadelab_mesh::generate::cylinder;
use std::f64::consts::{FRAC_PI_2, TAU};

/// Facets of the cylinder of the held-out scene.
const N: u32 = 12;
const SIZE: u32 = 400;
const ORTHO_HEIGHT: f32 = 2.6;
/// The light 20° off the view axis (+z), toward +x: θ_L = 70° from +x.
const THETA_L_DEG: f64 = 70.0;
const AMBIENT: f32 = 0.1;
const KD: f32 = 0.6;
const KS: f32 = 0.3;
const SHININESS: f32 = 8.0;
/// Perspective camera: eye at (0, 0, EYE_Z), this vertical field of view.
const EYE_Z: f64 = 4.0;
const FOVY_DEG: f64 = 40.0;

/// Crossings with enough pixels on each side to be held to the bound (the others, next to a
/// triangle's corner, are fitted by lines through two or three pixels).
fn full(x: &Crossing) -> bool {
    x.fit_used.iter().all(|&n| n >= COMPARE_MIN_SIDE_PX)
}

#[derive(Clone, Copy)]
struct Case {
    shading: Shading,
    perspective_camera: bool,
    interpolation: Interpolation,
    /// Specular term (orthographic only: V varies over the surface in perspective).
    specular: bool,
}

fn input(c: Case) -> Input {
    let g = cylinder(N, false).expect("cylinder");
    let t = THETA_L_DEG.to_radians() as f32;
    let material = Material {
        ka: Vec3::ONE,
        kd: Vec3::splat(KD),
        ks: Vec3::splat(if c.specular { KS } else { 0.0 }),
        od: Vec3::ONE,
        n: SHININESS,
    };
    let camera = if c.perspective_camera {
        perspective_camera()
    } else {
        ortho_camera(ORTHO_HEIGHT)
    };
    let mut i = scene(
        g.mesh,
        material,
        camera,
        lighting(Vec3::new(t.cos(), 0.0, t.sin()), AMBIENT),
        SIZE,
        c.shading,
    );
    i.options.interpolation = c.interpolation;
    i
}

fn phi(j: u32) -> f64 {
    TAU * j as f64 / N as f64
}

/// I(ψ) and I′(ψ) for the case's material (white light, white O_d: luminance = the value).
fn model(c: Case, psi: f64) -> (f64, f64) {
    let th = THETA_L_DEG.to_radians();
    let nl = (psi - th).cos();
    if nl <= 0.0 {
        return (AMBIENT as f64, 0.0);
    }
    let (mut i, mut d) = (
        AMBIENT as f64 + KD as f64 * nl,
        -(KD as f64) * (psi - th).sin(),
    );
    if c.specular {
        let rv = 2.0 * nl * psi.sin() - th.sin();
        if rv > 0.0 {
            let n = SHININESS as f64;
            i += KS as f64 * rv.powf(n);
            d += KS as f64 * n * rv.powf(n - 1.0) * 2.0 * (2.0 * psi - th).cos();
        }
    }
    (i, d)
}

/// Screen x (pixels) of the cylinder point at longitude φ, and its eye depth D (1 for the
/// orthographic camera, which the formulas then treat as affine).
fn screen_x(c: Case, p: f64) -> f64 {
    let (x, z) = (p.cos(), p.sin());
    let w = SIZE as f64;
    if c.perspective_camera {
        let g = 1.0 / (0.5 * FOVY_DEG.to_radians()).tan();
        0.5 * w * (1.0 + g * x / (EYE_Z - z))
    } else {
        0.5 * w * (1.0 + x / (0.5 * ORTHO_HEIGHT as f64))
    }
}

/// dt/dx at vertex j on the facet toward k.
fn dt_dx(c: Case, j: u32, k: u32) -> f64 {
    let (xj, xk) = (screen_x(c, phi(j)), screen_x(c, phi(k)));
    if !c.perspective_camera || c.interpolation == Interpolation::Affine {
        return 1.0 / (xk - xj);
    }
    let g = 1.0 / (0.5 * FOVY_DEG.to_radians()).tan();
    let (x0, z0) = (phi(j).cos(), phi(j).sin());
    let (x1, z1) = (phi(k).cos(), phi(k).sin());
    let d = EYE_Z - z0;
    let (dx, dd) = (x1 - x0, -(z1 - z0));
    let du_dt = g * (dx * d - x0 * dd) / (d * d);
    1.0 / (0.5 * SIZE as f64 * du_dt)
}

/// The exact slope jump at vertex j.
fn c1_exact(c: Case, j: u32) -> f64 {
    let one_side = |k: u32| -> f64 {
        let di_dt = match c.shading {
            Shading::Phong => {
                let sign = if k > j { 1.0 } else { -1.0 };
                model(c, phi(j)).1 * sign * (TAU / N as f64).sin()
            }
            Shading::Gouraud => {
                let v = |m: u32| model(c, phi(m)).0.clamp(0.0, 1.0);
                v(k) - v(j)
            }
            Shading::Flat => 0.0,
        };
        di_dt * dt_dx(c, j, k)
    };
    one_side(j - 1) - one_side(j + 1)
}

/// Check every visible interior edge of a case against its closed form; returns the worst
/// |error| / bound and the report.
fn check(c: Case, label: &str) -> (f64, Report) {
    let r = analyze(&input(c), &Config::DEFAULT).expect("analysis runs");
    // Interior edges with both facets facing the viewer: vertices 1 ..= N/2 − 1 (in perspective
    // the two outer facets are under 2 px wide, and their edges have no full crossing).
    let expected = if c.perspective_camera { 3 } else { N / 2 - 1 };
    let mut worst: f64 = 0.0;
    let mut measured = 0;
    for e in &r.edges {
        let j = e.vertices[0] / 2;
        let exact = c1_exact(c, j);
        let angle = (phi(j) - FRAC_PI_2).to_degrees().abs();
        let mut n = 0;
        for x in r
            .crossings
            .iter()
            .filter(|x| r.edges[x.edge] == *e && full(x))
        {
            n += 1;
            let err1 = (x.c1 - exact).abs();
            let err0 = x.c0.abs();
            assert!(
                err1 <= prediction_bound(exact),
                "{label}: edge at {angle:.0}° from the view axis: C1 {} vs exact {exact} \
                 ({x:?})",
                x.c1
            );
            assert!(
                err0 <= prediction_bound(0.0),
                "{label}: C0 {} vs exact 0 {x:?}",
                x.c0
            );
            worst = worst.max(err1 / prediction_bound(exact));
        }
        if n > 0 {
            measured += 1;
            assert!(n >= 100, "{label}: edge {j} has {n} full crossings");
        }
        println!(
            "{label}: edge at {angle:>3.0}° from the view axis: C1 mean {:.6} [{:.6}, {:.6}], \
             exact {exact:.6}, {n} full crossings",
            e.c1_mean, e.c1_min, e.c1_max
        );
    }
    assert_eq!(measured, expected, "{label}: edges measured {:?}", r.edges);
    (worst, r)
}

#[test]
fn phong_orthographic_cylinder_slope_jumps_are_unbiased() {
    let c = Case {
        shading: Shading::Phong,
        perspective_camera: false,
        interpolation: Interpolation::Perspective,
        specular: true,
    };
    let (worst, r) = check(c, "phong ortho");
    println!("phong ortho: worst error / bound {worst:.3}");
    // The edge facing the viewer (vertex 3, φ = 90°) sits between facets of equal screen width:
    // its exact jump is 0, and the measurement must find no slope jump there.
    let e = r
        .edges
        .iter()
        .position(|e| e.vertices[0] / 2 == 3)
        .expect("edge");
    for x in r.crossings.iter().filter(|x| x.edge == e && full(x)) {
        assert!(x.c1.abs() <= PREDICTION_ABS_FLOOR, "{x:?}");
    }
}

#[test]
fn gouraud_orthographic_cylinder_slope_jumps_equal_the_chords() {
    for interpolation in [Interpolation::Perspective, Interpolation::Affine] {
        check(
            Case {
                shading: Shading::Gouraud,
                perspective_camera: false,
                interpolation,
                specular: true,
            },
            "gouraud ortho",
        );
    }
}

#[test]
fn perspective_cylinder_slope_jumps_match_both_interpolations() {
    for shading in [Shading::Phong, Shading::Gouraud] {
        for interpolation in [Interpolation::Perspective, Interpolation::Affine] {
            let (worst, _) = check(
                Case {
                    shading,
                    perspective_camera: true,
                    interpolation,
                    specular: false,
                },
                &format!("{shading:?} perspective camera, {interpolation:?}"),
            );
            println!("{shading:?} {interpolation:?}: worst error / bound {worst:.3}");
        }
    }
}

/// The perspective plane: a strip of quads in the plane z = −a x (through the origin, seen by a
/// perspective camera on +z), vertex columns at world x = X_j carrying the scalar s_j. Under
/// perspective-correct interpolation the scalar is linear in world x between columns, so along a
/// row it is s(X(x_s)) with X = u d / (g − a u), u = 2 x_s / W − 1, D = d − Z = d + a X: the
/// slope jump at column j is (m_after − m_before) dX/dx_s with m the world-x slopes and
/// dX/dx_s = (2/W) d g / (g − a u)². Under affine interpolation the scalar is linear in screen x
/// between the columns, and the jump is the difference of the screen chord slopes.
#[test]
fn perspective_plane_scalar_slope_jumps_equal_the_closed_form() {
    use shadelab_core::Mesh;
    const A: f64 = 0.8;
    let xs = [-1.2f64, -0.6, -0.1, 0.5, 1.2];
    let ss = [0.0f64, 0.9, 1.1, 2.0, 2.2];
    let mut positions = Vec::new();
    let mut scalars = Vec::new();
    for (&x, &s) in xs.iter().zip(&ss) {
        for y in [1.0f32, -1.0] {
            positions.push(Vec3::new(x as f32, y, (-A * x) as f32));
            scalars.push(s as f32);
        }
    }
    let faces: Vec<Vec<u32>> = (0..xs.len() as u32 - 1)
        .map(|j| vec![2 * j, 2 * j + 1, 2 * j + 3, 2 * j + 2])
        .collect();
    let mesh = Mesh::new(positions, &faces)
        .and_then(|m| m.with_scalars(scalars))
        .expect("mesh");
    let g = 1.0 / (0.5 * FOVY_DEG.to_radians()).tan();
    for interpolation in [Interpolation::Perspective, Interpolation::Affine] {
        let camera = perspective_camera();
        let mut i = scene(
            mesh.clone(),
            Material::LAMBERT,
            camera,
            lighting(Vec3::Z, AMBIENT),
            SIZE,
            Shading::Gouraud,
        );
        i.options.interpolation = interpolation;
        let cfg = Config {
            signal: Signal::Scalar,
            ..Config::DEFAULT
        };
        let r = analyze(&i, &cfg).expect("analysis runs");
        assert_eq!(r.edges.len(), xs.len() - 2, "{:?}", r.edges);
        let sx = |x: f64| {
            let d = EYE_Z + A * x;
            0.5 * SIZE as f64 * (1.0 + g * x / d)
        };
        for e in &r.edges {
            let j = (e.vertices[0] / 2) as usize;
            let exact = match interpolation {
                Interpolation::Perspective => {
                    let m = |k: usize| (ss[k + 1] - ss[k]) / (xs[k + 1] - xs[k]);
                    let u = 2.0 * sx(xs[j]) / SIZE as f64 - 1.0;
                    let dx_dxs = (2.0 / SIZE as f64) * EYE_Z * g / (g - A * u).powi(2);
                    (m(j) - m(j - 1)) * dx_dxs
                }
                Interpolation::Affine => {
                    let m = |k: usize| (ss[k + 1] - ss[k]) / (sx(xs[k + 1]) - sx(xs[k]));
                    m(j) - m(j - 1)
                }
            };
            for x in r
                .crossings
                .iter()
                .filter(|x| r.edges[x.edge] == *e && full(x))
            {
                assert!(
                    (x.c1 - exact).abs() <= prediction_bound(exact),
                    "{interpolation:?} column {j}: C1 {} vs exact {exact} ({x:?})",
                    x.c1
                );
                assert!(x.c0.abs() <= prediction_bound(0.0), "C0 {} {x:?}", x.c0);
            }
            println!(
                "plane {interpolation:?} column {j}: C1 mean {:.6} [{:.6}, {:.6}], exact \
                 {exact:.6}",
                e.c1_mean, e.c1_min, e.c1_max
            );
        }
    }
}

/// The perspective camera of the closed forms: at z = `EYE_Z` looking at the origin, vertical
/// field of view `FOVY_DEG`.
fn perspective_camera() -> Camera {
    Camera::new(
        Vec3::new(0.0, 0.0, EYE_Z as f32),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective {
            fovy: FOVY_DEG.to_radians() as f32,
        },
        0.5,
        10.0,
    )
    .expect("camera")
}
