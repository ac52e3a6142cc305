//! The typed, validated parameters of the family. Values marked [C] in the reading
//! (notes-shading-flow.md) are choices the paper leaves open; the rest are stated by it.

use serde::{Deserialize, Serialize};
use track_api::ParamError;

/// Where the generalized shading-flow constraint (eq. 9) is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShadingUse {
    /// Not at all.
    Off,
    /// Only in regions the intensity-change monitor switches on, replacing Lucas-Kanade
    /// there (the paper, sec. 4 and 7).
    Monitored,
    /// In every visible region, replacing Lucas-Kanade everywhere (no monitor).
    Everywhere,
}

/// What the shading cue does about the model's cast shadows on itself ([C], not in the paper,
/// whose Lambertian model has none): the shadow map of the model at the frame's starting
/// estimate under the fitted light ([`render::ShadowCaster`]) gives each shading sample the
/// fraction `v` of the light that reaches it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CastShadows {
    /// No shadows: `L(n) = c + max(0, b . n)` everywhere (the paper).
    Ignore,
    /// Shadow-aware prediction: `L(n) = c + v max(0, b . n)`.
    Predict,
    /// Samples the light does not reach in full (`v < 1`) are left out of the shading cue.
    Exclude,
}

/// Which cues make forces.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cues {
    /// Edge forces (eq. 1).
    pub edges: bool,
    /// Lucas-Kanade flow forces inside visible segments (eq. 2).
    pub flow: bool,
    /// The shading-flow constraint (eqs. 5-9).
    pub shading: ShadingUse,
}

/// Stiffness of each cue, per unit mass (1 / frame^2): a link of mass m whose samples of a
/// cue ask on average for a 3-D displacement d gets the force `m * gain * d` ([C]: the paper
/// only sums forces; per-link averaging keeps the palm from swamping the fingers).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// Edges.
    pub edge: f64,
    /// Lucas-Kanade flow.
    pub flow: f64,
    /// Shading flow (point force and torque).
    pub shading: f64,
    /// Capsule contact: displacement asked per metre of penetration (dimensionless).
    pub contact: f64,
}

/// The dynamic model's settings ([C] all: the paper states none).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsSettings {
    /// Integration substeps per pass (time is counted in frames: one pass is one frame of
    /// dynamics time).
    pub substeps: usize,
    /// Largest number of passes per frame: the paper iterates each frame until the forces
    /// balance; every pass re-renders the model at the current estimate (visibility and
    /// contour samples) and integrates one more frame of dynamics time against the same
    /// observed frame.
    pub passes: usize,
    /// A frame ends early when a pass moved the model's contour samples by less than this on
    /// average (px): the forces balance.
    pub settle_px: f64,
    /// Damping time constant (frames).
    pub damping_frames: f64,
    /// Density of the solids (kg/m^3).
    pub density: f64,
    /// Joint armature (kg m^2).
    pub armature: f64,
    /// Joint limits by lock-and-merge (false: limits ignored).
    pub joint_limits: bool,
    /// Stiffness (1 / frame^2) of a spring on every joint towards the estimate the frame
    /// started from: a joint off it by `dq` gets the torque `-k I_axis dq` (`I_axis` the
    /// child link's inertia about the joint axis). Not in the paper (a [C] of this crate):
    /// 0 is the paper's free joints.
    #[serde(default)]
    pub joint_stiffness: f64,
}

/// Edge cue settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeSettings {
    /// Canny smoothing (px).
    pub canny_sigma_px: f64,
    /// Canny low threshold (grey per px, on the encoded grey image).
    pub canny_low: f64,
    /// Canny high threshold.
    pub canny_high: f64,
    /// Largest distance from a model contour point to its edge (px).
    pub search_px: f64,
    /// Largest angle between the model contour normal and the edge normal (deg).
    pub orientation_tolerance_deg: f64,
    /// One contour sample every this many contour pixels.
    pub stride_px: usize,
    /// Half-width (px) of the dead zone of the normal residual about the half-pixel step
    /// position ([`crate::edges::normal_residual`]): 0.5 is pixel quantisation only (the
    /// first version, and the value when a stored parameter set lacks the field).
    #[serde(default = "default_dead_zone_px")]
    pub dead_zone_px: f64,
    /// Whether contour samples where the model's own projection shows another, farther link
    /// beyond the contour (an occlusion edge between links) pair with image edges (true: the
    /// first version, and the value when a stored parameter set lacks the field).
    #[serde(default = "default_true")]
    pub occlusion_contours: bool,
}

fn default_dead_zone_px() -> f64 {
    0.5
}

fn default_true() -> bool {
    true
}

