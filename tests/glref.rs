//! Acceptance check of shadelab's core against a conformant OpenGL rasterizer: random
//! scenes the core was not tuned on, rendered in every shading model (flat, Gouraud, Phong) and
//! interpolation (perspective, affine), by `shadelab_core::render` and by Mesa's llvmpipe through
//! OSMesa evaluating the same equations in GLSL (tools/glref). On pixels both cover, 99.9 % of the
//! float values must agree within 1e-4 and all within 2e-3; coverage may differ only where a
//! pixel centre lies within 1e-3 px of a projected triangle edge.
//!
//! Without OSMesa the test prints why and passes; with `SHADELAB_REQUIRE_GLREF=1` (CI, after
//! `tools/glref/install.sh`) it fails instead. `SHADELAB_GLREF_SEEDS=7,8,9` renders other scenes.

#[path = "glref/compare.rs"]
mod compare;
#[path = "glref/harness.rs"]
mod harness;
#[path = "support/outside_view.rs"]
mod outside_view;
#[path = "glref/scenes.rs"]
mod scenes;

use compare::Figures;
use shadelab_core::{Interpolation, RenderOptions, Shading, render};
use std::io::Write as _;

/// docs/model.md §5: an independent f32 renderer of the same equations agrees to ~1e-4; the
/// residue is f32 rounding in a different evaluation order (llvmpipe's plane equations, pow,
/// normalize), amplified by the specular exponent.
const VALUE_TOL: f32 = 1e-4;
/// Share of values that must be within [`VALUE_TOL`].
const FRACTION_WITHIN: f64 = 0.999;
/// No value on a pixel both cover may differ by more than this: larger differences
/// would mean a different equation, not rounding.
const MAX_TOL: f32 = 2e-3;
/// A coverage mismatch is only allowed for a centre this close (px) to a projected edge: both
/// rasterizers snap to 1/256 px and may choose differently only for centres on an edge.
const EDGE_TOL_PX: f64 = 1e-3;

/// The scenes rendered by default: the first eight seeds, never tuned (seeds 5–364 were also
/// checked once by hand with `SHADELAB_GLREF_SEEDS`, see tools/glref/README.md).
const SEEDS: [u64; 8] = [1, 2, 3, 4, 5, 6, 7, 8];

const MODES: [(Shading, Interpolation); 6] = [
    (Shading::Flat, Interpolation::Perspective),
    (Shading::Flat, Interpolation::Affine),
    (Shading::Gouraud, Interpolation::Perspective),
    (Shading::Gouraud, Interpolation::Affine),
    (Shading::Phong, Interpolation::Perspective),
    (Shading::Phong, Interpolation::Affine),
];

/// Printed outside the test harness's capture so that a skip or the figures are always visible.
fn say(msg: &str) {
    let _ = writeln!(std::io::stderr(), "{msg}");
}

fn skip_or_fail(why: &str) {
    let required = std::env::var("SHADELAB_REQUIRE_GLREF").is_ok_and(|v| !v.is_empty() && v != "0");
    if required {
        panic!("glref: OpenGL reference unavailable but SHADELAB_REQUIRE_GLREF is set: {why}");
    }
    say(&format!(
        "glref: SKIPPED the OpenGL comparison (run tools/glref/install.sh to enable it): {why}"
    ));
}

fn seeds() -> Vec<u64> {
    match std::env::var("SHADELAB_GLREF_SEEDS") {
        Ok(s) if !s.trim().is_empty() => s
            .split(',')
            .map(|t| {
                t.trim().parse().unwrap_or_else(|_| {
                    panic!("SHADELAB_GLREF_SEEDS: expected comma-separated integers, found '{t}'")
                })
            })
            .collect(),
        _ => SEEDS.to_vec(),
    }
}

