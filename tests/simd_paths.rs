//! Every code path gives the same bits: each fixture scene (`fixtures/scenes/*.toml`) rendered
//! in this one process under flat, Gouraud and Phong shading on every SIMD path this CPU offers
//! (`RenderOptions::simd`), and every buffer — colour, window depth, primitive ids, coverage,
//! scalar, eye depth — compared bit for bit with the baseline path. The Phong sphere is also
//! rendered with fractional and large exponents and Blinn-Phong specular, so both ways the kernel
//! raises x^n (repeated squaring, and the exp2/log2 polynomials) are covered. The named
//! conventions of the core (docs/model.md §1–2: normals not renormalised, specular where N·L ≤ 0,
//! radial depth cue, two-sided lighting, ambient without O_d, model-matrix normals, integer pixel
//! centres, the other diagonal, GL_FLAT) are rendered on every path and thread count too.

use shadelab_core::{
    AmbientTerm, DepthCueDistance, Diagonal, FlatMode, Framebuffer, NormalMatrix, PhongNormals,
    PixelCentre, RenderOptions, RenderOutput, Scene, Shading, SimdPath, Specular, SpecularGate,
    TwoSided, render,
};
use std::path::{Path, PathBuf};

fn fixture_scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/scenes");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("fixtures/scenes")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    assert!(!v.is_empty(), "no fixture scenes in {}", dir.display());
    v
}

/// The first index where two buffers' bits differ, with both values.
fn first_difference<T: Copy + std::fmt::Debug>(
    a: &[T],
    b: &[T],
    bits: impl Fn(T) -> u64,
) -> Option<(usize, T, T)> {
    assert_eq!(a.len(), b.len());
    (0..a.len())
        .find(|&i| bits(a[i]) != bits(b[i]))
        .map(|i| (i, a[i], b[i]))
}

fn assert_same_bits(want: &RenderOutput, got: &RenderOutput, what: &str) {
    let (a, b): (&Framebuffer, &Framebuffer) = (&want.fb, &got.fb);
    assert_eq!((a.width, a.height), (b.width, b.height), "{what}: size");
    let f32_bits = |x: f32| u64::from(x.to_bits());
    let checks = [
        (
            "colour",
            first_difference(&a.color, &b.color, |c| {
                c.to_array()
                    .iter()
                    .fold(0u64, |h, x| h.rotate_left(21) ^ u64::from(x.to_bits()))
            })
            .map(|(i, x, y)| format!("pixel {i}: {x} vs {y}")),
        ),
        (
            "depth",
            first_difference(&a.depth, &b.depth, f32_bits)
                .map(|(i, x, y)| format!("pixel {i}: {x:e} vs {y:e}")),
        ),
        (
            "primitive ids",
            first_difference(&a.prim, &b.prim, u64::from)
                .map(|(i, x, y)| format!("pixel {i}: {x} vs {y}")),
        ),
        (
            "coverage",
            first_difference(&a.coverage, &b.coverage, u64::from)
                .map(|(i, x, y)| format!("pixel {i}: {x} vs {y}")),
        ),
        (
            "scalar",
            first_difference(&a.scalar, &b.scalar, f32_bits)
                .map(|(i, x, y)| format!("pixel {i}: {x:e} vs {y:e}")),
        ),
        (
            "eye depth",
            first_difference(&a.eye_depth, &b.eye_depth, f32_bits)
                .map(|(i, x, y)| format!("pixel {i}: {x:e} vs {y:e}")),
        ),
    ];
    for (name, diff) in checks {
        assert!(diff.is_none(), "{what}: {name} differs, {}", diff.unwrap());
    }
    assert_eq!(want.primitives, got.primitives, "{what}: primitive table");
    assert_eq!(want.stats, got.stats, "{what}: counters");
}

/// The scene variants rendered: the scene itself and, for the Phong sphere, other exponents
/// and the other specular model.
fn variants(path: &Path, scene: Scene) -> Vec<(String, Scene)> {
    let name = path.file_stem().unwrap().to_string_lossy().into_owned();
    let mut v = vec![(name.clone(), scene.clone())];
    if name == "phong-sphere" {
        for n in [20.5f32, 300.0] {
            for specular in [Specular::Phong, Specular::BlinnPhong] {
                let mut s = scene.clone();
                s.materials.iter_mut().for_each(|m| m.n = n);
                s.lighting.specular = specular;
                v.push((format!("{name} n={n} {specular:?}"), s));
            }
        }
    }
    v
}

