//! The statistics every evaluation reports, in one place: proportions with Wilson score
//! intervals (and the rule of three when nothing happened), means with Student t intervals, and
//! quantiles taken exactly from the sorted values.
//!
//! ```
//! use gridnav::eval::stats::{wilson, mean_interval, quantile};
//! let (lo, hi) = wilson(190, 200);
//! assert!(lo < 0.95 && 0.95 < hi);
//! let m = mean_interval(&[1.0, 2.0, 3.0, 4.0]).unwrap();
//! assert!((m.mean - 2.5).abs() < 1e-12 && m.ci[0] < 2.5 && m.ci[1] > 2.5);
//! assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.5), 3.0);
//! ```

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// The two-sided 95 % normal quantile.
const Z95: f64 = 1.959_963_984_540_054;

/// Wilson's 95 % score interval for `k` successes in `n` trials (Wilson, JASA 1927); `[0, 1]`
/// when `n` is 0.
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The rule of three: with no event in `n` trials, the rate is below `3 / n` with 95 %
/// confidence (Hanley & Lippman-Hand, JAMA 1983).
pub fn rule_of_three(n: usize) -> Option<f64> {
    (n > 0).then(|| (3.0 / n as f64).min(1.0))
}

/// Mean, sample standard deviation (0 for one value), smallest and largest; `None` for none.
pub fn mean_sd_range(values: &[f64]) -> Option<(f64, f64, f64, f64)> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let var =
        if n > 1 { values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
    let min = values.iter().cloned().fold(f64::INFINITY, f64::min);
    let max = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    Some((mean, var.sqrt(), min, max))
}

/// A mean with its 95 % Student t interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeanInterval {
    pub mean: f64,
    pub ci: [f64; 2],
}

/// The mean of `values` and its 95 % t interval (the interval is the mean itself for one value);
/// `None` for none.
pub fn mean_interval(values: &[f64]) -> Option<MeanInterval> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return Some(MeanInterval { mean, ci: [mean, mean] });
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let t = StudentsT::new(0.0, 1.0, (n - 1) as f64).map(|d| d.inverse_cdf(0.975)).unwrap_or(Z95);
    let half = t * (var / n as f64).sqrt();
    Some(MeanInterval { mean, ci: [mean - half, mean + half] })
}

/// The `q`-quantile of `sorted` (ascending), interpolated linearly between order statistics
/// (Hyndman & Fan's type 7, R's default); NaN for none.
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        1 => sorted[0],
        n => {
            let h = (n - 1) as f64 * q.clamp(0.0, 1.0);
            let (lo, frac) = (h.floor() as usize, h.fract());
            if lo + 1 >= n { sorted[n - 1] } else { sorted[lo] + frac * (sorted[lo + 1] - sorted[lo]) }
        }
    }
}

/// Mean with interval, median and the 5th and 95th percentiles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    pub mean: f64,
    pub ci: [f64; 2],
    pub median: f64,
    pub p5: f64,
    pub p95: f64,
}

/// The spread of `values` (any order); `None` for none.
pub fn spread(values: &[f64]) -> Option<Spread> {
    let m = mean_interval(values)?;
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    Some(Spread {
        mean: m.mean,
        ci: m.ci,
        median: quantile(&sorted, 0.5),
        p5: quantile(&sorted, 0.05),
        p95: quantile(&sorted, 0.95),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_published_values() {
        // 0 of 10: [0, 0.2775]; 10 of 10: [0.7225, 1]; 5 of 10: [0.2366, 0.7634] (Newcombe 1998).
        let close = |a: f64, b: f64| (a - b).abs() < 5e-4;
        let (lo, hi) = wilson(0, 10);
        assert!(close(lo, 0.0) && close(hi, 0.2775), "{lo} {hi}");
        let (lo, hi) = wilson(10, 10);
        assert!(close(lo, 0.7225) && close(hi, 1.0), "{lo} {hi}");
        let (lo, hi) = wilson(5, 10);
        assert!(close(lo, 0.2366) && close(hi, 0.7634), "{lo} {hi}");
        assert_eq!(rule_of_three(200), Some(0.015));
    }

    #[test]
    fn t_interval_and_quantiles() {
        // n = 5, mean 3, sd sqrt(2.5): half-width t(0.975, 4) sqrt(2.5 / 5) = 2.776 x 0.7071.
        let m = mean_interval(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert!((m.ci[1] - 3.0 - 2.776_445 * 0.5f64.sqrt()).abs() < 1e-4, "{m:?}");
        let sorted = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&sorted, 0.5), 2.5);
        assert!((quantile(&sorted, 0.05) - 1.15).abs() < 1e-12);
        assert_eq!(quantile(&sorted, 1.0), 4.0);
        assert!(spread(&[]).is_none());
    }
}
