//! The tracker: per frame, cue forces on the model's own samples, lifted to link wrenches,
//! drive the forward dynamics for `substeps` semi-implicit steps of one frame in total (time
//! is counted in frames); the carried velocity predicts the next frame (second order, sec. 1).
//!
//! Per frame k -> k + 1:
//! 1. the model at `q_k` is rendered and sampled ([`crate::segments`]);
//! 2. Canny edges of frame k + 1 and their distance transform ([`crate::edges`]);
//! 3. Lucas-Kanade from frame k to k + 1 at the interior samples with a strong gradient,
//!    started from the motion the carried velocity predicts, kept only where the window
//!    passes the min-eigenvalue test (`flow.min_eigenvalue`) and the iteration converged (the
//!    first version accepted any window above 1e-6 and any flow still moving after its
//!    iterations: measured against the true motion of the same surface points, its flow was
//!    off by 5.8 px where the true flow was 1.4 px on `hand20_palm_rotation_top`, 2.9 px
//!    against 0.4 px at 30 Hz; now 0.6 and 0.2 px); each tracked sample becomes a
//!    target pixel; its force at a substep is the remaining displacement to the target
//!    (at the first substep, without prediction, exactly the flow (u, v) of eq. 2);
//! 4. the monitor ([`crate::monitor`]) picks the regions where the shading constraint
//!    replaces Lucas-Kanade (or, with `shading.replaces_flow = false`, works beside it);
//!    with `shading.cast_shadows` on, the model's own shadow map at `q_k` under the fitted
//!    light dims each shading sample's light, and with `shading.min_torque_rank` a link's
//!    shading torque is kept only when its samples see more than one rotation axis
//!    ([`crate::shading::constrains_several_axes`]);
//! 5. substeps: at the current state every sample is re-projected, each cue's 2-D forces are
//!    turned into 3-D displacements ([`crate::projection`]), averaged per link and cue, and
//!    applied as link wrenches `m_link * gain * mean` (shading's rotation step as the torque
//!    `I_link * gain * mean`); capsule penalties are added; one ABA step with lock-and-merge
//!    limits follows;
//! 6. passes: steps 1 (render and sample at the current estimate) and 5 are repeated, each
//!    pass one more frame of dynamics time against the same frame k + 1, until the forces
//!    balance (a pass moves the contour samples by less than `settle_px` on average) or
//!    `passes` passes are done. The paper iterates each frame to equilibrium; the first
//!    version ran one pass, and the diagnosis (results/shading-flow.md, study
//!    `shading_flow_diagnose`) showed that one frame of dynamics time corrects only about
//!    15 % of a palm offset, so the palm lagged 70 degrees behind the palm rotation. The
//!    Lucas-Kanade targets and the shading samples of the frame are kept over the passes
//!    (their model points are re-projected at every substep); the contour samples,
//!    visibility and edge pairs are refreshed per pass.

use crate::contact::{Capsules, Penetration};
use crate::edges::{NearestEdgeCache, ObservedEdges};
use crate::images::{FrameImages, INTENSITY_SIGMA_PX};
use crate::monitor::{Monitor, RegionEvidence};
use crate::params::{CastShadows, Params, ShadingUse};
use crate::projection::{displacement_of_pixel_force, wrench_of_point_force};
use crate::segments::{ContourSample, InteriorSample, ModelView, Sampling, SegmentRenderer};
use crate::shading::{Lambertian, constrains_several_axes, normal_flow_step};
use kinematics::dynamics::inertia::join;
use kinematics::dynamics::{ArticulatedBody, DynState, DynamicsParams, Loads};
use kinematics::{Camera, LinkId, Model, Poses};
use nalgebra::{Point3, Vector2, Vector3, Vector6};
use std::collections::BTreeMap;
use std::sync::Arc;
use track_api::{Estimate, Observation, TrackError, Tracker, TrackerInit};
use vision::GrayF32;
use vision::filter::GaussianBlur;
use vision::flow::{FlowStatus, LkParams, track_points_with_guesses};

/// The body models the family tracks.
pub const BODIES: [&str; 1] = ["hand20"];

/// A shading-flow tracker (one per run).
pub struct ShadingFlowTracker {
    params: Params,
    run: Option<Run>,
}

