//! numpy's `SeedSequence`: from a user's seed to well-mixed generator state.
//!
//! Ported from `numpy/random/bit_generator.pyx` (itself after M. E. O'Neill's
//! `seed_seq_fe`): the seed is split into 32-bit words, hashed into a pool of
//! four words, every pool word is mixed with every other, and
//! `generate_state` hashes the pool out again with a second multiplier. Only
//! what `default_rng(seed)` uses is ported: integer entropy, no spawn key.

const POOL_SIZE: usize = 4;
const INIT_A: u32 = 0x43b0_d7e5;
const MULT_A: u32 = 0x931e_8875;
const INIT_B: u32 = 0x8b51_f9dd;
const MULT_B: u32 = 0x58f3_8ded;
const MIX_MULT_L: u32 = 0xca01_f9dd;
const MIX_MULT_R: u32 = 0x4973_f715;
const XSHIFT: u32 = 16;

/// `np.random.SeedSequence(entropy)` for an integer `entropy`.
///
/// ```
/// use rlcore_harness::np_random::SeedSequence;
/// // np.random.SeedSequence(0).pool
/// assert_eq!(SeedSequence::new(0).pool(), [0xfe40eb07, 0x4f363a36, 0x4eb2009d, 0xc89a7aa7]);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SeedSequence {
    pool: [u32; POOL_SIZE],
}

/// numpy's `hashmix`: the multiplier evolves with every call, which is why it
/// is threaded through as state.
fn hashmix(value: u32, hash_const: &mut u32) -> u32 {
    let mut value = value ^ *hash_const;
    *hash_const = hash_const.wrapping_mul(MULT_A);
    value = value.wrapping_mul(*hash_const);
    value ^ (value >> XSHIFT)
}

fn mix(x: u32, y: u32) -> u32 {
    let result = MIX_MULT_L
        .wrapping_mul(x)
        .wrapping_sub(MIX_MULT_R.wrapping_mul(y));
    result ^ (result >> XSHIFT)
}

impl SeedSequence {
    /// The sequence numpy builds from the non-negative integer `entropy`.
    pub fn new(entropy: u128) -> Self {
        // numpy's `_int_to_uint32_array`: least significant word first, and
        // zero is one word, not none.
        let mut words = [0u32; 4];
        let mut len = 0;
        let mut rest = entropy;
        loop {
            words[len] = rest as u32;
            len += 1;
            rest >>= 32;
            if rest == 0 {
                break;
            }
        }
        Self::from_words(&words[..len])
    }

    /// The sequence for entropy given as 32-bit words, least significant
    /// first (numpy's `_coerce_to_uint32_array` of the seed).
    pub fn from_words(entropy: &[u32]) -> Self {
        let mut pool = [0u32; POOL_SIZE];
        let mut hash_const = INIT_A;
        for (i, slot) in pool.iter_mut().enumerate() {
            // A pool larger than the entropy keeps running the hash on zeros.
            let word = entropy.get(i).copied().unwrap_or(0);
            *slot = hashmix(word, &mut hash_const);
        }
        // Mix every word into every other, so late bits affect early ones.
        for src in 0..POOL_SIZE {
            for dst in 0..POOL_SIZE {
                if src != dst {
                    let hashed = hashmix(pool[src], &mut hash_const);
                    pool[dst] = mix(pool[dst], hashed);
                }
            }
        }
        // Entropy beyond the pool size is folded into every pool word.
        for &word in entropy.iter().skip(POOL_SIZE) {
            for slot in pool.iter_mut() {
                let hashed = hashmix(word, &mut hash_const);
                *slot = mix(*slot, hashed);
            }
        }
        SeedSequence { pool }
    }

    /// The entropy pool (numpy's `SeedSequence.pool`).
    pub fn pool(&self) -> [u32; POOL_SIZE] {
        self.pool
    }

