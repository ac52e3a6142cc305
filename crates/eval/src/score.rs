//! Scoring one run: a tracker's estimates for every frame of a sequence, against its truth.
//!
//! A [`Scorer`] is built once per sequence (one scenario at one seed) and shared by every
//! tracker run on it: it validates the truth and computes what depends on the truth alone (the
//! Cramér-Rao floor of every frame) once. [`Scorer::score`] then turns one run's estimates
//! (and the harness's per-frame timings) into the per-frame records of the CSV and the
//! run's [`Metrics`].
//!
//! Which family of scores applies follows the estimates: articulated scores when the tracker
//! reports states, multi-target scores when the truth has targets and the tracker reports
//! some. Frames without a state are *not* dropped silently: they count as lost, as beyond
//! every PCK and frames-under threshold, and `frames_scored` says how many frames the means
//! are over.

use crate::articulated::{ArticulatedFrameError, ArticulatedScorer, joint_angle_params};
use crate::crlb::palm_floor_m;
use crate::error::EvalError;
use crate::loss::loss_summary;
use crate::metrics::{JointError, Metrics};
use crate::multi_target::{MultiTargetConfig, MultiTargetFrame, score_multi_target};
use crate::occlusion::{
    DEFAULT_OCCLUSION_EDGES, HEAVY_OCCLUSION, OcclusionSample, bin_by_occlusion, validate_edges,
};
use crate::pck::{pck_auc, pck_curve};
use crate::runtime::{FrameTimes, runtime_summary};
use crate::stats::{mean, percentile, rms, share_at_most};
use crate::truth::SequenceTruth;
use std::sync::Arc;
use track_api::Estimate;

/// Scoring parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ScoreConfig {
    /// A frame whose main position error (palm, else mean keypoint) exceeds this is lost (cm).
    pub loss_threshold_cm: f64,
    /// Bin edges over the occluded fraction (rising from 0 to 1).
    pub occlusion_edges: Vec<f64>,
    /// Multi-target parameters (match criterion, false-merge coverage).
    pub multi_target: MultiTargetConfig,
}

impl Default for ScoreConfig {
    fn default() -> Self {
        Self {
            loss_threshold_cm: 5.0,
            occlusion_edges: DEFAULT_OCCLUSION_EDGES.to_vec(),
            multi_target: MultiTargetConfig::default(),
        }
    }
}

impl ScoreConfig {
    /// Checks every parameter's range.
    pub fn validate(&self) -> Result<(), EvalError> {
        let bad = |field, value: String, fix: &str| EvalError::BadConfig {
            field,
            value,
            fix: fix.to_string(),
        };
        if !(self.loss_threshold_cm.is_finite() && self.loss_threshold_cm > 0.0) {
            return Err(bad(
                "loss_threshold_cm",
                self.loss_threshold_cm.to_string(),
                "give a positive distance in centimetres, e.g. 5",
            ));
        }
        validate_edges(&self.occlusion_edges).map_err(|fix| {
            bad(
                "occlusion_edges",
                format!("{:?}", self.occlusion_edges),
                &fix,
            )
        })?;
        let mt = &self.multi_target;
        if !(mt.merge_coverage > 0.0 && mt.merge_coverage <= 1.0) {
            return Err(bad(
                "merge_coverage",
                mt.merge_coverage.to_string(),
                "give a share of the box in (0, 1], e.g. 0.8 (the CPMC papers' 80%)",
            ));
        }
        match mt.criterion {
            crate::multi_target::MatchCriterion::Iou { min_iou }
                if !(min_iou > 0.0 && min_iou <= 1.0) =>
            {
                Err(bad(
                    "min_iou",
                    min_iou.to_string(),
                    "give an overlap in (0, 1], e.g. 0.5",
                ))
            }
            crate::multi_target::MatchCriterion::CentreDistancePx { max_px }
                if !(max_px.is_finite() && max_px > 0.0) =>
            {
                Err(bad(
                    "max_px",
                    max_px.to_string(),
                    "give a positive pixel distance",
                ))
            }
            _ => Ok(()),
        }
    }
}

