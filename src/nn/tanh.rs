//! The hyperbolic tangent over a slice, bit for bit `libm::tanhf`, without
//! branches so that the compiler vectorises it.
//!
//! `libm::tanhf` (FreeBSD's `s_tanhf.c` through musl) picks one of five
//! formulas by the argument's magnitude and calls `expm1f`, which picks
//! among more by its own argument; one value at a time, that is about
//! 10 ns a call, and most of a PPO update's time with tanh networks. Here
//! every formula is computed for every value and the right one selected,
//! with the same operations in the same order (IEEE 754 additions,
//! multiplications and divisions, each rounded once: no fused
//! multiply-add), so each result has exactly `tanhf`'s bits; the three
//! formulas that divide by `t + 2` share one division (of the numerator
//! each would divide), and `1 + 0/|x|` is written without its division.
//! On the Zen 4 of `docs/speed.md`, a value takes 1.95 ns on the AVX-512
//! path and 3.3 ns on the AVX2 one (`libm::tanhf`: 9.9 ns). `expm1f` is
//! only needed on `[−0.52, 20]` here (`2|x|` for `|x| ≤ 10`, `−2|x|` for
//! `|x| ≤ 0.26`), which leaves out its overflow and large-negative cases.
//! The tests compare the two over a spread of every exponent and every
//! edge; `exhaustive` (ignored, a few minutes) over all 2³² inputs.

// The scalar targets use libm::tanhf itself.
#![cfg_attr(
    any(not(any(target_arch = "x86_64", target_arch = "aarch64")), miri),
    allow(dead_code)
)]

// expm1f's constants, by their bits.
const LN2_HI: f32 = f32::from_bits(0x3f31_7180);
const LN2_LO: f32 = f32::from_bits(0x3717_f7d1);
const INV_LN2: f32 = f32::from_bits(0x3fb8_aa3b);
#[allow(clippy::excessive_precision)] // as libm writes them
const Q1: f32 = -3.3333212137e-2;
#[allow(clippy::excessive_precision)]
const Q2: f32 = 1.5807170421e-3;

/// `libm::expm1f(x)` for `x` in `[−0.52, 20]`, without branches.
#[inline(always)]
fn expm1_small(x: f32) -> f32 {
    let hx = x.to_bits() & 0x7fff_ffff;
    let negative = x < 0.0;
    // Argument reduction: k = 0, ±1 (|x| < 1.5 ln 2), or rounded x / ln 2.
    let reduce = hx > 0x3eb1_7218;
    let near = hx < 0x3f85_1592;
    // k rounded by truncation, as libm's `as i32`, but without a saturating
    // conversion (which the compiler does one lane at a time): the far
    // case is only taken for 1.04 ≤ x ≤ 20, where the quotient is in
    // [2, 29.4], so clamping it to [0, 64] changes no lane that uses it,
    // and adding 2²³ leaves the integer in the low bits of the mantissa.
    const TWO_23: f32 = 8_388_608.0;
    let quotient = (INV_LN2 * x + if negative { -0.5 } else { 0.5 }).clamp(0.0, 64.0);
    let nearest = (quotient + TWO_23) - TWO_23;
    let truncated = if nearest > quotient {
        nearest - 1.0
    } else {
        nearest
    };
    let k_far = ((truncated + TWO_23).to_bits() - TWO_23.to_bits()) as i32;
    let k = if !reduce {
        0
    } else if near {
        if negative {
            -1
        } else {
            1
        }
    } else {
        k_far
    };
    let t = k as f32;
    let (hi, lo) = if near {
        if negative {
            (x + LN2_HI, -LN2_LO)
        } else {
            (x - LN2_HI, LN2_LO)
        }
    } else {
        (x - t * LN2_HI, t * LN2_LO)
    };
    let reduced = hi - lo;
    let c_reduced = (hi - reduced) - lo;
    let (x, c) = if reduce {
        (reduced, c_reduced)
    } else {
        (x, 0.0)
    };
    let hfx = 0.5 * x;
    let hxs = x * hfx;
    let r1 = 1.0 + hxs * (Q1 + hxs * Q2);
    let t3 = 3.0 - r1 * hfx;
    let e0 = hxs * ((r1 - t3) / (6.0 - x * t3));
    let k0 = x - (x * e0 - hxs);
    let e = (x * (e0 - c) - c) - hxs;
    let minus_one = 0.5 * (x - e) - 0.5;
    let one = if x < -0.25 {
        -2.0 * (e - (x + 0.5))
    } else {
        1.0 + 2.0 * (x - e)
    };
    // 2 ≤ k ≤ 29 on this range.
    let kc = k.clamp(1, 56);
    let twopk = f32::from_bits(((0x7f + kc) << 23) as u32);
    let uf = f32::from_bits(((0x7f - kc) << 23) as u32);
    let far = if kc < 23 {
        (x - e + (1.0 - uf)) * twopk
    } else {
        (x - (e + uf) + 1.0) * twopk
    };
    let value = match k {
        0 => k0,
        -1 => minus_one,
        1 => one,
        _ => far,
    };
    // |x| < 2^-25: x itself.
    if hx < 0x3300_0000 {
        x
    } else {
        value
    }
}