#[test]
fn every_simd_path_renders_the_same_bits() {
    let paths = SimdPath::available();
    eprintln!("paths on this CPU: {paths:?}");
    assert_eq!(paths.last(), Some(&SimdPath::Baseline));
    if paths.len() == 1 {
        eprintln!("only the baseline path exists on this CPU: nothing to compare it with");
    }
    let mut compared = 0;
    for path in fixture_scenes() {
        let loaded =
            shadelab_scene::load_scene(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for (name, scene) in variants(&path, loaded.scene) {
            for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
                let mut opts = RenderOptions {
                    shading,
                    simd: SimdPath::Baseline,
                    ..loaded.options
                };
                let want = render(&scene, &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
                for &p in &paths[..paths.len() - 1] {
                    opts.simd = p;
                    let got = render(&scene, &opts).unwrap_or_else(|e| panic!("{name} {p}: {e}"));
                    assert_same_bits(
                        &want,
                        &got,
                        &format!("{name}, {shading:?}, {p} vs baseline"),
                    );
                    compared += 1;
                }
            }
        }
    }
    eprintln!("{compared} renders compared bit for bit with the baseline path");
}

#[test]
fn a_path_the_cpu_lacks_is_an_error() {
    let paths = SimdPath::available();
    let Some(missing) = [SimdPath::Avx512, SimdPath::Avx2]
        .into_iter()
        .find(|p| !paths.contains(p))
    else {
        eprintln!("this CPU has every path");
        return;
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/scenes/phong-sphere.toml");
    let loaded = shadelab_scene::load_scene(&path).expect("fixture");
    let opts = RenderOptions {
        simd: missing,
        ..loaded.options
    };
    let e = render(&loaded.scene, &opts).expect_err("a path the CPU lacks");
    assert!(e.to_string().contains(missing.name()), "{e}");
}

/// Every named convention of the core, one at a time and all together, as options over `base`.
fn conventions(base: RenderOptions) -> Vec<(&'static str, RenderOptions)> {
    let mut all = base;
    let mut v = Vec::new();
    let mut add = |name, f: &dyn Fn(&mut RenderOptions)| {
        let mut o = base;
        f(&mut o);
        f(&mut all);
        v.push((name, o));
    };
    add("unnormalized", &|o| {
        o.phong_normals = PhongNormals::Unnormalized
    });
    add("specular-always", &|o| {
        o.rules.specular_gate = SpecularGate::Always
    });
    add("radial-cue", &|o| {
        o.rules.depth_cue_distance = DepthCueDistance::Radial
    });
    add("two-sided", &|o| o.two_sided = TwoSided::On);
    add("ambient-no-od", &|o| {
        o.rules.ambient = AmbientTerm::WithoutObjectColor
    });
    add("model-normals", &|o| {
        o.normal_matrix = NormalMatrix::ModelMatrix
    });
    add("integer-centres", &|o| {
        o.pixel_centre = PixelCentre::Integer
    });
    add("second-diagonal", &|o| o.diagonal = Diagonal::Second);
    add("provoking", &|o| o.flat = FlatMode::ProvokingVertex);
    v.push(("all", all));
    v
}

#[test]
fn every_convention_renders_the_same_bits_on_every_path_and_thread_count() {
    let paths = SimdPath::available();
    let mut compared = 0;
    for name in [
        "phong-sphere",
        "depth-cue-row",
        "seed-graph",
        "flat-cylinder",
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fixtures/scenes")
            .join(format!("{name}.toml"));
        let loaded = shadelab_scene::load_scene(&path).expect("fixture");
        for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
            let base = RenderOptions {
                shading,
                simd: SimdPath::Baseline,
                ..loaded.options
            };
            let default = render(&loaded.scene, &base).expect("render");
            for (what, opts) in conventions(base) {
                let want = render(&loaded.scene, &opts).expect("render");
                if what == "all" {
                    // The conventions change the image (none of them is a no-op here).
                    assert_ne!(
                        default.fb.color, want.fb.color,
                        "{name} {shading:?}: {what}"
                    );
                }
                for &p in &paths[..paths.len() - 1] {
                    let o = RenderOptions { simd: p, ..opts };
                    let got = render(&loaded.scene, &o).expect("render");
                    assert_same_bits(&want, &got, &format!("{name} {shading:?} {what} {p}"));
                    compared += 1;
                }
                let o = RenderOptions { threads: 2, ..opts };
                let got = render(&loaded.scene, &o).expect("render");
                assert_same_bits(&want, &got, &format!("{name} {shading:?} {what} 2 threads"));
                compared += 1;
            }
        }
    }
    eprintln!("{compared} renders under the named conventions compared bit for bit");
}
