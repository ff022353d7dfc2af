//! `rlc_sac`: Soft Actor-Critic (Haarnoja et al. 2018a, in the form of
//! Haarnoja et al. 2018b: two critics and their soft targets, the entropy
//! coefficient fixed or tuned automatically) in caller memory, following
//! `rlc_ddpg`'s pattern. The policy is a tanh-squashed Gaussian: its
//! network outputs the means and then the log standard deviations.

use core::ffi::c_void;

use super::actor_critic::{
    self as ac, count, learning_rates, rlc_action_bounds, rlc_critic_config,
};
use super::args::{flag, read, Out};
use super::config::{rlc_counters, rlc_mlp_config, rlc_optimizer, rlc_schedule};
use super::object::{self, tag, Object, RLC_MEM_ALIGN};
use super::{rlc_status, status_of};
use crate::agents::sac::{EntropyCoefficient, Sac, SacConfig};

/// The entropy coefficient α is constant, `alpha`.
pub const RLC_ENTROPY_FIXED: u32 = 0;
/// α is learned (by gradient steps on `ln α`, from `alpha`) to hold the
/// policy's entropy at a target (Haarnoja et al. 2018b, eq. 18).
pub const RLC_ENTROPY_AUTO: u32 = 1;

/// Hyperparameters of a SAC agent. [`rlc_sac_config_default`] fills the
/// core's `SacConfig::default()`; every field is validated by
/// [`rlc_sac_mem_size`] and [`rlc_sac_init`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_sac_config {
    /// The policy network: observation inputs, `2·dims` outputs with
    /// `RLC_ACTIVATION_LINEAR`: the means of the Gaussian before squashing,
    /// then the log standard deviations (clamped to `[−20, 2]`).
    pub actor: rlc_mlp_config,
    /// The shape of each of the two critics `Q₁, Q₂(s, a)`: its state
    /// inputs the observation length, its action inputs the action
    /// dimensions.
    pub critic: rlc_critic_config,
    /// The action space.
    pub action_bounds: rlc_action_bounds,
    /// Transitions the replay holds, > 0.
    pub replay_capacity: u32,
    /// Transitions per update, 1 to `replay_capacity`.
    pub batch_size: u32,
    /// Discount γ in `[0, 1]`.
    pub gamma: f32,
    /// Soft target update rate τ in `(0, 1]`.
    pub tau: f32,
    /// The optimizer of the networks and of `ln α` (its learning rates are
    /// the schedules below).
    pub optimizer: rlc_optimizer,
    /// The policy's learning rate; values finite and ≥ 0.
    pub actor_learning_rate: rlc_schedule,
    /// The critics' learning rate; values finite and ≥ 0, the same clock as
    /// `actor_learning_rate`.
    pub critic_learning_rate: rlc_schedule,
    /// The learning rate of `ln α` (`RLC_ENTROPY_AUTO`); values finite and
    /// ≥ 0, the same clock as `actor_learning_rate`.
    pub alpha_learning_rate: rlc_schedule,
    /// `RLC_ENTROPY_FIXED` or `RLC_ENTROPY_AUTO`.
    pub entropy: u32,
    /// Fixed: α, finite and ≥ 0. Auto: α at the start, finite and > 0.
    pub alpha: f32,
    /// Auto: 1 for the target entropy `−dims` (Haarnoja et al. 2018b, §5),
    /// 0 for `target_entropy` (any other value: `RLC_ERR_INVALID_CONFIG`).
    /// Ignored when fixed.
    pub auto_target_entropy: u32,
    /// Auto, with `auto_target_entropy` 0: the entropy target H̄, finite.
    pub target_entropy: f32,
    /// Transitions observed before the first update.
    pub learning_starts: u32,
    /// Steps at the start whose actions are drawn uniformly from the bounds.
    pub random_steps: u32,
    /// Environment steps between training rounds, > 0.
    pub train_every: u32,
    /// Updates per training round, > 0.
    pub gradient_steps: u32,
    /// The target critics move every this many updates, > 0.
    pub target_update_every: u32,
    /// Clip each network's gradient to this global norm; 0 disables it.
    pub max_grad_norm: f32,
}

