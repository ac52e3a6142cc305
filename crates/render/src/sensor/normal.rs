//! Fast, exact standard normal variates from a `seeded::Stream`: the ziggurat method of
//! Marsaglia and Tsang (2000, "The ziggurat method for generating random variables",
//! J. Statistical Software 5(8)) with 256 layers.
//!
//! The sensor models draw one to three normals per pixel, about a million per 640 x 480
//! frame; `Stream::normal` (Box-Muller: a logarithm, a square root, a sine and a cosine per
//! pair) cost more than rendering the frame. The ziggurat covers the (unnormalised) density
//! `f(x) = exp(-x^2 / 2)` of |z| with 256 horizontal layers of equal area `v`. Most draws
//! (98.5 %) land in the rectangle of a layer that lies wholly under the curve and cost one
//! 32-bit random word, a table look-up, a multiply and a compare; the rest test the wedge
//! between the rectangle and the curve (one `exp`) or, in the base layer, sample the tail
//! beyond `r = 3.654` exactly (Marsaglia's 1964 exponential rejection). The result is the
//! normal distribution itself, not an approximation of it: only the 23-bit resolution of the
//! position inside a layer (steps of at most 4.7e-7), the 53-bit uniforms of the tail and the
//! final rounding to `f32` (relative 6e-8) are finite.
//!
//! A 32-bit word is split into 8 bits of layer index and a 24-bit signed position (sign and
//! 23 bits of magnitude), so the layer and the position are independent (unlike the original
//! code, which reused the index bits; see Doornik 2005, "An improved ziggurat method to
//! generate normal random samples"). Words are the stream's bytes read as little-endian
//! `u32`s, fetched in blocks with `Stream::fill_bytes` so that no call is made per variate
//! (written straight into the output slice, which is then transformed in place).
//! [`NormalSampler::fill_standard`] draws a whole slice at a time (the fastest way);
//! [`NormalSampler::standard`] hands out the values of such a slice one by one.
//!
//! Everything is deterministic: a sampler's values depend only on its stream and on the
//! sequence of calls made to it.

use seeded::Stream;
use std::sync::OnceLock;

/// Number of layers (a power of two: the layer index is a bit field).
const LAYERS: usize = 256;
/// Right edge of the base layer's rectangle: where the tail starts.
const TAIL_START: f64 = 3.654_152_885_361_009;
/// Area of every layer (the base layer's is its rectangle plus the tail beyond `TAIL_START`).
const LAYER_AREA: f64 = 4.928_673_233_99e-3;
/// The signed position is an odd integer in (-2^24, 2^24).
const ODD_RANGE: f64 = (1u32 << 24) as f64;
/// 2^-53, the spacing of the 53-bit uniforms.
const UNIT_53: f64 = 1.0 / (1u64 << 53) as f64;
/// 2^-32, the spacing of the 32-bit uniforms.
const UNIT_32: f64 = 1.0 / (1u64 << 32) as f64;
/// Variates drawn per block (the stream fills `4 * BLOCK` bytes at a time).
const BLOCK: usize = 128;

/// The ziggurat's layer tables, built once per process.
struct Ziggurat {
    /// Outer edge `x[j]` of layer j per unit of the signed odd position: `x[j] / 2^24`.
    scale: [f64; LAYERS],
    /// `scale` rounded to `f32`, for the fast path (which returns `f32`).
    scale_f32: [f32; LAYERS],
    /// An even bound: odd positions of smaller magnitude fall inside layer j's inner
    /// rectangle (`|x| < x[j + 1]`), which lies wholly under the curve. Even, so that no odd
    /// position equals it (see [`inside_inner_rectangle`]).
    inner_bound: [u32; LAYERS],
    /// Layer edges `x[0..=LAYERS]`, from the base (`x[0] = v / f(r)`, the width of a
    /// rectangle of the base layer's area; `x[1] = r`) to the top (`x[LAYERS] = 0`).
    edge: [f64; LAYERS + 1],
    /// `f(x[j])`: the bottom of layer j (and the top of layer j - 1).
    density: [f64; LAYERS + 1],
}

fn density(x: f64) -> f64 {
    (-0.5 * x * x).exp()
}

