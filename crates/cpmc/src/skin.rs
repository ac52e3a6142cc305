//! The skin model: skin and non-skin 3-D HSV histograms and their ratio (Jones and Rehg's
//! model as both CPMC papers use it, section 2 of the notes).
//!
//! The papers train on the Compaq database; we learn from our own rendered **training
//! subjects** (`t1`, `t2`, never the test subjects): the harness renders them, labels each
//! pixel skin or not from the ground-truth segmentation (links of material `skin`), and
//! [`SkinCounts`] accumulates the two histograms. `cargo run -p studies --example cpmc_skin`
//! writes the result to `data/skin_model.txt`, which this crate embeds; the file names every
//! scenario it was learned from, and the harness's tests check that none is a test scenario.
//!
//! [C] choices (the papers state neither): 16 x 16 x 16 bins, class-balanced add-one
//! smoothing with unseen bins non-skin ([`SkinModel::from_counts`]), skin where
//! `P(c | skin) / P(c | non-skin)` is at least a threshold (1 by default).

use vision::convert::{Hsv, hsv_of};
use vision::histogram::HsvBins;

/// Bins per axis of the skin histograms.
pub const SKIN_BINS: usize = 16;

/// The bins of the skin histograms.
pub fn skin_bins() -> HsvBins {
    HsvBins::new(SKIN_BINS, SKIN_BINS, SKIN_BINS)
}

/// Skin and non-skin colour counts, and the scenarios they came from.
#[derive(Clone, Debug, PartialEq)]
pub struct SkinCounts {
    /// Scenario names the counts were learned from.
    pub trained_on: Vec<String>,
    /// Skin pixel counts per bin.
    pub skin: Vec<u64>,
    /// Non-skin pixel counts per bin.
    pub non_skin: Vec<u64>,
}

impl Default for SkinCounts {
    fn default() -> Self {
        let n = skin_bins().len();
        Self {
            trained_on: Vec::new(),
            skin: vec![0; n],
            non_skin: vec![0; n],
        }
    }
}

/// Why a skin model file could not be read.
#[derive(Clone, Debug, PartialEq)]
pub struct SkinFileError(pub String);

impl std::fmt::Display for SkinFileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "skin model file: {}", self.0)
    }
}

impl SkinCounts {
    /// Adds one pixel.
    pub fn add(&mut self, rgb: [u8; 3], is_skin: bool) {
        let bin = skin_bins().index(hsv_of(rgb));
        if is_skin {
            self.skin[bin] += 1;
        } else {
            self.non_skin[bin] += 1;
        }
    }

    /// Whether any pixel was counted on both sides.
    pub fn is_trained(&self) -> bool {
        self.skin.iter().any(|&c| c > 0) && self.non_skin.iter().any(|&c| c > 0)
    }

    /// The text file: `trained_on` line, then one `bin skin non_skin` line per non-empty bin.
    pub fn to_text(&self) -> String {
        let mut out = String::from(
            "# artrack CPMC skin model: 16x16x16 HSV bins; lines `bin skin_count non_skin_count`\n",
        );
        out.push_str(&format!("trained_on {}\n", self.trained_on.join(" ")));
        for (bin, (s, n)) in self.skin.iter().zip(&self.non_skin).enumerate() {
            if *s > 0 || *n > 0 {
                out.push_str(&format!("{bin} {s} {n}\n"));
            }
        }
        out
    }

    /// Reads [`SkinCounts::to_text`]'s format.
    pub fn from_text(text: &str) -> Result<Self, SkinFileError> {
        let mut counts = SkinCounts::default();
        let bad = |line: usize, what: &str| SkinFileError(format!("line {}: {what}", line + 1));
        for (k, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if let Some(rest) = line.strip_prefix("trained_on") {
                counts.trained_on = rest.split_whitespace().map(str::to_string).collect();
                continue;
            }
            let fields: Vec<u64> = line
                .split_whitespace()
                .map(str::parse)
                .collect::<Result<_, _>>()
                .map_err(|_| bad(k, "expected `bin skin non_skin` (integers)"))?;
            let [bin, s, n] = fields[..] else {
                return Err(bad(k, "expected three integers"));
            };
            let bin = usize::try_from(bin)
                .ok()
                .filter(|b| *b < counts.skin.len())
                .ok_or_else(|| bad(k, "bin outside 0..4096"))?;
            counts.skin[bin] = s;
            counts.non_skin[bin] = n;
        }
        Ok(counts)
    }
}

