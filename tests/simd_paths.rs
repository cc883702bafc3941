//! The Phong kernel's code paths agree: the same scene rendered by the built binary with
//! `SHADELAB_SIMD` forcing each path the CPU has. Each must stay within the kernel's tolerance
//! of the others: the baseline rounds multiply-adds twice, AVX2 fuses them, AVX-512 also takes
//! its reciprocal square roots and reciprocals from refined estimates instead of dividing. Scenes cover both ways the kernel raises x^n: repeated squaring (whole n)
//! and the exp/log polynomials (fractional n), with Phong and Blinn-Phong specular.

use shadelab_core::kernel::KERNEL_TOLERANCE;
use shadelab_report::images::{LoadedImage, read_image};
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("simd_paths");
    std::fs::create_dir_all(&d).expect("create temp folder");
    d.join(name)
}

/// `fixtures/scenes/phong-sphere.toml` with another exponent and specular model, written next
/// to the fixture's meshes so its relative mesh path still resolves.
fn scene(n: f32, specular: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join("scenes");
    let text = std::fs::read_to_string(root.join("phong-sphere.toml")).expect("fixture scene");
    assert!(
        text.contains("n = 32.0"),
        "the fixture's exponent line changed"
    );
    let text = text.replace("n = 32.0", &format!("n = {n:?}")).replace(
        "model = \"phong\"",
        &format!("model = \"phong\"\nspecular = \"{specular}\""),
    );
    let path = tmp(&format!("scene-{n}-{specular}.toml"));
    // The mesh path in the fixture is relative to fixtures/scenes; point it there.
    let mesh = root.join("../meshes/uv-sphere-32x16.obj");
    let text = text.replace("\"../meshes/uv-sphere-32x16.obj\"", &format!("{:?}", mesh));
    std::fs::write(&path, text).expect("write scene");
    path
}

fn render(scene: &Path, simd: &str, name: &str) -> LoadedImage {
    let out = tmp(name);
    let o = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "--force",
            "--exr",
            out.to_str().unwrap(),
        ])
        .env("SHADELAB_SIMD", simd)
        .output()
        .expect("run shadelab");
    assert!(
        o.status.success(),
        "SHADELAB_SIMD={simd} render failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    read_image(&out).expect("read EXR")
}

fn max_abs_diff(a: &LoadedImage, b: &LoadedImage) -> f32 {
    assert_eq!(a.alpha, b.alpha, "coverage differs between paths");
    a.rgb
        .iter()
        .zip(&b.rgb)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0, f32::max)
}

#[test]
fn cli_simd_paths_agree() {
    #[cfg(target_arch = "x86_64")]
    let (avx2, avx512) = (
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma"),
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl"),
    );
    #[cfg(not(target_arch = "x86_64"))]
    let (avx2, avx512) = (false, false);
    for (n, specular) in [
        (32.0, "phong"),
        (20.5, "phong"),
        (64.0, "blinn-phong"),
        (7.3, "blinn-phong"),
    ] {
        let s = scene(n, specular);
        let tag = format!("{n}-{specular}");
        let base = render(&s, "baseline", &format!("{tag}-baseline.exr"));
        assert!(base.alpha.iter().any(|&a| a > 0.0), "{tag}: nothing drawn");
        if avx2 {
            let v2 = render(&s, "avx2", &format!("{tag}-avx2.exr"));
            let d = max_abs_diff(&v2, &base);
            eprintln!("simd_paths {tag}: max |AVX2 − baseline| = {d:.3e}");
            assert!(d <= KERNEL_TOLERANCE, "{tag}: AVX2 vs baseline {d}");
            if avx512 {
                let v512 = render(&s, "avx512", &format!("{tag}-avx512.exr"));
                let d = max_abs_diff(&v512, &v2);
                eprintln!("simd_paths {tag}: max |AVX-512 − AVX2| = {d:.3e}");
                assert!(d <= KERNEL_TOLERANCE, "{tag}: AVX-512 vs AVX2 {d}");
            }
        } else {
            eprintln!("simd_paths: this CPU has no AVX2+FMA; only the baseline path was run");
        }
    }
}