/// Render `scene` in every mode of [`MODES`] by the core and by GL and compare them, adding the
/// figures to `per_mode` and what fails to `failures`.
fn check_scene(
    exe: &std::path::Path,
    name: &str,
    scene: &shadelab_core::Scene,
    exclude_mesa_unreliable: bool,
    per_mode: &mut [Figures],
    failures: &mut Vec<String>,
) -> Result<(), harness::Unavailable> {
    let dir = exe.parent().expect("harness in a directory");
    for (mi, &(shading, interpolation)) in MODES.iter().enumerate() {
        let opts = RenderOptions {
            shading,
            interpolation,
            ..scenes::OPTIONS
        };
        let label = format!("{name} {shading:?}/{interpolation:?}");
        let out =
            render(scene, &opts).unwrap_or_else(|e| panic!("{label}: core render failed: {e}"));
        let tris = harness::world_triangles_with(scene, &out.instances, opts.flat);
        assert!(
            harness::same_order(&tris, &out.primitives),
            "{label}: the draw list's triangles are not the core's primitive table"
        );
        let list = harness::draw_list(scene, &opts, &tris);
        let file = format!("{}_{shading:?}_{interpolation:?}", name.replace(' ', "_"));
        let gl = harness::run(exe, dir, &file, &list, scene.width, scene.height)?;
        let cam = &scene.camera;
        let clip_from_world =
            cam.clip_from_view(scene.width as f32 / scene.height as f32) * cam.view_from_world();
        let screen = compare::screen_triangles(&tris, clip_from_world, scene.width, scene.height);
        let excluded: Vec<bool> = tris
            .iter()
            .map(|t| {
                exclude_mesa_unreliable
                    && interpolation == Interpolation::Affine
                    && compare::mesa_noperspective_unreliable(
                        t.p.map(|p| clip_from_world * p.extend(1.0)),
                    )
            })
            .collect();
        let f = compare::compare(
            &label,
            &out,
            &gl,
            &screen,
            &excluded,
            VALUE_TOL,
            EDGE_TOL_PX,
        );
        judge(&label, &f, failures);
        per_mode[mi].add(&f);
    }
    Ok(())
}

/// What must hold of one comparison (the module's tolerances); each failure is added to
/// `failures`.
fn judge(label: &str, f: &Figures, failures: &mut Vec<String>) {
    {
        if f.both == 0 {
            failures.push(format!("{label}: no pixel covered by both renderers"));
        }
        if f.fraction_within() < FRACTION_WITHIN {
            failures.push(format!(
                "{label}: {:.5} of values within {VALUE_TOL:e} (need {FRACTION_WITHIN})",
                f.fraction_within()
            ));
        }
        if f.max_abs > MAX_TOL {
            failures.push(format!(
                "{label}: max |core − GL| = {:.3e} at {} (limit {MAX_TOL:e})",
                f.max_abs, f.max_at
            ));
        }
        if f.mismatch_max_dist >= EDGE_TOL_PX {
            failures.push(format!(
                "{label}: coverage differs ({} core-only, {} GL-only) at a centre {:.3e} px \
                 from the nearest edge (limit {EDGE_TOL_PX:e})",
                f.core_only, f.gl_only, f.mismatch_max_dist
            ));
        }
        if f.tri_far > 0 {
            failures.push(format!(
                "{label}: {} pixels show different triangles away from any edge (depth test)",
                f.tri_far
            ));
        }
    }
}

/// Print the figures of every mode and fail with the list of failures, if any.
fn summarise(what: &str, per_mode: &[Figures], failures: &[String]) {
    say(&format!(
        "glref: core vs OpenGL (llvmpipe), {what}, added up per mode:"
    ));
    say(&format!(
        "  {:<20} {:>6} {:>8} {:>12} {:>9} {:>10} {:>9} {:>9} {:>9} {:>8} {:>11} {:>8}",
        "mode",
        "images",
        "pixels",
        "within 1e-4",
        "n > 1e-4",
        "max |d|",
        "cov. diff",
        "tri@edge",
        "tri@isect",
        "tri far",
        "max dist px",
        "excluded"
    ));
    for (f, (s, i)) in per_mode.iter().zip(MODES) {
        say(&format!(
            "  {:<20} {:>6} {:>8} {:>12.6} {:>9} {:>10.3e} {:>9} {:>9} {:>9} {:>8} {:>11.2e} {:>8}",
            format!("{s:?}/{i:?}"),
            f.images,
            f.both,
            f.fraction_within(),
            f.values - f.within,
            f.max_abs,
            f.core_only + f.gl_only,
            f.tri_at_edge,
            f.tri_at_intersection,
            f.tri_far,
            f.mismatch_max_dist,
            f.excluded
        ));
    }
    assert!(
        failures.is_empty(),
        "core and GL disagree:\n{}",
        failures.join("\n")
    );
}

