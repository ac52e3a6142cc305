//! Spotting by the rest-position model ([G] §III-F): the hands resting on the armrests, still,
//! have their own model; the span between two separate detections of rest is one gesture.
//!
//! [C] The rest model's template is the zero velocity (a motion model of a still pose is
//! zero), with per-channel noise `sigma_rest` learned from the training set's rest frames; its
//! alternative is motion with per-channel spread `sigma_motion` learned from the training
//! gestures (at least twice `sigma_rest`). `sigma_rest` is 1.25 times the largest
//! per-recording rest RMS of the training set rather than the pooled RMS, so that a test user
//! with stronger tremor than most is still seen at rest; and at least [`REST_FLOOR`]. A frame's P(rest) is the logistic of the mean
//! log-likelihood ratio over a centred window (2 frames of look-ahead); rest is P(rest) > 0.6
//! for at least 10 frames (the notes' proposal), and — the *position* of the rest position —
//! both hands within `max_offset` of where they were at the stream's first frame (streams
//! start with the hands on the armrests). Without the position test a slow user's pause at a
//! corner of the Z looks like rest and splits the gesture.

use crate::error::{GestureError, Result, check_count, check_range};
use crate::features::{CHANNELS, Frame, validate};

/// Spotting parameters.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpotterConfig {
    /// Half-width of the averaging window (frames).
    pub half_window: usize,
    /// P(rest) above which a frame counts as rest.
    pub threshold: f64,
    /// Shortest run of rest frames that counts as a rest detection.
    pub min_rest_frames: usize,
}

impl Default for SpotterConfig {
    fn default() -> Self {
        Self {
            half_window: 2,
            threshold: 0.6,
            min_rest_frames: 10,
        }
    }
}

/// The rest-position model and its motion alternative.
#[derive(Clone, Debug, PartialEq)]
pub struct RestModel {
    /// Rest noise per channel (feature units).
    pub sigma_rest: Frame,
    /// Motion spread per channel (feature units).
    pub sigma_motion: Frame,
    /// Largest distance of each hand from where it was at the stream's first frame that
    /// still counts as the rest position (integrated feature units).
    pub max_offset: [f64; 2],
    /// Spotting parameters.
    pub config: SpotterConfig,
}

fn rms_per_channel(segments: &[&[Frame]], what: &'static str) -> Result<Frame> {
    let mut sum = [0.0; CHANNELS];
    let mut count = 0usize;
    for seg in segments {
        for f in seg.iter() {
            for c in 0..CHANNELS {
                sum[c] += f[c] * f[c];
            }
            count += 1;
        }
    }
    if count == 0 {
        return Err(GestureError::Empty {
            what,
            needed: "give training samples with rest before and after the gesture",
        });
    }
    Ok(sum.map(|s| (s / count as f64).sqrt()))
}

/// The `q` quantile of `values` (0 when empty).
fn quantile(values: &mut [f64], q: f64) -> f64 {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => 0.0,
        n => values[((q * (n - 1) as f64).round() as usize).min(n - 1)],
    }
}

