//! CRC-32 as zlib, PNG and Ethernet compute it (IEEE 802.3: reflected
//! polynomial 0xEDB88320, initial value and final XOR 0xFFFFFFFF).
//!
//! A 16-entry table, one lookup per nibble: 64 bytes of flash instead of
//! the usual 1 KiB, fast enough for saved agents (they are checked once per
//! load).

/// Remainders of the 16 nibbles, computed at compile time (a constant
/// context: an out-of-range index would fail the build, not panic).
#[allow(clippy::indexing_slicing)]
const TABLE: [u32; 16] = {
    let mut table = [0u32; 16];
    let mut i = 0;
    while i < 16 {
        let mut c = i as u32;
        let mut bit = 0;
        while bit < 4 {
            c = if c & 1 == 1 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            bit += 1;
        }
        table[i] = c;
        i += 1;
    }
    table
};

/// Folds the low nibble of `crc` into it.
#[inline(always)]
fn nibble(crc: u32) -> u32 {
    // The index is below 16, so `get` always succeeds; it keeps the
    // function free of a panicking path.
    (crc >> 4) ^ TABLE.get((crc & 0xF) as usize).copied().unwrap_or(0)
}

/// The CRC-32 of `bytes`.
///
/// ```
/// assert_eq!(rlcore::persist::crc32(b"123456789"), 0xCBF4_3926);
/// assert_eq!(rlcore::persist::crc32(b""), 0);
/// ```
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        crc = nibble(nibble(crc));
    }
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
        for len in [0, 1, 2, 17, 999, 1000] {
            assert_eq!(crc32(&data[..len]), bitwise(&data[..len]));
        }
    }
}
