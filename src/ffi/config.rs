//! Configuration structs shared by every object type (network shapes,
//! schedules, optimizers, counters) and their codes, with conversions to the
//! core's types. An agent's config embeds these, so that SARSA, DDPG, TD3,
//! SAC and the random agent follow DQN's pattern.

use super::rlc_status;
use crate::agents::Counters;
use crate::nn::{Activation, Dense, Init, MlpShape, MAX_LAYERS};
use crate::optim::{AdamConfig, Optimizer, SgdConfig};
use crate::{Clock, Schedule};

/// Most layers one network can have (the length of `rlc_mlp_config.layers`).
pub const RLC_MAX_LAYERS: usize = 8;
const _: () = assert!(RLC_MAX_LAYERS == MAX_LAYERS);

/// Activation `f(z) = z`.
pub const RLC_ACTIVATION_LINEAR: u32 = 0;
/// Activation `max(z, 0)`.
pub const RLC_ACTIVATION_RELU: u32 = 1;
/// Activation `z` for `z > 0`, else `0.01 z`.
pub const RLC_ACTIVATION_LEAKY_RELU: u32 = 2;
/// Activation `z·σ(z)`.
pub const RLC_ACTIVATION_SILU: u32 = 3;
/// Activation `tanh(z)`.
pub const RLC_ACTIVATION_TANH: u32 = 4;
/// Activation `σ(z)`.
pub const RLC_ACTIVATION_SIGMOID: u32 = 5;
/// Activation softmax over the layer (output layers).
pub const RLC_ACTIVATION_SOFTMAX: u32 = 6;
const _: () = {
    assert!(RLC_ACTIVATION_LINEAR == Activation::Linear as u32);
    assert!(RLC_ACTIVATION_RELU == Activation::Relu as u32);
    assert!(RLC_ACTIVATION_LEAKY_RELU == Activation::LeakyRelu as u32);
    assert!(RLC_ACTIVATION_SILU == Activation::Silu as u32);
    assert!(RLC_ACTIVATION_TANH == Activation::Tanh as u32);
    assert!(RLC_ACTIVATION_SIGMOID == Activation::Sigmoid as u32);
    assert!(RLC_ACTIVATION_SOFTMAX == Activation::Softmax as u32);
};

/// Initialiser: Glorot & Bengio's uniform.
pub const RLC_INIT_XAVIER_UNIFORM: u32 = 0;
/// Initialiser: He et al.'s uniform.
pub const RLC_INIT_HE_UNIFORM: u32 = 1;
/// Initialiser: weights and biases uniform in ±`init_limit`.
pub const RLC_INIT_UNIFORM: u32 = 2;
const _: () = {
    assert!(RLC_INIT_XAVIER_UNIFORM == Init::XavierUniform.code());
    assert!(RLC_INIT_HE_UNIFORM == Init::HeUniform.code());
    assert!(RLC_INIT_UNIFORM == Init::Uniform(1.0).code());
};

/// Schedule: always `start`.
pub const RLC_SCHEDULE_CONSTANT: u32 = 0;
/// Schedule: `start` to `end` linearly over `steps` counts, then `end`.
pub const RLC_SCHEDULE_LINEAR: u32 = 1;
/// Schedule: `max(start · decay^t, end)`.
pub const RLC_SCHEDULE_EXPONENTIAL: u32 = 2;

/// A schedule counts environment steps.
pub const RLC_CLOCK_STEPS: u32 = 0;
/// A schedule counts episodes.
pub const RLC_CLOCK_EPISODES: u32 = 1;
const _: () =
    assert!(RLC_CLOCK_STEPS == Clock::Steps as u32 && RLC_CLOCK_EPISODES == Clock::Episodes as u32);

/// Optimizer: SGD with (Nesterov) momentum.
pub const RLC_OPTIMIZER_SGD: u32 = 0;
/// Optimizer: Adam with bias correction.
pub const RLC_OPTIMIZER_ADAM: u32 = 1;