/// Each hand's distance from its place at the first frame, per frame (the running sum of the
/// velocities: the positions' telescoping difference, exact for any tracker's centroids).
fn hand_offsets(z: &[Frame]) -> [Vec<f64>; 2] {
    [0, 3].map(|off| {
        let mut p = [0.0; 3];
        z.iter()
            .map(|f| {
                for a in 0..3 {
                    p[a] += f[off + a];
                }
                (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
            })
            .collect()
    })
}

/// The rest noise per channel: 1.25 times the largest per-recording RMS over rest segments
/// of at least five frames (at least the pooled RMS), so that the model accepts the rest of
/// every training subject, including those with the strongest tremor, with a margin.
fn rest_spread(rest: &[&[Frame]]) -> Result<Frame> {
    let mut spread = rms_per_channel(rest, "rest frames")?;
    for seg in rest.iter().filter(|seg| seg.len() >= 5) {
        let rms = rms_per_channel(&[seg], "rest frames")?;
        for c in 0..CHANNELS {
            spread[c] = spread[c].max(1.25 * rms[c]);
        }
    }
    Ok(spread.map(|s| s.max(REST_FLOOR)))
}

/// Smallest rest noise per channel, in feature units (the training gestures' RMS velocity is
/// one unit): 10 %. A rest model learned from one subject's recordings (one-shot learning)
/// is otherwise as tight as that subject's tremor and refuses every shakier user's rest.
pub const REST_FLOOR: f64 = 0.1;

impl RestModel {
    /// Learns the model from training recordings, each with its ground-truth motion span
    /// (feature frames `start..end`); the frames outside the span are rest.
    pub fn fit(recordings: &[(&[Frame], (usize, usize))], config: SpotterConfig) -> Result<Self> {
        check_range("spotting threshold", config.threshold, 0.0, 1.0, "0 to 1")?;
        check_count(
            "min_rest_frames",
            config.min_rest_frames,
            1,
            10_000,
            "1 to 10000",
        )?;
        check_count("half_window", config.half_window, 0, 100, "0 to 100")?;
        let mut rest: Vec<&[Frame]> = Vec::new();
        let mut motion: Vec<&[Frame]> = Vec::new();
        let mut rest_offsets = [Vec::new(), Vec::new()];
        let mut peaks = Vec::new();
        for &(z, (a, b)) in recordings {
            let (a, b) = (a.min(z.len()), b.min(z.len()).max(a.min(z.len())));
            rest.push(&z[..a]);
            rest.push(&z[b..]);
            motion.push(&z[a..b]);
            let offsets = hand_offsets(z);
            for (h, o) in offsets.iter().enumerate() {
                rest_offsets[h].extend(o[..a].iter().chain(&o[b..]).copied());
            }
            peaks.push(offsets[0][a..b].iter().copied().fold(0.0, f64::max));
        }
        let sigma_rest = rest_spread(&rest)?;
        let moving = rms_per_channel(&motion, "gesture frames")?;
        let mut sigma_motion = [0.0; CHANNELS];
        for c in 0..CHANNELS {
            sigma_motion[c] = moving[c].max(2.0 * sigma_rest[c]);
        }
        let floor = 0.3 * quantile(&mut peaks, 0.5);
        let max_offset = [0, 1].map(|h| (3.0 * quantile(&mut rest_offsets[h], 0.95)).max(floor));
        Ok(Self {
            sigma_rest,
            sigma_motion,
            max_offset,
            config,
        })
    }

    /// Log-likelihood ratio rest : motion of one frame: the smaller of the two hands' ratios,
    /// since rest means both hands still (a resting hand must not vouch for a moving one).
    fn frame_llr(&self, f: &Frame) -> f64 {
        let hand = |off: usize| -> f64 {
            (off..off + 3)
                .map(|c| {
                    let (r, m) = (self.sigma_rest[c], self.sigma_motion[c]);
                    let z2 = f[c] * f[c];
                    -0.5 * z2 / (r * r) + 0.5 * z2 / (m * m) + (m / r).ln()
                })
                .sum()
        };
        hand(0).min(hand(3))
    }

    /// P(rest) per frame.
    pub fn rest_probability(&self, z: &[Frame]) -> Vec<f64> {
        let llr: Vec<f64> = z.iter().map(|f| self.frame_llr(f)).collect();
        let h = self.config.half_window;
        (0..z.len())
            .map(|t| {
                let lo = t.saturating_sub(h);
                let hi = (t + h + 1).min(z.len());
                let mean = llr[lo..hi].iter().sum::<f64>() / (hi - lo) as f64;
                1.0 / (1.0 + (-mean).exp())
            })
            .collect()
    }

    /// Per frame: P(rest) above the threshold and both hands near where they started.
    pub fn at_rest(&self, z: &[Frame]) -> Vec<bool> {
        let offsets = hand_offsets(z);
        self.rest_probability(z)
            .iter()
            .enumerate()
            .map(|(t, &p)| {
                p > self.config.threshold
                    && offsets[0][t] <= self.max_offset[0]
                    && offsets[1][t] <= self.max_offset[1]
            })
            .collect()
    }

    /// Runs of rest frames at least `min_rest_frames` long, as `start..end`.
    pub fn rest_runs(&self, z: &[Frame]) -> Vec<(usize, usize)> {
        let mut runs = Vec::new();
        let mut start = None;
        for (t, rest) in self.at_rest(z).into_iter().chain([false]).enumerate() {
            match (rest, start) {
                (true, None) => start = Some(t),
                (false, Some(s)) => {
                    if t - s >= self.config.min_rest_frames {
                        runs.push((s, t));
                    }
                    start = None;
                }
                _ => {}
            }
        }
        runs
    }

    /// Gesture spans: the frames between consecutive rest detections.
    pub fn spot(&self, z: &[Frame]) -> Result<Vec<(usize, usize)>> {
        validate(z, "stream features")?;
        let runs = self.rest_runs(z);
        Ok(runs
            .windows(2)
            .map(|w| (w[0].1, w[1].0))
            .filter(|(a, b)| b > a)
            .collect())
    }
}

/// How a single-gesture recording was cut.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cut {
    /// Exactly one gesture between two rests.
    Spotted,
    /// Several spans: the recording from the first span's start to the last one's end.
    Merged,
    /// No gesture found between rests: the whole recording.
    Whole,
}

