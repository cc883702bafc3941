//! Random "unseen" scenes from a seeded RNG: perspective and orthographic cameras, 1–4 point or
//! directional lights with attenuation, optional depth cue, RGB materials, meshes from small
//! generators written here (independent of shadelab-mesh), and a scene graph that instances a
//! shared subtree under transforms with non-uniform scale.
//!
//! Invariant: every vertex of every scene lies in front of the near plane and well before the far
//! plane (objects stay within [`WORLD_RADIUS`] of the origin, the eye is farther away than that
//! plus the near distance), so projected edges are well defined for the coverage check.

use shadelab_core::glam::{Vec3, vec3};
use shadelab_core::{
    Attenuation, AttenuationClamp, Camera, DepthCue, Light, LightKind, Lighting, Material, Mesh,
    Node, Projection, RenderOptions, Scene, SceneGraph, Specular, Transform,
};

/// Radius around the origin that holds every object after instancing.
pub const WORLD_RADIUS: f32 = 3.0;

/// SplitMix64: small, seeded, good enough for scene parameters.
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed ^ 0x9e37_79b9_7f4a_7c15)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform integer in [lo, hi].
    pub fn int(&mut self, lo: u32, hi: u32) -> u32 {
        lo + (self.next_u64() % u64::from(hi - lo + 1)) as u32
    }

    /// A fair coin.
    pub fn coin(&mut self) -> bool {
        self.next_u64() & 1 == 1
    }

    /// Each component uniform in [lo, hi).
    pub fn vec(&mut self, lo: f32, hi: f32) -> Vec3 {
        vec3(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }

    /// Uniform on the unit sphere.
    pub fn dir(&mut self) -> Vec3 {
        loop {
            let v = self.vec(-1.0, 1.0);
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

/// UV sphere of radius 1: quads between rings, triangles at the poles, smooth normals.
fn uv_sphere(segments: u32, rings: u32) -> Mesh {
    let mut pos = vec![Vec3::Y];
    for r in 1..rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            pos.push(vec3(
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            ));
        }
    }
    pos.push(-Vec3::Y);
    let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
    let south = pos.len() as u32 - 1;
    let mut faces = Vec::new();
    for s in 0..segments {
        faces.push(vec![0, ring(1, s), ring(1, s + 1)]);
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            faces.push(vec![
                ring(r, s),
                ring(r + 1, s),
                ring(r + 1, s + 1),
                ring(r, s + 1),
            ]);
        }
    }
    for s in 0..segments {
        faces.push(vec![ring(rings - 1, s), south, ring(rings - 1, s + 1)]);
    }
    let normals = pos.clone();
    Mesh::new(pos, &faces)
        .and_then(|m| m.with_normals(normals))
        .expect("uv sphere is valid")
}

/// Axis-aligned box [-1, 1]³ with 24 vertices (sharp edges): six quads with face normals.
fn cube() -> Mesh {
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    let mut faces = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = Vec3::ZERO;
            n[axis] = sign;
            let (u, v) = {
                let mut u = Vec3::ZERO;
                let mut v = Vec3::ZERO;
                u[(axis + 1) % 3] = 1.0;
                v[(axis + 2) % 3] = 1.0;
                if sign < 0.0 { (v, u) } else { (u, v) }
            };
            let b = pos.len() as u32;
            for (a, c) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                pos.push(n + a * u + c * v);
                nrm.push(n);
            }
            faces.push(vec![b, b + 1, b + 2, b + 3]);
        }
    }
    Mesh::new(pos, &faces)
        .and_then(|m| m.with_normals(nrm))
        .expect("cube is valid")
}

/// Capped cylinder of radius 1 along y ∈ [-1, 1]: smooth side quads and two n-gon caps (the core
/// fan-triangulates them).
fn cylinder(facets: u32) -> Mesh {
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    let mut faces = Vec::new();
    for y in [-1.0f32, 1.0] {
        for s in 0..facets {
            let phi = std::f32::consts::TAU * s as f32 / facets as f32;
            let n = vec3(phi.cos(), 0.0, -phi.sin());
            pos.push(n + vec3(0.0, y, 0.0));
            nrm.push(n);
        }
    }
    for s in 0..facets {
        let t = (s + 1) % facets;
        faces.push(vec![s, t, facets + t, facets + s]);
    }
    for (y, ccw) in [(-1.0f32, false), (1.0, true)] {
        let b = pos.len() as u32;
        for s in 0..facets {
            let phi = std::f32::consts::TAU * s as f32 / facets as f32;
            pos.push(vec3(phi.cos(), y, -phi.sin()));
            nrm.push(vec3(0.0, y, 0.0));
        }
        let mut cap: Vec<u32> = (b..b + facets).collect();
        if !ccw {
            cap.reverse();
        }
        faces.push(cap);
    }
    Mesh::new(pos, &faces)
        .and_then(|m| m.with_normals(nrm))
        .expect("cylinder is valid")
}

