//! Gradient clipping by global norm (Pascanu et al. 2013).

use crate::linalg::sum_sq;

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
pub fn clip_global_norm(grads: &mut [f32], max_norm: f32) -> f32 {
    let norm = libm::sqrtf(sum_sq(grads));
    if norm > max_norm && norm.is_finite() {
        let scale = max_norm / norm;
        grads.iter_mut().for_each(|g| *g *= scale);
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
}