impl rlc_sac_config {
    fn from_core(c: &SacConfig) -> Self {
        let dims = c.action_dim() as f32;
        let (entropy, alpha, auto_target_entropy, target_entropy) = match c.entropy {
            EntropyCoefficient::Fixed(alpha) => (RLC_ENTROPY_FIXED, alpha, 1, -dims),
            EntropyCoefficient::Auto {
                initial,
                target_entropy,
            } => (
                RLC_ENTROPY_AUTO,
                initial,
                u32::from(target_entropy.is_none()),
                target_entropy.unwrap_or(-dims),
            ),
        };
        let schedule = |s| rlc_schedule::from_core(s, c.learning_rate_clock);
        Self {
            actor: rlc_mlp_config::from_shape(&c.actor),
            critic: rlc_critic_config::from_core(&c.critic),
            action_bounds: rlc_action_bounds::from_core(&c.action_bounds),
            replay_capacity: count(c.replay_capacity),
            batch_size: count(c.batch_size),
            gamma: c.gamma,
            tau: c.tau,
            optimizer: rlc_optimizer::from_core(&c.optimizer),
            actor_learning_rate: schedule(&c.actor_learning_rate),
            critic_learning_rate: schedule(&c.critic_learning_rate),
            alpha_learning_rate: schedule(&c.alpha_learning_rate),
            entropy,
            alpha,
            auto_target_entropy,
            target_entropy,
            learning_starts: count(c.learning_starts),
            random_steps: count(c.random_steps),
            train_every: c.train_every,
            gradient_steps: c.gradient_steps,
            target_update_every: c.target_update_every,
            max_grad_norm: c.max_grad_norm,
        }
    }

    /// The core configuration, validated: unknown codes give
    /// `RLC_ERR_UNKNOWN_CODE`, bad network shapes `RLC_ERR_INVALID_SHAPE`,
    /// values out of their domain (a flag other than 0 or 1, shapes that do
    /// not fit together) `RLC_ERR_INVALID_CONFIG`.
    fn to_core(self) -> Result<SacConfig, rlc_status> {
        let ([actor_learning_rate, critic_learning_rate, alpha_learning_rate], learning_rate_clock) =
            learning_rates([
                self.actor_learning_rate,
                self.critic_learning_rate,
                self.alpha_learning_rate,
            ])?;
        let entropy = match self.entropy {
            RLC_ENTROPY_FIXED => EntropyCoefficient::Fixed(self.alpha),
            RLC_ENTROPY_AUTO => EntropyCoefficient::Auto {
                initial: self.alpha,
                target_entropy: match flag(self.auto_target_entropy) {
                    Ok(true) => None,
                    Ok(false) => Some(self.target_entropy),
                    Err(_) => return Err(rlc_status::RLC_ERR_INVALID_CONFIG),
                },
            },
            _ => return Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        };
        let cfg = SacConfig {
            actor: self.actor.to_shape()?,
            critic: self.critic.to_core()?,
            action_bounds: self.action_bounds.to_core()?,
            replay_capacity: self.replay_capacity as usize,
            batch_size: self.batch_size as usize,
            gamma: self.gamma,
            tau: self.tau,
            optimizer: self.optimizer.to_core(actor_learning_rate.value(0))?,
            actor_learning_rate,
            critic_learning_rate,
            alpha_learning_rate,
            learning_rate_clock,
            entropy,
            learning_starts: u64::from(self.learning_starts),
            random_steps: u64::from(self.random_steps),
            train_every: self.train_every,
            gradient_steps: self.gradient_steps,
            target_update_every: self.target_update_every,
            max_grad_norm: self.max_grad_norm,
        };
        cfg.validate()?;
        Ok(cfg)
    }
}

/// A SAC agent living in caller memory (opaque; a pointer to the start of
/// that memory). Not thread-safe: one call at a time per agent; distinct
/// agents are independent.
// Not `#[repr(C)]`: cbindgen then declares it as an incomplete type.
pub struct rlc_sac {
    _private: [u8; 0],
}

type SacObject = Object<Sac<'static>>;