/// The ratio model a tracker uses.
#[derive(Clone, Debug, PartialEq)]
pub struct SkinModel {
    bins: HsvBins,
    ratio: Vec<f32>,
    trained: bool,
}

impl SkinModel {
    /// The ratio `P(c | skin) / P(c | non-skin)` per bin. [C] smoothing: one pseudo-count
    /// per bin on the skin side and `non_skin_total / skin_total` on the other (so that a
    /// bin seen equally rarely on both sides scores 1, whatever the class sizes); a bin no
    /// training pixel fell in scores 0 (no evidence: not skin). Plain add-one smoothing would
    /// give an unseen colour the ratio of the class sizes (about 18 here), making a test
    /// subject's shirt of a colour absent from the training frames skin.
    pub fn from_counts(counts: &SkinCounts) -> Self {
        let bins = skin_bins();
        let n = bins.len() as f64;
        let skin_sum = counts.skin.iter().sum::<u64>() as f64;
        let non_sum = counts.non_skin.iter().sum::<u64>() as f64;
        let k = if skin_sum > 0.0 {
            non_sum / skin_sum
        } else {
            1.0
        };
        let (skin_total, non_total) = (skin_sum + n, non_sum + k * n);
        let ratio = counts
            .skin
            .iter()
            .zip(&counts.non_skin)
            .map(|(&s, &o)| {
                if s == 0 && o == 0 {
                    0.0
                } else {
                    (((s as f64 + 1.0) / skin_total) / ((o as f64 + k) / non_total)) as f32
                }
            })
            .collect();
        Self {
            bins,
            ratio,
            trained: counts.is_trained(),
        }
    }

    /// The model shipped in `data/skin_model.txt`.
    pub fn shipped() -> Result<Self, SkinFileError> {
        SkinCounts::from_text(include_str!("../data/skin_model.txt")).map(|c| Self::from_counts(&c))
    }

    /// Whether it was learned from any pixel.
    pub fn is_trained(&self) -> bool {
        self.trained
    }

    /// The skin ratio of a colour.
    #[inline]
    pub fn ratio(&self, hsv: Hsv) -> f32 {
        self.ratio[self.bins.index(hsv)]
    }
}

/// A model learned from 50 pixels of one skin and one non-skin colour (for tests).
#[cfg(test)]
pub(crate) fn two_colour_model(skin: [u8; 3], non_skin: [u8; 3]) -> SkinModel {
    let mut counts = SkinCounts::default();
    for _ in 0..50 {
        counts.add(skin, true);
        counts.add(non_skin, false);
    }
    SkinModel::from_counts(&counts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_round_trip_and_ratio() {
        let mut c = SkinCounts {
            trained_on: vec!["a".into(), "b".into()],
            ..SkinCounts::default()
        };
        for _ in 0..99 {
            c.add([220, 160, 130], true);
            c.add([40, 60, 160], false);
        }
        let back = SkinCounts::from_text(&c.to_text()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back, c);
        let m = SkinModel::from_counts(&c);
        assert!(m.is_trained());
        // skin bin: (99 + 1) / (99 + 4096) over (0 + 1) / (99 + 4096) = 100
        let skin = m.ratio(hsv_of([220, 160, 130]));
        assert!((skin - 100.0).abs() < 1e-3, "{skin}");
        assert!((m.ratio(hsv_of([40, 60, 160])) - 0.01).abs() < 1e-5);
        assert_eq!(
            m.ratio(hsv_of([30, 200, 40])),
            0.0,
            "an unseen colour is not skin"
        );
        assert!(SkinCounts::from_text("1 2").is_err());
        assert!(SkinCounts::from_text("5000 1 1").is_err());
    }

    #[test]
    fn shipped_model_reads() {
        let m = SkinModel::shipped().unwrap_or_else(|e| panic!("{e}"));
        assert!(
            m.is_trained(),
            "run `cargo run -p studies --example cpmc_skin`"
        );
    }
}
