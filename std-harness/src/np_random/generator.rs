//! numpy's `Generator` methods that Gymnasium's environments call.
//!
//! `uniform` and `random` follow `random_uniform` / `next_double` in
//! `numpy/random/src/distributions/distributions.c`; `integers` follows
//! `_bounded_integers.pyx` and `random_bounded_uint64_fill`, which uses
//! D. Lemire's multiply-and-reject method ("Fast Random Integer Generation
//! in an Interval", ACM TOMACS 2019) on 32-bit draws whenever the range fits
//! in 32 bits.

use super::{Pcg64, SeedSequence};
use crate::envs::RandomSource;

/// `np.random.default_rng(seed)`: PCG64 seeded through a `SeedSequence`, with
/// the `Generator` methods Gymnasium uses.
///
/// `NumpyGenerator::new(seed)` is the generator that Gymnasium's
/// `env.reset(seed=seed)` installs as `env.np_random`, so an environment
/// reset from it lands in Gymnasium's initial state.
///
/// ```
/// use rlcore_harness::np_random::NumpyGenerator;
/// let mut rng = NumpyGenerator::new(0);
/// // np.random.default_rng(0).random()
/// assert_eq!(rng.random(), 0.6369616873214543);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NumpyGenerator {
    bits: Pcg64,
}

impl NumpyGenerator {
    /// `np.random.default_rng(seed)`.
    pub fn new(seed: u64) -> Self {
        Self::from_seed_sequence(&SeedSequence::new(u128::from(seed)))
    }

    /// `Generator(PCG64(seq))`.
    pub fn from_seed_sequence(seq: &SeedSequence) -> Self {
        NumpyGenerator {
            bits: Pcg64::from_seed_sequence(seq),
        }
    }

    /// Its whole state as text, for saving a run part-way (see
    /// [`Pcg64::saved`]).
    pub fn saved(&self) -> String {
        self.bits.saved()
    }

    /// The generator [`NumpyGenerator::saved`] described, if `text` is one.
    pub fn from_saved(text: &str) -> Option<Self> {
        Pcg64::from_saved(text).map(|bits| NumpyGenerator { bits })
    }

    /// The underlying bit generator.
    pub fn bit_generator(&mut self) -> &mut Pcg64 {
        &mut self.bits
    }

    /// `Generator.random()`: one double in `[0, 1)`.
    #[inline]
    pub fn random(&mut self) -> f64 {
        self.bits.next_f64()
    }

    /// `Generator.uniform(low, high)`: `low + (high - low) * random()`, in
    /// that order of operations, which is what makes the draw bit-exact.
    #[inline]
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let range = high - low;
        low + range * self.bits.next_f64()
    }

    /// `Generator.integers(low, high)`: an `int64` in `[low, high)`.
    ///
    /// A range of one value returns `low` without drawing, as numpy does.
    ///
    /// # Panics
    ///
    /// If `low >= high` (numpy raises `ValueError: low >= high`).
    pub fn integers(&mut self, low: i64, high: i64) -> i64 {
        assert!(low < high, "integers: low >= high ({low} >= {high})");
        // numpy works with the inclusive span `high - 1 - low` as unsigned.
        let span = (i128::from(high) - 1 - i128::from(low)) as u64;
        let offset = low as u64;
        offset.wrapping_add(self.bounded_u64(span)) as i64
    }

    /// A value in `[0, span]` (inclusive), as `random_bounded_uint64_fill`
    /// draws it with `use_masked = False`.
    fn bounded_u64(&mut self, span: u64) -> u64 {
        if span == 0 {
            0
        } else if span < u64::from(u32::MAX) {
            u64::from(self.lemire_u32(span as u32))
        } else if span == u64::from(u32::MAX) {
            u64::from(self.bits.next_u32())
        } else if span == u64::MAX {
            self.bits.next_u64()
        } else {
            self.lemire_u64(span)
        }
    }

    /// Lemire's method on 32-bit draws, for `span < 2^32 - 1`.
    fn lemire_u32(&mut self, span: u32) -> u32 {
        let span_excl = span + 1;
        let mut product = u64::from(self.bits.next_u32()) * u64::from(span_excl);
        let mut leftover = product as u32;
        if leftover < span_excl {
            let threshold = (u32::MAX - span) % span_excl;
            while leftover < threshold {
                product = u64::from(self.bits.next_u32()) * u64::from(span_excl);
                leftover = product as u32;
            }
        }
        (product >> 32) as u32
    }

    /// Lemire's method on 64-bit draws, for `2^32 - 1 < span < 2^64 - 1`.
    fn lemire_u64(&mut self, span: u64) -> u64 {
        let span_excl = span + 1;
        let mut product = u128::from(self.bits.next_u64()) * u128::from(span_excl);
        let mut leftover = product as u64;
        if leftover < span_excl {
            let threshold = (u64::MAX - span) % span_excl;
            while leftover < threshold {
                product = u128::from(self.bits.next_u64()) * u128::from(span_excl);
                leftover = product as u64;
            }
        }
        (product >> 64) as u64
    }
}

