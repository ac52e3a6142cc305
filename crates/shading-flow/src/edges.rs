//! Edge forces (seed 001, eq. 1): `f_edge(i) = p_{k+1}(i) - p_k(i)`.
//!
//! Difference from the paper, following the reading's [C]: the paper pairs image edges of
//! frame k with those of frame k + 1 between finger base points found by a curvature operator;
//! here `p_k` is the model's projected occluding contour ([`crate::segments`]) and `p_{k+1}`
//! the nearest Canny edge pixel of frame k + 1, found through the exact distance transform
//! with nearest-pixel indices (`vision::distance`) instead of a search along the contour
//! normal: the pair is kept when it is within `search_px` and the edge's normal is within
//! `orientation_tolerance_deg` of the contour normal (as undirected lines; polarity depends
//! on the background). Only the normal component of the displacement is used (the tangential
//! one is the aperture problem's unobservable part). As in the reading's search along the
//! normal, an edge pixel more than [`MAX_TANGENTIAL_PX`] off the sample's normal line is no
//! match, and the pixel grid's half-pixel bias is removed ([`unbiased_normal_offset`]): both
//! were found by the at-rest test of the `shading_flow_diagnose` study (at the true pose, with
//! the same frame shown again, the first version moved finger joints by up to 4 degrees per
//! frame).

use crate::params::EdgeSettings;
use nalgebra::Vector2;
use vision::GrayF32;
use vision::canny::{Canny, CannyParams, EdgeMap, line_angle_between};
use vision::distance::DistanceTransform;

/// Largest offset (px) of a matched edge pixel from the contour sample's normal line.
pub const MAX_TANGENTIAL_PX: f64 = 1.5;

/// Canny edges of one frame and their distance transform.
pub struct ObservedEdges {
    canny: Canny,
    crop: GrayF32,
    /// Full-image pixel of the crop's (0, 0).
    origin: [usize; 2],
    edges: EdgeMap,
    distance: DistanceTransform,
    search_px: f64,
    tolerance_rad: f32,
    dead_zone_px: f64,
}

impl ObservedEdges {
    /// A detector with `settings`.
    pub fn new(settings: &EdgeSettings) -> Self {
        Self {
            canny: Canny::new(CannyParams {
                sigma_px: settings.canny_sigma_px as f32,
                low_threshold: settings.canny_low as f32,
                high_threshold: settings.canny_high as f32,
            }),
            crop: GrayF32::new(0, 0, 0.0),
            origin: [0, 0],
            edges: EdgeMap::default(),
            distance: DistanceTransform::new(),
            search_px: settings.search_px,
            tolerance_rad: settings.orientation_tolerance_deg.to_radians() as f32,
            dead_zone_px: settings.dead_zone_px,
        }
    }

    /// Detects the edges of `grey` inside the full-image rectangle `bounds` (x0, y0, x1, y1,
    /// inclusive) grown by the search distance: edges farther from the model cannot pair.
    pub fn detect(&mut self, grey: &GrayF32, bounds: [usize; 4]) {
        let (w, h) = grey.size();
        if w == 0 || h == 0 {
            self.crop = GrayF32::new(0, 0, 0.0);
        } else {
            let margin = self.search_px.ceil() as usize + 4;
            let x0 = bounds[0].saturating_sub(margin);
            let y0 = bounds[1].saturating_sub(margin);
            let x1 = (bounds[2] + margin).min(w - 1);
            let y1 = (bounds[3] + margin).min(h - 1);
            self.origin = [x0, y0];
            let (cw, ch) = ((x1 + 1).saturating_sub(x0), (y1 + 1).saturating_sub(y0));
            self.crop = GrayF32::from_fn(cw, ch, |x, y| *grey.at(x0 + x, y0 + y));
        }
        self.canny.detect_into(&self.crop, &mut self.edges);
        self.distance.compute_into(self.edges.mask());
    }

    /// Number of edge pixels found.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether no edge was found.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// The 2-D edge force on a model contour point at pixel `p` with outward normal
    /// `normal`: the normal component of the displacement to its edge, if it has one.
    pub fn force(&self, p: [f64; 2], normal: &Vector2<f64>) -> Option<Vector2<f64>> {
        self.normal_offset(p, normal)
            .map(|dn| normal * normal_residual(dn, self.dead_zone_px))
    }

