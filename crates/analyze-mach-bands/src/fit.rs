//! Least-squares fits through the pixels on one side of an edge, so each side is extrapolated
//! from its own pixels to the crossing point.
//!
//! A straight line fitted to k pixels of a curved profile has the slope of the profile near the
//! fit's centre, not at the edge: the slope is off by about I″ · k/2 per side (docs/model.md
//! §4.1). [`Poly`] models the curvature instead: a polynomial of degree up to [`MAX_DEGREE`] in
//! the distance from the crossing, whose value and first derivative at distance 0 are the side's
//! value and slope at the edge. Invariant: a fit exists only for at least as many distinct
//! positions as it has coefficients (a line: two), and then reproduces any polynomial data of
//! its degree to rounding.

use std::cmp::Ordering;

/// A fitted line `value(t) = intercept + slope · (t − t0)`, centred at the samples' mean `t0`
/// for conditioning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// Mean sample position.
    pub t0: f64,
    /// Value at `t0`.
    pub intercept: f64,
    /// Slope (value per pixel).
    pub slope: f64,
}

impl Line {
    /// Least-squares fit through `(t, value)` samples; `None` for fewer than two distinct
    /// positions or a non-finite sample.
    pub fn fit(samples: &[(f64, f64)]) -> Option<Self> {
        if samples.len() < 2
            || samples
                .iter()
                .any(|(t, v)| !t.is_finite() || !v.is_finite())
        {
            return None;
        }
        let n = samples.len() as f64;
        let t0 = samples.iter().map(|s| s.0).sum::<f64>() / n;
        let v0 = samples.iter().map(|s| s.1).sum::<f64>() / n;
        let (mut stt, mut stv) = (0.0, 0.0);
        for &(t, v) in samples {
            stt += (t - t0) * (t - t0);
            stv += (t - t0) * (v - v0);
        }
        if stt <= 0.0 {
            return None;
        }
        Some(Self {
            t0,
            intercept: v0,
            slope: stv / stt,
        })
    }

    /// The line's value at `t`.
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        self.intercept + self.slope * (t - self.t0)
    }
}

/// Highest polynomial degree [`Poly::fit`] accepts. Near a Phong highlight the curvature itself
/// changes within a few pixels, and a cubic through 8 of them misreads the slope at the edge by
/// 1–2e-5 per pixel (one sign on both sides, so the jump doubles it); a quartic follows that
/// change, and the 1–2 ulp rounding of the samples it amplifies in the extrapolated slope stays
/// near 1e-6 per pixel. On the fixture meshes (400 px) this took the share of Phong crossings
/// within the required accuracy from 89–96 % (cubic) to 99–100 %.
pub const MAX_DEGREE: usize = 4;

/// The degree used for `n` samples when up to `max_degree` is allowed: as high as the samples
/// determine (a line through 2, a quadratic through 3, a cubic through 4, a quartic through 5
/// or more, up to `max_degree`), at least 1.
/// A short side of a strongly curved profile is better read by the polynomial through its few
/// samples than by a line, whose slope is that of the profile half a run away.
#[inline]
pub fn degree_for(n: usize, max_degree: usize) -> usize {
    max_degree.min(MAX_DEGREE).min(n.saturating_sub(1)).max(1)
}

/// Relative part of [`residual_tolerance`]: the analyzer renders Phong with the scalar model, so
/// rendered values are f32 rounded to 1–2 ulp (6e-8 relative each); 2.5e-7 (~4 ulp of the
/// largest value) is above that noise, and a run whose quartic leaves more is taken to bend
/// (a kink, or curvature the polynomial does not follow) and shortened. Looser tolerances let
/// such runs through: 2e-6 left 1.4 % of the sphere's Phong crossings outside the required
/// accuracy, 2.5e-7 0.3 %.
pub const RESIDUAL_REL: f64 = 2.5e-7;
/// Absolute part, for values near zero.
pub const RESIDUAL_ABS: f64 = 1e-9;

/// How far from its fit a sample may lie before the run is taken to cross a kink:
/// [`RESIDUAL_REL`] of the largest |value| plus [`RESIDUAL_ABS`].
pub fn residual_tolerance(samples: &[(f64, f64)]) -> f64 {
    // The largest |value| by `>`: the same as folding `f64::max` from +0 (each |value| is +0 or
    // more, or NaN, which neither takes).
    let largest = samples.iter().fold(0.0f64, |m, s| {
        let a = s.1.abs();
        if a > m { a } else { m }
    });
    RESIDUAL_REL * largest + RESIDUAL_ABS
}

