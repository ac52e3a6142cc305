//! The multi-cue hand tracker of Lu, Metaxas et al. (seed 001, "Using multiple cues for hand
//! tracking and model refinement" / generalized shading flow): edge forces (eq. 1),
//! Lucas-Kanade flow forces inside visible projected segments (eq. 2), and the generalized
//! shading-flow constraint for a Lambertian surface under one directional light (eqs. 5-9,
//! Baumgarte-stabilised), switched on per region by an intensity-change monitor; 2-D forces
//! are lifted through the perspective projection Jacobian (eqs. 3-4) to 3-D forces and link
//! wrenches, which drive forward recursive dynamics of the palm (floating base) and five
//! chains (`kinematics::dynamics`: articulated-body algorithm, damping, lock-and-merge joint
//! limits) with capsule contact penalties between fingers (closed-form capsule contact; see
//! [`contact`] for why not parry3d's query).
//!
//! Where this crate departs from the reading (notes-shading-flow.md) it says so in the module
//! concerned: [`edges`] (pairing with the distance transform's nearest edge pixel),
//! [`shading`] (Gauss-Newton scaling of the forces, light estimated from the first frame),
//! [`images`] (Canny on the encoded grey image, everything else in linear intensity),
//! [`params`] (Canny thresholds,
//! an 11 x 11 Lucas-Kanade window), [`tracker`] (passes per frame until the forces balance, the
//! Lucas-Kanade eigenvalue test) and [`edges`] (the normal-line gate and the half-pixel bias).
//! Three departures are options, off in the paper's variants and on in
//! `shading_flow_augmented`: the model's cast shadows in the shading prediction
//! ([`params::CastShadows`]; the reading's "drop cast-shadow pixels (model shadow map)" is its
//! `exclude`) and shading forces beside the Lucas-Kanade ones rather than in their place
//! (`shading.replaces_flow`), and a link's shading torque only when its samples constrain more
//! than one rotation axis (`shading.min_torque_rank`).
//! The study `shading_flow_diagnose` (crates/studies) holds the diagnosis behind them.
//!
//! What this room may touch: observations (colour and grey images, cameras), the body model,
//! the frame-0 state through `Tracker::init` (the protocol is "initialised from ground
//! truth", as in the paper), and the kinematics, vision and render crates (the tracker
//! renders its own model for visibility, never reads the sequence's label or normal buffers:
//! the observation does not carry them). It must not depend on scene, detector, eval,
//! harness or studies (the trackers crate's dependency test checks it).

pub mod contact;
pub mod edges;
pub mod images;
pub mod monitor;
pub mod params;
pub mod projection;
pub mod segments;
pub mod shading;
pub mod tracker;

pub use params::{CastShadows, Cues, Params, ShadingSettings, ShadingUse};
pub use tracker::{BODIES, ShadingFlowTracker};

use track_api::{
    Estimates, Family, FamilyCard, InitProtocol, Inputs, ParamError, Tracker, VariantSpec,
};

/// The paper, as reports name it.
pub const PAPER: &str = "Lu, Metaxas, Samaras, Oliensis: Using multiple cues for hand tracking and model refinement (CVPR 2003), seed 001";

/// The family: six variants on the 20-joint hand (five of the paper's ablations and one with
/// the [C] departures `shading_flow_augmented`).
#[derive(Clone, Copy, Debug, Default)]
pub struct ShadingFlowFamily;

impl Family for ShadingFlowFamily {
    type Params = Params;

    fn card(&self) -> FamilyCard {
        FamilyCard {
            name: "shading_flow",
            paper: PAPER,
            bodies: &BODIES,
            init: InitProtocol::GroundTruthStart,
            estimates: Estimates::state(),
            reference: false,
        }
    }

    fn variants(&self) -> Vec<VariantSpec<Params>> {
        let all = Params::default();
        let with = |edges: bool, flow: bool, shading: ShadingUse| Params {
            cues: Cues {
                edges,
                flow,
                shading,
            },
            ..all
        };
        vec![
            VariantSpec {
                id: "shading_flow",
                summary: "edges + Lucas-Kanade + monitored shading flow (the paper's)",
                params: all,
            },
            VariantSpec {
                id: "shading_flow_edges",
                summary: "edge forces only",
                params: with(true, false, ShadingUse::Off),
            },
            VariantSpec {
                id: "shading_flow_lk",
                summary: "Lucas-Kanade flow forces only",
                params: with(false, true, ShadingUse::Off),
            },
            VariantSpec {
                id: "shading_flow_edges_lk",
                summary: "edges + Lucas-Kanade, no shading",
                params: with(true, true, ShadingUse::Off),
            },
            VariantSpec {
                id: "shading_flow_everywhere",
                summary: "edges + shading flow in every region (no monitor, no plain LK)",
                params: with(true, false, ShadingUse::Everywhere),
            },
            VariantSpec {
                id: "shading_flow_augmented",
                summary: "edges + Lucas-Kanade + shading flow beside it in every region, with the \
                          model's cast shadows and torques only where they are observable (not \
                          the paper's: [C] departures)",
                params: Params {
                    shading: ShadingSettings {
                        cast_shadows: CastShadows::Predict,
                        replaces_flow: false,
                        min_torque_rank: 0.1,
                        ..all.shading
                    },
                    ..with(true, true, ShadingUse::Everywhere)
                },
            },
        ]
    }

    fn inputs(&self, _: &Params) -> Inputs {
        Inputs::COLOUR | Inputs::GREY
    }

    fn validate(&self, params: &Params) -> Result<(), ParamError> {
        params.validate()
    }

    fn build(&self, params: &Params) -> Box<dyn Tracker> {
        Box::new(ShadingFlowTracker::new(*params))
    }
}
