//! Analytic ground truth: an orthographic Lambert sphere (directional light, k_d = 1, no ambient,
//! Phong shading) against the closed form max(0, N·L) with N the true sphere normal at each pixel
//! centre, for icospheres of increasing subdivision, and the order of convergence of the error.
//!
//! Why the order is 2: in orthographic view the interpolated normal at a pixel is the linear
//! interpolation, over the projected facet, of the true normal at its vertices; linear
//! interpolation of a smooth function is off by O(h²) (h the edge length), renormalisation keeps
//! that order, and max(0, ·) is 1-Lipschitz. Each subdivision halves h, so the error should fall
//! ≈ 4× per step. The measure is restricted to the disk r ≤ R_INNER, away from the silhouette where
//! the normal's derivatives (in screen coordinates) blow up.

use shadelab_core::glam::{DVec3, Vec3};
use shadelab_core::{
    Camera, Light, Lighting, Material, Projection, RenderOptions, Scene, Shading, render,
};

/// Image size: 256 px across a view 2.2 units high (the unit sphere's diameter is 2).
const SIZE: u32 = 256;
const VIEW: f64 = 2.2;
/// Radius (in sphere radii) of the disk over which the error is measured.
const R_INNER: f64 = 0.9;

/// Band for the order of convergence of the maximum error per subdivision (log2 of successive
/// error ratios). Measured on subdivisions 1→2, 2→3, 3→4, 4→5: 1.93, 1.97, 2.09, 1.92 (the
/// maximum jumps between pixels as the mesh changes, hence the spread); ±0.25 around the
/// theory's 2.
const ORDER_BAND_MAX: (f64, f64) = (1.75, 2.25);
/// Band for the order of the RMS error: measured 2.02, 2.00, 2.01, 2.00; ±0.1 around 2.
const ORDER_BAND_RMS: (f64, f64) = (1.9, 2.1);

/// Maximum and RMS error of the rendered Lambert sphere against the closed form on the inner disk.
fn sphere_error(subdivisions: u32, shading: Shading) -> (f64, f64) {
    let mesh = shadelab_mesh::generate::icosphere(subdivisions)
        .expect("icosphere")
        .mesh;
    let to_light = DVec3::new(0.3, 0.5, 1.0).normalize();
    let lighting = Lighting {
        ambient: Vec3::ZERO,
        lights: vec![Light::directional(to_light.as_vec3(), Vec3::ONE).unwrap()],
        ..Lighting::default()
    };
    let cam = Camera::new(
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic {
            height: VIEW as f32,
        },
        0.1,
        20.0,
    )
    .unwrap();
    let scene = Scene::single(mesh, Material::LAMBERT, cam, lighting, SIZE, SIZE);
    let fb = render(&scene, &RenderOptions::DEFAULT.with_shading(shading))
        .expect("renders")
        .fb;
    let (mut max, mut sum2, mut count) = (0.0f64, 0.0f64, 0usize);
    for y in 0..SIZE {
        for x in 0..SIZE {
            // World coordinates of the pixel centre (orthographic, square image).
            let wx = ((x as f64 + 0.5) / SIZE as f64 * 2.0 - 1.0) * VIEW / 2.0;
            let wy = (1.0 - (y as f64 + 0.5) / SIZE as f64 * 2.0) * VIEW / 2.0;
            let r2 = wx * wx + wy * wy;
            if r2 > R_INNER * R_INNER {
                continue;
            }
            assert!(
                fb.covered(x, y),
                "pixel ({x}, {y}) inside the inner disk is not covered"
            );
            let n = DVec3::new(wx, wy, (1.0 - r2).sqrt());
            let want = n.dot(to_light).max(0.0);
            let got = fb.at(x, y).x as f64;
            let e = (got - want).abs();
            max = max.max(e);
            sum2 += e * e;
            count += 1;
        }
    }
    (max, (sum2 / count as f64).sqrt())
}

/// Phong shading of icospheres with 1…5 subdivisions: the maximum error against max(0, N·L)
/// and the RMS error fall ≈ 4× per subdivision (order ≈ 2), each step's order within its band.
/// Prints the table (`cargo test --test analytic -- --nocapture`).
#[test]
fn analytic_lambert_sphere_converges_at_order_two() {
    let levels = 1..=5u32;
    let errors: Vec<(u32, f64, f64)> = levels
        .map(|k| {
            let (max, rms) = sphere_error(k, Shading::Phong);
            (k, max, rms)
        })
        .collect();
    eprintln!("subdivisions  faces   max error   rms error   order(max)  order(rms)");
    for (i, &(k, max, rms)) in errors.iter().enumerate() {
        let (om, or) = if i > 0 {
            let (_, pm, pr) = errors[i - 1];
            ((pm / max).log2(), (pr / rms).log2())
        } else {
            (f64::NAN, f64::NAN)
        };
        eprintln!(
            "{k:>12}  {:>5}   {max:.3e}   {rms:.3e}   {om:>9.3}  {or:>9.3}",
            20 * 4u32.pow(k)
        );
    }
    for w in errors.windows(2) {
        let (k0, k1) = (w[0].0, w[1].0);
        for (what, e0, e1, band) in [
            ("max", w[0].1, w[1].1, ORDER_BAND_MAX),
            ("rms", w[0].2, w[1].2, ORDER_BAND_RMS),
        ] {
            let order = (e0 / e1).log2();
            assert!(
                (band.0..=band.1).contains(&order),
                "{what} error {e0:.3e} → {e1:.3e} from {k0} to {k1} subdivisions: order {order:.3}, expected {band:?}"
            );
        }
    }
    // And the finest sphere is accurate in absolute terms.
    assert!(errors.last().unwrap().1 < 1e-3);
}
