//! The core's random number generator.
//!
//! One generator type, [`Rng`], wraps xoshiro128++ (Blackman & Vigna 2018)
//! from `rand_xoshiro`. The 32-bit variant was chosen because every draw
//! the core makes needs at most 32 bits (an `f32` mantissa, an index), and
//! on the 32-bit Cortex-M4F it runs on 32-bit registers only; its 128-bit
//! state (16 bytes) and 2^128 − 1 period are ample for training runs.
//! A `u64` seed is expanded with SplitMix64, as `rand_xoshiro` does.
//!
//! Every distribution here is computed from the integer stream with fixed
//! arithmetic and `libm`, so that a seed gives the same bits on every target.

use rand_core::{Rng as _, SeedableRng};
use rand_xoshiro::Xoshiro128PlusPlus;

/// A seeded generator: uniform, normal and integer draws.
///
/// ```
/// use rlcore::Rng;
/// let mut a = Rng::new(42);
/// let mut b = Rng::new(42);
/// assert_eq!(a.uniform().to_bits(), b.uniform().to_bits());
/// let k = a.below(6);
/// assert!(k < 6);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Rng {
    inner: Xoshiro128PlusPlus,
    /// The second value of the last Box–Muller pair, if not yet used.
    spare_normal: Option<f32>,
}

/// Bytes of [`Rng::state`].
pub const RNG_STATE_BYTES: usize = 21;

/// Every draw of [`Rng::normal`] is smaller in magnitude: the uniform
/// draws have 24 bits, so the Box–Muller radius is at most
/// `√(−2 ln 2⁻²⁴) ≈ 5.77`. A saved generator whose pending normal is not
/// is refused.
pub(crate) const NORMAL_BOUND: f32 = 6.0;

impl Rng {
    /// A generator seeded from `seed` (SplitMix64 expansion).
    pub fn new(seed: u64) -> Self {
        Self {
            inner: Xoshiro128PlusPlus::seed_from_u64(seed),
            spare_normal: None,
        }
    }

