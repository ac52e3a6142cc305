//! Initial detection of the face and the two hands (section 4.1 [S], the notes' section 1).
//!
//! 1. Skin-ratio back-projection inside the foreground blob (on the frame's grid).
//! 2. 8-connected skin blobs of at least `min_blob_px` pixels. [C] only blobs within 0.5 m
//!    of the nearest blob's median depth count (the poster's face and the door lie behind).
//! 3. [C] instead of Viola-Jones (which we do not have): of the three largest blobs the
//!    top-most is the face; its box is cut to at most 1.3 times its width from the top (the
//!    neck is skin too and joins the face blob). The two others are the hands; the one on the
//!    image's left is the right hand (the camera faces the user).

use crate::frame::{Frame, PixelBox};
use crate::skin::SkinModel;
use track_api::Target;
use vision::Mask;
use vision::components::{Connectivity, label_mask};
use vision::convert::hsv_of;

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

/// The three targets, or `None` when fewer than three skin blobs are found.
pub fn detect(
    frame: &Frame<'_>,
    skin: &SkinModel,
    ratio_threshold: f64,
    min_blob_px: usize,
) -> Option<Vec<Detection>> {
    let (w, h) = frame.size();
    let s = frame.stride;
    let (gw, gh) = (w.div_ceil(s), h.div_ceil(s));
    let mut mask = Mask::new(gw, gh, false);
    for gy in 0..gh {
        for gx in 0..gw {
            let (u, v) = (gx * s, gy * s);
            if frame.foreground(u, v) {
                let ratio = skin.ratio(hsv_of(*frame.colour.at(u, v)));
                *mask.at_mut(gx, gy) = f64::from(ratio) >= ratio_threshold;
            }
        }
    }
    let components = label_mask(&mask, Connectivity::Eight);
    let min_cells = min_blob_px.div_ceil(s * s).max(1);
    let mut blobs: Vec<(usize, PixelBox, f64, f64)> = components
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
    let nearest = blobs.iter().map(|b| b.2).fold(f64::INFINITY, f64::min);
    blobs.retain(|b| b.2 <= nearest + 0.5);
    blobs.truncate(3);
    if blobs.len() < 3 {
        return None;
    }
    let face = (0..3).min_by(|&a, &b| blobs[a].3.total_cmp(&blobs[b].3))?;
    let mut face_box = blobs[face].1;
    face_box[3] = face_box[3].min(face_box[1] + 1.3 * (face_box[2] - face_box[0]));
    let mut hands: Vec<_> = (0..3).filter(|&k| k != face).map(|k| blobs[k]).collect();
    hands.sort_by(|a, b| (a.1[0] + a.1[2]).total_cmp(&(b.1[0] + b.1[2])));
    Some(vec![
        Detection {
            target: Target::Face,
            bbox: face_box,
            z_m: blobs[face].2,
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
