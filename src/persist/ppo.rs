//! PPO checkpoints: [`Ppo::save`] and [`Ppo::load`].
//!
//! Five sections, in this order: the actor as the policy section (so a
//! PPO checkpoint loads as an inference-only network, as the other
//! agents'); the critic (tag 13, the policy section's payload; absent for
//! a shared network, whose checkpoint has four sections); the
//! optimizer (tag 3: kind 1 Adam, its step count, `S = 2P` and the `S`
//! moment floats over all parameters); the state (tag 14: steps,
//! episodes, updates as `u64`; transitions in the rollout, 1 if an action
//! is pending, the generator's 24 bytes, the observation count's `f64`
//! bits as a `u64`, the last update's KL (`f32`) and epochs, then `L` and
//! the `L` log standard deviations, `O` and the observation means and
//! variances, `2O` floats, the discounted return's count (`f64` bits),
//! mean and variance (`f32`), then `E` and the `E` environments' returns,
//! `E` 0 without reward normalisation; a checkpoint saved before these
//! fields existed ends after the observation statistics and loads as an
//! agent without reward normalisation; with gSDE only, `M` and the `M`
//! floats of the environments' exploration matrices, and `L` is then
//! `latent × dims`); the rollout (tag 15: environments, steps,
//! observation length, floats per action, then every slot's observations,
//! actions, log-probabilities, values, rewards and episode ends, and the
//! environments' last values).

use super::bytes::{check_f32s, read_f32s, Reader, Writer};
use super::components::{
    optimizer_payload, read_counts, read_optimizer, write_counts, write_optimizer, COUNTS_LEN,
};
use super::policy::{self, PolicySection};
use super::{
    check_room, container_len, open, read_rng, section, tag, write_crc, write_header, write_rng,
    write_section_header, SavedKind,
};
use crate::agents::ppo::{Ppo, RunningStats};
use crate::agents::Counters;
use crate::nn::MlpRef;
use crate::{Error, Rng};

/// Sections of a PPO checkpoint.
pub(super) const SECTIONS: u32 = 5;

/// The parsed sections after the policy, still as bytes where they are
/// floats (checked finite).
pub(super) struct Checkpoint<'a> {
    /// `None` for one network with a value output (`shared`).
    pub(super) critic: Option<PolicySection<'a>>,
    optimizer_steps: u32,
    moments: &'a [u8],
    counters: Counters,
    filled: usize,
    pending: bool,
    rng: Rng,
    obs_count: f64,
    last_kl: f32,
    last_epochs: u32,
    log_std: &'a [u8],
    obs_stats: &'a [u8],
    return_stats: RunningStats,
    env_returns: &'a [u8],
    sde_matrices: &'a [u8],
    n_envs: usize,
    n_steps: usize,
    obs_dim: usize,
    action_width: usize,
    rollout: &'a [u8],
}

