//! Advice for the other generator families: icosphere (subdivisions K), cylinder and cone seen
//! from the side (facets N), torus (segments S around the axis × rings R around the tube). Each
//! criterion is a worst case in closed form (docs/model.md §4.8), verified by rendering at the
//! needed count, the next coarser and finer ones and the recommended tessellation, as the UV
//! sphere's are. With s the pixels per unit of length (`--size` over the surface's diameter:
//! the sphere's, the cylinder's and the cone base's, the torus's outer one) and a the torus's
//! tube radius ([`TORUS_MINOR_RADIUS`]):
//!
//! - **silhouette**:
//!   - icosphere: `s (1 − d_K)`, d_K = 1/√(1 + (3 − √5)²/4^K) the distance of the nearest face
//!     plane ([`icosphere_nearest_cos`]): the face around the centre of an icosahedron face, whose
//!     angular circumradius δ halves its tangent at each subdivision (tan δ_0 = 3 − √5). Worst over
//!     every view, as for the UV sphere; verified from the view in that face's plane and from
//!     [`FAMILY_SPREAD_VIEWS`] spread views.
//!   - cylinder and cone from the side: `s (1 − cos(π/N))`, reached when a facet faces sideways
//!     (the outline's support there is cos(π/N)); for the cone the base corner is the farthest
//!     point (its distance to the mesh's corner beats the one to the slanted side). Verified from
//!     that view and from the [`equator::TURNS`] of a facet.
//!   - torus from above (S): `s (1 + a)(1 − cos(π/S))`, the outer circle's sagitta (R even: the
//!     inner circle's is smaller); from the side in the plane of a segment ring (R):
//!     `s a (1 − cos(π/R))`, the tube's R-gon.
//! - **highlight** (light at the viewer, specular only, orthographic): `1 − cos^n(2δ)` with δ
//!   the angle from the mirror normal to the nearest vertex normal where it is largest:
//!   icosphere δ = acos d_K (the nearest face's circumcentre); cylinder δ = π/N (a facet's
//!   middle); cone: on the base edge of a facet, where the vertex normals s_j and the facet's apex
//!   normal s_m are equally far ([`cone_worst_delta`]); torus: δ = acos d with
//!   d = cos(π/S)/√(1 + cos²(π/S) tan²(π/R)), the normals of an outer-equator quad being those of
//!   a UV sphere's equator quad ([`torus_highlight_cos`]; advised with S = R).
//! - **mach_band**: the band Gouraud's slope and value jumps add to the smooth surface's along
//!   the centre row, relative to the intensity ([`row`]), below the Weber fraction; predicted
//!   from the mesh, measured on the rendered row, worst over the views (icosphere:
//!   [`FAMILY_SPREAD_VIEWS`] directions; cylinder, cone and the torus's S row: side views turned
//!   by [`equator::TURNS`] of a segment; the torus's R row: the view from above, along the
//!   segment rings at φ = 0 and π).
//!
//! The torus's S and R are even (a vertex ring on the tube's inner equator and a segment ring
//! opposite every segment ring, so that both views above see what their closed forms assume).

use super::{
    Check, Criterion, MAX_N, Request, WEBER_FRACTION, equator, phong_peak_point, row, side, up_for,
    verdict, worst,
};
use anyhow::{Context, Result};
use glam::{DVec3, Vec3};
use serde::Serialize;
use shadelab_core::{
    Camera, Light, Lighting, Material, Mesh, Projection, RenderOptions, Scene, Shading, Specular,
    render,
};
use shadelab_mesh::generate::{self, Generated, TORUS_MINOR_RADIUS};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Largest icosphere subdivision advised (`icosphere-7`: 327 680 triangles).
pub const MAX_K: u32 = 7;

/// Views spread over the sphere from which an icosphere's silhouette and Mach band are also
/// measured (fewer than the UV sphere's: each analyzer call is a full render).
pub const FAMILY_SPREAD_VIEWS: usize = 4;

/// Largest half-width in pixels of the disc a highlight check frames: its scale is at most this
/// over the family's extent (the loss is a ratio of intensities, independent of the scale).
pub const HIGHLIGHT_MAX_SCALE: f64 = 200.0;

/// Smallest width in pixels of a cone facet's base edge at which its highlight is verified. The
/// Gouraud peak is the ridge along the facet's slanted edge from base vertex 0 to the apex (both
/// ends equally bright), which in the check's view (up = +y) runs within about a degree of
/// vertical at N = 100 (less at larger N) and crosses less than a pixel's width of the image:
/// its nearest covered pixel centre can lie half a pixel off it, where Gouraud has fallen by a
/// large part of its drop across a narrow facet. At `--size 96` (48 px per unit) cone-100's facets are 3.0 px wide and the check
/// measured 0.02384 against the predicted 0.01256 (cone-114, 2.6 px: 0.01848 against 0.00967;
/// cone-57, 5.3 px: 0.03864 against 0.03816); at 128 px per unit cone-200's, 4.0 px wide, measured
/// 0.00317 against 0.00315. The loss does not depend on the scale, so narrower facets are rendered
/// larger (up to [`HIGHLIGHT_MAX_SCALE`]).
pub const CONE_HIGHLIGHT_FACET_PX: f64 = 4.0;

/// The families `advise` covers besides the UV sphere.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// `icosphere-K`.
    Icosphere,
    /// `cylinder-N` (uncapped), seen from the side.
    Cylinder,
    /// `cone-N` (uncapped), seen from the side.
    Cone,
    /// `torus-SxR`.
    Torus,
}

