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
//! detector outputs): this crate depends on neither `scene` nor `detector`. It renders its own
//! hypotheses with `render`.
//!
//! # Variants
//!
//! [`variants`] lists what the registry (crates/trackers) registers; both variants share
//! every parameter but `w_e` and `keypoint_weight_on_edges`, and with the same seed they start from the same sampled state:
//!
//! | id | `w_e` | `alpha_k` on edge links | objective |
//! |---|---|---|---|
//! | `coarse_to_fine_kp` | 0 | - | keypoints only |
//! | `coarse_to_fine` | 1 | 0 (paper) | keypoints + edges, a link on edges uses edges only |
//! | `coarse_to_fine_kpe` | 1 | 1 | keypoints + edges, a link on edges keeps its keypoints |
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