impl ShadingFlowTracker {
    /// An uninitialised tracker with validated `params`.
    pub fn new(params: Params) -> Self {
        Self { params, run: None }
    }
}

/// A Lucas-Kanade target: the sample and where frame k + 1 shows it.
#[derive(Clone, Copy, Debug)]
struct FlowTarget {
    sample: InteriorSample,
    target: [f64; 2],
}

/// A shading sample with its previous constraint value and the light that reaches it.
#[derive(Clone, Copy, Debug)]
struct ShadingSample {
    sample: InteriorSample,
    previous_c: f64,
    /// The fitted light dimmed by the model's own cast shadow at the frame's starting pose
    /// (`shading.cast_shadows`; the undimmed light when shadows are ignored).
    light: Lambertian,
    /// Whether its torque is applied: its link's samples constrain more than one rotation
    /// axis this frame (`shading.min_torque_rank`).
    turns: bool,
}

/// Per-link sums of one cue.
#[derive(Clone, Debug)]
struct LinkSums {
    wrench: Vec<Vector6<f64>>,
    count: Vec<usize>,
}

impl LinkSums {
    fn new(links: usize) -> Self {
        Self {
            wrench: vec![Vector6::zeros(); links],
            count: vec![0; links],
        }
    }

    fn clear(&mut self) {
        self.wrench.fill(Vector6::zeros());
        self.count.fill(0);
    }

    fn add(&mut self, link: usize, wrench: Vector6<f64>) {
        self.wrench[link] += wrench;
        self.count[link] += 1;
    }

    /// Adds `scale[link] * gain * mean` of every link into `out`.
    fn apply_mean(&self, scale: &[f64], gain: f64, out: &mut [Vector6<f64>]) {
        for (l, w) in out.iter_mut().enumerate() {
            if self.count[l] > 0 {
                *w += self.wrench[l] * (scale[l] * gain / self.count[l] as f64);
            }
        }
    }
}

/// Everything a run keeps between frames.
struct Run {
    model: Arc<Model>,
    body: ArticulatedBody,
    camera: Arc<Camera>,
    segments: SegmentRenderer,
    edges: ObservedEdges,
    /// The edge lookups of the current pass's contour samples.
    edge_cache: NearestEdgeCache,
    blur: GaussianBlur,
    capsules: Capsules,
    monitor: Monitor,
    state: DynState,
    previous: Option<FrameImages>,
    light: Option<Lambertian>,
    masses: Vec<f64>,
    rotational: Vec<f64>,
    /// Per moving joint: its configuration index, torque index and inertia about its axis.
    springs: Vec<JointSpring>,
    /// The configuration the current frame started from (the joint springs' rest).
    anchor: Vec<f64>,
    frame: usize,
}

/// A joint's spring towards the frame's starting estimate.
#[derive(Clone, Copy, Debug)]
struct JointSpring {
    q_index: usize,
    torque_index: usize,
    inertia: f64,
}

/// The springs of every 1-DOF joint of `body`: the inertia of the child link about the joint
/// axis (parallel axis theorem).
fn joint_springs(model: &Model, body: &ArticulatedBody) -> Vec<JointSpring> {
    let base = body.velocity_len() - body.joint_dofs();
    model
        .layout()
        .params()
        .iter()
        .enumerate()
        .filter_map(|(q_index, p)| {
            let kinematics::ParamKind::JointAngle(j) = p.kind else {
                return None;
            };
            let torque_index = body.velocity_index(j)?.checked_sub(base)?;
            let joint = model.joint(j);
            let inertial = body.inertials().get(joint.child.0)?;
            let child_from_joint = joint.joint_from_child.inverse();
            let axis = child_from_joint.rotation * joint.axis.into_inner();
            let through = child_from_joint * Point3::origin();
            let arm = inertial.com - through;
            let perpendicular = arm - axis * arm.dot(&axis);
            let inertia =
                axis.dot(&(inertial.inertia * axis)) + inertial.mass * perpendicular.norm_squared();
            Some(JointSpring {
                q_index,
                torque_index,
                inertia,
            })
        })
        .collect()
}