/// A bumpy height field over [-1, 1]² (y up) with analytic normals: non-planar quads, so the fan
/// split matters.
fn bumps(rng: &mut Rng, n: u32) -> Mesh {
    let (a, fx, fz) = (
        rng.range(0.1, 0.35),
        rng.range(1.0, 3.0),
        rng.range(1.0, 3.0),
    );
    let h = |x: f32, z: f32| a * (fx * x).sin() * (fz * z).cos();
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let x = -1.0 + 2.0 * i as f32 / n as f32;
            let z = -1.0 + 2.0 * j as f32 / n as f32;
            pos.push(vec3(x, h(x, z), z));
            let dx = a * fx * (fx * x).cos() * (fz * z).cos();
            let dz = -a * fz * (fx * x).sin() * (fz * z).sin();
            nrm.push(vec3(-dx, 1.0, -dz).normalize());
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            faces.push(vec![id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)]);
        }
    }
    Mesh::new(pos, &faces)
        .and_then(|m| m.with_normals(nrm))
        .expect("height field is valid")
}

/// Torus around y with radii R = 1, r in [0.25, 0.45]: smooth quads.
fn torus(rng: &mut Rng, seg: u32, ring: u32) -> Mesh {
    let r = rng.range(0.25, 0.45);
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    for i in 0..seg {
        let u = std::f32::consts::TAU * i as f32 / seg as f32;
        for j in 0..ring {
            let v = std::f32::consts::TAU * j as f32 / ring as f32;
            let c = vec3(u.cos(), 0.0, -u.sin());
            let n = c * v.cos() + Vec3::Y * v.sin();
            pos.push(c + r * n);
            nrm.push(n);
        }
    }
    let id = |i: u32, j: u32| (i % seg) * ring + j % ring;
    let mut faces = Vec::new();
    for i in 0..seg {
        for j in 0..ring {
            faces.push(vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::new(pos, &faces)
        .and_then(|m| m.with_normals(nrm))
        .expect("torus is valid")
}

fn random_mesh(rng: &mut Rng) -> Mesh {
    match rng.int(0, 4) {
        0 => uv_sphere(rng.int(8, 20), rng.int(5, 12)),
        1 => cube(),
        2 => cylinder(rng.int(5, 16)),
        3 => {
            let n = rng.int(3, 10);
            bumps(rng, n)
        }
        _ => {
            let (s, r) = (rng.int(8, 20), rng.int(5, 10));
            torus(rng, s, r)
        }
    }
}

fn random_material(rng: &mut Rng) -> Material {
    const EXPONENTS: [f32; 7] = [1.0, 4.0, 10.0, 20.0, 32.0, 64.0, 100.0];
    Material {
        ka: rng.vec(0.0, 1.0),
        kd: rng.vec(0.1, 1.0),
        ks: rng.vec(0.0, 1.0),
        od: rng.vec(0.2, 1.0),
        n: EXPONENTS[rng.int(0, EXPONENTS.len() as u32 - 1) as usize],
    }
}

fn random_light(rng: &mut Rng) -> Light {
    let intensity = rng.vec(0.2, 1.2);
    if rng.coin() {
        Light::directional(rng.dir(), intensity).expect("unit direction")
    } else {
        let c = match rng.int(0, 3) {
            0 => [1.0, 0.0, 0.0],
            // Realistic inverse square, with a constant so that f_att stays near 1 at d ≈ 5.
            1 => [0.0, 0.0, 0.04],
            _ => [
                rng.range(0.3, 1.0),
                rng.range(0.0, 0.2),
                rng.range(0.0, 0.05),
            ],
        };
        let clamp = if rng.coin() {
            AttenuationClamp::AtMostOne
        } else {
            AttenuationClamp::None
        };
        Light {
            kind: LightKind::Point {
                position: rng.dir() * rng.range(3.5, 7.0),
            },
            intensity,
            attenuation: Attenuation::new(c, clamp).expect("valid attenuation"),
        }
    }
}

/// A random TRS whose scale is non-uniform in general.
fn random_trs(rng: &mut Rng, offset: f32, scale: (f32, f32)) -> Transform {
    Transform::Trs {
        translate: rng.dir() * rng.range(0.0, offset),
        axis: rng.dir(),
        angle: rng.range(-3.1, 3.1),
        scale: rng.vec(scale.0, scale.1),
    }
}

/// A random scene (options left at their defaults; the caller sets shading and interpolation).
///
/// Graph: root groups A and B, each with its own transform, share one child leaf (instancing of a
/// subtree) and own 0–2 further leaves; every leaf has a mesh, a material and a transform with
/// non-uniform scale. Translations and scales are bounded so that all objects stay inside
/// [`WORLD_RADIUS`].
pub fn random_scene(seed: u64) -> Scene {
    let mut rng = Rng::new(seed);
    const SIZES: [(u32, u32); 4] = [(160, 120), (200, 150), (256, 192), (320, 180)];
    let (width, height) = SIZES[rng.int(0, SIZES.len() as u32 - 1) as usize];

    // Camera: eye at distance 6.5–9 from a target near the origin, not looking straight along y.
    let target = rng.vec(-0.3, 0.3);
    let dir = loop {
        let d = rng.dir();
        if d.y.abs() < 0.85 {
            break d;
        }
    };
    let dist = rng.range(6.5, 9.0);
    let eye = target + dir * dist;
    let up = (Vec3::Y + rng.vec(-0.3, 0.3)).normalize();
    let (projection, near) = if rng.coin() {
        let fovy = rng.range(25.0f32, 45.0).to_radians();
        (Projection::Perspective { fovy }, rng.range(0.5, 1.5))
    } else {
        (
            Projection::Orthographic {
                height: rng.range(3.0, 5.0),
            },
            rng.range(0.5, 1.5),
        )
    };
    debug_assert!(dist - 0.3 * 3f32.sqrt() > WORLD_RADIUS + near);
    let camera = Camera::new(eye, target, up, projection, near, 40.0).expect("valid camera");

    let lights = (0..rng.int(1, 4)).map(|_| random_light(&mut rng)).collect();
    let specular = if rng.coin() {
        Specular::Phong
    } else {
        Specular::BlinnPhong
    };
    let depth_cue = rng.coin().then(|| {
        DepthCue::new(
            dist - rng.range(1.0, 2.5),
            dist + rng.range(1.0, 3.0),
            rng.range(0.8, 1.0),
            rng.range(0.1, 0.6),
            rng.vec(0.0, 0.6),
        )
        .expect("valid depth cue")
    });
    let lighting = Lighting {
        ambient: rng.vec(0.0, 0.4),
        lights,
        specular,
        depth_cue,
    };

    let n_meshes = rng.int(2, 4) as usize;
    let meshes: Vec<Mesh> = (0..n_meshes).map(|_| random_mesh(&mut rng)).collect();
    let n_mats = rng.int(2, 4) as usize;
    let materials: Vec<Material> = (0..n_mats).map(|_| random_material(&mut rng)).collect();

    // Nodes: 0 = group A, 1 = group B, 2 = shared leaf, 3.. = own leaves. Leaf extent ≤ √3 · 0.7,
    // shared leaf offset ≤ 0.4, group offset ≤ 0.8 with scale ≤ 1.1: inside WORLD_RADIUS.
    let leaf = |rng: &mut Rng, name: String| Node {
        name,
        transform: random_trs(rng, 0.4, (0.35, 0.7)),
        children: vec![],
        mesh: Some((
            rng.int(0, n_meshes as u32 - 1) as usize,
            rng.int(0, n_mats as u32 - 1) as usize,
        )),
    };
    let mut nodes = vec![
        Node {
            name: "A".into(),
            transform: random_trs(&mut rng, 0.8, (0.7, 1.1)),
            children: vec![2],
            mesh: None,
        },
        Node {
            name: "B".into(),
            transform: random_trs(&mut rng, 0.8, (0.7, 1.1)),
            children: vec![2],
            mesh: None,
        },
        leaf(&mut rng, "shared".into()),
    ];
    for g in 0..2 {
        for k in 0..rng.int(0, 2) {
            let id = nodes.len();
            nodes.push(leaf(&mut rng, format!("leaf{g}{k}")));
            nodes[g].children.push(id);
        }
    }

    Scene {
        width,
        height,
        background: Vec3::ZERO,
        camera,
        lighting,
        materials,
        meshes,
        graph: SceneGraph { nodes },
    }
}

/// The options the random scenes are rendered with (before the shading and interpolation of
/// each compared mode): two threads, so the comparison also covers the tiled parallel path.
pub const OPTIONS: RenderOptions = RenderOptions {
    threads: 2,
    ..RenderOptions::DEFAULT
};

/// One line about a scene: size, projection, lights, depth cue, instances and faces.
pub fn describe(scene: &Scene) -> String {
    let proj = match scene.camera.projection {
        Projection::Perspective { fovy } => format!("perspective {:.0}°", fovy.to_degrees()),
        Projection::Orthographic { height } => format!("orthographic h={height:.2}"),
    };
    let points = scene
        .lighting
        .lights
        .iter()
        .filter(|l| matches!(l.kind, LightKind::Point { .. }))
        .count();
    let dirs = scene.lighting.lights.len() - points;
    let instances = scene.graph.instances(usize::MAX).map_or(0, |i| i.len());
    format!(
        "{}×{} {proj}, {points} point + {dirs} directional lights, {:?}, depth cue {}, \
         {instances} instances of {} meshes",
        scene.width,
        scene.height,
        scene.lighting.specular,
        if scene.lighting.depth_cue.is_some() {
            "on"
        } else {
            "off"
        },
        scene.meshes.len(),
    )
}

/// Plane y = 0 over x ∈ [x0, x1], z ∈ [z0, z1] in `nx` × `nz` unit-normal quads.
fn floor_grid(x: (f32, f32), z: (f32, f32), nx: u32, nz: u32) -> Mesh {
    let mut pos = Vec::new();
    for j in 0..=nz {
        for i in 0..=nx {
            pos.push(vec3(
                x.0 + (x.1 - x.0) * i as f32 / nx as f32,
                0.0,
                z.0 + (z.1 - z.0) * j as f32 / nz as f32,
            ));
        }
    }
    let at = |i: u32, j: u32| j * (nx + 1) + i;
    let mut faces = Vec::new();
    for j in 0..nz {
        for i in 0..nx {
            faces.push(vec![at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)]);
        }
    }
    let normals = vec![Vec3::Y; pos.len()];
    Mesh::new(pos, &faces)
        .and_then(|m| m.with_normals(normals))
        .expect("floor grid is valid")
}

/// The lights of the near-plane scenes: a point light with distance attenuation and a
/// directional one.
fn near_cut_lighting(point: Vec3) -> Lighting {
    let point = Light {
        kind: LightKind::Point { position: point },
        intensity: vec3(1.0, 0.9, 0.8),
        attenuation: Attenuation::new([1.0, 0.1, 0.02], AttenuationClamp::None)
            .expect("valid attenuation"),
    };
    let sky = Light::directional(vec3(-0.3, 1.0, 0.4).normalize(), vec3(0.3, 0.35, 0.4))
        .expect("unit direction");
    Lighting {
        ambient: vec3(0.15, 0.15, 0.2),
        lights: vec![point, sky],
        specular: Specular::Phong,
        depth_cue: None,
    }
}

/// One-mesh scene seen by `camera` (the mesh at the root, material `m`), 200 × 150.
fn single_mesh_scene(camera: Camera, lighting: Lighting, mesh: Mesh, m: Material) -> Scene {
    Scene::single(mesh, m, camera, lighting, 200, 150)
}

/// Scenes the near plane cuts, unlike [`random_scene`]'s: a floor grid running from behind the
/// eye (vertices with w < 0) to the distance, and a sphere whose near cap the near plane slices
/// off (vertices between the eye and the plane). Clipped triangles are where affine interpolation
/// needs GL's `noperspective` clipping rule (docs/model.md §2).
pub fn near_cut_scenes() -> Vec<(&'static str, Scene)> {
    let material = Material {
        ka: vec3(0.4, 0.4, 0.4),
        kd: vec3(0.7, 0.6, 0.5),
        ks: vec3(0.5, 0.5, 0.5),
        od: vec3(0.9, 0.8, 0.6),
        n: 20.0,
    };
    // Looking 40° down from 0.35 above the floor: the near plane meets the floor inside the
    // view, at the bottom of the image.
    let floor_cam = Camera::new(
        vec3(0.3, 0.35, 0.0),
        vec3(0.0, 0.0, -0.42),
        Vec3::Y,
        Projection::Perspective {
            fovy: 50f32.to_radians(),
        },
        0.5,
        40.0,
    )
    .expect("valid camera");
    let floor = single_mesh_scene(
        floor_cam,
        near_cut_lighting(vec3(1.0, 1.5, -3.0)),
        floor_grid((-6.0, 6.0), (-12.0, 4.0), 12, 16),
        material,
    );
    // 3.0 from the centre of a sphere of radius 1.5, the near plane 1.35 from the centre: it cuts
    // a cap of radius 0.65, whose rim lies inside the view; the hole shows the inside.
    let sphere_cam = Camera::new(
        vec3(0.6, 0.45, 2.905),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective {
            fovy: 60f32.to_radians(),
        },
        1.65,
        40.0,
    )
    .expect("valid camera");
    let mut sphere = uv_sphere(24, 12);
    for p in &mut sphere.positions {
        *p *= 1.5;
    }
    let sphere = single_mesh_scene(
        sphere_cam,
        near_cut_lighting(vec3(0.5, 0.8, 1.2)),
        sphere,
        Material {
            n: 50.0,
            ..material
        },
    );
    vec![
        ("floor crossing the near plane", floor),
        ("sphere cut by the near plane", sphere),
    ]
}