    /// The raw normal offset (px) from the pixel of `p` to its matched edge pixel, if any.
    pub fn normal_offset(&self, p: [f64; 2], normal: &Vector2<f64>) -> Option<f64> {
        let x = p[0].round() - self.origin[0] as f64;
        let y = p[1].round() - self.origin[1] as f64;
        let (w, h) = self.distance.distance().size();
        if x < 0.0 || y < 0.0 || x >= w as f64 || y >= h as f64 {
            return None;
        }
        let (ex, ey) = self.distance.nearest_at(x as usize, y as usize)?;
        let d = Vector2::new(
            (ex + self.origin[0]) as f64 - p[0],
            (ey + self.origin[1]) as f64 - p[1],
        );
        if d.norm() > self.search_px {
            return None;
        }
        // the reading's search is along the contour normal: an edge found off that line (the
        // nearest edge pixel of a neighbouring segment where this contour has none) is no match
        let dn = d.dot(normal);
        if (d - normal * dn).norm() > MAX_TANGENTIAL_PX {
            return None;
        }
        let edge_normal = self.edges.normal_at(ex, ey)?;
        let model_normal = normal.y.atan2(normal.x) as f32;
        (line_angle_between(edge_normal, model_normal) <= self.tolerance_rad).then_some(dn)
    }
}

/// The edge residual along the outward normal without the pixel grid's bias: a contour sample
/// is the last body pixel, whose centre lies half a pixel inside the silhouette, and Canny's
/// non-maximum suppression puts a step edge on either of the two pixels beside it. So a raw
/// normal offset `dn` of 0 or 1 px both mean "on the edge"; the residual is `dn - 1/2` with a
/// dead zone of half a pixel (quantisation), which is zero at the true pose instead of an
/// outward push of half a pixel on every sample (which, summed over a sequence, inflates the
/// silhouette along directions the single view barely sees: finger flexion).
pub fn unbiased_normal_offset(dn: f64) -> f64 {
    normal_residual(dn, 0.5)
}

/// The normal residual about the half-pixel step position with a dead zone of half-width
/// `dead_zone_px`: `x - dz sign(x)` for `|x| > dz`, else 0, with `x = dn - 1/2`.
pub fn normal_residual(dn: f64, dead_zone_px: f64) -> f64 {
    let x = dn - 0.5;
    x.signum() * (x.abs() - dead_zone_px).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_sample_next_to_its_edge_gets_no_force() {
        // the contour pixel itself or the background pixel beside it: on the edge
        assert_eq!(unbiased_normal_offset(0.0), 0.0);
        assert_eq!(unbiased_normal_offset(1.0), 0.0);
        // two pixels out: the silhouette lies one pixel farther out than the model's
        assert!((unbiased_normal_offset(2.0) - 1.0).abs() < 1e-12);
        assert!((unbiased_normal_offset(-1.0) + 1.0).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn the_dead_zone_silences_small_residuals_and_shifts_the_rest(
            dn in -20.0f64..20.0,
            dz in 0.0f64..5.0,
        ) {
            let r = normal_residual(dn, dz);
            if (dn - 0.5).abs() <= dz {
                prop_assert_eq!(r, 0.0);
            } else {
                prop_assert!((r.abs() - ((dn - 0.5).abs() - dz)).abs() < 1e-12);
                prop_assert!(r.signum() == (dn - 0.5).signum());
            }
            prop_assert!((normal_residual(dn, 0.5) - unbiased_normal_offset(dn)).abs() < 1e-12);
        }

        #[test]
        fn the_residual_is_odd_about_the_half_pixel_and_never_overshoots(dn in -20.0f64..20.0) {
            let r = unbiased_normal_offset(dn);
            prop_assert!((r + unbiased_normal_offset(1.0 - dn)).abs() < 1e-12);
            prop_assert!(r.abs() <= (dn - 0.5).abs());
            prop_assert!(r == 0.0 || r.signum() == (dn - 0.5).signum());
        }
    }
}