/// The agent behind a handle.
///
/// # Safety
/// See [`object::get`].
unsafe fn sac<'a>(handle: *const rlc_sac) -> Result<&'a mut Sac<'static>, rlc_status> {
    // Safety: forwarded contract.
    unsafe { object::get(handle.cast_mut().cast::<SacObject>(), tag::SAC) }
}

/// Fills `*out_config` with the defaults, the core's `SacConfig::default()`:
/// RL-Zoo's Pendulum-v1 row over Stable-Baselines3's defaults (3
/// observations, one torque in `[−2, 2]`; policy 256 → 256 → 2 and
/// concatenated critics 256 → 256 → 1, ReLU; Adam at 10⁻³ for the networks
/// and `ln α`; γ = 0.99, τ = 0.005, batch 256, replay 10⁶; the first 100
/// steps uniform random actions and no learning, then one update per step,
/// targets every update; α learned from 1 towards the target entropy
/// −1). Its replay needs about 36 MB; the tests use 64-64 networks and a
/// replay of 10,000.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`).
///
/// # Safety
/// `out_config` must be NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_config_default(out_config: *mut rlc_sac_config) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let out = unsafe { Out::new(out_config)? };
        out.write(rlc_sac_config::from_core(&SacConfig::default()));
        Ok(())
    })())
}

/// Validates `config` and writes the bytes (`*out_size`) and alignment
/// (`*out_align`, always `RLC_MEM_ALIGN`) of the memory an agent needs.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config with an unknown code
/// (`RLC_ERR_UNKNOWN_CODE`), a network that cannot be built
/// (`RLC_ERR_INVALID_SHAPE`), or a value out of its domain, a flag other
/// than 0 or 1, networks that do not fit the agent or a memory larger than
/// the address space (`RLC_ERR_INVALID_CONFIG`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `out_size` and `out_align`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_mem_size(
    config: *const rlc_sac_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (config, size_slot, align_slot) =
            unsafe { (read(config)?, Out::new(out_size)?, Out::new(out_align)?) };
        let cfg = config.to_core()?;
        let size =
            SacObject::mem_size(Sac::mem_len(&cfg)).ok_or(rlc_status::RLC_ERR_INVALID_CONFIG)?;
        size_slot.write(size);
        align_slot.write(RLC_MEM_ALIGN);
        Ok(())
    })())
}

/// Makes an agent of `config` in `mem` (`mem_len` bytes, at least what
/// [`rlc_sac_mem_size`] said, aligned to `RLC_MEM_ALIGN`): the policy and
/// both critics drawn from a generator seeded by `seed` (every later random
/// draw comes from it too), the target critics equal to the critics, α at
/// its initial value, an empty replay. Writes the handle (`mem` itself) to
/// `*out_agent`. The caller owns `mem`; it must stay valid and unmoved, and
/// be used for nothing else, while the agent is in use. After init no call
/// allocates. On failure `*out_agent` is untouched and `mem` holds no agent
/// (calls on it are refused with `RLC_ERR_NOT_INITIALIZED`).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config refused as by [`rlc_sac_mem_size`]
/// (`RLC_ERR_UNKNOWN_CODE`, `RLC_ERR_INVALID_SHAPE`,
/// `RLC_ERR_INVALID_CONFIG`); `mem_len` below what `rlc_sac_mem_size` says
/// (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `mem` NULL or valid for
/// reads and writes of `mem_len` bytes; `out_agent` NULL or valid for
/// writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_init(
    config: *const rlc_sac_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_sac,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        unsafe { object::claim(mem, mem_len)? };
        // Safety: the caller's contract.
        let (config, out) = unsafe { (read(config)?, Out::new(out_agent)?) };
        let cfg = config.to_core()?;
        let build = |arena: &'static mut [f32]| Ok(Sac::new(cfg, arena, seed)?);
        // Safety: `mem` was checked by `claim`; its validity is the caller's
        // contract.
        let object = unsafe { object::build(mem, mem_len, tag::SAC, Sac::mem_len(&cfg), build)? };
        out.write(object.cast::<rlc_sac>());
        Ok(())
    })())
}

