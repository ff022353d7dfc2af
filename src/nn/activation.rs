//! Activation functions, their derivatives, and how they are applied to a
//! batch of rows.

/// Slope of [`Activation::LeakyRelu`] for negative inputs (PyTorch's default).
pub const LEAKY_SLOPE: f32 = 0.01;

/// The nonlinearity at the end of a dense layer.
///
/// The discriminants are stable: the C API and the saved format use them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Activation {
    /// `f(z) = z`.
    Linear = 0,
    /// `f(z) = max(z, 0)`.
    Relu = 1,
    /// `f(z) = z` for `z > 0`, else `0.01·z`.
    LeakyRelu = 2,
    /// `f(z) = z·σ(z)` (Elfwing et al. 2018; "swish").
    Silu = 3,
    /// `f(z) = tanh(z)`.
    Tanh = 4,
    /// `f(z) = σ(z) = 1 / (1 + e^(−z))`.
    Sigmoid = 5,
    /// `f(z)_i = e^(z_i) / Σ_j e^(z_j)` over each row (for output layers).
    Softmax = 6,
}

impl Activation {
    /// The activation with the given stable code.
    pub const fn from_code(code: u32) -> Option<Self> {
        Some(match code {
            0 => Activation::Linear,
            1 => Activation::Relu,
            2 => Activation::LeakyRelu,
            3 => Activation::Silu,
            4 => Activation::Tanh,
            5 => Activation::Sigmoid,
            6 => Activation::Softmax,
            _ => return None,
        })
    }

    /// Applies the activation to each row (`cols` wide) of `z`, writing `a`.
    pub(crate) fn forward(self, cols: usize, z: &[f32], a: &mut [f32]) {
        #[cfg(not(rlcore_arm_vfp))]
        if self == Activation::Relu {
            // One pass instead of a copy then a pass over the copy.
            assert_eq!(z.len(), a.len());
            a.iter_mut().zip(z).for_each(|(a, &z)| *a = relu(z));
            return;
        }
        a.copy_from_slice(z);
        self.forward_in_place(cols, a);
    }

    /// Applies the activation to each row (`cols` wide) of `x`, in place.
    pub(crate) fn forward_in_place(self, cols: usize, x: &mut [f32]) {
        match self {
            Activation::Linear => {}
            #[cfg(rlcore_arm_vfp)]
            Activation::Relu => crate::linalg::relu_in_place(x),
            #[cfg(not(rlcore_arm_vfp))]
            Activation::Relu => x.iter_mut().for_each(|v| *v = relu(*v)),
            Activation::LeakyRelu => x.iter_mut().for_each(|v| {
                if *v <= 0.0 {
                    *v *= LEAKY_SLOPE;
                }
            }),
            Activation::Silu => x.iter_mut().for_each(|v| *v *= sigmoid(*v)),
            Activation::Tanh => super::tanh::tanh_in_place(x),
            Activation::Sigmoid => x.iter_mut().for_each(|v| *v = sigmoid(*v)),
            Activation::Softmax => {
                for row in x.chunks_exact_mut(cols) {
                    let mut max = f32::NEG_INFINITY;
                    for &v in row.iter() {
                        max = if v > max { v } else { max };
                    }
                    let mut total = 0.0;
                    for v in row.iter_mut() {
                        *v = libm::expf(*v - max);
                        total += *v;
                    }
                    let inv = 1.0 / total;
                    row.iter_mut().for_each(|v| *v *= inv);
                }
            }
        }
    }

    /// `delta = dL/dz` from `g = dL/da`, given the pre-activation `z` and
    /// the activation `a = f(z)` of the same rows. For softmax this is the
    /// Jacobian-vector product `δ_i = a_i (g_i − Σ_j a_j g_j)`.
    pub(crate) fn backward(self, cols: usize, z: &[f32], a: &[f32], g: &[f32], delta: &mut [f32]) {
        match self {
            Activation::Linear => delta.copy_from_slice(g),
            Activation::Relu => map2(z, g, delta, |z, g| if z > 0.0 { g } else { 0.0 }),
            Activation::LeakyRelu => map2(
                z,
                g,
                delta,
                |z, g| if z > 0.0 { g } else { LEAKY_SLOPE * g },
            ),
            Activation::Silu => map2(z, g, delta, |z, g| {
                let s = sigmoid(z);
                g * (s * (1.0 + z * (1.0 - s)))
            }),
            Activation::Tanh => map2(a, g, delta, |a, g| g * (1.0 - a * a)),
            Activation::Sigmoid => map2(a, g, delta, |a, g| g * (a * (1.0 - a))),
            Activation::Softmax => {
                for ((a_row, g_row), d_row) in a
                    .chunks_exact(cols)
                    .zip(g.chunks_exact(cols))
                    .zip(delta.chunks_exact_mut(cols))
                {
                    let mut inner = 0.0;
                    for (&a, &g) in a_row.iter().zip(g_row) {
                        inner += a * g;
                    }
                    for ((d, &a), &g) in d_row.iter_mut().zip(a_row).zip(g_row) {
                        *d = a * (g - inner);
                    }
                }
            }
        }
    }
}

/// The logistic function, computed so that neither tail overflows.
#[inline]
pub fn sigmoid(z: f32) -> f32 {
    if z >= 0.0 {
        1.0 / (1.0 + libm::expf(-z))
    } else {
        let e = libm::expf(z);
        e / (1.0 + e)
    }
}