/// A polynomial `value(t) = Σ c_i ((t − origin) / scale)^i` fitted by least squares, read at its
/// origin (the crossing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Poly {
    /// Where the polynomial is read: the crossing, in pixels along the scanline.
    pub origin: f64,
    /// The largest distance of a sample from the origin (the unit of the fit's variable).
    pub scale: f64,
    /// Coefficients in powers of `(t − origin) / scale`, degree + 1 of them (unused ones 0).
    pub coeffs: [f64; MAX_DEGREE + 1],
    /// The degree fitted.
    pub degree: usize,
    /// Samples fitted.
    pub samples: usize,
}

impl Poly {
    /// Least-squares fit of degree `degree` (≤ [`MAX_DEGREE`]) through `(t, value)` samples, in
    /// powers of the distance from `origin`; `None` for fewer than `degree + 1` samples, a
    /// non-finite sample or origin, or positions that do not determine the coefficients.
    pub fn fit(samples: &[(f64, f64)], origin: f64, degree: usize) -> Option<Self> {
        if degree > MAX_DEGREE
            || samples.len() < degree + 1
            || !origin.is_finite()
            || samples
                .iter()
                .any(|(t, v)| !t.is_finite() || !v.is_finite())
        {
            return None;
        }
        Self::fit_finite(samples, origin, degree)
    }

    /// [`Self::fit`] of samples and an origin the caller found finite, `degree` ≤
    /// [`MAX_DEGREE`] and at least `degree + 1` samples.
    fn fit_finite(samples: &[(f64, f64)], origin: f64, degree: usize) -> Option<Self> {
        // The largest |t − origin|: for finite values (each ≥ +0) taking the larger by `>` is
        // `f64::max`, bit for bit.
        let scale = samples.iter().fold(0.0f64, |m, s| {
            let d = (s.0 - origin).abs();
            if d > m { d } else { m }
        });
        if scale <= 0.0 {
            return None;
        }
        let coeffs = match degree + 1 {
            1 => solve::<1>(samples, origin, scale),
            2 => solve::<2>(samples, origin, scale),
            3 => solve::<3>(samples, origin, scale),
            4 => solve::<4>(samples, origin, scale),
            _ => solve::<5>(samples, origin, scale),
        }?;
        coeffs.iter().all(|c| c.is_finite()).then_some(Self {
            origin,
            scale,
            coeffs,
            degree,
            samples: samples.len(),
        })
    }

    /// The fit of the longest leading run of `samples` (ordered from the crossing outward, at
    /// least `min_samples` of them) that the polynomial of its degree ([`degree_for`] with
    /// `max_degree`) follows to within [`residual_tolerance`], or that it interpolates: a kink inside the primitive (a
    /// shadow terminator, the edge of a highlight's `max(0, ·)`) is not a polynomial, and a fit
    /// across it would carry its bend to the crossing, so the run stops short of it. When no
    /// run passes, the shortest run's fit. `None` when not even that fits. (A kink within the
    /// first `max_degree + 1` samples is not detected.)
    pub fn fit_smooth(
        samples: &[(f64, f64)],
        origin: f64,
        max_degree: usize,
        min_samples: usize,
    ) -> Option<Self> {
        // `Self::fit` gives no fit for a run holding a non-finite sample: the runs up to the
        // first such sample are the ones tried.
        let finite = samples
            .iter()
            .position(|(t, v)| !t.is_finite() || !v.is_finite())
            .unwrap_or(samples.len());
        Self::fit_smooth_before(samples, finite, origin, max_degree, min_samples)
    }

    /// [`Self::fit_smooth`] of samples the caller found finite, every one.
    pub(crate) fn fit_smooth_finite(
        samples: &[(f64, f64)],
        origin: f64,
        max_degree: usize,
        min_samples: usize,
    ) -> Option<Self> {
        debug_assert!(samples.iter().all(|(t, v)| t.is_finite() && v.is_finite()));
        Self::fit_smooth_before(samples, samples.len(), origin, max_degree, min_samples)
    }

