//! Detection of the face and the two hands (section 4.1 [S], the notes' section 1).
//!
//! 1. Skin-ratio back-projection inside the foreground blob (on the frame's grid).
//! 2. 8-connected skin blobs of at least `min_blob_px` pixels. [C] only blobs within 0.5 m
//!    of the nearest blob's median depth count (the poster's face and the door lie behind).
//!    [C] blobs whose boxes lie within [`MERGE_GAP_PX`] of each other at depths within
//!    [`MERGE_DEPTH_M`] are one blob: the chin's shadow line parts the neck from the face,
//!    and a hand's own shading can split it in two.
//! 3. [C] instead of Viola-Jones (which we do not have): of the three largest blobs the
//!    top-most is the face. Its box is cut to at most 1.3 times its width from the top (a
//!    neck merged into it is skin too), and a blob just under it is the neck and left out.
//!    The two largest remaining blobs are the hands; the one on the image's left is the right
//!    hand (the camera faces the user).
//!
//! [`redetect_hand`] finds a lost hand again among the same blobs.

use crate::frame::{Frame, PixelBox};
use track_api::Target;
use vision::Mask;
use vision::components::{Connectivity, label_mask};

/// A detected target: its box and median depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// Which target.
    pub target: Target,
    /// Its box (px).
    pub bbox: PixelBox,
    /// Median depth of its foreground pixels (m).
    pub z_m: f64,
}

/// Blobs whose boxes are nearer than this (px) are merged.
pub const MERGE_GAP_PX: f64 = 8.0;

/// ... when their median depths differ by at most this (m).
pub const MERGE_DEPTH_M: f64 = 0.15;

/// A skin blob: area (grid cells), box (px), median depth (m), centroid row (grid).
type Blob = (usize, PixelBox, f64, f64);

/// The gap between two boxes (0 when they overlap), in pixels.
fn box_gap(a: &PixelBox, b: &PixelBox) -> f64 {
    let du = (a[0].max(b[0]) - a[2].min(b[2])).max(0.0);
    let dv = (a[1].max(b[1]) - a[3].min(b[3])).max(0.0);
    du.max(dv)
}

/// Merges blobs that are near in the image and in depth, until none are; areas add, boxes
/// join, depth and centroid row are area-weighted. Sorted by area, largest first.
fn merge_near(mut blobs: Vec<Blob>) -> Vec<Blob> {
    'again: loop {
        for i in 0..blobs.len() {
            for j in i + 1..blobs.len() {
                let (a, b) = (blobs[i], blobs[j]);
                if box_gap(&a.1, &b.1) <= MERGE_GAP_PX && (a.2 - b.2).abs() <= MERGE_DEPTH_M {
                    let area = a.0 + b.0;
                    let w = |x: f64, y: f64| (x * a.0 as f64 + y * b.0 as f64) / area as f64;
                    blobs[i] = (
                        area,
                        [
                            a.1[0].min(b.1[0]),
                            a.1[1].min(b.1[1]),
                            a.1[2].max(b.1[2]),
                            a.1[3].max(b.1[3]),
                        ],
                        w(a.2, b.2),
                        w(a.3, b.3),
                    );
                    blobs.swap_remove(j);
                    continue 'again;
                }
            }
        }
        break;
    }
    blobs.sort_by(|a, b| b.0.cmp(&a.0).then(a.1[0].total_cmp(&b.1[0])));
    blobs
}

/// [C] Whether `b` is the neck under the face box `face`: its centre within the face's
/// columns and its top less than half a face height below the face.
fn is_neck(face: &PixelBox, b: &PixelBox) -> bool {
    let centre = (b[0] + b[2]) / 2.0;
    let height = face[3] - face[1];
    centre >= face[0] && centre <= face[2] && b[1] >= face[1] && b[1] <= face[3] + 0.5 * height
}

