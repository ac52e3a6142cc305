//! The intensity-change monitor (seed 001, sec. 1, 4 and Fig. 2(d)): the augmented constraint
//! replaces Lucas-Kanade only in regions where brightness constancy is badly violated.
//!
//! [C] from the reading: regions are the visible links, the palm in four quadrants
//! ([`crate::segments::region_of`]); a region switches on when the mean intensity of its
//! model-tracked patch (the same surface points, at the predicted pose in the new frame)
//! changes by more than `intensity_change` relative to the last frame, or when its mean
//! Lucas-Kanade residual exceeds `lk_residual`; it stays on `hysteresis_frames` frames after
//! the last trigger. The patch follows the model surface: a fixed image window would fire on
//! plain translation.

use crate::params::MonitorSettings;
use std::collections::BTreeMap;

/// Per-region evidence gathered for one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RegionEvidence {
    /// Sum of previous-frame intensities of the region's patch.
    pub previous_sum: f64,
    /// Sum of new-frame intensities at the patch's predicted positions.
    pub next_sum: f64,
    /// Samples in both sums.
    pub count: usize,
    /// Sum of |LK residual|.
    pub lk_residual_sum: f64,
    /// Samples in the LK sum.
    pub lk_count: usize,
}

impl RegionEvidence {
    /// Whether the region's evidence asks for shading.
    pub fn triggers(&self, settings: &MonitorSettings) -> bool {
        let change = if self.count > 0 && self.previous_sum > 0.0 {
            (self.next_sum - self.previous_sum).abs() / self.previous_sum
        } else {
            0.0
        };
        let lk = if self.lk_count > 0 {
            self.lk_residual_sum / self.lk_count as f64
        } else {
            0.0
        };
        change > settings.intensity_change || lk > settings.lk_residual
    }
}

/// Which regions use the shading constraint.
#[derive(Clone, Debug, PartialEq)]
pub struct Monitor {
    settings: MonitorSettings,
    /// Region -> last frame it is on.
    on_until: BTreeMap<usize, usize>,
}

impl Monitor {
    /// A monitor with every region off.
    pub fn new(settings: MonitorSettings) -> Self {
        Self {
            settings,
            on_until: BTreeMap::new(),
        }
    }

    /// Updates the regions with frame `frame`'s evidence.
    pub fn update(&mut self, frame: usize, evidence: &BTreeMap<usize, RegionEvidence>) {
        for (region, e) in evidence {
            if e.triggers(&self.settings) {
                self.on_until
                    .insert(*region, frame + self.settings.hysteresis_frames);
            }
        }
    }

    /// Whether `region` uses shading at `frame`.
    pub fn is_on(&self, region: usize, frame: usize) -> bool {
        self.on_until
            .get(&region)
            .is_some_and(|&until| frame <= until)
    }

    /// Regions on at `frame`.
    pub fn regions_on(&self, frame: usize) -> usize {
        self.on_until.values().filter(|&&u| frame <= u).count()
    }
}