    /// [`Self::fit_smooth`] where `finite` is the index of the first non-finite sample (or
    /// their count).
    fn fit_smooth_before(
        samples: &[(f64, f64)],
        finite: usize,
        origin: f64,
        max_degree: usize,
        min_samples: usize,
    ) -> Option<Self> {
        let tol = residual_tolerance(samples);
        let lo = min_samples.max(2).min(samples.len());
        // Nor any fit when the origin is not finite.
        let finite = if origin.is_finite() { finite } else { 0 };
        let mut last = None;
        for n in (lo..=finite).rev() {
            let run = &samples[..n];
            let degree = degree_for(n, max_degree);
            if n < degree + 1 {
                continue;
            }
            let Some(p) = Self::fit_finite(run, origin, degree) else {
                continue;
            };
            // A run its polynomial interpolates has no residual to judge: taken as it is.
            let exact = n <= p.degree + 1;
            if exact || p.follows(run, tol) {
                return Some(p);
            }
            last = Some(p);
        }
        last
    }

    /// The fitted value at the origin.
    #[inline]
    pub fn value(&self) -> f64 {
        self.coeffs[0]
    }

    /// The fitted first derivative (value per pixel) at the origin.
    #[inline]
    pub fn slope(&self) -> f64 {
        self.coeffs[1] / self.scale
    }

    /// Whether every sample lies within `tol` of the polynomial (`|at(t) − v| ≤ tol`), the
    /// polynomial evaluated as [`Self::at`] does, its degree a constant so that the loop
    /// unrolls.
    fn follows(&self, samples: &[(f64, f64)], tol: f64) -> bool {
        match self.degree {
            0 => self.follows_deg::<0>(samples, tol),
            1 => self.follows_deg::<1>(samples, tol),
            2 => self.follows_deg::<2>(samples, tol),
            3 => self.follows_deg::<3>(samples, tol),
            _ => self.follows_deg::<4>(samples, tol),
        }
    }

    fn follows_deg<const D: usize>(&self, samples: &[(f64, f64)], tol: f64) -> bool {
        debug_assert_eq!(self.degree, D);
        samples.iter().all(|&(t, v)| {
            let u = (t - self.origin) / self.scale;
            let at = self.coeffs[..=D]
                .iter()
                .rev()
                .fold(0.0, |acc, c| acc * u + c);
            (at - v).abs() <= tol
        })
    }

    /// The fitted value at `t`.
    pub fn at(&self, t: f64) -> f64 {
        let u = (t - self.origin) / self.scale;
        self.coeffs[..=self.degree]
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * u + c)
    }
}

