//! numpy's scalar arithmetic, where it differs from the obvious Rust.
//!
//! Gymnasium's environments compute with numpy scalars (`np.float64`,
//! `np.float32`) mixed with Python floats. Three things there do not round
//! the way `x * x` or `x.cos()` would, and bit-exact ports must follow them:
//!
//! - `x ** 2` on a numpy scalar calls libm's `pow` (`powf` for float32),
//!   which is not always the correctly rounded `x * x`: on this machine's
//!   glibc, `np.float64(x) ** 2 != x * x` for about one `x` in a thousand.
//! - `%` on floats is numpy's `npy_divmod`: C `fmod`, then moved into the
//!   divisor's sign.
//! - `np.sin` / `np.cos` on float32 use numpy's own vectorised algorithm
//!   (`numpy/_core/src/umath/loops_trigonometric.dispatch.cpp`: Cody-Waite
//!   range reduction and minimax polynomials with fused multiply-adds), not
//!   libm's `sinf` / `cosf`; it differs from the correctly rounded value for
//!   about one float32 in 80,000 in `[0, 0.1]`. Float64 `np.sin` / `np.cos`
//!   call libm on x86-64, as Rust's `f64::sin` / `f64::cos` do.
//!
//! Mixing a numpy float32 with a Python float (NEP 50, numpy 2) first rounds
//! the Python float to float32 and then computes in float32; the ports write
//! that out with `f32` constants.

use core::hint::black_box;

/// `np.float64(x) ** 2`: libm `pow(x, 2.0)`.
///
/// The exponent goes through [`black_box`] because LLVM rewrites
/// `pow(x, 2.0)` into `x * x`, which is exactly the difference that matters.
#[inline]
pub fn pow2_f64(x: f64) -> f64 {
    x.powf(black_box(2.0))
}

/// `np.float32(x) ** 2`: libm `powf(x, 2.0f)`.
#[inline]
pub fn pow2_f32(x: f32) -> f32 {
    x.powf(black_box(2.0))
}

/// numpy's (and Python's) float remainder: the result has the divisor's sign.
#[inline]
pub fn remainder(a: f64, b: f64) -> f64 {
    let modulo = a % b;
    if modulo != 0.0 && ((b < 0.0) != (modulo < 0.0)) {
        modulo + b
    } else if modulo == 0.0 {
        0.0f64.copysign(b)
    } else {
        modulo
    }
}

/// Which function [`sincos_f32`] evaluates.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Trig {
    Sin,
    Cos,
}

/// `np.sin(np.float32(x))`.
#[inline]
pub fn sin_f32(x: f32) -> f32 {
    sincos_f32(x, Trig::Sin)
}

/// `np.cos(np.float32(x))`.
#[inline]
pub fn cos_f32(x: f32) -> f32 {
    sincos_f32(x, Trig::Cos)
}

/// numpy's float32 sine and cosine (`simd_sincos_f32`), one lane at a time.
///
/// Reduce `x` by the nearest multiple of pi/2 in three fused steps
/// (Cody-Waite), evaluate both polynomials on the reduced argument, and pick
/// and sign one by the quadrant. Beyond the range where the three-step
/// reduction stays accurate, numpy calls libm, and so does this.
fn sincos_f32(x: f32, op: Trig) -> f32 {
    const TWO_OVER_PI: f32 = f32::from_bits(0x3f22_f983); // 0x1.45f306p-1
    const PIO2_HIGH: f32 = -f32::from_bits(0x3fc9_0fd8); // 0x1.921fb0p+0
    const PIO2_MED: f32 = -f32::from_bits(0x34a8_885a); // 0x1.5110b4p-22
    const PIO2_LOW: f32 = -f32::from_bits(0x27c2_34c4); // 0x1.846988p-48
                                                        // Adding and subtracting 1.5 * 2^23 rounds to the nearest integer.
    const RINT_MAGIC: f32 = 12_582_912.0;
    // numpy's 117435.992f and 71476.0625f.
    let max_cody = match op {
        Trig::Sin => f32::from_bits(0x47e5_5dff),
        Trig::Cos => f32::from_bits(0x478b_9a08),
    };
    if x.is_nan() {
        return f32::NAN;
    }
    if x.abs() > max_cody {
        return match op {
            Trig::Sin => x.sin(),
            Trig::Cos => x.cos(),
        };
    }
    let quadrant = (x * TWO_OVER_PI + RINT_MAGIC) - RINT_MAGIC;
    let mut reduced = quadrant.mul_add(PIO2_HIGH, x);
    reduced = quadrant.mul_add(PIO2_MED, reduced);
    reduced = quadrant.mul_add(PIO2_LOW, reduced);
    let reduced2 = reduced * reduced;

    let cos = cosine_poly(reduced2);
    let sin = sine_poly(reduced, reduced2);

    let mut iquadrant = quadrant as i32;
    if op == Trig::Cos {
        iquadrant += 1;
    }
    let value = if iquadrant & 1 == 0 { sin } else { cos };
    if iquadrant & 2 == 2 {
        0.0 - value
    } else {
        value
    }
}