impl Tracker for ShadingFlowTracker {
    fn init(&mut self, init: &TrackerInit) -> Result<(), TrackError> {
        let name = init.model.name();
        if !BODIES.contains(&name) {
            return Err(TrackError::Unsupported(format!(
                "shading_flow tracks {}, not \"{name}\"",
                BODIES.join(", ")
            )));
        }
        let q0 = init.initial_state.as_ref().ok_or_else(|| {
            TrackError::Unsupported(
                "shading_flow starts from a known pose: no initial state".into(),
            )
        })?;
        let camera = init
            .cameras
            .first()
            .cloned()
            .ok_or_else(|| TrackError::Unsupported("shading_flow needs one camera".into()))?;
        let d = &self.params.dynamics;
        let body = ArticulatedBody::new(
            Arc::clone(&init.model),
            DynamicsParams {
                density: d.density,
                armature: d.armature,
                damping_time: d.damping_frames,
            },
        )
        .map_err(|e| TrackError::Unsupported(e.to_string()))?;
        let state = body
            .at_rest(q0)
            .map_err(|e| TrackError::Unsupported(e.to_string()))?;
        let masses = body.inertials().iter().map(|i| i.mass).collect();
        let rotational = body
            .inertials()
            .iter()
            .map(|i| i.inertia.trace() / 3.0)
            .collect();
        let springs = joint_springs(&init.model, &body);
        self.run = Some(Run {
            springs,
            anchor: q0.clone(),
            segments: SegmentRenderer::new(&init.model),
            edges: ObservedEdges::new(&self.params.edges),
            edge_cache: NearestEdgeCache::default(),
            blur: GaussianBlur::new(INTENSITY_SIGMA_PX),
            capsules: Capsules::of_model(&init.model),
            monitor: Monitor::new(self.params.monitor),
            model: Arc::clone(&init.model),
            body,
            camera,
            state,
            previous: None,
            light: None,
            masses,
            rotational,
            frame: 0,
        });
        Ok(())
    }

    fn track(&mut self, observation: &Observation) -> Result<Estimate, TrackError> {
        let params = self.params;
        let run = self
            .run
            .as_mut()
            .ok_or_else(|| TrackError::Other("track before init".into()))?;
        let view = observation
            .views
            .first()
            .ok_or(TrackError::MissingInput(track_api::Inputs::COLOUR))?;
        let images = FrameImages::of_view(view, &run.blur, params.flow.levels)?;
        let grey = view.grey()?;
        let matched = match run.previous.take() {
            None => {
                run.light = run.fit_light(&params, &images);
                0.0
            }
            Some(previous) => {
                let before = run.state.clone();
                let matched = run.track_frame(&params, &previous, &images, grey);
                if matched.is_err()
                    || run
                        .state
                        .q
                        .iter()
                        .chain(&run.state.v)
                        .any(|v| !v.is_finite())
                {
                    // keep the last good pose, at rest
                    run.state = DynState {
                        q: before.q,
                        v: vec![0.0; before.v.len()],
                    };
                }
                matched.unwrap_or(0.0)
            }
        };
        run.previous = Some(images);
        run.frame += 1;
        Ok(Estimate {
            state: Some(run.state.q.clone()),
            confidence: matched.clamp(0.0, 1.0),
            iterations: (params.dynamics.substeps * params.dynamics.passes) as u32,
            ..Estimate::default()
        })
    }
}

impl Run {
    fn poses(&self, q: &[f64]) -> Result<Poses, TrackError> {
        self.model
            .forward(q)
            .map_err(|e| TrackError::Diverged(e.to_string()))
    }

    fn view_at(&mut self, params: &Params, poses: &Poses) -> ModelView {
        let sampling = Sampling::of(params);
        self.segments
            .view(&self.model, poses, &self.camera, &sampling)
    }

    /// The view with contour samples only: what a frame's later passes refresh.
    fn contour_view_at(&mut self, params: &Params, poses: &Poses) -> ModelView {
        let sampling = Sampling {
            max_interior_per_link: 0,
            ..Sampling::of(params)
        };
        self.segments
            .view(&self.model, poses, &self.camera, &sampling)
    }

