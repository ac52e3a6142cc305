//! Velocity features: both hands' centroid velocities, the papers' feature ([G] §IV-B: the
//! velocities' horizontal, vertical and depth components of both hands, six channels; [S]
//! keeps x and y only).
//!
//! Channels are right x, y, z then left x, y, z, in metres per second divided by **one** scale
//! for all channels (the RMS channel value of the training set's gestures). The notes propose a
//! per-channel sigma [C]; a per-channel scale would blow the resting left hand's tremor up to
//! the size of the moving right hand's strokes, so one common scale is used instead.

use crate::error::{GestureError, Result};
use crate::lexicon::Trajectory;
use crate::smoothing::{SavitzkyGolay, smooth_points};

/// Right x, y, z, left x, y, z.
pub const CHANNELS: usize = 6;

/// One frame of features.
pub type Frame = [f64; CHANNELS];

/// A feature sequence (one frame fewer than its trajectory).
pub type Features = Vec<Frame>;

/// Raw velocities (m/s) of a trajectory, optionally smoothed (positions) first.
pub fn velocities(t: &Trajectory, smoothing: Option<&SavitzkyGolay>) -> Result<Features> {
    t.validate()?;
    if t.len() < 2 {
        return Err(GestureError::TooShort {
            what: "trajectory",
            frames: t.len(),
            needed: 2,
        });
    }
    let (right, left) = match smoothing {
        Some(f) => (smooth_points(f, &t.right_m), smooth_points(f, &t.left_m)),
        None => (t.right_m.clone(), t.left_m.clone()),
    };
    Ok((1..t.len())
        .map(|i| {
            let mut frame = [0.0; CHANNELS];
            for axis in 0..3 {
                frame[axis] = (right[i][axis] - right[i - 1][axis]) * t.rate_hz;
                frame[3 + axis] = (left[i][axis] - left[i - 1][axis]) * t.rate_hz;
            }
            frame
        })
        .collect())
}

/// The common channel scale (m/s per feature unit), learned from training features.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeatureScale {
    /// Metres per second per unit.
    pub mps: f64,
}

impl FeatureScale {
    /// RMS channel value over all frames of `sequences` (at least 1e-6 m/s).
    pub fn fit<'a>(sequences: impl IntoIterator<Item = &'a Features>) -> Result<Self> {
        let (mut sum, mut count) = (0.0, 0usize);
        for seq in sequences {
            for frame in seq {
                sum += frame.iter().map(|v| v * v).sum::<f64>();
                count += CHANNELS;
            }
        }
        if count == 0 {
            return Err(GestureError::Empty {
                what: "training features",
                needed: "give at least one training sequence of two frames",
            });
        }
        Ok(Self {
            mps: (sum / count as f64).sqrt().max(1e-6),
        })
    }

    /// `features` divided by the scale.
    pub fn apply(&self, features: &[Frame]) -> Features {
        features.iter().map(|f| f.map(|v| v / self.mps)).collect()
    }
}

/// Checks a feature sequence is non-empty and finite.
pub fn validate(features: &[Frame], what: &'static str) -> Result<()> {
    if features.is_empty() {
        return Err(GestureError::Empty {
            what,
            needed: "a gesture needs at least one feature frame",
        });
    }
    match features
        .iter()
        .position(|f| f.iter().any(|v| !v.is_finite()))
    {
        Some(frame) => Err(GestureError::NonFinite { what, frame }),
        None => Ok(()),
    }
}

/// Linear resampling of a sequence to `len` frames (ends kept).
pub fn resample(x: &[Frame], len: usize) -> Features {
    if x.is_empty() || len == 0 {
        return Vec::new();
    }
    if x.len() == 1 || len == 1 {
        return vec![x[0]; len];
    }
    let scale = (x.len() - 1) as f64 / (len - 1) as f64;
    (0..len).map(|i| interpolate(x, i as f64 * scale)).collect()
}

/// `x` at fractional index `at` (clamped to the ends).
pub fn interpolate(x: &[Frame], at: f64) -> Frame {
    let last = x.len() - 1;
    let at = at.clamp(0.0, last as f64);
    let i = (at.floor() as usize).min(last);
    let j = (i + 1).min(last);
    let u = at - i as f64;
    let mut out = [0.0; CHANNELS];
    for (c, o) in out.iter_mut().enumerate() {
        *o = x[i][c] + u * (x[j][c] - x[i][c]);
    }
    out
}

/// Squared Euclidean distance between frames.
pub fn squared_distance(a: &Frame, b: &Frame) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line_trajectory(n: usize) -> Trajectory {
        Trajectory {
            rate_hz: 30.0,
            right_m: (0..n).map(|i| [i as f64 * 0.01, 0.0, 0.0]).collect(),
            left_m: vec![[0.0; 3]; n],
        }
    }

    #[test]
    fn constant_velocity_is_recovered() {
        let v = velocities(&line_trajectory(10), None).expect("features");
        assert_eq!(v.len(), 9);
        for f in &v {
            assert!((f[0] - 0.3).abs() < 1e-12);
            assert!(f[1..].iter().all(|x| x.abs() < 1e-12));
        }
    }

    #[test]
    fn nan_and_short_trajectories_are_refused() {
        let mut t = line_trajectory(5);
        t.left_m[3][1] = f64::NAN;
        assert!(matches!(
            velocities(&t, None),
            Err(GestureError::NonFinite { frame: 3, .. })
        ));
        assert!(matches!(
            velocities(&line_trajectory(1), None),
            Err(GestureError::TooShort { .. })
        ));
        assert!(FeatureScale::fit([]).is_err());
    }

    #[test]
    fn resample_keeps_ends_and_lines() {
        let x: Features = (0..5).map(|i| [i as f64; CHANNELS]).collect();
        let y = resample(&x, 9);
        assert_eq!(y.len(), 9);
        assert_eq!(y[0], x[0]);
        assert_eq!(y[8], x[4]);
        assert!((y[1][0] - 0.5).abs() < 1e-12);
    }
}
