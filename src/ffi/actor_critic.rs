//! What the configurations of `rlc_ddpg`, `rlc_td3` and `rlc_sac` share:
//! the critic's shape, the action box, the exploration noise and the
//! learning-rate clock. Their verbs are `rlc_agent`'s (`agent.rs`).
//!
//! Actions cross the API in environment units (within the bounds); the
//! networks and the replay work in `[−1, 1]` (`crate::agents::actor`).

use super::config::{rlc_mlp_config, rlc_schedule};
use super::rlc_status;
use crate::agents::actor::{ActionBounds, MAX_ACTION_DIM};
use crate::agents::noise::{EpsilonUse, Exploration, NoiseProcess};
use crate::nn::{CriticShape, MlpShape};
use crate::{Clock, Schedule};

/// Most action dimensions of a DDPG, TD3 or SAC agent (the length of
/// `rlc_action_bounds.low` and `.high`).
pub const RLC_MAX_ACTOR_ACTION_DIMS: usize = 32;
const _: () = assert!(RLC_MAX_ACTOR_ACTION_DIMS == MAX_ACTION_DIM);

/// Critic form: `Q = trunk([s, a])`, one network over the observation and
/// the (normalised) action concatenated.
pub const RLC_CRITIC_CONCAT: u32 = 0;
/// Critic form: `Q = trunk([state(s), action(a)])`, a state branch and an
/// action branch whose outputs the trunk takes concatenated.
pub const RLC_CRITIC_BRANCHED: u32 = 1;

/// Exploration noise: none (the actor's action as it is).
pub const RLC_NOISE_NONE: u32 = 0;
/// Exploration noise: independent `N(0, std_dev²)` per dimension and step.
pub const RLC_NOISE_GAUSSIAN: u32 = 1;
/// Exploration noise: Ornstein–Uhlenbeck, `x ← x − θ·x·dt + σ·√dt·N(0, 1)`,
/// restarted at 0 with every episode.
pub const RLC_NOISE_ORNSTEIN_UHLENBECK: u32 = 2;

/// ε multiplies the noise (ε constant at 1: plain noise).
pub const RLC_EPSILON_SCALE: u32 = 0;
/// With probability ε the noise is added, else the actor's action is taken
/// (the seed project's DDPG).
pub const RLC_EPSILON_GATE: u32 = 1;

/// A critic `Q(s, a)` over normalised actions in `[−1, 1]`, in one of two
/// forms; the fields the form does not use are ignored.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_critic_config {
    /// `RLC_CRITIC_CONCAT` or `RLC_CRITIC_BRANCHED`.
    pub form: u32,
    /// Concatenated form: the observation length, the first `state_dim` of
    /// the trunk's inputs (the other `trunk.inputs − state_dim` are the
    /// action). Filled with the state branch's inputs for the branched form
    /// by `_config_default` and `_config_of`, and ignored there.
    pub state_dim: u32,
    /// The network with the single linear output: over `[s, a]`
    /// (concatenated) or over both branches' outputs (branched).
    pub trunk: rlc_mlp_config,
    /// Branched form: the state branch (observation inputs).
    pub state: rlc_mlp_config,
    /// Branched form: the action branch (action inputs).
    pub action: rlc_mlp_config,
}

impl rlc_critic_config {
    pub(crate) fn from_core(shape: &CriticShape) -> Self {
        let none = rlc_mlp_config::from_shape(&MlpShape::new(0));
        let state_dim = u32::try_from(shape.state_dim()).unwrap_or(u32::MAX);
        match shape {
            CriticShape::Concat { trunk, .. } => Self {
                form: RLC_CRITIC_CONCAT,
                state_dim,
                trunk: rlc_mlp_config::from_shape(trunk),
                state: none,
                action: none,
            },
            CriticShape::Branched {
                state,
                action,
                trunk,
            } => Self {
                form: RLC_CRITIC_BRANCHED,
                state_dim,
                trunk: rlc_mlp_config::from_shape(trunk),
                state: rlc_mlp_config::from_shape(state),
                action: rlc_mlp_config::from_shape(action),
            },
        }
    }

    /// The core shape; its parts are validated here, how they fit together
    /// by the agent's `validate`.
    pub(crate) fn to_core(self) -> Result<CriticShape, rlc_status> {
        match self.form {
            RLC_CRITIC_CONCAT => Ok(CriticShape::Concat {
                state_dim: self.state_dim as usize,
                trunk: self.trunk.to_shape()?,
            }),
            RLC_CRITIC_BRANCHED => Ok(CriticShape::Branched {
                state: self.state.to_shape()?,
                action: self.action.to_shape()?,
                trunk: self.trunk.to_shape()?,
            }),
            _ => Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        }
    }
}

/// A box action space: `low[i] ≤ a[i] ≤ high[i]` for `i < dims`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_action_bounds {
    /// Action dimensions, 1 to `RLC_MAX_ACTOR_ACTION_DIMS`.
    pub dims: u32,
    /// Lower bounds, `low[0 .. dims]` (the rest is ignored); finite.
    pub low: [f32; RLC_MAX_ACTOR_ACTION_DIMS],
    /// Upper bounds, each finite and above its lower bound.
    pub high: [f32; RLC_MAX_ACTOR_ACTION_DIMS],
}

