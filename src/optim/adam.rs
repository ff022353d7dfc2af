//! Adam (Kingma & Ba 2015) with bias correction, and AdamW's decoupled
//! weight decay (Loshchilov & Hutter 2019).

use super::check_rate;
use crate::error::check_len;
use crate::linalg::simd::{dispatch, Isa, Scalar, Vector};
use crate::Error;

/// Hyperparameters of Adam.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdamConfig {
    /// Learning rate α.
    pub learning_rate: f32,
    /// Decay β₁ of the first moment, in `[0, 1)`.
    pub beta1: f32,
    /// Decay β₂ of the second moment, in `[0, 1)`.
    pub beta2: f32,
    /// ε added to the denominator, > 0.
    pub eps: f32,
    /// Decoupled weight decay λ (AdamW): `θ ← θ(1 − αλ)` before the step.
    pub weight_decay: f32,
}

impl Default for AdamConfig {
    /// Kingma & Ba's defaults: α = 10⁻³, β = (0.9, 0.999), ε = 10⁻⁸.
    fn default() -> Self {
        Self {
            learning_rate: 1e-3,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            weight_decay: 0.0,
        }
    }
}

impl AdamConfig {
    /// Checks the hyperparameters.
    pub fn validate(&self) -> Result<(), Error> {
        check_rate("learning_rate", self.learning_rate)?;
        check_rate("weight_decay", self.weight_decay)?;
        for (field, beta) in [("beta1", self.beta1), ("beta2", self.beta2)] {
            if !(0.0..1.0).contains(&beta) {
                return Err(Error::InvalidConfig {
                    field,
                    reason: "must be in [0, 1)",
                });
            }
        }
        if !(self.eps > 0.0 && self.eps.is_finite()) {
            return Err(Error::InvalidConfig {
                field: "eps",
                reason: "must be finite and > 0",
            });
        }
        Ok(())
    }
}

/// The constants of update number `t` (1 for the first): Kingma & Ba
/// (2015), Algorithm 1, with the bias corrections folded into the step
/// size as PyTorch does:
/// `θ ← θ − (α / (1 − β₁ᵗ)) · m / (√v / √(1 − β₂ᵗ) + ε)`.
pub(super) fn constants(c: &AdamConfig, t: u32) -> Constants {
    let correction1 = one_minus_pow(c.beta1, t);
    let correction2_sqrt = crate::linalg::simd::sqrtf(one_minus_pow(c.beta2, t));
    Constants {
        beta1: c.beta1,
        beta2: c.beta2,
        one_minus_beta1: 1.0 - c.beta1,
        one_minus_beta2: 1.0 - c.beta2,
        step_size: c.learning_rate / correction1,
        inv_correction2_sqrt: 1.0 / correction2_sqrt,
        eps: c.eps,
        decay: 1.0 - c.learning_rate * c.weight_decay,
        weight_decay: c.weight_decay != 0.0,
    }
}

/// Update number `t` in place.
pub(super) fn step(k: &Constants, params: &mut [f32], grads: &[f32], m: &mut [f32], v: &mut [f32]) {
    dispatch!(step_on(
        k: &Constants,
        params: &mut [f32],
        grads: &[f32],
        m: &mut [f32],
        v: &mut [f32],
    ))
}

/// [`step`] on one kernel path.
#[inline(always)]
fn step_on<I: Isa>(k: &Constants, params: &mut [f32], grads: &[f32], m: &mut [f32], v: &mut [f32]) {
    // The same operations in the same order for the vector body and the
    // scalar tail, so the bits do not depend on the vector width.
    let body = params.len() / I::Wide::LANES * I::Wide::LANES;
    let (p_body, p_tail) = params.split_at_mut(body);
    let (m_body, m_tail) = m.split_at_mut(body);
    let (v_body, v_tail) = v.split_at_mut(body);
    let (g_body, g_tail) = grads.split_at(body);
    commit::<I::Wide>(k, p_body, g_body, m_body, v_body);
    commit::<I::Lane>(k, p_tail, g_tail, m_tail, v_tail);
}