/// One dense layer.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_layer {
    /// Units (outputs), > 0.
    pub units: u32,
    /// An `RLC_ACTIVATION_*` code.
    pub activation: u32,
    /// An `RLC_INIT_*` code.
    pub init: u32,
    /// The limit of `RLC_INIT_UNIFORM` (> 0); ignored by the other kinds.
    pub init_limit: f32,
    /// Dropout probability during training, in `[0, 1)`; 0 disables it.
    pub dropout: f32,
}

/// A multi-layer perceptron's architecture: `inputs`, then `layer_count`
/// dense layers (`layers[0 .. layer_count]`; the rest is ignored).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_mlp_config {
    /// Inputs (the observation length), > 0.
    pub inputs: u32,
    /// Layers used, 1 to `RLC_MAX_LAYERS`.
    pub layer_count: u32,
    /// The layers, first to last.
    pub layers: [rlc_layer; RLC_MAX_LAYERS],
}

/// A value that changes with a counter.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_schedule {
    /// An `RLC_SCHEDULE_*` code.
    pub kind: u32,
    /// What the schedule counts, an `RLC_CLOCK_*` code.
    pub clock: u32,
    /// The value at count 0 (the constant value).
    pub start: f32,
    /// The final value (linear) or the floor (exponential).
    pub end: f32,
    /// Counts of the linear ramp.
    pub steps: u32,
    /// Factor per count of the exponential kind, in `(0, 1]`.
    pub decay: f32,
}

/// An optimizer. The learning rate is not here: it is the agent's
/// `learning_rate` schedule.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_optimizer {
    /// An `RLC_OPTIMIZER_*` code.
    pub kind: u32,
    /// Adam's β₁ in `[0, 1)`.
    pub beta1: f32,
    /// Adam's β₂ in `[0, 1)`.
    pub beta2: f32,
    /// Adam's ε, > 0.
    pub eps: f32,
    /// Decoupled weight decay (both kinds), ≥ 0.
    pub weight_decay: f32,
    /// SGD's momentum in `[0, 1)`.
    pub momentum: f32,
    /// SGD: 1 for Nesterov's form, 0 for classical momentum (any other
    /// value: `RLC_ERR_INVALID_CONFIG`). Ignored by Adam.
    pub nesterov: u32,
}

/// Counters every agent keeps.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct rlc_counters {
    /// Transitions observed.
    pub steps: u64,
    /// Episodes ended.
    pub episodes: u64,
    /// Gradient (or TD) updates made.
    pub updates: u64,
}

impl From<Counters> for rlc_counters {
    fn from(c: Counters) -> Self {
        Self {
            steps: c.steps,
            episodes: c.episodes,
            updates: c.updates,
        }
    }
}

const EMPTY_LAYER: rlc_layer = rlc_layer {
    units: 0,
    activation: RLC_ACTIVATION_LINEAR,
    init: RLC_INIT_XAVIER_UNIFORM,
    init_limit: 0.0,
    dropout: 0.0,
};

impl rlc_mlp_config {
    /// The C form of a (valid) core shape.
    pub(crate) fn from_shape(shape: &MlpShape) -> Self {
        let mut layers = [EMPTY_LAYER; RLC_MAX_LAYERS];
        for (slot, layer) in layers.iter_mut().zip(shape.layers()) {
            *slot = rlc_layer {
                // A valid shape's sizes are at most 2^16.
                units: u32::try_from(layer.units).unwrap_or(u32::MAX),
                activation: layer.activation as u32,
                init: layer.init.code(),
                init_limit: layer.init.limit(),
                dropout: layer.dropout,
            };
        }
        Self {
            inputs: u32::try_from(shape.inputs()).unwrap_or(u32::MAX),
            layer_count: u32::try_from(shape.depth()).unwrap_or(u32::MAX),
            layers,
        }
    }

