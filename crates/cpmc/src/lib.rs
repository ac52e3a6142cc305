//! CPMC: the face and two-hand tracker of Jiang, Wachs and Duerstock ("gestural interface"
//! 2013 [G] and "real-time gestures" [S]; ../shared/seeds/notes-cpmc-gestures.md reads them,
//! marking rebuilt parts [R] and implementer choices [C]), and its baselines on the same
//! inputs (colour + depth of one RGB-D camera):
//!
//! | id | method |
//! |---|---|
//! | `cpmc` | one particle filter per target (state `[x, y, z, s, x', y', z']`, AR(2), HSV Bhattacharyya likelihood) with the interaction model below the hand distance threshold: competition potential and motion consistency |
//! | `spf` | the same particle filters, independent (λ2..λ6 off) |
//! | `mcmc_pf` | Khan, Balch and Dellaert 2004: joint state, MRF interaction, Metropolis-Hastings |
//! | `mean_shift` | mean shift on the same reference histograms |
//!
//! Every variant starts from the same detection ([`detect`]: depth-band foreground and
//! largest blob, skin-ratio back-projection with the [`skin`] model learned from rendered
//! training subjects, face and hands from blobs) and reads the same [`frame`] data. Where the
//! code differs from the notes it says so at the place ([R] / [C] in the docs). Differences
//! from the notes in one list: face detection is the top-most of the three largest near skin
//! blobs, not Viola-Jones; the foreground and histograms sample every fourth pixel (a grid
//! of 160 x 120 at 640 x 480); the particles' depth is the mean depth of the skin pixels
//! their box counts; the likelihood histograms have 8 x 8 x 1 HSV bins (hue and saturation
//! only: a hand's shading changes with its orientation, and with 4 value bins the hand's own
//! histogram a second later matched its reference worse than the face did) of the box's
//! skin pixels; beside the colour distance the weight scores the box's centre-surround fit
//! (`exp(-λ1 (D^2 + surround (1 - fit)^2))`, fit = skin share of the box minus skin share of
//! a ring around it, [`frame::Frame::centre_surround`]): a histogram alone, with or without
//! a bin for the box's other pixels, scored a box half off a hand seen larger than at
//! detection as well as one on it, and the filters trailed moving hands by 20-40 px (the
//! diagnosis in results/cpmc.md); a hand's histograms
//! leave out the face box except where something is nearer than the face (the papers delete
//! the face box before finding the hands; we keep it deleted while tracking,
//! [`frame::Exclusion`]); the AR(2) prediction carries half the last displacement on
//! (`velocity_gain` 0.5, [S]: B = 1), which keeps clapping hands from being carried through
//! each other; λ2 is about 2100 px² (the search's; the notes' start is 400); pixels without a
//! depth return bridge the foreground blob (the chin's shadow); absence is `min D > 0.7` or
//! too few skin pixels in the box, and an absent target's particles search with wider
//! noise; a hand absent for 5 frames is re-detected among the free skin blobs on its side of
//! the face. The values were chosen on the training subjects t1, t2
//! (`cargo run --release -p studies --example cpmc_diagnose` and suites of variants), never
//! on the test subjects; the six lambdas are those `artrack tune cpmc` ([`tune`], [S] 4.5)
//! found there (its log: results/cpmc-tune/).
//!
//! This room may read observations (colour and depth) and the camera; it may not depend on
//! scene, eval, harness or detector (the trackers crate's dependency test), nor read ground
//! truth: the skin model is learned by the harness and shipped as `data/skin_model.txt`.

pub mod detect;
pub mod frame;
pub mod pf;
pub mod skin;
pub mod tracker;
pub mod tune;

pub use pf::Lambdas;
pub use tracker::{CpmcTracker, MODEL_NAME, TargetView};

use serde::{Deserialize, Serialize};
use track_api::{
    Estimates, Family, FamilyCard, InitProtocol, Inputs, ParamError, Target, Tracker, VariantSpec,
};

/// The papers, as reports name them.
pub const PAPER: &str = "Jiang, Wachs, Duerstock: CPMC face and hand tracking (gestural interface 2013; real-time gestures)";

