//! Summary statistics shared by every metric: mean, percentiles (linear interpolation between
//! order statistics, as numpy's default), RMS, and the share of values under a threshold.
//!
//! Every function ignores nothing silently: callers pass only the values that exist and get
//! `None` for an empty input.

/// Arithmetic mean, `None` for no values.
pub fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// Root mean square, `None` for no values.
pub fn rms(values: &[f64]) -> Option<f64> {
    (!values.is_empty())
        .then(|| (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt())
}

/// The `p`-th percentile (`p` in [0, 100]) with linear interpolation between the closest
/// ranks; `None` for no values. NaNs sort last.
pub fn percentile(values: &[f64], p: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = (p.clamp(0.0, 100.0) / 100.0) * (sorted.len() - 1) as f64;
    let lo = rank.floor() as usize;
    let hi = rank.ceil() as usize;
    let t = rank - lo as f64;
    Some(sorted[lo] + (sorted[hi] - sorted[lo]) * t)
}

/// The median (50th percentile).
pub fn median(values: &[f64]) -> Option<f64> {
    percentile(values, 50.0)
}

/// `[median, min, max]` of `values` (`None` when empty): a median with the range it came from.
pub fn median_and_range(values: &[f64]) -> Option<[f64; 3]> {
    let m = median(values)?;
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some([m, lo, hi])
}

/// Share of `values` at or under `threshold`, over a population of `population` items (items
/// without a value count as over the threshold); `None` for an empty population.
pub fn share_at_most(values: &[f64], threshold: f64, population: usize) -> Option<f64> {
    (population > 0)
        .then(|| values.iter().filter(|v| **v <= threshold).count() as f64 / population as f64)
}

/// Least-squares slope of `y` against `x`; `None` with fewer than two distinct `x`.
pub fn slope(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 1e-12).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_like_numpy() {
        let v = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(median(&v), Some(2.5));
        assert_eq!(percentile(&v, 0.0), Some(1.0));
        assert_eq!(percentile(&v, 100.0), Some(4.0));
        // numpy.percentile([1,2,3,4], 95) = 3.85
        assert!((percentile(&v, 95.0).unwrap_or(0.0) - 3.85).abs() < 1e-12);
        assert_eq!(percentile(&[], 50.0), None);
    }

    #[test]
    fn mean_rms_share_and_slope() {
        assert_eq!(mean(&[1.0, 2.0, 6.0]), Some(3.0));
        assert_eq!(rms(&[3.0, 4.0]), Some((12.5f64).sqrt()));
        assert_eq!(share_at_most(&[0.5, 1.0, 2.0], 1.0, 4), Some(0.5));
        assert_eq!(share_at_most(&[], 1.0, 0), None);
        let line: Vec<(f64, f64)> = (0..5).map(|i| (i as f64, 2.0 * i as f64 + 1.0)).collect();
        assert!((slope(&line).unwrap_or(0.0) - 2.0).abs() < 1e-12);
        assert_eq!(slope(&[(1.0, 1.0), (1.0, 2.0)]), None);
    }
}
