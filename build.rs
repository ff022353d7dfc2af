//! Decides whether the Arm kernels may use VFP instructions through inline
//! assembly.
//!
//! On hard-float bare-metal Arm (Cortex-M4F, M7, M33), `VFMA.F32` and
//! `VSQRT.F32` are written as inline assembly on single-precision registers,
//! which rustc accepts only when the `vfp2` target feature is enabled
//! explicitly (`-C target-feature=+vfp2`; the repository's
//! `.cargo/config.toml` does so). Without it the kernels fall back to
//! `libm`'s exact software `fmaf` and `sqrtf`: the same bits, much slower.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(rlcore_vfp_asm)");
    println!("cargo::rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let abi = std::env::var("CARGO_CFG_TARGET_ABI").unwrap_or_default();
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let flags = std::env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
    let vfp = flags.split('\x1f').flat_map(|f| f.split(',')).any(|f| {
        f.ends_with("+vfp2") || f == "+vfp4" || f == "+vfp4d16sp" || f == "+fp-armv8d16sp"
    });
    if arch == "arm" && abi == "eabihf" && os == "none" && vfp {
        println!("cargo::rustc-cfg=rlcore_vfp_asm");
    }
}
