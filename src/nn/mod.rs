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

pub use activation::{sigmoid, Activation, LEAKY_SLOPE};
pub use critic::CriticShape;
pub use init::Init;
pub use mlp::{Mlp, MlpRef};
pub use shape::{Dense, MlpShape, MAX_LAYERS, MAX_PARAMS, MAX_WIDTH};
