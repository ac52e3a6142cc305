//! Velocity features: both hands' centroid velocities, the papers' feature ([G] §IV-B: the
//! velocities' horizontal, vertical and depth components of both hands, six channels; [S]
//! keeps x and y only).
//!
//! Channels are right x, y, z then left x, y, z, in metres per second divided by **one** scale
//! for all channels (the RMS channel value of the training set's gestures). The notes propose a
//! per-channel sigma [C]; a per-channel scale would blow the resting left hand's tremor up to
//! the size of the moving right hand's strokes, so one common scale is used instead.
//!
//! [`Channels`] chooses between the two papers' feature sets: [`Channels::Xyz`] ([G], the
//! default) or [`Channels::Xy`] ([S]: the depth components are set to zero when the scale is
//! applied, so every method sees the same six-channel frames with nothing in z).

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

/// Which velocity components the features keep.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Channels {
    /// Horizontal, vertical and depth velocity of both hands ([G] §IV-B).
    #[default]
    Xyz,
    /// Horizontal and vertical only ([S]); the depth channels are zero.
    Xy,
}

impl Channels {
    /// Every set, by id.
    pub const ALL: [Channels; 2] = [Channels::Xyz, Channels::Xy];

    /// The set's id (`xyz`, `xy`).
    pub fn id(self) -> &'static str {
        match self {
            Channels::Xyz => "xyz",
            Channels::Xy => "xy",
        }
    }

    /// The set of id `id`.
    pub fn from_id(id: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|c| c.id() == id)
            .ok_or_else(|| GestureError::Unknown {
                kind: "feature channels",
                name: id.to_owned(),
                known: "xyz ([G]), xy ([S])".to_owned(),
            })
    }

    /// Whether channel `c` (right x, y, z, left x, y, z) is kept.
    pub fn keeps(self, c: usize) -> bool {
        self == Channels::Xyz || c % 3 != 2
    }

    /// How many of the [`CHANNELS`] channels are kept.
    pub fn kept(self) -> usize {
        (0..CHANNELS).filter(|&c| self.keeps(c)).count()
    }
}

/// The common channel scale (m/s per feature unit), learned from training features, and the
/// channels kept.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeatureScale {
    /// Metres per second per unit.
    pub mps: f64,
    /// The channels kept; the others are zero after [`FeatureScale::apply`].
    pub channels: Channels,
}

impl FeatureScale {
    /// RMS value of the kept `channels` over all frames of `sequences` (at least 1e-6 m/s).
    pub fn fit<'a>(
        sequences: impl IntoIterator<Item = &'a Features>,
        channels: Channels,
    ) -> Result<Self> {
        let (mut sum, mut count) = (0.0, 0usize);
        let kept = channels.kept();
        for seq in sequences {
            for frame in seq {
                sum += (0..CHANNELS)
                    .filter(|&c| channels.keeps(c))
                    .map(|c| frame[c] * frame[c])
                    .sum::<f64>();
                count += kept;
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
            channels,
        })
    }

    /// `features` divided by the scale, the channels not kept set to zero.
    pub fn apply(&self, features: &[Frame]) -> Features {
        features
            .iter()
            .map(|f| {
                let mut out = [0.0; CHANNELS];
                for (c, o) in out.iter_mut().enumerate() {
                    if self.channels.keeps(c) {
                        *o = f[c] / self.mps;
                    }
                }
                out
            })
            .collect()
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
        assert!(FeatureScale::fit([], Channels::Xyz).is_err());
    }

    #[test]
    fn the_xy_set_zeroes_depth_and_scales_by_the_kept_channels() {
        // Right hand moving 3 m/s in x and 4 m/s in z, nothing else.
        let f: Features = vec![[3.0, 0.0, 4.0, 0.0, 0.0, 0.0]; 3];
        let xyz = FeatureScale::fit([&f], Channels::Xyz).expect("scale");
        assert!((xyz.mps - (25.0f64 / 6.0).sqrt()).abs() < 1e-12);
        let xy = FeatureScale::fit([&f], Channels::Xy).expect("scale");
        assert!((xy.mps - (9.0f64 / 4.0).sqrt()).abs() < 1e-12);
        let scaled = xy.apply(&f);
        assert_eq!(scaled[0], [2.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(Channels::Xy.kept(), 4);
        assert_eq!(Channels::from_id("xy").expect("id"), Channels::Xy);
        assert!(Channels::from_id("z").is_err());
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
