//! Shared measures for the analyzers: summary statistics over samples. Invariant: non-finite
//! samples are ignored, and an empty sample gives `None`/zero counts rather than NaN.

/// Summary of a sample of values.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Summary {
    /// Number of finite samples.
    pub count: usize,
    /// Mean.
    pub mean: f64,
    /// Largest value.
    pub max: f64,
    /// Smallest value.
    pub min: f64,
    /// Population standard deviation.
    pub std: f64,
}

/// Summarise the finite values of `xs` (count 0 and zeros for an empty sample).
pub fn summarize(xs: impl IntoIterator<Item = f64>) -> Summary {
    let mut n = 0usize;
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in xs.into_iter().filter(|x| x.is_finite()) {
        n += 1;
        sum += x;
        sum2 += x * x;
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if n == 0 {
        return Summary::default();
    }
    let mean = sum / n as f64;
    let var = (sum2 / n as f64 - mean * mean).max(0.0);
    Summary {
        count: n,
        mean,
        max: hi,
        min: lo,
        std: var.sqrt(),
    }
}

/// The `q`-quantile (q in [0, 1]) of the finite values, by linear interpolation between order
/// statistics (type 7, as numpy's default). `None` for an empty sample.
pub fn quantile(xs: &[f64], q: f64) -> Option<f64> {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let h = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let i = h.floor() as usize;
    let j = (i + 1).min(v.len() - 1);
    Some(v[i] + (h - i as f64) * (v[j] - v[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_and_quantile_of_a_known_sample() {
        let s = summarize([1.0, 2.0, 3.0, 4.0, f64::NAN]);
        assert_eq!((s.count, s.mean, s.min, s.max), (4, 2.5, 1.0, 4.0));
        assert!((s.std - 1.25f64.sqrt()).abs() < 1e-12);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.5), Some(2.5));
        assert_eq!(quantile(&[], 0.5), None);
        assert_eq!(summarize(std::iter::empty()).count, 0);
    }
}