/// One row of the per-frame CSV (the columns are these fields, in this order).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrameRecord {
    /// Frame index.
    pub frame: usize,
    /// Time stamp (s).
    pub time_s: f64,
    /// The body's occluded fraction.
    pub occluded_fraction: f64,
    /// Mean joint-angle error (deg).
    pub joint_err_deg: Option<f64>,
    /// Base translation error (mm).
    pub base_translation_err_mm: Option<f64>,
    /// Base rotation error (deg).
    pub base_rotation_err_deg: Option<f64>,
    /// Mean keypoint error (mm).
    pub keypoint_err_mm: Option<f64>,
    /// Palm error (cm).
    pub palm_err_cm: Option<f64>,
    /// Forearm error (cm).
    pub forearm_err_cm: Option<f64>,
    /// Mean reprojection error (px).
    pub reproj_err_px: Option<f64>,
    /// The palm's Cramér-Rao floor (cm), where observable.
    pub crlb_palm_cm: Option<f64>,
    /// Mean object tracking error (px).
    pub ote_px: Option<f64>,
    /// Mean box overlap (IoU).
    pub overlap: Option<f64>,
    /// Lost by the scorer's definition (0 / 1 in the CSV).
    #[serde(with = "zero_one")]
    pub lost: bool,
    /// Lost by the tracker's own flag (0 / 1 in the CSV).
    #[serde(with = "zero_one")]
    pub flagged_lost: bool,
    /// The tracker's confidence.
    pub confidence: f64,
    /// Wall-clock time of the `track` call (ms).
    pub ms: Option<f64>,
    /// CPU time of the tracker's thread during the `track` call (ms).
    pub ms_cpu: Option<f64>,
    /// Iterations spent.
    pub iterations: u32,
}

/// One scored run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunScore {
    /// The run's metrics.
    pub metrics: Metrics,
    /// One record per frame.
    pub frames: Vec<FrameRecord>,
}

/// Scores runs on one sequence.
#[derive(Debug)]
pub struct Scorer {
    truth: Arc<SequenceTruth>,
    config: ScoreConfig,
    palm_floor_m: Vec<Option<f64>>,
}

impl Scorer {
    /// Validates `truth` and `config` and computes the per-frame Cramér-Rao floor.
    pub fn new(truth: Arc<SequenceTruth>, config: ScoreConfig) -> Result<Self, EvalError> {
        truth.validate()?;
        config.validate()?;
        let palm_floor_m = palm_floor_m(&truth);
        Ok(Self {
            truth,
            config,
            palm_floor_m,
        })
    }

    /// The truth scored against.
    pub fn truth(&self) -> &Arc<SequenceTruth> {
        &self.truth
    }

    /// The configuration.
    pub fn config(&self) -> &ScoreConfig {
        &self.config
    }

    /// Palm floor (metres) per frame, `None` where the palm is unobservable.
    pub fn palm_floor_m(&self) -> &[Option<f64>] {
        &self.palm_floor_m
    }

    /// Scores one run: `estimates[f]` for frame `f`, and optionally the times of each `track`
    /// call (ms).
    pub fn score(
        &self,
        estimates: &[Estimate],
        times: Option<FrameTimes<'_>>,
    ) -> Result<RunScore, EvalError> {
        let n = self.truth.frames.len();
        check_count("estimates", n, estimates.len())?;
        if let Some(t) = times {
            check_count("frame timings", n, t.wall_ms.len())?;
            if let Some(cpu) = t.cpu_ms {
                check_count("frame CPU timings", n, cpu.len())?;
            }
        }
        let articulated = self.articulated_errors(estimates)?;
        let targets = self.multi_target(estimates);
        let mut records = self.frame_records(estimates, times, &articulated, &targets);
        let mut metrics = Metrics::default();
        if articulated.iter().any(Option::is_some) {
            self.fill_articulated(&mut metrics, &articulated);
        }
        if let Some(summary) = &targets {
            fill_multi_target(&mut metrics, summary);
            self.fill_hand_scores(&mut metrics, estimates);
        }
        self.fill_loss(&mut metrics, &mut records, &articulated, targets.as_ref());
        self.fill_occlusion(&mut metrics, &records);
        let wall: Vec<f64> = records.iter().filter_map(|r| r.ms).collect();
        let cpu: Vec<f64> = records.iter().filter_map(|r| r.ms_cpu).collect();
        let iterations: Vec<u32> = estimates.iter().map(|e| e.iterations).collect();
        runtime_summary(&wall, &cpu, &iterations).fill(&mut metrics);
        Ok(RunScore {
            metrics,
            frames: records,
        })
    }