/// The least-squares coefficients of the polynomial with `M` coefficients through `samples`, in
/// powers of `u = (t − origin) / scale`; `None` when the positions do not determine them.
///
/// Normal equations `A c = b` with `A_ij = Σ u^(i+j)`, `b_i = Σ u^i v`, u in [−1, 1]: `A_ij`
/// depends on `i + j` only, so each of the `2M − 1` power sums is formed once (sample by sample,
/// as every entry holding it would be) and read into every entry that holds it. `M` is a
/// constant so that the loops unroll.
fn solve<const M: usize>(
    samples: &[(f64, f64)],
    origin: f64,
    scale: f64,
) -> Option<[f64; MAX_DEGREE + 1]> {
    let mut sums = [0.0f64; 2 * MAX_DEGREE + 1];
    let mut rhs = [0.0f64; MAX_DEGREE + 1];
    for &(t, v) in samples {
        let u = (t - origin) / scale;
        let mut pw = [1.0f64; 2 * MAX_DEGREE + 1];
        for k in 1..2 * M - 1 {
            pw[k] = pw[k - 1] * u;
        }
        for k in 0..2 * M - 1 {
            sums[k] += pw[k];
        }
        for i in 0..M {
            rhs[i] += pw[i] * v;
        }
    }
    let mut a = [[0.0f64; MAX_DEGREE + 2]; MAX_DEGREE + 1];
    for (i, row) in a.iter_mut().enumerate().take(M) {
        row[..M].copy_from_slice(&sums[i..i + M]);
        row[M] = rhs[i];
    }
    // Gaussian elimination with partial pivoting; a pivot below RANK_FLOOR of the matrix's
    // largest entry means the positions do not determine the coefficients.
    const RANK_FLOOR: f64 = 1e-12;
    // The matrix holds the power sums and nothing else (`A_ij` = `sums[i + j]`), so its
    // largest |entry| is theirs: the same set of values, whose `f64::max` does not depend on
    // the order.
    let amax = sums[..2 * M - 1].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for col in 0..M {
        // The last of the largest |a[i][col]| (i ≥ col), as `Iterator::max_by` picks it.
        let mut piv = col;
        for i in col + 1..M {
            if a[i][col].abs().total_cmp(&a[piv][col].abs()) != Ordering::Less {
                piv = i;
            }
        }
        if a[piv][col].abs() <= RANK_FLOOR * amax {
            return None;
        }
        a.swap(col, piv);
        for r in col + 1..M {
            let f = a[r][col] / a[col][col];
            // The whole row: columns before `col` are never read again (the pivots read column
            // `col` on, the back substitution the entries right of the diagonal), and each
            // column's update reads only that column, so updating them too changes no value
            // that is read, and the fixed length unrolls.
            for k in 0..=M {
                a[r][k] -= f * a[col][k];
            }
        }
    }
    let mut coeffs = [0.0f64; MAX_DEGREE + 1];
    for i in (0..M).rev() {
        let mut s = a[i][M];
        for k in i + 1..M {
            s -= a[i][k] * coeffs[k];
        }
        coeffs[i] = s / a[i][i];
    }
    Some(coeffs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rounding of f64 normal equations over a handful of samples of size ~1.
    const EXACT: f64 = 1e-9;

    /// The normal equations entry by entry (every `A_ij` summed sample by sample on its own),
    /// then the elimination of [`solve`]: the form `solve` must match bit for bit.
    fn solve_by_entries(
        samples: &[(f64, f64)],
        origin: f64,
        scale: f64,
        m: usize,
    ) -> Option<[f64; MAX_DEGREE + 1]> {
        let mut a = [[0.0f64; MAX_DEGREE + 2]; MAX_DEGREE + 1];
        for &(t, v) in samples {
            let u = (t - origin) / scale;
            let mut pw = [1.0f64; 2 * MAX_DEGREE + 1];
            for k in 1..pw.len() {
                pw[k] = pw[k - 1] * u;
            }
            for (i, row) in a.iter_mut().enumerate().take(m) {
                for (j, x) in row.iter_mut().enumerate().take(m) {
                    *x += pw[i + j];
                }
                row[m] += pw[i] * v;
            }
        }
        const RANK_FLOOR: f64 = 1e-12;
        let amax = a
            .iter()
            .take(m)
            .flat_map(|r| r.iter().take(m))
            .fold(0.0f64, |x, y| x.max(y.abs()));
        for col in 0..m {
            let piv = (col..m).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
            if a[piv][col].abs() <= RANK_FLOOR * amax {
                return None;
            }
            a.swap(col, piv);
            for r in col + 1..m {
                let f = a[r][col] / a[col][col];
                for k in col..=m {
                    a[r][k] -= f * a[col][k];
                }
            }
        }
        let mut coeffs = [0.0f64; MAX_DEGREE + 1];
        for i in (0..m).rev() {
            let mut s = a[i][m];
            for k in i + 1..m {
                s -= a[i][k] * coeffs[k];
            }
            coeffs[i] = s / a[i][i];
        }
        Some(coeffs)
    }

    /// Pseudo-random numbers in [0, 1) from `seed` (a 64-bit linear congruential generator's
    /// top 53 bits), the same sequence on every run.
    fn uniform(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Forming each power sum once gives the bits of the entry-by-entry normal equations, for
    /// every degree, on irregular samples (and `None` on the same rank-deficient ones).
    #[test]
    fn the_power_sums_give_the_entry_by_entry_fit_bit_for_bit() {
        let mut next = uniform(987_654_321u64);
        for case in 0..200 {
            let n = 1 + case % 9;
            let origin = 10.0 + next();
            let samples: Vec<(f64, f64)> = (0..n)
                .map(|i| (origin + 0.5 + i as f64 * (0.5 + next()), 0.3 + next() * 0.1))
                .collect();
            let scale = samples
                .iter()
                .map(|s| (s.0 - origin).abs())
                .fold(0.0, f64::max);
            let bits = |c: Option<[f64; MAX_DEGREE + 1]>| c.map(|c| c.map(f64::to_bits));
            for m in 1..=MAX_DEGREE + 1 {
                let got = match m {
                    1 => solve::<1>(&samples, origin, scale),
                    2 => solve::<2>(&samples, origin, scale),
                    3 => solve::<3>(&samples, origin, scale),
                    4 => solve::<4>(&samples, origin, scale),
                    _ => solve::<5>(&samples, origin, scale),
                };
                let want = solve_by_entries(&samples, origin, scale, m);
                assert_eq!(bits(got), bits(want), "case {case}, {m} coefficients");
            }
        }
    }

    /// [`Poly::fit`] as defined: every check on every call, the scale by `f64::max`, the
    /// entry-by-entry normal equations and their elimination.
    fn fit_by_definition(samples: &[(f64, f64)], origin: f64, degree: usize) -> Option<Poly> {
        if degree > MAX_DEGREE
            || samples.len() < degree + 1
            || !origin.is_finite()
            || samples
                .iter()
                .any(|(t, v)| !t.is_finite() || !v.is_finite())
        {
            return None;
        }
        let scale = samples
            .iter()
            .map(|s| (s.0 - origin).abs())
            .fold(0.0, f64::max);
        if scale <= 0.0 {
            return None;
        }
        let coeffs = solve_by_entries(samples, origin, scale, degree + 1)?;
        coeffs.iter().all(|c| c.is_finite()).then_some(Poly {
            origin,
            scale,
            coeffs,
            degree,
            samples: samples.len(),
        })
    }

    /// [`Poly::fit_smooth`] as defined: [`fit_by_definition`] of every run from the longest
    /// down, the tolerance by `f64::max`.
    fn fit_smooth_by_definition(
        samples: &[(f64, f64)],
        origin: f64,
        max_degree: usize,
        min_samples: usize,
    ) -> Option<Poly> {
        let tol =
            RESIDUAL_REL * samples.iter().map(|s| s.1.abs()).fold(0.0, f64::max) + RESIDUAL_ABS;
        let lo = min_samples.max(2).min(samples.len());
        let mut last = None;
        for n in (lo..=samples.len()).rev() {
            let run = &samples[..n];
            let Some(p) = fit_by_definition(run, origin, degree_for(n, max_degree)) else {
                continue;
            };
            if n <= p.degree + 1 || run.iter().all(|&(t, v)| (p.at(t) - v).abs() <= tol) {
                return Some(p);
            }
            last = Some(p);
        }
        last
    }

    /// Every field of a fit, floats as bits.
    fn fit_bits(p: Option<Poly>) -> Option<(u64, u64, [u64; MAX_DEGREE + 1], usize, usize)> {
        p.map(|p| {
            (
                p.origin.to_bits(),
                p.scale.to_bits(),
                p.coeffs.map(f64::to_bits),
                p.degree,
                p.samples,
            )
        })
    }

    /// `Poly::fit` and `Poly::fit_smooth` (which checks the samples once and fits the runs
    /// before the first non-finite one) give the bits of their definitions, on smooth and
    /// kinked profiles, with non-finite samples and origins, repeated and coincident positions,
    /// every degree and run length.
    #[test]
    fn the_fits_have_the_bits_of_their_definitions() {
        let mut next = uniform(123_456_789u64);
        for case in 0..3000 {
            let n = case % 13;
            let origin = match case % 97 {
                0 => f64::NAN,
                1 => f64::INFINITY,
                _ => 20.0 + next(),
            };
            let dir = if case % 2 == 0 { 1.0 } else { -1.0 };
            let kink = 1.0 + 8.0 * next();
            let mut samples: Vec<(f64, f64)> = (0..n)
                .map(|i| {
                    let u = i as f64 + 0.5;
                    let v = 0.4 + 0.01 * u - 3e-4 * u * u
                        + if u > kink { 2e-3 * (u - kink) } else { 0.0 }
                        + 1e-7 * next();
                    (20.5 + dir * i as f64, v)
                })
                .collect();
            match case % 11 {
                0 if n > 0 => samples[(case / 11) % n].1 = f64::NAN,
                1 if n > 0 => samples[(case / 11) % n].0 = f64::INFINITY,
                2 if n > 1 => samples[1].0 = samples[0].0,
                3 => samples.iter_mut().for_each(|s| s.0 = 20.5),
                4 => samples.iter_mut().for_each(|s| s.1 = -0.0),
                _ => {}
            }
            for degree in 0..=MAX_DEGREE + 1 {
                assert_eq!(
                    fit_bits(Poly::fit(&samples, origin, degree)),
                    fit_bits(fit_by_definition(&samples, origin, degree)),
                    "case {case}, degree {degree}"
                );
            }
            for (max_degree, min_samples) in [(4, 2), (3, 2), (1, 2), (4, 5), (2, 0), (9, 20)] {
                assert_eq!(
                    fit_bits(Poly::fit_smooth(&samples, origin, max_degree, min_samples)),
                    fit_bits(fit_smooth_by_definition(
                        &samples,
                        origin,
                        max_degree,
                        min_samples
                    )),
                    "case {case}, up to degree {max_degree}, at least {min_samples}"
                );
                if samples.iter().all(|(t, v)| t.is_finite() && v.is_finite()) {
                    assert_eq!(
                        fit_bits(Poly::fit_smooth_finite(
                            &samples,
                            origin,
                            max_degree,
                            min_samples
                        )),
                        fit_bits(Poly::fit_smooth(&samples, origin, max_degree, min_samples)),
                        "case {case}, finite, up to degree {max_degree}, at least {min_samples}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_cubic_is_reproduced_and_read_at_the_origin() {
        let f = |t: f64| {
            0.3 - 0.02 * (t - 10.2) + 4e-3 * (t - 10.2).powi(2) - 1e-4 * (t - 10.2).powi(3)
        };
        let s: Vec<(f64, f64)> = (0..8)
            .map(|i| (10.5 + i as f64, f(10.5 + i as f64)))
            .collect();
        let p = Poly::fit(&s, 10.2, 3).expect("fit");
        assert!((p.value() - 0.3).abs() < EXACT, "{p:?}");
        assert!((p.slope() + 0.02).abs() < EXACT, "{p:?}");
        assert!((p.at(14.0) - f(14.0)).abs() < EXACT);
        // A line through the same curved data is biased at the origin: what Poly removes.
        let l = Line::fit(&s).expect("line");
        assert!((l.slope + 0.02).abs() > 1e-2);
    }

    #[test]
    fn a_kink_inside_the_run_is_left_out() {
        // Smooth up to 5.2 px from the crossing, then bent by a slope change of 0.01 / px.
        let f =
            |u: f64| 0.5 + 0.02 * u - 1e-3 * u * u + if u > 5.2 { 0.01 * (u - 5.2) } else { 0.0 };
        let s: Vec<(f64, f64)> = (0..8)
            .map(|i| (i as f64 + 0.5, f(i as f64 + 0.5)))
            .collect();
        let p = Poly::fit_smooth(&s, 0.0, 3, 2).expect("fit");
        assert!((p.slope() - 0.02).abs() < 1e-6, "{p:?}");
        assert!((p.value() - 0.5).abs() < 1e-7, "{p:?}");
        let through = Poly::fit(&s, 0.0, 3).expect("fit");
        assert!((through.slope() - 0.02).abs() > 1e-4, "{through:?}");
    }

    #[test]
    fn too_few_or_coincident_samples_give_no_fit() {
        assert!(Poly::fit(&[(1.0, 1.0), (2.0, 2.0)], 0.0, 2).is_none());
        assert!(Poly::fit(&[(1.0, 1.0), (1.0, 2.0), (1.0, 3.0)], 0.0, 2).is_none());
        assert!(Poly::fit(&[(1.0, f64::NAN), (2.0, 2.0)], 0.0, 1).is_none());
        assert!(Poly::fit(&[(1.0, 1.0), (2.0, 2.0)], 0.0, 4).is_none());
        assert_eq!(degree_for(2, 3), 1);
        assert_eq!(degree_for(3, 3), 2);
        assert_eq!(degree_for(4, 3), 3);
        assert_eq!(degree_for(9, 3), 3);
        assert_eq!(degree_for(9, 1), 1);
    }
}