/// Writes a sampled action for one observation (`obs_len` floats, the
/// policy's inputs) to `out_action` (`action_len` floats, the bounds'
/// `dims`): uniform in the bounds during the first `random_steps` steps,
/// else `tanh(mean + σ·ε)` with `ε ~ N(0, I)`, mapped onto the bounds.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the policy's inputs or `action_len` not the bounds' `dims`
/// (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`); a policy output that is not finite
/// (`RLC_ERR_DIVERGED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out_action` NULL or `action_len` writable
/// floats that no other argument overlaps.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_act(
    agent: *mut rlc_sac,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut f32,
    action_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { sac(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::act(a, false, obs, obs_len, out_action, action_len) }
    })())
}

/// Writes the deterministic action `tanh(mean(s))`, mapped onto the
/// bounds, to `out_action` (what SAC is evaluated with); draws nothing from
/// the generator.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the policy's inputs or `action_len` not the bounds' `dims`
/// (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`); a policy output that is not finite
/// (`RLC_ERR_DIVERGED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out_action` NULL or `action_len` writable
/// floats that no other argument overlaps.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_act_greedy(
    agent: *mut rlc_sac,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut f32,
    action_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { sac(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::act(a, true, obs, obs_len, out_action, action_len) }
    })())
}

/// Records a transition: `obs` (`obs_len` floats), the `action` taken
/// (`action_len` floats, each within its bounds), the `reward`, `next_obs`
/// (`next_obs_len` floats), `terminated` (1 if `next_obs` is terminal: no
/// bootstrap) and `truncated` (1 if a time limit cut the episode: the
/// bootstrap is kept). Either flag ends the episode. A refused transition
/// changes nothing.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` or
/// `next_obs_len` not the policy's inputs or `action_len` not the bounds'
/// `dims` (`RLC_ERR_LENGTH`); a NaN or infinite observation, next
/// observation, reward or action (`RLC_ERR_NON_FINITE`); an action outside
/// the bounds (`RLC_ERR_INVALID_ACTION`); `terminated` or `truncated` other
/// than 0 or 1 (`RLC_ERR_INVALID_ARGUMENT`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `action` NULL or `action_len` readable
/// floats; `next_obs` NULL or `next_obs_len` readable floats.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one per field of a transition
pub unsafe extern "C" fn rlc_sac_observe(
    agent: *mut rlc_sac,
    obs: *const f32,
    obs_len: usize,
    action: *const f32,
    action_len: usize,
    reward: f32,
    next_obs: *const f32,
    next_obs_len: usize,
    terminated: u32,
    truncated: u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { sac(agent)? };
        // Safety: the caller's contract.
        unsafe {
            ac::observe(
                a,
                obs,
                obs_len,
                action,
                action_len,
                reward,
                next_obs,
                next_obs_len,
                terminated,
                truncated,
            )
        }
    })())
}

/// Runs the updates the schedule calls for now (each: both critics on the
/// soft target, then the policy through the updated critics, then α when
/// tuned, and the target critics by τ every `target_update_every`
/// updates); writes how many ran to `*out_updates` and their mean critic
/// loss (the two critics' `½·mean (Q − y)²` summed) to `*out_loss` (0 when
/// none ran). On `RLC_ERR_DIVERGED` no non-finite value has entered a
/// network, target, α or optimizer state, and the outputs are untouched.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an update that
/// would write a value that is not finite (`RLC_ERR_DIVERGED`, as above).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_updates` and
/// `out_loss` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_train_when_due(
    agent: *mut rlc_sac,
    out_updates: *mut u32,
    out_loss: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { sac(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::train_when_due(a, out_updates, out_loss) }
    })())
}

/// Ends an episode abandoned without a terminated or truncated transition:
/// the episode counter and per-episode schedules advance.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused).
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_end_episode(agent: *mut rlc_sac) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { sac(agent)? };
        a.end_episode();
        Ok(())
    })())
}

/// Writes the steps, episodes and updates so far to `*out_counters`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_counters` NULL
/// or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_counters(
    agent: *const rlc_sac,
    out_counters: *mut rlc_counters,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sac(agent)?, Out::new(out_counters)?) };
        out.write(a.counters().into());
        Ok(())
    })())
}

