//! Dynamic time warping of feature sequences, on the `dtw_rs` crate (MIT, no dependencies,
//! generic over the element type with a distance closure, Sakoe–Chiba band, warping path).
//!
//! `dtw_rs` panics on sequences shorter than two frames and on a band as wide as the longer
//! sequence; this wrapper checks both first and returns [`GestureError`]s instead. Local cost:
//! Euclidean distance between feature frames (the notes' choice [C]); band: a Sakoe–Chiba
//! band of `band_fraction` of the longer sequence (default 20 %, [C]).

use crate::error::{GestureError, Result};
use crate::features::{CHANNELS, Frame, squared_distance, validate};
use dtw_rs::Solution;

/// Default Sakoe–Chiba band as a fraction of the longer sequence.
pub const DEFAULT_BAND: f64 = 0.2;

/// An optimal alignment of `a` (rows) to `b` (columns).
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    /// Sum of Euclidean frame distances along the path.
    pub cost: f64,
    /// Matched index pairs, from (0, 0) to (len a - 1, len b - 1).
    pub path: Vec<(usize, usize)>,
}

fn band_width(m: usize, n: usize, band_fraction: f64) -> usize {
    let longest = m.max(n);
    let band = (band_fraction * longest as f64).ceil() as usize;
    // At least the length difference, so that the end cell is reachable.
    band.max(1).max(m.abs_diff(n)).min(longest - 1)
}

fn check(a: &[Frame], b: &[Frame], band_fraction: f64) -> Result<()> {
    validate(a, "first DTW sequence")?;
    validate(b, "second DTW sequence")?;
    for (what, seq) in [("first DTW sequence", a), ("second DTW sequence", b)] {
        if seq.len() < 2 {
            return Err(GestureError::TooShort {
                what,
                frames: seq.len(),
                needed: 2,
            });
        }
    }
    crate::error::check_range("DTW band fraction", band_fraction, 0.0, 1.0, "0 to 1")
}

/// The DTW alignment of `a` onto `b`.
pub fn align(a: &[Frame], b: &[Frame], band_fraction: f64) -> Result<Alignment> {
    check(a, b, band_fraction)?;
    let band = band_width(a.len(), b.len(), band_fraction);
    let solution = dtw_rs::sakoe_chiba_with_distance(a, b, band, |x: &Frame, y: &Frame| {
        squared_distance(x, y).sqrt()
    });
    Ok(Alignment {
        cost: solution.distance(),
        path: solution.path(),
    })
}

/// The DTW distance between `a` and `b`.
pub fn distance(a: &[Frame], b: &[Frame], band_fraction: f64) -> Result<f64> {
    align(a, b, band_fraction).map(|al| al.cost)
}

/// The DTW cost divided by the path length: comparable across sequence lengths.
pub fn normalised_distance(a: &[Frame], b: &[Frame], band_fraction: f64) -> Result<f64> {
    align(a, b, band_fraction).map(|al| al.cost / al.path.len() as f64)
}

/// `a` warped onto `b`'s time axis: frame j is the mean of the frames of `a` matched to j.
pub fn warp_onto(a: &[Frame], b: &[Frame], band_fraction: f64) -> Result<Vec<Frame>> {
    let alignment = align(a, b, band_fraction)?;
    let mut sums = vec![[0.0; CHANNELS]; b.len()];
    let mut counts = vec![0usize; b.len()];
    for &(i, j) in &alignment.path {
        for c in 0..CHANNELS {
            sums[j][c] += a[i][c];
        }
        counts[j] += 1;
    }
    Ok(sums
        .into_iter()
        .zip(counts)
        .map(|(s, k)| s.map(|v| v / k.max(1) as f64))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: usize, slope: f64) -> Vec<Frame> {
        (0..n).map(|i| [slope * i as f64; CHANNELS]).collect()
    }

    #[test]
    fn identical_sequences_cost_nothing_along_the_diagonal() {
        let a = ramp(20, 0.1);
        let al = align(&a, &a, DEFAULT_BAND).expect("align");
        assert_eq!(al.cost, 0.0);
        assert!(al.path.iter().all(|(i, j)| i == j));
    }

    #[test]
    fn very_different_lengths_still_align() {
        let a = ramp(5, 1.0);
        let b = ramp(40, 0.1);
        let al = align(&a, &b, DEFAULT_BAND).expect("align");
        assert_eq!(al.path.first(), Some(&(0, 0)));
        assert_eq!(al.path.last(), Some(&(4, 39)));
        assert_eq!(warp_onto(&a, &b, DEFAULT_BAND).expect("warp").len(), 40);
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let a = ramp(5, 1.0);
        assert!(matches!(
            align(&a[..1], &a, 0.2),
            Err(GestureError::TooShort { .. })
        ));
        assert!(matches!(
            align(&[], &a, 0.2),
            Err(GestureError::Empty { .. })
        ));
        let mut bad = a.clone();
        bad[2][4] = f64::INFINITY;
        assert!(matches!(
            align(&a, &bad, 0.2),
            Err(GestureError::NonFinite { frame: 2, .. })
        ));
        assert!(align(&a, &a, f64::NAN).is_err());
    }
}