/// Core vs GL on unseen scenes, every shading model and interpolation.
#[test]
fn reference_gl_matches_core_on_unseen_scenes() {
    let exe = match harness::build() {
        Ok(e) => e,
        Err(harness::Unavailable(why)) => return skip_or_fail(&why),
    };
    let mut per_mode: Vec<Figures> = vec![Figures::default(); MODES.len()];
    let mut failures = Vec::new();
    for seed in seeds() {
        let scene = scenes::random_scene(seed);
        say(&format!("glref: seed {seed}: {}", scenes::describe(&scene)));
        let name = format!("seed {seed}");
        if let Err(harness::Unavailable(why)) =
            check_scene(&exe, &name, &scene, false, &mut per_mode, &mut failures)
        {
            return skip_or_fail(&why);
        }
    }
    summarise("all scenes", &per_mode, &failures);
}

/// Fewest pixels of near-clipped triangles each near-cut scene must compare, so that the test
/// cannot pass on the unclipped triangles alone.
const MIN_CUT_PIXELS: usize = 200;

/// Fewest compared pixels, over the near-cut scenes, of triangles with a vertex behind the eye:
/// the case where only GL's screen parameter gives GL's affine values (the earlier rule, weights
/// in space for the new vertices, is off by up to 5e-2 there).
const MIN_BEHIND_PIXELS: usize = 200;

/// Core vs GL where the near plane cuts triangles, including ones with vertices behind the eye:
/// perspective-correct and affine (GL's `noperspective`, whose clip parameter is taken on the
/// screen, docs/model.md §2) interpolation both agree within the same tolerances.
///
/// Under affine interpolation, triangles for which Mesa's clipper divides by a vanishing screen
/// difference are counted, not compared ([`compare::mesa_noperspective_unreliable`]): its
/// screen parameter (draw_pipe_clip.c, `interp`) picks the axis by the endpoints' clip
/// coordinates but divides by their screen difference on it, which is 0 for an edge an earlier
/// cut left on a side plane; llvmpipe then gives NaN (Gouraud) or a constant (Phong) on the
/// triangle. The core takes the better-conditioned axis (`screen_parameter` in
/// crates/shadelab-core/src/raster.rs).
#[test]
fn reference_gl_matches_core_where_the_near_plane_cuts() {
    let exe = match harness::build() {
        Ok(e) => e,
        Err(harness::Unavailable(why)) => return skip_or_fail(&why),
    };
    let mut per_mode: Vec<Figures> = vec![Figures::default(); MODES.len()];
    let mut failures = Vec::new();
    let mut behind_total = 0;
    for (name, scene) in scenes::near_cut_scenes() {
        let out = render(&scene, &scenes::OPTIONS).expect("near-cut scene renders");
        let cam = &scene.camera;
        let clip_from_world =
            cam.clip_from_view(scene.width as f32 / scene.height as f32) * cam.view_from_world();
        let tris = harness::world_triangles(&scene, &out.instances);
        let cut: Vec<bool> = tris
            .iter()
            .map(|t| {
                t.p.iter().any(|&p| {
                    let c = clip_from_world * p.extend(1.0);
                    c.z < -c.w
                })
            })
            .collect();
        // Pixels of cut triangles that the comparison keeps (where Mesa's clipper is reliable).
        let reliable: Vec<bool> = tris
            .iter()
            .map(|t| {
                !compare::mesa_noperspective_unreliable(
                    t.p.map(|p| clip_from_world * p.extend(1.0)),
                )
            })
            .collect();
        let kept = out
            .fb
            .prim
            .iter()
            .filter(|&&p| p != shadelab_core::NO_PRIM && cut[p as usize] && reliable[p as usize])
            .count();
        // ... and of those with a vertex behind the eye (w ≤ 0), where affine interpolation
        // needs the screen parameter of GL's rule rather than any weights of the same point.
        let behind: Vec<bool> = tris
            .iter()
            .map(|t| {
                t.p.iter()
                    .any(|&p| (clip_from_world * p.extend(1.0)).w <= 0.0)
            })
            .collect();
        let kept_behind = out
            .fb
            .prim
            .iter()
            .filter(|&&p| p != shadelab_core::NO_PRIM && behind[p as usize] && reliable[p as usize])
            .count();
        say(&format!(
            "glref: {name}: {} of {} triangles cross the near plane, {} with a vertex behind the \
             eye; {kept} and {kept_behind} of their pixels compared",
            cut.iter().filter(|&&c| c).count(),
            tris.len(),
            behind.iter().filter(|&&c| c).count(),
        ));
        assert!(
            kept >= MIN_CUT_PIXELS,
            "{name}: only {kept} compared pixels of triangles the near plane cuts (need {MIN_CUT_PIXELS})"
        );
        behind_total += kept_behind;
        if let Err(harness::Unavailable(why)) =
            check_scene(&exe, name, &scene, true, &mut per_mode, &mut failures)
        {
            return skip_or_fail(&why);
        }
    }
    assert!(
        behind_total >= MIN_BEHIND_PIXELS,
        "only {behind_total} compared pixels of triangles with a vertex behind the eye \
         (need {MIN_BEHIND_PIXELS})"
    );
    summarise("scenes cut by the near plane", &per_mode, &failures);
}

