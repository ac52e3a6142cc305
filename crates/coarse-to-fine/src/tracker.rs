//! The coarse-to-fine tracker: `track_api::Tracker` for the KUKA LWR4 + SDH2.
//!
//! Per frame (Rauch et al. sec. III-G):
//!
//! 1. accept the frame's keypoint detections ([`crate::keypoints`]); at every use, tasks beyond
//!    the outlier gate ([`crate::keypoints::KeypointGate`]) are left out;
//! 2. on the first frame with detections, sample `init_samples` states from the joint
//!    distributions ([`crate::sampling`], stream `coarse_to_fine/initial_samples` of the
//!    harness's seed, so every variant with the same seed starts from the same samples) and
//!    keep the one with the smallest keypoint objective (the mean `|d_v|` over all accepted
//!    detections; it does not depend on `w_e`, so `coarse_to_fine_kp` and `coarse_to_fine`
//!    select the same start);
//! 3. when edges are on and some link uses them, detect the observed edges once over the
//!    region the body can reach ([`crate::edges`]);
//! 4. `iterations` times: forward kinematics; keypoint tasks of the links on keypoints; if
//!    needed, render the hypothesis ([`crate::hypothesis`]; the first `coarse_iterations` at
//!    1 / `coarse_render_scale` resolution, the others at 1 / `render_scale`,
//!    [`Params::render_scale_at`](crate::Params::render_scale_at)) and extract its edges (or, with
//!    `rerender_px > 0`, move the last render's edges with their links while they moved less
//!    than that), pair them and add the edge tasks of the links on edges; one damped
//!    Gauss-Newton step on the active columns ([`crate::objective`], with the temporal prior
//!    towards the frame's warm start), projected into the joint limits;
//! 5. from the keypoint distances at the final state, update the per-link cues and the stage
//!    ([`crate::switching`]), and decide `lost` and the confidence.
//!
//! The camera pose is known and never optimised. Warm start: each frame starts from the
//! previous frame's estimate.
//!
//! `lost` is set when the median keypoint distance after the iterations exceeds
//! `lost_keypoint_error_m`, when fewer than `min_keypoints` detections were accepted, or when a
//! step produced a non-finite state (the step is then undone). The confidence is the share of
//! accepted keypoints within `link_switch_m` of their line of sight. The state returned is
//! always finite; before the first initialisation it is `None`.

use crate::edges::{EdgeAssociation, EdgeExtraction, ModelEdges, ObservedEdges};
use crate::hypothesis::HypothesisRenderer;
use crate::keypoints::{KeypointGate, KeypointObservation, accepted_keypoints, keypoint_objective};
use crate::objective::{LinkWeights, Objective, Prior};
use crate::p2l::LineOfSight;
use crate::params::Params;
use crate::sampling::sample_states;
use crate::switching::{Cue, LinkDistances, LinkRoles, Stage, Switching};
use kinematics::{LinkId, Model, Poses};
use seeded::Stream;
use std::sync::Arc;
use track_api::{Estimate, Observation, TrackError, Tracker, TrackerInit, View};

/// The body model this tracker is written for.
pub const MODEL_NAME: &str = "kuka_lwr4_sdh2";

/// Margin (px) around the projected bounding boxes when rendering a hypothesis; the
/// bounds are conservative already, this only absorbs rounding.
const RENDER_MARGIN_PX: usize = 2;

/// Diagnostics of the last frame, for tests, examples and reports.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameReport {
    /// Accepted keypoint detections.
    pub keypoints_accepted: usize,
    /// Edge tasks in the last iteration.
    pub edge_tasks: usize,
    /// Model edge pixels in the last iteration (all cameras).
    pub model_edge_pixels: usize,
    /// Observed edge pixels (all cameras).
    pub observed_edge_pixels: usize,
    /// Hypothesis renders this frame.
    pub renders: usize,
    /// Median keypoint distance at the final state (m).
    pub keypoint_error_m: Option<f64>,
    /// The keypoint objective of the selected initial sample, on the frame it was selected.
    pub init_objective_m: Option<f64>,
    /// The selected initial sample (raw state, before the frame's iterations), on the frame
    /// it was selected.
    pub init_state: Option<Vec<f64>>,
    /// The stage the frame was tracked in.
    pub stage: Option<Stage>,
    /// Links on edges during the frame.
    pub links_on_edges: usize,
}

/// Per-camera working state.
struct CameraWork {
    hypothesis: HypothesisRenderer,
    observed: ObservedEdges,
    model_edges: ModelEdges,
}

