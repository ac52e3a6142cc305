//! Savitzky–Golay smoothing ([G] §III-G: smoothing the 3-D trajectories while building motion
//! models for one-shot learning).
//!
//! Written here rather than taken from crates.io: the one crate found (`savgol-rs` 0.1.0, a
//! single release) filters 1-D input only and pulls a second nalgebra (0.32) plus `lstsq` and
//! `polyfit-rs`; the filter is a least-squares fit of a few lines on the workspace's nalgebra.
//!
//! Each output sample is the value at its own position of the order-`p` polynomial fitted by
//! least squares to a window of `2m + 1` samples; near the ends the first (last) full window's
//! polynomial is evaluated at the end positions (SciPy's `mode="interp"`), so polynomials of
//! degree <= p pass through unchanged everywhere.

use crate::error::{GestureError, Result};
use nalgebra::DMatrix;

/// A Savitzky–Golay filter of odd window length and polynomial order below it.
#[derive(Clone, Debug, PartialEq)]
pub struct SavitzkyGolay {
    window: usize,
    order: usize,
    /// `rows[k]`: weights giving the fitted value at window offset `k` (0..window).
    rows: Vec<Vec<f64>>,
}

impl SavitzkyGolay {
    /// A filter over `window` samples (odd, 3..=101) fitting polynomials of `order`
    /// (< window, <= 10).
    pub fn new(window: usize, order: usize) -> Result<Self> {
        if window.is_multiple_of(2) || !(3..=101).contains(&window) {
            return Err(GestureError::OutOfRange {
                what: "Savitzky-Golay window",
                value: window.to_string(),
                expected: "an odd length from 3 to 101",
            });
        }
        if order >= window || order > 10 {
            return Err(GestureError::OutOfRange {
                what: "Savitzky-Golay order",
                value: order.to_string(),
                expected: "below the window length and at most 10",
            });
        }
        let half = (window / 2) as f64;
        // Vandermonde matrix on offsets -m..=m, scaled to [-1, 1] for conditioning.
        let a = DMatrix::from_fn(window, order + 1, |i, j| {
            ((i as f64 - half) / half.max(1.0)).powi(j as i32)
        });
        let pseudo_inverse =
            (a.transpose() * &a)
                .try_inverse()
                .ok_or(GestureError::OutOfRange {
                    what: "Savitzky-Golay order",
                    value: order.to_string(),
                    expected: "a fit the window can determine",
                })?
                * a.transpose();
        // Fitted values at every window position: A (A^T A)^-1 A^T.
        let hat = &a * pseudo_inverse;
        let rows = (0..window)
            .map(|k| hat.row(k).iter().copied().collect())
            .collect();
        Ok(Self {
            window,
            order,
            rows,
        })
    }

    /// The window length.
    pub fn window(&self) -> usize {
        self.window
    }

    /// The polynomial order.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Smooths `x`. A sequence shorter than the window is fitted by one polynomial of the
    /// largest order it supports (so short inputs are still handled, never refused).
    pub fn smooth(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        if n < self.window {
            return fit_whole(x, self.order);
        }
        let half = self.window / 2;
        let dot = |row: &[f64], start: usize| -> f64 {
            row.iter()
                .zip(&x[start..start + self.window])
                .map(|(w, v)| w * v)
                .sum()
        };
        (0..n)
            .map(|i| {
                if i < half {
                    dot(&self.rows[i], 0)
                } else if i + half >= n {
                    dot(&self.rows[self.window - (n - i)], n - self.window)
                } else {
                    dot(&self.rows[half], i - half)
                }
            })
            .collect()
    }
}

