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

use super::bytes::{check_f32s, read_f32s, Reader, Writer};
use super::policy::{self, PolicySection};
use super::{
    check_room, container_len, open, read_rng, section, tag, write_crc, write_header, write_rng,
    write_section_header, SavedKind, SavedReplay, RNG_STATE_PADDED,
};
use crate::agents::dqn::Dqn;
use crate::nn::{MlpRef, MlpShape};
use crate::optim::Optimizer;
use crate::prioritized::{max_priority_for, MIN_PRIORITY};
use crate::replay::{TERMINATED, TRUNCATED};
use crate::{Error, Rng};

/// Bytes of the counters section's payload.
const STATE_PAYLOAD: usize = 3 * 8 + 4 + 4 + RNG_STATE_PADDED;

/// Sections of a checkpoint without prioritised replay (one more with it).
pub(super) const SECTIONS: u32 = 5;

/// The optimizer's code in the format.
pub(super) const fn optimizer_code(optimizer: &Optimizer) -> u32 {
    match optimizer {
        Optimizer::Sgd(_) => 0,
        Optimizer::Adam(_) => 1,
    }
}

/// A checkpoint's sections after the policy, checked for internal
/// consistency; the arrays still as (finite) bytes.
pub(super) struct Checkpoint<'a> {
    target: &'a [u8],
    optimizer_code: u32,
    optimizer_steps: u32,
    optimizer_state: &'a [u8],
    steps: u64,
    episodes: u64,
    updates: u64,
    pending_updates: u32,
    rng: Rng,
    capacity: usize,
    len: usize,
    head: usize,
    obs: &'a [u8],
    next_obs: &'a [u8],
    actions: &'a [u8],
    rewards: &'a [u8],
    flags: &'a [u8],
    /// With prioritised replay: the largest priority so far and the first
    /// `len` slots' priorities.
    priorities: Option<(f32, &'a [u8])>,
}

/// A `u32` read as `usize`, refused as corrupt if not equal to `expected`.
pub(super) fn expect_size(
    r: &mut Reader<'_>,
    expected: usize,
    what: &'static str,
) -> Result<(), Error> {
    if r.size()? == expected {
        Ok(())
    } else {
        Err(Error::Corrupt(what))
    }
}

/// Decodes the `f32` at index `i` of a float byte array.
pub(super) fn float_at(bytes: &[u8], i: usize) -> Option<f32> {
    let start = i.checked_mul(4)?;
    let word = bytes.get(start..start.checked_add(4)?)?;
    let mut b = [0u8; 4];
    b.copy_from_slice(word);
    Some(f32::from_le_bytes(b))
}