/// The three targets, or `None` when fewer than three skin blobs are found (or the frame has
/// no skin gate).
pub fn detect(frame: &Frame<'_>, min_blob_px: usize) -> Option<Vec<Detection>> {
    let mut blobs = near_skin_blobs(frame, min_blob_px);
    let face = (0..blobs.len().min(3)).min_by(|&a, &b| blobs[a].3.total_cmp(&blobs[b].3))?;
    let face_blob = blobs.remove(face);
    let mut face_box = face_blob.1;
    blobs.retain(|b| !is_neck(&face_box, &b.1));
    face_box[3] = face_box[3].min(face_box[1] + 1.3 * (face_box[2] - face_box[0]));
    let mut hands: Vec<_> = blobs.into_iter().take(2).collect();
    if hands.len() < 2 {
        return None;
    }
    hands.sort_by(|a, b| (a.1[0] + a.1[2]).total_cmp(&(b.1[0] + b.1[2])));
    Some(vec![
        Detection {
            target: Target::Face,
            bbox: face_box,
            z_m: face_blob.2,
        },
        Detection {
            target: Target::LeftHand,
            bbox: hands[1].1,
            z_m: hands[1].2,
        },
        Detection {
            target: Target::RightHand,
            bbox: hands[0].1,
            z_m: hands[0].2,
        },
    ])
}