impl rlc_action_bounds {
    pub(crate) fn from_core(bounds: &ActionBounds) -> Self {
        let mut out = Self {
            dims: u32::try_from(bounds.dim()).unwrap_or(u32::MAX),
            low: [0.0; RLC_MAX_ACTOR_ACTION_DIMS],
            high: [0.0; RLC_MAX_ACTOR_ACTION_DIMS],
        };
        for (slot, &v) in out.low.iter_mut().zip(bounds.low()) {
            *slot = v;
        }
        for (slot, &v) in out.high.iter_mut().zip(bounds.high()) {
            *slot = v;
        }
        out
    }

    /// The core bounds, validated (`RLC_ERR_INVALID_CONFIG` for 0 or too
    /// many dimensions, bounds not finite, `low ≥ high`).
    pub(crate) fn to_core(self) -> Result<ActionBounds, rlc_status> {
        let dims = self.dims as usize;
        match (self.low.get(..dims), self.high.get(..dims)) {
            (Some(low), Some(high)) => Ok(ActionBounds::new(low, high)?),
            _ => Err(rlc_status::RLC_ERR_INVALID_CONFIG),
        }
    }
}

/// Exploration of a deterministic actor (DDPG, TD3): a noise process added
/// to the actor's action in the normalised space (a `std_dev` of 0.1 is a
/// tenth of each dimension's half-range), then clipped to `[−1, 1]`, and an
/// ε schedule acting on it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_exploration {
    /// `RLC_NOISE_NONE`, `RLC_NOISE_GAUSSIAN` or
    /// `RLC_NOISE_ORNSTEIN_UHLENBECK`.
    pub noise: u32,
    /// Gaussian: the standard deviation; Ornstein–Uhlenbeck: σ. Finite, ≥ 0.
    pub std_dev: f32,
    /// Ornstein–Uhlenbeck: the mean reversion rate θ, finite and ≥ 0.
    pub theta: f32,
    /// Ornstein–Uhlenbeck: the time step, finite and > 0.
    pub dt: f32,
    /// The exploration rate ε, values in `[0, 1]`, with its own clock.
    pub epsilon: rlc_schedule,
    /// How ε acts: `RLC_EPSILON_SCALE` or `RLC_EPSILON_GATE`.
    pub epsilon_use: u32,
}

impl rlc_exploration {
    pub(crate) fn from_core(e: &Exploration) -> Self {
        let (noise, std_dev, theta, dt) = match e.noise {
            NoiseProcess::None => (RLC_NOISE_NONE, 0.0, 0.15, 0.01),
            NoiseProcess::Gaussian { std_dev } => (RLC_NOISE_GAUSSIAN, std_dev, 0.15, 0.01),
            NoiseProcess::OrnsteinUhlenbeck { theta, std_dev, dt } => {
                (RLC_NOISE_ORNSTEIN_UHLENBECK, std_dev, theta, dt)
            }
        };
        Self {
            noise,
            std_dev,
            theta,
            dt,
            epsilon: rlc_schedule::from_core(&e.epsilon, e.epsilon_clock),
            epsilon_use: match e.epsilon_use {
                EpsilonUse::Scale => RLC_EPSILON_SCALE,
                EpsilonUse::Gate => RLC_EPSILON_GATE,
            },
        }
    }

    /// The core exploration (values checked by the agent's `validate`).
    pub(crate) fn to_core(self) -> Result<Exploration, rlc_status> {
        let noise = match self.noise {
            RLC_NOISE_NONE => NoiseProcess::None,
            RLC_NOISE_GAUSSIAN => NoiseProcess::Gaussian {
                std_dev: self.std_dev,
            },
            RLC_NOISE_ORNSTEIN_UHLENBECK => NoiseProcess::OrnsteinUhlenbeck {
                theta: self.theta,
                std_dev: self.std_dev,
                dt: self.dt,
            },
            _ => return Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        };
        let epsilon_use = match self.epsilon_use {
            RLC_EPSILON_SCALE => EpsilonUse::Scale,
            RLC_EPSILON_GATE => EpsilonUse::Gate,
            _ => return Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        };
        let (epsilon, epsilon_clock) = self.epsilon.to_core()?;
        Ok(Exploration {
            noise,
            epsilon,
            epsilon_clock,
            epsilon_use,
        })
    }
}

/// Learning-rate schedules that share one clock in the core: each C
/// schedule names its clock, and they must agree
/// (`RLC_ERR_INVALID_CONFIG` otherwise).
pub(crate) fn learning_rates<const N: usize>(
    schedules: [rlc_schedule; N],
) -> Result<([Schedule; N], Clock), rlc_status> {
    let mut out = [Schedule::Constant(0.0); N];
    let mut shared = None;
    for (slot, schedule) in out.iter_mut().zip(schedules) {
        let (s, clock) = schedule.to_core()?;
        if shared.is_some_and(|c| c != clock) {
            return Err(rlc_status::RLC_ERR_INVALID_CONFIG);
        }
        shared = Some(clock);
        *slot = s;
    }
    Ok((out, shared.unwrap_or(Clock::Steps)))
}

/// A count for a `uint32_t` field (saturating; a valid config's counts fit).
pub(crate) fn count<T: TryInto<u32>>(value: T) -> u32 {
    value.try_into().unwrap_or(u32::MAX)
}