impl<'a> Checkpoint<'a> {
    /// Parses the sections after the policy.
    // Not inlined: `rlc_saved_inspect` calls every kind's parse from one
    // function, whose stack frame would otherwise hold all of them at once
    // (2.6 KB instead of 1.3 on a Cortex-M4).
    #[inline(never)]
    pub(super) fn parse(body: &mut Reader<'a>, sections: u32) -> Result<Self, Error> {
        // A shared network's checkpoint has no critic section.
        let critic = if sections == SECTIONS {
            Some(policy::read_network_section(
                body,
                tag::VALUE,
                "critic section length",
            )?)
        } else {
            None
        };
        let optimizer = read_optimizer(body, None)?;
        if optimizer.code != 1 {
            return Err(Error::Corrupt("optimizer kind"));
        }
        let (optimizer_steps, moments) = (optimizer.steps, optimizer.state);

        let mut r = section(body, tag::PPO_STATE)?;
        let counters = read_counts(&mut r)?;
        let filled = r.size()?;
        let pending = match r.u32()? {
            0 => false,
            1 => true,
            _ => return Err(Error::Corrupt("pending flag")),
        };
        let rng = read_rng(&mut r)?;
        let obs_count = f64::from_bits(r.u64()?);
        if !(obs_count.is_finite() && obs_count > 0.0) {
            return Err(Error::Corrupt("observation count"));
        }
        let last_kl = r.f32()?;
        let last_epochs = r.u32()?;
        let log_std_len = r.size()?;
        let log_std = r.f32_bytes(log_std_len)?;
        let obs_dim = r.size()?;
        let obs_stats = r.f32_bytes(obs_dim.checked_mul(2).ok_or(Error::Corrupt("sizes"))?)?;
        // Checkpoints saved before reward normalisation existed end the
        // state section here: they load as an agent without it, whose
        // statistics are the starting ones and which keeps no returns.
        let (return_stats, env_returns) = if r.remaining() == 0 {
            (RunningStats::START, &[][..])
        } else {
            let stats = RunningStats {
                count: f64::from_bits(r.u64()?),
                mean: r.f32()?,
                var: r.f32()?,
            };
            if !(stats.count.is_finite() && stats.count > 0.0) {
                return Err(Error::Corrupt("return count"));
            }
            if !(stats.mean.is_finite() && stats.var.is_finite()) || stats.var < 0.0 {
                return Err(Error::Corrupt("return statistics"));
            }
            let len = r.size()?;
            (stats, r.f32_bytes(len)?)
        };
        // gSDE's exploration matrices, only where the agent has them (a
        // build without gSDE leaves them unread, and refuses the section's
        // length).
        let sde_matrices = if !cfg!(feature = "sde") || r.remaining() == 0 {
            &[][..]
        } else {
            let len = r.size()?;
            r.f32_bytes(len)?
        };
        r.finish("state section length")?;
        check_f32s(log_std)?;
        check_f32s(obs_stats)?;
        check_f32s(env_returns)?;
        check_f32s(sde_matrices)?;

        let mut r = section(body, tag::ROLLOUT)?;
        let (n_envs, n_steps, rollout_obs, action_width) =
            (r.size()?, r.size()?, r.size()?, r.size()?);
        if rollout_obs != obs_dim {
            return Err(Error::Corrupt("observation length"));
        }
        let n = n_envs.checked_mul(n_steps).ok_or(Error::Corrupt("sizes"))?;
        let floats = n
            .checked_mul(obs_dim + action_width + 4)
            .and_then(|f| f.checked_add(n_envs))
            .ok_or(Error::Corrupt("sizes"))?;
        let rollout = r.f32_bytes(floats)?;
        r.finish("rollout section length")?;
        check_f32s(rollout)?;
        if filled > n || (pending && filled == n) {
            return Err(Error::Corrupt("rollout position"));
        }
        Ok(Self {
            critic,
            optimizer_steps,
            moments,
            counters,
            filled,
            pending,
            rng,
            obs_count,
            last_kl,
            last_epochs,
            log_std,
            obs_stats,
            return_stats,
            env_returns,
            sde_matrices,
            n_envs,
            n_steps,
            obs_dim,
            action_width,
            rollout,
        })
    }
}

/// Bytes of the state section's payload.
fn state_len(agent: &Ppo<'_>) -> usize {
    let o = agent.config().obs_dim();
    COUNTS_LEN
        + 8
        + 24
        + 8
        + 8
        + 4
        + 4 * agent.log_std().len()
        + 4
        + 8 * o
        + 20
        + 4 * agent.returns().0.len()
        + match agent.sde_matrices().len() {
            m if cfg!(feature = "sde") && m > 0 => 4 + 4 * m,
            _ => 0,
        }
}

