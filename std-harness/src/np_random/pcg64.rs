//! PCG64, numpy's default bit generator.
//!
//! Ported from `numpy/random/src/pcg64/pcg64.h` and `_pcg64.pyx` (after
//! M. E. O'Neill, "PCG: A Family of Simple Fast Space-Efficient Statistically
//! Good Algorithms for Random Number Generation", 2014): a 128-bit linear
//! congruential generator whose output is the XSL-RR permutation of the new
//! state (xor of the two halves, rotated by the top six bits).

use super::SeedSequence;

/// PCG's default 128-bit LCG multiplier.
const MULTIPLIER: u128 = 0x2360_ed05_1fc6_5da4_4385_df64_9fcc_f645;

/// numpy's `PCG64` bit generator, including its 32-bit buffer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pcg64 {
    state: u128,
    increment: u128,
    /// numpy keeps the upper half of a 64-bit draw for the next 32-bit
    /// request (`has_uint32` / `uinteger` in `pcg64_state`).
    buffered_u32: Option<u32>,
}

impl Pcg64 {
    /// `PCG64(seed_sequence)`: state and increment from four 64-bit words.
    pub fn from_seed_sequence(seq: &SeedSequence) -> Self {
        let words = seq.generate_state_u64::<4>();
        let seed = (u128::from(words[0]) << 64) | u128::from(words[1]);
        let stream = (u128::from(words[2]) << 64) | u128::from(words[3]);
        Self::from_seed_and_stream(seed, stream)
    }

    /// `pcg64_set_seed`: PCG's `srandom_r` with an initial state and a
    /// stream selector.
    pub fn from_seed_and_stream(seed: u128, stream: u128) -> Self {
        let mut rng = Pcg64 {
            state: 0,
            increment: (stream << 1) | 1,
            buffered_u32: None,
        };
        rng.step();
        rng.state = rng.state.wrapping_add(seed);
        rng.step();
        rng
    }

    /// The LCG state and increment, as numpy's `bit_generator.state` shows
    /// them (`state["state"]["state"]`, `state["state"]["inc"]`).
    pub fn state(&self) -> (u128, u128) {
        (self.state, self.increment)
    }

    /// Everything the generator holds, as text (hexadecimal state and
    /// increment, and the buffered 32-bit half or `-`), for saving a run
    /// part-way; [`Pcg64::from_saved`] reads it back.
    pub fn saved(&self) -> String {
        let buffered = self
            .buffered_u32
            .map_or_else(|| "-".to_string(), |b| format!("{b:08x}"));
        format!("{:032x}:{:032x}:{buffered}", self.state, self.increment)
    }

    /// The generator [`Pcg64::saved`] described; `None` if `text` is not
    /// in its form (the increment must be odd, as PCG's always is).
    pub fn from_saved(text: &str) -> Option<Self> {
        let mut parts = text.split(':');
        let (state, increment, buffered) = (parts.next()?, parts.next()?, parts.next()?);
        if parts.next().is_some() || state.len() != 32 || increment.len() != 32 {
            return None;
        }
        let state = u128::from_str_radix(state, 16).ok()?;
        let increment = u128::from_str_radix(increment, 16).ok()?;
        let buffered_u32 = match buffered {
            "-" => None,
            hex if hex.len() == 8 => Some(u32::from_str_radix(hex, 16).ok()?),
            _ => return None,
        };
        (increment & 1 == 1).then_some(Pcg64 {
            state,
            increment,
            buffered_u32,
        })
    }

    fn step(&mut self) {
        self.state = self
            .state
            .wrapping_mul(MULTIPLIER)
            .wrapping_add(self.increment);
    }

    /// `next_uint64`: advance, then permute the new state.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.step();
        let xored = ((self.state >> 64) as u64) ^ (self.state as u64);
        xored.rotate_right((self.state >> 122) as u32)
    }

    /// `next_uint32`: the low half of a fresh 64-bit draw, or the high half
    /// kept from the previous call.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        if let Some(high) = self.buffered_u32.take() {
            return high;
        }
        let next = self.next_u64();
        self.buffered_u32 = Some((next >> 32) as u32);
        next as u32
    }

    /// `next_double`: the top 53 bits of a 64-bit draw, scaled to `[0, 1)`.
    /// It does not touch the 32-bit buffer, as in numpy.
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saved_state_round_trips_and_rejects_garbage() {
        let mut rng = Pcg64::from_seed_sequence(&SeedSequence::new(7));
        rng.next_u32();
        for _ in 0..2 {
            let text = rng.saved();
            let mut copy = Pcg64::from_saved(&text).expect(&text);
            assert_eq!(copy, rng);
            assert_eq!(copy.next_u32(), rng.clone().next_u32());
            rng.next_u32();
        }
        let good = rng.saved();
        for bad in [
            "",
            "1:2:-",
            &good[..good.len() - 1],
            &format!("{good}:0"),
            &good.replacen(':', ";", 1),
            &format!("0{good}"),
            &good.replace(['a', 'b'], "g"),
        ] {
            assert_eq!(Pcg64::from_saved(bad), None, "{bad}");
        }
        // An even increment is no PCG stream.
        let even = format!("{:032x}:{:032x}:-", 1u128, 2u128);
        assert_eq!(Pcg64::from_saved(&even), None);
    }

    // numpy 2.4.6 on this machine:
    //   st = np.random.PCG64(s).state["state"]; hex(st["state"]), hex(st["inc"])
    //   [hex(v) for v in np.random.default_rng(s).bit_generator.random_raw(3)]
    #[test]
    fn seeded_state_and_raw_draws_match_numpy() {
        let cases: [(u128, u128, u128, [u64; 3]); 3] = [
            (
                0,
                0x1aa1b5345996452d09585eb7a69561e3,
                0x418ddadb3af71a82588133bc447873a9,
                [0xa30febcfd9c2825f, 0x4510bdf882d9d721, 0x0a7d3da94ecde8b8],
            ),
            (
                42,
                0xcea44f6798798f2aacbc7c9d68860ac8,
                0xfa505436c9a8416e66caf2e28d25abff,
                [0xc621fbcd16d92688, 0x705a5661a791ffc1, 0xdbcd12c26eda1624],
            ),
            (
                u64::MAX as u128,
                0xddc419442aebde794d8b0a3b048acdb0,
                0x37762aacb3cc854f4ed623c7d18951ed,
                [0xae163a7a8c47568f, 0xd86659f5f3382359, 0x01e52b195bc2d24a],
            ),
        ];
        for (seed, state, inc, raw) in cases {
            let mut rng = Pcg64::from_seed_sequence(&SeedSequence::new(seed));
            assert_eq!(rng.state(), (state, inc), "seed {seed}");
            for (i, want) in raw.into_iter().enumerate() {
                assert_eq!(rng.next_u64(), want, "draw {i} for seed {seed}");
            }
        }
    }

    #[test]
    fn u32_draws_are_low_then_high_half() {
        let mut wide = Pcg64::from_seed_sequence(&SeedSequence::new(0));
        let mut narrow = wide.clone();
        let first = wide.next_u64();
        assert_eq!(narrow.next_u32(), first as u32);
        assert_eq!(narrow.next_u32(), (first >> 32) as u32);
        assert_eq!(narrow.next_u32(), wide.next_u64() as u32);
    }
}