impl Family {
    /// The family named `name` (`icosphere`, `cylinder`, `cone`, `torus`).
    pub fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "icosphere" => Self::Icosphere,
            "cylinder" => Self::Cylinder,
            "cone" => Self::Cone,
            "torus" => Self::Torus,
            _ => return None,
        })
    }

    /// The family's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Icosphere => "icosphere",
            Self::Cylinder => "cylinder",
            Self::Cone => "cone",
            Self::Torus => "torus",
        }
    }

    /// Half the diameter `--size` measures, in the mesh's units.
    pub fn extent(self) -> f64 {
        match self {
            Self::Torus => 1.0 + TORUS_MINOR_RADIUS as f64,
            _ => 1.0,
        }
    }
}

/// A tessellation of a family: one count, or the torus's two.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tess {
    /// The family.
    pub family: Family,
    /// K, N or S.
    pub a: u32,
    /// R (torus), else 0.
    pub b: u32,
}

impl Tess {
    /// The generator name.
    pub fn name(&self) -> String {
        match self.family {
            Family::Icosphere => format!("icosphere-{}", self.a),
            Family::Cylinder => format!("cylinder-{}", self.a),
            Family::Cone => format!("cone-{}", self.a),
            Family::Torus => format!("torus-{}x{}", self.a, self.b),
        }
    }

    fn build(&self) -> Result<Generated> {
        generate::generate(&self.name()).map_err(|e| anyhow::anyhow!("{e}"))
    }
}

/// d_K of `icosphere-K`: the distance from the centre of the plane of its face around the centre
/// of an icosahedron face, 1/√(1 + (3 − √5)²/4^K). The face's three corners are at one angular
/// distance δ from that centre, 120° apart; the normalised midpoint of two of them is at
/// tan δ' = tan δ cos 60°, and the middle face of the next level has those midpoints as corners,
/// so tan δ_K = tan δ_0 / 2^K, with tan δ_0 = 3 − √5 for the icosahedron (face circumradius
/// a/√3 over the inradius, edge a, unit circumradius). The tests check that this face is the
/// mesh's nearest face plane at every K advised.
pub fn icosphere_nearest_cos(k: u32) -> f64 {
    let t = (3.0 - 5f64.sqrt()) / 2f64.powi(k as i32);
    1.0 / (1.0 + t * t).sqrt()
}

/// d of the torus highlight: the distance from the origin of the plane through the four vertex
/// normals of an outer-equator quad (longitudes ±π/S, tube angles 0 and 2π/R): the UV sphere's
/// equator-quad form (`worst`) with Δθ = 2π/S and Δφ = 2π/R.
pub fn torus_highlight_cos(s: u32, r: u32) -> f64 {
    let c = (PI / s as f64).cos();
    c / (1.0 + (c * (PI / r as f64).tan()).powi(2)).sqrt()
}

/// The cone's side view in the plane of facet 0, from the mesh's outline to the true one
/// (docs/model.md §4.8): the facet's base corner lies on the true base line, s (1 − cos(π/N))
/// inside the true base corner, so the facet's slanted side starts k = s (1 − cos(π/N)) cos β
/// from the true side (cos β = 2/√5, the side's normal against the horizontal) and ends on it at
/// the apex. At a fraction u of the way up it is H u from the base line (H = 2 s, the height in
/// pixels) and k (1 − u) from the true side; the nearer of the two is largest where they meet,
/// u = k/(H + k): k H/(H + k), about 10.6 % below s (1 − cos(π/N)).
pub fn cone_side_deviation(scale: f64, n: u32) -> f64 {
    let k = scale * (1.0 - (PI / n as f64).cos()) * 2.0 / 5f64.sqrt();
    let h = 2.0 * scale;
    k * h / (h + k)
}

/// The unit normal of `cone-N`'s side at longitude φ (base radius 1, height 2).
fn cone_normal(phi: f64) -> DVec3 {
    DVec3::new(2.0 * phi.cos(), 1.0, 2.0 * phi.sin()).normalize()
}

/// Where on the base edge of a cone facet (vertex normals s_0 at longitude 0 and s_1 at 2π/N,
/// apex normal s_m at π/N) Phong's normal, the normalised mix (1 − t) s_0 + t s_1, is farthest
/// from every vertex normal: the t ∈ (0, ½] where its angles to s_0 and s_m are equal (below it
/// s_0 is nearer, above it s_m; the angle to s_1 is larger on that half). Returns (t, δ).
pub fn cone_worst_delta(n: u32) -> (f64, f64) {
    let dphi = TAU / n as f64;
    let (s0, s1, sm) = (cone_normal(0.0), cone_normal(dphi), cone_normal(dphi / 2.0));
    let at = |t: f64| ((1.0 - t) * s0 + t * s1).normalize();
    let gap = |t: f64| at(t).angle_between(s0) - at(t).angle_between(sm);
    let (mut lo, mut hi) = (0.0, 0.5);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if gap(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let t = 0.5 * (lo + hi);
    (t, at(t).angle_between(s0))
}

/// The advice's value of one criterion at a tessellation, and how it is verified.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Silhouette,
    SilhouetteTube,
    SilhouetteSide,
    Highlight,
    Mach,
    MachTube,
}

/// A criterion checked at one tessellation of a family: the check, the mesh rendered and each
/// view's value (the JSON has the mesh first, then the check's fields, then the views).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FamilyCheck {
    /// The mesh rendered (`torus-32x16`).
    pub mesh: String,
    /// The check; its `n` is the criterion's count there (K, N, S or R), its `measured` the
    /// largest over the views or placements rendered.
    #[serde(flatten)]
    pub check: Check,
    /// The measurement of each view or placement, in the order rendered (`measured` is their
    /// largest).
    pub views: Vec<ViewCheck>,
}

