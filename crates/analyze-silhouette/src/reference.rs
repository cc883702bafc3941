//! The analytic outline of a known surface (sphere, cylinder, cone, torus) under a camera.
//!
//! Candidates: the contour generator, where the surface normal is perpendicular to the view ray
//! (`n · (e − p) = 0` for an eye at `e`, `n · f = 0` for an orthographic view direction `f`),
//! in closed form per surface; plus its rims (boundaries and creases). Each candidate is sampled
//! densely, projected, and kept where it is on the outline of the projected surface: of two probe
//! points to either side on screen ([`PROBES_PX`]), exactly one sees the surface (an exact ray cast,
//! by sphere tracing the surface's unsigned distance). Contour condition is affine-invariant, so
//! it is solved in object space with the eye (or view direction) mapped there.
//!
//! Invariant: every reference point lies on the exact surface's contour generator or rim (up to
//! f64 rounding); only the choice of which candidates are visible uses probes.

use crate::geom::Projector;
use glam::{DMat4, DVec2, DVec3};
use shadelab_core::{Camera, Instance};
use shadelab_mesh::generate::AnalyticSurface;
use std::f64::consts::{FRAC_PI_2, TAU};

/// Probe distances (px) to either side of a candidate point when deciding whether it is on the
/// outline, tried in turn until the two probes disagree. A candidate hidden by less than the
/// probe distance passes (a rim meeting the contour tangentially, or a torus's tube circle
/// where it meets the top circle in a side view, within 0.001 px of it), so the probes are small:
/// at 0.01 px those hidden stretches put ~0.008 px into the reference → input distance, above
/// a fine torus's tube faceting (0.002 px). The ray tests resolve them (closed-form quadric
/// intersections, and a torus tolerance of 1e-7 of its size, 5e-6 px at 128 px and 2e-5 px at
/// 512 px). The second resolves narrow wedges (a cone's apex), where a probe would cross the
/// opposite contour line.
pub const PROBES_PX: [f64; 2] = [0.001, 0.0001];

/// Samples of each closed candidate curve (circle, torus contour branch). At a projected radius
/// of 1000 px consecutive samples are 0.8 px apart and the chord's sagitta is 7e-5 px.
pub const CURVE_SAMPLES: usize = 8192;

/// Samples of each straight candidate (cylinder and cone contour lines).
pub const LINE_SAMPLES: usize = 512;

/// Consecutive outline samples farther apart than this (px) are not joined: a gap in visibility.
const MAX_JOIN_PX: f64 = 4.0;

/// Sphere tracing stops as a hit below this distance, relative to the surface's bounding radius.
const HIT_REL: f64 = 1e-7;

/// Sphere-tracing step cap (a grazing ray converges in a few hundred steps).
const MAX_STEPS: usize = 100_000;

/// Where the viewer is, in the surface's object space.
#[derive(Clone, Copy, Debug)]
pub enum Viewer {
    /// A perspective eye at this point.
    Eye(DVec3),
    /// An orthographic view along this unit direction (eye toward the scene).
    Dir(DVec3),
}

/// The outline of the analytic surface: screen segments.
#[derive(Clone, Debug, Default)]
pub struct AnalyticOutline {
    /// Outline segments (px).
    pub segments: Vec<[DVec2; 2]>,
    /// Candidate samples examined.
    pub candidates: usize,
    /// Candidate samples found on the outline.
    pub on_outline: usize,
}

/// Why the analytic outline cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub enum OutlineError {
    /// The surface kind has no bounded outline (a plane).
    Unsupported(&'static str),
    /// The eye is inside the solid.
    EyeInside,
}

/// An orthonormal pair perpendicular to unit `a`.
fn basis(a: DVec3) -> (DVec3, DVec3) {
    let helper = if a.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let u1 = a.cross(helper).normalize();
    (u1, a.cross(u1))
}

/// Distance from 2-D point `p` to segment `[a, b]`.
fn dist2(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
}

/// The surface in f64 with the queries the outline needs.
#[derive(Clone, Copy, Debug)]
struct Surface {
    s: AnalyticSurface,
}