    /// The light from the first frame at the known pose (see [`crate::shading`]).
    fn fit_light(&mut self, params: &Params, images: &FrameImages) -> Option<Lambertian> {
        if params.cues.shading == ShadingUse::Off {
            return None;
        }
        let poses = self.poses(&self.state.q).ok()?;
        let view = self.view_at(params, &poses);
        let samples: Vec<(&InteriorSample, Vector3<f64>, f64)> = view
            .interior
            .iter()
            .filter_map(|s| {
                let n = normal_world(&poses, s);
                images.sample(s.pixel).map(|i| (s, n, i))
            })
            .collect();
        let pairs: Vec<(Vector3<f64>, f64)> = samples.iter().map(|(_, n, i)| (*n, *i)).collect();
        let fit = Lambertian::fit(&pairs)?;
        if params.shading.cast_shadows == CastShadows::Ignore
            || !self.segments.cast_shadows(&self.model, &poses, &-fit.light)
        {
            return Some(fit);
        }
        // Refit with the model's cast shadows under the first fit's light: `c + v max(0, b . n)
        // = c + max(0, b . (v n))` for v >= 0, so a sample seen through visibility v enters
        // the same fit with its normal scaled by v (a shadowed one constrains c alone).
        let dimmed: Vec<(Vector3<f64>, f64)> = samples
            .iter()
            .map(|(s, n, i)| {
                (
                    n * self.segments.light_visibility(&point_world(&poses, s)),
                    *i,
                )
            })
            .collect();
        Lambertian::fit(&dimmed).or(Some(fit))
    }

    fn project(
        &self,
        poses: &Poses,
        link: usize,
        p: &Point3<f64>,
    ) -> Option<(Point3<f64>, [f64; 2])> {
        let world = poses.world_from_link(LinkId(link)) * p;
        let px = self.camera.project(&world)?;
        Some((world, [px.x, px.y]))
    }

    /// Tracks one frame (`grey`: its encoded grey image, for Canny); returns the share of
    /// contour samples with an edge.
    fn track_frame(
        &mut self,
        params: &Params,
        previous: &FrameImages,
        next: &FrameImages,
        grey: &GrayF32,
    ) -> Result<f64, TrackError> {
        self.anchor.clone_from(&self.state.q);
        let poses_k = self.poses(&self.state.q)?;
        let view = self.view_at(params, &poses_k);
        if params.cues.edges {
            let (w, h) = grey.size();
            let bounds = view
                .bounds
                .unwrap_or([0, 0, w.saturating_sub(1), h.saturating_sub(1)]);
            self.edges.detect(grey, bounds);
        }
        let predicted = {
            let tangent = self.body.tangent_velocity(&self.state);
            let q = self.model.layout().integrate(&self.state.q, &tangent, 1.0);
            self.poses(&q)?
        };
        let flow_targets = if params.cues.flow {
            self.flow_targets(params, &view, &predicted, previous, next)
        } else {
            Vec::new()
        };
        let shading_on =
            self.shading_regions(params, &view, &predicted, previous, next, &flow_targets);
        let flow_targets: Vec<FlowTarget> = flow_targets
            .into_iter()
            .filter(|t| !(params.shading.replaces_flow && shading_on(t.sample.region)))
            .collect();
        let shading_samples = self.shading_samples(params, &view, &poses_k, previous, shading_on);
        // The paper iterates each frame until the forces balance: pass after pass, the model
        // is re-rendered at the current estimate (visibility, occluding contour) and driven
        // for one more frame of dynamics time against the same frame k + 1.
        let mut view = view;
        let mut matched = 0.0;
        for pass in 0..params.dynamics.passes {
            if pass > 0 {
                let poses = self.poses(&self.state.q)?;
                view = self.contour_view_at(params, &poses);
            }
            let contour: Vec<ContourSample> = if params.cues.edges {
                view.contour
                    .iter()
                    .filter(|s| params.edges.occlusion_contours || !s.against_link)
                    .copied()
                    .collect()
            } else {
                Vec::new()
            };
            let before = self.state.q.clone();
            matched = self.integrate(params, &contour, &flow_targets, &shading_samples, next)?;
            if self.contour_motion_px(&view.contour, &before)? < params.dynamics.settle_px {
                break;
            }
        }
        Ok(matched)
    }