    /// The next 32 random bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        self.inner.next_u32()
    }

    /// The next 64 random bits (two 32-bit draws, low word first).
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.inner.next_u64()
    }

    /// Uniform in `[0, 1)`: the top 24 bits of a draw times 2⁻²⁴, so every
    /// value is an exact multiple of 2⁻²⁴.
    #[inline]
    pub fn uniform(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Uniform in `[low, high)` (requires `low < high` and `high − low`
    /// finite: with an infinite width every draw is rejected).
    ///
    /// `low + (high − low)·u` can round up to `high`; such draws are
    /// rejected and drawn again, which keeps the interval half-open.
    #[inline]
    pub fn uniform_in(&mut self, low: f32, high: f32) -> f32 {
        loop {
            let x = low + (high - low) * self.uniform();
            if x < high || low >= high {
                return x;
            }
        }
    }

    /// Uniform integer in `[0, n)` without bias (Lemire 2019, "Fast Random
    /// Integer Generation in an Interval"). Returns 0 when `n` is 0.
    #[inline]
    pub fn below(&mut self, n: u32) -> u32 {
        if n == 0 {
            return 0;
        }
        let mut m = u64::from(self.next_u32()) * u64::from(n);
        let mut low = m as u32;
        if low < n {
            let threshold = n.wrapping_neg() % n;
            while low < threshold {
                m = u64::from(self.next_u32()) * u64::from(n);
                low = m as u32;
            }
        }
        (m >> 32) as u32
    }

    /// Uniform index in `[0, n)` for `n` up to `u32::MAX`.
    #[inline]
    pub fn index(&mut self, n: usize) -> usize {
        self.below(u32::try_from(n).unwrap_or(u32::MAX)) as usize
    }

    /// `true` with probability `p`.
    #[inline]
    pub fn bernoulli(&mut self, p: f32) -> bool {
        self.uniform() < p
    }

    /// Standard normal, by the Box–Muller transform (Box & Muller 1958);
    /// the second value of each pair is kept for the next call. Always
    /// below 6 in magnitude (the uniform draws have 24 bits, so the radius
    /// is at most `√(−2 ln 2⁻²⁴) ≈ 5.77`).
    pub fn normal(&mut self) -> f32 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        // u1 in (0, 1] so that the logarithm is finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let radius = crate::linalg::simd::sqrtf(-2.0 * libm::logf(u1));
        let (sin, cos) = libm::sincosf(core::f32::consts::TAU * u2);
        self.spare_normal = Some(radius * sin);
        radius * cos
    }

    /// Normal with the given mean and standard deviation.
    #[inline]
    pub fn normal_with(&mut self, mean: f32, std_dev: f32) -> f32 {
        mean + std_dev * self.normal()
    }

    /// The whole state as bytes (generator words, then the pending normal),
    /// so that a saved agent resumes the same stream.
    pub fn state(&self) -> [u8; RNG_STATE_BYTES] {
        let mut out = [0u8; RNG_STATE_BYTES];
        out[..16].copy_from_slice(&self.inner.state());
        if let Some(z) = self.spare_normal {
            out[16] = 1;
            out[17..].copy_from_slice(&z.to_le_bytes());
        }
        out
    }

    /// Rebuilds a generator from [`Rng::state`]; `None` if the bytes are
    /// not a state (an all-zero generator or a bad flag byte).
    pub fn from_state(bytes: &[u8; RNG_STATE_BYTES]) -> Option<Self> {
        let mut words = [0u8; 16];
        words.copy_from_slice(&bytes[..16]);
        if words.iter().all(|&b| b == 0) {
            return None;
        }
        let spare_normal = match bytes[16] {
            0 => None,
            1 => {
                let mut z = [0u8; 4];
                z.copy_from_slice(&bytes[17..]);
                let z = f32::from_le_bytes(z);
                // No draw of `normal` is as large (see NORMAL_BOUND).
                if !(z.is_finite() && z.abs() < NORMAL_BOUND) {
                    return None;
                }
                Some(z)
            }
            _ => return None,
        };
        Some(Self {
            inner: Xoshiro128PlusPlus::from_seed(words),
            spare_normal,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first outputs of xoshiro128++ for seed 0 through SplitMix64,
    /// computed independently in the test from the published algorithms
    /// (Vigna's splitmix64.c and xoshiro128plusplus.c).
    #[test]
    fn matches_reference_algorithm() {
        fn splitmix64(x: &mut u64) -> u64 {
            *x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = *x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
        for seed in [0u64, 1, 42, u64::MAX] {
            let mut sm = seed;
            let a = splitmix64(&mut sm);
            let b = splitmix64(&mut sm);
            let mut s = [a as u32, (a >> 32) as u32, b as u32, (b >> 32) as u32];
            let mut rng = Rng::new(seed);
            for _ in 0..100 {
                let expected = s[0].wrapping_add(s[3]).rotate_left(7).wrapping_add(s[0]);
                let t = s[1] << 9;
                s[2] ^= s[0];
                s[3] ^= s[1];
                s[1] ^= s[2];
                s[0] ^= s[3];
                s[2] ^= t;
                s[3] = s[3].rotate_left(11);
                assert_eq!(rng.next_u32(), expected, "seed {seed}");
            }
        }
    }

    /// Literal first draws for seed 42, so that a change of algorithm,
    /// seeding or conversion is caught even if the reimplementation above
    /// changed with it.
    #[test]
    fn reference_vector_seed_42() {
        let mut rng = Rng::new(42);
        let words: [u32; 4] = core::array::from_fn(|_| rng.next_u32());
        assert_eq!(words, REFERENCE_WORDS_42);
        let mut rng = Rng::new(42);
        let u: [u32; 3] = core::array::from_fn(|_| rng.uniform().to_bits());
        assert_eq!(u, REFERENCE_UNIFORM_BITS_42);
    }

    // Printed by this crate at the commit that introduced the generator and
    // checked against `matches_reference_algorithm`.
    const REFERENCE_WORDS_42: [u32; 4] = [2643743425, 1762251840, 1632151183, 1417845339];
    const REFERENCE_UNIFORM_BITS_42: [u32; 3] = [1058903122, 1053954984, 1052938572];

    #[test]
    fn same_seed_same_bits_and_state_round_trip() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        for _ in 0..1000 {
            assert_eq!(a.normal().to_bits(), b.normal().to_bits());
            assert_eq!(a.below(10), b.below(10));
        }
        let _ = a.normal(); // leaves a spare normal pending
        let mut c = Rng::from_state(&a.state()).unwrap();
        for _ in 0..100 {
            assert_eq!(a.normal().to_bits(), c.normal().to_bits());
        }
        assert!(Rng::from_state(&[0u8; RNG_STATE_BYTES]).is_none());
        let mut bad = a.state();
        bad[16] = 7;
        assert!(Rng::from_state(&bad).is_none());
        // A pending normal no draw can give (at least 6, or not finite).
        for z in [6.0f32, -1e30, f32::NAN, f32::INFINITY] {
            let mut bad = a.state();
            bad[16] = 1;
            bad[17..].copy_from_slice(&z.to_le_bytes());
            assert!(Rng::from_state(&bad).is_none(), "{z}");
        }
    }

    /// The bound a saved pending normal is checked against holds for the
    /// draws themselves, at the extreme of the 24-bit uniforms.
    #[test]
    fn normal_draws_are_within_the_bound() {
        let radius = crate::linalg::simd::sqrtf(-2.0 * libm::logf(1.0 / 16_777_216.0));
        assert!(radius < NORMAL_BOUND, "{radius}");
        let mut rng = Rng::new(11);
        for _ in 0..100_000 {
            assert!(rng.normal().abs() < NORMAL_BOUND);
        }
    }

    #[test]
    fn uniform_ranges() {
        let mut rng = Rng::new(3);
        for _ in 0..10_000 {
            let u = rng.uniform();
            assert!((0.0..1.0).contains(&u));
            let x = rng.uniform_in(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&x));
        }
        // Rounding up to `high` is rejected: a range one ulp wide.
        let lo = 1.0f32;
        let hi = f32::from_bits(lo.to_bits() + 1);
        for _ in 0..1000 {
            assert_eq!(rng.uniform_in(lo, hi), lo);
        }
    }

    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn below_is_unbiased() {
        // 7 does not divide 2^32: a biased `(x * n) >> 32` without rejection
        // would still pass a loose test, so check counts with a chi-square
        // bound over 70,000 draws (p ≈ 1e-4 for 6 degrees of freedom: 27.9).
        let mut rng = Rng::new(11);
        let mut counts = [0u32; 7];
        for _ in 0..70_000 {
            counts[rng.below(7) as usize] += 1;
        }
        let chi2: f64 = counts
            .iter()
            .map(|&c| (f64::from(c) - 10_000.0).powi(2) / 10_000.0)
            .sum();
        assert!(chi2 < 27.9, "chi2 {chi2}, counts {counts:?}");
        assert_eq!(rng.below(1), 0);
        assert_eq!(rng.below(0), 0);
    }

    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn normal_moments() {
        let mut rng = Rng::new(5);
        let n = 200_000;
        let (mut s1, mut s2, mut s4) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..n {
            let z = f64::from(rng.normal());
            s1 += z;
            s2 += z * z;
            s4 += z * z * z * z;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        let kurt = s4 / n as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.02, "var {var}");
        assert!((kurt - 3.0).abs() < 0.1, "fourth moment {kurt}");
    }
}