impl Surface {
    /// Axial coordinate and distance from the axis, for surfaces of revolution.
    fn axial(axis: DVec3, p: DVec3) -> (f64, f64) {
        let y = p.dot(axis);
        (y, (p - y * axis).length())
    }

    /// Unsigned distance from `p` to the surface (every supported kind is a surface of
    /// revolution: the distance to its profile in the (ρ, y) half-plane).
    fn distance(&self, p: DVec3) -> f64 {
        match self.s {
            AnalyticSurface::Sphere { center, radius } => {
                ((p - center.as_dvec3()).length() - radius as f64).abs()
            }
            AnalyticSurface::Torus { major, minor } => {
                let rho = (p.x * p.x + p.z * p.z).sqrt();
                ((rho - major as f64).hypot(p.y) - minor as f64).abs()
            }
            AnalyticSurface::Cylinder {
                radius,
                height,
                axis,
                capped,
            } => {
                let (y, rho) = Self::axial(axis.as_dvec3().normalize(), p);
                let (a, h) = (radius as f64, 0.5 * height as f64);
                let mut d = dist2((rho, y), (a, -h), (a, h));
                if capped {
                    d = d.min(dist2((rho, y), (0.0, h), (a, h))).min(dist2(
                        (rho, y),
                        (0.0, -h),
                        (a, -h),
                    ));
                }
                d
            }
            AnalyticSurface::Cone {
                radius,
                height,
                axis,
                capped,
            } => {
                let (y, rho) = Self::axial(axis.as_dvec3().normalize(), p);
                let (a, h) = (radius as f64, 0.5 * height as f64);
                let mut d = dist2((rho, y), (a, -h), (0.0, h));
                if capped {
                    d = d.min(dist2((rho, y), (0.0, -h), (a, -h)));
                }
                d
            }
            AnalyticSurface::Plane { .. } => f64::INFINITY,
        }
    }

    /// Centre and radius of a sphere bounding the surface.
    fn bounds(&self) -> (DVec3, f64) {
        match self.s {
            AnalyticSurface::Sphere { center, radius } => (center.as_dvec3(), radius as f64),
            AnalyticSurface::Torus { major, minor } => (DVec3::ZERO, (major + minor) as f64),
            AnalyticSurface::Cylinder { radius, height, .. }
            | AnalyticSurface::Cone { radius, height, .. } => {
                (DVec3::ZERO, (radius as f64).hypot(0.5 * height as f64))
            }
            AnalyticSurface::Plane { .. } => (DVec3::ZERO, f64::INFINITY),
        }
    }

    /// Whether `p` is strictly inside the solid the surface bounds (the open tube counts as the
    /// solid cylinder: from inside it there is no outline either).
    fn contains(&self, p: DVec3) -> bool {
        match self.s {
            AnalyticSurface::Sphere { center, radius } => {
                (p - center.as_dvec3()).length() < radius as f64
            }
            AnalyticSurface::Torus { major, minor } => {
                let rho = (p.x * p.x + p.z * p.z).sqrt();
                (rho - major as f64).hypot(p.y) < minor as f64
            }
            AnalyticSurface::Cylinder {
                radius,
                height,
                axis,
                ..
            } => {
                let (y, rho) = Self::axial(axis.as_dvec3().normalize(), p);
                rho < radius as f64 && y.abs() < 0.5 * height as f64
            }
            AnalyticSurface::Cone {
                radius,
                height,
                axis,
                ..
            } => {
                let (y, rho) = Self::axial(axis.as_dvec3().normalize(), p);
                let h = height as f64;
                y.abs() < 0.5 * h && rho < radius as f64 * (0.5 * h - y) / h
            }
            AnalyticSurface::Plane { .. } => false,
        }
    }