    /// Per-frame articulated errors (`None` for frames without a state).
    fn articulated_errors(
        &self,
        estimates: &[Estimate],
    ) -> Result<Vec<Option<ArticulatedFrameError>>, EvalError> {
        let mut scorer = ArticulatedScorer::new(&self.truth);
        estimates
            .iter()
            .enumerate()
            .map(|(f, e)| {
                e.state
                    .as_deref()
                    .map(|state| scorer.frame_error(f, state))
                    .transpose()
            })
            .collect()
    }

    /// The CPMC hand scores ([`crate::interactions`]); `false_labels` counts swapped events.
    fn fill_hand_scores(&self, metrics: &mut Metrics, estimates: &[Estimate]) {
        let (truth, est) = self.target_tracks(estimates);
        let interaction_px = self.config.multi_target.interaction_px;
        if let Some(h) = crate::interactions::hand_scores(&truth, &est, interaction_px) {
            metrics.tracking_accuracy = h.tracking_accuracy;
            metrics.interactions = Some(h.interactions as u64);
            metrics.false_labels = Some(h.false_labels as u64);
            metrics.hand_distance_profile = crate::interactions::distance_profile(
                &truth,
                &est,
                self.config.multi_target.merge_coverage,
            );
        }
    }

    /// Multi-target scores, when the truth has targets and the tracker reports some.
    fn multi_target(
        &self,
        estimates: &[Estimate],
    ) -> Option<crate::multi_target::MultiTargetSummary> {
        if estimates.iter().all(|e| e.targets.is_empty()) {
            return None;
        }
        let (truth, est) = self.target_tracks(estimates);
        score_multi_target(&truth, &est, &self.config.multi_target)
    }

    /// The true and the estimated targets of every frame.
    fn target_tracks(
        &self,
        estimates: &[Estimate],
    ) -> (
        Vec<Vec<crate::truth::TargetTruth>>,
        Vec<Vec<track_api::TargetEstimate>>,
    ) {
        let truth = self
            .truth
            .frames
            .iter()
            .map(|f| f.targets.clone())
            .collect();
        let est = estimates.iter().map(|e| e.targets.clone()).collect();
        (truth, est)
    }

    fn frame_records(
        &self,
        estimates: &[Estimate],
        times: Option<FrameTimes<'_>>,
        articulated: &[Option<ArticulatedFrameError>],
        targets: &Option<crate::multi_target::MultiTargetSummary>,
    ) -> Vec<FrameRecord> {
        let no_target = MultiTargetFrame::default();
        self.truth
            .frames
            .iter()
            .enumerate()
            .map(|(f, truth)| {
                let a = articulated[f].as_ref();
                let t = targets.as_ref().map_or(&no_target, |s| &s.frames[f]);
                FrameRecord {
                    frame: f,
                    time_s: truth.time_s,
                    occluded_fraction: truth.body_occluded_fraction,
                    joint_err_deg: a.and_then(|a| a.joint_err_deg_mean),
                    base_translation_err_mm: a.and_then(|a| a.base_translation_err_mm),
                    base_rotation_err_deg: a.and_then(|a| a.base_rotation_err_deg),
                    keypoint_err_mm: a.and_then(|a| a.keypoint_err_mm_mean),
                    palm_err_cm: a.and_then(|a| a.palm_err_cm),
                    forearm_err_cm: a.and_then(|a| a.forearm_err_cm),
                    reproj_err_px: a.and_then(|a| a.reproj_err_px_mean),
                    crlb_palm_cm: self.palm_floor_m[f].map(|m| m * 100.0),
                    ote_px: t.ote_px,
                    overlap: t.overlap,
                    lost: false,
                    flagged_lost: estimates[f].lost,
                    confidence: estimates[f].confidence,
                    ms: times.map(|t| t.wall_ms[f]),
                    ms_cpu: times.and_then(|t| t.cpu_ms).map(|ms| ms[f]),
                    iterations: estimates[f].iterations,
                }
            })
            .collect()
    }