/// Everything that lives between `init` and the end of the sequence.
struct Run {
    model: Arc<Model>,
    roles: LinkRoles,
    seed: u64,
    state: Option<Vec<f64>>,
    switching: Switching,
    objective: Objective,
    poses: Poses,
    cameras: Vec<CameraWork>,
}

/// The tracker's name in its messages.
const NAME: &str = "coarse_to_fine";

/// The tracker. Make it with [`CoarseToFine::new`] or take a registered variant of
/// [`crate::CoarseToFineFamily`].
pub struct CoarseToFine {
    params: Params,
    run: Option<Run>,
    report: FrameReport,
}

impl CoarseToFine {
    /// A tracker with `params` (refused, naming the field, if invalid).
    pub fn new(params: Params) -> Result<Self, track_api::ParamError> {
        params.validate()?;
        Ok(Self::with_valid(params))
    }

    /// A tracker with `params` already validated.
    pub(crate) fn with_valid(params: Params) -> Self {
        Self {
            params,
            run: None,
            report: FrameReport::default(),
        }
    }

    /// Its parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Diagnostics of the last tracked frame.
    pub fn last_frame(&self) -> &FrameReport {
        &self.report
    }

    /// The per-link cues and stage in effect for the next frame (`None` before `init`).
    pub fn switching(&self) -> Option<&Switching> {
        self.run.as_ref().map(|r| &r.switching)
    }
}

impl Tracker for CoarseToFine {
    fn init(&mut self, init: &TrackerInit) -> Result<(), TrackError> {
        let model = Arc::clone(&init.model);
        if model.name() != MODEL_NAME {
            return Err(TrackError::Unsupported(format!(
                "{NAME} tracks the `{MODEL_NAME}` model only, not `{}`",
                model.name()
            )));
        }
        let palm = model.link_id(&self.params.palm_link).map_err(|e| {
            TrackError::Unsupported(format!("palm_link `{}`: {e}", self.params.palm_link))
        })?;
        if init.cameras.is_empty() {
            return Err(TrackError::Unsupported(format!(
                "{} needs at least one camera",
                NAME
            )));
        }
        let links = model.links().len();
        let columns = model.layout().tangent_len();
        let cameras = init
            .cameras
            .iter()
            .map(|_| CameraWork {
                hypothesis: HypothesisRenderer::new(&model),
                observed: ObservedEdges::new(self.params.canny),
                model_edges: ModelEdges::new(),
            })
            .collect();
        self.run = Some(Run {
            roles: LinkRoles::new(&model, palm),
            seed: init.seed,
            state: None,
            switching: Switching::new(links),
            objective: Objective::new(links, columns),
            poses: Poses::for_model(&model),
            cameras,
            model,
        });
        self.report = FrameReport::default();
        Ok(())
    }