/// cos on [-pi/4, pi/4], numpy's coefficients.
#[inline]
fn cosine_poly(x2: f32) -> f32 {
    let c8 = f32::from_bits(0x37cc_730b); // 0x1.98e616p-16
    let c6 = -f32::from_bits(0x3ab6_036e); // 0x1.6c06dcp-10
    let c4 = f32::from_bits(0x3d2a_aa9e); // 0x1.55553cp-5
    let c2 = -0.5f32;
    let c0 = 1.0f32;
    let mut r = c8.mul_add(x2, c6);
    r = r.mul_add(x2, c4);
    r = r.mul_add(x2, c2);
    r.mul_add(x2, c0)
}

/// sin on [-pi/4, pi/4], numpy's coefficients (after T. Myklebust).
#[inline]
fn sine_poly(x: f32, x2: f32) -> f32 {
    let c9 = f32::from_bits(0x363e_9dde); // 0x1.7d3bbcp-19
    let c7 = -f32::from_bits(0x3950_35dd); // 0x1.a06bbap-13
    let c5 = f32::from_bits(0x3c08_88cd); // 0x1.11119ap-7
    let c3 = -f32::from_bits(0x3e2a_aaab); // 0x1.555556p-3
    let mut r = c9.mul_add(x2, c7);
    r = r.mul_add(x2, c5);
    r = r.mul_add(x2, c3);
    r = r.mul_add(x2, 0.0);
    r.mul_add(x, x)
}

#[cfg(test)]
mod tests {
    use super::*;

    // (x, numpy's result) as float32 bits, printed by numpy 2.4.6 on this
    // machine: uniform float32 samples from [-0.1, 0.1], [0.5, 4] and
    // [-100, 100] for which `np.cos(x) != np.float32(np.cos(np.float64(x)))`
    // (the first few of each range, so that correct rounding would fail
    // them), then ordinary values and two beyond the Cody-Waite range.
    const COS_CASES: [(f32, f32); 16] = [
        (f32::from_bits(0x3db2bf9e), f32::from_bits(0x3f7f068b)), // 0.0872795432806015 -> 0.9961935877799988
        (f32::from_bits(0x3ce3983c), f32::from_bits(0x3f7fe6b5)), // 0.02778255194425583 -> 0.9996140599250793
        (f32::from_bits(0x3d9e1ce2), f32::from_bits(0x3f7f3cca)), // 0.07720352709293365 -> 0.9970213174819946
        (f32::from_bits(0x3dab9033), f32::from_bits(0x3f7f1a2e)), // 0.08377113193273544 -> 0.9964932203292847
        (f32::from_bits(0x3d652c88), f32::from_bits(0x3f7f9972)), // 0.055950671434402466 -> 0.9984351396560669
        (f32::from_bits(0xbd97183d), f32::from_bits(0x3f7f4db9)), // -0.07377669960260391 -> 0.997279703617096
        (f32::from_bits(0x4025b3ce), f32::from_bits(0xbf59e977)), // 2.589099407196045 -> -0.8512186408042908
        (f32::from_bits(0x3f964874), f32::from_bits(0x3ec5d469)), // 1.174086093902588 -> 0.3863861858844757
        (f32::from_bits(0x3fc7b67a), f32::from_bits(0x3c2caf7f)), // 1.5602562427520752 -> 0.01053988840430975
        (f32::from_bits(0x40019014), f32::from_bits(0xbee05ef7)), // 2.024418830871582 -> -0.43822452425956726
        (f32::from_bits(0xc24df0f2), f32::from_bits(0x3eb00906)), // -51.48529815673828 -> 0.3438188433647156
        (f32::from_bits(0xc2448378), f32::from_bits(0x3ed728b0)), // -49.128387451171875 -> 0.42023229598999023
        (f32::from_bits(0x3ce065e5), f32::from_bits(0x3f7fe76a)), // 0.02739233709871769 -> 0.9996248483657837
        (f32::from_bits(0xbdbc046b), f32::from_bits(0x3f7eec05)), // -0.09180530160665512 -> 0.9957888722419739
        (f32::from_bits(0x47c35000), f32::from_bits(0xbf7fd61c)), // 100000.0 -> -0.9993607997894287
        (f32::from_bits(0x48435000), f32::from_bits(0x3f7f587e)), // 200000.0 -> 0.9974440336227417
    ];
    const SIN_CASES: [(f32, f32); 16] = [
        (f32::from_bits(0x3d11acc9), f32::from_bits(0x3d11a4ec)), // 0.035565171390771866 -> 0.03555767238140106
        (f32::from_bits(0xbd60bc31), f32::from_bits(0xbd609f54)), // -0.054866973310709 -> -0.054839447140693665
        (f32::from_bits(0xbdc4d9d9), f32::from_bits(0xbdc48c49)), // -0.09611863642930984 -> -0.09597069770097733
        (f32::from_bits(0x3da87813), f32::from_bits(0x3da84774)), // 0.08226027339696884 -> 0.08216753602027893
        (f32::from_bits(0x3dbcbf3f), f32::from_bits(0x3dbc7adf)), // 0.0921616479754448 -> 0.09203123301267624
        (f32::from_bits(0xbdcb9bb3), f32::from_bits(0xbdcb45e0)), // -0.09941806644201279 -> -0.09925436973571777
        (f32::from_bits(0x3f227338), f32::from_bits(0x3f17c3d2)), // 0.6345705986022949 -> 0.5928317308425903
        (f32::from_bits(0x406db56e), f32::from_bits(0xbf0ab4fc)), // 3.714198589324951 -> -0.5418241024017334
        (f32::from_bits(0x4055054d), f32::from_bits(0xbe3e3a9b)), // 3.328448534011841 -> -0.1857704371213913
        (f32::from_bits(0x423203df), f32::from_bits(0x3eff0fb7)), // 44.503780364990234 -> 0.4981667697429657
        (f32::from_bits(0xc27a7f50), f32::from_bits(0x3e52fba8)), // -62.62432861328125 -> 0.20603811740875244
        (f32::from_bits(0xc1e409f0), f32::from_bits(0x3e69f741)), // -28.504852294921875 -> 0.22848226130008698
        (f32::from_bits(0x3ce065e5), f32::from_bits(0x3ce05eb6)), // 0.02739233709871769 -> 0.027388911694288254
        (f32::from_bits(0xbdbc046b), f32::from_bits(0xbdbbc0d6)), // -0.09180530160665512 -> -0.09167639911174774
        (f32::from_bits(0x47c35000), f32::from_bits(0x3d126d55)), // 100000.0 -> 0.03574879840016365
        (f32::from_bits(0x48435000), f32::from_bits(0xbd92555f)), // 200000.0 -> -0.07145189493894577
    ];

