//! Exact Euclidean distance transform of a binary mask, with the nearest feature pixel of every
//! pixel.
//!
//! For every pixel p, [`DistanceTransform`] gives the Euclidean distance in pixels to the
//! nearest `true` pixel of the mask (a *feature*, e.g. a Canny edge pixel) and which pixel that
//! is. Chamfer-style trackers read the distance to score a hypothesis; the coarse-to-fine
//! tracker reads the nearest index to pair each projected model edge point with an observed
//! edge pixel and then compares their normals.
//!
//! Method: Felzenszwalb and Huttenlocher, "Distance Transforms of Sampled Functions" (2012).
//! The squared distance is separable: a first pass finds, in every column, the nearest feature
//! row; a second pass takes, in every row, the lower envelope of the parabolas
//! `(x - x')^2 + g(x')^2` ([`Envelope1d`]). Both passes are linear in the number of pixels;
//! the second runs row-parallel (bit-identical for any thread count). The result is exact, not
//! a chamfer approximation; distances are measured between pixel centres.
//!
//! Ties (several features at the same distance) are broken deterministically: the column pass
//! keeps the feature above, and the row pass's envelope the one of the leftmost column.
//! [`NearestWithin`] answers bounded queries from the column pass alone with the same rule
//! (its test checks it against the transform).

use crate::image::{GrayF32, Image, Mask, par_rows_mut_pair};

/// Index value meaning "no feature" (the mask had no `true` pixel).
pub const NO_FEATURE: u32 = u32::MAX;

/// Lower envelope of sampled parabolas, the 1-D step of the transform; keeps its scratch
/// buffers between calls.
///
/// Given integer samples f(0..n) ([`NO_SITE`] where there is no site), it finds for every q
/// the p minimising `(q - p)^2 + f(p)`. That minimum is the 1-D generalised squared distance.
/// All arithmetic is exact integer arithmetic: parabola intersections are kept as fractions
/// and compared by cross-multiplication.
#[derive(Clone, Debug, Default)]
pub struct Envelope1d {
    /// Parabolas on the envelope, left to right; only the first `len` entries are live.
    parabolas: Vec<Parabola>,
}

/// Sample value meaning "no parabola here" for [`Envelope1d::solve`].
pub const NO_SITE: u32 = u32::MAX;

/// One parabola `(x - site)^2 + f(site)` of the envelope.
#[derive(Clone, Copy, Debug, Default)]
struct Parabola {
    site: u32,
    /// `f(site) + site^2`, the part of the intersection formula that depends on the site only.
    height: i64,
    /// Abscissa `start_num / start_den` (`start_den > 0`) where this parabola becomes the
    /// lowest; unused (minus infinity) for the first parabola.
    start_num: i64,
    start_den: i64,
}

impl Parabola {
    /// Whether this parabola starts at or after `num / den` (`den > 0`): then a new parabola
    /// undercutting it from `num / den` on hides it entirely. Meaningless for the first
    /// parabola, whose start is minus infinity.
    #[inline]
    fn starts_at_or_after(&self, num: i64, den: i64) -> bool {
        self.start_num * den >= num * self.start_den
    }
}

impl Envelope1d {
    /// An envelope solver with empty scratch buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Writes into `argmin[q]` the p minimising `(q - p)^2 + f[p]` over the samples that are not
    /// [`NO_SITE`], or [`NO_FEATURE`] when there is none. The minimum itself is
    /// `(q - argmin[q])^2 + f[argmin[q]]`. Exact.
    ///
    /// # Panics
    /// If `argmin` is shorter than `f`, or `f` has 2^20 samples or more (the products of the
    /// exact comparisons must fit in 64 bits).
    pub fn solve(&mut self, f: &[u32], argmin: &mut [u32]) {
        assert!(
            argmin.len() >= f.len(),
            "argmin must have one entry per sample"
        );
        assert!(f.len() < 1 << 20, "too many samples");
        let len = self.build(f);
        self.read_out(len, &mut argmin[..f.len()]);
    }