impl Ziggurat {
    fn build() -> Self {
        let mut edge = [0.0; LAYERS + 1];
        edge[0] = LAYER_AREA / density(TAIL_START);
        edge[1] = TAIL_START;
        // Layer j spans heights f(x[j])..f(x[j+1]) with area x[j] (f(x[j+1]) - f(x[j])) = v.
        for j in 1..LAYERS - 1 {
            edge[j + 1] = (-2.0 * (LAYER_AREA / edge[j] + density(edge[j])).ln()).sqrt();
        }
        edge[LAYERS] = 0.0;
        let scale: [f64; LAYERS] = std::array::from_fn(|j| edge[j] / ODD_RANGE);
        let scale_f32 = scale.map(|s| s as f32);
        // Rounding down (to an even number) keeps the fast test conservative:
        // |odd| < bound <= x[j + 1] / scale[j].
        let inner_bound = std::array::from_fn(|j| (edge[j + 1] / edge[j] * ODD_RANGE) as u32 & !1);
        let density = edge.map(density);
        Self {
            scale,
            scale_f32,
            inner_bound,
            edge,
            density,
        }
    }

    /// The process-wide tables.
    fn get() -> &'static Self {
        static TABLES: OnceLock<Ziggurat> = OnceLock::new();
        TABLES.get_or_init(Self::build)
    }
}

/// A random word as a layer index (its low 8 bits) and a signed position: the top 24 bits
/// as a two's-complement value s, mapped to the odd integer `2 s + 1` in (-2^24, 2^24). The
/// odd integers are symmetric about 0 (as many of each sign), so `odd * x[j] / 2^24` is
/// uniform on (-x[j], x[j]) at 2^23 points per side.
#[inline(always)]
fn split_word(word: u32) -> (usize, i32) {
    let layer = (word as usize) & (LAYERS - 1);
    // Arithmetic shift by 7 gives 2 s + bit 7; the | 1 replaces that bit.
    let odd = ((word as i32) >> 7) | 1;
    (layer, odd)
}

/// `|odd| < bound` for an odd `odd` and an even `bound` in one unsigned compare: `odd + bound`
/// lies in (0, 2 bound) exactly then (it is never 0, and wraps above 2^31 when negative).
#[inline(always)]
fn inside_inner_rectangle(odd: i32, bound: u32) -> bool {
    (odd as u32).wrapping_add(bound) < bound.wrapping_mul(2)
}

/// Standard normal (and uniform) variates drawn from a [`Stream`] (see the module docs).
#[derive(Clone)]
pub struct NormalSampler {
    stream: Stream,
    tables: &'static Ziggurat,
    /// Spare random words (for uniforms and the rejection cases), used from `next_word`.
    words: [u32; BLOCK],
    next_word: usize,
    /// Normals for [`Self::standard`], used from `next_normal`.
    normals: [f32; BLOCK],
    next_normal: usize,
}

impl std::fmt::Debug for NormalSampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NormalSampler")
            .field("stream", &self.stream)
            .field("next_word", &self.next_word)
            .field("next_normal", &self.next_normal)
            .finish_non_exhaustive()
    }
}

impl NormalSampler {
    /// A sampler drawing from `stream`.
    pub fn new(stream: Stream) -> Self {
        Self {
            stream,
            tables: Ziggurat::get(),
            words: [0; BLOCK],
            next_word: BLOCK,
            normals: [0.0; BLOCK],
            next_normal: BLOCK,
        }
    }

