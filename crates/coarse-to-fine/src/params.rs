//! The tracker's parameters. Defaults follow Rauch et al. (2019) where the paper gives a
//! value; the others are artrack's choices, documented with their reason.

use track_api::ParamError;
use vision::canny::CannyParams;

/// Every tunable of the coarse-to-fine tracker (serialised as reports and results.json print
/// it; unknown fields are refused when a variant is made from data).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Global edge weight `w_e` (eqs. 7-8): 0 = keypoints only, 1 = keypoints + edges.
    pub edge_weight: f64,
    /// Optimiser iterations per frame. Paper: 10.
    pub iterations: u32,
    /// Configurations sampled for the initialisation. Paper: 50.
    pub init_samples: usize,
    /// Keypoint detections scoring below this are rejected. Paper: 0.5.
    pub min_keypoint_score: f64,
    /// Model and observed edge normals must agree within this (degrees). Paper: 8.
    pub edge_normal_tolerance_deg: f64,
    /// Edge tasks with `|d_v|` above this are rejected (m). Paper: 0.05.
    pub edge_reject_m: f64,
    /// A link uses edges once all its keypoint distances are below this (m). Paper: 0.02.
    pub link_switch_m: f64,
    /// Arm-and-palm tracking switches to the full state below this upper-link keypoint
    /// error (m). Paper: 0.02.
    pub full_state_enter_m: f64,
    /// ... and back to arm-and-palm above this (m). Paper: 0.03.
    pub full_state_leave_m: f64,
    /// Damping `lambda` of the pseudo-inverse `(J^T J + lambda^2 I)^-1 J^T` (m): a joint
    /// whose motion moves the averaged link tasks by much less than `lambda` per radian is
    /// barely moved. artrack's choice: 0.01 m (the paper's pseudo-inverse is undamped).
    pub damping_m: f64,
    /// `alpha_k` of a link on edges (its keypoint tasks then count beside its edge tasks).
    /// Paper: 0 (a link on edges uses edges only). See the crate docs for what it changes.
    pub keypoint_weight_on_edges: f64,
    /// Weight `mu` of the temporal prior towards the frame's warm start (m; 0 turns it off;
    /// [`crate::objective::Prior`]). artrack's addition: with edges, links whose silhouettes
    /// hardly constrain their joints (the wrist sphere, the short flange) chattered by 0.2 to
    /// 0.3 rad per iteration and the palm error of the keypoint + edge variant on the four
    /// KUKA scenarios (harness, seed of each scenario) was 1.4 to 1.7 cm without the prior and
    /// 0.8 to 1.8 cm with 0.03 m; keypoints only, 0.55 to 1.3 cm without and 0.56 to 0.67 cm
    /// with it. Default 0.03.
    pub temporal_prior_m: f64,
    /// Largest change of any joint in one iteration (rad); a larger step is scaled down as a
    /// whole. artrack's choice: 0.3 rad, against overshoot from far-off samples.
    pub max_step_rad: f64,
    /// The link whose subtree is the hand: its descendants are the finger links (always on
    /// keypoints, tracked only in the full stage); it and its ancestors are the upper links.
    pub palm_link: String,
    /// Render the hypothesis at 1 / `render_scale` of the camera resolution (1 = full). The
    /// hypothesis is always rendered only over the image region the body can cover. Default
    /// 1: on the reference KUKA scene at the true state, half resolution biased the per-link
    /// edge tasks by 0.5 to 2 mm (against at most 0.4 mm at full resolution) and the
    /// keypoint + edge variant drifted to a 17 mm palm error over 30 frames of a static,
    /// noise-free scene (1.2 mm at full resolution); it saves only a third to a half of the
    /// render time (examples/edge_accuracy), the triangle setup being a fixed share.
    pub render_scale: usize,
    /// The first `coarse_iterations` of a frame render the hypothesis at 1 /
    /// `coarse_render_scale` instead (a coarse-to-fine schedule within the frame: early
    /// iterations move the state by more than the half-resolution bias described at
    /// `render_scale`, the last ones remove it). artrack's choice, for speed; 0 iterations
    /// (or a scale of 1) renders every iteration at `render_scale`, as the paper does.
    /// Default 4 of the 10 at scale 2: on the four KUKA scenarios (harness, one core) the
    /// keypoint + edge frame took a median of 11.4 to 13.3 ms instead of 14 to 16 ms, with
    /// palm errors of 0.42 to 0.74 cm instead of 0.36 to 0.91 cm (`coarse_to_fine_kpe`) and
    /// 0.87 to 1.68 cm instead of 0.83 to 1.79 cm (`coarse_to_fine`). Not free: on the
    /// noise-free reference scene the paper's variant, whose edge-only links have no keypoint
    /// anchor, settles with a 0.024 rad wrist error instead of 0.016 (0.044 with 6 coarse
    /// iterations); `coarse_to_fine_kpe` is unaffected.
    pub coarse_iterations: u32,
    /// See `coarse_iterations`.
    pub coarse_render_scale: usize,
    /// Re-render the hypothesis only when the model edge pixels of the last render, moved
    /// rigidly with their links to the current state, have moved by more than this (px);
    /// otherwise pair the moved ones. 0 renders every iteration, as the paper does.
    pub rerender_px: f64,
    /// Margin around the body's projected bounding boxes for the observed edge region
    /// (px).
    pub roi_margin_px: usize,
    /// Use every `edge_stride`-th model edge pixel (row-major order of the render).
    pub edge_stride: usize,
    /// Also take label boundaries between links at a similar depth as model edges (not only
    /// silhouettes and depth steps). Off by default: the LWR4's orange and grey parts differ
    /// little in grey level, so those boundaries rarely have an observed Canny edge.
    pub label_edges: bool,
    /// Also take occluding contours inside the body (a link in front of another, a step of
    /// more than `depth_step_m`) as model edges, not only the silhouette against the
    /// background. Off by default: on the reference KUKA scene at the true state, the edge
    /// tasks of links with such contours (elbow, forearm) were biased by 3 mm on average
    /// (orange in front of orange gives weak or shading-shifted colour edges), against at
    /// most 0.4 mm for the arm links and the palm with silhouettes only
    /// (examples/edge_accuracy).
    pub occluding_contours: bool,
    /// A depth step larger than this between neighbouring model pixels is an occluding
    /// contour (m).
    pub depth_step_m: f64,
    /// A keypoint's line of sight starts at the nearest depth return within this many pixels
    /// of the detection (see [`crate::keypoints`] for why). Default 3 (twice the simulated
    /// detector's pixel noise); 0 takes the detected pixel's own reading, as in the paper.
    pub keypoint_depth_window_px: usize,
    /// Keypoint tasks farther than `max(keypoint_gate_m, keypoint_gate_factor * median)` are
    /// outliers and left out ([`crate::keypoints::KeypointGate`]; artrack's addition).
    /// Default 0.05 m (the paper's edge rejection distance).
    pub keypoint_gate_m: f64,
    /// See `keypoint_gate_m`. Default 3.
    pub keypoint_gate_factor: f64,
    /// The frame is reported lost when the median keypoint P2L distance after the iterations
    /// is above this (m).
    pub lost_keypoint_error_m: f64,
    /// ... or when fewer keypoint detections than this were accepted.
    pub min_keypoints: usize,
    /// Canny parameters for the observed colour image (grey levels in [0, 1]).
    pub canny: CannyParams,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            edge_weight: 1.0,
            iterations: 10,
            init_samples: 50,
            min_keypoint_score: 0.5,
            edge_normal_tolerance_deg: 8.0,
            edge_reject_m: 0.05,
            link_switch_m: 0.02,
            full_state_enter_m: 0.02,
            full_state_leave_m: 0.03,
            damping_m: 0.01,
            keypoint_weight_on_edges: 0.0,
            temporal_prior_m: 0.03,
            max_step_rad: 0.3,
            palm_link: "sdh2_palm_link".to_string(),
            render_scale: 1,
            coarse_iterations: 4,
            coarse_render_scale: 2,
            rerender_px: 0.0,
            roi_margin_px: 24,
            edge_stride: 1,
            label_edges: false,
            occluding_contours: false,
            depth_step_m: 0.02,
            keypoint_depth_window_px: 3,
            keypoint_gate_m: 0.05,
            keypoint_gate_factor: 3.0,
            lost_keypoint_error_m: 0.05,
            min_keypoints: 4,
            canny: CannyParams::default(),
        }
    }
}

