//! Neural networks in `f32`: dense layers, activations, initialisers,
//! losses, multi-layer perceptrons and two-input critics.
//!
//! Weights, training state and scratch are separate buffers. A network's
//! parameters are one contiguous slice (so that a target-network copy, a
//! Polyak average, an optimizer step and serialisation are single loops);
//! its gradients are another slice of the same length; acting needs a
//! scratch slice, training a tape. Sizes come from the shape
//! ([`MlpShape::param_count`], [`MlpShape::scratch_len`],
//! [`MlpShape::tape_len`]), so that storage can be fixed-size arrays or
//! caller memory.

mod activation;
mod critic;
mod init;
pub mod loss;
mod mlp;
mod shape;
mod tanh;

pub use activation::{sigmoid, Activation, LEAKY_SLOPE};
pub use critic::CriticShape;
pub use init::Init;
pub use mlp::{Mlp, MlpRef};
pub use shape::{Dense, MlpShape, MAX_LAYERS, MAX_PARAMS, MAX_WIDTH};

/// Polyak averaging of a target network (Lillicrap et al. 2015, Algorithm 1):
/// `θ' ← τθ + (1 − τ)θ'`, element by element.
///
/// ```
/// let mut target = [0.0, 1.0];
/// rlcore::nn::soft_update(&mut target, &[1.0, 1.0], 0.25);
/// assert_eq!(target, [0.25, 1.0]);
/// ```
pub fn soft_update(target: &mut [f32], source: &[f32], tau: f32) {
    let keep = 1.0 - tau;
    for (t, &s) in target.iter_mut().zip(source) {
        *t = tau * s + keep * *t;
    }
}
