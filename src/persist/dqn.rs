//! DQN checkpoints: everything that a DQN agent's future depends on, so
//! that an agent loaded from a checkpoint continues bit for bit as the
//! saved one would have.
//!
//! Saved: the online network (as the policy section, so the checkpoint
//! also loads as an inference-only policy), the target network, the
//! optimizer's state and step count, the counters, the pending updates, the
//! generator's state and the replay's stored transitions, and with
//! prioritised replay the stored transitions' priorities and the largest
//! priority so far (the sum tree's inner nodes are recomputed from them).
//! Not saved: the
//! hyperparameters (learning rates, ε, γ, …) and the scratch buffers; a
//! checkpoint is loaded into an agent initialised with a configuration
//! whose sizes match (network, optimizer kind, replay capacity), and that
//! agent's hyperparameters apply from then on. Resumption is bit-exact when
//! the configuration is the one the checkpoint was trained with.

use super::bytes::{read_f32s, Reader, Writer};
use super::components::{
    optimizer_code, optimizer_payload, priorities_payload, read_optimizer, read_priorities,
    read_replay, read_target, replay_payload, target_payload, write_optimizer, write_priorities,
    write_replay, write_target, SavedClock, SavedOptimizer, SavedPriorities, SavedReplayColumns,
    CLOCK_LEN,
};
use super::policy::{self, PolicySection};
use super::{
    check_room, container_len, open, section, tag, write_crc, write_header, write_section_header,
    SavedKind, SavedReplay,
};
use crate::agents::dqn::Dqn;
use crate::nn::{MlpRef, MlpShape};
use crate::replay::ReplayShape;
use crate::Error;

/// Sections of a checkpoint without prioritised replay (one more with it).
pub(super) const SECTIONS: u32 = 5;

/// A checkpoint's sections after the policy, each checked by its
/// component; the arrays still as (finite) bytes.
pub(super) struct Checkpoint<'a> {
    target: &'a [u8],
    optimizer: SavedOptimizer<'a>,
    clock: SavedClock,
    replay: SavedReplayColumns<'a>,
    /// With prioritised replay.
    priorities: Option<SavedPriorities<'a>>,
}

impl<'a> Checkpoint<'a> {
    /// The replay memory it holds.
    pub(super) fn replay(&self) -> SavedReplay {
        SavedReplay {
            capacity: self.clock.capacity,
            len: self.replay.len,
            prioritized: self.priorities.is_some(),
        }
    }

    /// Parses the sections after the policy (whose shape is `shape`) of a
    /// checkpoint whose header counts `sections`.
    // Not inlined: `rlc_saved_inspect` calls every kind's parse from one
    // function, whose stack frame would otherwise hold all of them at once
    // (2.6 KB instead of 1.3 on a Cortex-M4).
    #[inline(never)]
    pub(super) fn parse(
        body: &mut Reader<'a>,
        shape: &MlpShape,
        sections: u32,
    ) -> Result<Self, Error> {
        let params = shape.param_count();
        let target = read_target(body, params)?;
        let optimizer = read_optimizer(body, Some(params))?;
        let mut r = section(body, tag::DQN_STATE)?;
        let clock = SavedClock::read(&mut r)?;
        r.finish("state section length")?;
        let replay_shape = ReplayShape {
            capacity: clock.capacity,
            obs_dim: shape.inputs(),
            action_dim: 1,
        };
        let outputs = shape.outputs() as f32;
        // Also refuses NaN: every comparison with it is false.
        let in_range = |a: f32| a >= 0.0 && a < outputs && a == libm::truncf(a);
        let replay = read_replay(body, replay_shape, in_range)?;
        let priorities = if sections > SECTIONS {
            Some(read_priorities(body, clock.capacity, replay.len)?)
        } else {
            None
        };
        Ok(Self {
            target,
            optimizer,
            clock,
            replay,
            priorities,
        })
    }
}