/// Which update a variant runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Particle filters with the CPMC interaction model.
    Cpmc,
    /// Independent particle filters.
    Spf,
    /// The joint MCMC particle filter with an MRF.
    McmcPf,
    /// Mean shift.
    MeanShift,
}

/// Every tunable of the family.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// The update.
    pub method: Method,
    /// Particles per target (MCMC: samples kept per frame).
    pub particles: usize,
    /// Near end of the depth band (m).
    pub depth_near_m: f64,
    /// Far end of the depth band before the face is tracked ([G]: 2 m).
    pub depth_far_m: f64,
    /// Far end = face depth + this once the face is tracked ([S]; [C] 0.35 m).
    pub face_depth_margin_m: f64,
    /// Histogram pixels farther than this from a particle's depth are left out (m).
    pub depth_gate_m: f64,
    /// Skin where P(c | skin) / P(c | non-skin) is at least this.
    pub skin_ratio_threshold: f64,
    /// Smallest skin blob of a detection (px).
    pub min_blob_px: usize,
    /// Grid step of foreground and histograms (px).
    pub sample_stride: usize,
    /// Prediction noise of the image position (px).
    pub sigma_xy_px: f64,
    /// Prediction noise of the depth (m).
    pub sigma_z_m: f64,
    /// Random walk of the box scale.
    pub sigma_scale: f64,
    /// B of the AR(2) prediction ([S] eq. 3: 1; [`pf::Noise::velocity_gain`]).
    pub velocity_gain: f64,
    /// The six lambdas of the weight.
    pub lambdas: Lambdas,
    /// Targets whose previous estimates are nearer than this interact (px; [G] ~50, [C] 60).
    pub interaction_px: f64,
    /// A target whose best Bhattacharyya distance exceeds this is absent.
    pub absent_distance: f64,
    /// A box with fewer skin pixels than this share of the reference's (area-scaled) scores
    /// distance 1.
    pub min_coverage: f64,
    /// MCMC: MRF strength on box overlap.
    pub mrf_gamma: f64,
    /// MCMC: share of the chain discarded.
    pub burn_in: f64,
    /// Mean shift: most shifts per frame.
    pub mean_shift_iterations: usize,
    /// Likelihood histogram bins along hue, saturation and value ([C]).
    pub bins: [usize; 3],
    /// [C] Likelihood histograms count the box's other pixels in a last bin
    /// ([`frame::Frame::histogram_and_depth`]); off by default: the centre-surround term
    /// (`surround`) scores the box's cover of the target without the bias a background bin
    /// has toward boxes at a hand's edge.
    pub background_bin: bool,
    /// [C] A hand's histogram leaves out the face box's pixels that are not nearer than the
    /// face by this (m; 0 = off) ([`frame::Exclusion`]).
    pub face_exclusion_m: f64,
    /// [C] Weight of the centre-surround misfit `(1 - fit)^2` beside the colour distance `D^2`
    /// in the particle weights (`exp(-λ1 (D^2 + surround (1 - fit)^2))`,
    /// [`frame::Frame::centre_surround`]; 0 = off, the papers' colour weight alone).
    pub surround: f64,
    /// [C] Depth consistency: a particle whose box's measured depth lies `dz` from its
    /// predicted depth has its log-weight lowered by `(dz / depth_sigma_m)^2 / 2` (m; 0 =
    /// off, the papers). A hand passing in front of the other is nearer by a hand's depth.
    pub depth_sigma_m: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            method: Method::Cpmc,
            particles: 100,
            depth_near_m: 0.4,
            depth_far_m: 2.0,
            face_depth_margin_m: 0.35,
            depth_gate_m: 0.15,
            skin_ratio_threshold: 1.0,
            min_blob_px: 150,
            sample_stride: 4,
            sigma_xy_px: 6.0,
            sigma_z_m: 0.025,
            sigma_scale: 0.03,
            velocity_gain: 0.5,
            lambdas: Lambdas::default(),
            interaction_px: 60.0,
            absent_distance: 0.7,
            min_coverage: 0.3,
            mrf_gamma: 10.0,
            burn_in: 0.25,
            mean_shift_iterations: 20,
            bins: [8, 8, 1],
            background_bin: false,
            face_exclusion_m: 0.1,
            surround: 4.0,
            depth_sigma_m: 0.0,
        }
    }
}