/// `glref --repeat K` (the timing mode of benches/llvmpipe.rs) reports K frame times and leaves
/// bit for bit the image of a single frame, so the frames it times are the ones the comparison
/// above checks. Nothing is asserted about the times themselves (speed belongs in benches).
#[test]
fn cli_glref_repeat_reports_frames_and_the_same_image() {
    let exe = match harness::build() {
        Ok(e) => e,
        Err(harness::Unavailable(why)) => return skip_or_fail(&why),
    };
    let dir = exe.parent().expect("harness in a directory").to_path_buf();
    let scene = scenes::random_scene(1);
    let opts = scenes::OPTIONS.with_shading(Shading::Phong);
    let out = render(&scene, &opts).expect("core render of seed 1");
    let tris = harness::world_triangles(&scene, &out.instances);
    let list = harness::draw_list(&scene, &opts, &tris);
    let (w, h) = (scene.width, scene.height);
    let single = match harness::run(&exe, &dir, "repeat_single", &list, w, h) {
        Ok(g) => g,
        Err(harness::Unavailable(why)) => return skip_or_fail(&why),
    };
    let (list_path, out_path) = harness::write_list(&dir, "repeat_3", &list);
    let t = match harness::time_frames(&exe, &list_path, &out_path, 3, Some(1)) {
        Ok(t) => t,
        Err(harness::Unavailable(why)) => return skip_or_fail(&why),
    };
    assert!(!t.renderer.is_empty() && !t.version.is_empty(), "{t:?}");
    assert_eq!(t.total_ns, t.frame_ns.iter().sum::<u64>(), "{t:?}");
    assert!(t.cpu_ns > 0, "no CPU time over the timed frames: {t:?}");
    let mut sorted = t.frame_ns.clone();
    sorted.sort_unstable();
    assert_eq!(t.median_ns, sorted[1], "{t:?}");
    let repeated = harness::read_image(&out_path, w, h);
    let bits = |c: &[shadelab_core::glam::Vec3]| -> Vec<[u32; 3]> {
        c.iter().map(|v| v.to_array().map(f32::to_bits)).collect()
    };
    assert!(
        bits(&single.color) == bits(&repeated.color),
        "colours differ after --repeat"
    );
    assert_eq!(
        single.prim, repeated.prim,
        "primitive ids differ after --repeat"
    );
}

/// Point–segment distance: interior projection, endpoints, and a degenerate segment.
#[test]
fn analytic_segment_distance() {
    use shadelab_core::glam::DVec2;
    let (a, b) = (DVec2::new(0.0, 0.0), DVec2::new(4.0, 0.0));
    assert_eq!(compare::segment_distance(DVec2::new(1.0, 3.0), a, b), 3.0);
    assert_eq!(compare::segment_distance(DVec2::new(7.0, 4.0), a, b), 5.0);
    assert_eq!(compare::segment_distance(DVec2::new(-3.0, -4.0), a, b), 5.0);
    assert_eq!(compare::segment_distance(DVec2::new(3.0, 4.0), a, a), 5.0);
}

