//! Least-squares lines through the pixels on one side of an edge, so each side is extrapolated
//! from its own pixels to the crossing point. Invariant: a fit exists only for two or more
//! samples at distinct positions, and then reproduces any exactly linear data to rounding.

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