impl AsRef<Check> for FamilyCheck {
    fn as_ref(&self) -> &Check {
        &self.check
    }
}

/// One render of a check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViewCheck {
    /// Unit direction from the mesh toward the eye (orthographic).
    pub from: [f64; 3],
    /// The value measured in that render.
    pub measured: f64,
}

impl ViewCheck {
    fn new(from: Vec3, measured: f64) -> Self {
        Self {
            from: from.as_dvec3().to_array(),
            measured,
        }
    }
}

/// The largest value over `views` (0 when there are none).
fn worst_of(views: &[ViewCheck]) -> f64 {
    views.iter().map(|v| v.measured).fold(0.0, f64::max)
}

/// One criterion of a family's advice (its `count` is always set).
pub type FamilyCriterion = Criterion<FamilyCheck>;

/// The advice for a family.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FamilyAdvice {
    /// The family.
    pub family: Family,
    /// The request.
    pub request: Request,
    /// Pixels per unit of length of the mesh (`--size` over the surface's diameter).
    pub scale_px: f64,
    /// The tessellation to use.
    pub mesh: String,
    /// Its counts: `[K]`, `[N]` or `[S, R]`.
    pub counts: Vec<u32>,
    /// Per criterion.
    pub criteria: Vec<FamilyCriterion>,
    /// Whether every criterion's measurement at the recommended tessellation is within its
    /// threshold.
    pub verified: bool,
    /// Every check whose measurement disagrees with its prediction, as `criterion at mesh`.
    pub disagreements: Vec<String>,
}

struct Spec {
    kind: Kind,
    name: &'static str,
    count: &'static str,
    quantity: &'static str,
    formula: &'static str,
    conditions: &'static str,
}

const SIL_Q: &str = "largest distance of the outline from the true outline over the views (px)";
const SIL_SIDE_Q: &str =
    "largest distance of the mesh's outline from the true outline, that direction only (px)";
const HI_Q: &str = "relative loss of the Gouraud specular peak, 1 - G/P, worst placement";
const MACH_Q: &str = "band Gouraud's jumps add to the smooth surface's along the centre row, relative to the intensity";
const MACH_F: &str = "max |(P(G) - G) - (P(S) - S)| / G, G Gouraud evaluated from the mesh, S the exact surface's row, P the 1-D difference of Gaussians";

fn specs(f: Family) -> Vec<Spec> {
    let sil = |count, formula, conditions| Spec {
        kind: Kind::Silhouette,
        name: "silhouette",
        count,
        quantity: SIL_Q,
        formula,
        conditions,
    };
    let hi = |count, formula, conditions| Spec {
        kind: Kind::Highlight,
        name: "highlight",
        count,
        quantity: HI_Q,
        formula,
        conditions,
    };
    let mach = |count, conditions| Spec {
        kind: Kind::Mach,
        name: "mach_band",
        count,
        quantity: MACH_Q,
        formula: MACH_F,
        conditions,
    };
    match f {
        Family::Icosphere => vec![
            sil(
                "K",
                "s (1 - d_K), d_K = 1 / sqrt(1 + (3 - sqrt 5)^2 / 4^K)",
                "orthographic; worst over every view (the view in the plane of the face around an icosahedron face's centre); measured from that view and 4 spread views",
            ),
            hi(
                "K",
                "1 - cos^n(2 delta), cos delta = d_K (highlight at that face's circumcentre)",
                "light at the viewer, specular term only, orthographic; the Phong peak aimed at a pixel centre",
            ),
            mach(
                "K",
                "Lambertian, light at the viewer, orthographic; the centre row of 4 spread views; edges cross the row at any angle (the 1-D model along the row)",
            ),
        ],
        Family::Cylinder => vec![
            sil(
                "N",
                "s (1 - cos(pi/N))",
                "orthographic; worst seen from the side when a facet faces sideways (edge-on at the limb); measured from the side in the plane of facet 0 and along the axis (the capped rim's N-gon, the same form)",
            ),
            hi(
                "N",
                "1 - cos^n(2 pi/N) (highlight in the middle of a facet)",
                "light at the viewer, specular term only, orthographic, seen from the side",
            ),
            mach(
                "N",
                "Lambertian, light at the viewer, orthographic side view; the centre row, across the vertical edges at right angles; worst over 4 turns of a facet",
            ),
        ],
        Family::Cone => vec![
            sil(
                "N",
                "s (1 - cos(pi/N)) (the true base corner to the mesh's)",
                "orthographic; seen from the side with a facet edge-on at the limb, the true outline's base corner lies that far beyond the mesh's; measured from the side in the plane of facet 0 and along the axis (the rim's N-gon, the same form)",
            ),
            Spec {
                kind: Kind::SilhouetteSide,
                name: "silhouette_side",
                count: "N",
                quantity: SIL_SIDE_Q,
                formula: "k H / (H + k), k = s (1 - cos(pi/N)) cos(beta), cos(beta) = 2/sqrt 5, H = 2 s",
                conditions: "orthographic, from the side in the plane of facet 0; the mesh's outline to the true one only: the edge-on facet's base corner lies on the true base line, so its slanted side is nearest the true outline where the distances to the base (rising over H) and to the true side (falling from k) meet; never above the silhouette row",
            },
            hi(
                "N",
                "1 - cos^n(2 delta), delta where the base-edge normal is as far from the base vertex normal as from the apex normal",
                "light at the viewer, specular term only, orthographic, from above the base at the normal's 26.6 deg",
            ),
            mach(
                "N",
                "Lambertian, light at the viewer, orthographic side view; the row at half height (the split apex normals make value steps there; the slanted edges cross it within 26.6 deg of a right angle); worst over 4 turns of a facet",
            ),
        ],
        Family::Torus => vec![
            sil(
                "S",
                "s (1 + a)(1 - cos(pi/S)), a = 0.25",
                "orthographic, from above (the outer circle); R even",
            ),
            Spec {
                kind: Kind::SilhouetteTube,
                name: "silhouette_tube",
                count: "R",
                quantity: SIL_Q,
                formula: "s a (1 - cos(pi/R))",
                conditions: "orthographic, from the side in the plane of a segment ring (S even)",
            },
            hi(
                "S=R",
                "1 - cos^n(2 delta), cos delta = cos(pi/S) / sqrt(1 + cos^2(pi/S) tan^2(pi/R))",
                "light at the viewer, specular term only, orthographic; highlight at an outer-equator quad's circumcentre in normal space; advised with S = R",
            ),
            mach(
                "S",
                "Lambertian, light at the viewer, orthographic side view; the centre row along the outer equator ring; worst over 4 turns of a segment",
            ),
            Spec {
                kind: Kind::MachTube,
                name: "mach_band_tube",
                count: "R",
                quantity: MACH_Q,
                formula: MACH_F,
                conditions: "Lambertian, light at the viewer, orthographic view from above; the centre row along the segment rings at 0 and 180 deg, across the ring edges at right angles",
            },
        ],
    }
}