    /// The frame's shading samples: the interior samples of the regions that use shading,
    /// each with its constraint value in frame k at `poses_k` and the light that reaches it.
    /// The cast shadows are those of the model at `poses_k`, kept over the frame's passes:
    /// the constraint's derivative ignores how a shadow moves with the pose.
    fn shading_samples(
        &mut self,
        params: &Params,
        view: &ModelView,
        poses_k: &Poses,
        previous: &FrameImages,
        shading_on: impl Fn(usize) -> bool,
    ) -> Vec<ShadingSample> {
        let Some(light) = self.light else {
            return Vec::new();
        };
        if params.cues.shading == ShadingUse::Off {
            return Vec::new();
        }
        let candidates: Vec<&InteriorSample> = view
            .interior
            .iter()
            .filter(|s| shading_on(s.region))
            .collect();
        // the shadow map only when a sample uses it
        let shadows = params.shading.cast_shadows != CastShadows::Ignore
            && !candidates.is_empty()
            && self
                .segments
                .cast_shadows(&self.model, poses_k, &-light.light);
        let mut samples: Vec<ShadingSample> = candidates
            .into_iter()
            .filter_map(|s| {
                let visibility = if shadows {
                    self.segments.light_visibility(&point_world(poses_k, s))
                } else {
                    1.0
                };
                if params.shading.cast_shadows == CastShadows::Exclude && visibility < 1.0 {
                    return None;
                }
                let lit = light.dimmed(visibility);
                let i = previous.sample(s.pixel)?;
                let n = normal_world(poses_k, s);
                Some(ShadingSample {
                    sample: *s,
                    previous_c: i - lit.intensity(&n),
                    light: lit,
                    turns: true,
                })
            })
            .collect();
        if params.shading.min_torque_rank > 0.0 {
            let turning = torque_rank_links(
                &samples,
                poses_k,
                self.model.links().len(),
                params.shading.min_torque_rank,
            );
            for s in &mut samples {
                s.turns = turning[s.sample.link];
            }
        }
        samples
    }

    /// Mean image motion (px) of the contour samples between the state `before` and now.
    fn contour_motion_px(
        &self,
        contour: &[ContourSample],
        before: &[f64],
    ) -> Result<f64, TrackError> {
        let (a, b) = (self.poses(before)?, self.poses(&self.state.q)?);
        let mut sum = 0.0;
        let mut count = 0usize;
        for s in contour {
            if let (Some((_, p)), Some((_, r))) = (
                self.project(&a, s.link, &s.point_in_link),
                self.project(&b, s.link, &s.point_in_link),
            ) {
                sum += (p[0] - r[0]).hypot(p[1] - r[1]);
                count += 1;
            }
        }
        Ok(if count == 0 { 0.0 } else { sum / count as f64 })
    }

    fn flow_targets(
        &self,
        params: &Params,
        view: &ModelView,
        predicted: &Poses,
        previous: &FrameImages,
        next: &FrameImages,
    ) -> Vec<FlowTarget> {
        let strong: Vec<&InteriorSample> = view
            .interior
            .iter()
            .filter(|s| {
                previous
                    .gradient(s.pixel)
                    .is_some_and(|g| g[0].hypot(g[1]) > params.flow.min_gradient)
            })
            .collect();
        let mut points = Vec::with_capacity(strong.len());
        let mut guesses = Vec::with_capacity(strong.len());
        for s in &strong {
            let guess = self
                .project(predicted, s.link, &s.point_in_link)
                .map_or([0.0; 2], |(_, p)| [p[0] - s.pixel[0], p[1] - s.pixel[1]]);
            points.push([s.pixel[0] as f32, s.pixel[1] as f32]);
            guesses.push([guess[0] as f32, guess[1] as f32]);
        }
        let lk = LkParams {
            window_radius: params.flow.window_radius,
            levels: params.flow.levels,
            max_iterations: 10,
            epsilon_px: 0.03,
            min_eigenvalue: params.flow.min_eigenvalue as f32,
        };
        let flows =
            track_points_with_guesses(&previous.pyramid, &next.pyramid, &points, &guesses, &lk);
        strong
            .iter()
            .zip(flows)
            .filter(|(_, f)| f.status == FlowStatus::Converged)
            .map(|(s, f)| FlowTarget {
                sample: **s,
                target: [
                    s.pixel[0] + f64::from(f.flow[0]),
                    s.pixel[1] + f64::from(f.flow[1]),
                ],
            })
            .collect()
    }

