//! Comparison of the core's framebuffer with GL's: value agreement on pixels both cover with the
//! same triangle, and the distance of every coverage mismatch to the nearest edge.
//!
//! A coverage mismatch is a pixel only one renderer covers, or one both cover with different
//! triangles. "Edge" means an edge of the visible surface: a projected triangle edge (which of two
//! triangles sharing an edge owns a centre on it is the one thing two conformant rasterizers may
//! disagree on, docs/model.md §3) or, for two different visible triangles, the line where their
//! window depths are equal (a surface intersection, where f32 depth cannot order them). A pixel
//! both cover with different triangles far from such an edge is a real depth disagreement and its
//! values are compared like any other.
//!
//! Invariant: distances are measured in the core's screen space (pixels, y down, centres at
//! +0.5) from the unsnapped projection of the world triangles, computed in f64.

use crate::harness::{GlImage, WorldTri};
use shadelab_core::glam::{DVec2, DVec3, DVec4, Mat4, Vec4};
use shadelab_core::{NO_PRIM, RenderOutput};

/// Figures of one comparison (one image, or several added up).
#[derive(Clone, Debug, Default)]
pub struct Figures {
    /// Images compared.
    pub images: usize,
    /// Pixels both renderers cover.
    pub both: usize,
    /// Float values (3 per pixel) compared.
    pub values: usize,
    /// Values with |core − GL| ≤ the value tolerance.
    pub within: usize,
    /// Largest |core − GL| over all compared values.
    pub max_abs: f32,
    /// Where the largest difference was (image label, x, y).
    pub max_at: String,
    /// Pixels only the core covers.
    pub core_only: usize,
    /// Pixels only GL covers.
    pub gl_only: usize,
    /// Pixels both cover with different triangles, centre on a shared edge (not compared).
    pub tri_at_edge: usize,
    /// Pixels both cover with different triangles, centre on their depth-equality line (not
    /// compared).
    pub tri_at_intersection: usize,
    /// Pixels both cover with different triangles away from any edge (compared).
    pub tri_far: usize,
    /// Largest distance (px) from a mismatch's centre to the nearest edge.
    pub mismatch_max_dist: f64,
    /// Pixels not compared because a renderer drew an excluded triangle there.
    pub excluded: usize,
}

impl Figures {
    /// Fraction of compared values within the tolerance (1 when nothing was compared).
    pub fn fraction_within(&self) -> f64 {
        if self.values == 0 {
            1.0
        } else {
            self.within as f64 / self.values as f64
        }
    }

    /// Add another comparison's figures.
    pub fn add(&mut self, o: &Figures) {
        if !o.max_at.is_empty() && (self.max_at.is_empty() || o.max_abs > self.max_abs) {
            self.max_abs = o.max_abs;
            self.max_at = o.max_at.clone();
        }
        self.images += o.images;
        self.both += o.both;
        self.values += o.values;
        self.within += o.within;
        self.core_only += o.core_only;
        self.gl_only += o.gl_only;
        self.tri_at_edge += o.tri_at_edge;
        self.tri_at_intersection += o.tri_at_intersection;
        self.tri_far += o.tri_far;
        self.mismatch_max_dist = self.mismatch_max_dist.max(o.mismatch_max_dist);
        self.excluded += o.excluded;
    }
}

/// The visible part of a triangle on screen: pixel x, y (y down) and window depth z of each
/// vertex of the triangle clipped to the near plane (the triangle itself when it lies in front;
/// empty when wholly behind).
pub type ScreenTri = Vec<DVec3>;

/// Screen positions (core convention) and window depths of every triangle, clipped to the near
/// plane z ≥ −w and unsnapped, in f64.
pub fn screen_triangles(
    tris: &[WorldTri],
    clip_from_world: Mat4,
    w: u32,
    h: u32,
) -> Vec<ScreenTri> {
    let m = clip_from_world.as_dmat4();
    tris.iter()
        .map(|t| {
            let c = t.p.map(|p| m * p.as_dvec3().extend(1.0));
            clip_near(&c)
                .into_iter()
                .map(|c| to_screen(c, w, h))
                .collect()
        })
        .collect()
}

