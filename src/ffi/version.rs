//! Version queries: macros in the header, functions in the library, so
//! that a program can check that the two agree.

use core::ffi::c_char;

/// Major version of the library this header belongs to.
pub const RLC_VERSION_MAJOR: u32 = 0;
/// Minor version.
pub const RLC_VERSION_MINOR: u32 = 1;
/// Patch version.
pub const RLC_VERSION_PATCH: u32 = 0;
/// `major << 16 | minor << 8 | patch`, as [`rlc_version`] returns it.
pub const RLC_VERSION: u32 =
    (RLC_VERSION_MAJOR << 16) | (RLC_VERSION_MINOR << 8) | RLC_VERSION_PATCH;
/// Version of the binary interface (function signatures, struct layouts,
/// status and code values); raised on any incompatible change. 2:
/// `rlc_dqn_config` gained the prioritised-replay fields at its end. 3:
/// `rlc_saved_info` gained the replay's capacity, length and whether it is
/// prioritised, at its end. 4: one handle for every agent, `rlc_agent`,
/// whose verbs (`rlc_agent_act_discrete`, `rlc_agent_save`, ...) replace
/// each kind's (`rlc_dqn_act`, `rlc_dqn_save`, ...); each kind keeps its
/// `_config_default`, `_mem_size`, `_init` and `_config_of`; the status
/// `RLC_ERR_UNSUPPORTED`; the PPO agent; an object's header holds its
/// table of verbs (every memory size grew by one pointer pair). 5:
/// `rlc_ppo_config` gained gSDE's `sde` and `sde_sample_freq`, and
/// `shared`, at its end.
pub const RLC_ABI_VERSION: u32 = 5;
/// Version of the saved-bytes format this library writes and reads.
pub const RLC_SAVE_FORMAT_VERSION: u32 = 1;

/// The decimal value of an ASCII number. Only evaluated at compile time
/// (below), where an out-of-range index or an overflow fails the build.
#[allow(clippy::indexing_slicing, clippy::arithmetic_side_effects)]
const fn parse(digits: &str) -> u32 {
    let bytes = digits.as_bytes();
    let mut value = 0u32;
    let mut i = 0;
    while i < bytes.len() {
        assert!(bytes[i].is_ascii_digit(), "version part is not a number");
        value = value * 10 + (bytes[i] - b'0') as u32;
        i += 1;
    }
    value
}

// cbindgen copies literals only, so the numbers are written out above; the
// build fails if they drift from Cargo.toml's version.
const _: () = {
    assert!(RLC_VERSION_MAJOR == parse(env!("CARGO_PKG_VERSION_MAJOR")));
    assert!(RLC_VERSION_MINOR == parse(env!("CARGO_PKG_VERSION_MINOR")));
    assert!(RLC_VERSION_PATCH == parse(env!("CARGO_PKG_VERSION_PATCH")));
    assert!(RLC_SAVE_FORMAT_VERSION == crate::persist::FORMAT_VERSION);
};

/// The library's version, `major << 16 | minor << 8 | patch`; equal to
/// `RLC_VERSION` when header and library agree.
#[no_mangle]
pub extern "C" fn rlc_version() -> u32 {
    RLC_VERSION
}

/// The library's binary-interface version; equal to `RLC_ABI_VERSION`
/// when header and library agree.
#[no_mangle]
pub extern "C" fn rlc_abi_version() -> u32 {
    RLC_ABI_VERSION
}

/// The library's version as a static NUL-terminated string (`"0.1.0"`).
#[no_mangle]
pub extern "C" fn rlc_version_string() -> *const c_char {
    const TEXT: &core::ffi::CStr = match core::ffi::CStr::from_bytes_with_nul(
        concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes(),
    ) {
        Ok(text) => text,
        Err(_) => c"?",
    };
    TEXT.as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_agree_with_cargo() {
        let text = crate::VERSION;
        let parts: std::vec::Vec<u32> = text.split('.').map(|p| p.parse().unwrap()).collect();
        assert_eq!(
            parts,
            [RLC_VERSION_MAJOR, RLC_VERSION_MINOR, RLC_VERSION_PATCH]
        );
        assert_eq!(rlc_version(), parts[0] << 16 | parts[1] << 8 | parts[2]);
        // Safety: rlc_version_string returns a static C string.
        let s = unsafe { core::ffi::CStr::from_ptr(rlc_version_string()) };
        assert_eq!(s.to_str().unwrap(), text);
    }
}
