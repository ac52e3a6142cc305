//! Edge forces (seed 001, eq. 1): `f_edge(i) = p_{k+1}(i) - p_k(i)`.
//!
//! Difference from the paper, following the reading's [C]: the paper pairs image edges of
//! frame k with those of frame k + 1 between finger base points found by a curvature operator;
//! here `p_k` is the model's projected occluding contour ([`crate::segments`]) and `p_{k+1}`
//! the nearest Canny edge pixel of frame k + 1, the exact distance transform's nearest pixel
//! (`vision::distance::NearestWithin`: its column pass, then a query over the search distance,
//! which gives the full transform's answer wherever it matters) instead of a search along the
//! contour normal: the pair is kept when it is within `search_px` and the edge's normal is within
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
use vision::distance::NearestWithin;

/// Largest offset (px) of a matched edge pixel from the contour sample's normal line.
pub const MAX_TANGENTIAL_PX: f64 = 1.5;

/// Canny edges of one frame and their nearest-pixel index.
pub struct ObservedEdges {
    canny: Canny,
    crop: GrayF32,
    /// Full-image pixel of the crop's (0, 0).
    origin: [usize; 2],
    edges: EdgeMap,
    nearest: NearestWithin,
    /// The lookup radius (px between pixel centres): the search distance plus one pixel, since
    /// the search distance is measured from the sample's sub-pixel position, at most half a
    /// diagonal from its pixel's centre.
    lookup_px: usize,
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
            nearest: NearestWithin::new(),
            lookup_px: settings.search_px.ceil() as usize + 1,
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
            grey.crop_into([x0, y0], [cw, ch], &mut self.crop);
        }
        self.canny.detect_into(&self.crop, &mut self.edges);
        self.nearest.compute_into(self.edges.mask());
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
            .map(|dn| self.force_of_offset(dn, normal))
    }

    /// The force of a raw normal offset `dn` along `normal` (the dead zone's residual).
    fn force_of_offset(&self, dn: f64, normal: &Vector2<f64>) -> Vector2<f64> {
        normal * normal_residual(dn, self.dead_zone_px)
    }

    /// [`Self::force`] through `cache`'s entry `sample` (the sample's index in the pass's
    /// contour, the cache reset for it): the same answer, without the nearest-pixel lookup when
    /// the sample is on the same pixel as at its last lookup.
    pub fn force_cached(
        &self,
        cache: &mut NearestEdgeCache,
        sample: usize,
        p: [f64; 2],
        normal: &Vector2<f64>,
    ) -> Option<Vector2<f64>> {
        let pixel = [p[0].round(), p[1].round()];
        let near = match cache.entries.get(sample) {
            Some(Some((at, near))) if *at == pixel => *near,
            _ => {
                let near = self.nearest_edge(pixel);
                if let Some(entry) = cache.entries.get_mut(sample) {
                    *entry = Some((pixel, near));
                }
                near
            }
        };
        self.offset_to(near?, p, normal)
            .map(|dn| self.force_of_offset(dn, normal))
    }

    /// The raw normal offset (px) from the pixel of `p` to its matched edge pixel, if any.
    pub fn normal_offset(&self, p: [f64; 2], normal: &Vector2<f64>) -> Option<f64> {
        let near = self.nearest_edge([p[0].round(), p[1].round()])?;
        self.offset_to(near, p, normal)
    }

    /// The edge pixel nearest the (integer-valued) full-image pixel `pixel`, with its normal.
    fn nearest_edge(&self, pixel: [f64; 2]) -> Option<NearEdge> {
        let x = pixel[0] - self.origin[0] as f64;
        let y = pixel[1] - self.origin[1] as f64;
        let (w, h) = self.nearest.size();
        if x < 0.0 || y < 0.0 || x >= w as f64 || y >= h as f64 {
            return None;
        }
        // farther than the lookup radius, an edge pixel is beyond the search distance of
        // every position on this pixel: no match either way
        let (ex, ey) = self
            .nearest
            .nearest_within(x as usize, y as usize, self.lookup_px)?;
        Some(NearEdge {
            pixel: [ex + self.origin[0], ey + self.origin[1]],
            normal_rad: self.edges.normal_at(ex, ey)?,
        })
    }

    /// The normal offset from `p` to the edge pixel `near`, if it matches: within the search
    /// distance, on the sample's normal line, and oriented as the contour.
    fn offset_to(&self, near: NearEdge, p: [f64; 2], normal: &Vector2<f64>) -> Option<f64> {
        let d = Vector2::new(near.pixel[0] as f64 - p[0], near.pixel[1] as f64 - p[1]);
        if d.norm() > self.search_px {
            return None;
        }
        // the reading's search is along the contour normal: an edge found off that line (the
        // nearest edge pixel of a neighbouring segment where this contour has none) is no match
        let dn = d.dot(normal);
        if (d - normal * dn).norm() > MAX_TANGENTIAL_PX {
            return None;
        }
        let model_normal = normal.y.atan2(normal.x) as f32;
        (line_angle_between(near.normal_rad, model_normal) <= self.tolerance_rad).then_some(dn)
    }
}