/// `libm::tanhf(x)`, bit for bit, without branches.
#[inline(always)]
pub(crate) fn tanh(x: f32) -> f32 {
    let bits = x.to_bits();
    let negative = (bits >> 31) != 0;
    let w = bits & 0x7fff_ffff;
    let ax = f32::from_bits(w);
    let mid = w > 0x3e82_c578;
    // expm1f's argument: 2|x| for |x| > 0.2554 (at most 20), else −2|x|.
    let arg = if mid { (2.0 * ax).min(20.0) } else { -2.0 * ax };
    let t = expm1_small(arg);
    // One division for the three formulas of tanhf that divide by t + 2:
    // 1 − 2/(t + 2), t/(t + 2) and −t/(t + 2) (negation is exact).
    let big = w > 0x3f0c_9f54;
    let numerator = if big {
        2.0
    } else if mid {
        t
    } else {
        -t
    };
    let quotient = numerator / (t + 2.0);
    let tt = if w > 0x4120_0000 {
        // |x| > 10, ±∞ or NaN: tanhf's 1 + 0/|x|, without its division
        // (a NaN comes out of both as the same quiet NaN).
        if ax.is_nan() {
            ax + 1.0
        } else {
            1.0
        }
    } else if big {
        1.0 - quotient
    } else if mid || w >= 0x0080_0000 {
        quotient
    } else {
        ax
    };
    if negative {
        -tt
    } else {
        tt
    }
}

/// `v = tanh(v)` for every value: vectorised where there are vectors (the
/// same bits as `libm::tanhf`, which the scalar targets keep: on a
/// Cortex-M computing every branch would cost more than taking one).
///
/// Under Miri too: it interprets every formula of every value, and the
/// vectorised form is safe code, with nothing for Miri to check.
pub(crate) fn tanh_in_place(values: &mut [f32]) {
    // Where there are no vectors the path is not looked up (a call the
    // firmware would otherwise link).
    #[cfg(all(any(target_arch = "x86_64", target_arch = "aarch64"), not(miri)))]
    let path = crate::linalg::kernel_path();
    #[cfg(any(not(any(target_arch = "x86_64", target_arch = "aarch64")), miri))]
    let path = crate::linalg::KernelPath::Portable;
    tanh_on(path, values);
}

/// [`tanh_in_place`] on the kernel path `path` (available on this CPU).
#[cfg_attr(
    any(not(any(target_arch = "x86_64", target_arch = "aarch64")), miri),
    allow(unused_variables)
)]
fn tanh_on(path: crate::linalg::KernelPath, values: &mut [f32]) {
    #[cfg(all(any(target_arch = "x86_64", target_arch = "aarch64"), not(miri)))]
    crate::linalg::simd::dispatch!([path] each(values: &mut [f32]));
    #[cfg(any(not(any(target_arch = "x86_64", target_arch = "aarch64")), miri))]
    values.iter_mut().for_each(|v| *v = libm::tanhf(*v));
}

