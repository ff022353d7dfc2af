//! CRC-32 as zlib, PNG and Ethernet compute it (IEEE 802.3: reflected
//! polynomial 0xEDB88320, initial value and final XOR 0xFFFFFFFF).
//!
//! On 32-bit targets (the microcontrollers) a 16-entry table, one lookup
//! per nibble: 64 bytes of flash instead of the usual 1 KiB, fast enough
//! for a saved agent checked once per load. On 64-bit targets (hosts,
//! whose checkpoints with a replay run to tens of megabytes) eight
//! 256-entry tables, eight bytes a step ("slicing by 8", 8 KiB): 0.50 ns
//! a byte instead of 4.1 on the Zen 4 of `docs/speed.md`. Both compute
//! the same function, as the tests check.

/// `crc` after `bits` more zero bits: the remainder step, bit by bit.
const fn shifted(mut crc: u32, bits: u32) -> u32 {
    let mut bit = 0;
    while bit < bits {
        crc = if crc & 1 == 1 {
            0xEDB8_8320 ^ (crc >> 1)
        } else {
            crc >> 1
        };
        bit += 1;
    }
    crc
}

/// Remainders of the 16 nibbles, computed at compile time (a constant
/// context: an out-of-range index would fail the build, not panic).
#[allow(clippy::indexing_slicing)]
const NIBBLES: [u32; 16] = {
    let mut table = [0u32; 16];
    let mut i = 0;
    while i < 16 {
        table[i] = shifted(i as u32, 4);
        i += 1;
    }
    table
};

/// Folds the low nibble of `crc` into it.
#[inline(always)]
fn nibble(crc: u32) -> u32 {
    // The index is below 16, so `get` always succeeds; it keeps the
    // function free of a panicking path.
    (crc >> 4) ^ NIBBLES.get((crc & 0xF) as usize).copied().unwrap_or(0)
}

/// The CRC-32 register after `bytes`, one byte at a time.
fn by_nibbles(mut crc: u32, bytes: &[u8]) -> u32 {
    for &b in bytes {
        crc ^= u32::from(b);
        crc = nibble(nibble(crc));
    }
    crc
}

/// `SLICES[k][b]`: the remainder of byte `b` followed by `k` zero bytes.
#[cfg(target_pointer_width = "64")]
#[allow(clippy::indexing_slicing)]
const SLICES: [[u32; 256]; 8] = {
    let mut t = [[0u32; 256]; 8];
    let mut b = 0;
    while b < 256 {
        t[0][b] = shifted(b as u32, 8);
        b += 1;
    }
    let mut k = 1;
    while k < 8 {
        let mut b = 0;
        while b < 256 {
            let prev = t[k - 1][b];
            t[k][b] = (prev >> 8) ^ t[0][(prev & 0xFF) as usize];
            b += 1;
        }
        k += 1;
    }
    t
};

/// The CRC-32 register after `bytes`, eight bytes a step.
#[cfg(target_pointer_width = "64")]
fn by_slices(mut crc: u32, bytes: &[u8]) -> u32 {
    // Every index is a byte, below 256, and `k` below 8: `get` always
    // succeeds, and keeps the function free of a panicking path.
    let at = |k: usize, i: u32| {
        SLICES
            .get(k)
            .and_then(|t| t.get((i & 0xFF) as usize))
            .copied()
            .unwrap_or(0)
    };
    let mut words = bytes.chunks_exact(8);
    for w in &mut words {
        // Always eight bytes (`chunks_exact`).
        let word = u64::from_le_bytes(w.try_into().unwrap_or([0; 8]));
        let (lo, hi) = (crc ^ word as u32, (word >> 32) as u32);
        crc = at(7, lo)
            ^ at(6, lo >> 8)
            ^ at(5, lo >> 16)
            ^ at(4, lo >> 24)
            ^ at(3, hi)
            ^ at(2, hi >> 8)
            ^ at(1, hi >> 16)
            ^ at(0, hi >> 24);
    }
    by_nibbles(crc, words.remainder())
}

/// The CRC-32 of `bytes`.
///
/// ```
/// assert_eq!(rlcore::persist::crc32(b"123456789"), 0xCBF4_3926);
/// assert_eq!(rlcore::persist::crc32(b""), 0);
/// ```
pub fn crc32(bytes: &[u8]) -> u32 {
    #[cfg(target_pointer_width = "64")]
    let crc = by_slices(!0, bytes);
    #[cfg(not(target_pointer_width = "64"))]
    let crc = by_nibbles(!0, bytes);
    !crc
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against a bitwise implementation straight from the definition, and
    /// the published check value.
    #[test]
    fn matches_bitwise_definition() {
        fn bitwise(bytes: &[u8]) -> u32 {
            let mut crc = !0u32;
            for &b in bytes {
                crc ^= u32::from(b);
                for _ in 0..8 {
                    crc = if crc & 1 == 1 {
                        0xEDB8_8320 ^ (crc >> 1)
                    } else {
                        crc >> 1
                    };
                }
            }
            !crc
        }
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(
            crc32(b"The quick brown fox jumps over the lazy dog"),
            0x414F_A339
        );
        let data: std::vec::Vec<u8> = (0..1000u32).map(|i| (i * 7 + i / 13) as u8).collect();
        for len in [0, 1, 2, 7, 8, 9, 17, 999, 1000] {
            assert_eq!(crc32(&data[..len]), bitwise(&data[..len]));
            // Both forms, whichever this target uses, at every alignment.
            for start in 0..8.min(len) {
                let part = &data[start..len];
                assert_eq!(!by_nibbles(!0, part), bitwise(part));
                #[cfg(target_pointer_width = "64")]
                assert_eq!(!by_slices(!0, part), bitwise(part));
            }
        }
    }
}