/// Computes update number `t` without applying it: `true` if every new
/// parameter and moment would be finite; the new parameters go to `out`
/// if given. The values are those [`step`] writes, bit for bit.
pub(super) fn preview(
    k: &Constants,
    params: &[f32],
    grads: &[f32],
    m: &[f32],
    v: &[f32],
    out: Option<&mut [f32]>,
) -> bool {
    dispatch!(preview_on(
        k: &Constants,
        params: &[f32],
        grads: &[f32],
        m: &[f32],
        v: &[f32],
        out: Option<&mut [f32]>,
    ) -> bool)
}

/// [`preview`] on one kernel path.
#[inline(always)]
fn preview_on<I: Isa>(
    k: &Constants,
    params: &[f32],
    grads: &[f32],
    m: &[f32],
    v: &[f32],
    out: Option<&mut [f32]>,
) -> bool {
    let body = params.len() / I::Wide::LANES * I::Wide::LANES;
    let (p_body, p_tail) = params.split_at(body);
    let (m_body, m_tail) = m.split_at(body);
    let (v_body, v_tail) = v.split_at(body);
    let (g_body, g_tail) = grads.split_at(body);
    if out.is_none() {
        let wide = scan::<I::Wide>(k, p_body, g_body, m_body, v_body);
        let tail = scan::<I::Lane>(k, p_tail, g_tail, m_tail, v_tail);
        if wide.merge(tail).proves_finite(k) {
            return true;
        }
    }
    let (o_body, o_tail) = match out {
        Some(out) => {
            let (a, b) = out.split_at_mut(body);
            (Some(a), Some(b))
        }
        None => (None, None),
    };
    let body_finite = check::<I::Wide>(k, p_body, g_body, m_body, v_body, o_body);
    let tail_finite = check::<I::Lane>(k, p_tail, g_tail, m_tail, v_tail, o_tail);
    body_finite && tail_finite
}

/// `1 − base^exp` for `base` in `[0, 1)`, with `base^exp` by binary
/// exponentiation: about 2·log₂(exp) multiplies, a fraction of `powf`'s
/// cost, and the same bits on every target.
///
/// The loop stops early once the answer is known to be exactly 1: when a
/// square `s` is below 2⁻²⁵ and some bit of `exp` is still to come, the
/// power will be multiplied by `s` or a square of it, and a correctly
/// rounded product of factors in `[0, 1]` is at most each factor, so the
/// power ends below 2⁻²⁵ and `1 − base^exp` rounds to 1 (the f32 values
/// below 1 are 2⁻²⁴ apart). Late in training that skips most of the loop,
/// including the squares that underflow, which x86 handles slowly.
fn one_minus_pow(base: f32, mut exp: u32) -> f32 {
    /// 2⁻²⁵.
    const NEGLIGIBLE: f32 = 1.0 / 33_554_432.0;
    let (mut result, mut square) = (1.0f32, base);
    while exp > 0 {
        if exp & 1 == 1 {
            result *= square;
        }
        square *= square;
        exp >>= 1;
        if exp > 0 && square < NEGLIGIBLE {
            return 1.0;
        }
    }
    1.0 - result
}

/// The values every parameter's update shares, computed once per step.
pub(super) struct Constants {
    beta1: f32,
    beta2: f32,
    one_minus_beta1: f32,
    one_minus_beta2: f32,
    step_size: f32,
    inv_correction2_sqrt: f32,
    eps: f32,
    decay: f32,
    weight_decay: bool,
}

/// The first half of one vector of the update: the decayed parameters and
/// the new moments. [`update`] and [`scan`] both call this, so they agree
/// bit for bit.
#[inline(always)]
fn moments<V: Vector>(k: &Constants, p: V, g: V, m: V, v: V) -> (V, V, V) {
    let splat = V::splat;
    let mut p = p;
    if k.weight_decay {
        p = p.mul(splat(k.decay));
    }
    // Moments of parameters whose gradients stay at zero decay into
    // subnormal numbers, which cost x86 a microcode assist on every
    // operation; below f32::MIN_POSITIVE they no longer change the
    // step, so they are flushed to zero (the same on every target).
    let m = splat(k.beta1)
        .mul(m)
        .add(splat(k.one_minus_beta1).mul(g))
        .flush_subnormal();
    let v = splat(k.beta2)
        .mul(v)
        .add(splat(k.one_minus_beta2).mul(g.mul(g)))
        .flush_subnormal();
    (p, m, v)
}

