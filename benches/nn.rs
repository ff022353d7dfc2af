//! Network kernels: median time and GFLOP/s of a batch-1 forward pass and of
//! one training step (forward, MSE, backward, Adam).
//!
//! Run with `cargo bench -p rlcore --bench nn`. FLOPs count one multiply and
//! one add per multiply-accumulate of the matrix products actually computed
//! (the input gradient of the first layer is not computed in a training
//! step, as a value network does not need it). Every buffer starts on a
//! 64-byte boundary, as the agents lay out their memory; the `+16B` rows
//! show a forward pass over buffers 16 bytes past one.
//!
//! It first prints the kernel path that runs (`RLCORE_KERNELS=portable`,
//! `avx2`, `avx512` or `neon` forces another) and the core's fused
//! multiply-add peak on that path's vector width; each line then gives its
//! share of that peak.

use rlcore::linalg::KernelPath;
use rlcore::nn::{loss, Activation::*, MlpRef, MlpShape};
use rlcore::optim::{AdamConfig, Optimizer};
use rlcore::Rng;
use std::cell::Cell;
use std::hint::black_box;

mod common;

use common::time;

thread_local! {
    /// The FMA peak of the path that runs, in GFLOP/s.
    static PEAK: Cell<f64> = const { Cell::new(0.0) };
}