    fn fill_articulated(&self, m: &mut Metrics, articulated: &[Option<ArticulatedFrameError>]) {
        let frames = articulated.len();
        let scored: Vec<&ArticulatedFrameError> = articulated.iter().flatten().collect();
        let collect = |get: fn(&ArticulatedFrameError) -> Option<f64>| -> Vec<f64> {
            scored.iter().filter_map(|a| get(a)).collect()
        };
        let joint = collect(|a| a.joint_err_deg_mean);
        m.joint_err_deg_mean = mean(&joint);
        m.joint_err_deg_p95 = percentile(&joint, 95.0);
        m.joint_err_deg = joint_angle_params(&self.truth)
            .into_iter()
            .enumerate()
            .filter_map(|(j, (_, name))| {
                let per_frame: Vec<f64> = scored.iter().map(|a| a.joint_err_deg[j]).collect();
                mean(&per_frame).map(|err_deg_mean| JointError {
                    joint: name,
                    err_deg_mean,
                })
            })
            .collect();
        m.joint_err_mm_mean = mean(&collect(|a| a.joint_err_mm_mean));
        m.base_translation_err_mm_mean = mean(&collect(|a| a.base_translation_err_mm));
        m.base_rotation_err_deg_mean = mean(&collect(|a| a.base_rotation_err_deg));
        let keypoint = collect(|a| a.keypoint_err_mm_mean);
        m.keypoint_err_mm_mean = mean(&keypoint);
        m.keypoint_err_mm_p95 = percentile(&keypoint, 95.0);
        m.fingertip_err_mm_mean = mean(&collect(|a| a.fingertip_err_mm_mean));
        let palm = collect(|a| a.palm_err_cm);
        m.palm_err_cm_mean = mean(&palm);
        m.palm_err_cm_p95 = percentile(&palm, 95.0);
        m.palm_err_cm_rmse = rms(&palm);
        let forearm = collect(|a| a.forearm_err_cm);
        m.forearm_err_cm_mean = mean(&forearm);
        m.forearm_err_cm_p95 = percentile(&forearm, 95.0);
        m.reproj_err_px_mean = mean(&collect(|a| a.reproj_err_px_mean));
        let all_keypoint_errors: Vec<f64> = scored
            .iter()
            .flat_map(|a| a.keypoint_err_mm.iter().copied())
            .collect();
        let population = frames * self.truth.model.keypoints().len();
        if let Some(curve) = pck_curve(&all_keypoint_errors, population) {
            m.pck_auc_50mm = pck_auc(&curve);
            m.pck_curve = curve;
        }
        let main_cm: Vec<f64> = scored.iter().filter_map(|a| main_error_cm(a)).collect();
        m.frames_under_1cm = share_at_most(&main_cm, 1.0, frames);
        m.frames_under_2cm = share_at_most(&main_cm, 2.0, frames);
        m.frames_under_5cm = share_at_most(&main_cm, 5.0, frames);
        m.frames_scored = Some(scored.len() as u64);
        self.fill_floor(m, articulated);
    }

    /// crlb_ratio = palm RMSE / RMS floor over the frames that have both.
    fn fill_floor(&self, m: &mut Metrics, articulated: &[Option<ArticulatedFrameError>]) {
        let floors_cm: Vec<f64> = self
            .palm_floor_m
            .iter()
            .flatten()
            .map(|f| f * 100.0)
            .collect();
        m.crlb_frames = self.truth.palm_link.map(|_| floors_cm.len() as u64);
        m.crlb_palm_cm_rms = rms(&floors_cm);
        let (errors, floors): (Vec<f64>, Vec<f64>) = articulated
            .iter()
            .zip(&self.palm_floor_m)
            .filter_map(|(a, floor)| Some((a.as_ref()?.palm_err_cm?, (*floor)? * 100.0)))
            .unzip();
        m.crlb_ratio = match (rms(&errors), rms(&floors)) {
            (Some(e), Some(f)) if f > 0.0 => Some(e / f),
            _ => None,
        };
    }

