//! Coarse-to-fine tracking of a KUKA LWR4 arm with a Schunk SDH2 hand from RGB-D, after
//! C. Rauch, V. Ivan, T. Hospedales, J. Shotton and M. Fallon, "Learning Driven Coarse-to-Fine
//! Articulated Robot Tracking" (2019), sections III and IV: joint-position distributions
//! sampled for a start without joint encoders, then keypoint and colour-edge point-to-line
//! (P2L) tasks minimised frame by frame.
//!
//! | module | what for |
//! |---|---|
//! | [`p2l`] | the P2L task, its clamp and its gradient (eqs. 1-4) |
//! | [`sampling`] | inverse-CDF sampling of joint distributions (sec. III-C) |
//! | [`keypoints`] | keypoint lines of sight from detections (sec. III-E.1) |
//! | [`hypothesis`] | rendering the estimated state over its region of interest |
//! | [`edges`] | observed Canny edges, model edges of the render, their pairing (sec. III-E.2) |
//! | [`objective`] | per-link averaging, weights and the damped pseudo-inverse step (eqs. 5-9) |
//! | [`switching`] | per-link keypoint/edge switching and arm-first staging (sec. III-G) |
//! | [`tracker`] | [`CoarseToFine`], the `track_api::Tracker` |
//!
//! The tracker sees only a `track_api::Observation` (observed depth and colour, the camera,
//! detector outputs): the library depends on neither `scene` nor `detector` (only the
//! `initialisation` example, an experiment that reads ground truth, uses them through the
//! harness as dev-dependencies). It renders its own hypotheses with `render`.
//!
//! # Variants
//!
//! [`variants`] lists what the registry (crates/trackers) registers; the variants share every
//! parameter but `w_e` and `keypoint_weight_on_edges`, and with the same seed they start from
//! the same sampled state:
//!
//! | id | `w_e` | `alpha_k` on edge links | objective |
//! |---|---|---|---|
//! | `coarse_to_fine_kp` | 0 | - | keypoints only |
//! | `coarse_to_fine` | 1 | 0 (paper) | keypoints + edges, a link on edges uses edges only |
//! | `coarse_to_fine_kpe` | 1 | 1 | keypoints + edges, a link on edges keeps its keypoints |
//!
//! # Results on the four KUKA scenarios
//!
//! `artrack run --trackers coarse_to_fine_kp,coarse_to_fine,coarse_to_fine_kpe,oracle
//! --scenarios kuka_grasp_box,kuka_grasp_bottle,kuka_occluded_bottle,kuka_grasp_behind_occluder
//! --threads 1` (release, 70 frames at 10 Hz, each scenario's own seed, Kinect-like depth,
//! the **simulated** detector: true keypoints with 1.5 px noise, far better than the paper's
//! CNN). Mean palm / forearm (`lwr_arm_5_link`) position error in cm; the paper's Figs. 6-9
//! beside them (Rauch et al. report no forearm figure for the last sequence):
//!
//! | scenario | kp | kp + edges (paper's rule) | kp + edges (`_kpe`) | oracle | paper kp | paper kp + edges |
//! |---|---|---|---|---|---|---|
//! | grasp box | 0.59 / 0.48 | 1.68 / 0.94 | 0.55 / 0.45 | 0.16 / 0.23 | 3.7 / 5.0 | 2.7 / 3.1 |
//! | grasp bottle | 0.67 / 0.42 | 1.44 / 1.18 | 0.74 / 0.42 | 0.16 / 0.21 | 3.1 / 2.7 | 2.5 / 2.3 |
//! | occluded bottle | 0.59 / 0.44 | 0.93 / 0.62 | 0.53 / 0.43 | 0.18 / 0.19 | 2.6 / 3.1 | 2.8 / 2.1 |
//! | grasp behind occluder | 0.56 / 0.39 | 0.87 / 0.42 | 0.42 / 0.32 | 0.18 / 0.21 | 4.3 / - | 4.5 / - |
//!
//! Time per frame on one core (10 iterations, each with its hypothesis render, the first 4 at
//! half resolution; `Params::coarse_iterations`), three runs on a machine shared with other
//! jobs: median 11.4 to 13.3 ms for both edge variants; p95 11.8 to 21 ms. The per-frame
//! times cluster at 12 to 13, 17 and 21 ms, i.e. in steps of 4 ms (scheduler ticks lost to
//! the other jobs), and the slow frames differ from run to run; 0.12 to 0.14 ms
//! for keypoints only. The paper: 0.37 s. Of an edge frame, about 46 % is the hypothesis
//! render, 13 % the distance transform of the observed edges, 11 % Canny, 16 % the model edge
//! extraction (normals by local line fits) and 7 % the pairing (perf, `kuka_grasp_box`).
//!
//! Where edges help and where they hurt. With the paper's rule a link on edges drops its
//! keypoints, and an edge task (a line of sight through a silhouette pixel, started at the
//! camera) says nothing about depth: the palm error of `coarse_to_fine` is mostly along the
//! camera axis (grasp box: 1.58 cm depth against 0.46 cm lateral; keypoints only: 0.50 and
//! 0.24), so the paper's rule loses to keypoints alone on all four scenarios. Keeping the
//! keypoints of links on edges (`coarse_to_fine_kpe`) keeps the depth, and the edges then
//! help a little where the silhouettes are clean (grasp box, occluded bottle) and most behind
//! the occluder (palm 0.56 to 0.42 cm, depth error 0.49 to 0.33 cm), and hurt on the grasp
//! bottle (0.67 to 0.74 cm). There the far pairs are the trouble: rejecting pairs beyond 2 cm
//! instead of the paper's 5 cm gives 0.59 cm on the grasp bottle (but 0.58 instead of 0.53 on
//! the occluded bottle), so observed edges 2 to 5 cm from the model's, most likely the
//! bottle's own contours beside the hand, pull it off; the default keeps the paper's 5 cm
//! rather than a value tuned on these four sequences. Over three seeds per scenario
//! (`--seeds 3`, the same command) the mean palm errors, keypoints only / paper's rule /
//! `_kpe`, are 0.68 / 1.33 / 0.61 cm (grasp box), 0.59 / 1.32 / 0.59 (grasp bottle: a tie
//! over the seeds), 0.62 / 0.99 / 0.58 (occluded bottle) and 0.62 / 0.88 / 0.46 (behind the
//! occluder). The simulated keypoints
//! are so good that the keypoint-only variant already beats the targets (palm under 1.5 cm
//! grasping, under 3 cm behind occlusion); note that our occlusions are mild (at most 8 to
//! 11 % of the body hidden).
//!
//! # Initialisation
//!
//! `cargo run --release -p coarse-to-fine --example initialisation` (4 scenarios x 10 seeds,
//! 20 frames, keypoint-only variant; converged = mean palm error of the last 5 frames under
//! 3 cm): with the detector's defaults (half-turn confusion 0.5, swap rate 0.1) 92 % of the
//! sequences converge, although only 15 % of the 50 samples and 57 % of the selected starts
//! have all four roll joints within a quarter turn of the truth (the keypoint steps, up to
//! 3 rad a frame, recover most wrong starts; which joint was wrong is not broken down). Of
//! the three failures two are real (palm 6.3 and 20.4 cm after 20 frames), one is slow (3.3
//! cm). Convergence falls with the swap rate (the detector preferring the wrong half-turn):
//! 92 % at 0 and 0.1, 90 % at 0.3, 78 % at 0.5; without any half-turn mode, 98 %. The height
//! of the second mode matters less (92 % from 0.25 to 1). The example
//! prints the whole table.
//!
//! ```
//! for variant in coarse_to_fine::variants() {
//!     let tracker = variant.make();
//!     assert_eq!(track_api::Tracker::info(tracker.as_ref()).id, variant.id);
//! }
//! ```

