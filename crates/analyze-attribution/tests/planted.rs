//! Planted defects: the attribution must rank the features that carry them first
//! (docs/model.md §4.10).
//!
//! - One coarse region: a cylinder whose facets are 7.5° wide except two of 30°. Gouraud and
//!   flat shading depart from per-pixel Phong by the facets' width (Gouraud's chord against the
//!   arc, 1 − cos(Δφ/2) of the diffuse term: 3.4 % on the coarse facets, 0.2 % on the others),
//!   so the coarse region's edges must lead the ranking.
//! - A few wrong vertex normals: a UV sphere with three vertex normals turned by 35°, against
//!   Phong of a four times finer sphere; Gouraud carries each wrong normal's colour over the six
//!   triangles around it, so the three vertices must lead the vertices' ranking and the 12
//!   edges incident to them the edges' ranking.

use analyze_attribution::{Config, FeatureKind, Input, ShadingAttribution, analyze};
use glam::{Quat, Vec3};
use shadelab_core::{
    Camera, Light, Lighting, Material, Mesh, Projection, RenderOptions, Scene, Specular,
};
use shadelab_mesh::generate::uv_sphere;
use shadelab_mesh::normals::DEFAULT_WELD_REL_TOL;
use shadelab_mesh::topology::FaceEdges;

const SIZE: u32 = 320;

fn camera() -> Camera {
    Camera::new(
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height: 2.6 },
        0.5,
        8.0,
    )
    .expect("camera")
}

fn lighting(to_light: Vec3) -> Lighting {
    Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::directional(to_light, Vec3::ONE).expect("light")],
        specular: Specular::Phong,
        depth_cue: None,
    }
}

fn diffuse() -> Material {
    Material {
        ka: Vec3::ONE,
        kd: Vec3::splat(0.8),
        ks: Vec3::ZERO,
        od: Vec3::ONE,
        n: 1.0,
    }
}

fn shading<'a>(r: &'a analyze_attribution::Report, name: &str) -> &'a ShadingAttribution {
    r.shadings.iter().find(|s| s.shading == name).expect(name)
}

/// Longitudes (degrees) of the cylinder with one coarse region: 7.5° steps, 30° steps in
/// [105°, 165°].
fn longitudes() -> Vec<f64> {
    let mut v = Vec::new();
    let mut a = 0.0;
    while a < 360.0 - 1e-9 {
        v.push(a);
        a += if (105.0 - 1e-9..165.0 - 1e-9).contains(&a) {
            30.0
        } else {
            7.5
        };
    }
    v
}

#[test]
fn a_coarse_region_leads_the_ranking() {
    let lon = longitudes();
    let n = lon.len() as u32;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for &a in &lon {
        let r = a.to_radians();
        let u = Vec3::new(r.cos() as f32, 0.0, r.sin() as f32);
        positions.extend_from_slice(&[u + Vec3::Y, u - Vec3::Y]);
        normals.extend_from_slice(&[u, u]);
    }
    let faces: Vec<Vec<u32>> = (0..n)
        .map(|j| {
            let k = (j + 1) % n;
            vec![2 * j, 2 * k, 2 * k + 1, 2 * j + 1]
        })
        .collect();
    let mesh = Mesh::new(positions, &faces)
        .and_then(|m| m.with_normals(normals))
        .expect("mesh");
    let coarse = |v: u32| (105.0 - 1e-9..=165.0 + 1e-9).contains(&lon[(v / 2) as usize]);
    let t = 70f32.to_radians();
    let scene = Scene::single(
        mesh,
        diffuse(),
        camera(),
        lighting(Vec3::new(t.cos(), 0.0, t.sin())),
        SIZE,
        SIZE,
    );
    let r = analyze(
        &Input {
            scene,
            options: RenderOptions::DEFAULT,
            reference: None,
        },
        &Config::DEFAULT,
    )
    .expect("analysis");
    for name in ["gouraud", "flat"] {
        let s = shading(&r, name);
        println!("{}", s.sentence(&r.config));
        // The coarse region has 3 vertical edges and 4 rim edges; the 3 vertical ones (the
        // rims are only a pixel's row) must come first.
        for e in s.edges.iter().take(3) {
            println!("  {:?} {:.2} ({} px)", e.vertices, e.error, e.pixels);
            assert!(
                coarse(e.vertices[0]) && coarse(e.vertices[1]),
                "{name}: edge {:?} outside the coarse region ranked among the first: {:?}",
                e.vertices,
                &s.edges[..5]
            );
        }
        let total: f64 = s.error_edges + s.error_vertices + s.error_background;
        assert!(
            (total - s.error_total).abs() <= 1e-9 * s.error_total.max(1.0),
            "{name}: the attribution redistributes the map ({total} vs {})",
            s.error_total
        );
        assert!(s.edges_for_share >= 1 && s.edges_for_share <= s.edge_count);
    }
}