#[cfg(all(any(target_arch = "x86_64", target_arch = "aarch64"), not(miri)))]
#[inline(always)]
fn each<I: crate::linalg::simd::Isa>(values: &mut [f32]) {
    for v in values.iter_mut() {
        *v = tanh(*v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(x: f32) {
        let (want, got) = (libm::tanhf(x), tanh(x));
        assert!(
            want.to_bits() == got.to_bits() || (want.is_nan() && got.is_nan()),
            "tanh({x:e} = {:#010x}): libm {want:e} ({:#010x}), here {got:e} ({:#010x})",
            x.to_bits(),
            want.to_bits(),
            got.to_bits()
        );
    }

    #[test]
    fn equals_libm_at_the_edges_and_across_every_exponent() {
        // Every 4099th bit pattern: every exponent, many mantissas, both signs.
        for bits in (0..=u32::MAX).step_by(4099) {
            same(f32::from_bits(bits));
        }
        // Each branch point of tanhf and expm1f, one ulp around it.
        for edge in [
            0x3e82_c578u32,
            0x3f0c_9f54,
            0x4120_0000,
            0x0080_0000,
            0x3300_0000 / 2 + 0x1f80_0000,
            0x3eb1_7218 / 2 + 0x1f00_0000,
            0x3f85_1592 / 2,
        ] {
            for bits in edge.saturating_sub(64)..=edge + 64 {
                same(f32::from_bits(bits));
                same(-f32::from_bits(bits));
            }
        }
        for x in [
            0.0,
            -0.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::MIN_POSITIVE,
            f32::MAX,
        ] {
            same(x);
        }
        // Where expm1f's argument crosses ±0.5 ln 2, 1.5 ln 2 and k = 23.
        let mut x = 0.0f32;
        while x < 10.5 {
            same(x);
            same(-x);
            x += 1.0 / 4096.0;
        }
    }

    #[test]
    fn the_slice_form_is_the_same() {
        let values: std::vec::Vec<f32> = (0..1000).map(|i| (i as f32 - 500.0) * 0.0137).collect();
        let want: std::vec::Vec<u32> = values.iter().map(|&v| libm::tanhf(v).to_bits()).collect();
        for path in available() {
            let mut got = values.clone();
            tanh_on(path, &mut got);
            let got: std::vec::Vec<u32> = got.iter().map(|v| v.to_bits()).collect();
            assert_eq!(got, want, "{path:?}");
        }
    }

    /// Every kernel path this CPU can run.
    fn available() -> impl Iterator<Item = crate::linalg::KernelPath> {
        crate::linalg::KernelPath::ALL
            .into_iter()
            .filter(|p| p.is_available())
    }

    /// All 2^32 inputs (run with `--ignored`; about two minutes a kernel
    /// path), one at a time and through the slice form on every kernel
    /// path this CPU runs.
    #[test]
    #[ignore]
    fn exhaustive() {
        let mut want = std::vec![0u32; 1 << 16];
        let mut values = std::vec![0.0f32; 1 << 16];
        for high in 0..=u16::MAX as u32 {
            let x = |low: usize| f32::from_bits(high << 16 | low as u32);
            for (low, w) in want.iter_mut().enumerate() {
                same(x(low));
                *w = libm::tanhf(x(low)).to_bits();
            }
            for path in available() {
                values
                    .iter_mut()
                    .enumerate()
                    .for_each(|(low, v)| *v = x(low));
                tanh_on(path, &mut values);
                for (low, (v, w)) in values.iter().zip(&want).enumerate() {
                    assert_eq!(v.to_bits(), *w, "{path:?}: tanh({:e})", x(low));
                }
            }
        }
    }
}
