//! Finds which hardware floating point the target has, for the kernels
//! that reach it through assembly (see `src/linalg/simd/`):
//!
//! - `rlcore_arm_vfp`: 32-bit Arm whose assembler accepts `VFMA.F32` and
//!   `VSQRT.F32` (VFPv4 or later: the Cortex-M4F, M7, M33, M35P, M55, and
//!   Cortex-A/R parts with VFPv4 or FP-ARMv8);
//! - `rlcore_riscv_f`: RISC-V whose compiler accepts single-precision
//!   floating-point register operands (the F extension).
//!
//! Each is decided by compiling a small probe for the target with the
//! flags of this build (as autocfg does), so it follows the target and its
//! enabled features, whatever spelled them: the target's defaults
//! (`thumbv7em-none-eabihf`, `thumbv8m.main-none-eabihf`,
//! `riscv32imafc-unknown-none-elf`), `-C target-cpu`, or `-C
//! target-feature`. Without them the kernels use libm's exact software
//! `fmaf` and `sqrtf`: the same bits, much slower.

use std::path::PathBuf;
use std::process::Command;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(rlcore_arm_vfp)");
    println!("cargo::rustc-check-cfg=cfg(rlcore_riscv_f)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    // Miri interprets no assembly.
    if std::env::var_os("CARGO_CFG_MIRI").is_some() {
        return;
    }
    match arch.as_str() {
        "arm" => {
            let probe = r#"
                #[unsafe(naked)]
                #[no_mangle]
                pub extern "C" fn rlcore_probe() {
                    core::arch::naked_asm!("vfma.f32 s2, s0, s1", "vsqrt.f32 s0, s0", "bx lr")
                }
            "#;
            if compiles(probe) {
                println!("cargo::rustc-cfg=rlcore_arm_vfp");
            }
        }
        "riscv32" | "riscv64" => {
            let probe = r#"
                #[no_mangle]
                pub fn rlcore_probe(a: f32, b: f32, c: f32) -> f32 {
                    let mut acc = c;
                    unsafe {
                        core::arch::asm!(
                            "fmadd.s {acc}, {a}, {b}, {acc}",
                            acc = inout(freg) acc, a = in(freg) a, b = in(freg) b,
                        );
                    }
                    acc
                }
            "#;
            if compiles(probe) {
                println!("cargo::rustc-cfg=rlcore_riscv_f");
            }
        }
        _ => {}
    }
}

/// Whether `source` (a `no_std` library's body) compiles to an object file
/// for this build's target with this build's flags.
fn compiles(source: &str) -> bool {
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let file = out_dir.join("probe.rs");
    let text = format!("#![no_std]\n{source}\n");
    if std::fs::write(&file, text).is_err() {
        return false;
    }
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let mut command = Command::new(rustc);
    command
        .arg("--crate-type=lib")
        .arg("--crate-name=rlcore_probe")
        .arg("--edition=2021")
        .arg("--emit=obj")
        .arg("-o")
        .arg(out_dir.join("probe.o"))
        .arg(&file);
    if let Ok(target) = std::env::var("TARGET") {
        command.arg("--target").arg(target);
    }
    if let Ok(flags) = std::env::var("CARGO_ENCODED_RUSTFLAGS") {
        command.args(flags.split('\x1f').filter(|f| !f.is_empty()));
    }
    command
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|status| status.success())
}