impl RandomSource for NumpyGenerator {
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        NumpyGenerator::uniform(self, low, high)
    }

    fn integers(&mut self, low: i64, high: i64) -> i64 {
        NumpyGenerator::integers(self, low, high)
    }

    fn random(&mut self) -> f64 {
        NumpyGenerator::random(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Every expected value below was printed by numpy 2.4.6 (pip install
    // numpy, on this machine); the Python expression is next to each.

    #[test]
    fn random_matches_numpy() {
        // g = np.random.default_rng(0); [g.random() for _ in range(3)]
        let mut g = NumpyGenerator::new(0);
        let want = [0.6369616873214543, 0.2697867137638703, 0.04097352393619469];
        for w in want {
            assert_eq!(g.random().to_bits(), f64::to_bits(w));
        }
    }

    #[test]
    fn uniform_matches_numpy() {
        // np.random.default_rng(0).uniform(-0.05, 0.05, size=4)
        // (also CartPole-v1's reset_tape for seed 0)
        let mut g = NumpyGenerator::new(0);
        let want = [
            0.013696168732145436,
            -0.02302132862361297,
            -0.045902647606380534,
            -0.04834723644714709,
        ];
        for w in want {
            assert_eq!(g.uniform(-0.05, 0.05).to_bits(), f64::to_bits(w));
        }
    }

    #[test]
    fn small_integers_use_both_halves_of_a_draw() {
        // g = np.random.default_rng(7); [int(g.integers(0, 10)) for _ in range(6)]
        let mut g = NumpyGenerator::new(7);
        let got: Vec<i64> = (0..6).map(|_| g.integers(0, 10)).collect();
        assert_eq!(got, [9, 6, 6, 8, 5, 7]);
    }

    #[test]
    fn buffer_survives_float_draws_and_unit_ranges_draw_nothing() {
        // g = np.random.default_rng(7)
        // [g.integers(0, 10), g.random(), g.integers(0, 10), g.integers(5, 6),
        //  g.integers(-3, 4), g.random()]
        let mut g = NumpyGenerator::new(7);
        assert_eq!(g.integers(0, 10), 9);
        assert_eq!(g.random(), 0.8972138009695755);
        assert_eq!(g.integers(0, 10), 6);
        assert_eq!(g.integers(5, 6), 5);
        assert_eq!(g.integers(-3, 4), 1);
        assert_eq!(g.random(), 0.22520718999059186);
    }

    #[test]
    fn wide_integers_match_numpy() {
        // g = np.random.default_rng(3)
        // [g.integers(0, 2**40) for _ in range(3)], then
        // [g.integers(-2**62, 2**62) for _ in range(2)]
        let mut g = NumpyGenerator::new(3);
        assert_eq!(g.integers(0, 1 << 40), 94172255183);
        assert_eq!(g.integers(0, 1 << 40), 260375905581);
        assert_eq!(g.integers(0, 1 << 40), 881010591534);
        assert_eq!(g.integers(-(1 << 62), 1 << 62), 757811025927144338);
        assert_eq!(g.integers(-(1 << 62), 1 << 62), -3743502531720181881);
    }

    #[test]
    fn full_32_bit_range_is_a_raw_u32() {
        // g = np.random.default_rng(3); [g.integers(0, 2**32) for _ in range(3)]
        let mut g = NumpyGenerator::new(3);
        let got: Vec<i64> = (0..3).map(|_| g.integers(0, 1 << 32)).collect();
        assert_eq!(got, [3485385464, 367860371, 770692085]);
    }

    #[test]
    fn full_64_bit_span_is_a_raw_u64() {
        // g = np.random.default_rng(3)
        // [g.integers(-2**63, 2**63 - 1, endpoint=True) for _ in range(2)]
        // (a span no half-open i64 range can state, hence the private call)
        let mut g = NumpyGenerator::new(3);
        let offset = i64::MIN as u64;
        let got = [(); 2].map(|_| offset.wrapping_add(g.bounded_u64(u64::MAX)) as i64);
        assert_eq!(got, [-7643423770429963528, -4854989227711015947]);
    }

    #[test]
    #[should_panic(expected = "low >= high")]
    fn empty_range_is_refused() {
        NumpyGenerator::new(0).integers(3, 3);
    }
}