    /// The regions that use shading this frame, as a predicate.
    fn shading_regions(
        &mut self,
        params: &Params,
        view: &ModelView,
        predicted: &Poses,
        previous: &FrameImages,
        next: &FrameImages,
        flow_targets: &[FlowTarget],
    ) -> impl Fn(usize) -> bool + use<> {
        let mode = if self.light.is_some() {
            params.cues.shading
        } else {
            ShadingUse::Off
        };
        if mode == ShadingUse::Monitored {
            let mut evidence: BTreeMap<usize, RegionEvidence> = BTreeMap::new();
            for s in &view.interior {
                let (Some(i0), Some((_, p))) = (
                    previous.sample(s.pixel),
                    self.project(predicted, s.link, &s.point_in_link),
                ) else {
                    continue;
                };
                let Some(i1) = next.sample(p) else { continue };
                let e = evidence.entry(s.region).or_default();
                e.previous_sum += i0;
                e.next_sum += i1;
                e.count += 1;
            }
            for t in flow_targets {
                let (Some(i0), Some(i1)) = (previous.sample(t.sample.pixel), next.sample(t.target))
                else {
                    continue;
                };
                let e = evidence.entry(t.sample.region).or_default();
                e.lk_residual_sum += (i1 - i0).abs();
                e.lk_count += 1;
            }
            self.monitor.update(self.frame, &evidence);
        }
        let monitor = self.monitor.clone();
        let frame = self.frame;
        move |region| match mode {
            ShadingUse::Off => false,
            ShadingUse::Everywhere => true,
            ShadingUse::Monitored => monitor.is_on(region, frame),
        }
    }

    /// The substeps of one frame.
    fn integrate(
        &mut self,
        params: &Params,
        contour: &[ContourSample],
        flow: &[FlowTarget],
        shading: &[ShadingSample],
        next: &FrameImages,
    ) -> Result<f64, TrackError> {
        let links = self.model.links().len();
        let mut edge_sums = LinkSums::new(links);
        let mut flow_sums = LinkSums::new(links);
        let mut shading_sums = LinkSums::new(links);
        let mut torque_sums = LinkSums::new(links);
        let mut loads = Loads::zero(&self.body);
        let mut penetrations: Vec<Penetration> = Vec::new();
        let dt = 1.0 / params.dynamics.substeps as f64;
        let mut matched = 0usize;
        let mut edge_cache = std::mem::take(&mut self.edge_cache);
        edge_cache.reset(contour.len());
        for _ in 0..params.dynamics.substeps {
            let poses = self.poses(&self.state.q)?;
            for s in [
                &mut edge_sums,
                &mut flow_sums,
                &mut shading_sums,
                &mut torque_sums,
            ] {
                s.clear();
            }
            matched = self.edge_forces(&poses, contour, &mut edge_cache, &mut edge_sums);
            self.flow_forces(&poses, flow, &mut flow_sums);
            self.shading_forces(
                params,
                &poses,
                shading,
                next,
                &mut shading_sums,
                &mut torque_sums,
            );
            loads.clear();
            let g = &params.gains;
            edge_sums.apply_mean(&self.masses, g.edge, &mut loads.link_wrenches);
            flow_sums.apply_mean(&self.masses, g.flow, &mut loads.link_wrenches);
            shading_sums.apply_mean(&self.masses, g.shading, &mut loads.link_wrenches);
            torque_sums.apply_mean(&self.rotational, g.shading, &mut loads.link_wrenches);
            self.contact_forces(params, &poses, &mut penetrations, &mut loads);
            self.spring_torques(params, &mut loads);
            let stepped = if params.dynamics.joint_limits {
                self.body.step(&mut self.state, &loads, dt).map(|_| ())
            } else {
                self.body.step_free(&mut self.state, &loads, dt)
            };
            stepped.map_err(|e| TrackError::Diverged(e.to_string()))?;
        }
        self.edge_cache = edge_cache;
        Ok(if contour.is_empty() {
            0.0
        } else {
            matched as f64 / contour.len() as f64
        })
    }

    /// The joint springs towards the frame's starting estimate (`dynamics.joint_stiffness`).
    fn spring_torques(&self, params: &Params, loads: &mut Loads) {
        let k = params.dynamics.joint_stiffness;
        if k <= 0.0 {
            return;
        }
        for s in &self.springs {
            let dq = self.state.q[s.q_index] - self.anchor[s.q_index];
            loads.joint_torques[s.torque_index] -= k * s.inertia * dq;
        }
    }

