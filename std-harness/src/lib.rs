//! The std side of rlcore: ports of Gymnasium's environments, the seed
//! project's experiments, benchmarks and the `rlcore-harness` command-line tool.

#![deny(missing_docs)]

pub mod bench;
pub mod box2d;
pub mod commands;
pub mod envs;
pub mod experiments;
pub mod learners;
pub mod np_random;
pub mod plots;
pub mod reference;
pub mod render;

/// Forces the kernel path named by the environment variable
/// `RLCORE_KERNELS` (`portable`, `avx2`, `avx512`, `neon`; see
/// [`rlcore::linalg::KernelPath`]), if it is set: every path gives the same
/// bits, so this only changes speed. Errs, saying why, on an unknown name
/// or a path this CPU cannot run.
pub fn kernels_from_env() -> Result<(), String> {
    use rlcore::linalg::{force_kernel_path, KernelPath};
    let Ok(name) = std::env::var("RLCORE_KERNELS") else {
        return Ok(());
    };
    let path = KernelPath::from_name(&name).ok_or_else(|| {
        format!("RLCORE_KERNELS={name}: no such kernel path (portable, avx2, avx512, neon)")
    })?;
    force_kernel_path(Some(path)).map_err(|e| format!("RLCORE_KERNELS={name}: {e}"))
}

/// The CPU's model name as Linux reports it (`/proc/cpuinfo`), for the
/// machine line of reports and benchmarks; `unknown` elsewhere.
pub fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name") || l.starts_with("Model"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".to_string())
}