    /// The core shape, validated.
    pub(crate) fn to_shape(self) -> Result<MlpShape, rlc_status> {
        let count = self.layer_count as usize;
        if count == 0 || count > RLC_MAX_LAYERS {
            return Err(rlc_status::RLC_ERR_INVALID_SHAPE);
        }
        let mut shape = MlpShape::new(self.inputs as usize);
        for layer in self.layers.iter().take(count) {
            let activation =
                Activation::from_code(layer.activation).ok_or(rlc_status::RLC_ERR_UNKNOWN_CODE)?;
            let init = Init::from_code(layer.init, layer.init_limit)
                .ok_or(rlc_status::RLC_ERR_UNKNOWN_CODE)?;
            shape.push(Dense {
                units: layer.units as usize,
                activation,
                init,
                dropout: layer.dropout,
            })?;
        }
        shape.validate()?;
        Ok(shape)
    }
}

impl rlc_schedule {
    pub(crate) fn from_core(schedule: &Schedule, clock: Clock) -> Self {
        let (kind, start, end, steps, decay) = match *schedule {
            Schedule::Constant(v) => (RLC_SCHEDULE_CONSTANT, v, v, 0, 1.0),
            Schedule::Linear { start, end, steps } => (RLC_SCHEDULE_LINEAR, start, end, steps, 1.0),
            Schedule::Exponential {
                start,
                decay,
                floor,
            } => (RLC_SCHEDULE_EXPONENTIAL, start, floor, 0, decay),
        };
        Self {
            kind,
            clock: clock as u32,
            start,
            end,
            steps,
            decay,
        }
    }

    /// The core schedule and its clock (values are checked by the agent's
    /// `validate`, which knows each schedule's range).
    pub(crate) fn to_core(self) -> Result<(Schedule, Clock), rlc_status> {
        let schedule = match self.kind {
            RLC_SCHEDULE_CONSTANT => Schedule::Constant(self.start),
            RLC_SCHEDULE_LINEAR => Schedule::Linear {
                start: self.start,
                end: self.end,
                steps: self.steps,
            },
            RLC_SCHEDULE_EXPONENTIAL => Schedule::Exponential {
                start: self.start,
                decay: self.decay,
                floor: self.end,
            },
            _ => return Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        };
        let clock = match self.clock {
            RLC_CLOCK_STEPS => Clock::Steps,
            RLC_CLOCK_EPISODES => Clock::Episodes,
            _ => return Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        };
        Ok((schedule, clock))
    }
}

impl rlc_optimizer {
    pub(crate) fn from_core(optimizer: &Optimizer) -> Self {
        let adam = AdamConfig::default();
        let sgd = SgdConfig::default();
        let mut c = Self {
            kind: RLC_OPTIMIZER_ADAM,
            beta1: adam.beta1,
            beta2: adam.beta2,
            eps: adam.eps,
            weight_decay: 0.0,
            momentum: sgd.momentum,
            nesterov: u32::from(sgd.nesterov),
        };
        match optimizer {
            Optimizer::Adam(a) => {
                (c.beta1, c.beta2, c.eps, c.weight_decay) =
                    (a.beta1, a.beta2, a.eps, a.weight_decay)
            }
            Optimizer::Sgd(s) => {
                c.kind = RLC_OPTIMIZER_SGD;
                (c.momentum, c.nesterov, c.weight_decay) =
                    (s.momentum, u32::from(s.nesterov), s.weight_decay);
            }
        }
        c
    }

    /// The core optimizer with the given initial learning rate.
    pub(crate) fn to_core(self, learning_rate: f32) -> Result<Optimizer, rlc_status> {
        match self.kind {
            RLC_OPTIMIZER_ADAM => Ok(Optimizer::Adam(AdamConfig {
                learning_rate,
                beta1: self.beta1,
                beta2: self.beta2,
                eps: self.eps,
                weight_decay: self.weight_decay,
            })),
            RLC_OPTIMIZER_SGD => Ok(Optimizer::Sgd(SgdConfig {
                learning_rate,
                momentum: self.momentum,
                nesterov: super::args::flag(self.nesterov)
                    .map_err(|_| rlc_status::RLC_ERR_INVALID_CONFIG)?,
                weight_decay: self.weight_decay,
            })),
            _ => Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        }
    }
}