/// The counts a criterion's ladder runs over.
fn ladder(f: Family) -> Vec<u32> {
    match f {
        Family::Icosphere => (0..=MAX_K).collect(),
        Family::Torus => (2..=MAX_N / 2).map(|k| 2 * k).collect(),
        _ => (3..=MAX_N).collect(),
    }
}

/// The first rung of `ladder` from which `value` stays within `eps` up to the rung after it
/// (icosphere) or up to twice it (the counts), so that a finer tessellation than the advice is
/// not worse; the last rung otherwise.
fn smallest_on(f: Family, eps: f64, value: impl Fn(u32) -> f64) -> u32 {
    let rungs = ladder(f);
    let mut cache = std::collections::HashMap::new();
    let mut v = |n: u32| *cache.entry(n).or_insert_with(|| value(n));
    'n: for (i, &n) in rungs.iter().enumerate() {
        let upper = if f == Family::Icosphere { n + 1 } else { 2 * n };
        for &k in rungs[i..].iter().take_while(|&&k| k <= upper) {
            if v(k) > eps {
                continue 'n;
            }
        }
        return n;
    }
    *rungs.last().expect("non-empty ladder")
}

/// The counts checked: the one before, the needed one, the one after (icosphere) or half, it and
/// twice it (counts; even for the torus), and the recommended one; sorted, without repeats.
fn around(f: Family, n: u32, also: u32) -> Vec<u32> {
    let mut v = match f {
        Family::Icosphere => vec![n.saturating_sub(1), n, (n + 1).min(MAX_K), also],
        Family::Torus => vec![(n / 2 + 1) & !1, n, 2 * n, also],
        _ => vec![n / 2, n, 2 * n, also],
    };
    let min = match f {
        Family::Icosphere => 0,
        Family::Torus => 4,
        _ => 3,
    };
    v.retain(|&k| k >= min);
    v.sort_unstable();
    v.dedup();
    v
}

/// Orthographic scene of `mesh` from `dir` aimed at `target`, `scale` px per unit, the image
/// holding a disc of radius `extent` units (odd side: the centre is a pixel centre).
fn scene(
    mesh: Mesh,
    scale: f64,
    extent: f64,
    dir: Vec3,
    target: Vec3,
    material: Material,
) -> Result<Scene> {
    let w = side(scale * extent);
    let reach = 2.0 * extent as f32;
    let camera = Camera::new(
        target + (2.0 + reach) * dir,
        target,
        up_for(dir),
        Projection::Orthographic {
            height: (w as f64 / scale) as f32,
        },
        1.0,
        3.0 + 2.0 * reach,
    )?;
    let lighting = Lighting {
        ambient: Vec3::ZERO,
        lights: vec![Light::directional(dir, Vec3::ONE).context("light direction")?],
        specular: Specular::Phong,
        depth_cue: None,
    };
    Ok(Scene::single(mesh, material, camera, lighting, w, w))
}

/// A horizontal direction at longitude `a`.
fn horizontal(a: f64) -> Vec3 {
    Vec3::new(a.cos() as f32, 0.0, a.sin() as f32)
}

/// The side view of the cylinder or the cone of `n` facets in the plane of facet 0 (longitudes 0
/// to 2π/N): a quarter turn from its middle's normal, so that the facet is edge-on at the limb.
fn facet_side_view(n: u32) -> Vec3 {
    horizontal(PI / n as f64 + FRAC_PI_2)
}

/// The side views of the cylinder, the cone and the torus's S row: at longitude π/2 turned by
/// each of [`equator::TURNS`] of a segment of `n`.
fn turned_side_views(n: u32) -> Vec<Vec3> {
    equator::TURNS
        .iter()
        .map(|t| horizontal(FRAC_PI_2 + t * TAU / n as f64))
        .collect()
}

/// Everything one criterion needs.
struct Ctx<'a> {
    family: Family,
    req: &'a Request,
    scale: f64,
}

