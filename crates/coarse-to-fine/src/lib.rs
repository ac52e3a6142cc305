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
//! # What this room may touch
//!
//! The tracker sees only a `track_api::Observation` (observed depth and colour, the camera,
//! detector outputs, each only as its variant declares them) and renders its own hypotheses
//! with `render`. The crate depends on neither `scene`, `detector`, `eval` nor `harness`, not
//! even as dev-dependencies (the trackers crate's dependency test fails if it does): the
//! studies that drive it through the harness live in `crates/studies`.
//!
//! # Variants
//!
//! [`CoarseToFineFamily`] is the crate's `track_api::Family`; its variants share every
//! parameter but `edge_weight` (`w_e`) and `keypoint_weight_on_edges`, and with the same seed
//! they start from the same sampled state:
//!
//! | id | `w_e` | `alpha_k` on edge links | objective |
//! |---|---|---|---|
//! | `coarse_to_fine_kp` | 0 | - | keypoints only |
//! | `coarse_to_fine` | 1 | 0 (paper) | keypoints + edges, a link on edges uses edges only |
//! | `coarse_to_fine_kpe` | 1 | 1 | keypoints + edges, a link on edges keeps its keypoints |
//!
//! Why `_kpe` exists (the paper's rule drops a link's keypoints once it is on edges, and edge
//! tasks say nothing about depth) and the measured accuracy, runtime and initialisation
//! figures are in results/coarse-to-fine.md.
//!
//! ```
//! let variants = track_api::Variant::all_of(coarse_to_fine::CoarseToFineFamily)?;
//! assert_eq!(variants.len(), 3);
//! assert!(variants.iter().all(|v| v.card().inputs.reads_detector()));
//! # Ok::<(), track_api::VariantError>(())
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

use track_api::{
    Estimates, Family, FamilyCard, InitProtocol, Inputs, ParamError, Tracker, VariantSpec,
};

/// The paper, as reports name it.
pub const PAPER: &str = "Rauch et al. 2019, coarse-to-fine robot tracking (keypoint + edge P2L, sampled initialisation)";

/// The coarse-to-fine family: keypoints only (`w_e = 0`), keypoints + edges as in the paper
/// (`w_e = 1`, a link on edges drops its keypoints) and keypoints + edges keeping the
/// keypoints of links on edges (`alpha_k = 1` there, artrack's variant).
#[derive(Clone, Copy, Debug, Default)]
pub struct CoarseToFineFamily;

impl Family for CoarseToFineFamily {
    type Params = Params;

    fn card(&self) -> FamilyCard {
        FamilyCard {
            name: "coarse_to_fine",
            paper: PAPER,
            bodies: &[MODEL_NAME],
            init: InitProtocol::SelfInitialised,
            estimates: Estimates::state(),
            reference: false,
        }
    }

    fn variants(&self) -> Vec<VariantSpec<Params>> {
        [
            ("coarse_to_fine_kp", "keypoints only", 0.0, 0.0),
            (
                "coarse_to_fine",
                "keypoints + edges, the paper's switching rule",
                1.0,
                0.0,
            ),
            (
                "coarse_to_fine_kpe",
                "keypoints + edges, links on edges keep their keypoints",
                1.0,
                1.0,
            ),
        ]
        .into_iter()
        .map(
            |(id, summary, edge_weight, keypoint_weight_on_edges)| VariantSpec {
                id,
                summary,
                params: Params {
                    edge_weight,
                    keypoint_weight_on_edges,
                    ..Params::default()
                },
            },
        )
        .collect()
    }

    /// Depth (keypoint lines of sight), keypoints and joint distributions always; the colour
    /// image (Canny edges) only with edges on.
    fn inputs(&self, params: &Params) -> Inputs {
        let base = Inputs::DEPTH | Inputs::KEYPOINTS | Inputs::JOINT_DISTRIBUTIONS;
        if params.uses_edges() {
            base | Inputs::COLOUR
        } else {
            base
        }
    }

    fn validate(&self, params: &Params) -> Result<(), ParamError> {
        params.validate()
    }

    fn build(&self, params: &Params) -> Box<dyn Tracker> {
        Box::new(CoarseToFine::with_valid(params.clone()))
    }
}
