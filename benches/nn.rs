//! Network kernels: median time and GFLOP/s of a batch-1 forward pass and of
//! one training step (forward, MSE, backward, Adam).
//!
//! Run with `cargo bench -p rlcore --bench nn`. FLOPs count one multiply and
//! one add per multiply-accumulate of the matrix products actually computed
//! (the input gradient of the first layer is not computed in a training
//! step, as a value network does not need it). Every buffer starts on a
//! 64-byte boundary, as the agents lay out their memory; the `+16B` rows
//! show a forward pass over buffers 16 bytes past one.

use rlcore::nn::{loss, Activation::*, MlpRef, MlpShape};
use rlcore::optim::{AdamConfig, Optimizer};
use rlcore::Rng;
use std::hint::black_box;
use std::time::Instant;

/// CPU time of the calling thread in nanoseconds (Linux's
/// `/proc/thread-self/schedstat`), which stays meaningful when other jobs
/// share the cores; `None` elsewhere.
fn cpu_ns() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// Medians over `rounds` rounds of the mean wall and CPU time per call of
/// `f`, in nanoseconds. Each round runs long enough (about 200 ms) for the
/// kernel's CPU accounting, which advances in scheduler ticks, to resolve it;
/// CPU time falls back to wall time where it cannot be read.
fn median_ns(rounds: usize, mut f: impl FnMut()) -> (f64, f64) {
    let probe = Instant::now();
    let mut calls = 0u64;
    while probe.elapsed().as_millis() < 20 {
        f();
        calls += 1;
    }
    let iters = (calls * 10).max(1);
    let (mut wall, mut cpu): (Vec<f64>, Vec<f64>) = (0..rounds)
        .map(|_| {
            let (start, cpu_start) = (Instant::now(), cpu_ns());
            for _ in 0..iters {
                f();
            }
            let w = start.elapsed().as_nanos() as f64 / iters as f64;
            let c = cpu_ns()
                .zip(cpu_start)
                .map_or(w, |(end, start)| (end - start) / iters as f64);
            (w, c)
        })
        .unzip();
    wall.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    (wall[rounds / 2], cpu[rounds / 2])
}

/// A zeroed buffer of `len` floats starting `offset` floats past a 64-byte
/// boundary (a cache line).
struct Buffer {
    store: Vec<f32>,
    start: usize,
    len: usize,
}

impl Buffer {
    fn new(len: usize, offset: usize) -> Self {
        let store = vec![0.0f32; len + 16 + offset];
        let start = (16 - (store.as_ptr() as usize / 4) % 16) % 16 + offset;
        Self { store, start, len }
    }
}

impl std::ops::Deref for Buffer {
    type Target = [f32];
    fn deref(&self) -> &[f32] {
        &self.store[self.start..self.start + self.len]
    }
}

impl std::ops::DerefMut for Buffer {
    fn deref_mut(&mut self) -> &mut [f32] {
        &mut self.store[self.start..self.start + self.len]
    }
}

fn macs(shape: &MlpShape) -> usize {
    (0..shape.depth())
        .map(|i| shape.layer_inputs(i) * shape.layers()[i].units)
        .sum()
}

fn forward(name: &str, shape: MlpShape, offset: usize) {
    if !selected("forward", name) {
        return;
    }
    let mut rng = Rng::new(1);
    let mut params = Buffer::new(shape.param_count(), offset);
    shape.init_params(&mut params, &mut rng).unwrap();
    let net = MlpRef::new(&shape, &params).unwrap();
    let x: Vec<f32> = (0..shape.inputs())
        .map(|_| rng.uniform_in(-1.0, 1.0))
        .collect();
    let mut out = vec![0.0; shape.outputs()];
    let mut scratch = Buffer::new(shape.scratch_len(1), offset);
    let (wall, cpu) = median_ns(15, || {
        net.predict(black_box(&x), 1, &mut out, &mut scratch)
            .unwrap();
        black_box(&out);
    });
    let flops = 2 * macs(&shape);
    println!(
        "forward  batch 1   {name:<14} {:>9.3} us wall {:>9.3} us cpu {:>6.1} GFLOP/s (cpu)",
        wall / 1e3,
        cpu / 1e3,
        flops as f64 / cpu
    );
}

