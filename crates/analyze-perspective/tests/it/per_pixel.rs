//! The per-pixel maps and their summaries against a plain per-pixel reference: every pixel's
//! renderer weights from `raster::weights_at_pixel` (the triangle set up again at each pixel),
//! each map summarised over the whole image. The analyzer solves spans once per primitive row
//! and summarises only the pixels it compared; the report must have the same bits.

use super::given::scene;
use analyze_perspective::{Config, Input, MapSummary, analyze, prepare};
use glam::{DVec3, Vec3, Vec4};
use shadelab_core::buffers::luminance;
use shadelab_core::raster::{self, Viewport};
use shadelab_core::vertex::{self, vertex_normals};
use shadelab_core::{
    Interpolation, NO_PRIM, PolygonMode, Projection, RenderOptions, Renderer, Shading, stats,
};

/// The four maps of `input` computed pixel by pixel.
fn reference_maps(input: &Input) -> [Vec<f32>; 4] {
    let prepared = prepare(input);
    let sc = &prepared.scene;
    let render = |shading, interpolation| {
        Renderer::new()
            .render(
                sc,
                &RenderOptions {
                    shading,
                    interpolation,
                    ..input.options
                },
            )
            .unwrap()
    };
    let gp = render(Shading::Gouraud, Interpolation::Perspective);
    let ga = render(Shading::Gouraud, Interpolation::Affine);
    let pp = render(Shading::Phong, Interpolation::Perspective);
    let pa = render(Shading::Phong, Interpolation::Affine);
    let (w, h) = (sc.width, sc.height);
    let vp = Viewport {
        width: w,
        height: h,
    };
    let clip_from_world = sc.camera.clip_from_world(w, h);
    let n = (w * h) as usize;
    let mut maps = [0; 4].map(|_| vec![f32::NAN; n]);
    for i in 0..n {
        let pid = gp.fb.prim[i];
        if pid == NO_PRIM || ga.fb.prim[i] != pid || pp.fb.prim[i] != pid || pa.fb.prim[i] != pid {
            continue;
        }
        maps[0][i] = (ga.fb.scalar[i] - gp.fb.scalar[i]).abs();
        maps[1][i] = (luminance(ga.fb.color[i]) - luminance(gp.fb.color[i])).abs();
        maps[2][i] = (luminance(pa.fb.color[i]) - luminance(pp.fb.color[i])).abs();
        let pr = &gp.primitives[pid as usize];
        if pr.polygon {
            continue;
        }
        let inst = &gp.instances[pr.instance as usize];
        let mesh = &sc.meshes[inst.mesh];
        let normals = vertex_normals(mesh);
        let clip: [Vec4; 3] = pr.corners.map(|v| {
            clip_from_world * vertex::world_position(inst, mesh.positions[v as usize]).extend(1.0)
        });
        let nk = pr
            .corners
            .map(|v| vertex::world_normal(inst, normals[v as usize]).as_dvec3());
        let (x, y) = ((i % w as usize) as u32, (i / w as usize) as u32);
        let wa = raster::weights_at_pixel(clip, vp, Interpolation::Affine, x, y);
        let wp = raster::weights_at_pixel(clip, vp, Interpolation::Perspective, x, y);
        if let (Some(wa), Some(wp)) = (wa, wp) {
            let (mut na, mut np) = (DVec3::ZERO, DVec3::ZERO);
            for k in 0..3 {
                na += wa[k] as f64 * nk[k];
                np += wp[k] as f64 * nk[k];
            }
            if na != DVec3::ZERO && np != DVec3::ZERO {
                let angle = na.cross(np).length().atan2(na.dot(np));
                maps[3][i] = angle.to_degrees() as f32;
            }
        }
    }
    maps
}

fn summary(m: &[f32]) -> MapSummary {
    let s = stats::summarize(m.iter().map(|&v| v as f64));
    MapSummary {
        max: s.max,
        mean: s.mean,
        pixels: s.count,
    }
}

/// A map's bits (NaN payloads aside: every NaN of a map is the one it starts from).
fn bits(m: &[f32]) -> Vec<u32> {
    m.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn the_maps_and_summaries_are_those_of_the_pixel_by_pixel_reference() {
    let fov = |d: f32| Projection::Perspective {
        fovy: d.to_radians(),
    };
    let scenes = [
        // A floor from the near plane away: pieces clipped at the near plane.
        scene("plane-6x6", Vec3::new(0.0, -1.3, 0.25), fov(90.0), 0.05),
        scene("uv-sphere-16x8", Vec3::new(0.5, 0.8, 1.6), fov(60.0), 0.05),
        scene("torus-16x8", Vec3::new(0.0, 0.6, 1.6), fov(70.0), 0.05),
        scene("cube", Vec3::new(1.4, 1.1, 2.0), fov(50.0), 0.05),
    ];
    for (k, sc) in scenes.iter().enumerate() {
        for polygon_mode in [PolygonMode::Triangulate, PolygonMode::Scanline] {
            let input = Input {
                name: format!("scene {k}"),
                scene: sc.clone(),
                options: RenderOptions {
                    polygon_mode,
                    ..RenderOptions::DEFAULT
                },
            };
            let r = analyze(&input, &Config::DEFAULT).unwrap();
            let [attribute, gouraud, phong, normal_deg] = reference_maps(&input);
            let what = format!("scene {k}, {polygon_mode:?}");
            assert_eq!(bits(&r.maps.attribute), bits(&attribute), "{what}");
            assert_eq!(bits(&r.maps.gouraud), bits(&gouraud), "{what}");
            assert_eq!(bits(&r.maps.phong), bits(&phong), "{what}");
            assert_eq!(bits(&r.maps.normal_deg), bits(&normal_deg), "{what}");
            assert!(
                normal_deg.iter().any(|v| v.is_finite()) || polygon_mode == PolygonMode::Scanline,
                "{what}"
            );
            let s = |m: &MapSummary| (m.max.to_bits(), m.mean.to_bits(), m.pixels);
            assert_eq!(s(&r.attribute_map), s(&summary(&attribute)), "{what}");
            assert_eq!(s(&r.gouraud_intensity), s(&summary(&gouraud)), "{what}");
            assert_eq!(s(&r.phong_lighting), s(&summary(&phong)), "{what}");
            assert_eq!(s(&r.phong_normal_deg), s(&summary(&normal_deg)), "{what}");
        }
    }
}