impl Ctx<'_> {
    fn threshold(&self, k: Kind) -> f64 {
        match k {
            Kind::Silhouette | Kind::SilhouetteTube | Kind::SilhouetteSide => {
                self.req.eps_silhouette_px
            }
            Kind::Highlight => self.req.eps_highlight,
            Kind::Mach | Kind::MachTube => WEBER_FRACTION,
        }
    }

    /// The closed-form prediction (silhouette, highlight) or the mesh-evaluated one (Mach).
    fn predict(&self, k: Kind, t: Tess) -> Result<f64> {
        let a = TORUS_MINOR_RADIUS as f64;
        let s = self.scale;
        Ok(match (k, self.family) {
            (Kind::Silhouette, Family::Icosphere) => s * (1.0 - icosphere_nearest_cos(t.a)),
            (Kind::Silhouette, Family::Cylinder | Family::Cone) => {
                s * (1.0 - (PI / t.a as f64).cos())
            }
            (Kind::Silhouette, Family::Torus) => s * (1.0 + a) * (1.0 - (PI / t.a as f64).cos()),
            (Kind::SilhouetteTube, _) => s * a * (1.0 - (PI / t.b as f64).cos()),
            (Kind::SilhouetteSide, _) => cone_side_deviation(s, t.a),
            (Kind::Highlight, f) => {
                let delta = match f {
                    Family::Icosphere => icosphere_nearest_cos(t.a).acos(),
                    Family::Cylinder => PI / t.a as f64,
                    Family::Cone => cone_worst_delta(t.a).1,
                    Family::Torus => torus_highlight_cos(t.a, t.b).acos(),
                };
                analyze_highlights::predicted_loss(Specular::Phong, delta, self.req.shininess)
            }
            (Kind::Mach | Kind::MachTube, _) => worst_of(&self.mach(k, t, false)?),
        })
    }

    /// The Mach views of a criterion and the smooth row's bumps.
    fn mach_views(&self, k: Kind, t: Tess) -> (Vec<Vec3>, Vec<row::Bump>) {
        let s = self.scale;
        let bump = |c: f64, r: f64, peak: f64| row::Bump {
            centre_px: c,
            radius_px: r,
            peak,
        };
        match (k, self.family) {
            (_, Family::Icosphere) => (
                worst::spread_directions(FAMILY_SPREAD_VIEWS)
                    .iter()
                    .map(|d| d.as_vec3())
                    .collect(),
                vec![bump(0.0, s, 1.0)],
            ),
            (_, Family::Cylinder) => (turned_side_views(t.a), vec![bump(0.0, s, 1.0)]),
            // The row at y = 0 meets the side at radius 1/2, where n·L = (2/√5) cos.
            (_, Family::Cone) => (
                turned_side_views(t.a),
                vec![bump(0.0, s / 2.0, 2.0 / 5f64.sqrt())],
            ),
            (Kind::MachTube, Family::Torus) => {
                let a = TORUS_MINOR_RADIUS as f64;
                (
                    vec![Vec3::Y],
                    vec![bump(-s, s * a, 1.0), bump(s, s * a, 1.0)],
                )
            }
            (_, Family::Torus) => (
                turned_side_views(t.a),
                vec![bump(0.0, s * self.family.extent(), 1.0)],
            ),
        }
    }

    /// The Mach criterion at `t` from each of its views: predicted from the mesh, or (`measure`)
    /// on the rendered rows.
    fn mach(&self, k: Kind, t: Tess, measure: bool) -> Result<Vec<ViewCheck>> {
        let g = t.build()?;
        let (views, bumps) = self.mach_views(k, t);
        let model = analyze_mach_bands::Inhibition::DEFAULT;
        let mut out = Vec::new();
        for &dir in &views {
            let sc = scene(
                g.mesh.clone(),
                self.scale,
                self.family.extent(),
                dir,
                Vec3::ZERO,
                Material::LAMBERT,
            )?;
            let line = if measure {
                let out = render(&sc, &RenderOptions::DEFAULT.with_shading(Shading::Gouraud))?;
                let w = sc.width as usize;
                let y = (sc.height as usize - 1) / 2;
                (0..w)
                    .map(|x| shadelab_core::buffers::luminance(out.fb.color[y * w + x]) as f64)
                    .collect()
            } else {
                row::predict_row(&sc.meshes[0], &sc.camera, dir, sc.width, sc.height)
            };
            let excess = row::relative_excess(&line, &bumps, &model, self.req.ppd);
            out.push(ViewCheck::new(dir, excess));
        }
        Ok(out)
    }

    /// The largest silhouette deviation measured over the criterion's views.
    fn silhouette(&self, k: Kind, t: Tess) -> Result<Vec<ViewCheck>> {
        // The cylinder is also seen along its axis: its capped member shows the rim as a face
        // (from the side the caps are edge-on, and the outline is the uncapped one's).
        let g = if self.family == Family::Cylinder {
            generate::cylinder(t.a, true).map_err(anyhow::Error::msg)?
        } else {
            t.build()?
        };
        let views: Vec<Vec3> = match (k, self.family) {
            (_, Family::Icosphere) => {
                let (_, normal, _) = worst::nearest_face(&g.mesh);
                let mut v = vec![normal.cross(DVec3::Y).normalize_or(DVec3::X).as_vec3()];
                v.extend(
                    worst::spread_directions(FAMILY_SPREAD_VIEWS)
                        .iter()
                        .map(|d| d.as_vec3()),
                );
                v
            }
            // From the side in the plane of facet 0 (its middle's normal, at longitude π/N, in
            // the image plane): the facet is edge-on at the limb, s (1 − cos(π/N)) inside the
            // true outline; along the axis the outline is the rim's N-gon, the same form.
            (Kind::SilhouetteSide, _) => vec![facet_side_view(t.a)],
            (_, Family::Cylinder | Family::Cone) => vec![facet_side_view(t.a), Vec3::Y],
            (Kind::SilhouetteTube, Family::Torus) => vec![Vec3::Z],
            (_, Family::Torus) => vec![Vec3::Y],
        };
        let mut out = Vec::new();
        for &dir in &views {
            // Aimed a quarter pixel off the centre along the image's up and right: a rim or an
            // outline seen edge-on at a whole number of pixels from the centre would otherwise
            // run through a row of pixel centres, where coverage is decided by the tie rule.
            let up = up_for(dir);
            let right = dir.cross(up).normalize();
            let off = (0.25 / self.scale) as f32 * (up + right);
            let sc = scene(
                g.mesh.clone(),
                self.scale,
                self.family.extent(),
                dir,
                off,
                Material::LAMBERT,
            )?;
            let rep = analyze_silhouette::analyze(
                &analyze_silhouette::Input {
                    name: g.name.clone(),
                    scene: sc,
                    options: RenderOptions::DEFAULT,
                    surface: g.surface,
                    reference: None,
                },
                &analyze_silhouette::Config::single(),
            )
            .with_context(|| format!("silhouette of {} from {dir}", g.name))?;
            // The side row is one direction of the two-way (Hausdorff) distance.
            let px = if k == Kind::SilhouetteSide {
                rep.input_to_reference.max_px
            } else {
                rep.max_deviation_px
            };
            out.push(ViewCheck::new(dir, px));
        }
        Ok(out)
    }

    /// Pixels per unit at which the highlight check renders `t`. The loss is a ratio of
    /// intensities, independent of the scale, so the check renders at the request's scale, at most
    /// [`HIGHLIGHT_MAX_SCALE`] over the extent; a cone's facets at least
    /// [`CONE_HIGHLIGHT_FACET_PX`] wide at the base (the pixel grid must resolve the Gouraud ridge
    /// along the facet's slanted edge).
    fn highlight_scale(&self, t: Tess) -> f64 {
        let mut scale = self.scale;
        if self.family == Family::Cone {
            scale = scale.max(CONE_HIGHLIGHT_FACET_PX * t.a as f64 / TAU);
        }
        scale.min(HIGHLIGHT_MAX_SCALE / self.family.extent())
    }

    /// The Gouraud highlight loss with the mirror normal where the criterion puts its worst case.
    fn highlight(&self, t: Tess) -> Result<Vec<ViewCheck>> {
        let g = t.build()?;
        let mesh = &g.mesh;
        let scale = self.highlight_scale(t);
        let (dir, target) = match self.family {
            Family::Icosphere => {
                let (f, normal, _) = worst::nearest_face(mesh);
                let face: Vec<u32> = mesh.faces().nth(f).expect("face index").to_vec();
                (normal, phong_peak_point(mesh, &face, normal))
            }
            Family::Cylinder => {
                // Facet 0 runs from longitude 0 to 2π/N; its middle's normal is the mirror one.
                let mid = PI / t.a as f64;
                let n = DVec3::new(mid.cos(), 0.0, mid.sin());
                (n, (mid.cos() * n).as_vec3())
            }
            Family::Cone => {
                // Facet 0: apex vertex N, base vertices 1 and 0; Phong's normal on the base edge.
                let (tt, _) = cone_worst_delta(t.a);
                let n = t.a as usize;
                let (p0, p1) = (mesh.positions[0].as_dvec3(), mesh.positions[1].as_dvec3());
                let (s0, s1) = (mesh.normals[0].as_dvec3(), mesh.normals[1].as_dvec3());
                let h = ((1.0 - tt) * s0 + tt * s1).normalize();
                let on_edge = (1.0 - tt) * p0 + tt * p1;
                // A third of a pixel into the facet, so that the peak's pixel centre is covered.
                let apex = mesh.positions[n].as_dvec3();
                let inward = (apex - on_edge).normalize() * (1.0 / (3.0 * scale));
                (h, (on_edge + inward).as_vec3())
            }
            Family::Torus => {
                // Face 0: segments 0–1, tube angles 0–2π/R; the plane of its vertex normals.
                let face: Vec<u32> = mesh.faces().next().expect("a face").to_vec();
                let c = normal_plane(mesh, &face).0;
                (c, phong_peak_point(mesh, &face, c))
            }
        };
        let material = Material {
            ka: Vec3::ZERO,
            kd: Vec3::ZERO,
            ks: Vec3::ONE,
            od: Vec3::ONE,
            n: self.req.shininess as f32,
        };
        let cfg = analyze_highlights::Config {
            component: analyze_highlights::Component::Specular,
            ..analyze_highlights::Config::DEFAULT
        };
        let sc = scene(
            g.mesh.clone(),
            scale,
            self.family.extent(),
            dir.as_vec3(),
            target,
            material,
        )?;
        let m = analyze_highlights::compare_scene(&sc, &RenderOptions::DEFAULT, &cfg)?;
        Ok(vec![ViewCheck::new(dir.as_vec3(), m.peak_loss)])
    }

    fn check(&self, k: Kind, t: Tess, n: u32) -> Result<FamilyCheck> {
        let predicted = self.predict(k, t)?;
        let views = match k {
            Kind::Silhouette | Kind::SilhouetteTube | Kind::SilhouetteSide => {
                self.silhouette(k, t)?
            }
            Kind::Highlight => self.highlight(t)?,
            Kind::Mach | Kind::MachTube => self.mach(k, t, true)?,
        };
        let measured = worst_of(&views);
        Ok(FamilyCheck {
            mesh: t.name(),
            check: Check::new(n, predicted, measured, self.threshold(k), views.len()),
            views,
        })
    }
}