fn train_step(name: &str, shape: MlpShape, batch: usize) {
    if !selected("train", name) {
        return;
    }
    let mut rng = Rng::new(2);
    let mut params = Buffer::new(shape.param_count(), 0);
    shape.init_params(&mut params, &mut rng).unwrap();
    let x: Vec<f32> = (0..batch * shape.inputs())
        .map(|_| rng.uniform_in(-1.0, 1.0))
        .collect();
    let y: Vec<f32> = (0..batch * shape.outputs())
        .map(|_| rng.uniform_in(-1.0, 1.0))
        .collect();
    let mut tape = Buffer::new(shape.tape_len(batch), 0);
    let mut grads = Buffer::new(shape.param_count(), 0);
    let mut grad_out = vec![0.0; batch * shape.outputs()];
    let opt = Optimizer::Adam(AdamConfig::default());
    let mut state = Buffer::new(opt.state_len(shape.param_count()), 0);
    let mut steps = 0;
    let (wall, cpu) = median_ns(15, || {
        let net = MlpRef::new(&shape, &params).unwrap();
        let out = net.forward_train(&x, batch, &mut tape, None).unwrap();
        loss::mse(out, &y, &mut grad_out).unwrap();
        grads.fill(0.0);
        net.backward(&x, batch, &mut tape, &grad_out, Some(&mut grads), None)
            .unwrap();
        opt.step(&mut params, &grads, &mut state, &mut steps)
            .unwrap();
    });
    let first = shape.inputs() * shape.layers()[0].units;
    let flops = 2 * batch * (3 * macs(&shape) - first);
    println!(
        "train    batch {batch:<3} {name:<14} {:>9.3} us wall {:>9.3} us cpu {:>6.1} GFLOP/s (cpu)",
        wall / 1e3,
        cpu / 1e3,
        flops as f64 / cpu
    );
}

/// What one core sustains on fused multiply-adds alone: twelve independent
/// chains of 16-lane FMAs on registers (no loads), the ceiling the kernels'
/// GFLOP/s are measured against.
#[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
fn fma_peak() {
    use std::arch::x86_64::{__m512, _mm512_add_ps, _mm512_fmadd_ps, _mm512_set1_ps};
    const CHAINS: usize = 12;
    const ROUNDS: usize = 1000;
    fn chains(a: __m512, b: __m512) -> __m512 {
        // Safety: AVX-512F is enabled at compile time (the cfg above); the
        // intrinsics touch registers only.
        unsafe {
            let mut acc = [_mm512_set1_ps(0.0); CHAINS];
            for _ in 0..ROUNDS {
                for lane in acc.iter_mut() {
                    *lane = _mm512_fmadd_ps(a, b, *lane);
                }
            }
            acc.iter()
                .fold(_mm512_set1_ps(0.0), |s, &v| _mm512_add_ps(s, v))
        }
    }
    // Safety: as above.
    let (a, b) = unsafe { (_mm512_set1_ps(0.999), _mm512_set1_ps(1e-9)) };
    let (_, cpu) = median_ns(15, || {
        black_box(chains(black_box(a), black_box(b)));
    });
    let flops = (CHAINS * ROUNDS * 16 * 2) as f64;
    println!(
        "FMA peak (12 chains of 16-lane FMAs, registers only)            {:>6.1} GFLOP/s (cpu)",
        flops / cpu
    );
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "avx512f")))]
fn fma_peak() {}

/// Whether a bench line is wanted: `cargo bench --bench nn -- train` runs
/// only the lines whose label contains `train` (cargo's own `--bench` flag
/// is skipped).
fn selected(kind: &str, name: &str) -> bool {
    let label = format!("{kind} {name}");
    std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .all(|filter| label.contains(&filter))
}

fn main() {
    const SMALL: MlpShape = MlpShape::new(4)
        .dense(12, Relu)
        .dense(24, Relu)
        .dense(2, Linear);
    const MID: MlpShape = MlpShape::new(4)
        .dense(64, Relu)
        .dense(64, Relu)
        .dense(2, Linear);
    const WIDE: MlpShape = MlpShape::new(8)
        .dense(256, Relu)
        .dense(256, Relu)
        .dense(4, Linear);
    println!(
        "rlcore {} network kernels (median of 15 rounds of about 200 ms)",
        rlcore::VERSION
    );
    if selected("fma", "peak") {
        fma_peak();
    }
    forward("4-64-64-2", MID, 0);
    forward("4-12-24-2", SMALL, 0);
    forward("8-256-256-4", WIDE, 0);
    // The same with every buffer 16 bytes past a cache line (where an
    // allocator that aligns to 16 bytes may put it).
    forward("4-64-64-2 +16B", MID, 4);
    forward("8-256-256-4 +16B", WIDE, 4);
    train_step("4-12-24-2", SMALL, 32);
    train_step("4-64-64-2", MID, 32);
    train_step("8-256-256-4", WIDE, 64);
}
