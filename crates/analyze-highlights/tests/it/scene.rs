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