    fn edge_forces(
        &self,
        poses: &Poses,
        contour: &[ContourSample],
        cache: &mut NearestEdgeCache,
        sums: &mut LinkSums,
    ) -> usize {
        let mut matched = 0;
        for (i, s) in contour.iter().enumerate() {
            let Some((world, p)) = self.project(poses, s.link, &s.point_in_link) else {
                continue;
            };
            let Some(f) = self.edges.force_cached(cache, i, p, &s.normal_px) else {
                continue;
            };
            matched += 1;
            let d = displacement_of_pixel_force(&self.camera, &world, &f);
            sums.add(s.link, wrench_of_point_force(&world, &d));
        }
        matched
    }

    fn flow_forces(&self, poses: &Poses, flow: &[FlowTarget], sums: &mut LinkSums) {
        for t in flow {
            let Some((world, p)) = self.project(poses, t.sample.link, &t.sample.point_in_link)
            else {
                continue;
            };
            let f = Vector2::new(t.target[0] - p[0], t.target[1] - p[1]);
            let d = displacement_of_pixel_force(&self.camera, &world, &f);
            sums.add(t.sample.link, wrench_of_point_force(&world, &d));
        }
    }

    fn shading_forces(
        &self,
        params: &Params,
        poses: &Poses,
        shading: &[ShadingSample],
        next: &FrameImages,
        point_sums: &mut LinkSums,
        torque_sums: &mut LinkSums,
    ) {
        let Some(light) = self.light else { return };
        for s in shading {
            let Some((world, p)) = self.project(poses, s.sample.link, &s.sample.point_in_link)
            else {
                continue;
            };
            let n = normal_world(poses, &s.sample);
            // the grazing test is geometric: the undimmed light's direction
            if light.cosine(&n) < params.shading.min_cos {
                continue;
            }
            let Some((i, g)) = next.sample_with_gradient(p) else {
                continue;
            };
            let r = s.light.residual(i, &n, s.previous_c, params.shading.alpha);
            if r.abs() > params.shading.residual_gate {
                continue;
            }
            let step = normal_flow_step(g, r);
            let d =
                displacement_of_pixel_force(&self.camera, &world, &Vector2::new(step[0], step[1]));
            point_sums.add(s.sample.link, wrench_of_point_force(&world, &d));
            if s.turns {
                torque_sums.add(
                    s.sample.link,
                    join(&Vector3::zeros(), &s.light.rotation_step(&n, r)),
                );
            }
        }
    }

    fn contact_forces(
        &self,
        params: &Params,
        poses: &Poses,
        penetrations: &mut Vec<Penetration>,
        loads: &mut Loads,
    ) {
        if params.gains.contact <= 0.0 {
            return;
        }
        self.capsules.penetrations(poses, penetrations);
        for p in penetrations.iter() {
            let mass = self.masses[p.link_a].min(self.masses[p.link_b]);
            let f = p
                .force_on_a(mass * params.gains.edge.max(params.gains.flow) * params.gains.contact);
            loads.link_wrenches[p.link_a] += wrench_of_point_force(&p.point_a, &f);
            loads.link_wrenches[p.link_b] += wrench_of_point_force(&p.point_b, &(-f));
        }
    }
}

/// Per link, whether its shading samples turn it ([`crate::shading::constrains_several_axes`]
/// over the link's samples at `poses`).
fn torque_rank_links(
    samples: &[ShadingSample],
    poses: &Poses,
    links: usize,
    min_rank: f64,
) -> Vec<bool> {
    (0..links)
        .map(|link| {
            constrains_several_axes(
                samples
                    .iter()
                    .filter(|s| s.sample.link == link)
                    .map(|s| (normal_world(poses, &s.sample), s.light.light)),
                min_rank,
            )
        })
        .collect()
}

/// A sample's world point at `poses`.
fn point_world(poses: &Poses, s: &InteriorSample) -> Point3<f64> {
    poses.world_from_link(LinkId(s.link)) * s.point_in_link
}

/// A sample's world normal at `poses`.
fn normal_world(poses: &Poses, s: &InteriorSample) -> Vector3<f64> {
    poses.world_from_link(LinkId(s.link)).rotation * s.normal_in_link
}