/// `GFLOP/s` and the share of the peak.
fn rate(gflops: f64) -> String {
    let peak = PEAK.with(Cell::get);
    format!(
        "{gflops:>6.1} GFLOP/s (cpu) {:>5.1}% of peak",
        100.0 * gflops / peak
    )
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
    let t = time(15, || {
        net.predict(black_box(&x), 1, &mut out, &mut scratch)
            .unwrap();
        black_box(&out);
    });
    let flops = 2 * macs(&shape);
    println!(
        "forward  batch 1   {name:<14} {:>9.3} us (median {:>9.3}) {}",
        t.cpu / 1e3,
        t.median_cpu / 1e3,
        rate(flops as f64 / t.cpu)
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
    let t = time(15, || {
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
        "train    batch {batch:<3} {name:<14} {:>9.3} us (median {:>9.3}) {}",
        t.cpu / 1e3,
        t.median_cpu / 1e3,
        rate(flops as f64 / t.cpu)
    );
}

/// Independent chains of fused multiply-adds per peak measurement: more
/// than latency × issue width on every core measured (Zen 4: 4 × 2).
const CHAINS: usize = 12;
/// Multiply-adds per chain per call.
const ROUNDS: usize = 1000;

/// What one core sustains on fused multiply-adds alone, on the vector
/// width of `path`: [`CHAINS`] independent chains on registers (no loads),
/// the ceiling the kernels' GFLOP/s are measured against. Returns GFLOP/s
/// and a description.
#[cfg(target_arch = "x86_64")]
fn fma_peak(path: KernelPath) -> (f64, String) {
    use std::arch::x86_64::*;
    #[target_feature(enable = "avx512f")]
    fn chains16(a: f32, b: f32) -> f32 {
        let (a, b) = (_mm512_set1_ps(a), _mm512_set1_ps(b));
        let mut acc = [_mm512_set1_ps(0.0); CHAINS];
        for _ in 0..ROUNDS {
            for lane in acc.iter_mut() {
                *lane = _mm512_fmadd_ps(a, b, *lane);
            }
        }
        _mm512_reduce_add_ps(
            acc.iter()
                .fold(_mm512_set1_ps(0.0), |s, &v| _mm512_add_ps(s, v)),
        )
    }
    #[target_feature(enable = "avx2,fma")]
    fn chains8(a: f32, b: f32) -> f32 {
        let (a, b) = (_mm256_set1_ps(a), _mm256_set1_ps(b));
        let mut acc = [_mm256_set1_ps(0.0); CHAINS];
        for _ in 0..ROUNDS {
            for lane in acc.iter_mut() {
                *lane = _mm256_fmadd_ps(a, b, *lane);
            }
        }
        let sum = acc
            .iter()
            .fold(_mm256_set1_ps(0.0), |s, &v| _mm256_add_ps(s, v));
        _mm_cvtss_f32(_mm256_castps256_ps128(sum))
    }
    // Safety: each path is run only where `is_available` found its
    // features on this CPU.
    let (lanes, cpu) = match path {
        KernelPath::Avx512 => (
            16,
            time(15, || unsafe {
                black_box(chains16(black_box(0.999), black_box(1e-9)));
            })
            .cpu,
        ),
        KernelPath::Avx2 => (
            8,
            time(15, || unsafe {
                black_box(chains8(black_box(0.999), black_box(1e-9)));
            })
            .cpu,
        ),
        _ => (
            1,
            time(15, || {
                black_box(scalar_chains(black_box(0.999), black_box(1e-9)));
            })
            .cpu,
        ),
    };
    let flops = (CHAINS * ROUNDS * lanes * 2) as f64;
    (flops / cpu, format!("{CHAINS} chains of {lanes}-lane FMAs"))
}

/// [`fma_peak`] on AArch64: four-lane `FMLA` or the scalar path's.
#[cfg(target_arch = "aarch64")]
fn fma_peak(path: KernelPath) -> (f64, String) {
    use std::arch::aarch64::*;
    fn chains4(a: f32, b: f32) -> f32 {
        let (a, b) = (vdupq_n_f32(a), vdupq_n_f32(b));
        let mut acc = [vdupq_n_f32(0.0); CHAINS];
        for _ in 0..ROUNDS {
            for lane in acc.iter_mut() {
                *lane = vfmaq_f32(*lane, a, b);
            }
        }
        vaddvq_f32(acc.iter().fold(vdupq_n_f32(0.0), |s, &v| vaddq_f32(s, v)))
    }
    let (lanes, cpu) = match path {
        KernelPath::Neon => (
            4,
            time(15, || {
                black_box(chains4(black_box(0.999), black_box(1e-9)));
            })
            .cpu,
        ),
        _ => (
            1,
            time(15, || {
                black_box(scalar_chains(black_box(0.999), black_box(1e-9)));
            })
            .cpu,
        ),
    };
    let flops = (CHAINS * ROUNDS * lanes * 2) as f64;
    (flops / cpu, format!("{CHAINS} chains of {lanes}-lane FMAs"))
}

/// [`fma_peak`] elsewhere: the scalar fused multiply-add of the portable
/// path.
#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
fn fma_peak(_: KernelPath) -> (f64, String) {
    let cpu = time(15, || {
        black_box(scalar_chains(black_box(0.999), black_box(1e-9)));
    })
    .cpu;
    let flops = (CHAINS * ROUNDS * 2) as f64;
    (flops / cpu, format!("{CHAINS} chains of scalar FMAs"))
}

/// Scalar chains through the portable path's fused multiply-add: libm's
/// `fmaf` on x86-64 (a call, then the FMA instruction where the CPU has
/// it), `f32::mul_add` elsewhere (the hardware instruction on AArch64).
fn scalar_chains(a: f32, b: f32) -> f32 {
    let mut acc = [0.0f32; CHAINS];
    for _ in 0..ROUNDS {
        for lane in acc.iter_mut() {
            #[cfg(target_arch = "x86_64")]
            {
                *lane = libm::fmaf(a, b, *lane);
            }
            #[cfg(not(target_arch = "x86_64"))]
            {
                *lane = a.mul_add(b, *lane);
            }
        }
    }
    acc.iter().sum()
}

/// One matrix product of the shapes a training step runs, alone:
/// `nn` is `C (m×n) += A (m×k)·B`, `tn` is `C += Aᵀ·B` with `A` stored
/// `k×m` (a weight gradient), `sum` is the column sums of `B (k×n)` (a
/// bias gradient).
fn product(kind: &str, m: usize, n: usize, k: usize) {
    let name = format!("{kind} {m}x{n}x{k}");
    if !selected("gemm", &name) {
        return;
    }
    let mut rng = Rng::new(3);
    let mut random = |len: usize| -> Buffer {
        let mut b = Buffer::new(len, 0);
        b.iter_mut().for_each(|v| *v = rng.uniform_in(-1.0, 1.0));
        b
    };
    let (a, b, mut c) = (random(m * k), random(k * n), random(m * n));
    let t = time(15, || {
        match kind {
            "nn" => rlcore::linalg::gemm_nn(m, n, k, black_box(&a), &b, &mut c),
            "tn" => rlcore::linalg::gemm_tn(m, n, k, black_box(&a), &b, &mut c),
            _ => rlcore::linalg::column_sums(n, k, black_box(&b), &mut c[..n]),
        }
        black_box(&c);
    });
    let flops = if kind == "sum" { n * k } else { 2 * m * n * k };
    println!(
        "gemm     {name:<24} {:>9.3} us {}",
        t.cpu / 1e3,
        rate(flops as f64 / t.cpu)
    );
}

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
    let path = common::kernel_path_from_env();
    println!(
        "rlcore {} network kernels (CPU time per call, fastest of 15 rounds of about 200 ms), kernel path {}",
        rlcore::VERSION,
        path.name()
    );
    let (peak, how) = fma_peak(path);
    println!(
        "FMA peak ({how}, registers only){:>width$.1} GFLOP/s (cpu)",
        peak,
        width = 60 - how.len()
    );
    PEAK.with(|p| p.set(peak));
    forward("4-64-64-2", MID, 0);
    forward("4-12-24-2", SMALL, 0);
    forward("8-256-256-4", WIDE, 0);
    // The same with every buffer 16 bytes past a cache line (where an
    // allocator that aligns to 16 bytes may put it).
    forward("4-64-64-2 +16B", MID, 4);
    forward("8-256-256-4 +16B", WIDE, 4);
    // The products of a 4-64-64-2 training step at batch 32, then of
    // larger networks.
    for (kind, m, n, k) in [
        ("nn", 32, 64, 4),
        ("nn", 32, 64, 64),
        ("nn", 32, 2, 64),
        ("tn", 4, 64, 32),
        ("tn", 64, 64, 32),
        ("tn", 64, 2, 32),
        ("nn", 32, 64, 2),
        ("sum", 1, 64, 32),
        ("sum", 1, 2, 32),
        ("nn", 64, 256, 256),
        ("tn", 256, 256, 64),
        // A TD3 update at RLtools' sizes (critic 4-64-64-1, batch 100).
        ("nn", 100, 64, 4),
        ("nn", 100, 64, 64),
        ("nn", 100, 1, 64),
        ("tn", 64, 64, 100),
        ("tn", 64, 1, 100),
        ("nn", 100, 64, 1),
        ("sum", 1, 64, 100),
    ] {
        product(kind, m, n, k);
    }
    train_step("4-12-24-2", SMALL, 32);
    train_step("4-64-64-2", MID, 32);
    train_step("8-256-256-4", WIDE, 64);
}