    /// `generate_state(out.len(), np.uint32)`.
    pub fn generate_state_u32(&self, out: &mut [u32]) {
        let mut hash_const = INIT_B;
        for (i, slot) in out.iter_mut().enumerate() {
            let mut value = self.pool[i % POOL_SIZE] ^ hash_const;
            hash_const = hash_const.wrapping_mul(MULT_B);
            value = value.wrapping_mul(hash_const);
            *slot = value ^ (value >> XSHIFT);
        }
    }

    /// `generate_state(N, np.uint64)`: twice as many 32-bit words, paired
    /// little-endian (numpy views them as `<u8` whatever the host's order).
    pub fn generate_state_u64<const N: usize>(&self) -> [u64; N] {
        let mut out = [0u64; N];
        let mut hash_const = INIT_B;
        let mut word = |i: usize| {
            let mut value = self.pool[i % POOL_SIZE] ^ hash_const;
            hash_const = hash_const.wrapping_mul(MULT_B);
            value = value.wrapping_mul(hash_const);
            value ^ (value >> XSHIFT)
        };
        for (i, slot) in out.iter_mut().enumerate() {
            let low = word(2 * i);
            let high = word(2 * i + 1);
            *slot = u64::from(low) | (u64::from(high) << 32);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference values printed by numpy 2.4.6 (pip install numpy, this
    // machine) with
    //   ss = np.random.SeedSequence(s)
    //   [hex(v) for v in ss.pool], [hex(v) for v in ss.generate_state(4, np.uint64)]
    const CASES: [(u128, [u32; 4], [u64; 4]); 6] = [
        (
            0,
            [0xfe40eb07, 0x4f363a36, 0x4eb2009d, 0xc89a7aa7],
            [
                0xdb2cd7e7b0f478be,
                0xabf4641a2c71ba49,
                0x20c6ed6d9d7b8d41,
                0x2c4099de223c39d4,
            ],
        ),
        (
            1,
            [0xa137e185, 0x0de2fab1, 0x950eae78, 0x54dd0a81],
            [
                0x672d8ee56d6791ff,
                0x8ae19ca14eb1072c,
                0x4915796d1322fc4a,
                0xd0cc2bdcaba049bd,
            ],
        ),
        (
            42,
            [0x631d3606, 0x07ae90ae, 0x6fc4be28, 0x2ced5c75],
            [
                0x9f1e2e6dcd540ab7,
                0xd57873dc79fb94b6,
                0x7d282a1b64d420b7,
                0x336579714692d5ff,
            ],
        ),
        (
            12345,
            [0xf293d734, 0xfd668225, 0xf94ff895, 0x872090a0],
            [
                0xb5ae6482a03d837c,
                0xbbe2996ffa1f7a2f,
                0x64e39a9f37158f94,
                0x3ebb0f96a013fd73,
            ],
        ),
        (
            (1 << 32) + 5,
            [0x73d34ef0, 0xda919992, 0x5c469880, 0x2789f14b],
            [
                0xf9c15bd6e249d9ac,
                0xb2021b4036320ed7,
                0x9388b47fe6dcf739,
                0x5eeba8d9ad6439e1,
            ],
        ),
        (
            u64::MAX as u128,
            [0xfaf3ecf4, 0xfa0f8930, 0xe9f89a67, 0x0e23d1f9],
            [
                0xaebca151928cad0d,
                0x119c30448638dc7a,
                0x1bbb155659e642a7,
                0xa76b11e3e8c4a8f6,
            ],
        ),
    ];

    #[test]
    fn pool_and_state_match_numpy() {
        for (seed, pool, state) in CASES {
            let seq = SeedSequence::new(seed);
            assert_eq!(seq.pool(), pool, "pool for seed {seed}");
            assert_eq!(
                seq.generate_state_u64::<4>(),
                state,
                "state for seed {seed}"
            );
        }
    }

    #[test]
    fn u32_state_is_the_u64_state_split_little_endian() {
        let seq = SeedSequence::new(12345);
        let mut words = [0u32; 8];
        seq.generate_state_u32(&mut words);
        let wide = seq.generate_state_u64::<4>();
        for i in 0..4 {
            assert_eq!(
                wide[i],
                u64::from(words[2 * i]) | (u64::from(words[2 * i + 1]) << 32)
            );
        }
    }
}