/// One vector of the update: the new parameters and moments from the old
/// ones and the gradient. Every pass calls this, so they agree bit for bit.
#[inline(always)]
fn update<V: Vector>(k: &Constants, p: V, g: V, m: V, v: V) -> (V, V, V) {
    let splat = V::splat;
    let (p, m, v) = moments(k, p, g, m, v);
    let denom = v
        .sqrt()
        .mul(splat(k.inv_correction2_sqrt))
        .add(splat(k.eps));
    let p = p.sub(splat(k.step_size).mul(m.div(denom)));
    (p, m, v)
}

#[inline(always)]
fn commit<V: Vector>(
    k: &Constants,
    params: &mut [f32],
    grads: &[f32],
    m: &mut [f32],
    v: &mut [f32],
) {
    let n = V::LANES;
    for (((p, g), m), v) in params
        .chunks_exact_mut(n)
        .zip(grads.chunks_exact(n))
        .zip(m.chunks_exact_mut(n))
        .zip(v.chunks_exact_mut(n))
    {
        let (pv, mv, vv) = update(k, V::load(p), V::load(g), V::load(m), V::load(v));
        pv.store(p);
        mv.store(m);
        vv.store(v);
    }
}

/// `true` if every value `commit` would write is finite (a non-finite
/// value times zero is NaN, a finite one ±0); writes the new parameters to
/// `out` if given.
#[inline(always)]
fn check<V: Vector>(
    k: &Constants,
    params: &[f32],
    grads: &[f32],
    m: &[f32],
    v: &[f32],
    mut out: Option<&mut [f32]>,
) -> bool {
    let n = V::LANES;
    let zero = V::splat(0.0);
    let mut acc = zero;
    for (i, (((p, g), m), v)) in params
        .chunks_exact(n)
        .zip(grads.chunks_exact(n))
        .zip(m.chunks_exact(n))
        .zip(v.chunks_exact(n))
        .enumerate()
    {
        let (pv, mv, vv) = update(k, V::load(p), V::load(g), V::load(m), V::load(v));
        acc = acc.add(pv.mul(zero)).add(mv.mul(zero)).add(vv.mul(zero));
        if let Some(out) = out.as_deref_mut() {
            pv.store(&mut out[i * n..]);
        }
    }
    crate::linalg::simd::all_zero(acc)
}

/// What [`scan`] found over some parameters: the largest bit patterns (read
/// as unsigned integers) of the decayed parameters' and the new first
/// moments' magnitudes, and of the new second moments themselves. A bit
/// pattern below infinity's (`0x7f80_0000`) is a finite value, and on
/// magnitudes the integer order is the float order, so each pattern is the
/// largest magnitude when every value is finite, and says which values are
/// not; a second moment with its sign bit set (negative, or −0) counts as
/// not finite, which is only ever more cautious.
struct Scan {
    max_p: u32,
    max_m: u32,
    max_v: u32,
}

impl Scan {
    fn merge(self, other: Scan) -> Scan {
        Scan {
            max_p: self.max_p.max(other.max_p),
            max_m: self.max_m.max(other.max_m),
            max_v: self.max_v.max(other.max_v),
        }
    }

    /// `true` if every value the step writes is certainly finite; `false`
    /// if that is not certain (the exact [`check`] then decides).
    ///
    /// The moments and decayed parameters are finite, and each new second
    /// moment is ≥ +0, so each denominator `√v·c + ε` rounds to at least
    /// `ε > 0`; as correctly rounded operations are monotonic,
    /// `|m / denom| ≤ fl(M / ε)`, the step's magnitude is at most
    /// `T = fl(|s|·fl(M / ε))` and every new parameter's at most
    /// `fl(P + T)`, where `M` and `P` are the largest `|m|` and decayed
    /// `|p|`. That bound being finite proves every new parameter finite,
    /// without the square roots and divisions of the step.
    fn proves_finite(&self, k: &Constants) -> bool {
        const INFINITY: u32 = 0x7f80_0000;
        let finite = self.max_p < INFINITY && self.max_m < INFINITY && self.max_v < INFINITY;
        if !(finite && k.eps > 0.0) {
            return false;
        }
        let (max_p, max_m) = (f32::from_bits(self.max_p), f32::from_bits(self.max_m));
        let step = Scalar(k.step_size).abs().0 * (max_m / k.eps);
        (max_p + step).is_finite()
    }
}

