//! A scene not designed for the closed form: the default view of a UV sphere (light from the
//! upper left, viewer on +z). The measures must still be consistent with each other.

use analyze_highlights::{Config, Input, analyze};
use glam::Vec3;
use shadelab_core::{
    Camera, Light, Lighting, Material, Projection, RenderOptions, Scene, Specular,
};
use shadelab_mesh::generate::uv_sphere;

fn sphere_scene(segments: u32, rings: u32, to_light: Vec3, n: f32) -> Scene {
    let g = uv_sphere(segments, rings).unwrap();
    let camera = Camera::new(
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height: 2.5 },
        1.0,
        7.0,
    )
    .unwrap();
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::directional(to_light, Vec3::ONE).unwrap()],
        specular: Specular::Phong,
        depth_cue: None,
    };
    Scene::single(
        g.mesh,
        Material {
            n,
            ..Material::PLASTIC
        },
        camera,
        lighting,
        161,
        161,
    )
}

#[test]
fn analytic_coarse_sphere_loses_more_than_a_fine_one() {
    let l = Vec3::new(-0.4, 0.5, 0.768);
    let cfg = Config::DEFAULT;
    let coarse = analyze(
        &Input {
            scene: sphere_scene(8, 4, l, 50.0),
            options: RenderOptions::DEFAULT,
        },
        &cfg,
    )
    .unwrap();
    let fine = analyze(
        &Input {
            scene: sphere_scene(64, 32, l, 50.0),
            options: RenderOptions::DEFAULT,
        },
        &cfg,
    )
    .unwrap();
    println!(
        "coarse: loss {:.4} shift {:.2} px area lost {:.3}; fine: loss {:.4} shift {:.2} px \
         area lost {:.3}",
        coarse.peak_loss,
        coarse.peak_shift_px,
        coarse.area_lost_fraction,
        fine.peak_loss,
        fine.peak_shift_px,
        fine.area_lost_fraction
    );
    assert!(coarse.peak_loss > fine.peak_loss);
    assert!(coarse.area_lost_fraction > fine.area_lost_fraction);
    for r in [&coarse, &fine] {
        assert!((0.0..=1.0).contains(&r.area_lost_fraction));
        assert!(r.peak_loss <= 1.0 && r.peak_loss > -1e-3);
        assert!(r.peak_shift_px.is_finite());
        // A primitive cannot lose more than the whole peak.
        assert!(r.triangles.iter().all(|t| t.missed <= 1.0 + 1e-6));
        assert!(r.triangles.windows(2).all(|w| w[0].missed >= w[1].missed));
        // Light off the view axis: Phong's closed form is not exact here.
        let p = r.comparison.prediction.as_ref().unwrap();
        assert!(!p.exact);
        assert_eq!(r.maps.missed.len(), 161 * 161);
    }
}

/// Per triangle, the brightest Gouraud and Phong values predicted without the image bound the
/// measured ones from above (the image samples pixel centres inside the triangle; the maxima of
/// the interpolants may lie between them), and on a coarse sphere, whose triangles span
/// hundreds of pixels, the predicted and measured loss agree closely.
#[test]
fn analytic_per_triangle_predictions_bound_and_match_the_measured_maxima() {
    // f32 rounding of the model (~1e-7 relative) and the lane kernel's tolerance (1e-4).
    const ROUNDING: f64 = 2e-4;
    // A pixel centre lies within 1/√2 px of any point of a triangle spanning many pixels; the
    // Phong maximum is flat there (quadratic), the Gouraud one is at a vertex where the slope is
    // at most a few 1e-3 of the peak per px at this size: 3 % of the peak covers both.
    const SAMPLING: f64 = 0.03;
    let l = Vec3::new(-0.4, 0.5, 0.768);
    for (segments, rings, n) in [(8, 4, 50.0), (16, 8, 10.0), (32, 16, 20.0)] {
        let r = analyze(
            &Input {
                scene: sphere_scene(segments, rings, l, n),
                options: RenderOptions::DEFAULT,
            },
            &Config::DEFAULT,
        )
        .unwrap();
        let peak = r.comparison.phong_peak;
        assert!(!r.triangles.is_empty());
        for t in &r.triangles {
            let (pg, pp, pm) = (
                t.predicted_gouraud_max.expect("a triangle"),
                t.predicted_phong_max.expect("a triangle"),
                t.predicted_missed.expect("a triangle"),
            );
            assert!(t.gouraud_max <= pg + ROUNDING * peak, "{t:?}");
            assert!(t.phong_max <= pp + ROUNDING * peak, "{t:?}");
            println!(
                "{segments}x{rings} n {n}: prim {}: missed {:.4} predicted {pm:.4} (Phong \
                 {:.4}/{pp:.4}, Gouraud {:.4}/{pg:.4})",
                t.prim, t.missed, t.phong_max, t.gouraud_max
            );
        }
        let top = &r.triangles[0];
        assert!(
            (top.missed - top.predicted_missed.unwrap()).abs() <= SAMPLING,
            "{segments}x{rings}: {top:?}"
        );
    }
}