    /// Whether the segment `o0 → o1` (object space) meets the surface: in closed form for the
    /// quadrics, by sphere tracing the exact distance for the torus (a quartic).
    fn hits(&self, o0: DVec3, o1: DVec3) -> bool {
        let d = o1 - o0;
        let in_seg = |t: f64| (0.0..=1.0).contains(&t);
        // Roots of a t² + b t + c = 0 that satisfy `keep`.
        let quad = |a: f64, b: f64, c: f64, keep: &dyn Fn(f64) -> bool| {
            if a.abs() < 1e-300 {
                return b != 0.0 && keep(-c / b);
            }
            let disc = b * b - 4.0 * a * c;
            if disc < 0.0 {
                return false;
            }
            let sq = disc.sqrt();
            // Numerically stable pair of roots.
            let qq = -0.5 * (b + b.signum() * sq);
            let (r1, r2) = (qq / a, if qq != 0.0 { c / qq } else { -b / (2.0 * a) });
            keep(r1) || keep(r2)
        };
        match self.s {
            AnalyticSurface::Sphere { center, radius } => {
                let oc = o0 - center.as_dvec3();
                let r = radius as f64;
                quad(d.dot(d), 2.0 * oc.dot(d), oc.dot(oc) - r * r, &in_seg)
            }
            AnalyticSurface::Cylinder {
                radius,
                height,
                axis,
                capped,
            } => {
                let ax = axis.as_dvec3().normalize();
                let (a, h) = (radius as f64, 0.5 * height as f64);
                let (oy, dy) = (o0.dot(ax), d.dot(ax));
                let (op, dp) = (o0 - oy * ax, d - dy * ax);
                let side = |t: f64| in_seg(t) && (oy + t * dy).abs() <= h;
                if quad(dp.dot(dp), 2.0 * op.dot(dp), op.dot(op) - a * a, &side) {
                    return true;
                }
                capped
                    && dy != 0.0
                    && [h, -h].iter().any(|&yc| {
                        let t = (yc - oy) / dy;
                        in_seg(t) && (op + t * dp).length() <= a
                    })
            }
            AnalyticSurface::Cone {
                radius,
                height,
                axis,
                capped,
            } => {
                let ax = axis.as_dvec3().normalize();
                let (a, h) = (radius as f64, 0.5 * height as f64);
                let k = a / (2.0 * h);
                let (oy, dy) = (o0.dot(ax), d.dot(ax));
                let (op, dp) = (o0 - oy * ax, d - dy * ax);
                // ρ = k (h − y) on the side, y ∈ [−h, h]: |op + t dp|² = k² (h − oy − t dy)².
                let (c0, c1) = (h - oy, -dy);
                let side = |t: f64| in_seg(t) && (oy + t * dy).abs() <= h;
                if quad(
                    dp.dot(dp) - k * k * c1 * c1,
                    2.0 * (op.dot(dp) - k * k * c0 * c1),
                    op.dot(op) - k * k * c0 * c0,
                    &side,
                ) {
                    return true;
                }
                capped && dy != 0.0 && {
                    let t = (-h - oy) / dy;
                    in_seg(t) && (op + t * dp).length() <= a
                }
            }
            AnalyticSurface::Torus { .. } => self.trace(o0, o1),
            AnalyticSurface::Plane { .. } => false,
        }
    }

    /// Sphere tracing of the unsigned distance along `o0 → o1`.
    fn trace(&self, o0: DVec3, o1: DVec3) -> bool {
        let (c, r) = self.bounds();
        let d = o1 - o0;
        let len = d.length();
        if len == 0.0 {
            return false;
        }
        let u = d / len;
        // Clip to the bounding sphere first.
        let oc = o0 - c;
        let b = oc.dot(u);
        let disc = b * b - (oc.length_squared() - r * r);
        if disc < 0.0 {
            return false;
        }
        let sq = disc.sqrt();
        let (mut t, t1) = ((-b - sq).max(0.0), (-b + sq).min(len));
        let eps = HIT_REL * r;
        for _ in 0..MAX_STEPS {
            if t > t1 {
                return false;
            }
            let dist = self.distance(o0 + t * u);
            if dist < eps {
                return true;
            }
            t += dist;
        }
        true
    }