pub mod edges;
pub mod hypothesis;
pub mod keypoints;
pub mod objective;
pub mod p2l;
pub mod params;
pub mod sampling;
pub mod switching;
pub mod tracker;

pub use params::Params;
pub use tracker::{CoarseToFine, FrameReport, MODEL_NAME};

use track_api::Tracker;

/// One registered variant: an id and its parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// The tracker id reports use.
    pub id: &'static str,
    /// Its parameters.
    pub params: Params,
}

impl Variant {
    /// A fresh, uninitialised tracker of this variant.
    pub fn make(&self) -> Box<dyn Tracker> {
        Box::new(CoarseToFine::new(self.id, self.params.clone()))
    }
}

/// The variants to register: keypoints only (`w_e = 0`), keypoints + edges as in the paper
/// (`w_e = 1`, a link on edges drops its keypoints) and keypoints + edges keeping the
/// keypoints of links on edges (`alpha_k = 1` there, artrack's variant).
pub fn variants() -> Vec<Variant> {
    [
        ("coarse_to_fine_kp", 0.0, 0.0),
        ("coarse_to_fine", 1.0, 0.0),
        ("coarse_to_fine_kpe", 1.0, 1.0),
    ]
    .into_iter()
    .map(|(id, edge_weight, keypoint_weight_on_edges)| Variant {
        id,
        params: Params {
            edge_weight,
            keypoint_weight_on_edges,
            ..Params::default()
        },
    })
    .collect()
}
