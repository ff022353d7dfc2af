//! Saved bytes for the load calls: an object's own checkpoint or policy,
//! intact, with one bit flipped, truncated, padded, of another version, or
//! any bytes; and the checks every saved object must pass.

use rlcore::ffi::*;
use rlcore::persist;

use crate::input::Input;

/// Saved bytes pass a full inspection, as `kind`, of exactly their length.
pub fn assert_valid(bytes: &[u8], kind: u32) {
    let info = persist::inspect(bytes).unwrap_or_else(|e| panic!("saved bytes refused: {e}"));
    assert_eq!(info.kind as u32, kind);
    assert_eq!(info.len, bytes.len());
    let mut c = core::mem::MaybeUninit::<rlc_saved_info>::uninit();
    // Safety: live buffers.
    let s = unsafe { rlc_saved_inspect(bytes.as_ptr(), bytes.len(), c.as_mut_ptr()) };
    assert_eq!(s, rlc_status::RLC_OK);
}

/// Bytes for a load: derived from `own` (the object's last save) or
/// `other` (a save of another kind), or arbitrary. The flag is `true` when
/// the bytes must be refused (a bit flipped or a byte cut off inside the
/// saved object, another version, another kind).
pub fn damaged(inp: &mut Input<'_>, own: &[u8], other: &[u8]) -> (Vec<u8>, bool) {
    let pick = inp.below(8);
    if own.is_empty() || pick == 7 {
        let len = inp.below(512) as usize;
        return (inp.bytes(len), false);
    }
    let mut bytes = own.to_vec();
    match pick {
        0 | 1 => (bytes, false),
        2 => {
            let bit = inp.below((bytes.len() * 8) as u32) as usize;
            bytes[bit / 8] ^= 1 << (bit % 8);
            (bytes, true)
        }
        3 => {
            let cut = inp.below(bytes.len() as u32) as usize;
            bytes.truncate(cut);
            (bytes, true)
        }
        4 => {
            let extra = inp.below(64) as usize;
            bytes.extend(inp.bytes(extra));
            (bytes, false)
        }
        5 => {
            // Another format version, CRC recomputed.
            let version = inp.u32();
            bytes[8..12].copy_from_slice(&version.to_le_bytes());
            fix_crc(&mut bytes);
            (bytes, version != persist::FORMAT_VERSION)
        }
        _ => (other.to_vec(), !other.is_empty()),
    }
}

/// Recomputes the trailing CRC of a saved object (its stored total length
/// decides where the CRC is), so that damage past the CRC check can be
/// explored.
pub fn fix_crc(bytes: &mut [u8]) {
    if bytes.len() < persist::HEADER_LEN {
        return;
    }
    let total = u32::from_le_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]) as usize;
    if total < persist::HEADER_LEN + 4 || total > bytes.len() {
        return;
    }
    let crc = persist::crc32(&bytes[..total - 4]);
    bytes[total - 4..total].copy_from_slice(&crc.to_le_bytes());
}
