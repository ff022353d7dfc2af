//! Reductions in a fixed order that still vectorises.
//!
//! A sequential sum is one chain of dependent additions. Here element `i` is
//! added to partial sum `i mod 16` (each partial in ascending order) and the
//! 16 partials are then combined pairwise, (0+8, 1+9, …), then (0+4, …), and
//! so on. The order is a property of the source, so the bits are the same on
//! every target, and the 16 independent chains map onto vector registers.

const PARTIALS: usize = 16;

#[inline(always)]
fn combine(mut p: [f32; PARTIALS]) -> f32 {
    let mut width = PARTIALS / 2;
    while width > 0 {
        for i in 0..width {
            p[i] += p[i + width];
        }
        width /= 2;
    }
    p[0]
}

#[inline(always)]
fn reduce(len: usize, term: impl Fn(usize) -> f32) -> f32 {
    let mut p = [0.0f32; PARTIALS];
    let full = len / PARTIALS * PARTIALS;
    let mut i = 0;
    while i < full {
        for (l, p_l) in p.iter_mut().enumerate() {
            *p_l += term(i + l);
        }
        i += PARTIALS;
    }
    for (l, p_l) in p.iter_mut().enumerate().take(len - full) {
        *p_l += term(full + l);
    }
    combine(p)
}

/// `Σ x[i]` in the order described in the module documentation.
pub fn sum(x: &[f32]) -> f32 {
    reduce(x.len(), |i| x[i])
}

/// `Σ x[i]²` in the order described in the module documentation.
pub fn sum_sq(x: &[f32]) -> f32 {
    reduce(x.len(), |i| x[i] * x[i])
}

/// `Σ x[i]·y[i]` over the shorter length, in the order described in the
/// module documentation.
pub fn dot(x: &[f32], y: &[f32]) -> f32 {
    let len = x.len().min(y.len());
    let (x, y) = (&x[..len], &y[..len]);
    reduce(len, |i| x[i] * y[i])
}

/// `true` if no element is NaN or infinite. Branch-free over the whole
/// slice (an exponent of all ones marks both), so that it vectorises.
pub fn all_finite(x: &[f32]) -> bool {
    const EXPONENT: u32 = 0x7f80_0000;
    let mut bad = 0u32;
    for chunk in x.chunks(1024) {
        for &v in chunk {
            bad |= u32::from(v.to_bits() & EXPONENT == EXPONENT);
        }
        if bad != 0 {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The documented order, written out plainly.
    fn reference(x: &[f32]) -> f32 {
        let mut p = [0.0f32; 16];
        for (i, &v) in x.iter().enumerate() {
            p[i % 16] += v;
        }
        for width in [8, 4, 2, 1] {
            for i in 0..width {
                p[i] += p[i + width];
            }
        }
        p[0]
    }

    #[test]
    fn order_is_the_documented_one() {
        let mut rng = crate::Rng::new(9);
        for len in [0, 1, 5, 16, 17, 100, 1000] {
            let x: std::vec::Vec<f32> = (0..len).map(|_| rng.uniform_in(-1e3, 1e3)).collect();
            assert_eq!(sum(&x).to_bits(), reference(&x).to_bits(), "len {len}");
            let sq: std::vec::Vec<f32> = x.iter().map(|v| v * v).collect();
            assert_eq!(sum_sq(&x).to_bits(), reference(&sq).to_bits());
            assert_eq!(dot(&x, &x).to_bits(), reference(&sq).to_bits());
        }
        assert_eq!(sum(&[1.0, 2.0, 3.0]), 6.0);
        assert_eq!(dot(&[1.0, 2.0], &[3.0, 4.0, 100.0]), 11.0);
    }

    #[test]
    fn finite_check() {
        let mut x = std::vec![1.0f32; 300];
        assert!(all_finite(&x) && all_finite(&[]));
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            for at in [0, 63, 64, 299] {
                x[at] = bad;
                assert!(!all_finite(&x));
                x[at] = f32::MAX;
                assert!(all_finite(&x));
            }
        }
    }
}