    fn track(&mut self, observation: &Observation) -> Result<Estimate, TrackError> {
        let run = self
            .run
            .as_mut()
            .ok_or_else(|| TrackError::Other(format!("{}: track called before init", NAME)))?;
        if observation.views.len() != run.cameras.len() {
            return Err(TrackError::Unsupported(format!(
                "{}: {} views but {} cameras at init",
                NAME,
                observation.views.len(),
                run.cameras.len()
            )));
        }
        let params = &self.params;
        let detections = observation.detections.as_deref();
        let keypoints = accepted_keypoints(&run.model, &observation.views, detections, params);
        let mut report = FrameReport {
            keypoints_accepted: keypoints.len(),
            ..FrameReport::default()
        };
        if run.state.is_none() {
            let Some(distributions) = detections.and_then(|d| d.joint_distributions.as_ref())
            else {
                return Err(TrackError::Unsupported(format!(
                    "{} initialises from joint-position distributions, but frame {} has none (use a detector that provides them)",
                    NAME, observation.frame
                )));
            };
            let mut rng = Stream::new(run.seed, "coarse_to_fine/initial_samples");
            let base = run.model.layout().neutral();
            let samples = sample_states(
                distributions,
                run.model.layout(),
                &base,
                params.init_samples,
                &mut rng,
            )
            .map_err(|e| TrackError::Other(format!("{}: {e}", NAME)))?;
            match select_sample(
                &run.model,
                samples,
                &keypoints,
                &params.keypoint_gate(),
                &mut run.poses,
            ) {
                Some((q, objective)) => {
                    report.init_state = Some(q.clone());
                    run.state = Some(q);
                    report.init_objective_m = Some(objective);
                }
                None => {
                    self.report = report;
                    return Ok(Estimate {
                        lost: true,
                        ..Estimate::default()
                    });
                }
            }
        }
        let Some(mut q) = run.state.clone() else {
            return Err(TrackError::Other(format!(
                "{}: no state after initialisation",
                NAME
            )));
        };
        report.stage = Some(run.switching.stage());
        report.links_on_edges = run.switching.links_on_edges();
        let frame = FrameWork {
            params,
            model: &run.model,
            roles: &run.roles,
            switching: &run.switching,
            keypoints: &keypoints,
            views: &observation.views,
        };
        let edges_wanted = frame.edges_wanted();
        if edges_wanted {
            run.model
                .forward_into(&q, &mut run.poses)
                .map_err(|e| TrackError::Diverged(format!("{}: {e}", NAME)))?;
            for (work, view) in run.cameras.iter_mut().zip(&observation.views) {
                let rect = work
                    .hypothesis
                    .bounds(&view.camera, &run.poses, params.roi_margin_px)
                    .unwrap_or(vision::Rect::new(0, 0, 0, 0));
                work.observed.detect(view.colour()?, rect);
                report.observed_edge_pixels += work.observed.len();
            }
        }
        let mut iterations = 0;
        let mut diverged = false;
        let warm_start = q.clone();
        for iteration in 0..params.iterations {
            if run.model.forward_into(&q, &mut run.poses).is_err() {
                diverged = true;
                break;
            }
            run.objective.clear();
            frame.add_keypoint_tasks(&mut run.objective, &run.poses);
            if edges_wanted {
                frame.add_edge_tasks(
                    &mut run.objective,
                    &run.poses,
                    params.render_scale_at(iteration),
                    &mut run.cameras,
                    &mut report,
                );
            }
            let stage = run.switching.stage();
            let active = run.roles.active_columns(stage);
            let offset = run.model.layout().difference(&warm_start, &q);
            let prior = (params.temporal_prior_m > 0.0).then_some(Prior {
                offset: &offset,
                weight_m: params.temporal_prior_m,
            });
            let Some(delta) = run.objective.step(
                |l| {
                    LinkWeights::of(
                        run.switching.cue(l),
                        params.edge_weight,
                        params.keypoint_weight_on_edges,
                        run.roles.tracked(l, stage),
                    )
                },
                &active,
                params.damping_m,
                prior,
                params.max_step_rad,
            ) else {
                break;
            };
            let mut next = run.model.layout().integrate(&q, delta.as_slice(), 1.0);
            run.model.layout().project(&mut next);
            if !next.iter().all(|v| v.is_finite()) {
                diverged = true;
                break;
            }
            q = next;
            iterations += 1;
        }
        if run.model.forward_into(&q, &mut run.poses).is_err() {
            diverged = true;
        }
        let raw: Vec<f64> = keypoints.iter().map(|k| k.distance_m(&run.poses)).collect();
        let distances = link_distances(&run.model, &keypoints, &raw);
        let (error, confidence) = summary(&raw, params.link_switch_m);
        run.switching.update(&run.roles, &distances, params);
        report.keypoint_error_m = error;
        let lost = diverged
            || keypoints.len() < params.min_keypoints
            || error.is_none_or(|e| e > params.lost_keypoint_error_m);
        run.state = Some(q.clone());
        self.report = report;
        Ok(Estimate {
            state: Some(q),
            targets: Vec::new(),
            confidence,
            lost,
            iterations,
        })
    }
}

/// The sample with the smallest keypoint objective and that objective; `None` without
/// keypoints or samples.
fn select_sample(
    model: &Model,
    samples: Vec<Vec<f64>>,
    keypoints: &[KeypointObservation],
    gate: &KeypointGate,
    poses: &mut Poses,
) -> Option<(Vec<f64>, f64)> {
    let mut best: Option<(Vec<f64>, f64)> = None;
    for q in samples {
        if model.forward_into(&q, poses).is_err() {
            continue;
        }
        let objective = keypoint_objective(keypoints, poses, gate)?;
        if best.as_ref().is_none_or(|(_, b)| objective < *b) {
            best = Some((q, objective));
        }
    }
    best
}

/// Per-link keypoint distances (`distances_m[i]` of `keypoints[i]`), outliers included: a
/// link whose keypoints all look like outliers is as likely off itself, and must not keep a
/// cue for want of distances.
fn link_distances(
    model: &Model,
    keypoints: &[KeypointObservation],
    distances_m: &[f64],
) -> Vec<LinkDistances> {
    let mut out = vec![LinkDistances::default(); model.links().len()];
    for (k, d) in keypoints.iter().zip(distances_m) {
        if let Some(link) = out.get_mut(k.link.0) {
            link.add(*d);
        }
    }
    out
}