/// Lucas-Kanade settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowSettings {
    /// Window radius (px): the window is 2 r + 1 wide.
    pub window_radius: usize,
    /// Pyramid levels.
    pub levels: usize,
    /// Samples stay this far inside their segment (px; occlusion edges included).
    pub band_px: usize,
    /// Smallest |grad I| of a flow sample (linear intensity per px).
    pub min_gradient: f64,
    /// Interior sample grid step (px).
    pub stride_px: usize,
    /// At most this many interior samples per link (uniformly thinned).
    pub max_samples_per_link: usize,
    /// The reading's min-eigenvalue test: a window whose smaller structure-tensor eigenvalue
    /// per pixel ((linear intensity per px)^2) is below this has no flow (aperture problem);
    /// only windows that converged count.
    pub min_eigenvalue: f64,
}

/// Shading-flow settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShadingSettings {
    /// Baumgarte stabilisation alpha (per frame; alpha * dt < 1).
    pub alpha: f64,
    /// Samples with n . l below this are dropped (grazing or unlit).
    pub min_cos: f64,
    /// Samples whose residual exceeds this (linear intensity) are dropped: cast shadows and
    /// mismatched pixels.
    pub residual_gate: f64,
    /// The model's cast shadows on itself.
    pub cast_shadows: CastShadows,
    /// Whether a region that uses shading drops its Lucas-Kanade forces (true: the paper's
    /// "replaced it with a more general equation", sec. 7) or keeps them beside the shading
    /// forces (false, [C]: eq. 9's normal-flow term then adds to the windowed flow).
    pub replaces_flow: bool,
    /// [C] A link's shading torque is applied only when its samples constrain more than one
    /// rotation axis: the second eigenvalue of `sum (n x b)(n x b)^T` over its lit samples at
    /// least this share of the first (0: always, the paper). A flat face gives one axis.
    pub min_torque_rank: f64,
}

/// The intensity-change monitor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonitorSettings {
    /// Relative change of a region's model-tracked mean intensity per frame that switches
    /// shading on.
    pub intensity_change: f64,
    /// Mean Lucas-Kanade residual (linear intensity) that switches shading on.
    pub lk_residual: f64,
    /// Frames a region stays on after its last trigger.
    pub hysteresis_frames: usize,
}

/// Every tunable of a shading-flow tracker.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Cues.
    pub cues: Cues,
    /// Cue stiffnesses.
    pub gains: Gains,
    /// Dynamics.
    pub dynamics: DynamicsSettings,
    /// Edges.
    pub edges: EdgeSettings,
    /// Flow.
    pub flow: FlowSettings,
    /// Shading.
    pub shading: ShadingSettings,
    /// Monitor.
    pub monitor: MonitorSettings,
}

impl Default for Params {
    /// All cues with the monitor; the reading's [C] values where it gives one.
    fn default() -> Self {
        Self {
            cues: Cues {
                edges: true,
                flow: true,
                shading: ShadingUse::Monitored,
            },
            gains: Gains {
                edge: 12.0,
                flow: 12.0,
                shading: 6.0,
                contact: 10.0,
            },
            dynamics: DynamicsSettings {
                substeps: 10,
                passes: 4,
                settle_px: 0.25,
                damping_frames: 0.25,
                density: 1000.0,
                armature: 1e-9,
                joint_limits: true,
                // [C], not in the paper: on the four 8 Hz hand20 sequences (3 seeds), 10
                // brings `shading_flow_edges_lk` from 16.6 to 12.1 deg mean joint error
                // (results/shading-flow.md, third round); 100 diverges
                joint_stiffness: 10.0,
            },
            edges: EdgeSettings {
                canny_sigma_px: 1.2,
                canny_low: 0.02,
                canny_high: 0.05,
                search_px: 12.0,
                orientation_tolerance_deg: 30.0,
                stride_px: 3,
                // departures from eq. 1, measured at the true pose (study
                // `shading_flow_diagnose`, modes `edges` and `still`): the Canny edge of a
                // shaded finger lies 1-3 px inside its silhouette (the dark rim under top
                // light, the terminator under side light), so residuals within 1.5 px of the
                // step count as matched (2.5 px holds still better but leaves a 5 mm palm
                // offset 3 mm off, test `passes`); and occlusion contours between two links,
                // where fingers of one shade show no edge, do not pair at all
                dead_zone_px: 1.5,
                occlusion_contours: false,
            },
            flow: FlowSettings {
                // 11 x 11 rather than the reading's 7 x 7: on the uniform-albedo skin a 7 x 7
                // window passes the eigenvalue test about half as often (study
                // `shading_flow_diagnose`, mode `flow`)
                window_radius: 5,
                levels: 3,
                band_px: 4,
                min_gradient: 0.02,
                stride_px: 2,
                max_samples_per_link: 48,
                min_eigenvalue: 1e-4,
            },
            shading: ShadingSettings {
                alpha: 0.3,
                min_cos: 0.1,
                residual_gate: 0.15,
                cast_shadows: CastShadows::Ignore,
                replaces_flow: true,
                min_torque_rank: 0.0,
            },
            monitor: MonitorSettings {
                intensity_change: 0.03,
                lk_residual: 0.01,
                hysteresis_frames: 2,
            },
        }
    }
}