    /// Candidate curves in object space: (points, closed). Gaps (no contour at some parameter)
    /// split a curve into open pieces.
    fn candidates(&self, viewer: Viewer) -> Result<Vec<(Vec<DVec3>, bool)>, OutlineError> {
        if let Viewer::Eye(e) = viewer
            && self.contains(e)
        {
            return Err(OutlineError::EyeInside);
        }
        let circle = |c: DVec3, r: f64, n: DVec3| {
            let (u1, u2) = basis(n);
            let pts = (0..CURVE_SAMPLES)
                .map(|k| {
                    let t = TAU * k as f64 / CURVE_SAMPLES as f64;
                    c + r * (t.cos() * u1 + t.sin() * u2)
                })
                .collect::<Vec<_>>();
            (pts, true)
        };
        let line = |a: DVec3, b: DVec3| {
            let pts = (0..LINE_SAMPLES)
                .map(|k| a.lerp(b, k as f64 / (LINE_SAMPLES - 1) as f64))
                .collect::<Vec<_>>();
            (pts, false)
        };
        let mut out = Vec::new();
        match self.s {
            AnalyticSurface::Sphere { center, radius } => {
                let (c, r) = (center.as_dvec3(), radius as f64);
                match viewer {
                    Viewer::Dir(f) => out.push(circle(c, r, f)),
                    Viewer::Eye(e) => {
                        // The tangent cone from e touches the sphere on the circle at distance
                        // r²/d from the centre toward e, of radius r·√(1 − r²/d²).
                        let dv = e - c;
                        let d = dv.length();
                        let n = dv / d;
                        out.push(circle(
                            c + (r * r / d) * n,
                            r * (1.0 - (r / d).powi(2)).sqrt(),
                            n,
                        ));
                    }
                }
            }
            AnalyticSurface::Cylinder {
                radius,
                height,
                axis,
                ..
            } => {
                let ax = axis.as_dvec3().normalize();
                let (a, h) = (radius as f64, 0.5 * height as f64);
                out.push(circle(h * ax, a, ax));
                out.push(circle(-h * ax, a, ax));
                let (u1, u2) = basis(ax);
                // Side: radial normal u(φ); contour where u · (e − p) = 0 (u·e⊥ = a), or u ⟂ f.
                let (v, rhs) = match viewer {
                    Viewer::Eye(e) => (e - e.dot(ax) * ax, a),
                    Viewer::Dir(f) => (f - f.dot(ax) * ax, 0.0),
                };
                let q = v.length();
                if q > 1e-12 && rhs <= q {
                    let beta = v.dot(u2).atan2(v.dot(u1));
                    let off = (rhs / q).acos();
                    for phi in [beta + off, beta - off] {
                        let u = phi.cos() * u1 + phi.sin() * u2;
                        out.push(line(a * u - h * ax, a * u + h * ax));
                    }
                }
            }
            AnalyticSurface::Cone {
                radius,
                height,
                axis,
                ..
            } => {
                let ax = axis.as_dvec3().normalize();
                let (a, hh) = (radius as f64, height as f64);
                let apex = 0.5 * hh * ax;
                out.push(circle(-0.5 * hh * ax, a, ax));
                let (u1, u2) = basis(ax);
                // Side normal ∝ h·u(φ) + a·axis, constant along the generator through the apex:
                // contour where it is ⟂ (e − apex), or ⟂ f.
                let v = match viewer {
                    Viewer::Eye(e) => e - apex,
                    Viewer::Dir(f) => f,
                };
                let v_ax = v.dot(ax);
                let v_perp = v - v_ax * ax;
                let q = v_perp.length();
                if q > 1e-12 {
                    let c = -a * v_ax / (hh * q);
                    if c.abs() <= 1.0 {
                        let beta = v_perp.dot(u2).atan2(v_perp.dot(u1));
                        for phi in [beta + c.acos(), beta - c.acos()] {
                            let u = phi.cos() * u1 + phi.sin() * u2;
                            out.push(line(a * u - 0.5 * hh * ax, apex));
                        }
                    }
                }
            }
            AnalyticSurface::Torus { major, minor } => {
                let (rr, r) = (major as f64, minor as f64);
                // p = R u + r n, n = cos θ u + sin θ y. Contour: A cos θ + B sin θ = c with
                // (A, B, c) = (u·e − R, e_y, r) for an eye, (u·f, f_y, 0) for a direction:
                // θ = atan2(B, A) ± acos(c / √(A² + B²)), none where √(A² + B²) < c.
                let point = |phi: f64, sign: f64| -> Option<DVec3> {
                    let u = DVec3::new(phi.cos(), 0.0, phi.sin());
                    let (ca, cb, c) = match viewer {
                        Viewer::Eye(e) => (u.dot(e) - rr, e.y, r),
                        Viewer::Dir(f) => (u.dot(f), f.y, 0.0),
                    };
                    let rho = ca.hypot(cb);
                    if rho < 1e-12 || rho < c {
                        return None;
                    }
                    let theta = cb.atan2(ca) + sign * (c / rho).min(1.0).acos();
                    Some(rr * u + r * (theta.cos() * u + theta.sin() * DVec3::Y))
                };
                let step = TAU * (rr + r) / CURVE_SAMPLES as f64;
                for sign in [1.0, -1.0] {
                    out.extend(trace_branch(|phi| point(phi, sign), step));
                }
                // Seen orthographically at right angles to the axis, the whole tube circle at
                // the longitudes where u ⟂ f is contour (A = B = c = 0 there).
                if let Viewer::Dir(f) = viewer
                    && f.y.abs() < 1e-12
                {
                    let beta = f.z.atan2(f.x);
                    for phi in [beta + FRAC_PI_2, beta - FRAC_PI_2] {
                        let u = DVec3::new(phi.cos(), 0.0, phi.sin());
                        out.push(circle(rr * u, r, u.cross(DVec3::Y)));
                    }
                }
            }
            AnalyticSurface::Plane { .. } => {
                return Err(OutlineError::Unsupported(
                    "a plane has no bounded outline; give a reference mesh",
                ));
            }
        }
        Ok(out)
    }
}