impl<'a> Checkpoint<'a> {
    /// The replay memory it holds.
    pub(super) fn replay(&self) -> SavedReplay {
        SavedReplay {
            capacity: self.capacity,
            len: self.len,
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

        let mut r = section(body, tag::TARGET)?;
        expect_size(&mut r, params, "target parameter count")?;
        let target = r.f32_bytes(params)?;
        r.finish("target section length")?;

        let mut r = section(body, tag::OPTIMIZER)?;
        let optimizer_code = r.u32()?;
        let per_param = match optimizer_code {
            0 => 1,
            1 => 2,
            _ => return Err(Error::Corrupt("unknown optimizer code")),
        };
        let optimizer_steps = r.u32()?;
        expect_size(&mut r, per_param * params, "optimizer state length")?;
        let optimizer_state = r.f32_bytes(per_param * params)?;
        r.finish("optimizer section length")?;

        let mut r = section(body, tag::DQN_STATE)?;
        let steps = r.u64()?;
        let episodes = r.u64()?;
        let updates = r.u64()?;
        let pending_updates = r.u32()?;
        let capacity = r.size()?;
        let rng = read_rng(&mut r)?;
        r.finish("state section length")?;

        let mut r = section(body, tag::REPLAY)?;
        expect_size(&mut r, capacity, "replay capacity")?;
        let obs_dim = shape.inputs();
        expect_size(&mut r, obs_dim, "replay observation length")?;
        expect_size(&mut r, 1, "replay action length")?;
        let len = r.size()?;
        let head = r.size()?;
        // A ring that only ever grows from slot 0: until it is full, the
        // next slot is the count; once full, any slot.
        let consistent =
            capacity > 0 && len <= capacity && head < capacity && (len == capacity || head == len);
        if !consistent {
            return Err(Error::Corrupt("replay position"));
        }
        let obs_floats = len.checked_mul(obs_dim).ok_or(Error::Corrupt("size"))?;
        let obs = r.f32_bytes(obs_floats)?;
        let next_obs = r.f32_bytes(obs_floats)?;
        let actions = r.f32_bytes(len)?;
        let rewards = r.f32_bytes(len)?;
        let flags = r.f32_bytes(len)?;
        r.finish("replay section length")?;

        for bytes in [target, optimizer_state, obs, next_obs, rewards] {
            check_f32s(bytes)?;
        }
        let outputs = shape.outputs() as f32;
        for i in 0..len {
            let action = float_at(actions, i).ok_or(Error::Corrupt("actions"))?;
            // Also refuses NaN: every comparison with it is false.
            if !(action >= 0.0 && action < outputs && action == libm::truncf(action)) {
                return Err(Error::Corrupt("replay action"));
            }
            let flag = float_at(flags, i).ok_or(Error::Corrupt("flags"))?;
            if ![0.0, TERMINATED, TRUNCATED, TERMINATED + TRUNCATED].contains(&flag) {
                return Err(Error::Corrupt("replay flags"));
            }
        }
        let priorities = if sections > SECTIONS {
            Some(parse_priorities(body, capacity, len)?)
        } else {
            None
        };
        Ok(Self {
            target,
            optimizer_code,
            optimizer_steps,
            optimizer_state,
            steps,
            episodes,
            updates,
            pending_updates,
            rng,
            capacity,
            len,
            head,
            obs,
            next_obs,
            actions,
            rewards,
            flags,
            priorities,
        })
    }
}

/// The priorities section of a replay of `capacity` slots holding `len`:
/// the running maximum, finite and at most what the tree can sum, and
/// `len` priorities between the smallest kept and that maximum (every
/// stored priority is at most the running maximum).
fn parse_priorities<'a>(
    body: &mut Reader<'a>,
    capacity: usize,
    len: usize,
) -> Result<(f32, &'a [u8]), Error> {
    let mut r = section(body, tag::PRIORITIES)?;
    expect_size(&mut r, capacity, "priorities capacity")?;
    expect_size(&mut r, len, "priorities held")?;
    let max = r.f32()?;
    let leaves = r.f32_bytes(len)?;
    r.finish("priorities section length")?;
    // Also refuses NaN: every comparison with it is false.
    if !(max >= MIN_PRIORITY && max <= max_priority_for(capacity)) {
        return Err(Error::Corrupt("largest priority"));
    }
    for i in 0..len {
        let p = float_at(leaves, i).ok_or(Error::Corrupt("priorities"))?;
        if !(p >= MIN_PRIORITY && p <= max) {
            return Err(Error::Corrupt("priority"));
        }
    }
    Ok((max, leaves))
}

