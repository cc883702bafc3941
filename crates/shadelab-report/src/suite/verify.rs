//! Verification (shadelab-verify, docs/model.md §6): a render made deliberately wrong by
//! shadelab itself under one named convention (Phong shading whose interpolated normals are not
//! renormalised) is verified against the scene and diagnosed; the correct render of the same
//! scene is verified too. Invariant: files go under `verify/` only, and every claim the text
//! makes is computed from the numbers it shows ([`Study`]).

use super::common::{scene_with, view_for};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Figure, Section, Table, num};
use anyhow::{Context, Result};
use serde_json::json;
use shadelab_core::{PhongNormals, RenderOptions, Scene, Shading};
use shadelab_verify::diagnose::MIN_SHARE;
use shadelab_verify::{
    Diagnosis, Encoding, Image, Precision, Variation, Verdict, diagnose, verify,
};

/// The generator shown: coarse enough that interpolated normals are visibly shorter than 1.
const MESH: &str = "uv-sphere-16x8";

/// The convention the wrong render follows, and the variation the diagnosis should name.
const INTRODUCED: Variation = Variation::UnnormalizedNormals;

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "verify".into(),
        label: "verification".into(),
        run: Box::new(run),
    }
}

/// What the section measures: the scene, both renders as 8-bit PNGs, their verdicts and the
/// wrong one's diagnosis.
struct Study {
    scene: Scene,
    options: RenderOptions,
    wrong_options: RenderOptions,
    correct: (Image, Verdict),
    wrong: (Image, Verdict),
    diagnosis: Diagnosis,
}

/// Render the scene correctly and under [`INTRODUCED`] (as linear 8-bit PNGs, the report's own
/// encoding), verify both and diagnose the wrong one.
fn study(size: u32) -> Result<Study> {
    let g = shadelab_mesh::generate::generate(MESH)?;
    let v = view_for(MESH, size);
    let scene = scene_with(&g.mesh, &v)?;
    let options = RenderOptions {
        shading: Shading::Phong,
        threads: 1,
        ..v.render_options()
    };
    let wrong_options = RenderOptions {
        phong_normals: PhongNormals::Unnormalized,
        ..options
    };
    let p = Precision::default();
    let image = |o: &RenderOptions| -> Result<Image> {
        let out = shadelab_core::render(&scene, o).context("rendering")?;
        Ok(Image::from_colors(
            scene.width,
            scene.height,
            &out.fb.color,
            Some(Encoding::Linear),
        ))
    };
    let judge = |img: Image| -> Result<(Image, Verdict)> {
        let (_, verdict) = verify(&scene, &options, &img, &p).context("verifying")?;
        Ok((img, verdict))
    };
    let correct = judge(image(&options)?)?;
    let wrong = judge(image(&wrong_options)?)?;
    let diagnosis = diagnose(&scene, &options, &wrong.0, &p, &wrong.1).context("diagnosing")?;
    Ok(Study {
        scene,
        options,
        wrong_options,
        correct,
        wrong,
        diagnosis,
    })
}

impl Study {
    /// The best explanation's share, and whether it is the variation introduced alone.
    fn named(&self) -> (f64, bool) {
        match &self.diagnosis.best {
            Some(b) => (b.share, b.variations == [INTRODUCED]),
            None => (0.0, false),
        }
    }

    /// The runner-up's share (the best explanation other than the one named).
    fn runner_up(&self) -> f64 {
        let best = self.diagnosis.best.as_ref().map(|b| b.name.as_str());
        self.diagnosis
            .tried
            .iter()
            .filter(|t| Some(t.name.as_str()) != best)
            .map(|t| t.share)
            .fold(0.0, f64::max)
    }

