//! The committed report tells the truth: every claim on `reports/sample/report.md` is checked
//! against the numbers of `reports/sample/metrics.json` (which CI regenerates), every closed form
//! is shown only inside its conditions (docs/model.md §4), and the advice's predictions are the
//! worst cases their verification renders find.

use serde_json::Value;
use std::path::PathBuf;

fn sample() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reports/sample")
}

fn page() -> String {
    std::fs::read_to_string(sample().join("report.md")).expect("reports/sample/report.md")
}

fn metrics() -> Value {
    let text = std::fs::read_to_string(sample().join("metrics.json")).expect("metrics.json");
    serde_json::from_str(&text).expect("metrics.json parses")
}

/// The text of the section with anchor `id` (up to the next section).
fn section(page: &str, id: &str) -> String {
    let start = page
        .find(&format!("<a id=\"{id}\"></a>"))
        .unwrap_or_else(|| panic!("section {id}"));
    let rest = &page[start + 1..];
    let end = rest.find("<a id=\"").map_or(rest.len(), |e| e + 1);
    page[start..start + end].to_string()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn report_advice_predictions_are_their_own_worst_case_and_failures_are_named() {
    let m = metrics();
    let a = &m["sections"]["advice"]["advice"];
    let text = section(&page(), "advice");
    let n_rec = a["n_recommended"].as_u64().unwrap();
    let r = f(&a["radius_px"]);
    for c in a["criteria"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let checks = c["checks"].as_array().unwrap();
        // Every criterion is rendered at the recommended N, and within its threshold there.
        let at = checks
            .iter()
            .find(|k| k["n"].as_u64() == Some(n_rec))
            .unwrap_or_else(|| panic!("{name} not rendered at N = {n_rec}"));
        assert_eq!(at["within"], true, "{name} at the recommended N: {at}");
        for k in checks {
            let (p, meas) = (f(&k["predicted"]), f(&k["measured"]));
            let agrees = (meas - p).abs() <= 0.1 * p.abs() + 1e-4;
            assert_eq!(k["agrees"].as_bool(), Some(agrees), "{name}: {k}");
            // A failed check is named in the prose.
            if !agrees {
                assert!(
                    text.contains(&format!("{name} at N = {}", k["n"])),
                    "{name}: {k}"
                );
            }
            let n = k["n"].as_u64().unwrap() as f64;
            match name {
                // The worst view: about twice the sagitta seen along the axis.
                "silhouette" if n >= 8.0 => {
                    let axial = r * (1.0 - (std::f64::consts::PI / n).cos());
                    assert!(meas > 1.9 * axial, "{k} vs axial {axial}");
                }
                // The worst placement loses more than the edge midpoint's 1 − cos^n(2π/N).
                "highlight" => {
                    let sh = f(&a["request"]["shininess"]);
                    let midpoint = 1.0 - (2.0 * std::f64::consts::PI / n).cos().powf(sh);
                    assert!(meas > 1.5 * midpoint, "{k} vs midpoint {midpoint}");
                }
                _ => {}
            }
        }
    }
    assert_eq!(a["verified"], true);
    if a["disagreements"].as_array().unwrap().is_empty() {
        assert!(text.contains("Every measurement agrees with its prediction."));
    }
    // The renders the prose lists are the renders in the table.
    let mut ns: Vec<u64> = a["criteria"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|c| c["checks"].as_array().unwrap().iter())
        .map(|k| k["n"].as_u64().unwrap())
        .collect();
    ns.sort_unstable();
    ns.dedup();
    let listed = ns
        .iter()
        .map(|n| n.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    assert!(text.contains(&format!("here at N = {listed}.")), "{listed}");
}

#[test]
fn report_mach_bands_measure_the_mach_sign_on_interior_edges() {
    let m = metrics();
    let mb = &m["sections"]["mach-bands"];
    let text = section(&page(), "mach-bands");
    assert!(
        !text.contains("max perceived band"),
        "the old measure is gone"
    );
    // Flat shading: a step's bright and dark bands are equal by the kernel's symmetry, and
    // smaller than the largest |perceived − actual| at the edge (the centre's blur, of the
    // opposite sign, which the old measure reported).
    let fi = &mb["flat"]["interior"];
    let (over, under) = (
        f(&fi["perceived_overshoot_max"]),
        f(&fi["perceived_undershoot_max"]),
    );
    assert!(over > 0.0 && (over - under).abs() <= 1e-3 * over, "{fi}");
    assert!(
        over < 0.09,
        "the blur next to the edge is not a band: {over}"
    );
    // Interior edges exclude some crossings (those the surround sees the outline from).
    for s in ["flat", "gouraud", "phong"] {
        let all = mb[s]["counts"]["crossings"].as_u64().unwrap();
        let inner = mb[s]["interior"]["crossings"].as_u64().unwrap();
        assert!(inner > 0 && inner < all, "{s}: {inner} of {all}");
    }
    // The comparison the prose makes is the one the numbers make.
    let g = f(&mb["gouraud"]["interior"]["perceived_band_max"]);
    let p = f(&mb["phong"]["interior"]["perceived_band_max"]);
    if g > p {
        assert!(text.contains("Gouraud's band is"), "{g} vs {p}");
    } else {
        assert!(
            text.contains("Phong's band is not smaller here"),
            "{g} vs {p}"
        );
    }
    assert!(text.contains("terminator"), "the terminator is explained");
}

#[test]
fn report_t_vertex_phong_claim_states_its_condition() {
    let text = section(&page(), "shared-vertices");
    assert!(!text.contains("which are the same on both sides."));
    assert!(text.contains("only because the patch is flat"));
}

#[test]
fn report_cube_corner_shows_the_f32_floor_as_such_and_weights_that_differ() {
    let m = metrics();
    let corner = m["sections"]["normals"]["cube_corner"].as_object().unwrap();
    let text = section(&page(), "normals");
    assert!(
        !text.contains("0.01978"),
        "acos(1 − 2⁻²⁴) reported as an error"
    );
    let angle = |w: &str| f(&corner[w]["angle_deg"]);
    // Angle weights give the diagonal; uniform weights do not at this corner.
    assert!(angle("angle") < 1e-4 && corner["angle"]["below_f32_resolution"] == true);
    assert!(
        angle("uniform") > 1.0,
        "the corner shown must tell the schemes apart"
    );
    for (w, v) in corner {
        let below = v["below_f32_resolution"].as_bool().unwrap();
        assert_eq!(below, f(&v["angle_deg"]) < 1e-4, "{w}");
    }
    assert!(text.contains("below f32 resolution"));
}

#[test]
fn report_bracketed_closed_forms_are_inside_their_conditions() {
    let page = page();
    let text = section(&page, "every-analyzer");
    let mut rows = 0;
    for line in text
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| mesh"))
    {
        let cells: Vec<&str> = line.split(" | ").collect();
        if cells.len() < 9 {
            continue;
        }
        rows += 1;
        // Highlight and silhouette: a number in brackets is a closed form inside its
        // conditions, so it matches its measurement.
        for cell in [cells[3], cells[4]] {
            if let Some((a, b)) = cell.split_once(" (") {
                let (a, b): (f64, f64) = (
                    a.trim().parse().unwrap(),
                    b.trim_end_matches(')').parse().unwrap(),
                );
                assert!((a - b).abs() <= 1e-3 * b.abs() + 1e-6, "{line}: {cell}");
            }
        }
        // The affine bound is an upper bound.
        if let Some((a, b)) = cells[5].split_once(" (") {
            let (a, b): (f64, f64) = (
                a.trim().parse().unwrap(),
                b.trim_end_matches(')').parse().unwrap(),
            );
            assert!(a <= b * (1.0 + 1e-6), "{line}");
        }
    }
    assert!(rows >= 5, "{rows} fixture rows");
    for mesh in ["torus-32x16", "cylinder-12"] {
        assert!(
            text.contains(&format!("{mesh}: silhouette closed form not shown")),
            "{mesh}"
        );
    }
    // Each note names its mesh and its analyzer once ("cube: highlights: …", never
    // "highlights: highlights: …").
    for line in text.lines().filter(|l| l.starts_with("- ")) {
        let parts: Vec<&str> = line[2..].splitn(4, ": ").collect();
        assert!(
            parts.len() < 3 || parts[1] != parts[2],
            "a note repeats its analyzer's name: {line}"
        );
    }
}

#[test]
fn report_cube_is_shown_with_its_true_normals_and_the_blob_as_the_bad_example() {
    let m = metrics();
    let page = page();
    let shading = section(&page, "shading");
    assert!(
        shading.contains("### cube (24 vertices"),
        "split normals: 4 per face"
    );
    // Flat is the cube's true shading: Phong of the split-normal cube equals it.
    let cube = &m["sections"]["shading"]["cube"];
    assert_eq!(f(&cube["flat"]["flip_mean_vs_phong"]), 0.0);
    let normals = section(&page, "normals");
    assert!(normals.contains("normals/cube-shared-phong.png"));
    assert!(normals.contains("The cube with shared corner normals"));
}

#[test]
fn report_normal_matrix_is_wrong_without_the_inverse_transpose_and_right_with_it() {
    let m = metrics();
    let nm = &m["sections"]["normal-matrix"];
    assert_eq!(nm["scale"], serde_json::json!([4.0, 1.0, 1.0]));
    assert!(f(&nm["wrong_normals_deg"]["mean"]) > 10.0, "{nm}");
    assert!(f(&nm["right_normals_deg"]["max"]) < 1e-3, "{nm}");
    // The renderer's own normal matrix shades like the right normals.
    assert!(f(&nm["max_luminance_diff_graph"]) <= 1e-3, "{nm}");
    assert!(f(&nm["max_luminance_diff_wrong"]) > 0.1, "{nm}");
    assert!(section(&page(), "normal-matrix").contains("scale (4,1,1)"));
}

#[test]
fn report_cost_counts_one_evaluation_per_face_vertex_and_covered_pixel() {
    let m = metrics();
    let cost = m["sections"]["cost"].as_object().unwrap();
    let shading = &m["sections"]["shading"];
    assert!(cost.len() >= 5);
    for (mesh, c) in cost {
        let e = &c["model_evaluations"];
        assert_eq!(e["flat"], c["faces"], "{mesh}");
        assert_eq!(e["gouraud"], c["vertices"], "{mesh}");
        // Phong evaluates at every covered pixel: the overview's coverage of the same render.
        assert_eq!(
            e["phong"], shading[mesh]["phong"]["covered_pixels"],
            "{mesh}"
        );
        assert!(e["phong"].as_u64() > e["flat"].as_u64(), "{mesh}");
    }
    assert!(section(&page(), "cost").contains("cargo bench -p shadelab-core --bench frame"));
}

#[test]
fn report_charts_are_shown_as_vectors_with_real_decimal_points() {
    let page = page();
    // Every chart on the page is shown as its SVG (the PNG copy is linked): text stays text.
    // An image shown as PNG has no vector version (renders and heat maps).
    let images: Vec<&str> = page
        .split("![")
        .skip(1)
        .filter_map(|s| s.split_once("](").and_then(|(_, r)| r.split(')').next()))
        .collect();
    assert!(images.iter().any(|p| p.ends_with(".svg")));
    for p in &images {
        if let Some(stem) = p.strip_suffix(".png") {
            assert!(
                !sample().join(format!("{stem}.svg")).exists(),
                "{p} is shown as PNG though its SVG exists"
            );
        }
    }
    let svg = std::fs::read_to_string(sample().join("highlights/plots/loss-vs-n.svg")).unwrap();
    assert!(
        svg.contains(">\n0.1\n<"),
        "a tick label with a decimal point"
    );
    assert!(!svg.contains("10.0\n"), "no trailing zeros on N");
    // One legend entry per shininess, ticks at the N of the sweep.
    for n in ["n = 10", "n = 200"] {
        assert!(svg.contains(n), "{n}");
    }
    for tick in ["8", "12", "128"] {
        assert!(svg.contains(&format!(">\n{tick}\n<")), "tick {tick}");
    }
}