/// The unit normal (outward for a convex patch of normals) of the plane through the vertex
/// normals of `face` (Newell's), and the plane's mean distance from the origin.
pub fn normal_plane(mesh: &Mesh, face: &[u32]) -> (DVec3, f64) {
    let p: Vec<DVec3> = face
        .iter()
        .map(|&i| mesh.normals[i as usize].as_dvec3())
        .collect();
    crate::worst::outward_plane(&p).unwrap_or((DVec3::ZERO, 0.0))
}

/// Predict every criterion of `family`, then verify each around the count it needs and at the
/// recommended tessellation (the checks run side by side on `threads` workers).
pub fn advise_family(family: Family, req: &Request, threads: usize) -> Result<FamilyAdvice> {
    req.validate()?;
    let ctx = Ctx {
        family,
        req,
        scale: req.size_px / (2.0 * family.extent()),
    };
    let specs = specs(family);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .context("starting worker threads")?;
    use rayon::prelude::*;
    // With one count the tessellation is that count; for the torus a criterion on S holds R at
    // its own default and vice versa while the needed count is searched (each closed form
    // depends on its own count only; the Mach rows see one count each), and the highlight
    // walks S = R.
    let tess_of = |kind: Kind, n: u32, other: u32| -> Tess {
        match (family, kind) {
            (Family::Torus, Kind::SilhouetteTube | Kind::MachTube) => Tess {
                family,
                a: other,
                b: n,
            },
            (Family::Torus, Kind::Highlight) => Tess { family, a: n, b: n },
            (Family::Torus, _) => Tess {
                family,
                a: n,
                b: other,
            },
            _ => Tess { family, a: n, b: 0 },
        }
    };
    const TORUS_SEARCH_OTHER: u32 = 16;
    let needed: Vec<u32> = pool.install(|| {
        specs
            .par_iter()
            .map(|s| {
                smallest_on(family, ctx.threshold(s.kind), |n| {
                    ctx.predict(s.kind, tess_of(s.kind, n, TORUS_SEARCH_OTHER))
                        .unwrap_or(f64::INFINITY)
                })
            })
            .collect()
    });
    let count_of = |pred: &dyn Fn(&Spec) -> bool| {
        specs
            .iter()
            .zip(&needed)
            .filter(|(s, _)| pred(s))
            .map(|(_, &n)| n)
            .max()
            .unwrap_or(0)
    };
    let (rec_a, rec_b) = if family == Family::Torus {
        (count_of(&|s| s.count != "R"), count_of(&|s| s.count != "S"))
    } else {
        (count_of(&|_| true), 0)
    };
    let recommended = Tess {
        family,
        a: rec_a,
        b: rec_b,
    };
    let jobs: Vec<(usize, Tess, u32)> = specs
        .iter()
        .zip(&needed)
        .enumerate()
        .flat_map(|(i, (s, &n))| {
            let rec_n = match (family, s.kind) {
                (Family::Torus, Kind::SilhouetteTube | Kind::MachTube) => rec_b,
                (Family::Torus, Kind::Highlight) => n,
                _ => rec_a,
            };
            let mut v: Vec<(usize, Tess, u32)> = around(family, n, rec_n)
                .into_iter()
                .map(|k| {
                    let other = if s.count == "R" { rec_a } else { rec_b };
                    (i, tess_of(s.kind, k, other), k)
                })
                .collect();
            if !v.iter().any(|j| j.1 == recommended) {
                let at = if s.count == "R" { rec_b } else { rec_a };
                v.push((i, recommended, at));
            }
            v
        })
        .collect();
    let checks: Vec<FamilyCheck> = pool.install(|| {
        jobs.par_iter()
            .map(|&(i, t, n)| ctx.check(specs[i].kind, t, n))
            .collect::<Result<Vec<_>>>()
    })?;
    let mut criteria: Vec<FamilyCriterion> = specs
        .iter()
        .zip(&needed)
        .map(|(s, &n)| FamilyCriterion {
            name: s.name,
            count: Some(s.count),
            quantity: s.quantity,
            threshold: ctx.threshold(s.kind),
            n_needed: n,
            formula: s.formula,
            conditions: s.conditions,
            checks: Vec::new(),
        })
        .collect();
    for (&(i, _, _), c) in jobs.iter().zip(checks) {
        criteria[i].checks.push(c);
    }
    let rec_name = recommended.name();
    let (verified, disagreements) = verdict(&criteria, |k| k.mesh == rec_name, |k| k.mesh.clone());
    Ok(FamilyAdvice {
        family,
        request: req.clone(),
        scale_px: ctx.scale,
        mesh: rec_name,
        counts: if family == Family::Torus {
            vec![rec_a, rec_b]
        } else {
            vec![rec_a]
        },
        criteria,
        verified,
        disagreements,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agrees;

    fn request(size: f64) -> Request {
        Request {
            size_px: size,
            shininess: 32.0,
            ppd: 60.0,
            eps_silhouette_px: 0.5,
            eps_highlight: 0.05,
            fovy_deg: 40.0,
        }
    }

    #[test]
    fn icosphere_closed_form_is_the_nearest_face_plane_of_the_mesh() {
        for k in 0..=MAX_K {
            let g = generate::icosphere(k).unwrap();
            let (_, _, d) = worst::nearest_face(&g.mesh);
            let c = icosphere_nearest_cos(k);
            // f32 vertices off the unit sphere by ~6e-8 (as for the UV sphere).
            assert!((d - c).abs() < 3e-7, "K = {k}: mesh {d}, closed form {c}");
        }
    }

    /// Support of the vertex set of `mesh` in the horizontal direction at longitude `a`.
    fn support(mesh: &Mesh, a: f64) -> f64 {
        let u = DVec3::new(a.cos(), 0.0, a.sin());
        mesh.positions
            .iter()
            .map(|p| p.as_dvec3().dot(u))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    #[test]
    fn cylinder_and_cone_side_outline_support_falls_to_cos_pi_over_n() {
        for n in [5u32, 12, 33, 100] {
            for mesh in [
                generate::cylinder(n, false).unwrap().mesh,
                generate::cone(n, false).unwrap().mesh,
            ] {
                // The smallest support over 4096 directions and at the facet middles.
                let mut least = f64::INFINITY;
                for i in 0..4096 {
                    least = least.min(support(&mesh, TAU * i as f64 / 4096.0));
                }
                least = least.min(support(&mesh, PI / n as f64));
                let c = (PI / n as f64).cos();
                assert!((least - c).abs() < 1e-6, "N = {n}: {least} vs {c}");
            }
        }
    }

    #[test]
    fn torus_outer_circle_support_and_tube_polygon_match_the_closed_forms() {
        let a = TORUS_MINOR_RADIUS as f64;
        for (s, r) in [(8u32, 4u32), (24, 12), (64, 30)] {
            let g = generate::torus(s, r).unwrap();
            // From above: the outer support falls to (1 + a) cos(π/S) at a segment's middle.
            let mid = support(&g.mesh, PI / s as f64);
            assert!((mid - (1.0 + a) * (PI / s as f64).cos()).abs() < 1e-6);
            // From the side along z: ring 0's R-gon about (1, 0); its support in the tube's
            // direction ψ (the middle of edge 0–1) is a cos(π/R).
            let psi = PI / r as f64;
            let dir = DVec3::new(psi.cos(), psi.sin(), 0.0);
            let h = (0..r as usize)
                .map(|j| (g.mesh.positions[j].as_dvec3() - DVec3::X).dot(dir))
                .fold(f64::NEG_INFINITY, f64::max);
            assert!((h - a * psi.cos()).abs() < 1e-6, "{s}x{r}: {h}");
        }
    }

    #[test]
    fn torus_highlight_form_is_the_nearest_plane_of_the_normals() {
        for (s, r) in [(8u32, 8u32), (16, 16), (40, 40), (64, 32), (32, 64)] {
            let g = generate::torus(s, r).unwrap();
            let face: Vec<u32> = g.mesh.faces().next().unwrap().to_vec();
            let (_, d0) = normal_plane(&g.mesh, &face);
            let c = torus_highlight_cos(s, r);
            assert!((d0 - c).abs() < 3e-7, "{s}x{r}: face 0 {d0} vs {c}");
            // No face's normals lie nearer the origin (face 0 is the worst placement).
            for f in g.mesh.faces() {
                let (_, d) = normal_plane(&g.mesh, f);
                assert!(d >= c - 3e-7, "{s}x{r}: a face at {d} < {c}");
            }
        }
    }

    #[test]
    fn cone_worst_delta_is_the_largest_distance_to_the_facet_normals() {
        for n in [6u32, 16, 48] {
            let (t, delta) = cone_worst_delta(n);
            let g = generate::cone(n, false).unwrap();
            // Facet 0 = (apex N, base 1, base 0): search its whole triangle of normals.
            let s: Vec<DVec3> = [0usize, 1, n as usize]
                .iter()
                .map(|&i| g.mesh.normals[i].as_dvec3())
                .collect();
            let mut best: f64 = 0.0;
            let steps = 200;
            for i in 0..=steps {
                for j in 0..=steps - i {
                    let (w0, w1) = (i as f64 / steps as f64, j as f64 / steps as f64);
                    let m = (w0 * s[0] + w1 * s[1] + (1.0 - w0 - w1) * s[2]).normalize();
                    let near = s
                        .iter()
                        .map(|q| m.angle_between(*q))
                        .fold(f64::MAX, f64::min);
                    best = best.max(near);
                }
            }
            // The grid's step (1/200 of the facet) bounds how far below the maximum it can be.
            assert!(
                best <= delta + 1e-9 && best > delta * 0.98,
                "N = {n}: grid {best}, closed form {delta} at t = {t}"
            );
        }
    }

    #[test]
    fn row_prediction_matches_the_render_on_the_cone() {
        let ctx = Ctx {
            family: Family::Cone,
            req: &request(128.0),
            scale: 64.0,
        };
        let t = Tess {
            family: Family::Cone,
            a: 12,
            b: 0,
        };
        let p = worst_of(&ctx.mach(Kind::Mach, t, false).unwrap());
        let m = worst_of(&ctx.mach(Kind::Mach, t, true).unwrap());
        assert!(p > 0.0 && agrees(p, m), "{p} vs {m}");
    }

    #[test]
    fn cone_highlight_agrees_where_the_facets_are_narrow() {
        // At 48 px per unit cone-100's facets are 3 px wide at the base: the pixel grid missed
        // the Gouraud ridge and measured 0.02384 against the predicted 0.01256.
        let ctx = Ctx {
            family: Family::Cone,
            req: &request(96.0),
            scale: 48.0,
        };
        for n in [100u32, 200] {
            let t = Tess {
                family: Family::Cone,
                a: n,
                b: 0,
            };
            let p = ctx.predict(Kind::Highlight, t).unwrap();
            let m = worst_of(&ctx.highlight(t).unwrap());
            assert!(agrees(p, m), "cone-{n}: predicted {p}, measured {m}");
        }
    }

    #[test]
    fn ladders_and_checks() {
        assert_eq!(around(Family::Icosphere, 0, 3), vec![0, 1, 3]);
        assert_eq!(around(Family::Torus, 22, 30), vec![12, 22, 30, 44]);
        assert_eq!(around(Family::Cylinder, 20, 20), vec![10, 20, 40]);
        assert_eq!(
            smallest_on(Family::Icosphere, 0.5, |k| 1.0 / (k as f64 + 1.0)),
            1
        );
        assert_eq!(smallest_on(Family::Torus, 0.1, |k| 1.0 / k as f64), 10);
    }
}