impl Params {
    /// Refuses an invalid set, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        let c = &self.cues;
        ParamError::check(
            c.edges || c.flow || c.shading != ShadingUse::Off,
            "cues",
            format!("{c:?}"),
            "switch on at least one cue (edges, flow or shading)",
        )?;
        let g = &self.gains;
        for (field, v) in [
            ("gains.edge", g.edge),
            ("gains.flow", g.flow),
            ("gains.shading", g.shading),
            ("gains.contact", g.contact),
        ] {
            ParamError::within(field, v, 0.0, 100.0)?;
        }
        let d = &self.dynamics;
        ParamError::check(
            (1..=1000).contains(&d.substeps),
            "dynamics.substeps",
            d.substeps,
            "use 1 to 1000 substeps per pass",
        )?;
        ParamError::check(
            (1..=50).contains(&d.passes),
            "dynamics.passes",
            d.passes,
            "use 1 to 50 passes per frame",
        )?;
        ParamError::non_negative("dynamics.settle_px", d.settle_px)?;
        ParamError::positive("dynamics.damping_frames", d.damping_frames)?;
        ParamError::positive("dynamics.density", d.density)?;
        ParamError::positive("dynamics.armature", d.armature)?;
        ParamError::non_negative("dynamics.joint_stiffness", d.joint_stiffness)?;
        // semi-implicit Euler on the spring alone is stable for k dt^2 < 4; measured, the
        // tracker diverged at k = 100 with 10 substeps (k dt^2 = 1): keep k dt^2 <= 0.5
        let dt = 1.0 / d.substeps.max(1) as f64;
        ParamError::check(
            d.joint_stiffness * dt * dt <= 0.5,
            "dynamics.joint_stiffness",
            d.joint_stiffness,
            "use at most 0.5 substeps^2 (the explicit spring goes unstable beyond)",
        )?;
        let e = &self.edges;
        ParamError::positive("edges.canny_sigma_px", e.canny_sigma_px)?;
        ParamError::positive("edges.canny_low", e.canny_low)?;
        ParamError::check(
            e.canny_high.is_finite() && e.canny_high >= e.canny_low,
            "edges.canny_high",
            e.canny_high,
            "use a finite value at least edges.canny_low",
        )?;
        ParamError::positive("edges.search_px", e.search_px)?;
        ParamError::within(
            "edges.orientation_tolerance_deg",
            e.orientation_tolerance_deg,
            0.0,
            90.0,
        )?;
        ParamError::at_least("edges.stride_px", e.stride_px, 1)?;
        ParamError::within("edges.dead_zone_px", e.dead_zone_px, 0.0, 10.0)?;
        let f = &self.flow;
        ParamError::check(
            (1..=15).contains(&f.window_radius),
            "flow.window_radius",
            f.window_radius,
            "use a radius of 1 to 15 px",
        )?;
        ParamError::check(
            (1..=6).contains(&f.levels),
            "flow.levels",
            f.levels,
            "use 1 to 6 pyramid levels",
        )?;
        ParamError::non_negative("flow.min_gradient", f.min_gradient)?;
        ParamError::non_negative("flow.min_eigenvalue", f.min_eigenvalue)?;
        ParamError::at_least("flow.stride_px", f.stride_px, 1)?;
        ParamError::at_least("flow.max_samples_per_link", f.max_samples_per_link, 1)?;
        let s = &self.shading;
        ParamError::check(
            s.alpha.is_finite() && s.alpha >= 0.0 && s.alpha < 1.0,
            "shading.alpha",
            s.alpha,
            "use 0 <= alpha < 1 (alpha * dt >= 1 oscillates; dt is one frame)",
        )?;
        ParamError::within("shading.min_cos", s.min_cos, 0.0, 1.0)?;
        ParamError::positive("shading.residual_gate", s.residual_gate)?;
        ParamError::within("shading.min_torque_rank", s.min_torque_rank, 0.0, 1.0)?;
        let m = &self.monitor;
        ParamError::positive("monitor.intensity_change", m.intensity_change)?;
        ParamError::positive("monitor.lk_residual", m.lk_residual)?;
        Ok(())
    }
}
