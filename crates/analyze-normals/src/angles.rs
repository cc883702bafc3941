//! Angles between directions, and the largest angle within a set of directions. Invariant: every
//! angle is `atan2(|a × b|, a · b)` in f64, which keeps ~1e-16 rad near 0 and near π (acos of the
//! dot product loses half the digits there: 1e-8 rad is below its resolution).

use glam::DVec3;

/// Largest set of directions whose widest pair [`max_pairwise_angle`] finds exactly (all pairs:
/// 130 816 dot products at this size, a few tens of microseconds). Stars larger than this occur
/// only at degenerate fans (a pole with hundreds of segments); they get a bound instead.
pub const PAIRWISE_EXACT_MAX: usize = 512;

/// Angle (radians, in [0, π]) between `a` and `b`; neither needs unit length. Zero if either is
/// zero.
#[inline]
pub fn angle(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// The widest angle between two of the unit vectors `v` (0 for fewer than two), and whether it is
/// exact. Up to [`PAIRWISE_EXACT_MAX`] vectors every pair is tried; beyond that a double sweep
/// (the vector farthest from the first, then the one farthest from that) gives a lower bound of at
/// least half the true value.
pub fn max_pairwise_angle(v: &[DVec3]) -> (f64, bool) {
    if v.len() < 2 {
        return (0.0, true);
    }
    // The widest pair of unit vectors has the smallest dot product; the angle of that one pair is
    // then measured accurately.
    let farthest_from = |a: DVec3| {
        v.iter()
            .copied()
            .min_by(|x, y| a.dot(*x).total_cmp(&a.dot(*y)))
            .unwrap_or(a)
    };
    if v.len() > PAIRWISE_EXACT_MAX {
        let b = farthest_from(v[0]);
        let c = farthest_from(b);
        return (angle(b, c), false);
    }
    let (mut best, mut pair) = (f64::INFINITY, (v[0], v[0]));
    for i in 0..v.len() {
        for j in i + 1..v.len() {
            let d = v[i].dot(v[j]);
            if d < best {
                best = d;
                pair = (v[i], v[j]);
            }
        }
    }
    (angle(pair.0, pair.1), true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analytic_angles_of_known_pairs() {
        assert_eq!(angle(DVec3::X, DVec3::X), 0.0);
        assert!((angle(DVec3::X, DVec3::Y) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((angle(DVec3::X, -DVec3::X) - std::f64::consts::PI).abs() < 1e-15);
        // 1e-9 rad apart: acos(cos 1e-9) would give 0 in f64.
        let t = 1e-9f64;
        let a = angle(DVec3::X, DVec3::new(t.cos(), t.sin(), 0.0));
        assert!((a - t).abs() < 1e-20, "{a}");
        let fan: Vec<DVec3> = (0..8)
            .map(|k| {
                let phi = k as f64 * 0.1;
                DVec3::new(phi.cos(), phi.sin(), 0.0)
            })
            .collect();
        let (w, exact) = max_pairwise_angle(&fan);
        assert!(exact && (w - 0.7).abs() < 1e-12, "{w}");
    }
}