/// Sutherland–Hodgman clip of a clip-space polygon against the near plane z + w ≥ 0.
fn clip_near(poly: &[DVec4]) -> Vec<DVec4> {
    let d = |c: DVec4| c.z + c.w;
    let mut out = Vec::new();
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        if d(a) >= 0.0 {
            out.push(a);
        }
        if (d(a) >= 0.0) != (d(b) >= 0.0) {
            out.push(a.lerp(b, d(a) / (d(a) - d(b))));
        }
    }
    out
}

fn to_screen(c: DVec4, w: u32, h: u32) -> DVec3 {
    let ndc = c.truncate() / c.w;
    DVec3::new(
        (ndc.x + 1.0) * 0.5 * w as f64,
        (1.0 - ndc.y) * 0.5 * h as f64,
        (ndc.z + 1.0) * 0.5,
    )
}

/// Distance from `p` to the segment `a`–`b`.
pub fn segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + t * ab)).length()
}

/// Distance from `p` to the nearest edge of any triangle in `screen`.
pub fn nearest_edge(p: DVec2, screen: &[ScreenTri]) -> f64 {
    screen
        .iter()
        .flat_map(|t| (0..t.len()).map(|k| (t[k], t[(k + 1) % t.len()])))
        .map(|(a, b)| segment_distance(p, a.truncate(), b.truncate()))
        .fold(f64::INFINITY, f64::min)
}

/// Window depth is affine in screen x, y over a triangle: `z = g · (x, y) + c`. None if the
/// triangle is degenerate on screen.
fn depth_plane(t: &[DVec3]) -> Option<(DVec2, f64)> {
    if t.len() < 3 {
        return None;
    }
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let det = e1.x * e2.y - e1.y * e2.x;
    if det == 0.0 {
        return None;
    }
    let g = DVec2::new(
        (e1.z * e2.y - e2.z * e1.y) / det,
        (e2.z * e1.x - e1.z * e2.x) / det,
    );
    Some((g, t[0].z - g.dot(t[0].truncate())))
}

/// Distance from `p` to the line where the depth planes of `a` and `b` are equal (∞ if parallel).
pub fn depth_tie_distance(p: DVec2, a: &[DVec3], b: &[DVec3]) -> f64 {
    match (depth_plane(a), depth_plane(b)) {
        (Some((ga, ca)), Some((gb, cb))) => {
            let g = ga - gb;
            let len = g.length();
            if len > 0.0 {
                (g.dot(p) + ca - cb).abs() / len
            } else {
                f64::INFINITY
            }
        }
        _ => f64::INFINITY,
    }
}

/// A screen difference (NDC units, 1e-2 px on a 200 px image) below which Mesa's screen
/// parameter for a clipped edge is unreliable: its divisor is then rounding left over from
/// an edge that an earlier cut put on a side plane, not the edge's extent.
const MESA_DIVISOR_FLOOR: f32 = 1e-4;

