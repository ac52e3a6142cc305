//! Deterministic random streams.
//!
//! Every random draw in artrack (sensor noise, detector noise, particle filters, sampled
//! initialisations, property-test fixtures that are not proptest's own) comes from a
//! [`Stream`] derived from a user seed and a *name*. Deriving by name instead of sharing one
//! generator is what makes results independent of the thread count and of the order in which
//! runs are scheduled: the noise of camera 1 in frame 7 of scenario `grasp_box` with seed 3 is
//! the same bytes whether it is drawn first, last, or on another thread.
//!
//! This room only knows about random numbers; it must not know about scenes or trackers.

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// A named, seeded random stream (ChaCha8).
#[derive(Clone, Debug)]
pub struct Stream {
    rng: ChaCha8Rng,
    /// A spare standard normal from the last Box-Muller pair.
    spare_normal: Option<f64>,
}

/// FNV-1a 64-bit hash: stable across platforms and Rust versions (unlike `DefaultHasher`).
fn fnv1a(bytes: &[u8], mut hash: u64) -> u64 {
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// SplitMix64 finaliser, to spread the hash over all 64 bits.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Stream {
    /// The stream named `name` under the user seed `seed`.
    pub fn new(seed: u64, name: &str) -> Self {
        let mut key = [0u8; 32];
        let h0 = fnv1a(name.as_bytes(), 0xcbf2_9ce4_8422_2325 ^ mix(seed));
        for (i, chunk) in key.chunks_exact_mut(8).enumerate() {
            let word = mix(h0 ^ mix(seed.wrapping_add(i as u64 + 1)));
            chunk.copy_from_slice(&word.to_le_bytes());
        }
        Self {
            rng: ChaCha8Rng::from_seed(key),
            spare_normal: None,
        }
    }

    /// A child stream, named relative to this one's seed material: `child("frame/7")`.
    ///
    /// The child depends only on how this stream was constructed (seed and name, or its own
    /// parent and name) and on `name`, never on how many values were drawn from this stream
    /// before; drawing from the child does not advance the parent.
    pub fn child(&self, name: &str) -> Self {
        let mut fresh_parent = ChaCha8Rng::from_seed(self.rng.get_seed());
        Self::new(fresh_parent.next_u64(), name)
    }

    /// A uniform 64-bit integer.
    pub fn next_u64(&mut self) -> u64 {
        self.rng.next_u64()
    }

    /// Fills `dest` with uniform random bytes, far faster per byte than [`Self::next_u64`]
    /// (no per-word call): for samplers that draw many variates at a time. The bytes are
    /// those of the next `dest.len() / 8` words of `next_u64`, little-endian.
    pub fn fill_bytes(&mut self, dest: &mut [u8]) {
        self.rng.fill_bytes(dest);
    }

    /// Uniform in [0, 1) with 53 bits of precision.
    pub fn uniform(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform index in 0..n (n > 0), without modulo bias worth noticing (Lemire's method).
    pub fn index(&mut self, n: usize) -> usize {
        assert!(n > 0, "Stream::index needs a non-empty range");
        let wide = u128::from(self.rng.next_u64()) * (n as u128);
        (wide >> 64) as usize
    }

    /// True with probability `p`.
    pub fn bernoulli(&mut self, p: f64) -> bool {
        self.uniform() < p
    }

    /// A standard normal draw (Box-Muller, both values used).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        let u1 = loop {
            let u = self.uniform();
            if u > f64::MIN_POSITIVE {
                break u;
            }
        };
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare_normal = Some(r * s);
        r * c
    }

    /// A normal draw with mean `mean` and standard deviation `sigma`.
    pub fn gaussian(&mut self, mean: f64, sigma: f64) -> f64 {
        mean + sigma * self.normal()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_name_same_numbers() {
        let mut a = Stream::new(7, "x");
        let mut b = Stream::new(7, "x");
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
    }

    #[test]
    fn names_and_seeds_separate_streams() {
        let a = Stream::new(7, "x").next_u64();
        assert_ne!(a, Stream::new(7, "y").next_u64());
        assert_ne!(a, Stream::new(8, "x").next_u64());
    }

    #[test]
    fn child_does_not_advance_parent() {
        let parent = Stream::new(1, "p");
        let mut copy = parent.clone();
        let _ = parent.child("c").next_u64();
        let mut parent = parent;
        assert_eq!(parent.next_u64(), copy.next_u64());
    }

    #[test]
    fn child_does_not_depend_on_parent_draws() {
        let fresh = Stream::new(1, "p");
        let mut drawn = fresh.clone();
        for _ in 0..5 {
            let _ = drawn.next_u64();
        }
        let _ = drawn.normal();
        let first = |s: &Stream, name| {
            let mut c = s.child(name);
            [c.next_u64(), c.next_u64()]
        };
        assert_eq!(first(&fresh, "c"), first(&drawn, "c"));
        assert_ne!(first(&fresh, "c"), first(&fresh, "d"));
        assert_ne!(first(&fresh, "c"), first(&Stream::new(2, "p"), "c"));
        assert_eq!(
            first(&fresh.child("a"), "b"),
            first(&drawn.child("a"), "b"),
            "grandchildren too"
        );
    }

    #[test]
    fn fill_bytes_continues_the_word_sequence() {
        let mut words = Stream::new(4, "fill");
        let mut bytes = words.clone();
        // Odd offsets into the generator's blocks, and lengths across block boundaries.
        for len in [8usize, 24, 256, 520, 8] {
            let mut buf = vec![0u8; len];
            bytes.fill_bytes(&mut buf);
            for chunk in buf.chunks_exact(8) {
                let expected = words.next_u64().to_le_bytes();
                assert_eq!(chunk, expected.as_slice());
            }
        }
        assert_eq!(words.next_u64(), bytes.next_u64());
    }

    #[test]
    fn normal_moments() {
        let mut s = Stream::new(42, "normal");
        let n = 200_000;
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let z = s.normal();
            sum += z;
            sum2 += z * z;
        }
        let mean = sum / n as f64;
        let var = sum2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "var {var}");
    }

    #[test]
    fn uniform_range_and_index() {
        let mut s = Stream::new(3, "u");
        let mut counts = [0usize; 5];
        for _ in 0..50_000 {
            let u = s.uniform();
            assert!((0.0..1.0).contains(&u));
            counts[s.index(5)] += 1;
        }
        for c in counts {
            assert!((9_000..11_000).contains(&c), "{counts:?}");
        }
    }
}