impl Ppo<'_> {
    /// Bytes of this agent's checkpoint (the same all its life).
    pub fn saved_len(&self) -> Result<usize, Error> {
        let cfg = self.config();
        let (n, o) = (cfg.rollout_len(), cfg.obs_dim());
        let width = self.rollout_actions().len() / n;
        let params = self.all_params().len();
        let actor = policy::payload_len(&cfg.actor);
        // Adam: two moments a parameter.
        let optimizer = optimizer_payload(2 * params);
        let state = state_len(self);
        let rollout = 16 + 4 * (n * (o + width + 4) + cfg.n_envs);
        // No critic section with `shared`.
        let total = if cfg.shared {
            container_len(&[actor, optimizer, state, rollout])
        } else {
            let critic = policy::payload_len(&cfg.critic);
            container_len(&[actor, critic, optimizer, state, rollout])
        };
        total.ok_or(Error::InvalidConfig {
            field: "n_steps",
            reason: "a checkpoint this large exceeds the format's 4 GiB",
        })
    }

    /// Saves a checkpoint (the module documentation lists its sections) to
    /// the front of `out`, which needs [`Ppo::saved_len`] bytes; returns the
    /// bytes written. `out` is untouched on failure.
    pub fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
        let total = self.saved_len()?;
        check_room(out, total)?;
        let cfg = self.config();
        let mut w = Writer::new(out);
        let sections = SECTIONS - u32::from(cfg.shared);
        write_header(&mut w, SavedKind::PpoCheckpoint, total, sections)?;
        policy::write_section(&mut w, &MlpRef::new(&cfg.actor, self.actor_params())?)?;
        if !cfg.shared {
            let critic = MlpRef::new(&cfg.critic, self.critic_params())?;
            policy::write_network_section(&mut w, tag::VALUE, &critic)?;
        }

        write_optimizer(&mut w, 1, self.adam_steps(), self.moments())?;

        let o = cfg.obs_dim();
        let log_std = self.log_std();
        let (mean, var) = self.raw_obs_stats();
        let counters = self.counters();
        write_section_header(&mut w, tag::PPO_STATE, state_len(self))?;
        write_counts(&mut w, &counters)?;
        w.size(self.rollout_filled())?;
        w.u32(u32::from(self.pending()))?;
        write_rng(&mut w, self.rng())?;
        w.u64(self.obs_count().to_bits())?;
        let (kl, epochs) = self.last_update();
        w.f32(kl)?;
        w.u32(epochs)?;
        w.size(log_std.len())?;
        w.f32s(log_std)?;
        w.size(o)?;
        w.f32s(mean)?;
        w.f32s(var)?;
        let (returns, stats) = self.returns();
        w.u64(stats.count.to_bits())?;
        w.f32(stats.mean)?;
        w.f32(stats.var)?;
        w.size(returns.len())?;
        w.f32s(returns)?;
        let matrices = self.sde_matrices();
        if cfg!(feature = "sde") && !matrices.is_empty() {
            w.size(matrices.len())?;
            w.f32s(matrices)?;
        }

        let n = cfg.rollout_len();
        let actions = self.rollout_actions();
        let parts = self.rollout_parts();
        write_section_header(
            &mut w,
            tag::ROLLOUT,
            16 + 4 * (n * (o + actions.len() / n + 4) + cfg.n_envs),
        )?;
        w.size(cfg.n_envs)?;
        w.size(cfg.n_steps)?;
        w.size(o)?;
        w.size(actions.len() / n)?;
        for part in parts {
            w.f32s(part)?;
        }
        write_crc(&mut w)
    }

    /// Restores a checkpoint made by [`Ppo::save`] of an agent with the
    /// same networks (the whole shapes), policy and rollout sizes, else
    /// [`Error::ShapeMismatch`] (the hyperparameters are the agent's own,
    /// as for every kind); other
    /// kinds are refused with [`Error::WrongKind`]. On failure the agent
    /// is unchanged.
    pub fn load(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let mut saved = open(bytes)?;
        if saved.kind != SavedKind::PpoCheckpoint {
            return Err(Error::WrongKind);
        }
        let actor = policy::read_section(&mut saved.body)?;
        let c = Checkpoint::parse(&mut saved.body, saved.sections)?;
        saved.body.finish("bytes after the last section")?;
        let cfg = *self.config();
        let n = cfg.rollout_len();
        if actor.shape != cfg.actor
            || c.critic.as_ref().map(|c| c.shape) != (!cfg.shared).then_some(cfg.critic)
            || c.moments.len() != 4 * 2 * self.all_params().len()
            || c.log_std.len() != 4 * self.log_std().len()
            || c.obs_dim != cfg.obs_dim()
            || c.env_returns.len() != 4 * self.returns().0.len()
            || c.sde_matrices.len() != 4 * self.sde_matrices().len()
            || (c.n_envs, c.n_steps) != (cfg.n_envs, cfg.n_steps)
            || c.action_width * n != self.rollout_actions().len()
        {
            return Err(Error::ShapeMismatch);
        }
        // Every size matches: none of the copies below can fail halfway.
        let (a, l) = (cfg.actor.param_count(), self.log_std().len());
        let state = self.state_mut();
        let (actor_params, rest) = state.params.split_at_mut(a.min(state.params.len()));
        let (log_std, critic_params) = rest.split_at_mut(l.min(rest.len()));
        read_f32s(actor.params, actor_params)?;
        read_f32s(c.log_std, log_std)?;
        read_f32s(c.critic.map_or(&[][..], |c| c.params), critic_params)?;
        read_f32s(c.moments, state.moments)?;
        let o = cfg.obs_dim();
        read_f32s(c.obs_stats.get(..4 * o).unwrap_or(&[]), state.obs_mean)?;
        read_f32s(c.obs_stats.get(4 * o..).unwrap_or(&[]), state.obs_var)?;
        read_f32s(c.env_returns, state.env_returns)?;
        read_f32s(c.sde_matrices, state.sde_matrices)?;
        *state.return_stats = c.return_stats;
        let mut at = 0;
        for part in state.rollout {
            let bytes = c
                .rollout
                .get(at..at + 4 * part.len())
                .ok_or(Error::ShapeMismatch)?;
            read_f32s(bytes, part)?;
            at += 4 * part.len();
        }
        *state.filled = c.filled;
        *state.pending = c.pending;
        *state.adam_steps = c.optimizer_steps;
        *state.rng = c.rng;
        *state.obs_count = c.obs_count;
        *state.last_kl = c.last_kl;
        *state.last_epochs = c.last_epochs;
        *state.counters = c.counters;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::crc32::crc32;
    use super::*;
    use crate::agents::ppo::RewardNorm;
    use crate::agents::{DiscreteAgent, Transition};
    use std::vec;
    use std::vec::Vec;

    /// The checkpoint of `cfg`'s agent after a few steps.
    fn checkpoint(cfg: crate::agents::ppo::PpoConfig) -> Vec<u8> {
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 3).unwrap();
        for t in 0..5 {
            let obs = [0.1 * t as f32, -0.2, 0.05, 0.3];
            let action = DiscreteAgent::act(&mut agent, &obs).unwrap();
            let tr = Transition {
                obs: &obs,
                action,
                reward: 1.0,
                next_obs: &obs,
                terminated: t == 3,
                truncated: false,
            };
            DiscreteAgent::observe(&mut agent, &tr).unwrap();
        }
        let mut bytes = vec![0u8; agent.saved_len().unwrap()];
        let len = agent.save(&mut bytes).unwrap();
        bytes.truncate(len);
        bytes
    }

    /// A checkpoint as the format was before reward normalisation: the
    /// state section without the return's statistics and returns (20 bytes
    /// for an agent without it), the lengths and the CRC made anew.
    fn without_return_fields(bytes: &[u8]) -> Vec<u8> {
        let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let mut at = 24;
        while word(at) as u32 != tag::PPO_STATE {
            at += 8 + word(at + 4);
        }
        let len = word(at + 4);
        let end = at + 8 + len;
        let mut old = [&bytes[..end - 20], &bytes[end..]].concat();
        old[at + 4..at + 8].copy_from_slice(&((len - 20) as u32).to_le_bytes());
        let total = old.len();
        old[16..20].copy_from_slice(&(total as u32).to_le_bytes());
        let crc = crc32(&old[..total - 4]);
        old[total - 4..].copy_from_slice(&crc.to_le_bytes());
        old
    }

    /// A shared network's checkpoint has no critic section (four in all),
    /// says what it holds to `inspect`, and loads only into a shared agent
    /// of its shapes, as a separate critic's only into a separate one.
    #[test]
    fn a_shared_checkpoint_has_no_critic_and_loads_only_shared() {
        use crate::nn::{Activation, MlpShape};
        let plain = crate::agents::ppo::PpoConfig::default();
        let shared = crate::agents::ppo::PpoConfig {
            shared: true,
            actor: MlpShape::new(4)
                .dense(64, Activation::Tanh)
                .dense(64, Activation::Tanh)
                .dense(3, Activation::Linear),
            ..plain
        };
        let bytes = checkpoint(shared);
        let sections = u32::from_le_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!(sections, SECTIONS - 1);
        let info = crate::persist::inspect(&bytes).unwrap();
        assert_eq!(info.kind, SavedKind::PpoCheckpoint);
        assert_eq!(info.shape, shared.actor);
        let mut mem = vec![0.0f32; Ppo::mem_len(&shared)];
        let mut agent = Ppo::new(shared, &mut mem, 9).unwrap();
        agent.load(&bytes).unwrap();
        let mut again = vec![0u8; bytes.len()];
        agent.save(&mut again).unwrap();
        assert!(again == bytes, "a loaded shared checkpoint saves as it was");
        // A separate critic's checkpoint into the shared agent, and the
        // shared one into an agent with a critic: the shapes differ.
        assert_eq!(agent.load(&checkpoint(plain)), Err(Error::ShapeMismatch));
        let separate = crate::agents::ppo::PpoConfig {
            actor: shared.actor,
            ..plain
        };
        // (Three actions and a critic: the same actor shape.)
        let mut mem = vec![0.0f32; Ppo::mem_len(&separate)];
        let mut other = Ppo::new(separate, &mut mem, 9).unwrap();
        assert_eq!(other.load(&bytes), Err(Error::ShapeMismatch));
        assert_eq!(agent.load(&checkpoint(separate)), Err(Error::ShapeMismatch));
    }

    /// Bytes saved before reward normalisation existed load, into an agent
    /// without it, as the same agent: saving it again gives today's bytes
    /// of that agent. An agent that normalises rewards refuses them.
    #[test]
    fn a_checkpoint_from_before_reward_normalisation_loads() {
        let cfg = crate::agents::ppo::PpoConfig::default();
        let today = checkpoint(cfg);
        let old = without_return_fields(&today);
        assert_eq!(old.len(), today.len() - 20);

        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 8).unwrap();
        agent.load(&old).unwrap();
        let mut again = vec![0u8; agent.saved_len().unwrap()];
        agent.save(&mut again).unwrap();
        assert!(again == today, "the old checkpoint loaded as another agent");

        let normalising = crate::agents::ppo::PpoConfig {
            reward_norm: Some(RewardNorm::default()),
            ..cfg
        };
        let mut mem = vec![0.0f32; Ppo::mem_len(&normalising)];
        let mut agent = Ppo::new(normalising, &mut mem, 8).unwrap();
        assert_eq!(agent.load(&old), Err(Error::ShapeMismatch));
    }
}