    /// The paragraph of findings, every clause decided by the numbers.
    fn findings(&self) -> String {
        let n = self.scene.width as u64 * self.scene.height as u64;
        let c = &self.correct.1;
        let w = &self.wrong.1;
        let correct = if c.correct() {
            format!(
                "The correct render passes: 0 of its {n} pixels lie outside the allowed values."
            )
        } else {
            format!(
                "The correct render fails on {} of its {n} pixels (worst {} steps).",
                c.failing,
                num(c.max_excess_steps as f64)
            )
        };
        let wrong = if w.correct() {
            "The render with unnormalised normals passes: the verifier does not see the change."
                .to_string()
        } else {
            format!(
                "The render with unnormalised normals fails on {} pixels (worst {} steps \
                 beyond the allowed values).",
                w.failing,
                num(w.max_excess_steps as f64)
            )
        };
        let (share, right) = self.named();
        let diagnosis = match (&self.diagnosis.best, right) {
            (Some(b), true) => format!(
                "The diagnosis names the convention introduced, {}, which explains {} % of the \
                 failing pixels (the runner-up {} %).",
                b.name,
                num(100.0 * share),
                num(100.0 * self.runner_up())
            ),
            (Some(b), false) => format!(
                "The diagnosis names {}, not the convention introduced ({}), explaining {} %.",
                b.name,
                INTRODUCED.name(&self.scene, &self.options),
                num(100.0 * share)
            ),
            (None, _) => "The diagnosis finds no named variation that explains the failing \
                          pixels."
                .to_string(),
        };
        format!("{correct} {wrong} {diagnosis}")
    }
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let size = ctx.settings.size;
    let mut sec = Section::new("verify", "Verifying someone else's render");
    sec.para(
        "`shadelab verify IMAGE --scene SCENE.toml` answers two questions about an image that \
         another renderer made of a scene: is it a correct rendering of the scene under the \
         model, and if not, which convention did that renderer follow instead (docs/model.md \
         §6). A pixel is correct when its value lies within the values a conforming renderer \
         may give it: any primitive whose edge passes within 1/64 px of the pixel centre may \
         own it, positions may be off by 1/64 px, the renderer's own lighting arithmetic may \
         be off by 1.25 steps of 255, and the format's quantisation is allowed for. A failing \
         image is verified again under each named variation of the conventions; the one that \
         makes the failing pixels pass is named, with the share of them it explains.",
    );
    sec.para(
        "Here the 'other renderer' is shadelab itself, made wrong on purpose: Phong shading of \
         a coarse sphere with the interpolated normal used as it is, not renormalised (a \
         shader without `normalize`; render option `--phong-normals unnormalized`). Between \
         vertex normals 22.5° apart the interpolated normal is shorter than 1, so the faces' \
         middles come out darker and highlights dimmer.",
    );
    let s = study(size)?;
    let dir = "verify";
    let mut figs = Vec::new();
    for (name, o, caption) in [
        ("correct", &s.options, "correct render (Phong)"),
        (
            "unnormalized",
            &s.wrong_options,
            "wrong render: normals not renormalised",
        ),
    ] {
        let out = ctx.render(&s.scene, o)?;
        figs.push(ctx.write_render(&format!("{dir}/{name}.png"), &out.fb, caption)?);
    }
    let map_rel = format!("{dir}/error-map.png");
    crate::compare::write_flip_png(
        &ctx.path(&map_rel),
        s.wrong.1.width,
        s.wrong.1.height,
        &s.wrong.1.error_map(),
    )?;
    figs.push(Figure::new(
        map_rel,
        format!(
            "error map of the wrong render: black passes; failing pixels from dark red (a \
             fraction of a step over) to yellow ({} steps or more)",
            shadelab_verify::ERROR_MAP_FULL_SCALE_STEPS
        ),
    ));
    sec.push(Block::Figures(figs));
    let mut table = Table::new([
        "image",
        "failing pixels",
        "worst (steps)",
        "diagnosis",
        "share explained",
        "runner-up",
    ]);
    let (share, _) = s.named();
    let best = s.diagnosis.best.as_ref().map_or("-", |b| b.name.as_str());
    for (name, verdict, diag) in [
        ("correct render", &s.correct.1, None),
        ("normals not renormalised", &s.wrong.1, Some(best)),
    ] {
        table.row([
            name.to_string(),
            verdict.failing.to_string(),
            num(verdict.max_excess_steps as f64),
            diag.unwrap_or("correct").to_string(),
            diag.map_or("-".into(), |_| num(share)),
            diag.map_or("-".into(), |_| num(s.runner_up())),
        ]);
    }
    sec.push(Block::Table(table));
    sec.push(Block::Para(s.findings()));
    sec.push(Block::Para(format!(
        "The diagnosis says: “{}” (a variation is named when it explains at least {} % of the \
         failing pixels).",
        s.diagnosis.sentence,
        num(100.0 * MIN_SHARE)
    )));
    let metrics = json!({
        "mesh": MESH,
        "size": size,
        "introduced": INTRODUCED,
        "correct": {
            "failing": s.correct.1.failing,
            "max_excess_steps": s.correct.1.max_excess_steps,
        },
        "wrong": {
            "failing": s.wrong.1.failing,
            "max_excess_steps": s.wrong.1.max_excess_steps,
        },
        "diagnosis": {
            "verdict": s.diagnosis.verdict,
            "best": s.diagnosis.best.as_ref().map(|b| &b.variations),
            "name": s.diagnosis.best.as_ref().map(|b| &b.name),
            "share": share,
            "runner_up": s.runner_up(),
        },
    });
    Ok(SectionOut {
        section: sec,
        metrics,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The section's claims hold for its numbers: the correct render passes with no failing
    /// pixel, the wrong one fails, and the diagnosis names the variation introduced alone, with
    /// at least the share the diagnosis requires and a clear lead over the runner-up; and the
    /// findings paragraph states exactly those numbers.
    #[test]
    fn claims_agree_with_the_numbers() {
        let s = study(128).expect("study");
        assert_eq!(s.correct.1.failing, 0, "the correct render fails");
        assert!(s.wrong.1.failing > 0, "the wrong render passes");
        let (share, right) = s.named();
        assert!(right, "diagnosed as {:?}", s.diagnosis.best);
        assert!(share >= MIN_SHARE, "share {share}");
        // The lead the Mesa tests require of a diagnosis (tests/verify.rs).
        assert!(share - s.runner_up() >= 0.3, "runner-up {}", s.runner_up());
        let text = s.findings();
        assert!(text.starts_with("The correct render passes"), "{text}");
        assert!(
            text.contains(&format!("fails on {} pixels", s.wrong.1.failing)),
            "{text}"
        );
        assert!(
            text.contains(&format!(
                "names the convention introduced, {}, which explains {} %",
                INTRODUCED.name(&s.scene, &s.options),
                num(100.0 * share)
            )),
            "{text}"
        );
    }
}
