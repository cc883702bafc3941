//! The jumps predicted from the mesh, the view and the model, without the image
//! (docs/model.md §4.1): on each side of a crossing the side's primitive's interpolant is
//! evaluated exactly at screen points on the scanline — its weights from the vertices' unsnapped
//! window coordinates (perspective-correct with 1/w, or affine, as the options say), the
//! interpolated quantity (Gouraud's vertex colours, or Phong's position and normal, shaded by
//! the core's `vertex::shade_seen`; flat: the primitive's colour; the scalar attribute), then
//! its luminance — and the side's slope is the derivative of that exact function at the
//! crossing, by a Richardson-extrapolated central difference (the function extends smoothly
//! past its triangle's edge).
//!
//! Invariant: nothing here reads a pixel of the render; only its primitive table (which face,
//! which corners) and the scene.

use glam::{DMat4, DVec2, DVec3, DVec4, Vec3};
use shadelab_core::buffers::luminance;
use shadelab_core::vertex::VertexStage;
use shadelab_core::{Interpolation, Primitive, RenderOptions, Scene, Shading};

use crate::Signal;
use std::cell::OnceCell;

/// Step of the central difference, pixels. Phong's shading runs in f32 (relative rounding
/// ~6e-8), so a difference over ±h carries ~6e-8 / h of rounding: at h = 1/4 px that is ~2.5e-7
/// per pixel, 40× below the 1e-5 floor of the accuracy required of the measurement; the
/// truncation error of the Richardson combination of steps h and h/2 is O(h⁴ f⁽⁵⁾), far smaller
/// for profiles that bend over many pixels.
const DIFF_STEP_PX: f64 = 0.25;

/// One corner of a primitive, as the interpolation sees it.
#[derive(Clone, Copy, Debug)]
struct Corner {
    /// Unsnapped window position (pixels).
    screen: DVec2,
    /// Clip-space w (1 for an orthographic camera).
    w: f64,
    /// World position.
    world: DVec3,
    /// Unit world normal.
    normal: DVec3,
    /// Gouraud's vertex colour.
    gouraud: DVec3,
    /// Scalar attribute (NaN when the mesh has none).
    scalar: f64,
}

/// A primitive's corners and the doubled signed area of their screen triangle (nonzero and
/// finite: a primitive without such an area has no interpolant to evaluate).
#[derive(Clone, Copy, Debug)]
struct Corners {
    c: [Corner; 3],
    area: f64,
}

/// `(b − a) ⊥· (p − a)`: the edge function of screen points.
#[inline]
fn edge(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    (b - a).perp_dot(p - a)
}

/// Evaluates the interpolants of a render's primitives.
pub struct Predictor<'a> {
    scene: &'a Scene,
    options: &'a RenderOptions,
    primitives: &'a [Primitive],
    stages: Vec<VertexStage<'a>>,
    clip: DMat4,
    /// Each primitive's corners and screen area, made at its first use (a primitive borders
    /// many crossings).
    corners: Vec<OnceCell<Option<Corners>>>,
}

impl<'a> Predictor<'a> {
    /// A predictor for the render of `scene` with `options` whose primitive table is
    /// `primitives` over `instances`.
    pub fn new(
        scene: &'a Scene,
        options: &'a RenderOptions,
        instances: &'a [shadelab_core::Instance],
        primitives: &'a [Primitive],
    ) -> Self {
        let stages = instances
            .iter()
            .map(|i| VertexStage::new(scene, i, options.clamp_vertex_colors))
            .collect();
        let clip = scene
            .camera
            .clip_from_world(scene.width, scene.height)
            .as_dmat4();
        Self {
            scene,
            options,
            primitives,
            stages,
            clip,
            corners: (0..primitives.len()).map(|_| OnceCell::new()).collect(),
        }
    }

    /// Primitive `prim`'s corners and area ([`Self::make_corners`], once); `None` for a
    /// scanline polygon, a corner behind the eye, or a zero or non-finite area.
    fn corners(&self, prim: u32) -> Option<&Corners> {
        self.corners[prim as usize]
            .get_or_init(|| {
                let c = self.make_corners(prim)?;
                let area = edge(c[0].screen, c[1].screen, c[2].screen);
                (area != 0.0 && area.is_finite()).then_some(Corners { c, area })
            })
            .as_ref()
    }