/// Writes the entropy coefficient α now to `*out_alpha`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_alpha` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_alpha(agent: *const rlc_sac, out_alpha: *mut f32) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sac(agent)?, Out::new(out_alpha)?) };
        out.write(a.alpha());
        Ok(())
    })())
}

/// Writes the agent's configuration to `*out_config`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_config` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_config_of(
    agent: *const rlc_sac,
    out_config: *mut rlc_sac_config,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sac(agent)?, Out::new(out_config)?) };
        out.write(rlc_sac_config::from_core(a.config()));
        Ok(())
    })())
}

/// Writes the bytes of the policy network saved as a policy
/// ([`rlc_sac_save_policy`]) to `*out_size`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_size` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_policy_saved_size(
    agent: *const rlc_sac,
    out_size: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sac(agent)?, Out::new(out_size)?) };
        out.write(ac::policy_saved_len(a));
        Ok(())
    })())
}

/// Saves the policy network alone as a policy (loadable by `rlc_mlp_load`
/// on any target) to `out` (`out_len` bytes, at least
/// [`rlc_sac_policy_saved_size`]); writes the bytes used to
/// `*out_written`. `rlc_mlp_predict` on it gives `2·dims` outputs, the
/// means then the log standard deviations; with `u[i] = tanh(mean[i])`
/// the action is `low[i] + (u[i] + 1)·(high[i] − low[i])/2`, what
/// [`rlc_sac_act_greedy`] returns. `out` is untouched on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `out_len` above
/// `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); `out_len` below
/// [`rlc_sac_policy_saved_size`] (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out` NULL or
/// `out_len` writable bytes that no other argument overlaps; `out_written`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_save_policy(
    agent: *const rlc_sac,
    out: *mut u8,
    out_len: usize,
    out_written: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { sac(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::save_policy(a, out, out_len, out_written) }
    })())
}

/// Writes the bytes of a checkpoint now ([`rlc_sac_save`]) to `*out_size`.
/// It grows with the replay until the replay is full.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_size` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_saved_size(
    agent: *const rlc_sac,
    out_size: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sac(agent)?, Out::new(out_size)?) };
        out.write(a.saved_len()?);
        Ok(())
    })())
}

/// Saves a checkpoint (policy, both critics and their targets, every
/// optimizer, ln α and its optimizer, counters, generator, replay:
/// everything an exact resumption needs; not the hyperparameters) to `out`
/// (`out_len` bytes, at least [`rlc_sac_saved_size`]); writes the bytes
/// used to `*out_written`. It also loads as a policy (`rlc_mlp_load`: the
/// actor). `out` is untouched on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `out_len` above
/// `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); `out_len` below [`rlc_sac_saved_size`]
/// (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out` NULL or
/// `out_len` writable bytes that no other argument overlaps; `out_written`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_save(
    agent: *const rlc_sac,
    out: *mut u8,
    out_len: usize,
    out_written: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { sac(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::save(a, out, out_len, out_written) }
    })())
}

/// Restores a checkpoint from `bytes` (`bytes_len` bytes, possibly more
/// than the checkpoint) into an agent whose configuration has the saved
/// actor and critic shapes, optimizer kind and replay capacity. The agent
/// is unchanged on failure; on success it continues exactly as the saved
/// agent would have (given the same configuration).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `bytes_len`
/// above `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); bytes that are truncated,
/// damaged or malformed (`RLC_ERR_CORRUPT`), of another format version
/// (`RLC_ERR_VERSION`) or that hold a NaN or infinity
/// (`RLC_ERR_NON_FINITE`); a checkpoint of other actor or critic shapes,
/// optimizer kind or replay capacity (`RLC_ERR_SHAPE_MISMATCH`); a policy
/// or another agent's checkpoint (`RLC_ERR_WRONG_KIND`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sac_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `bytes` NULL or
/// `bytes_len` readable bytes.
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_load(
    agent: *mut rlc_sac,
    bytes: *const u8,
    bytes_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { sac(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::load(a, bytes, bytes_len) }
    })())
}