    /// Builds the envelope of the parabolas rooted at the sites of `f`; returns the number of
    /// parabolas on it.
    fn build(&mut self, f: &[u32]) -> usize {
        self.parabolas.resize(f.len(), Parabola::default());
        let envelope = &mut self.parabolas[..];
        let mut len = 0;
        for (q, &fq) in f.iter().enumerate().filter(|(_, fq)| **fq != NO_SITE) {
            let qi = q as i64;
            let height = i64::from(fq) + qi * qi;
            // Pop every parabola that the new one hides entirely: those starting at or after
            // the abscissa where the new one undercuts them. The first one is never hidden.
            let (mut num, mut den) = (0, 1);
            while len > 0 {
                let last = &envelope[len - 1];
                (num, den) = (height - last.height, 2 * (qi - i64::from(last.site)));
                if len > 1 && last.starts_at_or_after(num, den) {
                    len -= 1;
                } else {
                    break;
                }
            }
            envelope[len] = Parabola {
                site: q as u32,
                height,
                start_num: num,
                start_den: den,
            };
            len += 1;
        }
        len
    }

    /// Reads the first `len` parabolas of the envelope at every integer q of `argmin`.
    fn read_out(&self, len: usize, argmin: &mut [u32]) {
        let envelope = &self.parabolas[..len];
        if envelope.is_empty() {
            argmin.fill(NO_FEATURE);
            return;
        }
        let mut k = 0;
        for (q, out) in argmin.iter_mut().enumerate() {
            // Advance while the next parabola starts before q.
            while k + 1 < envelope.len()
                && envelope[k + 1].start_num < q as i64 * envelope[k + 1].start_den
            {
                k += 1;
            }
            *out = envelope[k].site;
        }
    }
}

/// Distance to, and index of, the nearest feature pixel of every pixel; reusable across frames.
#[derive(Clone, Debug)]
pub struct DistanceTransform {
    distance_px: GrayF32,
    nearest: Image<u32>,
    /// Per pixel, the row of the nearest feature in the same column ([`NO_FEATURE`]: none).
    column_nearest_row: Image<u32>,
}

impl Default for DistanceTransform {
    fn default() -> Self {
        Self::new()
    }
}

impl DistanceTransform {
    /// An empty transform, to be filled by [`DistanceTransform::compute_into`].
    pub fn new() -> Self {
        Self {
            distance_px: GrayF32::new(0, 0, 0.0),
            nearest: Image::new(0, 0, NO_FEATURE),
            column_nearest_row: Image::new(0, 0, NO_FEATURE),
        }
    }

    /// The transform of `features`.
    pub fn compute(features: &Mask) -> Self {
        let mut transform = Self::new();
        transform.compute_into(features);
        transform
    }

    /// Recomputes the transform for `features`, reusing the buffers.
    ///
    /// # Panics
    /// If the mask has `u32::MAX` pixels or more (indices are `u32`) or is 2^20 pixels wide or
    /// more (see [`Envelope1d::solve`]); cameras are far smaller.
    pub fn compute_into(&mut self, features: &Mask) {
        let pixels = features.width() * features.height();
        assert!(
            pixels < NO_FEATURE as usize && features.width() < 1 << 20,
            "image too large for the distance transform's integer indices"
        );
        nearest_feature_rows_by_column(features, &mut self.column_nearest_row);
        self.nearest_features_by_row();
    }

    /// Euclidean distance in pixels to the nearest feature (`f32::INFINITY` if there is none;
    /// 0 on features).
    pub fn distance(&self) -> &GrayF32 {
        &self.distance_px
    }

    /// Linear index (`y * width + x`) of the nearest feature of every pixel, or [`NO_FEATURE`].
    pub fn nearest_index(&self) -> &Image<u32> {
        &self.nearest
    }

    /// Distance in pixels from (x, y) to its nearest feature.
    pub fn distance_at(&self, x: usize, y: usize) -> f32 {
        *self.distance_px.at(x, y)
    }

    /// The nearest feature pixel of (x, y), or `None` when the mask had no feature.
    pub fn nearest_at(&self, x: usize, y: usize) -> Option<(usize, usize)> {
        let index = *self.nearest.at(x, y);
        (index != NO_FEATURE).then(|| self.nearest.coords_of(index as usize))
    }