/// The median keypoint distance (robust to a detector's outliers, yet large when most of the
/// body is off) and the share within `near_m`.
fn summary(distances_m: &[f64], near_m: f64) -> (Option<f64>, f64) {
    let mut sorted: Vec<f64> = distances_m
        .iter()
        .copied()
        .filter(|d| d.is_finite())
        .collect();
    sorted.sort_by(f64::total_cmp);
    let median = (!sorted.is_empty()).then(|| sorted[sorted.len() / 2]);
    let near = sorted.iter().filter(|d| **d < near_m).count();
    let confidence = if distances_m.is_empty() {
        0.0
    } else {
        near as f64 / distances_m.len() as f64
    };
    (median, confidence)
}

/// The read-only inputs of one frame's iterations.
struct FrameWork<'a> {
    params: &'a Params,
    model: &'a Model,
    roles: &'a LinkRoles,
    switching: &'a Switching,
    keypoints: &'a [KeypointObservation],
    views: &'a [View],
}

impl FrameWork<'_> {
    /// Whether any link tracked in the current stage uses edges.
    fn edges_wanted(&self) -> bool {
        let stage = self.switching.stage();
        self.params.uses_edges()
            && (0..self.model.links().len())
                .any(|l| self.switching.cue(l) == Cue::Edges && self.roles.tracked(l, stage))
    }

    /// Whether `link`'s tasks of `cue` count now.
    fn uses(&self, link: usize, cue: Cue) -> bool {
        self.switching.cue(link) == cue && self.roles.tracked(link, self.switching.stage())
    }

    fn add_keypoint_tasks(&self, objective: &mut Objective, poses: &Poses) {
        let inliers = self
            .params
            .keypoint_gate()
            .inlier_distances(self.keypoints, poses);
        for (k, inlier) in self.keypoints.iter().zip(inliers) {
            let wanted = self.uses(k.link.0, Cue::Keypoints)
                || (self.params.keypoint_weight_on_edges > 0.0 && self.uses(k.link.0, Cue::Edges));
            if inlier.is_some() && wanted {
                let p = k.model_point(poses);
                objective.add(Cue::Keypoints, self.model, poses, k.link, &p, &k.line);
            }
        }
    }

    fn add_edge_tasks(
        &self,
        objective: &mut Objective,
        poses: &Poses,
        render_scale: usize,
        cameras: &mut [CameraWork],
        report: &mut FrameReport,
    ) {
        let rules = EdgeExtraction {
            occluding_contours: self.params.occluding_contours,
            depth_step_m: self.params.depth_step_m,
            label_edges: self.params.label_edges,
            stride: self.params.edge_stride,
        };
        let association = EdgeAssociation {
            normal_tolerance_rad: self.params.edge_normal_tolerance_deg.to_radians() as f32,
        };
        report.edge_tasks = 0;
        report.model_edge_pixels = 0;
        for (work, view) in cameras.iter_mut().zip(self.views) {
            let camera = &view.camera;
            let rerender = self.params.rerender_px;
            let reuse = rerender > 0.0 && work.model_edges.follow(camera, poses) <= rerender;
            if !reuse {
                let Some(rect) = work.hypothesis.bounds(camera, poses, RENDER_MARGIN_PX) else {
                    continue;
                };
                let Some(region) = HypothesisRenderer::region(camera, rect, render_scale) else {
                    continue;
                };
                let (depth, labels) = work.hypothesis.render(self.model, poses, &region);
                report.renders += 1;
                work.model_edges
                    .extract_links(depth, labels, &region, poses, &rules, |link| {
                        self.uses(link, Cue::Edges)
                    });
            }
            report.model_edge_pixels += work.model_edges.pixels().len();
            let world_from_camera = camera.world_from_camera();
            for edge in work.model_edges.pixels() {
                if !self.uses(edge.link, Cue::Edges) {
                    continue;
                }
                let Some([ox, oy]) = association.pair(&work.observed, edge) else {
                    continue;
                };
                let line = LineOfSight::of_pixel(camera, ox, oy, None);
                let p = world_from_camera * edge.point_camera;
                let task = line.task(&p);
                if task.d_v.norm() > self.params.edge_reject_m {
                    continue;
                }
                objective.add_task(
                    Cue::Edges,
                    self.model,
                    poses,
                    LinkId(edge.link),
                    &p,
                    &line,
                    &task,
                );
                report.edge_tasks += 1;
            }
        }
    }
}
