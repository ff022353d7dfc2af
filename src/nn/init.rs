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
            Init::XavierUniform => (
                crate::linalg::simd::sqrtf(6.0 / (fan_in + fan_out) as f32),
                0.0,
            ),
            Init::HeUniform => (crate::linalg::simd::sqrtf(6.0 / fan_in as f32), 0.0),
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

    /// The stable code of the initialiser's kind, as the C API and the
    /// saved format write it: 0 Xavier, 1 He, 2 uniform.
    pub const fn code(self) -> u32 {
        match self {
            Init::XavierUniform => 0,
            Init::HeUniform => 1,
            Init::Uniform(_) => 2,
        }
    }

    /// The limit of [`Init::Uniform`], 0 for the other kinds.
    pub const fn limit(self) -> f32 {
        match self {
            Init::Uniform(limit) => limit,
            _ => 0.0,
        }
    }

    /// The initialiser with the given code (and limit, for the uniform
    /// kind); `None` for an unknown code.
    ///
    /// ```
    /// use rlcore::nn::Init;
    /// assert_eq!(Init::from_code(2, 0.5), Some(Init::Uniform(0.5)));
    /// assert_eq!(Init::from_code(Init::HeUniform.code(), 0.0), Some(Init::HeUniform));
    /// assert_eq!(Init::from_code(3, 0.0), None);
    /// ```
    pub const fn from_code(code: u32, limit: f32) -> Option<Self> {
        Some(match code {
            0 => Init::XavierUniform,
            1 => Init::HeUniform,
            2 => Init::Uniform(limit),
            _ => return None,
        })
    }

    /// `true` if the initialiser can be used (a uniform limit must be
    /// positive and at most `f32::MAX / 2`).
    pub(crate) fn is_valid(self) -> bool {
        match self {
            // Draws span 2·limit, which must be finite: beyond f32::MAX / 2
            // every draw would be infinite, and `Rng::uniform_in` would
            // reject them for ever.
            Init::Uniform(limit) => limit > 0.0 && limit <= f32::MAX / 2.0,
            _ => true,
        }
    }
}