/// Least-squares polynomial through all of `x` (order capped by its length), evaluated at
/// every sample.
fn fit_whole(x: &[f64], order: usize) -> Vec<f64> {
    let n = x.len();
    if n <= 1 {
        return x.to_vec();
    }
    let order = order.min(n - 1);
    let scale = ((n - 1) as f64 / 2.0).max(1.0);
    let a = DMatrix::from_fn(n, order + 1, |i, j| {
        ((i as f64 - scale) / scale).powi(j as i32)
    });
    let b = nalgebra::DVector::from_column_slice(x);
    match a.clone().svd(true, true).solve(&b, 1e-12) {
        Ok(coef) => (a * coef).iter().copied().collect(),
        Err(_) => x.to_vec(),
    }
}

/// Smooths each axis of each point sequence.
pub fn smooth_points(filter: &SavitzkyGolay, points: &[[f64; 3]]) -> Vec<[f64; 3]> {
    smooth_points_per_axis([Some(filter); 3], points)
}

/// Smooths axis `a` of each point with `filters[a]` (`None`: the axis as it is).
pub fn smooth_points_per_axis(
    filters: [Option<&SavitzkyGolay>; 3],
    points: &[[f64; 3]],
) -> Vec<[f64; 3]> {
    let axes: Vec<Vec<f64>> = (0..3)
        .map(|axis| {
            let values: Vec<f64> = points.iter().map(|p| p[axis]).collect();
            match filters[axis] {
                Some(f) => f.smooth(&values),
                None => values,
            }
        })
        .collect();
    (0..points.len())
        .map(|i| [axes[0][i], axes[1][i], axes[2][i]])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_axis_gets_its_own_filter_and_none_leaves_it_as_it_is() {
        // A zig-zag on every axis: the 3-point mean flattens its inside, the 5-point
        // quadratic filter reproduces neither, no filter keeps it.
        let points: Vec<[f64; 3]> = (0..9)
            .map(|i| {
                let v = if i % 2 == 0 { 1.0 } else { -1.0 };
                [v, v, v]
            })
            .collect();
        let mean3 = SavitzkyGolay::new(3, 0).expect("filter");
        let quad5 = SavitzkyGolay::new(5, 2).expect("filter");
        let out = smooth_points_per_axis([Some(&mean3), None, Some(&quad5)], &points);
        let alone = |f: &SavitzkyGolay| f.smooth(&points.iter().map(|p| p[0]).collect::<Vec<_>>());
        let (x, z) = (alone(&mean3), alone(&quad5));
        for (i, p) in out.iter().enumerate() {
            assert_eq!(p[0], x[i]);
            assert_eq!(p[1], points[i][1]);
            assert_eq!(p[2], z[i]);
        }
        assert!((out[4][0] + 1.0 / 3.0).abs() < 1e-12);
        assert_ne!(out[4][0], out[4][2]);
        assert_eq!(
            smooth_points(&mean3, &points),
            smooth_points_per_axis([Some(&mean3); 3], &points)
        );
    }

    #[test]
    fn bad_parameters_are_refused() {
        assert!(SavitzkyGolay::new(8, 2).is_err());
        assert!(SavitzkyGolay::new(1, 0).is_err());
        assert!(SavitzkyGolay::new(5, 5).is_err());
        assert!(SavitzkyGolay::new(9, 2).is_ok());
    }

    #[test]
    fn known_five_point_quadratic_weights() {
        // The classic table: (-3, 12, 17, 12, -3) / 35.
        let f = SavitzkyGolay::new(5, 2).expect("filter");
        let expected = [-3.0, 12.0, 17.0, 12.0, -3.0].map(|w| w / 35.0);
        for (w, e) in f.rows[2].iter().zip(expected) {
            assert!((w - e).abs() < 1e-12, "{w} vs {e}");
        }
    }

    #[test]
    fn short_inputs_are_fitted_not_refused() {
        let f = SavitzkyGolay::new(9, 2).expect("filter");
        let line = [1.0, 2.0, 3.0, 4.0];
        let y = f.smooth(&line);
        for (a, b) in y.iter().zip(line) {
            assert!((a - b).abs() < 1e-9);
        }
        assert_eq!(f.smooth(&[]), Vec::<f64>::new());
        assert_eq!(f.smooth(&[2.5]), vec![2.5]);
    }
}
