//! Weight initialisers.

use crate::Rng;

/// How a dense layer's parameters are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Init {
    /// Glorot & Bengio (2010): weights uniform in ±√(6 / (fan_in + fan_out)),
    /// biases zero. The default for tanh, sigmoid, softmax and linear layers.
    XavierUniform,
    /// He et al. (2015): weights uniform in ±√(6 / fan_in), biases zero. The
    /// default for the ReLU family and SiLU.
    HeUniform,
    /// Weights and biases uniform in ±limit. Lillicrap et al. (2015, §7) draw
    /// DDPG's output layers from ±3·10⁻³: see [`Init::DDPG_OUTPUT`].
    Uniform(f32),
}

impl Init {
    /// The small uniform initialiser of DDPG's output layers (±3·10⁻³).
    pub const DDPG_OUTPUT: Init = Init::Uniform(3e-3);

    /// Fills `weights` (`fan_in × fan_out`) and `biases` (`fan_out`).
    pub(crate) fn fill(
        self,
        fan_in: usize,
        fan_out: usize,
        weights: &mut [f32],
        biases: &mut [f32],
        rng: &mut Rng,
    ) {
        let (limit, bias_limit) = match self {
            Init::XavierUniform => (libm::sqrtf(6.0 / (fan_in + fan_out) as f32), 0.0),
            Init::HeUniform => (libm::sqrtf(6.0 / fan_in as f32), 0.0),
            Init::Uniform(limit) => (limit, limit),
        };
        for w in weights.iter_mut() {
            *w = rng.uniform_in(-limit, limit);
        }
        for b in biases.iter_mut() {
            *b = if bias_limit > 0.0 {
                rng.uniform_in(-bias_limit, bias_limit)
            } else {
                0.0
            };
        }
    }

    /// `true` if the initialiser can be used (a uniform limit must be
    /// positive and finite).
    pub(crate) fn is_valid(self) -> bool {
        match self {
            Init::Uniform(limit) => limit.is_finite() && limit > 0.0,
            _ => true,
        }
    }
}