    #[test]
    fn float32_trig_matches_numpy_where_libm_rounding_does_not() {
        for (x, want) in COS_CASES {
            assert_eq!(cos_f32(x).to_bits(), want.to_bits(), "cos({x:e})");
        }
        for (x, want) in SIN_CASES {
            assert_eq!(sin_f32(x).to_bits(), want.to_bits(), "sin({x:e})");
        }
    }

    #[test]
    fn squares_are_libm_pow_not_products() {
        // numpy 2.4.6 on this machine: normal(0, 3) and uniform(-2, 2)
        // float32 samples from default_rng(21) for which
        // `np.float64(x) ** 2 != x * x` (and likewise for float32), as bits:
        // (x, numpy's x**2, the correctly rounded x*x).
        let f64_cases: [(u64, u64, u64); 6] = [
            (
                4615957255630974825,
                4624738086810947910,
                4624738086810947909,
            ),
            (
                4606289053671408536,
                4605484295581507535,
                4605484295581507536,
            ),
            (
                4612666468427757101,
                4618363965582533122,
                4618363965582533121,
            ),
            (
                13832258755029368309,
                4611235976381769900,
                4611235976381769899,
            ),
            (
                13827084811032755294,
                4600480509216992045,
                4600480509216992046,
            ),
            (
                13826494538431723610,
                4599106294739386234,
                4599106294739386233,
            ),
        ];
        for (x, numpy, product) in f64_cases {
            let x = f64::from_bits(x);
            assert_eq!(
                (x * x).to_bits(),
                product,
                "the sample is one where pow differs"
            );
            assert_eq!(pow2_f64(x).to_bits(), numpy, "np.float64({x:e}) ** 2");
        }
        // (x, numpy's np.float32(x) ** 2)
        let f32_cases: [(u32, u32); 6] = [
            (3217074709, 1074855825),
            (3215129372, 1070564748),
            (3210831072, 1061581434),
            (1063708329, 1062224711),
            (1070521085, 1076307243),
            (3216133964, 1073243325),
        ];
        for (x, numpy) in f32_cases {
            let x = f32::from_bits(x);
            assert_ne!(((f64::from(x) * f64::from(x)) as f32).to_bits(), numpy);
            assert_eq!(pow2_f32(x).to_bits(), numpy, "np.float32({x:e}) ** 2");
        }
    }

    #[test]
    fn remainder_takes_the_divisor_sign() {
        // Python: -1.0 % 3.0 == 2.0, 1.0 % -3.0 == -2.0
        assert_eq!(remainder(-1.0, 3.0), 2.0);
        assert_eq!(remainder(1.0, -3.0), -2.0);
        assert_eq!(remainder(7.5, 2.0), 1.5);
    }
}