    /// A uniform 32-bit word.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        if self.next_word == BLOCK {
            self.stream
                .fill_bytes(bytemuck::cast_slice_mut(&mut self.words));
            self.next_word = 0;
        }
        let word = u32::from_le(self.words[self.next_word]);
        self.next_word += 1;
        word
    }

    /// Uniform in (0, 1) with 32 bits of resolution (never exactly 0 or 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (f64::from(self.next_u32()) + 0.5) * UNIT_32
    }

    /// True with probability `p` (to 2^-32).
    #[inline]
    pub fn bernoulli(&mut self, p: f64) -> bool {
        self.uniform() < p
    }

    /// A normal draw with mean `mean` and standard deviation `sigma`.
    #[inline]
    pub fn gaussian(&mut self, mean: f64, sigma: f64) -> f64 {
        mean + sigma * self.standard()
    }

    /// A standard normal draw (from a block of [`Self::fill_standard`], refilled as needed).
    #[inline]
    pub fn standard(&mut self) -> f64 {
        if self.next_normal == BLOCK {
            let mut normals = [0.0; BLOCK];
            self.fill_standard(&mut normals);
            self.normals = normals;
            self.next_normal = 0;
        }
        let z = self.normals[self.next_normal];
        self.next_normal += 1;
        f64::from(z)
    }

    /// Fills `out` with independent standard normal draws. Each value takes one word straight
    /// from the stream (written into `out` itself, then turned into the normal in place); the
    /// rare rejections take further words from the spare words.
    pub fn fill_standard(&mut self, out: &mut [f32]) {
        let t: &'static Ziggurat = self.tables;
        self.stream.fill_bytes(bytemuck::cast_slice_mut(out));
        for z in out.iter_mut() {
            // Little-endian words whatever the platform, so that the values are the same.
            let word = u32::from_le(z.to_bits());
            let (layer, odd) = split_word(word);
            *z = if inside_inner_rectangle(odd, t.inner_bound[layer]) {
                odd as f32 * t.scale_f32[layer]
            } else {
                self.outside_inner_rectangle(word) as f32
            };
        }
    }

    /// The rare cases: a point outside a layer's inner rectangle (wedge or tail), and the
    /// retries after a rejection.
    #[cold]
    #[inline(never)]
    fn outside_inner_rectangle(&mut self, mut word: u32) -> f64 {
        let t: &'static Ziggurat = self.tables;
        loop {
            let (layer, odd) = split_word(word);
            let x = f64::from(odd) * t.scale[layer];
            if x.abs() < t.edge[layer + 1] {
                return x;
            }
            if layer == 0 {
                return self.tail().copysign(x);
            }
            let height =
                t.density[layer] + self.uniform() * (t.density[layer + 1] - t.density[layer]);
            if height < density(x) {
                return x;
            }
            word = self.next_u32();
        }
    }

    /// |z| conditioned on |z| > r (Marsaglia 1964): with a = -ln(U1) / r and b = -ln(U2),
    /// accept r + a when 2 b > a^2.
    fn tail(&mut self) -> f64 {
        loop {
            let a = -self.open_uniform_53().ln() / TAIL_START;
            let b = -self.open_uniform_53().ln();
            if 2.0 * b > a * a {
                return TAIL_START + a;
            }
        }
    }

    /// Uniform in (0, 1] with 53 bits (never 0, so that its logarithm is finite).
    fn open_uniform_53(&mut self) -> f64 {
        let bits = (u64::from(self.next_u32()) << 32) | u64::from(self.next_u32());
        ((bits >> 11) + 1) as f64 * UNIT_53
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// P(z > x) of the standard normal, by Simpson's rule on [x, x + 12] (the rest is below
    /// 1e-32).
    fn normal_upper_tail(x: f64) -> f64 {
        let (end, steps) = (x + 12.0, 20_000);
        let h = (end - x) / steps as f64;
        let pdf = |t: f64| (-0.5 * t * t).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let mut sum = pdf(x) + pdf(end);
        for i in 1..steps {
            sum += pdf(x + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        sum * h / 3.0
    }

    #[test]
    fn layers_have_equal_area_and_close_at_the_top() {
        let t = Ziggurat::get();
        for j in 1..LAYERS {
            let area = t.edge[j] * (t.density[j + 1] - t.density[j]);
            assert!(
                (area / LAYER_AREA - 1.0).abs() < 1e-6,
                "layer {j}: area {area}"
            );
        }
        // The base layer: rectangle under f(r) plus the tail beyond r.
        let tail = normal_upper_tail(TAIL_START) * (2.0 * std::f64::consts::PI).sqrt();
        let base = TAIL_START * density(TAIL_START) + tail;
        assert!((base / LAYER_AREA - 1.0).abs() < 1e-6, "base {base}");
        assert_eq!(t.edge[LAYERS], 0.0);
        assert!(t.edge.windows(2).all(|w| w[0] > w[1]));
    }

    #[test]
    fn the_fast_test_accepts_only_points_inside_the_inner_rectangle() {
        let t = Ziggurat::get();
        for layer in 0..LAYERS {
            let bound = t.inner_bound[layer];
            assert_eq!(bound % 2, 0);
            if bound > 0 {
                // The largest odd magnitude below the bound is inside ...
                let x = f64::from(bound - 1) * t.scale[layer];
                assert!(x < t.edge[layer + 1], "layer {layer}");
                // ... and the bound is nearly tight: few points take the slow path needlessly.
                assert!(f64::from(bound + 2) * t.scale[layer] >= t.edge[layer + 1]);
            }
        }
    }

    #[test]
    fn moments_and_tail_probabilities_match_the_standard_normal() {
        let mut s = NormalSampler::new(Stream::new(11, "ziggurat/moments"));
        let n = 2_000_000usize;
        let thresholds = [1.0, 2.0, 3.0, TAIL_START, 4.0, 4.5];
        let mut beyond = [0usize; 6];
        let mut negative = 0usize;
        let (mut m1, mut m2, mut m3, mut m4) = (0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let z = s.standard();
            m1 += z;
            m2 += z * z;
            m3 += z * z * z;
            m4 += z * z * z * z;
            negative += usize::from(z < 0.0);
            for (count, &t) in beyond.iter_mut().zip(&thresholds) {
                *count += usize::from(z.abs() > t);
            }
        }
        let nf = n as f64;
        let (mean, var) = (m1 / nf, m2 / nf - (m1 / nf).powi(2));
        // Standard errors: mean 1/sqrt(n), variance sqrt(2/n), skew sqrt(15/n), kurtosis
        // sqrt(96/n); allow 5 of them.
        let se = |k: f64| 5.0 * (k / nf).sqrt();
        assert!(mean.abs() < se(1.0), "mean {mean}");
        assert!((var - 1.0).abs() < se(2.0), "variance {var}");
        assert!((m3 / nf).abs() < se(15.0), "third moment {}", m3 / nf);
        assert!(
            (m4 / nf - 3.0).abs() < se(96.0),
            "fourth moment {}",
            m4 / nf
        );
        assert!(
            (negative as f64 / nf - 0.5).abs() < 5.0 * (0.25 / nf).sqrt(),
            "{negative} negative"
        );
        for (&count, &t) in beyond.iter().zip(&thresholds) {
            let p = 2.0 * normal_upper_tail(t);
            let expected = p * nf;
            let sd = (nf * p * (1.0 - p)).sqrt();
            assert!(
                (count as f64 - expected).abs() < 5.0 * sd,
                "P(|z| > {t}): {count} draws, expected {expected:.1} +- {sd:.1}"
            );
        }
    }

    #[test]
    fn the_distribution_function_matches_at_many_points() {
        // Kolmogorov-Smirnov style: the empirical CDF at a grid of points stays within
        // 5 binomial standard errors of the exact one.
        let mut s = NormalSampler::new(Stream::new(5, "ziggurat/cdf"));
        let n = 1_000_000usize;
        let grid: Vec<f64> = (-16..=16).map(|k| f64::from(k) * 0.25).collect();
        let mut below = vec![0usize; grid.len()];
        for _ in 0..n {
            let z = s.standard();
            for (count, &g) in below.iter_mut().zip(&grid) {
                *count += usize::from(z < g);
            }
        }
        for (&count, &g) in below.iter().zip(&grid) {
            let p = if g < 0.0 {
                normal_upper_tail(-g)
            } else {
                1.0 - normal_upper_tail(g)
            };
            let sd = (n as f64 * p * (1.0 - p)).sqrt();
            assert!(
                (count as f64 - p * n as f64).abs() < 5.0 * sd.max(1.0),
                "P(z < {g}): {count} vs {:.1}",
                p * n as f64
            );
        }
    }

    #[test]
    fn uniforms_are_open_and_bernoulli_follows_p() {
        let mut s = NormalSampler::new(Stream::new(3, "ziggurat/uniform"));
        let n = 200_000;
        let mut hits = 0;
        for _ in 0..n {
            let u = s.uniform();
            assert!(u > 0.0 && u < 1.0);
            hits += usize::from(s.bernoulli(0.3));
        }
        let sd = (n as f64 * 0.3 * 0.7).sqrt();
        assert!((hits as f64 - 0.3 * n as f64).abs() < 5.0 * sd, "{hits}");
    }

    proptest::proptest! {
        /// The one-compare range test is |odd| < bound for every odd position and even bound.
        #[test]
        fn the_unsigned_range_test_is_a_magnitude_test(
            s in -(1i32 << 23)..(1i32 << 23),
            half_bound in 0u32..=(1u32 << 23),
        ) {
            let (odd, bound) = (2 * s + 1, 2 * half_bound);
            proptest::prop_assert_eq!(
                inside_inner_rectangle(odd, bound),
                odd.unsigned_abs() < bound
            );
        }

        /// Every word maps to a layer and an odd position in (-2^24, 2^24).
        #[test]
        fn words_split_into_a_layer_and_an_odd_position(word in proptest::num::u32::ANY) {
            let (layer, odd) = split_word(word);
            proptest::prop_assert!(layer < LAYERS && odd % 2 != 0);
            proptest::prop_assert!(odd.unsigned_abs() < 1 << 24);
            proptest::prop_assert_eq!(layer, (word & 0xff) as usize);
        }
    }

    #[test]
    fn same_stream_same_values() {
        let mut a = NormalSampler::new(Stream::new(9, "ziggurat/same"));
        let mut b = NormalSampler::new(Stream::new(9, "ziggurat/same"));
        for _ in 0..10_000 {
            assert_eq!(a.standard().to_bits(), b.standard().to_bits());
        }
    }
}