/// The largest lane of a vector, its bit patterns read as unsigned integers.
#[inline(always)]
fn max_lane_bits<V: Vector>(x: V) -> u32 {
    let mut lanes = [0.0f32; 16];
    x.store(&mut lanes);
    lanes[..V::LANES].iter().fold(0, |a, &b| a.max(b.to_bits()))
}

/// The cheap half of [`check`]: the moments and decayed parameters of the
/// update and the magnitudes that bound the rest (see
/// [`Scan::proves_finite`]). Integer maxima have no long dependency chain,
/// so the pass runs at the speed of its loads and multiplies.
#[inline(always)]
fn scan<V: Vector>(k: &Constants, params: &[f32], grads: &[f32], m: &[f32], v: &[f32]) -> Scan {
    let n = V::LANES;
    let zero = V::splat(0.0);
    let (mut max_p, mut max_m, mut max_v) = (zero, zero, zero);
    for (((p, g), m), v) in params
        .chunks_exact(n)
        .zip(grads.chunks_exact(n))
        .zip(m.chunks_exact(n))
        .zip(v.chunks_exact(n))
    {
        let (pv, mv, vv) = moments(k, V::load(p), V::load(g), V::load(m), V::load(v));
        max_p = max_p.max_bits(pv.abs());
        max_m = max_m.max_bits(mv.abs());
        max_v = max_v.max_bits(vv);
    }
    Scan {
        max_p: max_lane_bits(max_p),
        max_m: max_lane_bits(max_m),
        max_v: max_lane_bits(max_v),
    }
}

/// Adam with fixed-size moment state for `PARAMS` parameters.
///
/// ```
/// use rlcore::optim::{Adam, AdamConfig};
/// let mut opt = Adam::<1>::new(AdamConfig::default()).unwrap();
/// let mut p = [0.5];
/// opt.step(&mut p, &[3.0]).unwrap();
/// // The first bias-corrected step moves each parameter by about α.
/// assert!((p[0] - (0.5 - 1e-3)).abs() < 1e-6);
/// ```
#[derive(Clone, Debug)]
pub struct Adam<const PARAMS: usize> {
    config: AdamConfig,
    steps: u32,
    m: [f32; PARAMS],
    v: [f32; PARAMS],
}