impl Params {
    /// Checks every value; the error names the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        type E = ParamError;
        E::non_negative("edge_weight", self.edge_weight)?;
        E::at_least("iterations", self.iterations as usize, 1)?;
        E::at_least("init_samples", self.init_samples, 1)?;
        E::within("min_keypoint_score", self.min_keypoint_score, 0.0, 1.0)?;
        E::within(
            "edge_normal_tolerance_deg",
            self.edge_normal_tolerance_deg,
            0.0,
            90.0,
        )?;
        for (field, value) in [
            ("edge_reject_m", self.edge_reject_m),
            ("link_switch_m", self.link_switch_m),
            ("full_state_enter_m", self.full_state_enter_m),
            ("max_step_rad", self.max_step_rad),
            ("depth_step_m", self.depth_step_m),
            ("keypoint_gate_m", self.keypoint_gate_m),
            ("keypoint_gate_factor", self.keypoint_gate_factor),
            ("lost_keypoint_error_m", self.lost_keypoint_error_m),
        ] {
            E::positive(field, value)?;
        }
        for (field, value) in [
            ("damping_m", self.damping_m),
            ("keypoint_weight_on_edges", self.keypoint_weight_on_edges),
            ("temporal_prior_m", self.temporal_prior_m),
            ("rerender_px", self.rerender_px),
        ] {
            E::non_negative(field, value)?;
        }
        E::check(
            self.full_state_leave_m >= self.full_state_enter_m,
            "full_state_leave_m",
            self.full_state_leave_m,
            "use a distance at least full_state_enter_m (hysteresis)",
        )?;
        E::check(
            !self.palm_link.is_empty(),
            "palm_link",
            "\"\"",
            "name the hand's root link (sdh2_palm_link)",
        )?;
        for (field, scale) in [
            ("render_scale", self.render_scale),
            ("coarse_render_scale", self.coarse_render_scale),
            ("edge_stride", self.edge_stride),
        ] {
            E::within(field, scale as f64, 1.0, 16.0)?;
        }
        E::within(
            "coarse_iterations",
            f64::from(self.coarse_iterations),
            0.0,
            f64::from(self.iterations),
        )?;
        E::within("roi_margin_px", self.roi_margin_px as f64, 0.0, 4096.0)?;
        E::within(
            "keypoint_depth_window_px",
            self.keypoint_depth_window_px as f64,
            0.0,
            64.0,
        )?;
        let c = &self.canny;
        E::check(
            c.sigma_px.is_finite(),
            "canny.sigma_px",
            c.sigma_px,
            "use a finite sigma (<= 0 for no smoothing)",
        )?;
        E::non_negative("canny.low_threshold", f64::from(c.low_threshold))?;
        E::check(
            c.high_threshold >= c.low_threshold,
            "canny.high_threshold",
            c.high_threshold,
            "use a magnitude at least canny.low_threshold",
        )
    }

    /// The keypoint outlier gate.
    pub fn keypoint_gate(&self) -> crate::keypoints::KeypointGate {
        crate::keypoints::KeypointGate {
            floor_m: self.keypoint_gate_m,
            factor: self.keypoint_gate_factor,
        }
    }

    /// The hypothesis render scale of iteration `iteration` (0-based) of a frame.
    pub fn render_scale_at(&self, iteration: u32) -> usize {
        if iteration < self.coarse_iterations {
            self.coarse_render_scale.max(1)
        } else {
            self.render_scale.max(1)
        }
    }

    /// Whether the edge objective is on at all.
    pub fn uses_edges(&self) -> bool {
        self.edge_weight > 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_coarse_iterations_come_first() {
        let params = Params {
            coarse_iterations: 2,
            coarse_render_scale: 3,
            ..Params::default()
        };
        let scales: Vec<usize> = (0..4).map(|i| params.render_scale_at(i)).collect();
        assert_eq!(scales, [3, 3, 1, 1]);
        let paper = Params {
            coarse_iterations: 0,
            ..params
        };
        assert!((0..10).all(|i| paper.render_scale_at(i) == 1));
    }
}