    /// Lost frames: no state or main error beyond the threshold (articulated), or a present
    /// target not found (multi-target).
    fn fill_loss(
        &self,
        m: &mut Metrics,
        records: &mut [FrameRecord],
        articulated: &[Option<ArticulatedFrameError>],
        targets: Option<&crate::multi_target::MultiTargetSummary>,
    ) {
        let has_articulated = articulated.iter().any(Option::is_some);
        if !has_articulated && targets.is_none() {
            // nothing scored at all: every frame is lost
            records.iter_mut().for_each(|r| r.lost = true);
        }
        for (f, record) in records.iter_mut().enumerate() {
            if has_articulated {
                record.lost |= articulated[f]
                    .as_ref()
                    .and_then(main_error_cm)
                    .is_none_or(|e| e > self.config.loss_threshold_cm);
            } else if let Some(t) = targets {
                record.lost |= t.frames[f].target_missed;
            }
        }
        let lost: Vec<bool> = records.iter().map(|r| r.lost).collect();
        let s = loss_summary(&lost);
        m.lost_frames = Some(s.lost_frames as u64);
        m.track_losses = Some(s.losses as u64);
        m.reacquired = Some(s.reacquired as u64);
        m.reacquire_frames_mean = s.reacquire_frames_mean;
        m.reacquire_s_mean = s
            .reacquire_frames_mean
            .filter(|_| self.truth.frame_rate_hz > 0.0)
            .map(|f| f / self.truth.frame_rate_hz);
        m.flagged_lost_frames = Some(records.iter().filter(|r| r.flagged_lost).count() as u64);
    }

    fn fill_occlusion(&self, m: &mut Metrics, records: &[FrameRecord]) {
        let samples: Vec<OcclusionSample> = records
            .iter()
            .map(|r| OcclusionSample {
                occluded_fraction: r.occluded_fraction,
                palm_err_cm: r.palm_err_cm,
                keypoint_err_mm: r.keypoint_err_mm,
                ote_px: r.ote_px,
            })
            .collect();
        m.error_by_occlusion = bin_by_occlusion(&self.config.occlusion_edges, &samples);
        let heavy: Vec<&OcclusionSample> = samples
            .iter()
            .filter(|s| s.occluded_fraction >= HEAVY_OCCLUSION)
            .collect();
        m.palm_err_cm_occluded_mean = mean(
            &heavy
                .iter()
                .filter_map(|s| s.palm_err_cm)
                .collect::<Vec<_>>(),
        );
        m.keypoint_err_mm_occluded_mean = mean(
            &heavy
                .iter()
                .filter_map(|s| s.keypoint_err_mm)
                .collect::<Vec<_>>(),
        );
    }
}

/// Main position error of a frame in cm: the palm where there is one, else the MPJPE.
fn main_error_cm(a: &ArticulatedFrameError) -> Option<f64> {
    a.palm_err_cm.or(a.keypoint_err_mm_mean.map(|mm| mm / 10.0))
}

fn fill_multi_target(m: &mut Metrics, s: &crate::multi_target::MultiTargetSummary) {
    m.ote_px = s.ote_px;
    m.msor = s.msor;
    m.accuracy = s.accuracy;
    m.false_merge_ratio = s.false_merge_ratio;
    m.false_labels = Some(s.false_labels as u64);
    m.mota = s.mota;
    m.motp_px = s.motp_px;
    m.idf1 = s.idf1;
    m.idp = s.idp;
    m.idr = s.idr;
    m.id_switches = Some(s.id_switches as u64);
    m.misses = Some(s.misses as u64);
    m.false_positives = Some(s.false_positives as u64);
}

fn check_count(what: &'static str, expected: usize, got: usize) -> Result<(), EvalError> {
    if expected == got {
        Ok(())
    } else {
        Err(EvalError::FrameCount {
            what,
            expected,
            got,
        })
    }
}

/// Booleans as 0 / 1 in the per-frame CSV (what spreadsheets and pandas sum).
mod zero_one {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(value: &bool, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_u8(u8::from(*value))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<bool, D::Error> {
        match u8::deserialize(deserializer)? {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(serde::de::Error::custom(format!(
                "expected 0 or 1, got {other}"
            ))),
        }
    }
}
