//! Which links and joints are tracked, and with which cue (Rauch et al. sec. III-G).
//!
//! * [`LinkRoles`]: the finger links (the palm link's descendants) and the arm columns (state
//!   parameters that move the palm). The palm and its ancestors are the *upper links*.
//! * [`Switching`]: the per-link cue and the tracking stage, with the paper's rules:
//!   - a link moves from keypoints to edges when all of its keypoint distances `|d_v|` are
//!     below `link_switch_m` (2 cm), and back when any is not; finger links always use
//!     keypoints. A link without an accepted keypoint detection in the frame keeps its cue
//!     (there is no distance to judge it by). With `w_e = 0` no link ever switches (the
//!     keypoint-only baseline keeps its keypoints: a link switched to edges would otherwise
//!     contribute nothing at all);
//!   - tracking starts with the arm and palm only (upper-link tasks, arm columns) and switches
//!     to the full state when the upper links' mean keypoint distance falls below
//!     `full_state_enter_m` (2 cm), back when it rises above `full_state_leave_m` (3 cm).
//!
//! Both decisions are taken once per frame, after its iterations, from that frame's keypoint
//! distances at the final state (every accepted keypoint, those the outlier gate left out of
//! the tasks included), and apply from the next frame on.

use crate::params::Params;
use kinematics::{LinkId, Model, ParamKind};

/// The cue a link is tracked with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cue {
    /// Keypoint P2L tasks (`alpha_k = 1, alpha_e = 0`).
    Keypoints,
    /// Edge P2L tasks (`alpha_k = 0, alpha_e = 1`).
    Edges,
}

/// What is optimised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Upper-link tasks only; only the arm columns move.
    ArmAndPalm,
    /// Every link and every column.
    Full,
}

/// Finger links and arm columns of a model.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkRoles {
    finger: Vec<bool>,
    arm_column: Vec<bool>,
}

impl LinkRoles {
    /// The roles for `model` with hand root `palm`.
    pub fn new(model: &Model, palm: LinkId) -> Self {
        let finger = (0..model.links().len())
            .map(|l| l != palm.0 && descends_from(model, LinkId(l), palm))
            .collect();
        let arm_column = model
            .layout()
            .params()
            .iter()
            .map(|p| match p.kind {
                ParamKind::JointAngle(j) | ParamKind::JointDisplacement(j) => model.moves(j, palm),
                _ => true,
            })
            .collect();
        Self { finger, arm_column }
    }

    /// Whether `link` is a finger link.
    pub fn is_finger(&self, link: usize) -> bool {
        self.finger.get(link).copied().unwrap_or(false)
    }

    /// Whether raw/tangent column `column` is an arm column (fixed-base models: same index).
    pub fn is_arm_column(&self, column: usize) -> bool {
        self.arm_column.get(column).copied().unwrap_or(false)
    }

    /// The columns optimised in `stage`.
    pub fn active_columns(&self, stage: Stage) -> Vec<bool> {
        match stage {
            Stage::ArmAndPalm => self.arm_column.clone(),
            Stage::Full => vec![true; self.arm_column.len()],
        }
    }

    /// Whether `link`'s tasks count in `stage`.
    pub fn tracked(&self, link: usize, stage: Stage) -> bool {
        stage == Stage::Full || !self.is_finger(link)
    }
}

/// Whether `link` is `ancestor` or lies below it.
fn descends_from(model: &Model, link: LinkId, ancestor: LinkId) -> bool {
    let mut current = link;
    loop {
        if current == ancestor {
            return true;
        }
        match model.link(current).parent_joint {
            Some(j) => current = model.joint(j).parent,
            None => return false,
        }
    }
}

/// Keypoint distances of one link in one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinkDistances {
    /// Accepted keypoint tasks of the link.
    pub count: usize,
    /// Their largest `|d_v|` (m).
    pub max_m: f64,
    /// Their summed `|d_v|` (m).
    pub sum_m: f64,
}

impl LinkDistances {
    /// Adds one task distance.
    pub fn add(&mut self, distance_m: f64) {
        self.count += 1;
        self.max_m = self.max_m.max(distance_m);
        self.sum_m += distance_m;
    }
}

/// The per-link cues and the stage.
#[derive(Clone, Debug, PartialEq)]
pub struct Switching {
    cues: Vec<Cue>,
    stage: Stage,
}

impl Switching {
    /// Every link on keypoints, arm-and-palm stage.
    pub fn new(links: usize) -> Self {
        Self {
            cues: vec![Cue::Keypoints; links],
            stage: Stage::ArmAndPalm,
        }
    }

    /// The cue of `link`.
    pub fn cue(&self, link: usize) -> Cue {
        self.cues.get(link).copied().unwrap_or(Cue::Keypoints)
    }

    /// The stage.
    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// Number of links on edges.
    pub fn links_on_edges(&self) -> usize {
        self.cues.iter().filter(|c| **c == Cue::Edges).count()
    }

    /// Applies the rules of the module docs to one frame's distances (one entry per link).
    pub fn update(&mut self, roles: &LinkRoles, distances: &[LinkDistances], params: &Params) {
        let (upper_sum, upper_count) = distances
            .iter()
            .enumerate()
            .filter(|(l, _)| !roles.is_finger(*l))
            .fold((0.0, 0), |(s, n), (_, d)| (s + d.sum_m, n + d.count));
        if upper_count > 0 {
            let upper_error = upper_sum / upper_count as f64;
            self.stage = match self.stage {
                Stage::ArmAndPalm if upper_error < params.full_state_enter_m => Stage::Full,
                Stage::Full if upper_error > params.full_state_leave_m => Stage::ArmAndPalm,
                stage => stage,
            };
        }
        for (link, (cue, d)) in self.cues.iter_mut().zip(distances).enumerate() {
            if !params.uses_edges() || roles.is_finger(link) {
                *cue = Cue::Keypoints;
            } else if d.count > 0 {
                *cue = if d.max_m < params.link_switch_m {
                    Cue::Edges
                } else {
                    Cue::Keypoints
                };
            }
        }
    }
}
