//! Which kernel path the library's matrix products take (see
//! [`crate::linalg::KernelPath`]): every path gives the same bits, so this
//! is for tests and benchmarks that compare them, and for a program that
//! wants to report what its CPU runs.

use core::ffi::c_char;

use super::status::rlc_status;
use crate::linalg::{force_kernel_path, kernel_path, KernelPath};

/// Single lanes on the target's scalar fused multiply-add (libm's exact
/// software `fmaf` where the CPU has none).
pub const RLC_KERNEL_PORTABLE: u32 = 0;
/// x86-64 AVX2 with FMA.
pub const RLC_KERNEL_AVX2: u32 = 1;
/// x86-64 AVX-512F.
pub const RLC_KERNEL_AVX512: u32 = 2;
/// AArch64 Advanced SIMD.
pub const RLC_KERNEL_NEON: u32 = 3;
/// Arm VFPv4/FPv5 single precision (Cortex-M4F, M7, M33).
pub const RLC_KERNEL_ARM_VFP: u32 = 4;
/// For `rlc_kernel_path_force`: the fastest path again.
pub const RLC_KERNEL_AUTO: u32 = 0xFFFF_FFFF;

const _: () = {
    assert!(RLC_KERNEL_PORTABLE == KernelPath::Portable as u32);
    assert!(RLC_KERNEL_AVX2 == KernelPath::Avx2 as u32);
    assert!(RLC_KERNEL_AVX512 == KernelPath::Avx512 as u32);
    assert!(RLC_KERNEL_NEON == KernelPath::Neon as u32);
    assert!(RLC_KERNEL_ARM_VFP == KernelPath::ArmVfp as u32);
};

/// The kernel path the library takes now (an `RLC_KERNEL_*` code): the
/// fastest this build has for this CPU (chosen once, from CPUID on x86-64),
/// unless `rlc_kernel_path_force` chose another.
#[no_mangle]
pub extern "C" fn rlc_kernel_path() -> u32 {
    kernel_path() as u32
}

/// 1 if this build can run kernel path `path` on this CPU, else 0 (also
/// for a code that names no path).
#[no_mangle]
pub extern "C" fn rlc_kernel_path_available(path: u32) -> u32 {
    u32::from(KernelPath::from_code(path).is_some_and(KernelPath::is_available))
}

/// Makes the library take kernel path `path` (`RLC_KERNEL_AUTO`: the
/// fastest again), for the whole process and every thread. Every path
/// gives the same bits; only speed changes.
///
/// Returns `RLC_OK`; `RLC_ERR_UNKNOWN_CODE` for a code that names no path;
/// `RLC_ERR_INVALID_ARGUMENT` for a path this build cannot run on this CPU
/// (`rlc_kernel_path_available` is 0). Nothing changes on an error.
#[no_mangle]
pub extern "C" fn rlc_kernel_path_force(path: u32) -> rlc_status {
    let choice = if path == RLC_KERNEL_AUTO {
        None
    } else {
        match KernelPath::from_code(path) {
            Some(p) => Some(p),
            None => return rlc_status::RLC_ERR_UNKNOWN_CODE,
        }
    };
    match force_kernel_path(choice) {
        Ok(()) => rlc_status::RLC_OK,
        Err(_) => rlc_status::RLC_ERR_INVALID_ARGUMENT,
    }
}

/// The name of kernel path `path` as a static NUL-terminated string
/// (`"portable"`, `"avx2"`, `"avx512"`, `"neon"`, `"arm-vfp"`), or
/// `"unknown"` for a code that names no path.
#[no_mangle]
pub extern "C" fn rlc_kernel_path_name(path: u32) -> *const c_char {
    match KernelPath::from_code(path) {
        Some(KernelPath::Portable) => c"portable",
        Some(KernelPath::Avx2) => c"avx2",
        Some(KernelPath::Avx512) => c"avx512",
        Some(KernelPath::Neon) => c"neon",
        Some(KernelPath::ArmVfp) => c"arm-vfp",
        None => c"unknown",
    }
    .as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_names_and_refusals() {
        for path in KernelPath::ALL {
            // Safety: rlc_kernel_path_name returns a static C string.
            let name = unsafe { core::ffi::CStr::from_ptr(rlc_kernel_path_name(path as u32)) };
            assert_eq!(name.to_str().unwrap(), path.name());
            assert_eq!(
                rlc_kernel_path_available(path as u32) == 1,
                path.is_available()
            );
        }
        assert_eq!(rlc_kernel_path_available(99), 0);
        assert_eq!(rlc_kernel_path_force(99), rlc_status::RLC_ERR_UNKNOWN_CODE);
        for path in KernelPath::ALL.into_iter().filter(|p| !p.is_available()) {
            assert_eq!(
                rlc_kernel_path_force(path as u32),
                rlc_status::RLC_ERR_INVALID_ARGUMENT
            );
        }
        assert_eq!(rlc_kernel_path_force(RLC_KERNEL_AUTO), rlc_status::RLC_OK);
        assert!(KernelPath::from_code(rlc_kernel_path()).is_some_and(KernelPath::is_available));
    }
}