/// The one gesture of a recording that holds one: its span and how it was found.
pub fn single_gesture(model: &RestModel, z: &[Frame]) -> Result<((usize, usize), Cut)> {
    let spans = model.spot(z)?;
    Ok(match spans.as_slice() {
        [] => ((0, z.len()), Cut::Whole),
        [one] => (*one, Cut::Spotted),
        [first, .., last] => ((first.0, last.1), Cut::Merged),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stream() -> Vec<Frame> {
        // Out and back twice, resting between.
        let mut z = vec![[0.01; CHANNELS]; 20];
        z.extend(vec![[1.0, 0.5, 0.0, 0.0, 0.0, 0.0]; 7]);
        z.extend(vec![[-1.0, -0.5, 0.0, 0.0, 0.0, 0.0]; 8]);
        z.extend(vec![[-0.01; CHANNELS]; 20]);
        z.extend(vec![[-1.0, 0.0, 0.3, 0.0, 0.0, 0.0]; 5]);
        z.extend(vec![[1.0, 0.0, -0.3, 0.0, 0.0, 0.0]; 5]);
        z.extend(vec![[0.01; CHANNELS]; 20]);
        z
    }

    fn model() -> RestModel {
        let mut recording = vec![[0.02; CHANNELS]; 10];
        recording.extend(vec![[1.0, 1.0, 0.5, 0.05, 0.05, 0.05]; 10]);
        recording.extend(vec![[-1.0, -1.0, -0.5, -0.05, -0.05, -0.05]; 10]);
        recording.extend(vec![[-0.02; CHANNELS]; 10]);
        RestModel::fit(&[(&recording, (10, 30))], SpotterConfig::default()).expect("fit")
    }

    #[test]
    fn two_gestures_between_three_rests() {
        let spans = model().spot(&stream()).expect("spot");
        assert_eq!(spans.len(), 2, "{spans:?}");
        assert!(spans[0].0.abs_diff(20) <= 3 && spans[0].1.abs_diff(35) <= 3);
        assert!(spans[1].0.abs_diff(55) <= 3 && spans[1].1.abs_diff(65) <= 3);
        let (span, cut) = single_gesture(&model(), &stream()).expect("single");
        assert_eq!(cut, Cut::Merged);
        assert_eq!(span, (spans[0].0, spans[1].1));
    }

    #[test]
    fn no_rest_data_is_an_error() {
        assert!(RestModel::fit(&[], SpotterConfig::default()).is_err());
    }
}