/// The depth-equality line of two planes z = x and z = 2x − 4 is x = 4; the centre (1, 7) lies 3 px
/// from it.
#[test]
fn analytic_depth_tie_distance() {
    use shadelab_core::glam::{DVec2, DVec3};
    let plane = |k: f64, c: f64| {
        [(0.0, 0.0), (10.0, 0.0), (0.0, 10.0)].map(|(x, y)| DVec3::new(x, y, k * x + c))
    };
    let d = compare::depth_tie_distance(DVec2::new(1.0, 7.0), &plane(1.0, 0.0), &plane(2.0, -4.0));
    assert!((d - 3.0).abs() < 1e-12, "{d}");
    let parallel =
        compare::depth_tie_distance(DVec2::new(1.0, 7.0), &plane(1.0, 0.0), &plane(1.0, 1.0));
    assert!(parallel.is_infinite());
}

/// Fewest pixels whose owner culling must change in each culled render of the open cylinder, so
/// that the comparison cannot pass with culling ignored by both renderers.
const MIN_CULL_CHANGED_PX: usize = 100;

/// Face culling (`Cull`, docs/model.md §2) against GL's `GL_CULL_FACE`: an open cylinder seen
/// into, so that back faces show, rendered with back and with front faces culled. GL gets every
/// triangle and culls by its own window winding; the core's primitive table lacks the culled ones,
/// so its pixels are mapped back to the draw list's triangles before comparing.
#[test]
fn reference_gl_culls_the_faces_the_core_culls() {
    use shadelab_core::Cull;
    use shadelab_core::glam::Vec3;
    let exe = match harness::build() {
        Ok(e) => e,
        Err(harness::Unavailable(why)) => return skip_or_fail(&why),
    };
    let dir = exe.parent().expect("harness in a directory");
    let mesh = shadelab_mesh::generate::generate("cylinder-12")
        .expect("generator")
        .mesh;
    let scene = outside_view::outside_view(mesh, Vec3::new(0.5, 4.0, 2.0));
    let clip_from_world = scene
        .camera
        .clip_from_view(scene.width as f32 / scene.height as f32)
        * scene.camera.view_from_world();
    let mut failures = Vec::new();
    for cull in [Cull::Back, Cull::Front] {
        for shading in [Shading::Gouraud, Shading::Phong] {
            let label = format!("open cylinder {shading:?} cull {cull:?}");
            let opts = RenderOptions {
                shading,
                cull,
                ..scenes::OPTIONS
            };
            let uncut = render(
                &scene,
                &RenderOptions {
                    cull: Cull::None,
                    ..opts
                },
            )
            .expect("render");
            let mut out = render(&scene, &opts).expect("render");
            let tris = harness::world_triangles_with(&scene, &uncut.instances, opts.flat);
            assert!(
                harness::same_order(&tris, &uncut.primitives),
                "{label}: draw list order"
            );
            harness::prims_as_draw_list(&mut out, &tris);
            let changed = out
                .fb
                .prim
                .iter()
                .zip(&uncut.fb.prim)
                .filter(|(a, b)| a != b)
                .count();
            if changed < MIN_CULL_CHANGED_PX {
                failures.push(format!(
                    "{label}: culling changed only {changed} pixels' owner"
                ));
            }
            let list = harness::draw_list(&scene, &opts, &tris);
            let file = format!("cull_{cull:?}_{shading:?}");
            let gl = match harness::run(&exe, dir, &file, &list, scene.width, scene.height) {
                Ok(g) => g,
                Err(harness::Unavailable(why)) => return skip_or_fail(&why),
            };
            let screen =
                compare::screen_triangles(&tris, clip_from_world, scene.width, scene.height);
            let excluded = vec![false; tris.len()];
            let f = compare::compare(
                &label,
                &out,
                &gl,
                &screen,
                &excluded,
                VALUE_TOL,
                EDGE_TOL_PX,
            );
            say(&format!(
                "glref: {label}: {} px both, max |core − GL| {:.2e}, {changed} px changed by culling",
                f.both, f.max_abs
            ));
            judge(&label, &f, &mut failures);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