/// An edge pixel (full-image coordinates) and its normal (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
struct NearEdge {
    pixel: [usize; 2],
    normal_rad: f32,
}

/// The nearest-edge lookups of one pass's contour samples, kept across its substeps: a sample
/// moves by a fraction of a pixel per substep, so its rounded pixel, and with it the lookup
/// (reads of the edge index and normals that miss the cache at 640 x 480), mostly repeats. The
/// answers are [`ObservedEdges::force`]'s.
#[derive(Clone, Debug, Default)]
pub struct NearestEdgeCache {
    /// Per sample: the pixel of its last lookup and what it found.
    entries: Vec<Option<([f64; 2], Option<NearEdge>)>>,
}

impl NearestEdgeCache {
    /// Forgets every lookup and makes room for `samples` samples.
    pub fn reset(&mut self, samples: usize) {
        self.entries.clear();
        self.entries.resize(samples, None);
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

    /// Edges of a bright square of side 40 px centred at (60, 50) on a 120 x 100 image (its
    /// right side steps from x = 79 to 80), detected in the window (30, 20)-(90, 80).
    fn square_edges() -> ObservedEdges {
        let inside = |v: usize, centre: usize| v + 20 >= centre && v < centre + 20;
        let grey = GrayF32::from_fn(120, 100, |x, y| {
            if inside(x, 60) && inside(y, 50) {
                0.8
            } else {
                0.2
            }
        });
        let mut edges = ObservedEdges::new(&crate::Params::default().edges);
        edges.detect(&grey, [30, 20, 90, 80]);
        assert!(!edges.is_empty());
        edges
    }

    #[test]
    fn a_contour_inside_the_square_is_pushed_out_to_its_edge() {
        let edges = square_edges();
        let mut cache = NearestEdgeCache::default();
        cache.reset(1);
        // the right side's edge is five or six pixels out
        let (p, normal) = ([74.0, 50.0], Vector2::new(1.0, 0.0));
        let f = edges
            .force_cached(&mut cache, 0, p, &normal)
            .expect("an edge 5 px out");
        assert!(f.x > 2.0 && f.y == 0.0, "{f:?}");
        assert_eq!(Some(f), edges.force(p, &normal));
        // facing the other way the edge's orientation still matches (undirected lines): the
        // edge lies behind the sample, and the force still points at it
        let back = edges.force(p, &Vector2::new(-1.0, 0.0));
        assert!(back.is_some_and(|b| b.x > 2.0), "{back:?}");
        // far outside the search distance nothing matches
        assert_eq!(
            edges.force_cached(&mut cache, 0, [60.0, 50.0], &normal),
            None
        );
    }

    proptest! {
        #[test]
        fn cached_lookups_answer_as_the_uncached_force(
            walk in prop::collection::vec((0.0f64..360.0, 14.0f64..27.0, -0.7f64..0.7), 1..60),
            samples in 1usize..4,
        ) {
            // a few contour samples wandering round the square's edge in sub-pixel steps,
            // with their outward normal a little off the radius
            let edges = square_edges();
            let mut cache = NearestEdgeCache::default();
            cache.reset(samples);
            for (k, &(angle_deg, r, tilt)) in walk.iter().enumerate() {
                let sample = k % samples;
                let a = angle_deg.to_radians();
                let p = [60.0 + r * a.cos(), 50.0 + r * a.sin()];
                let normal = Vector2::new((a + tilt).cos(), (a + tilt).sin());
                let cached = edges.force_cached(&mut cache, sample, p, &normal);
                prop_assert_eq!(cached, edges.force(p, &normal));
                // the same pixel again, a fraction of a pixel away: the cached entry answers
                let q = [p[0].round() + 0.2, p[1].round() - 0.3];
                let again = edges.force_cached(&mut cache, sample, q, &normal);
                prop_assert_eq!(again, edges.force(q, &normal));
            }
        }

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