impl Params {
    /// Refuses a parameter out of range, naming it.
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::at_least("particles", self.particles, 1)?;
        ParamError::within("depth_near_m", self.depth_near_m, 0.0, 10.0)?;
        ParamError::check(
            self.depth_far_m.is_finite() && self.depth_far_m > self.depth_near_m,
            "depth_far_m",
            self.depth_far_m,
            "use a finite depth beyond depth_near_m",
        )?;
        ParamError::positive("face_depth_margin_m", self.face_depth_margin_m)?;
        ParamError::positive("depth_gate_m", self.depth_gate_m)?;
        ParamError::positive("skin_ratio_threshold", self.skin_ratio_threshold)?;
        ParamError::at_least("sample_stride", self.sample_stride, 1)?;
        ParamError::check(
            self.sample_stride <= 8,
            "sample_stride",
            self.sample_stride,
            "use 1 to 8",
        )?;
        ParamError::non_negative("sigma_xy_px", self.sigma_xy_px)?;
        ParamError::non_negative("sigma_z_m", self.sigma_z_m)?;
        ParamError::non_negative("sigma_scale", self.sigma_scale)?;
        ParamError::within("velocity_gain", self.velocity_gain, 0.0, 1.0)?;
        for (name, v) in [
            "lambdas.colour",
            "lambdas.image_repulsion",
            "lambdas.inertia",
            "lambdas.depth_repulsion",
            "lambdas.direction",
            "lambdas.speed",
        ]
        .into_iter()
        .zip(self.lambdas.as_array())
        {
            ParamError::non_negative(name, v)?;
        }
        ParamError::positive("interaction_px", self.interaction_px)?;
        ParamError::within("absent_distance", self.absent_distance, 0.0, 1.0)?;
        ParamError::within("min_coverage", self.min_coverage, 0.0, 1.0)?;
        ParamError::non_negative("mrf_gamma", self.mrf_gamma)?;
        ParamError::within("burn_in", self.burn_in, 0.0, 0.9)?;
        for (name, b) in ["bins[0]", "bins[1]", "bins[2]"].into_iter().zip(self.bins) {
            ParamError::at_least(name, b, 1)?;
            ParamError::check(b <= 32, name, b, "use 1 to 32 bins per axis")?;
        }
        ParamError::non_negative("face_exclusion_m", self.face_exclusion_m)?;
        ParamError::non_negative("surround", self.surround)?;
        ParamError::non_negative("depth_sigma_m", self.depth_sigma_m)?;
        ParamError::at_least("mean_shift_iterations", self.mean_shift_iterations, 1)
    }
}

/// The CPMC family.
#[derive(Clone, Copy, Debug, Default)]
pub struct CpmcFamily;

impl Family for CpmcFamily {
    type Params = Params;

    fn card(&self) -> FamilyCard {
        FamilyCard {
            name: "cpmc",
            paper: PAPER,
            bodies: &[MODEL_NAME],
            init: InitProtocol::SelfInitialised,
            estimates: Estimates::targets(&Target::ALL),
            reference: false,
        }
    }

    fn variants(&self) -> Vec<VariantSpec<Params>> {
        [
            (
                "cpmc",
                "particle filters with competition potential and motion consistency",
                Method::Cpmc,
            ),
            (
                "spf",
                "independent particle filters (no interaction model)",
                Method::Spf,
            ),
            (
                "mcmc_pf",
                "joint MCMC particle filter with an MRF (Khan, Balch, Dellaert 2004)",
                Method::McmcPf,
            ),
            (
                "mean_shift",
                "mean shift on the same histograms",
                Method::MeanShift,
            ),
        ]
        .into_iter()
        .map(|(id, summary, method)| VariantSpec {
            id,
            summary,
            params: Params {
                method,
                ..Params::default()
            },
        })
        .collect()
    }

    fn inputs(&self, _params: &Params) -> Inputs {
        Inputs::COLOUR | Inputs::DEPTH
    }

    fn validate(&self, params: &Params) -> Result<(), ParamError> {
        params.validate()
    }

    fn build(&self, params: &Params) -> Box<dyn Tracker> {
        Box::new(CpmcTracker::new(params.clone()))
    }
}