    fn make_corners(&self, prim: u32) -> Option<[Corner; 3]> {
        let q = &self.primitives[prim as usize];
        if q.polygon {
            return None;
        }
        let st = &self.stages[q.instance as usize];
        let (wd, ht) = (self.scene.width as f64, self.scene.height as f64);
        let mut out = [None; 3];
        for (o, &v) in out.iter_mut().zip(&q.corners) {
            let p = st.world(v);
            let c: DVec4 = self.clip * p.as_dvec3().extend(1.0);
            if c.w <= 0.0 {
                return None;
            }
            let screen = DVec2::new((c.x / c.w + 1.0) * 0.5 * wd, (1.0 - c.y / c.w) * 0.5 * ht);
            let scalar = st
                .mesh
                .scalars
                .get(v as usize)
                .map_or(f64::NAN, |&s| s as f64);
            *o = Some(Corner {
                screen,
                w: c.w,
                world: p.as_dvec3(),
                normal: st.normal(v).as_dvec3(),
                gouraud: if self.options.shading == Shading::Gouraud {
                    st.gouraud(v).as_dvec3()
                } else {
                    DVec3::ZERO
                },
                scalar,
            });
        }
        Some(out.map(|c| c.expect("filled")))
    }

    /// The value of primitive `prim`'s interpolant at screen point `s`, for `signal`.
    fn value(&self, prim: u32, corners: &Corners, s: DVec2, signal: Signal) -> Option<f64> {
        let q = &self.primitives[prim as usize];
        let Corners { c, area } = corners;
        let area = *area;
        let b = [
            edge(c[1].screen, c[2].screen, s) / area,
            edge(c[2].screen, c[0].screen, s) / area,
            edge(c[0].screen, c[1].screen, s) / area,
        ];
        let lam = match self.options.interpolation {
            Interpolation::Affine => b,
            Interpolation::Perspective => {
                let r = [b[0] / c[0].w, b[1] / c[1].w, b[2] / c[2].w];
                let sum = r[0] + r[1] + r[2];
                [r[0] / sum, r[1] / sum, r[2] / sum]
            }
        };
        let mix3 = |f: fn(&Corner) -> DVec3| {
            c.iter()
                .zip(lam)
                .fold(DVec3::ZERO, |acc, (k, l)| acc + f(k) * l)
        };
        let v = match signal {
            Signal::Scalar => c.iter().zip(lam).map(|(k, l)| k.scalar * l).sum(),
            Signal::Luminance => {
                let colour: Vec3 = match self.options.shading {
                    Shading::Flat => q.flat_color,
                    Shading::Gouraud => mix3(|k| k.gouraud).as_vec3(),
                    Shading::Phong => {
                        let p = mix3(|k| k.world);
                        let n = mix3(|k| k.normal);
                        // The renderer's fallback for a normal too short to normalise.
                        let n = if n.length_squared() > 1e-30 {
                            n.normalize().as_vec3()
                        } else {
                            q.facet_normal
                        };
                        self.stages[q.instance as usize].shade(p.as_vec3(), n)
                    }
                };
                luminance(colour) as f64
            }
        };
        v.is_finite().then_some(v)
    }

    /// Value and derivative along `dir` (a unit screen vector) of primitive `prim`'s interpolant
    /// at screen point `s`; `None` for a scanline polygon, a corner behind the eye or a
    /// degenerate primitive.
    pub fn value_and_slope(
        &self,
        prim: u32,
        s: DVec2,
        dir: DVec2,
        signal: Signal,
    ) -> Option<(f64, f64)> {
        let c = self.corners(prim)?;
        let f = |t: f64| self.value(prim, c, s + dir * t, signal);
        let v = f(0.0)?;
        let d = |h: f64| Some((f(h)? - f(-h)?) / (2.0 * h));
        let (d1, d2) = (d(DIFF_STEP_PX)?, d(0.5 * DIFF_STEP_PX)?);
        Some((v, (4.0 * d2 - d1) / 3.0))
    }
}
