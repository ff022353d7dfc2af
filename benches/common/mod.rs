//! What the benchmarks share: timing that stays meaningful on a shared
//! machine, and the choice of kernel path.
//!
//! Each figure is the fastest of several rounds, each long enough (about
//! 200 ms) for the kernel's CPU-time accounting to resolve it: on a
//! machine shared with other work (a virtual machine's neighbours, a
//! build), interference only ever slows a round down, so the fastest
//! round is the repeatable figure; the median is printed beside it where
//! a line has room.

#![allow(dead_code)]

use std::time::Instant;

/// CPU time of the calling thread in nanoseconds (Linux's
/// `/proc/thread-self/schedstat`); `None` elsewhere.
pub fn cpu_ns() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// Per-call times of one measured function, in nanoseconds.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    /// Wall time of the fastest round.
    pub wall: f64,
    /// CPU time of the fastest round (wall time where it cannot be read).
    pub cpu: f64,
    /// The median round's CPU time.
    pub median_cpu: f64,
}

/// Times `f` over `rounds` rounds of about 200 ms each (after a 20 ms
/// probe that sets the calls per round).
pub fn time(rounds: usize, mut f: impl FnMut()) -> Timing {
    let probe = Instant::now();
    let mut calls = 0u64;
    while probe.elapsed().as_millis() < 20 {
        f();
        calls += 1;
    }
    let iters = (calls * 10).max(1);
    let mut samples: Vec<(f64, f64)> = (0..rounds)
        .map(|_| {
            let (start, cpu_start) = (Instant::now(), cpu_ns());
            for _ in 0..iters {
                f();
            }
            let wall = start.elapsed().as_nanos() as f64 / iters as f64;
            let cpu = cpu_ns()
                .zip(cpu_start)
                .map_or(wall, |(end, start)| (end - start) / iters as f64);
            (wall, cpu)
        })
        .collect();
    samples.sort_by(|a, b| a.1.total_cmp(&b.1));
    Timing {
        wall: samples[0].0,
        cpu: samples[0].1,
        median_cpu: samples[rounds / 2].1,
    }
}

/// Forces the kernel path named by `RLCORE_KERNELS` (`portable`, `avx2`,
/// `avx512`, `neon`), if set, and returns the path that runs.
pub fn kernel_path_from_env() -> rlcore::linalg::KernelPath {
    use rlcore::linalg::{force_kernel_path, kernel_path, KernelPath};
    if let Ok(name) = std::env::var("RLCORE_KERNELS") {
        let path = KernelPath::from_name(&name)
            .unwrap_or_else(|| panic!("RLCORE_KERNELS={name}: no such kernel path"));
        force_kernel_path(Some(path)).unwrap_or_else(|e| panic!("RLCORE_KERNELS={name}: {e}"));
    }
    kernel_path()
}