#[test]
fn wrong_vertex_normals_lead_the_ranking() {
    let g = uv_sphere(32, 16).expect("sphere");
    let mut mesh = g.mesh;
    let targets = [
        Vec3::new(0.3, 0.35, 0.89),
        Vec3::new(-0.45, -0.2, 0.87),
        Vec3::new(0.5, -0.45, 0.74),
    ];
    let mut wrong = Vec::new();
    for t in targets {
        let t = t.normalize();
        let v = (0..mesh.positions.len())
            .min_by(|&a, &b| {
                (mesh.positions[a] - t)
                    .length_squared()
                    .total_cmp(&(mesh.positions[b] - t).length_squared())
            })
            .expect("vertices");
        let axis = mesh.positions[v].cross(Vec3::Y).normalize();
        mesh.normals[v] = Quat::from_axis_angle(axis, 35f32.to_radians()) * mesh.normals[v];
        wrong.push(v as u32);
    }
    let canon = FaceEdges::new(&mesh, DEFAULT_WELD_REL_TOL).canon;
    let wrong: Vec<u32> = wrong.iter().map(|&v| canon[v as usize]).collect();
    let light = Vec3::new(-0.3, 0.4, 0.87);
    let scene = Scene::single(mesh, diffuse(), camera(), lighting(light), SIZE, SIZE);
    let reference = Scene::single(
        uv_sphere(128, 64).expect("fine sphere").mesh,
        diffuse(),
        camera(),
        lighting(light),
        SIZE,
        SIZE,
    );
    let r = analyze(
        &Input {
            scene,
            options: RenderOptions::DEFAULT,
            reference: Some(reference),
        },
        &Config::DEFAULT,
    )
    .expect("analysis");
    assert_eq!(r.reference, "finer tessellation");
    let s = shading(&r, "gouraud");
    println!("{}", s.sentence(&r.config));
    let top: Vec<u32> = s.vertices.iter().take(3).map(|v| v.vertices[0]).collect();
    let mut sorted_top = top.clone();
    sorted_top.sort_unstable();
    let mut sorted_wrong = wrong.clone();
    sorted_wrong.sort_unstable();
    assert_eq!(
        sorted_top,
        sorted_wrong,
        "the wrong normals' vertices lead: {:?}",
        &s.vertices[..5]
    );
    // Each wrong vertex has 4 mesh edges (the quads' diagonals are not edges): the first 8
    // edges are all incident to one, and all 12 are within the first 16.
    let incident = |e: &analyze_attribution::FeatureError| {
        wrong.contains(&e.vertices[0]) || wrong.contains(&e.vertices[1])
    };
    for e in s.edges.iter().take(8) {
        assert_eq!(e.kind, FeatureKind::Edge);
        assert!(
            incident(e),
            "edge {:?} not incident to a wrong normal among the first 8: {:?}",
            e.vertices,
            &s.edges[..10]
        );
    }
    let within = s.edges.iter().take(16).filter(|e| incident(e)).count();
    assert_eq!(within, 12, "{:?}", &s.edges[..16]);
}