impl Dqn<'_> {
    /// Bytes of this agent's checkpoint now (it grows with the replay until
    /// the replay is full). Refused if it would exceed the format's 4 GiB.
    pub fn saved_len(&self) -> Result<usize, Error> {
        let (network, params) = (&self.config().network, self.params().len());
        let state = self.config().optimizer.state_len(params);
        let replay = replay_payload(&self.replay).ok_or(Error::InvalidConfig {
            field: "replay_capacity",
            reason: "too large to save",
        })?;
        let payloads = [
            policy::payload_len(network),
            target_payload(params),
            optimizer_payload(state),
            CLOCK_LEN,
            replay,
            priorities_payload(self.replay.len),
        ];
        let sections = SECTIONS as usize + usize::from(self.priorities.is_some());
        let payloads = payloads.get(..sections).unwrap_or(&payloads);
        container_len(payloads).ok_or(Error::InvalidConfig {
            field: "replay_capacity",
            reason: "a checkpoint this large exceeds the format's 4 GiB",
        })
    }

    /// Saves a checkpoint (see the [module documentation](crate::persist))
    /// to the front of `out`, which needs [`Dqn::saved_len`] bytes; returns
    /// the bytes written. `out` is untouched on failure.
    ///
    /// ```
    /// use rlcore::agents::dqn::{Dqn, DqnConfig};
    /// use rlcore::agents::Transition;
    /// let cfg = DqnConfig { replay_capacity: 100, learning_starts: 4, batch_size: 4, ..DqnConfig::default() };
    /// let (mut mem_a, mut mem_b) = (vec![0.0; Dqn::mem_len(&cfg)], vec![0.0; Dqn::mem_len(&cfg)]);
    /// let mut a = Dqn::new(cfg, &mut mem_a, 1)?;
    /// for i in 0..10 {
    ///     let obs = [i as f32 * 0.01, 0.0, 0.0, 0.0];
    ///     let action = a.act(&obs)?;
    ///     a.observe(&Transition { obs: &obs, action, reward: 1.0, next_obs: &obs, terminated: false, truncated: false })?;
    ///     a.train_when_due()?;
    /// }
    /// let mut bytes = vec![0u8; a.saved_len()?];
    /// a.save(&mut bytes)?;
    /// let mut b = Dqn::new(cfg, &mut mem_b, 99)?; // another seed: everything is replaced
    /// b.load(&bytes)?;
    /// assert_eq!(a.params(), b.params());
    /// assert_eq!(a.act(&[0.5, 0.0, 0.0, 0.0])?, b.act(&[0.5, 0.0, 0.0, 0.0])?);
    /// # Ok::<(), rlcore::Error>(())
    /// ```
    pub fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
        let total = self.saved_len()?;
        check_room(out, total)?;
        let cfg = self.config();
        let b = &self.buffers;
        for values in [&*b.online, &*b.target, &*b.optimizer_state] {
            crate::error::check_finite("agent state", values)?;
        }
        let mut w = Writer::new(out);
        let sections = SECTIONS + u32::from(self.priorities.is_some());
        write_header(&mut w, SavedKind::DqnCheckpoint, total, sections)?;
        policy::write_section(&mut w, &MlpRef::new(&cfg.network, b.online)?)?;
        write_target(&mut w, b.target)?;
        let code = optimizer_code(&cfg.optimizer);
        write_optimizer(&mut w, code, self.optimizer_steps, b.optimizer_state)?;
        write_section_header(&mut w, tag::DQN_STATE, CLOCK_LEN)?;
        let capacity = cfg.replay_capacity;
        SavedClock::write(
            &mut w,
            &self.counters,
            self.pending_updates,
            capacity,
            &self.rng,
        )?;
        write_replay(&mut w, &self.replay)?;
        if let Some(priorities) = &self.priorities {
            write_priorities(&mut w, priorities, capacity, self.replay.len)?;
        }
        write_crc(&mut w)
    }

    /// Restores a checkpoint made by [`Dqn::save`]. The agent's
    /// configuration must have the checkpoint's network (the whole shape),
    /// optimizer kind and replay capacity, and prioritised replay if and
    /// only if the checkpoint has priorities, else [`Error::ShapeMismatch`];
    /// a policy-only object is refused with [`Error::WrongKind`]. Every
    /// check runs before anything is written: on failure the agent is
    /// unchanged.
    pub fn load(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let mut saved = open(bytes)?;
        if saved.kind != SavedKind::DqnCheckpoint {
            return Err(Error::WrongKind);
        }
        let PolicySection { shape, params } = policy::read_section(&mut saved.body)?;
        let c = Checkpoint::parse(&mut saved.body, &shape, saved.sections)?;
        saved.body.finish("bytes after the last section")?;
        let cfg = *self.config();
        if shape != cfg.network
            || c.optimizer.code != optimizer_code(&cfg.optimizer)
            || c.clock.capacity != cfg.replay_capacity
            || c.priorities.is_some() != self.priorities.is_some()
        {
            return Err(Error::ShapeMismatch);
        }

        // Every size matches the agent's buffers now, so none of the copies
        // below can fail halfway.
        let b = &mut self.buffers;
        read_f32s(params, b.online)?;
        read_f32s(c.target, b.target)?;
        read_f32s(c.optimizer.state, b.optimizer_state)?;
        c.replay.restore(&mut self.replay)?;
        if let (Some(priorities), Some(saved)) = (&mut self.priorities, c.priorities) {
            saved.restore(priorities, cfg.replay_capacity)?;
        }
        self.optimizer_steps = c.optimizer.steps;
        self.pending_updates = c.clock.pending;
        self.counters = c.clock.counters;
        self.rng = c.clock.rng;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{inspect, load_policy, policy_saved_len, save_policy};
    use super::*;
    use crate::agents::dqn::DqnConfig;
    use crate::agents::Transition;
    use crate::nn::Activation;
    use std::vec;
    use std::vec::Vec;

    fn config() -> DqnConfig {
        DqnConfig {
            network: MlpShape::new(3)
                .dense(8, Activation::Relu)
                .dense(2, Activation::Linear),
            replay_capacity: 50,
            batch_size: 8,
            learning_starts: 8,
            epsilon: crate::Schedule::Constant(0.3),
            ..DqnConfig::default()
        }
    }

    /// `steps` transitions of a deterministic toy environment; returns the
    /// actions and the bits of the losses.
    fn run(agent: &mut Dqn<'_>, start: u32, steps: u32) -> Vec<u32> {
        let mut trace = Vec::new();
        for i in start..start + steps {
            let obs = [(i % 7) as f32 * 0.1, (i % 3) as f32, -0.5];
            let action = agent.act(&obs).unwrap();
            let next = [((i + 1) % 7) as f32 * 0.1, ((i + 1) % 3) as f32, -0.5];
            agent
                .observe(&Transition {
                    obs: &obs,
                    action,
                    reward: if action == (i % 2) { 1.0 } else { 0.0 },
                    next_obs: &next,
                    terminated: i % 11 == 10,
                    truncated: i % 13 == 12,
                })
                .unwrap();
            trace.push(action);
            if let Some(loss) = agent.train_when_due().unwrap() {
                trace.push(loss.to_bits());
            }
        }
        trace
    }

    fn checkpoint(agent: &Dqn<'_>) -> Vec<u8> {
        let mut bytes = vec![0u8; agent.saved_len().unwrap()];
        assert_eq!(agent.save(&mut bytes).unwrap(), bytes.len());
        bytes
    }

    /// Saved before and after the replay wraps, with uniform and with
    /// prioritised replay: the loaded agent continues with the same actions
    /// and losses, bit for bit, as the original.
    #[test]
    fn resumption_is_bit_exact() {
        let uniform = config();
        let prioritized = DqnConfig {
            prioritized: Some(crate::prioritized::PrioritizedConfig::default()),
            ..uniform
        };
        for (cfg, before) in [
            (uniform, 20),
            (uniform, 80),
            (prioritized, 20),
            (prioritized, 80),
        ] {
            let mut mem_a = vec![0.0; Dqn::mem_len(&cfg)];
            let mut a = Dqn::new(cfg, &mut mem_a, 3).unwrap();
            run(&mut a, 0, before);
            let bytes = checkpoint(&a);
            let info = inspect(&bytes).unwrap();
            assert_eq!(info.kind, SavedKind::DqnCheckpoint);
            let held = (a.counters().steps as usize).min(cfg.replay_capacity);
            let replay = SavedReplay {
                capacity: cfg.replay_capacity,
                len: held,
                prioritized: cfg.prioritized.is_some(),
            };
            assert_eq!(info.replay, Some(replay));
            let mut mem_b = vec![0.0; Dqn::mem_len(&cfg)];
            let mut b = Dqn::new(cfg, &mut mem_b, 4).unwrap();
            b.load(&bytes).unwrap();
            assert_eq!(checkpoint(&b), bytes);
            assert_eq!(run(&mut a, before, 60), run(&mut b, before, 60));
            assert_eq!(a.params(), b.params());
            assert_eq!(a.counters(), b.counters());
        }
    }

    #[test]
    fn checkpoints_load_as_policies_and_policies_do_not_load_as_checkpoints() {
        let cfg = config();
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, 5).unwrap();
        run(&mut agent, 0, 30);
        let bytes = checkpoint(&agent);
        let mut params = vec![0.0; cfg.network.param_count()];
        load_policy(&bytes, &cfg.network, &mut params).unwrap();
        assert_eq!(params, agent.params());

        let mut policy = vec![0u8; policy_saved_len(&cfg.network)];
        save_policy(
            MlpRef::new(&cfg.network, agent.params()).unwrap(),
            &mut policy,
        )
        .unwrap();
        assert_eq!(agent.load(&policy), Err(Error::WrongKind));
    }

    /// Priorities that no agent can have are refused even under a valid
    /// CRC: one above the running maximum, one below the smallest kept, a
    /// NaN maximum; and a count that disagrees with the replay's.
    #[test]
    fn impossible_priorities_are_refused() {
        let cfg = DqnConfig {
            prioritized: Some(crate::prioritized::PrioritizedConfig::default()),
            ..config()
        };
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, 6).unwrap();
        run(&mut agent, 0, 30);
        let bytes = checkpoint(&agent);
        let n = agent.replay().len();
        let end = bytes.len() - 4; // the CRC's offset
        let max_at = end - 4 * n - 4;
        let held_at = max_at - 4;
        let max = agent.priorities().unwrap().max_priority();
        assert_eq!(
            f32::from_le_bytes(bytes[max_at..max_at + 4].try_into().unwrap()),
            max
        );
        let patched = |at: usize, word: [u8; 4]| {
            let mut b = bytes.clone();
            b[at..at + 4].copy_from_slice(&word);
            let crc = crate::persist::crc32(&b[..end]);
            b[end..].copy_from_slice(&crc.to_le_bytes());
            b
        };
        let mut other_mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut other = Dqn::new(cfg, &mut other_mem, 7).unwrap();
        let before = checkpoint(&other);
        for (at, word, why) in [
            (end - 4, (2.0 * max).to_le_bytes(), "priority"),
            (end - 4, 0.0f32.to_le_bytes(), "priority"),
            (max_at, f32::NAN.to_le_bytes(), "largest priority"),
            (held_at, (n as u32 - 1).to_le_bytes(), "priorities held"),
        ] {
            assert_eq!(other.load(&patched(at, word)), Err(Error::Corrupt(why)));
            assert_eq!(checkpoint(&other), before);
        }
        other.load(&patched(end - 4, max.to_le_bytes())).unwrap();
    }

    #[test]
    fn faults_are_refused_and_the_agent_unchanged() {
        let cfg = config();
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, 6).unwrap();
        run(&mut agent, 0, 30);
        let bytes = checkpoint(&agent);

        let mut mem_b = vec![0.0; Dqn::mem_len(&cfg)];
        let mut other = Dqn::new(cfg, &mut mem_b, 7).unwrap();
        let before = checkpoint(&other);
        let mut refused = |b: &[u8]| {
            let r = other.load(b);
            assert_eq!(checkpoint(&other), before);
            r
        };
        assert_eq!(
            refused(&bytes[..bytes.len() - 1]),
            Err(Error::Corrupt("truncated"))
        );
        for at in (0..bytes.len()).step_by(37) {
            let mut b = bytes.clone();
            b[at] ^= 0x10;
            assert!(refused(&b).is_err(), "byte {at}");
        }

        // Another replay capacity, another network: shape mismatches.
        for cfg_b in [
            DqnConfig {
                replay_capacity: 51,
                ..cfg
            },
            DqnConfig {
                network: MlpShape::new(3)
                    .dense(9, Activation::Relu)
                    .dense(2, Activation::Linear),
                ..cfg
            },
        ] {
            let mut mem_c = vec![0.0; Dqn::mem_len(&cfg_b)];
            let mut c = Dqn::new(cfg_b, &mut mem_c, 8).unwrap();
            assert_eq!(c.load(&bytes), Err(Error::ShapeMismatch));
        }
    }
}