impl Dqn<'_> {
    /// Bytes of this agent's checkpoint now (it grows with the replay until
    /// the replay is full). Refused if it would exceed the format's 4 GiB.
    pub fn saved_len(&self) -> Result<usize, Error> {
        let (network, params) = (&self.config().network, self.params().len());
        let state = self.config().optimizer.state_len(params);
        let replay_floats = self
            .replay
            .len
            .checked_mul(2 * network.inputs() + 3)
            .ok_or(Error::InvalidConfig {
                field: "replay_capacity",
                reason: "too large to save",
            })?;
        // Priorities: capacity, count, the maximum, a float per transition.
        let priorities = self.replay.len.saturating_mul(4).saturating_add(12);
        let payloads = [
            policy::payload_len(network),
            4 + 4 * params,
            12 + 4 * state,
            STATE_PAYLOAD,
            replay_floats
                .checked_mul(4)
                .and_then(|b| b.checked_add(20))
                .unwrap_or(usize::MAX),
            priorities,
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

        write_section_header(&mut w, tag::TARGET, 4 + 4 * b.target.len())?;
        w.size(b.target.len())?;
        w.f32s(b.target)?;

        let state = &*b.optimizer_state;
        write_section_header(&mut w, tag::OPTIMIZER, 12 + 4 * state.len())?;
        w.u32(optimizer_code(&cfg.optimizer))?;
        w.u32(self.optimizer_steps)?;
        w.size(state.len())?;
        w.f32s(state)?;

        write_section_header(&mut w, tag::DQN_STATE, STATE_PAYLOAD)?;
        w.u64(self.counters.steps)?;
        w.u64(self.counters.episodes)?;
        w.u64(self.counters.updates)?;
        w.u32(self.pending_updates)?;
        w.size(cfg.replay_capacity)?;
        write_rng(&mut w, &self.rng)?;

        let replay = &self.replay;
        let (n, od) = (replay.len, cfg.obs_dim());
        write_section_header(&mut w, tag::REPLAY, 20 + 4 * n * (2 * od + 3))?;
        w.size(cfg.replay_capacity)?;
        w.size(od)?;
        w.size(1)?;
        w.size(n)?;
        w.size(replay.head)?;
        w.f32s(column(replay.obs, n * od))?;
        w.f32s(column(replay.next_obs, n * od))?;
        w.f32s(column(replay.actions, n))?;
        w.f32s(column(replay.rewards, n))?;
        w.f32s(column(replay.flags, n))?;
        if let Some(priorities) = &self.priorities {
            write_section_header(&mut w, tag::PRIORITIES, 12 + 4 * n)?;
            w.size(cfg.replay_capacity)?;
            w.size(n)?;
            w.f32(priorities.max_priority)?;
            w.f32s(column(priorities.tree.priorities(), n))?;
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
            || c.optimizer_code != optimizer_code(&cfg.optimizer)
            || c.capacity != cfg.replay_capacity
            || c.priorities.is_some() != self.priorities.is_some()
        {
            return Err(Error::ShapeMismatch);
        }

        // Every size matches the agent's buffers now, so none of the copies
        // below can fail halfway.
        let od = cfg.obs_dim();
        let b = &mut self.buffers;
        read_f32s(params, b.online)?;
        read_f32s(c.target, b.target)?;
        read_f32s(c.optimizer_state, b.optimizer_state)?;
        let replay = &mut self.replay;
        copy_prefix(c.obs, replay.obs, c.len * od)?;
        copy_prefix(c.next_obs, replay.next_obs, c.len * od)?;
        copy_prefix(c.actions, replay.actions, c.len)?;
        copy_prefix(c.rewards, replay.rewards, c.len)?;
        copy_prefix(c.flags, replay.flags, c.len)?;
        replay.len = c.len;
        replay.head = c.head;
        if let (Some(priorities), Some((max, leaves))) = (&mut self.priorities, c.priorities) {
            let tree = &mut priorities.tree;
            let cap = cfg.replay_capacity;
            let held = tree.nodes.get_mut(cap..).ok_or(Error::ShapeMismatch)?;
            let (loaded, empty) = held.split_at_mut(c.len.min(held.len()));
            read_f32s(leaves, loaded)?;
            empty.fill(0.0);
            tree.rebuild();
            priorities.max_priority = max;
        }
        self.optimizer_steps = c.optimizer_steps;
        self.pending_updates = c.pending_updates;
        self.counters.steps = c.steps;
        self.counters.episodes = c.episodes;
        self.counters.updates = c.updates;
        self.rng = c.rng;
        Ok(())
    }
}

/// The first `floats` values of a replay column (all of them are held).
pub(super) fn column(values: &[f32], floats: usize) -> &[f32] {
    values.get(..floats).unwrap_or(values)
}

/// Decodes `floats` floats from `bytes` into the front of `column`.
pub(super) fn copy_prefix(bytes: &[u8], column: &mut [f32], floats: usize) -> Result<(), Error> {
    let dst = column.get_mut(..floats).ok_or(Error::ShapeMismatch)?;
    read_f32s(bytes, dst)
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
