//! The tracker: detection in the first frame, then one update per frame by the variant's
//! method (and re-detection of a lost hand).
//!
//! - `cpmc` ([S] Algorithm 4.2): per target, AR(2) prediction, the depth of each particle read
//!   from the frame ([R/C]: eq. 5 has no depth term; the mean depth of the skin pixels its box
//!   counts within `depth_gate_m` of the prediction replaces it), colour weight
//!   `exp(-λ1 D^2)` times [C] the centre-surround factor `exp(-λ1 surround (1 - fit)^2)`
//!   (and, when `depth_sigma_m` is set, a depth-consistency factor); then, for targets whose previous
//!   estimates are closer than `interaction_px` to another's ([S] includes face-hand pairs),
//!   the competition potential against each partner's frozen colour-only estimate and the
//!   motion-consistency terms; normalise, estimate (weighted mean), resample (systematic).
//! - `spf`: the same without interaction (λ2..λ6 unused).
//! - `mcmc_pf` (Khan, Balch and Dellaert 2004): one joint chain over the three targets;
//!   Metropolis-Hastings moves one random target to a sample of its predicted mixture
//!   (prediction of a random previous sample), accepted on `L * Πψ` with the MRF potential
//!   `ψ = exp(-γ IoU)` between boxes ([C]); `particles` samples kept after 25 % burn-in.
//! - `mean_shift` (Comaniciu et al.; [S] "MS"): the same reference histograms, at most
//!   `mean_shift_iterations` shifts of the box to the `sqrt(q_u / p_u)`-weighted centroid.
//!
//! Absence ([C], the papers have no rule): a target whose best Bhattacharyya distance
//! exceeds `absent_distance` is not reported that frame; its particles lose their velocity.
//! A box holding fewer skin pixels than `min_coverage` times the reference's (scaled by the
//! box area) scores distance 1: a few skin pixels at a box's edge are not the target.
//! [C] A hand absent for [`REDETECT_AFTER_FRAMES`] frames is re-detected
//! ([`crate::detect::redetect_hand`]: the largest free skin blob on its side of the face) and
//! its filter restarted there with the reference histogram of the first detection; the papers
//! describe no recovery (the notes' "no re-detection"), and without one a hand lost once is
//! lost for the rest of a 20 s video.
//! [C] While a target is absent its particles search: the position noise of its prediction
//! is [`SEARCH_NOISE`] times the tracking noise.
//! Each target keeps the label of its first detection for the whole run; a re-detected hand is
//! looked for on its own side of the face.

use crate::detect::{Detection, detect, redetect_hand};
use crate::frame::{CountTable, Exclusion, Frame, PixelBox, SkinGate, bhattacharyya, box_at};
use crate::pf::{
    Noise, Particle, competition_log, motion_log, normalise, systematic_indices, weighted_mean,
};
use crate::skin::SkinModel;
use crate::{Method, Params};
use kinematics::Camera;
use seeded::Stream;
use std::sync::Arc;
use track_api::{Estimate, Observation, TargetEstimate, TrackError, Tracker, TrackerInit};

/// A hand absent this many frames in a row is looked for again among the skin blobs.
pub const REDETECT_AFTER_FRAMES: usize = 5;

/// [C] The ring of the centre-surround term, as a share of the box's size on every side.
pub const SURROUND_RING: f64 = 0.25;

/// Prediction noise of an absent target's particles, in units of the tracking noise.
pub const SEARCH_NOISE: f64 = 3.0;

/// The model name the family tracks.
pub const MODEL_NAME: &str = "seated_user";

/// One tracked target.
#[derive(Clone, Debug)]
struct TargetState {
    detection: Detection,
    reference: Vec<f32>,
    /// Pixels the reference histogram counted.
    reference_count: usize,
    size0: [f64; 2],
    particles: Vec<Particle>,
    /// Estimate at t-1 (its `prev` is the estimate at t-2).
    estimate: Particle,
    present: bool,
    /// Best Bhattacharyya distance of the last update.
    best_distance: f64,
    /// Consecutive frames absent.
    absent_frames: usize,
}