/// Whether Mesa's clipper (draw_pipe_clip.c, replayed here in its plane order and f32 steps)
/// computes the `noperspective` parameter of some new vertex of the triangle `clip` from a
/// vanishing divisor: it picks the screen axis by the endpoints' *clip* coordinates (x unless
/// they are equal) but divides by their *screen* difference on it, which is zero, or rounding,
/// for an edge lying on a side plane after an earlier cut while the other axis is well
/// conditioned. Its noperspective attributes on that triangle are then NaN or extrapolated.
pub fn mesa_noperspective_unreliable(clip: [Vec4; 3]) -> bool {
    let planes = [
        Vec4::new(-1.0, 0.0, 0.0, 1.0),
        Vec4::new(1.0, 0.0, 0.0, 1.0),
        Vec4::new(0.0, -1.0, 0.0, 1.0),
        Vec4::new(0.0, 1.0, 0.0, 1.0),
        Vec4::new(0.0, 0.0, 1.0, 1.0),
        Vec4::new(0.0, 0.0, -1.0, 1.0),
    ];
    let mut poly = clip.to_vec();
    for plane in planes {
        if poly.iter().all(|v| plane.dot(*v) >= 0.0) {
            continue;
        }
        let mut next = Vec::new();
        for k in 0..poly.len() {
            let (prev, v) = (poly[(k + poly.len() - 1) % poly.len()], poly[k]);
            let (dp_prev, dp) = (plane.dot(prev), plane.dot(v));
            if dp_prev >= 0.0 {
                next.push(prev);
            }
            if dp * dp_prev <= 0.0 && dp - dp_prev != 0.0 {
                let (out, inside, t) = if dp < 0.0 {
                    (v, prev, dp / (dp - dp_prev))
                } else {
                    (prev, v, dp_prev / (dp_prev - dp))
                };
                let div = |k: usize| inside[k] / inside.w - out[k] / out.w;
                if let Some(k) = (0..2).find(|&k| inside[k] != out[k])
                    && div(k).abs() < MESA_DIVISOR_FLOOR
                    && div(1 - k).abs() >= MESA_DIVISOR_FLOOR
                {
                    return true;
                }
                next.push(out + t * (inside - out));
            }
        }
        // Mesa's loop starts at the last vertex; the order does not change the polygon.
        poly = next;
        if poly.len() < 3 {
            return false;
        }
    }
    false
}

/// Compare one image pair: values within `value_tol`, mismatches within `edge_tol` px of an edge.
/// Pixels where either renderer drew a triangle with `excluded[prim]` set are counted, not
/// compared.
pub fn compare(
    label: &str,
    core: &RenderOutput,
    gl: &GlImage,
    screen: &[ScreenTri],
    excluded: &[bool],
    value_tol: f32,
    edge_tol: f64,
) -> Figures {
    let fb = &core.fb;
    let w = fb.width as usize;
    let mut f = Figures {
        images: 1,
        ..Figures::default()
    };
    for i in 0..fb.color.len() {
        let core_prim = (fb.prim[i] != NO_PRIM).then_some(fb.prim[i]);
        let (x, y) = (i % w, i / w);
        let skip = |p: Option<u32>| p.is_some_and(|p| excluded[p as usize]);
        if skip(core_prim) || skip(gl.prim[i]) {
            f.excluded += 1;
            continue;
        }
        let centre = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
        match (core_prim, gl.prim[i]) {
            (Some(cp), Some(gp)) => {
                f.both += 1;
                if cp != gp {
                    let (a, b) = (&screen[cp as usize], &screen[gp as usize]);
                    let d_edge = nearest_edge(centre, &[a.clone(), b.clone()]);
                    let d_tie = depth_tie_distance(centre, a, b);
                    if d_edge.min(d_tie) < edge_tol {
                        if d_edge <= d_tie {
                            f.tri_at_edge += 1;
                        } else {
                            f.tri_at_intersection += 1;
                        }
                        f.mismatch_max_dist = f.mismatch_max_dist.max(d_edge.min(d_tie));
                        continue;
                    }
                    f.tri_far += 1;
                }
                let d = (fb.color[i] - gl.color[i]).abs();
                for k in 0..3 {
                    f.values += 1;
                    if d[k] <= value_tol {
                        f.within += 1;
                    }
                    if d[k] > f.max_abs || f.max_at.is_empty() {
                        f.max_abs = f.max_abs.max(d[k]);
                        f.max_at = format!("{label} ({x}, {y})");
                    }
                }
            }
            (None, None) => {}
            (c, _) => {
                if c.is_some() {
                    f.core_only += 1;
                } else {
                    f.gl_only += 1;
                }
                f.mismatch_max_dist = f.mismatch_max_dist.max(nearest_edge(centre, screen));
            }
        }
    }
    f
}