    /// Exact squared distance (integer, pixels^2) from (x, y) to its nearest feature.
    pub fn squared_distance_at(&self, x: usize, y: usize) -> Option<u64> {
        self.nearest_at(x, y)
            .map(|(fx, fy)| squared_distance((x, y), (fx, fy)))
    }

    /// Row pass: in every row, the lower envelope of `(x - x')^2 + dy(x')^2` picks the column
    /// x' of the nearest feature; its row comes from the column pass. Writes the nearest index
    /// and the distance (exact: integer squared distance, one square root).
    fn nearest_features_by_row(&mut self) {
        let (width, height) = self.column_nearest_row.size();
        let column_rows = &self.column_nearest_row;
        // Every pixel is written below, so the buffers need the right size, not a fill.
        self.nearest.resize(width, height, NO_FEATURE);
        self.distance_px.resize(width, height, f32::INFINITY);
        par_rows_mut_pair(
            &mut self.nearest,
            &mut self.distance_px,
            || {
                (
                    Envelope1d::new(),
                    vec![NO_SITE; width],
                    vec![NO_FEATURE; width],
                )
            },
            |(envelope, f, argmin), y, nearest, distance| {
                let column_rows = column_rows.row(y);
                for (fx, &row) in f.iter_mut().zip(column_rows) {
                    *fx = if row == NO_FEATURE {
                        NO_SITE
                    } else {
                        (row.abs_diff(y as u32)).pow(2)
                    };
                }
                envelope.solve(f, argmin);
                for (x, ((n, d), &feature_x)) in nearest
                    .iter_mut()
                    .zip(distance.iter_mut())
                    .zip(argmin.iter())
                    .enumerate()
                {
                    (*n, *d) = if feature_x == NO_FEATURE {
                        (NO_FEATURE, f32::INFINITY)
                    } else {
                        let feature_y = column_rows[feature_x as usize];
                        let d2 = squared_distance((x, y), (feature_x as usize, feature_y as usize));
                        (
                            feature_y * width as u32 + feature_x,
                            distance_from_squared(d2),
                        )
                    };
                }
            },
        );
    }
}

/// Column pass: two sweeps (down, then up) writing, per pixel, the row of the nearest feature in
/// its column ([`NO_FEATURE`]: none; of two at the same distance, the one above).
fn nearest_feature_rows_by_column(features: &Mask, rows: &mut Image<u32>) {
    let (width, height) = features.size();
    rows.resize(width, height, NO_FEATURE); // the downward sweep writes every pixel
    // Downwards: the last feature row at or above y.
    let mut above = vec![NO_FEATURE; width];
    for y in 0..height {
        for ((last, &is_feature), out) in above.iter_mut().zip(features.row(y)).zip(rows.row_mut(y))
        {
            if is_feature {
                *last = y as u32;
            }
            *out = *last;
        }
    }
    // Upwards: replace by the first feature row below y where that one is nearer.
    let mut below = above; // reuse the allocation
    below.fill(NO_FEATURE);
    for y in (0..height).rev() {
        for ((next, &is_feature), out) in below.iter_mut().zip(features.row(y)).zip(rows.row_mut(y))
        {
            if is_feature {
                *next = y as u32;
            }
            let y = y as u32;
            let nearer_below = *next != NO_FEATURE && (*out == NO_FEATURE || *next - y < y - *out);
            if nearer_below {
                *out = *next;
            }
        }
    }
}

/// The nearest feature pixel within a bounded distance, from the transform's column pass alone:
/// what [`DistanceTransform::nearest_at`] reports wherever that lies within the bound, for a
/// reader that asks at a few thousand pixels of a large mask and only about features nearby
/// (an edge matcher with a search distance). A query reads `2 radius + 1` entries of one row
/// instead of the row pass's envelope over every pixel.
///
/// Ties: the row pass's envelope keeps, of several parabolas equally low at a pixel, the one of
/// the leftmost column, and the column pass keeps the feature above; the query breaks ties the
/// same way (tested against [`DistanceTransform`] on random masks).
#[derive(Clone, Debug)]
pub struct NearestWithin {
    /// Per pixel, the row of the nearest feature in the same column ([`NO_FEATURE`]: none).
    column_nearest_row: Image<u32>,
}