impl<const PARAMS: usize> Adam<PARAMS> {
    /// An optimizer with zero moments.
    pub fn new(config: AdamConfig) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self {
            config,
            steps: 0,
            m: [0.0; PARAMS],
            v: [0.0; PARAMS],
        })
    }

    /// The hyperparameters (mutable, for schedules).
    pub fn config_mut(&mut self) -> &mut AdamConfig {
        &mut self.config
    }

    /// Updates made so far.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// One update; an update that would leave a non-finite parameter or
    /// moment (non-finite gradients, or finite ones whose square
    /// overflows) is refused with [`Error::Diverged`] and changes nothing.
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) -> Result<(), Error> {
        check_len("params", PARAMS, params.len())?;
        check_len("grads", PARAMS, grads.len())?;
        let t = self.steps.saturating_add(1);
        let k = constants(&self.config, t);
        if !preview(&k, params, grads, &self.m, &self.v, None) {
            return Err(Error::Diverged);
        }
        self.steps = t;
        step(&k, params, grads, &mut self.m, &mut self.v);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::Optimizer;
    use std::vec;
    use std::vec::Vec;

    /// Every kernel path this CPU runs gives the portable path's bits, for
    /// the step and for its preview, over lengths that leave every tail
    /// and with weight decay, gradients of every size, zero moments that
    /// become subnormal and a non-finite gradient.
    #[test]
    fn every_path_gives_the_same_bits() {
        use crate::linalg::KernelPath;
        let c = AdamConfig {
            weight_decay: 0.01,
            ..AdamConfig::default()
        };
        let mut rng = crate::Rng::new(8);
        for len in [1usize, 7, 8, 15, 16, 17, 33, 100] {
            let p0: Vec<f32> = (0..len).map(|_| rng.uniform_in(-2.0, 2.0)).collect();
            let mut g: Vec<f32> = (0..len)
                .map(|i| rng.uniform_in(-1.0, 1.0) * [1e-30, 1.0, 1e20][i % 3])
                .collect();
            if len > 10 {
                g[len / 2] = f32::INFINITY;
            }
            let m0: Vec<f32> = (0..len).map(|i| [0.0, 1e-37][i % 2]).collect();
            let v0: Vec<f32> = (0..len).map(|_| rng.uniform_in(0.0, 1.0)).collect();
            let run = |path: KernelPath, t: u32| {
                let k = constants(&c, t);
                let (mut p, mut m, mut v) = (p0.clone(), m0.clone(), v0.clone());
                let mut out = vec![0.0; len];
                let finite = {
                    let (k, params, grads, m, v, out) =
                        (&k, &p0[..], &g[..], &m0[..], &v0[..], Some(&mut out[..]));
                    dispatch!([path] preview_on(
                        k: &Constants,
                        params: &[f32],
                        grads: &[f32],
                        m: &[f32],
                        v: &[f32],
                        out: Option<&mut [f32]>,
                    ) -> bool)
                };
                {
                    let (k, params, grads, m, v) = (&k, &mut p[..], &g[..], &mut m[..], &mut v[..]);
                    dispatch!([path] step_on(
                        k: &Constants,
                        params: &mut [f32],
                        grads: &[f32],
                        m: &mut [f32],
                        v: &mut [f32],
                    ));
                }
                let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<u32>>();
                (finite, bits(&out), bits(&p), bits(&m), bits(&v))
            };
            for t in [1, 2, 1000] {
                let want = run(KernelPath::Portable, t);
                for path in KernelPath::ALL.into_iter().filter(|p| p.is_available()) {
                    assert_eq!(run(path, t), want, "{} len {len} t {t}", path.name());
                }
            }
        }
    }

    /// Two steps worked out by hand with α = 0.1, β = (0.5, 0.75), ε = 0,
    /// g = 2 then −1:
    /// t=1: m = 1, v = 1, m̂ = 1/0.5 = 2, v̂ = 1/0.25 = 4 → θ = 1 − 0.1·2/2 = 0.9.
    /// t=2: m = 0.5 − 0.5 = 0, so θ stays 0.9; v = 0.75 + 0.25 = 1.
    /// t=3 with g = 1: m = 0.5, v = 1, m̂ = 0.5/0.875, v̂ = 1/(1 − 0.421875)
    /// → θ = 0.9 − 0.1·(0.5/0.875)/√(1/0.578125).
    #[test]
    fn steps_by_hand() {
        let c = AdamConfig {
            learning_rate: 0.1,
            beta1: 0.5,
            beta2: 0.75,
            eps: 1e-30,
            weight_decay: 0.0,
        };
        let mut opt = Adam::<1>::new(c).unwrap();
        let mut p = [1.0f32];
        opt.step(&mut p, &[2.0]).unwrap();
        assert!((p[0] - 0.9).abs() < 1e-6, "{}", p[0]);
        opt.step(&mut p, &[-1.0]).unwrap();
        assert!((p[0] - 0.9).abs() < 1e-6, "{}", p[0]);
        opt.step(&mut p, &[1.0]).unwrap();
        let want = 0.9 - 0.1 * (0.5 / 0.875) / (1.0f64 / 0.578_125).sqrt();
        assert!((f64::from(p[0]) - want).abs() < 1e-6, "{} vs {want}", p[0]);
        assert_eq!(opt.steps(), 3);
    }

    /// The bias corrections `1 − βᵗ` from the binary power stay within
    /// 10⁻⁴ (relative; f32 `powf` does no better at small t, where `1 − βᵗ`
    /// cancels) of the exact values: rounding accumulates in `βᵗ` only where
    /// `βᵗ` is already too small to matter against 1.
    #[test]
    fn bias_corrections_are_accurate() {
        for t in [1u32, 2, 3, 10, 100, 1000, 12_345, 1_000_000] {
            for base in [0.9f32, 0.999, 0.5] {
                let want = 1.0 - f64::from(base).powi(t as i32);
                let got = f64::from(one_minus_pow(base, t));
                assert!(
                    (got - want).abs() <= 1e-4 * want,
                    "1 - {base}^{t}: {got} vs {want}"
                );
            }
        }
        assert_eq!(one_minus_pow(0.9, 0), 0.0);
        // Stopping once the answer is known gives the full loop's bits.
        let full = |base: f32, mut exp: u32| {
            let (mut result, mut square) = (1.0f32, base);
            while exp > 0 {
                if exp & 1 == 1 {
                    result *= square;
                }
                square *= square;
                exp >>= 1;
            }
            result
        };
        let mut rng = crate::Rng::new(7);
        let bases = [
            0.9f32,
            0.999,
            0.5,
            0.0,
            -0.0,
            1e-30,
            0.999_999_94,
            0.99,
            0.98,
        ];
        let random: std::vec::Vec<f32> = (0..200).map(|_| rng.uniform()).collect();
        for base in bases.into_iter().chain(random) {
            let mut exps = std::vec![1u32, 2, 3, 7, 64, 1000, 12_345, 1_000_000, u32::MAX];
            exps.extend((0..32).map(|b| 1u32 << b));
            exps.extend((0..300).map(|_| rng.below(1 << 20)));
            exps.extend((0..50).map(|_| rng.next_u32()));
            for t in exps {
                assert_eq!(
                    one_minus_pow(base, t).to_bits(),
                    (1.0 - full(base, t)).to_bits(),
                    "1 - {base}^{t}"
                );
            }
        }
    }

    /// Without bias correction (the seed's version) the first step would be
    /// α·m/√v = α·(1−β₁)/√(1−β₂) ≈ 3.16α; with it, α.
    #[test]
    fn first_step_is_learning_rate_sized() {
        let mut opt = Adam::<3>::new(AdamConfig::default()).unwrap();
        let mut p = [0.0f32; 3];
        opt.step(&mut p, &[10.0, -0.01, 1e-3]).unwrap();
        for (x, sign) in p.iter().zip([-1.0f32, 1.0, -1.0]) {
            assert!((x - sign * 1e-3).abs() < 2e-6, "{x}");
        }
    }

    #[test]
    fn decoupled_weight_decay_and_state_layout() {
        let c = AdamConfig {
            weight_decay: 0.1,
            ..AdamConfig::default()
        };
        let mut typed = Adam::<2>::new(c).unwrap();
        let mut a = [1.0f32, -2.0];
        let mut b = a;
        let opt = Optimizer::Adam(c);
        let mut state = [0.0f32; 4];
        let mut steps = 0;
        for g in [[0.5f32, 0.0], [0.25, -1.0]] {
            typed.step(&mut a, &g).unwrap();
            opt.step(&mut b, &g, &mut state, &mut steps).unwrap();
        }
        assert_eq!(a, b);
        // Zero gradient on the first parameter's second step still decays it.
        let before = a[0];
        typed.step(&mut a, &[0.0, 0.0]).unwrap();
        assert!(a[0] < before);
        assert!(Adam::<1>::new(AdamConfig { beta2: 1.0, ..c }).is_err());
        assert!(Adam::<1>::new(AdamConfig { eps: 0.0, ..c }).is_err());
        let mut p = [1.0f32];
        let mut opt = Adam::<1>::new(c).unwrap();
        assert_eq!(opt.step(&mut p, &[f32::NAN]), Err(Error::Diverged));
        assert_eq!((p[0], opt.steps()), (1.0, 0));
    }

    /// A finite gradient whose square overflows (3·10¹⁹) would leave an
    /// infinite second moment, and with it a parameter that never moves
    /// again (m/∞ = 0); a step past f32::MAX (α = 10³⁸) would leave an infinite
    /// parameter. Both are refused, changing nothing. A staged step writes
    /// the parameters the step then writes, bit for bit, over a length with
    /// a vector body and a scalar tail.
    #[test]
    fn overflowing_steps_are_refused_and_staging_matches() {
        let opt = Optimizer::Adam(AdamConfig {
            learning_rate: 0.1,
            ..AdamConfig::default()
        });
        let mut p = [0.5f32, -0.25];
        let mut state = [0.0f32; 4];
        let mut steps = 0;
        assert_eq!(
            opt.step(&mut p, &[3e19, 1.0], &mut state, &mut steps),
            Err(Error::Diverged)
        );
        assert_eq!((p, state, steps), ([0.5, -0.25], [0.0; 4], 0));
        // Adam's steps are about α long: past f32::MAX only with a huge α.
        let huge = Optimizer::Adam(AdamConfig {
            learning_rate: 1e38,
            ..AdamConfig::default()
        });
        let mut big = [f32::MAX, 0.0];
        assert_eq!(
            huge.step(&mut big, &[-1.0, 1.0], &mut state, &mut steps),
            Err(Error::Diverged)
        );
        assert_eq!((big, state, steps), ([f32::MAX, 0.0], [0.0; 4], 0));
        let mut typed = Adam::<2>::new(AdamConfig::default()).unwrap();
        assert_eq!(typed.step(&mut p, &[3e19, 1.0]), Err(Error::Diverged));
        assert_eq!((p, typed.steps()), ([0.5, -0.25], 0));

        // The cheap bound (|step| ≤ |s|·max|m|/ε) overflows here although
        // the step (about α = 10³⁵) does not: the exact check accepts it.
        let large = Optimizer::Adam(AdamConfig {
            learning_rate: 1e35,
            ..AdamConfig::default()
        });
        let mut q = [0.0f32, 1.0];
        let mut state = [0.0f32; 4];
        let mut steps = 0;
        large
            .step(&mut q, &[1.0, -1.0], &mut state, &mut steps)
            .unwrap();
        assert!(q.iter().all(|x| x.is_finite() && x.abs() > 1e34), "{q:?}");
        // A negative second moment (a corrupt state) gives NaN: refused.
        let mut state = [0.0f32, 0.0, -1.0, 0.0];
        let mut steps = 0;
        assert_eq!(
            opt.step(&mut p, &[0.0, 0.0], &mut state, &mut steps),
            Err(Error::Diverged)
        );

        let n = 37;
        let mut params: Vec<f32> = (0..n).map(|i| (i as f32 * 0.37).sin()).collect();
        let grads: Vec<f32> = (0..n).map(|i| (i as f32 * 1.3).cos()).collect();
        let mut state = vec![0.0f32; 2 * n];
        let mut steps = 0;
        for _ in 0..3 {
            let mut staged = vec![0.0f32; n];
            opt.stage(&params, &grads, &state, steps, Some(&mut staged))
                .unwrap();
            opt.step(&mut params, &grads, &mut state, &mut steps)
                .unwrap();
            assert!(staged
                .iter()
                .zip(&params)
                .all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }

    /// Non-finite values anywhere in a length with a vector body and a
    /// scalar tail, in every array the step reads, are refused, and the
    /// refusal changes nothing.
    #[test]
    fn non_finite_values_anywhere_are_refused() {
        let opt = Optimizer::Adam(AdamConfig::default());
        let n = 37;
        let params: Vec<f32> = (0..n).map(|i| (i as f32 * 0.37).sin()).collect();
        let grads: Vec<f32> = (0..n).map(|i| (i as f32 * 1.3).cos()).collect();
        let state: Vec<f32> = (0..2 * n).map(|i| (i as f32 * 0.1).sin().abs()).collect();
        for at in [0, 3, 17, 31, 36] {
            for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -f32::NAN] {
                // (array, value): params, grads, first moment, second moment.
                for array in 0..4 {
                    let (mut p, mut g, mut s) = (params.clone(), grads.clone(), state.clone());
                    match array {
                        0 => p[at] = bad,
                        1 => g[at] = bad,
                        2 => s[at] = bad,
                        _ => s[n + at] = bad,
                    }
                    let (p0, s0) = (p.clone(), s.clone());
                    let mut steps = 5;
                    assert_eq!(
                        opt.step(&mut p, &g, &mut s, &mut steps),
                        Err(Error::Diverged),
                        "{bad} in array {array} at {at}"
                    );
                    assert_eq!(steps, 5);
                    assert!(p.iter().zip(&p0).all(|(a, b)| a.to_bits() == b.to_bits()));
                    assert!(s.iter().zip(&s0).all(|(a, b)| a.to_bits() == b.to_bits()));
                }
            }
            // A negative second moment gives a NaN square root: refused.
            let (mut p, mut s) = (params.clone(), state.clone());
            s[n + at] = -1.0;
            let mut steps = 5;
            assert_eq!(
                opt.step(&mut p, &grads, &mut s, &mut steps),
                Err(Error::Diverged)
            );
            // −0 is a valid second moment (the cheap bound declines it and
            // the exact check accepts it).
            s[n + at] = -0.0;
            opt.step(&mut p, &grads, &mut s, &mut steps).unwrap();
            assert_eq!(steps, 6);
        }
        let (mut p, mut s) = (params.clone(), state.clone());
        let mut steps = 5;
        opt.step(&mut p, &grads, &mut s, &mut steps).unwrap();
        assert!(p.iter().all(|x| x.is_finite()));
    }
}