/// [C] A hand to re-detect (the papers re-detect nothing; see the tracker's docs): the
/// largest near skin blob whose centre lies below the face box, on the hand's side of the
/// face (the image's left for the right hand), and outside every box in `taken`.
pub fn redetect_hand(
    frame: &Frame<'_>,
    min_blob_px: usize,
    hand: Target,
    face: &PixelBox,
    taken: &[PixelBox],
) -> Option<Detection> {
    let face_u = (face[0] + face[2]) / 2.0;
    let inside = |b: &PixelBox, u: f64, v: f64| u >= b[0] && u <= b[2] && v >= b[1] && v <= b[3];
    near_skin_blobs(frame, min_blob_px)
        .into_iter()
        .find(|(_, b, _, _)| {
            let (u, v) = ((b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0);
            let on_side = match hand {
                Target::RightHand => u < face_u,
                _ => u > face_u,
            };
            on_side
                && v > face[3]
                && !is_neck(face, b)
                && !inside(face, u, v)
                && taken.iter().all(|t| !inside(t, u, v))
        })
        .map(|(_, bbox, z_m, _)| Detection {
            target: hand,
            bbox,
            z_m,
        })
}

/// The skin blobs of the foreground, merged ([`merge_near`]), largest first, within 0.5 m of
/// the nearest one's depth.
fn near_skin_blobs(frame: &Frame<'_>, min_blob_px: usize) -> Vec<Blob> {
    let (w, h) = frame.size();
    let s = frame.stride;
    let (gw, gh) = (w.div_ceil(s), h.div_ceil(s));
    let mut mask = Mask::new(gw, gh, false);
    for gy in 0..gh {
        for gx in 0..gw {
            let (u, v) = (gx * s, gy * s);
            *mask.at_mut(gx, gy) = frame.foreground(u, v) && frame.is_skin(u, v);
        }
    }
    let components = label_mask(&mask, Connectivity::Eight);
    let min_cells = min_blob_px.div_ceil(s * s).max(1);
    let blobs: Vec<Blob> = components
        .by_area()
        .into_iter()
        .filter(|c| c.area >= min_cells)
        .filter_map(|c| {
            let b = [
                (c.bbox.x * s) as f64,
                (c.bbox.y * s) as f64,
                ((c.bbox.x + c.bbox.width) * s) as f64,
                ((c.bbox.y + c.bbox.height) * s) as f64,
            ];
            let z = frame.median_depth(&b)?;
            Some((c.area, b, z, c.centroid[1]))
        })
        .collect();
    let mut blobs = merge_near(blobs);
    let nearest = blobs.iter().map(|b| b.2).fold(f64::INFINITY, f64::min);
    blobs.retain(|b| b.2 <= nearest + 0.5);
    blobs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_blobs_merge_and_far_ones_stay_apart() {
        let face = (400, [274.0, 4.0, 366.0, 112.0], 1.12, 30.0);
        let neck = (100, [296.0, 116.0, 344.0, 172.0], 1.15, 72.0);
        let hand = (200, [122.0, 368.0, 168.0, 438.0], 0.84, 200.0);
        let split = (50, [172.0, 380.0, 190.0, 420.0], 0.85, 200.0);
        let behind = (300, [20.0, 100.0, 60.0, 140.0], 1.9, 60.0);
        let merged = merge_near(vec![hand, face, split, neck, behind]);
        assert_eq!(merged.len(), 3, "{merged:?}");
        assert_eq!(merged[0].0, 500);
        assert_eq!(merged[0].1, [274.0, 4.0, 366.0, 172.0]);
        assert!((merged[0].2 - (400.0 * 1.12 + 100.0 * 1.15) / 500.0).abs() < 1e-12);
        assert_eq!(merged[1].0, 300, "the far blob is not merged with anything");
        assert_eq!(merged[2].0, 250);
        assert_eq!(merged[2].1, [122.0, 368.0, 190.0, 438.0]);
        assert_eq!(box_gap(&face.1, &neck.1), 4.0);
        assert_eq!(box_gap(&hand.1, &hand.1), 0.0);
    }

    /// A 120 x 90 frame at 1 m: a skin face at the top centre, skin hands at the lower
    /// left and right, blue elsewhere.
    fn three_blob_frame(run: impl FnOnce(&Frame<'_>)) {
        let (skin, blue) = ([220, 160, 130], [40, 60, 160]);
        let model = crate::skin::two_colour_model(skin, blue);
        let depth = vision::DepthImage::new(120, 90, 1.0);
        let mut colour = vision::Rgb8::new(120, 90, blue);
        let mut paint = |u0: usize, v0: usize| {
            for v in v0..v0 + 16 {
                for u in u0..u0 + 16 {
                    *colour.at_mut(u, v) = skin;
                }
            }
        };
        paint(52, 2);
        paint(10, 60);
        paint(94, 60);
        let gate = crate::frame::SkinGate {
            model: &model,
            threshold: 1.0,
        };
        run(&Frame::new(&colour, &depth, 1, 0.4, 2.0, Some(gate)));
    }

    #[test]
    fn detection_and_redetection_find_hands_by_side() {
        three_blob_frame(|frame| {
            let found = detect(frame, 50).unwrap_or_else(|| panic!("three blobs"));
            let centre = |d: &Detection| (d.bbox[0] + d.bbox[2]) / 2.0;
            assert_eq!(found[0].target, Target::Face);
            assert!(
                centre(&found[1]) > 90.0,
                "the left hand is on the image's right"
            );
            assert!(centre(&found[2]) < 30.0);
            let face = found[0].bbox;
            let right = redetect_hand(frame, 50, Target::RightHand, &face, &[])
                .unwrap_or_else(|| panic!("the right hand's blob is free"));
            assert_eq!(right.bbox, found[2].bbox);
            assert!((right.z_m - 1.0).abs() < 1e-6);
            let left = redetect_hand(frame, 50, Target::LeftHand, &face, &[]);
            assert_eq!(left.map(|d| d.bbox), Some(found[1].bbox));
            assert_eq!(
                redetect_hand(frame, 50, Target::RightHand, &face, &[found[2].bbox]),
                None,
                "a blob another target holds is not taken"
            );
        });
    }

    #[test]
    fn the_neck_is_under_the_face_and_a_hand_is_not() {
        let face = [274.0, 4.0, 366.0, 112.0];
        assert!(is_neck(&face, &[296.0, 125.0, 344.0, 180.0]));
        assert!(!is_neck(&face, &[122.0, 368.0, 168.0, 438.0]));
        assert!(
            !is_neck(&face, &[300.0, 200.0, 340.0, 260.0]),
            "too far below"
        );
    }
}
