//! Multi-target ground truth of the seated-user scenes (the CPMC papers' face and two hands).
//!
//! A scenario's `[targets]` table names, per target (`face`, `left_hand`, `right_hand`), the
//! links whose pixels make it and a keypoint that is its 3-D centre. Per frame and camera,
//! [`frame_targets`] reads the ground-truth segmentation:
//! - the **2-D centroid** is the first moment of the target's visible pixels and the **box**
//!   their extent (what a hand labeller draws around what is visible);
//! - the target is **present** when at least `min_visible_px` of its pixels are visible; an
//!   absent target keeps the projection of its keypoint as its centre and an empty box there,
//!   so that hand distances are defined while one hand hides behind the other;
//! - the **3-D centroid** is its keypoint in the world (metres).
//!
//! Interaction events (pairs closer than the suite's `[scoring] interaction_px` or with
//! overlapping boxes, gaps under 5 frames merged) are a scoring definition computed from these
//! by the `eval` crate's `interactions` module.

use crate::truth::FrameTruth;
use kinematics::Camera;
use vision::LabelImage;

/// One target of `[targets]`, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetSpec {
    /// `face`, `left_hand` or `right_hand`.
    pub label: String,
    /// Indices of its links in the model.
    pub links: Vec<usize>,
    /// Index of its centre keypoint in the model.
    pub keypoint: usize,
}

/// `[targets]`, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetsSpec {
    /// Fewer visible pixels than this make a target absent.
    pub min_visible_px: u32,
    /// The targets, in the order face, left hand, right hand (those given).
    pub targets: Vec<TargetSpec>,
}

/// A target as one camera sees it in one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetTruth {
    /// Its label.
    pub label: String,
    /// At least `min_visible_px` visible pixels.
    pub present: bool,
    /// Visible pixels.
    pub visible_px: u32,
    /// Centroid of the visible pixels (pixel centres at integers); the keypoint's projection
    /// when absent.
    pub centre_px: [f64; 2],
    /// Extent of the visible pixels (u_min, v_min, u_max + 1, v_max + 1); an empty box at the
    /// centre when absent.
    pub bbox_px: [f64; 4],
    /// Its keypoint in the world (m).
    pub position_m: [f64; 3],
}

/// Per-target pixel moments while scanning the labels.
#[derive(Clone, Copy)]
struct Moments {
    count: u32,
    sum_u: f64,
    sum_v: f64,
    bbox: [usize; 4],
}

impl Moments {
    const EMPTY: Moments = Moments {
        count: 0,
        sum_u: 0.0,
        sum_v: 0.0,
        bbox: [usize::MAX, usize::MAX, 0, 0],
    };

    fn add(&mut self, u: usize, v: usize) {
        self.count += 1;
        self.sum_u += u as f64;
        self.sum_v += v as f64;
        self.bbox = [
            self.bbox[0].min(u),
            self.bbox[1].min(v),
            self.bbox[2].max(u + 1),
            self.bbox[3].max(v + 1),
        ];
    }
}

/// The targets of one frame as `camera` sees them, from its ground-truth `labels`.
pub fn frame_targets(
    spec: &TargetsSpec,
    truth: &FrameTruth,
    camera: &Camera,
    labels: &LabelImage,
) -> Vec<TargetTruth> {
    // label -> target index, for the body's labels
    let mut owner: Vec<Option<usize>> = Vec::new();
    for (t, target) in spec.targets.iter().enumerate() {
        for &link in &target.links {
            let label = usize::from(render::scene::link_label(link));
            if owner.len() <= label {
                owner.resize(label + 1, None);
            }
            owner[label] = Some(t);
        }
    }
    let mut moments = vec![Moments::EMPTY; spec.targets.len()];
    for (v, row) in labels.rows().enumerate() {
        for (u, &label) in row.iter().enumerate() {
            if let Some(Some(t)) = owner.get(usize::from(label)) {
                moments[*t].add(u, v);
            }
        }
    }
    spec.targets
        .iter()
        .zip(&moments)
        .map(|(target, m)| {
            let world = truth
                .keypoints_world
                .get(target.keypoint)
                .copied()
                .unwrap_or_else(nalgebra::Point3::origin);
            let present = m.count >= spec.min_visible_px;
            let (centre_px, bbox_px) = if present {
                let n = f64::from(m.count);
                let b = m.bbox.map(|x| x as f64);
                ([m.sum_u / n, m.sum_v / n], b)
            } else {
                let c = camera
                    .project(&world)
                    .map_or([f64::NAN, f64::NAN], |p| [p.x, p.y]);
                let c = if c.iter().all(|x| x.is_finite()) {
                    c
                } else {
                    [0.0, 0.0]
                };
                (c, [c[0], c[1], c[0], c[1]])
            };
            TargetTruth {
                label: target.label.clone(),
                present,
                visible_px: m.count,
                centre_px,
                bbox_px,
                position_m: [world.x, world.y, world.z],
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::{Intrinsics, Projection};
    use nalgebra::{Point3, Vector3};

    fn camera() -> Camera {
        Camera::look_at(
            "c",
            Intrinsics::from_fov(8, 6, 60.0),
            Projection::Pinhole,
            Point3::new(0.0, 0.0, 1.0),
            Point3::origin(),
            Vector3::y(),
        )
        .unwrap_or_else(|e| panic!("camera: {e}"))
    }

    #[test]
    fn centroid_box_and_absence_from_labels() {
        let spec = TargetsSpec {
            min_visible_px: 3,
            targets: vec![
                TargetSpec {
                    label: "left_hand".into(),
                    links: vec![0, 1],
                    keypoint: 0,
                },
                TargetSpec {
                    label: "right_hand".into(),
                    links: vec![2],
                    keypoint: 0,
                },
            ],
        };
        let mut labels = LabelImage::new(8, 6, 0);
        let (a, b, c) = (
            render::scene::link_label(0),
            render::scene::link_label(1),
            render::scene::link_label(2),
        );
        labels.row_mut(1)[2] = a;
        labels.row_mut(1)[3] = a;
        labels.row_mut(2)[2] = b;
        labels.row_mut(2)[3] = b;
        labels.row_mut(4)[6] = c; // one pixel: absent
        let truth = FrameTruth {
            frame: 0,
            time_s: 0.0,
            state: Vec::new(),
            world_from_link: Vec::new(),
            world_from_object: Vec::new(),
            keypoints_world: vec![Point3::origin()],
            cameras: Vec::new(),
        };
        let t = frame_targets(&spec, &truth, &camera(), &labels);
        assert!(t[0].present);
        assert_eq!(t[0].visible_px, 4);
        assert_eq!(t[0].centre_px, [2.5, 1.5]);
        assert_eq!(t[0].bbox_px, [2.0, 1.0, 4.0, 3.0]);
        assert!(!t[1].present);
        // the keypoint at the origin projects to the image centre
        let [cu, cv] = t[1].centre_px;
        assert!(
            (cu - 3.5).abs() < 1e-9 && (cv - 2.5).abs() < 1e-9,
            "{cu}, {cv}"
        );
        assert_eq!(t[1].bbox_px, [cu, cv, cu, cv]);
    }
}