/// Bisection steps locating where a contour branch ends (2^-40 of a sample step).
const BOUNDARY_BISECTIONS: usize = 40;

/// Refinement depth between two samples of a branch (2^16 points at most per interval).
const MAX_REFINE_DEPTH: u32 = 16;

/// Sample the contour branch `f(φ)` (`None` where it does not exist) over φ ∈ [0, 2π): closed if
/// it exists everywhere, else open pieces that run to the exact ends of their φ intervals (where
/// the branch meets its twin), refined wherever consecutive points are more than `2 step` apart
/// in space (a branch sweeping fast near a gap or a degenerate view).
fn trace_branch(f: impl Fn(f64) -> Option<DVec3>, step: f64) -> Vec<(Vec<DVec3>, bool)> {
    let m = CURVE_SAMPLES;
    let phi = |k: usize| TAU * k as f64 / m as f64;
    let vals: Vec<Option<DVec3>> = (0..m).map(|k| f(phi(k))).collect();
    fn refine(
        f: &impl Fn(f64) -> Option<DVec3>,
        (pa, a): (f64, DVec3),
        (pb, b): (f64, DVec3),
        step: f64,
        depth: u32,
        out: &mut Vec<DVec3>,
    ) {
        if depth >= MAX_REFINE_DEPTH || a.distance(b) <= 2.0 * step {
            return;
        }
        let pm = 0.5 * (pa + pb);
        if let Some(mid) = f(pm) {
            refine(f, (pa, a), (pm, mid), step, depth + 1, out);
            out.push(mid);
            refine(f, (pm, mid), (pb, b), step, depth + 1, out);
        }
    }
    // Where the branch starts to exist between an absent φ `lo` and a present φ `hi`.
    let boundary = |mut lo: f64, mut hi: f64| -> Option<(f64, DVec3)> {
        for _ in 0..BOUNDARY_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if f(mid).is_some() {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        f(hi).map(|p| (hi, p))
    };
    let Some(gap) = vals.iter().position(Option::is_none) else {
        let mut pts = Vec::with_capacity(m);
        for k in 0..m {
            let (a, b) = (
                vals[k].unwrap_or_default(),
                vals[(k + 1) % m].unwrap_or_default(),
            );
            pts.push(a);
            refine(&f, (phi(k), a), (phi(k + 1), b), step, 0, &mut pts);
        }
        return vec![(pts, true)];
    };
    // Walk once around from the first gap; φ runs past 2π, which cos and sin do not mind.
    let mut pieces = Vec::new();
    let mut cur: Vec<DVec3> = Vec::new();
    let mut last: Option<(f64, DVec3)> = None;
    for j in gap + 1..=gap + m {
        let (pj, vj) = (phi(j), vals[j % m]);
        match (last, vj) {
            (None, Some(v)) => {
                if let Some(b) = boundary(phi(j - 1), pj) {
                    cur.push(b.1);
                    refine(&f, b, (pj, v), step, 0, &mut cur);
                }
                cur.push(v);
                last = Some((pj, v));
            }
            (Some(l), Some(v)) => {
                refine(&f, l, (pj, v), step, 0, &mut cur);
                cur.push(v);
                last = Some((pj, v));
            }
            (Some(l), None) => {
                if let Some(b) = boundary(pj, l.0) {
                    refine(&f, l, b, step, 0, &mut cur);
                    cur.push(b.1);
                }
                pieces.push((std::mem::take(&mut cur), false));
                last = None;
            }
            (None, None) => {}
        }
    }
    pieces
}

/// Which instances draw the surface, with their object-from-world matrices.
struct Placed {
    world_from_object: DMat4,
    object_from_world: DMat4,
}

/// The outline of `surface`, drawn by each of `instances` (object space = the surface's space),
/// seen by `camera` in a `width × height` image.
pub fn analytic_outline(
    surface: &AnalyticSurface,
    instances: &[Instance],
    camera: &Camera,
    width: u32,
    height: u32,
) -> Result<AnalyticOutline, OutlineError> {
    let surf = Surface { s: *surface };
    let proj = Projector::new(camera, width, height);
    let placed: Vec<Placed> = instances
        .iter()
        .map(|i| {
            let m = i.world_from_object.as_dmat4();
            Placed {
                world_from_object: m,
                object_from_world: m.inverse(),
            }
        })
        .collect();
    let covered = |q: DVec2| {
        let (w0, w1) = proj.ray(q);
        placed.iter().any(|p| {
            surf.hits(
                p.object_from_world.transform_point3(w0),
                p.object_from_world.transform_point3(w1),
            )
        })
    };
    let mut out = AnalyticOutline::default();
    for p in &placed {
        let viewer = if camera.is_orthographic() {
            Viewer::Dir(
                p.object_from_world
                    .transform_vector3(camera.forward().as_dvec3())
                    .normalize(),
            )
        } else {
            Viewer::Eye(p.object_from_world.transform_point3(camera.eye.as_dvec3()))
        };
        for (pts, closed) in surf.candidates(viewer)? {
            let screen: Vec<Option<DVec2>> = pts
                .iter()
                .map(|&o| proj.to_screen(p.world_from_object.transform_point3(o)))
                .collect();
            let n = screen.len();
            if n < 2 {
                continue;
            }
            let mut on: Vec<bool> = (0..n)
                .map(|i| {
                    out.candidates += 1;
                    let (prev, next) = if closed {
                        ((i + n - 1) % n, (i + 1) % n)
                    } else {
                        (i.saturating_sub(1), (i + 1).min(n - 1))
                    };
                    let (Some(q), Some(a), Some(b)) = (screen[i], screen[prev], screen[next])
                    else {
                        return false;
                    };
                    let Some(t) = (b - a).try_normalize() else {
                        return false;
                    };
                    let nrm = t.perp();
                    let hit = PROBES_PX
                        .iter()
                        .any(|&d| covered(q + d * nrm) != covered(q - d * nrm));
                    out.on_outline += hit as usize;
                    hit
                })
                .collect();
            if !closed {
                // An open candidate ends on another candidate (a rim, the apex): a corner of the
                // outline, where no probe pair disagrees. It belongs to the outline with its
                // neighbour.
                on[0] |= on[1];
                on[n - 1] |= on[n - 2];
            }
            let last = if closed { n } else { n - 1 };
            for i in 0..last {
                let j = (i + 1) % n;
                if let (true, true, Some(a), Some(b)) = (on[i], on[j], screen[i], screen[j])
                    && a.distance(b) <= MAX_JOIN_PX
                {
                    out.segments.push([a, b]);
                }
            }
        }
    }
    Ok(out)
}

/// Whether `p` (world) is inside the solid of `surface` drawn by any of `instances`.
pub fn inside_surface(surface: &AnalyticSurface, instances: &[Instance], p: DVec3) -> bool {
    let surf = Surface { s: *surface };
    instances.iter().any(|i| {
        let o = i.world_from_object.as_dmat4().inverse().transform_point3(p);
        surf.contains(o)
    })
}

/// Whether `surface` has an outline this module can draw.
pub fn supported(surface: &AnalyticSurface) -> bool {
    !matches!(surface, AnalyticSurface::Plane { .. })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_ray_hits_and_misses() {
        let s = Surface {
            s: AnalyticSurface::Sphere {
                center: glam::Vec3::ZERO,
                radius: 1.0,
            },
        };
        let z0 = DVec3::new(0.0, 0.0, 5.0);
        let z1 = DVec3::new(0.0, 0.0, -5.0);
        assert!(s.hits(z0 + 0.999 * DVec3::X, z1 + 0.999 * DVec3::X));
        assert!(!s.hits(z0 + 1.001 * DVec3::X, z1 + 1.001 * DVec3::X));
    }

    #[test]
    fn torus_ray_through_the_hole_misses() {
        let s = Surface {
            s: AnalyticSurface::Torus {
                major: 1.0,
                minor: 0.25,
            },
        };
        let (a, b) = (DVec3::new(0.0, 5.0, 0.0), DVec3::new(0.0, -5.0, 0.0));
        assert!(!s.hits(a, b));
        assert!(!s.hits(a + 0.74 * DVec3::X, b + 0.74 * DVec3::X));
        assert!(s.hits(a + 0.76 * DVec3::X, b + 0.76 * DVec3::X));
        assert!(s.hits(a + 1.24 * DVec3::X, b + 1.24 * DVec3::X));
        assert!(!s.hits(a + 1.26 * DVec3::X, b + 1.26 * DVec3::X));
    }

    #[test]
    fn quadric_ray_tests_agree_with_sphere_tracing() {
        let surfaces = [
            AnalyticSurface::Cylinder {
                radius: 1.0,
                height: 2.0,
                axis: glam::Vec3::Y,
                capped: true,
            },
            AnalyticSurface::Cylinder {
                radius: 1.0,
                height: 2.0,
                axis: glam::Vec3::new(0.3, 1.0, 0.2).normalize(),
                capped: false,
            },
            AnalyticSurface::Cone {
                radius: 1.0,
                height: 2.0,
                axis: glam::Vec3::Y,
                capped: true,
            },
            AnalyticSurface::Cone {
                radius: 1.0,
                height: 2.0,
                axis: glam::Vec3::Y,
                capped: false,
            },
            AnalyticSurface::Sphere {
                center: glam::Vec3::new(0.1, 0.2, 0.0),
                radius: 1.0,
            },
        ];
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for s in surfaces {
            let s = Surface { s };
            let mut agree = 0;
            for _ in 0..400 {
                let a = DVec3::new(rnd(), rnd(), rnd()) * 3.0;
                let b = DVec3::new(rnd(), rnd(), rnd()) * 3.0;
                agree += (s.hits(a, b) == s.trace(a, b)) as usize;
            }
            // Grazing rays may differ by the tracer's tolerance; random ones practically never.
            assert!(agree >= 398, "{:?}: {agree}/400", s.s);
        }
    }
}