#[inline(always)]
fn map2(x: &[f32], g: &[f32], y: &mut [f32], f: impl Fn(f32, f32) -> f32) {
    for ((y, &x), &g) in y.iter_mut().zip(x).zip(g) {
        *y = f(x, g);
    }
}

/// `max(z, 0)`, with NaN and −0 giving +0: exactly `if z > 0.0 { z } else
/// { 0.0 }`, written on the bits. `z > 0` holds precisely for the bit
/// patterns 1 … 0x7f80_0000 (the positive subnormals, normals and +∞), and
/// +0 is its own result, so one unsigned comparison decides; cores without
/// a vector unit (the Cortex-M4F) then need no floating-point compare and
/// flag transfer per element.
#[inline(always)]
#[cfg_attr(rlcore_arm_vfp, allow(dead_code))]
fn relu(z: f32) -> f32 {
    if z.to_bits() <= f32::INFINITY.to_bits() {
        z
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [Activation; 7] = [
        Activation::Linear,
        Activation::Relu,
        Activation::LeakyRelu,
        Activation::Silu,
        Activation::Tanh,
        Activation::Sigmoid,
        Activation::Softmax,
    ];

    /// The bit-level ReLU is the comparison `if z > 0 { z } else { 0 }` on
    /// every class of value (both zeros, subnormals, the largest finite
    /// values, both infinities, quiet and signalling NaNs of both signs) and
    /// on a sweep of bit patterns.
    #[test]
    fn relu_on_bits_is_the_comparison() {
        let reference = |z: f32| if z > 0.0 { z } else { 0.0 };
        let special = [
            0x0000_0000u32,
            0x8000_0000,
            0x0000_0001,
            0x8000_0001,
            0x007f_ffff,
            0x0080_0000,
            0x3f80_0000,
            0xbf80_0000,
            0x7f7f_ffff,
            0xff7f_ffff,
            0x7f80_0000,
            0xff80_0000,
            0x7f80_0001,
            0x7fc0_0000,
            0xffc0_0000,
            0xff80_0001,
            0x7fff_ffff,
            0xffff_ffff,
        ];
        let sweep = (0..1u64 << 16).map(|i| (i * 65_537 + 12_345) as u32);
        for bits in special.into_iter().chain(sweep) {
            let z = f32::from_bits(bits);
            assert_eq!(relu(z).to_bits(), reference(z).to_bits(), "{bits:#010x}");
        }
    }

    /// Finite-difference check of `backward` for every activation: the
    /// scalar loss `L = Σ w_i a_i` with fixed random weights `w`, so that the
    /// softmax's cross terms are exercised. Points avoid the kinks at 0.
    #[test]
    fn backward_matches_finite_differences() {
        let cols = 5;
        let z: [f32; 10] = [-1.3, 0.4, 2.1, -0.2, 0.9, 1.7, -2.4, 0.15, -0.6, 3.0];
        let w: [f32; 10] = [0.3, -1.1, 0.7, 0.2, -0.4, 1.3, 0.5, -0.9, 0.8, -0.25];
        for act in ALL {
            let mut a = [0.0; 10];
            act.forward(cols, &z, &mut a);
            let mut delta = [0.0; 10];
            act.backward(cols, &z, &a, &w, &mut delta);
            let loss = |z: &[f32; 10]| -> f64 {
                let mut a = [0.0; 10];
                act.forward(cols, z, &mut a);
                a.iter()
                    .zip(&w)
                    .map(|(&a, &w)| f64::from(a) * f64::from(w))
                    .sum()
            };
            for i in 0..10 {
                let h = 1e-3f32;
                let (mut zp, mut zm) = (z, z);
                zp[i] += h;
                zm[i] -= h;
                let numeric = (loss(&zp) - loss(&zm)) / f64::from(2.0 * h);
                let err = (numeric - f64::from(delta[i])).abs();
                assert!(
                    err < 2e-3 * (1.0 + numeric.abs()),
                    "{act:?} at {i}: analytic {} numeric {numeric}",
                    delta[i]
                );
            }
        }
    }

    #[test]
    fn values_by_hand() {
        let z = [-2.0f32, 0.0, 3.0];
        let mut a = [0.0; 3];
        Activation::Relu.forward(3, &z, &mut a);
        assert_eq!(a, [0.0, 0.0, 3.0]);
        Activation::LeakyRelu.forward(3, &z, &mut a);
        assert_eq!(a, [-0.02, 0.0, 3.0]);
        Activation::Sigmoid.forward(3, &z, &mut a);
        assert!((a[1] - 0.5).abs() < 1e-7 && (a[2] - 0.952_574_1).abs() < 1e-6);
        Activation::Silu.forward(3, &z, &mut a);
        assert!((a[0] + 0.238_405_84).abs() < 1e-6);
        Activation::Softmax.forward(3, &z, &mut a);
        let total: f32 = a.iter().sum();
        assert!((total - 1.0).abs() < 1e-6 && (a[2] - 0.946_499).abs() < 1e-5);
        // Softmax of huge logits stays finite (shift by the maximum).
        Activation::Softmax.forward(3, &[1e30, 0.0, -1e30], &mut a);
        assert_eq!(a, [1.0, 0.0, 0.0]);
        // The sigmoid's tails do not overflow.
        assert_eq!(sigmoid(-200.0), 0.0);
        assert_eq!(sigmoid(200.0), 1.0);
    }

    #[test]
    fn codes_round_trip() {
        for act in ALL {
            assert_eq!(Activation::from_code(act as u32), Some(act));
        }
        assert_eq!(Activation::from_code(7), None);
    }
}