impl Default for NearestWithin {
    fn default() -> Self {
        Self::new()
    }
}

impl NearestWithin {
    /// An empty index, to be filled by [`NearestWithin::compute_into`].
    pub fn new() -> Self {
        Self {
            column_nearest_row: Image::new(0, 0, NO_FEATURE),
        }
    }

    /// Indexes `features`, reusing the buffer.
    ///
    /// # Panics
    /// If the mask has `u32::MAX` rows or more (row indices are `u32`).
    pub fn compute_into(&mut self, features: &Mask) {
        assert!(
            features.height() < NO_FEATURE as usize,
            "mask too tall for the integer row indices"
        );
        nearest_feature_rows_by_column(features, &mut self.column_nearest_row);
    }

    /// (width, height) of the indexed mask.
    pub fn size(&self) -> (usize, usize) {
        self.column_nearest_row.size()
    }

    /// The nearest feature of pixel (x, y) if it lies within `radius` pixels (between pixel
    /// centres), else `None`: [`DistanceTransform::nearest_at`]'s answer, ties included, when
    /// that is within `radius`. `None` outside the mask.
    pub fn nearest_within(&self, x: usize, y: usize, radius: usize) -> Option<(usize, usize)> {
        let (width, height) = self.size();
        if x >= width || y >= height {
            return None;
        }
        let rows = self.column_nearest_row.row(y);
        let first = x.saturating_sub(radius);
        let last = x.saturating_add(radius).min(width - 1);
        let mut best: Option<(u64, usize)> = None;
        for (fx, &row) in rows[first..=last].iter().enumerate() {
            if row == NO_FEATURE {
                continue;
            }
            let fx = first + fx;
            let d2 = squared_distance((x, y), (fx, row as usize));
            // strictly nearer only: of equals, the leftmost column stays
            if best.is_none_or(|(b, _)| d2 < b) {
                best = Some((d2, fx));
            }
        }
        let (d2, fx) = best?;
        let r = radius as u64;
        (d2 <= r.saturating_mul(r)).then(|| (fx, *self.column_nearest_row.at(fx, y) as usize))
    }
}

/// `sqrt(d2)` rounded to the nearest f32: a single f32 square root is correctly rounded for
/// every `d2` exactly representable in f32 (below 2^24, i.e. any image up to 2896 px across).
#[inline]
fn distance_from_squared(d2: u64) -> f32 {
    if d2 < 1 << 24 {
        (d2 as f32).sqrt()
    } else {
        (d2 as f64).sqrt() as f32
    }
}

/// Squared Euclidean distance between two pixels.
#[inline]
fn squared_distance(a: (usize, usize), b: (usize, usize)) -> u64 {
    let dx = a.0.abs_diff(b.0) as u64;
    let dy = a.1.abs_diff(b.1) as u64;
    dx * dx + dy * dy
}

