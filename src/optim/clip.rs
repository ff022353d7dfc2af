//! Gradient clipping by global norm (Pascanu et al. 2013).

use crate::linalg::{all_finite, sum_sq};

/// Scales `grads` so that their Euclidean norm is at most `max_norm` and
/// returns the norm before clipping. Several buffers clipped together (an
/// actor's and a critic's, say) should be clipped one call each, as PyTorch's
/// `clip_grad_norm_` does per parameter group.
///
/// ```
/// use rlcore::optim::clip_global_norm;
/// let mut g = [3.0, 4.0];
/// assert_eq!(clip_global_norm(&mut g, 1.0), 5.0);
/// assert!((g[0] - 0.6).abs() < 1e-6 && (g[1] - 0.8).abs() < 1e-6);
/// ```
///
/// Gradients that are all finite are clipped even when their squares
/// overflow `f32` (a gradient above about 1.8·10¹⁹): the norm is then taken
/// as `max|g| · ‖g / max|g|‖`, which cannot overflow, so the clipped
/// gradients are finite. Non-finite gradients are left as they are (the
/// optimizer refuses them).
pub fn clip_global_norm(grads: &mut [f32], max_norm: f32) -> f32 {
    let norm = crate::linalg::simd::sqrtf(sum_sq(grads));
    if norm > max_norm && norm.is_finite() {
        let scale = max_norm / norm;
        grads.iter_mut().for_each(|g| *g *= scale);
    } else if norm == f32::INFINITY && all_finite(grads) {
        let largest = grads.iter().fold(0.0f32, |m, g| m.max(g.abs()));
        let mut scaled_sq = 0.0f32;
        for g in grads.iter() {
            let r = g / largest;
            scaled_sq += r * r;
        }
        let scaled_norm = crate::linalg::simd::sqrtf(scaled_sq);
        // max_norm / norm in two steps, neither of which overflows.
        let scale = (max_norm / largest) / scaled_norm;
        grads.iter_mut().for_each(|g| *g *= scale);
        return largest * scaled_norm;
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clips_only_above_the_limit() {
        let mut g = [0.3f32, 0.4];
        assert_eq!(clip_global_norm(&mut g, 1.0), 0.5);
        assert_eq!(g, [0.3, 0.4]);
        let mut g = [30.0f32, 40.0, 0.0];
        assert_eq!(clip_global_norm(&mut g, 10.0), 50.0);
        assert!((libm::sqrtf(sum_sq(&g)) - 10.0).abs() < 1e-4);
        assert!((g[0] / g[1] - 0.75).abs() < 1e-6);
    }

    /// Finite gradients whose squares overflow are still clipped to the
    /// limit (the plain norm would be infinite and skip the clipping).
    #[test]
    fn clips_gradients_whose_squares_overflow() {
        let mut g = [3e25f32, -4e25, 0.0];
        assert!(sum_sq(&g).is_infinite());
        let norm = clip_global_norm(&mut g, 1.0);
        assert!((norm / 5e25 - 1.0).abs() < 1e-6, "{norm}");
        assert!(
            (g[0] - 0.6).abs() < 1e-6 && (g[1] + 0.8).abs() < 1e-6,
            "{g:?}"
        );
        assert_eq!(g[2], 0.0);
        // Beyond f32::MAX the norm is reported as infinite, the clip still holds.
        let mut g = [f32::MAX, f32::MAX];
        assert_eq!(clip_global_norm(&mut g, 2.0), f32::INFINITY);
        assert!(g.iter().all(|&x| (x - 2.0f32.sqrt()).abs() < 1e-6), "{g:?}");
        let mut g = [1.0, f32::NAN];
        assert!(clip_global_norm(&mut g, 1.0).is_nan());
        assert!(g[1].is_nan() && g[0] == 1.0);
    }
}