/// A CPMC-family tracker.
pub struct CpmcTracker {
    params: Params,
    skin: Result<Arc<SkinModel>, String>,
    camera: Option<Arc<Camera>>,
    rng: Stream,
    targets: Vec<TargetState>,
    scratch: Vec<f32>,
}

/// What a tracker holds for one target, read-only (for diagnostics outside the crate; the
/// studies compare it with the truth).
#[derive(Clone, Copy, Debug)]
pub struct TargetView<'a> {
    /// Which target.
    pub target: track_api::Target,
    /// Whether it was reported in the last frame.
    pub present: bool,
    /// The last estimate.
    pub estimate: Particle,
    /// The particles after the last update.
    pub particles: &'a [Particle],
    /// The box size at scale 1 (px).
    pub size0: [f64; 2],
    /// The reference histogram.
    pub reference: &'a [f32],
    /// Pixels the reference counted.
    pub reference_count: usize,
    /// Best Bhattacharyya distance of the last update.
    pub best_distance: f64,
}

impl CpmcTracker {
    /// Every tracked target, read-only.
    pub fn targets(&self) -> Vec<TargetView<'_>> {
        self.targets
            .iter()
            .map(|t| TargetView {
                target: t.detection.target,
                present: t.present,
                estimate: t.estimate,
                particles: &t.particles,
                size0: t.size0,
                reference: &t.reference,
                reference_count: t.reference_count,
                best_distance: t.best_distance,
            })
            .collect()
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// A tracker with `params` and the shipped skin model.
    pub fn new(params: Params) -> Self {
        Self {
            params,
            skin: SkinModel::shipped()
                .map(Arc::new)
                .map_err(|e| e.to_string()),
            camera: None,
            rng: Stream::new(0, "cpmc"),
            targets: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// The prediction noise of target `t` (wider while it is absent).
    fn noise(&self, t: usize) -> Noise {
        let search = if self.targets[t].present {
            1.0
        } else {
            SEARCH_NOISE
        };
        Noise {
            xy_px: self.params.sigma_xy_px * search,
            z_m: self.params.sigma_z_m,
            scale: self.params.sigma_scale,
            velocity_gain: self.params.velocity_gain,
        }
    }

    /// The far end of the depth band: [S] the face depth plus a margin once the face is
    /// tracked, [G]'s fixed far limit before.
    fn far_m(&self) -> f64 {
        self.targets
            .iter()
            .find(|t| t.detection.target == track_api::Target::Face)
            .map_or(self.params.depth_far_m, |f| {
                (f.estimate.z + self.params.face_depth_margin_m).min(self.params.depth_far_m)
            })
    }

    fn start(&mut self, frame: &Frame<'_>, detections: Vec<Detection>) {
        let n = self.params.particles;
        let face = detections
            .iter()
            .find(|d| d.target == track_api::Target::Face)
            .map(|d| (d.bbox, d.z_m));
        self.targets = detections
            .into_iter()
            .map(|d| {
                let centre = [(d.bbox[0] + d.bbox[2]) / 2.0, (d.bbox[1] + d.bbox[3]) / 2.0];
                let mut reference = Vec::new();
                let exclude = face
                    .filter(|_| d.target != track_api::Target::Face)
                    .and_then(|(b, z)| self.face_exclusion(b, z));
                let (reference_count, _) = frame.histogram_and_depth(
                    &d.bbox,
                    Some(d.z_m),
                    self.params.depth_gate_m,
                    exclude.as_ref(),
                    &mut reference,
                );
                let p = Particle::at(centre[0], centre[1], d.z_m);
                TargetState {
                    detection: d,
                    reference,
                    reference_count,
                    size0: [d.bbox[2] - d.bbox[0], d.bbox[3] - d.bbox[1]],
                    particles: vec![p; n],
                    estimate: p,
                    present: true,
                    best_distance: 0.0,
                    absent_frames: 0,
                }
            })
            .collect();
    }

    /// [C] The face box a hand's histogram leaves out ([`Exclusion`]), when that is on.
    fn face_exclusion(&self, face_box: [f64; 4], face_z: f64) -> Option<Exclusion> {
        (self.params.face_exclusion_m > 0.0).then_some(Exclusion {
            bbox: face_box,
            nearer_than_m: face_z - self.params.face_exclusion_m,
        })
    }

    /// The exclusion target `t`'s histograms use: the face's last box for a hand.
    fn exclusion_of(&self, t: usize) -> Option<Exclusion> {
        if self.targets[t].detection.target == track_api::Target::Face {
            return None;
        }
        let face = self
            .targets
            .iter()
            .position(|x| x.detection.target == track_api::Target::Face)?;
        let e = self.targets[face].estimate;
        self.face_exclusion(self.box_of(face, &e), e.z)
    }

    /// Colour log-weight of a particle, and its depth read from the frame: [C] the mean depth
    /// of the skin pixels its histogram counted (within `depth_gate_m` of its predicted
    /// depth), so that a particle drifting off the hand onto the body behind keeps the hand's
    /// depth instead of adopting the body's.
    fn colour_weight(
        &mut self,
        frame: &Frame<'_>,
        t: usize,
        exclude: Option<&Exclusion>,
        table: Option<&CountTable>,
        p: &mut Particle,
    ) -> f64 {
        let target = &self.targets[t];
        let b = box_at([p.x, p.y], [p.s * target.size0[0], p.s * target.size0[1]]);
        let (counted, z) = frame.histogram_and_depth(
            &b,
            Some(p.z),
            self.params.depth_gate_m,
            exclude,
            &mut self.scratch,
        );
        let predicted_z = p.z;
        if let Some(z) = z {
            p.z = z;
        }
        let d = if !self.covered(t, counted, p.s) {
            1.0
        } else {
            bhattacharyya(&target.reference, &self.scratch)
        };
        let target = &mut self.targets[t];
        target.best_distance = target.best_distance.min(d);
        let misfit = table.map_or(0.0, |table| {
            let fit = frame.centre_surround(table, &b, SURROUND_RING);
            self.params.surround * (1.0 - fit) * (1.0 - fit)
        });
        let depth_jump = if self.params.depth_sigma_m > 0.0 {
            let r = (p.z - predicted_z) / self.params.depth_sigma_m;
            0.5 * r * r
        } else {
            0.0
        };
        -self.params.lambdas.colour * (d * d + misfit) - depth_jump
    }

    /// [C] Target `t`'s centre-surround table for this frame (at its last depth), when the
    /// surround term is on, over the cells of `region` (the whole grid when `None`; the
    /// region changes the cost only, [`Frame::count_table`]).
    fn count_table(
        &self,
        frame: &Frame<'_>,
        t: usize,
        exclude: Option<&Exclusion>,
        region: Option<&PixelBox>,
    ) -> Option<CountTable> {
        (self.params.surround > 0.0).then(|| {
            frame.count_table(
                Some(self.targets[t].estimate.z),
                self.params.depth_gate_m,
                exclude,
                region,
            )
        })
    }

    /// The bounding box of target `t`'s boxes at the particles `ps` grown by the surround
    /// ring: the cells [`Frame::centre_surround`] reads for them.
    fn cloud_region(&self, t: usize, ps: &[Particle]) -> PixelBox {
        let size0 = self.targets[t].size0;
        let grow = 1.0 + 2.0 * SURROUND_RING;
        ps.iter().fold(
            [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ],
            |r, p| {
                let b = box_at([p.x, p.y], [grow * p.s * size0[0], grow * p.s * size0[1]]);
                [
                    r[0].min(b[0]),
                    r[1].min(b[1]),
                    r[2].max(b[2]),
                    r[3].max(b[3]),
                ]
            },
        )
    }

    /// Whether a box of scale `s` counted enough pixels to be scored against target `t`'s
    /// reference.
    fn covered(&self, t: usize, counted: usize, s: f64) -> bool {
        let need = self.params.min_coverage * self.targets[t].reference_count as f64 * s * s;
        counted >= 4 && counted as f64 >= need
    }

    /// The metric camera-frame position (mm) of an image position and depth.
    fn camera_mm(&self, x: f64, y: f64, z: f64) -> [f64; 3] {
        self.camera.as_ref().map_or([x, y, z * 1000.0], |c| {
            let p = c.backproject(x, y, z);
            [p.x * 1000.0, p.y * 1000.0, p.z * 1000.0]
        })
    }

    /// `cpmc` and `spf`: one update of every target.
    fn particle_filters(&mut self, frame: &Frame<'_>, interact: bool) {
        let k = self.targets.len();
        let mut predicted: Vec<Vec<Particle>> = Vec::with_capacity(k);
        let mut log_w: Vec<Vec<f64>> = Vec::with_capacity(k);
        for t in 0..k {
            self.targets[t].best_distance = 1.0;
            let noise = self.noise(t);
            let exclude = self.exclusion_of(t);
            let mut ps: Vec<Particle> = self.targets[t]
                .particles
                .clone()
                .iter()
                .map(|p| p.predict(&noise, &mut self.rng))
                .collect();
            let region = self.cloud_region(t, &ps);
            let table = self.count_table(frame, t, exclude.as_ref(), Some(&region));
            let lw: Vec<f64> = ps
                .iter_mut()
                .map(|p| self.colour_weight(frame, t, exclude.as_ref(), table.as_ref(), p))
                .collect();
            predicted.push(ps);
            log_w.push(lw);
        }
        if interact {
            self.interaction(&predicted, &mut log_w);
        }
        for t in 0..k {
            let w = normalise(&log_w[t]);
            let mean = weighted_mean(&predicted[t], &w);
            let u0 = self.rng.uniform();
            let n = self.params.particles;
            let mut next: Vec<Particle> = systematic_indices(&w, u0, n)
                .into_iter()
                .map(|i| predicted[t][i])
                .collect();
            if !self.conclude(t, mean) {
                // stop: no velocity while unseen
                for p in &mut next {
                    p.prev = [p.x, p.y, p.z];
                }
            }
            self.targets[t].particles = next;
        }
    }

    /// The CPMC interaction terms added to the colour log-weights.
    fn interaction(&self, predicted: &[Vec<Particle>], log_w: &mut [Vec<f64>]) {
        let k = self.targets.len();
        let provisional: Vec<Particle> = (0..k)
            .map(|t| weighted_mean(&predicted[t], &normalise(&log_w[t])))
            .collect();
        let l = &self.params.lambdas;
        for i in 0..k {
            let own = &self.targets[i].estimate;
            let partners: Vec<usize> = (0..k)
                .filter(|&j| j != i && self.targets[j].present)
                .filter(|&j| {
                    let other = &self.targets[j].estimate;
                    (own.x - other.x).hypot(own.y - other.y) < self.params.interaction_px
                })
                .collect();
            if partners.is_empty() {
                continue;
            }
            let now = self.camera_mm(own.x, own.y, own.z);
            let before = self.camera_mm(own.prev[0], own.prev[1], own.prev[2]);
            let v_ref = [now[0] - before[0], now[1] - before[1], now[2] - before[2]];
            for (p, w) in predicted[i].iter().zip(log_w[i].iter_mut()) {
                for &j in &partners {
                    let e = &provisional[j];
                    let d = (p.x - e.x).hypot(p.y - e.y);
                    *w += competition_log(l, d, (p.z - e.z) * 1000.0);
                }
                let at = self.camera_mm(p.x, p.y, p.z);
                let from = self.camera_mm(p.prev[0], p.prev[1], p.prev[2]);
                let v = [at[0] - from[0], at[1] - from[1], at[2] - from[2]];
                let d_prev = (p.x - own.x).hypot(p.y - own.y);
                *w += motion_log(l, d_prev, v, v_ref);
            }
        }
    }

    /// `mcmc_pf`: the joint Metropolis-Hastings chain.
    fn mcmc(&mut self, frame: &Frame<'_>) {
        let noises: Vec<Noise> = (0..self.targets.len()).map(|t| self.noise(t)).collect();
        let k = self.targets.len();
        let n = self.params.particles;
        let burn = (n as f64 * self.params.burn_in / (1.0 - self.params.burn_in)).round() as usize;
        for t in 0..k {
            self.targets[t].best_distance = 1.0;
        }
        let mut current: Vec<Particle> = (0..k)
            .map(|t| {
                let e = self.targets[t].estimate;
                let [x, y, z] = e.predicted_mean_with(self.params.velocity_gain);
                Particle {
                    x,
                    y,
                    z,
                    s: e.s,
                    prev: [e.x, e.y, e.z],
                }
            })
            .collect();
        let excludes: Vec<Option<Exclusion>> = (0..k).map(|t| self.exclusion_of(t)).collect();
        let tables: Vec<Option<CountTable>> = (0..k)
            .map(|t| self.count_table(frame, t, excludes[t].as_ref(), None))
            .collect();
        let mut log_l: Vec<f64> = (0..k)
            .map(|t| {
                let mut p = current[t];
                let w =
                    self.colour_weight(frame, t, excludes[t].as_ref(), tables[t].as_ref(), &mut p);
                current[t] = p;
                w
            })
            .collect();
        let mut kept: Vec<Vec<Particle>> = vec![Vec::with_capacity(n); k];
        for step in 0..burn + n {
            let t = self.rng.index(k);
            let from = self.targets[t].particles[self.rng.index(self.targets[t].particles.len())];
            let mut proposal = from.predict(&noises[t], &mut self.rng);
            let lp = self.colour_weight(
                frame,
                t,
                excludes[t].as_ref(),
                tables[t].as_ref(),
                &mut proposal,
            );
            let ratio = lp + self.mrf_log(t, &proposal, &current)
                - log_l[t]
                - self.mrf_log(t, &current[t], &current);
            if self.rng.uniform().ln() < ratio {
                current[t] = proposal;
                log_l[t] = lp;
            }
            if step >= burn {
                for (kept_t, c) in kept.iter_mut().zip(&current) {
                    kept_t.push(*c);
                }
            }
        }
        for (t, samples) in kept.into_iter().enumerate() {
            let w = vec![1.0 / samples.len().max(1) as f64; samples.len()];
            let mean = weighted_mean(&samples, &w);
            self.targets[t].particles = if self.conclude(t, mean) {
                samples
            } else {
                vec![self.targets[t].estimate; n]
            };
        }
    }

    /// Counts absent frames, and restarts each hand absent for [`REDETECT_AFTER_FRAMES`] at a
    /// free skin blob on its side of the face, when there is one.
    fn redetect_lost_hands(&mut self, frame: &Frame<'_>) {
        for t in &mut self.targets {
            t.absent_frames = if t.present { 0 } else { t.absent_frames + 1 };
        }
        let Some(face) = self
            .targets
            .iter()
            .position(|t| t.detection.target == track_api::Target::Face)
        else {
            return;
        };
        for t in 0..self.targets.len() {
            if t == face || self.targets[t].absent_frames < REDETECT_AFTER_FRAMES {
                continue;
            }
            let face_box = self.box_of(face, &self.targets[face].estimate);
            let taken: Vec<[f64; 4]> = (0..self.targets.len())
                .filter(|&j| j != t && j != face && self.targets[j].present)
                .map(|j| self.box_of(j, &self.targets[j].estimate))
                .collect();
            let hand = self.targets[t].detection.target;
            let Some(found) =
                redetect_hand(frame, self.params.min_blob_px, hand, &face_box, &taken)
            else {
                continue;
            };
            let centre = [
                (found.bbox[0] + found.bbox[2]) / 2.0,
                (found.bbox[1] + found.bbox[3]) / 2.0,
            ];
            let p = Particle::at(centre[0], centre[1], found.z_m);
            let target = &mut self.targets[t];
            target.particles = vec![p; self.params.particles];
            target.estimate = p;
            target.present = true;
            target.absent_frames = 0;
        }
    }

    /// Ends target `t`'s update: present when its best distance is within `absent_distance`,
    /// and then `estimate` (its `prev` replaced by the last estimate) is the new estimate; an
    /// absent target keeps its place with zero velocity. Returns whether it is present.
    fn conclude(&mut self, t: usize, estimate: Particle) -> bool {
        let absent_distance = self.params.absent_distance;
        let target = &mut self.targets[t];
        target.present = target.best_distance <= absent_distance;
        let last = [target.estimate.x, target.estimate.y, target.estimate.z];
        if target.present {
            target.estimate = Particle {
                prev: last,
                ..estimate
            };
        } else {
            target.estimate.prev = last;
        }
        target.present
    }

    /// The MRF log-potential of target `t` at `p` against the others of `joint`.
    fn mrf_log(&self, t: usize, p: &Particle, joint: &[Particle]) -> f64 {
        let own = self.box_of(t, p);
        -self.params.mrf_gamma
            * (0..joint.len())
                .filter(|&j| j != t)
                .map(|j| iou(&own, &self.box_of(j, &joint[j])))
                .sum::<f64>()
    }

    fn box_of(&self, t: usize, p: &Particle) -> [f64; 4] {
        let s = self.targets[t].size0;
        box_at([p.x, p.y], [p.s * s[0], p.s * s[1]])
    }

    /// `mean_shift`: every target's box shifted to its mode.
    fn mean_shift(&mut self, frame: &Frame<'_>) {
        for t in 0..self.targets.len() {
            let mut c = [self.targets[t].estimate.x, self.targets[t].estimate.y];
            let z = self.targets[t].estimate.z;
            let size = self.targets[t].size0;
            let exclude = self.exclusion_of(t);
            for _ in 0..self.params.mean_shift_iterations {
                let b = box_at(c, size);
                frame.histogram_and_depth(
                    &b,
                    Some(z),
                    self.params.depth_gate_m,
                    exclude.as_ref(),
                    &mut self.scratch,
                );
                let q = &self.targets[t].reference;
                let (mut su, mut sv, mut sw) = (0.0, 0.0, 0.0);
                for (u, v) in frame.grid_pixels(&b) {
                    if !frame.counts(u, v)
                        || exclude
                            .is_some_and(|e| e.excludes(u as f64, v as f64, frame.depth_at(u, v)))
                    {
                        continue;
                    }
                    let bin = frame.bin(u, v);
                    let p = f64::from(self.scratch[bin]);
                    if p > 0.0 {
                        let w = (f64::from(q[bin]) / p).sqrt();
                        su += w * u as f64;
                        sv += w * v as f64;
                        sw += w;
                    }
                }
                if sw <= 0.0 {
                    break;
                }
                let next = [su / sw, sv / sw];
                let moved = (next[0] - c[0]).hypot(next[1] - c[1]);
                c = next;
                if moved < 0.5 {
                    break;
                }
            }
            let b = box_at(c, size);
            let (n, _) = frame.histogram_and_depth(
                &b,
                Some(z),
                self.params.depth_gate_m,
                exclude.as_ref(),
                &mut self.scratch,
            );
            let d = if !self.covered(t, n, 1.0) {
                1.0
            } else {
                bhattacharyya(&self.targets[t].reference, &self.scratch)
            };
            let z_new = frame
                .median_depth(&b)
                .filter(|m| (m - z).abs() <= 0.3)
                .unwrap_or(z);
            self.targets[t].best_distance = d;
            self.conclude(
                t,
                Particle {
                    x: c[0],
                    y: c[1],
                    z: z_new,
                    s: 1.0,
                    prev: [0.0; 3],
                },
            );
        }
    }

    fn estimate(&self, iterations: u32) -> Estimate {
        let targets: Vec<TargetEstimate> = self
            .targets
            .iter()
            .filter(|t| t.present)
            .map(|t| {
                let e = &t.estimate;
                let position_m = self.camera.as_ref().map(|c| {
                    let p = c.world_from_camera() * c.backproject(e.x, e.y, e.z);
                    [p.x, p.y, p.z]
                });
                TargetEstimate {
                    label: t.detection.target.label().to_string(),
                    centre_px: [e.x, e.y],
                    position_m: position_m.filter(|p| p.iter().all(|v| v.is_finite())),
                    bbox_px: box_at([e.x, e.y], [e.s * t.size0[0], e.s * t.size0[1]]),
                }
            })
            .collect();
        let confidence = if self.targets.is_empty() {
            0.0
        } else {
            let mean_d = self.targets.iter().map(|t| t.best_distance).sum::<f64>()
                / self.targets.len() as f64;
            (1.0 - mean_d).clamp(0.0, 1.0)
        };
        Estimate {
            state: None,
            lost: targets.is_empty(),
            targets,
            confidence,
            iterations,
        }
    }
}

fn iou(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let area = |r: &[f64; 4]| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let inter = area(&[
        a[0].max(b[0]),
        a[1].max(b[1]),
        a[2].min(b[2]),
        a[3].min(b[3]),
    ]);
    let union = area(a) + area(b) - inter;
    if union > 0.0 { inter / union } else { 0.0 }
}

impl Tracker for CpmcTracker {
    fn init(&mut self, init: &TrackerInit) -> Result<(), TrackError> {
        if init.model.name() != MODEL_NAME {
            return Err(TrackError::Unsupported(format!(
                "CPMC tracks the seated user (model `{MODEL_NAME}`), not `{}`",
                init.model.name()
            )));
        }
        let camera = init
            .cameras
            .first()
            .ok_or_else(|| TrackError::Unsupported("CPMC needs one RGB-D camera".into()))?;
        if let Err(e) = &self.skin {
            return Err(TrackError::Other(e.clone()));
        }
        self.camera = Some(Arc::clone(camera));
        self.rng = Stream::new(init.seed, &format!("cpmc/{:?}", self.params.method));
        self.targets.clear();
        Ok(())
    }

    fn track(&mut self, observation: &Observation) -> Result<Estimate, TrackError> {
        let Some(view) = observation.views.first() else {
            return Ok(self.estimate(0));
        };
        let (colour, depth) = (view.colour()?, view.depth()?);
        if colour.size() != depth.size() {
            return Err(TrackError::Other(format!(
                "colour {:?} and depth {:?} differ in size",
                colour.size(),
                depth.size()
            )));
        }
        let model = self
            .skin
            .as_ref()
            .map(Arc::clone)
            .map_err(|e| TrackError::Other(e.clone()))?;
        let gate = SkinGate {
            model: &model,
            threshold: self.params.skin_ratio_threshold,
        };
        let frame = Frame::new(
            colour,
            depth,
            self.params.sample_stride,
            self.params.depth_near_m,
            self.far_m(),
            Some(gate),
        )
        .with_histograms(
            vision::histogram::HsvBins::new(
                self.params.bins[0],
                self.params.bins[1],
                self.params.bins[2],
            ),
            self.params.background_bin,
        );
        if self.targets.is_empty() {
            if let Some(found) = detect(&frame, self.params.min_blob_px) {
                self.start(&frame, found);
            }
            return Ok(self.estimate(1));
        }
        let n = self.params.particles as u32;
        match self.params.method {
            Method::Cpmc => self.particle_filters(&frame, true),
            Method::Spf => self.particle_filters(&frame, false),
            Method::McmcPf => self.mcmc(&frame),
            Method::MeanShift => self.mean_shift(&frame),
        }
        self.redetect_lost_hands(&frame);
        Ok(self.estimate(n * self.targets.len() as u32))
    }
}