/// Distance transform of `features` (allocates; keep a [`DistanceTransform`] to reuse buffers).
pub fn distance_transform(features: &Mask) -> DistanceTransform {
    DistanceTransform::compute(features)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn mask_strategy() -> impl Strategy<Value = Mask> {
        (1usize..14, 1usize..14, 0.0f64..0.3).prop_flat_map(|(w, h, density)| {
            prop::collection::vec(prop::bool::weighted(density.max(0.01)), w * h).prop_map(
                move |bits| Mask::from_vec(w, h, bits).unwrap_or_else(|| Mask::new(w, h, false)),
            )
        })
    }

    fn brute_force_squared(mask: &Mask, x: usize, y: usize) -> Option<u64> {
        let (w, h) = mask.size();
        (0..h)
            .flat_map(|fy| (0..w).map(move |fx| (fx, fy)))
            .filter(|&(fx, fy)| *mask.at(fx, fy))
            .map(|f| squared_distance((x, y), f))
            .min()
    }

    #[test]
    fn single_feature_gives_euclidean_distances() {
        let mut mask = Mask::new(7, 5, false);
        *mask.at_mut(2, 1) = true;
        let dt = distance_transform(&mask);
        assert_eq!(dt.distance_at(2, 1), 0.0);
        assert_eq!(dt.distance_at(5, 5 - 1), (9.0f32 + 9.0).sqrt());
        assert_eq!(dt.nearest_at(6, 0), Some((2, 1)));
        assert_eq!(dt.squared_distance_at(0, 4), Some(4 + 9));
    }

    #[test]
    fn empty_mask_has_no_nearest_feature() {
        let dt = distance_transform(&Mask::new(4, 3, false));
        assert!(dt.distance().as_slice().iter().all(|d| d.is_infinite()));
        assert_eq!(dt.nearest_at(1, 1), None);
        let empty = distance_transform(&Mask::new(0, 0, false));
        assert_eq!(empty.distance().size(), (0, 0));
    }

    #[test]
    fn buffers_are_reused_across_sizes() {
        let mut dt = DistanceTransform::new();
        dt.compute_into(&Mask::new(9, 9, true));
        let mut small = Mask::new(3, 2, false);
        *small.at_mut(2, 1) = true;
        dt.compute_into(&small);
        assert_eq!(dt.distance().size(), (3, 2));
        assert_eq!(dt.nearest_at(0, 0), Some((2, 1)));
    }

    proptest! {
        #[test]
        fn matches_brute_force_and_nearest_is_at_that_distance(mask in mask_strategy()) {
            let dt = distance_transform(&mask);
            for y in 0..mask.height() {
                for x in 0..mask.width() {
                    let expected = brute_force_squared(&mask, x, y);
                    prop_assert_eq!(dt.squared_distance_at(x, y), expected, "at ({}, {})", x, y);
                    match (expected, dt.nearest_at(x, y)) {
                        (Some(d2), Some((fx, fy))) => {
                            prop_assert!(*mask.at(fx, fy), "nearest ({}, {}) is not a feature", fx, fy);
                            prop_assert_eq!(dt.distance_at(x, y), (d2 as f64).sqrt() as f32);
                        }
                        (None, None) => prop_assert!(dt.distance_at(x, y).is_infinite()),
                        (e, n) => prop_assert!(false, "expected {:?}, nearest {:?}", e, n),
                    }
                }
            }
        }

        #[test]
        fn bounded_queries_answer_as_the_transform_ties_included(
            mask in mask_strategy(), radius in 0usize..6,
        ) {
            let dt = distance_transform(&mask);
            let mut near = NearestWithin::new();
            near.compute_into(&mask);
            let r2 = (radius * radius) as u64;
            for y in 0..mask.height() {
                for x in 0..mask.width() {
                    let expected = dt
                        .nearest_at(x, y)
                        .filter(|&f| squared_distance((x, y), f) <= r2);
                    let got = near.nearest_within(x, y, radius);
                    prop_assert_eq!(got, expected, "at ({}, {})", x, y);
                }
            }
            prop_assert_eq!(near.nearest_within(mask.width(), 0, radius), None);
        }

        #[test]
        fn envelope_solves_the_1d_problem(
            f in prop::collection::vec(prop::option::weighted(0.4, prop_oneof![0u32..50, 0..NO_SITE]), 1..30),
        ) {
            let samples: Vec<u32> = f.iter().map(|v| v.unwrap_or(NO_SITE)).collect();
            let mut argmin = vec![0; samples.len()];
            Envelope1d::new().solve(&samples, &mut argmin);
            for (q, &p) in argmin.iter().enumerate() {
                let value = |p: usize| (samples[p] != NO_SITE).then(|| q.abs_diff(p).pow(2) as u64 + u64::from(samples[p]));
                match (0..samples.len()).filter_map(value).min() {
                    None => prop_assert_eq!(p, NO_FEATURE),
                    Some(best) => prop_assert_eq!(value(p as usize), Some(best)),
                }
            }
        }
    }
}
