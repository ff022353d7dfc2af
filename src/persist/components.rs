//! The sections that belong to one component each, written and read here
//! once for every agent that has the component: a network's target and
//! its optimizer's state, the counters, the replay and the prioritised
//! replay's priorities. An agent's checkpoint (`dqn.rs`,
//! `actor_critic.rs`, `ppo.rs`, `sarsa.rs`) is the list of its components'
//! sections in their order; the layouts are in the [module
//! documentation](super).
//!
//! Each reader checks what its section alone can tell (lengths, codes,
//! finite values, a consistent ring position) and returns the arrays still
//! as bytes; the agent checks the sections against each other and against
//! itself, and only then restores, so that a refused load writes nothing.

use super::bytes::{check_f32s, read_f32s, Reader, Writer};
use super::{read_rng, section, tag, write_rng, write_section_header, RNG_STATE_PADDED};
use crate::agents::Counters;
use crate::optim::Optimizer;
use crate::prioritized::{max_priority_for, Priorities, MIN_PRIORITY};
use crate::replay::{Replay, ReplayShape, TERMINATED, TRUNCATED};
use crate::{Error, Rng};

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

/// Decodes `floats` floats from `bytes` into the front of `column`.
pub(super) fn copy_prefix(bytes: &[u8], column: &mut [f32], floats: usize) -> Result<(), Error> {
    let dst = column.get_mut(..floats).ok_or(Error::ShapeMismatch)?;
    read_f32s(bytes, dst)
}

/// The first `floats` values of a column (all of them are held).
fn column(values: &[f32], floats: usize) -> &[f32] {
    values.get(..floats).unwrap_or(values)
}

// --- A network's target (tag 2) --------------------------------------------

/// Payload bytes of a target section of `params` floats.
pub(super) const fn target_payload(params: usize) -> usize {
    4 + 4 * params
}

/// Writes a target section: the parameter count and the parameters.
pub(super) fn write_target(w: &mut Writer<'_>, target: &[f32]) -> Result<(), Error> {
    write_section_header(w, tag::TARGET, target_payload(target.len()))?;
    w.size(target.len())?;
    w.f32s(target)
}

/// Reads a target section of `params` finite floats, as bytes.
pub(super) fn read_target<'b>(body: &mut Reader<'b>, params: usize) -> Result<&'b [u8], Error> {
    let mut r = section(body, tag::TARGET)?;
    expect_size(&mut r, params, "target parameter count")?;
    let target = r.f32_bytes(params)?;
    r.finish("target section length")?;
    check_f32s(target)?;
    Ok(target)
}

// --- An optimizer's state (tag 3) ------------------------------------------

/// The optimizer's code in the format.
pub(super) const fn optimizer_code(optimizer: &Optimizer) -> u32 {
    match optimizer {
        Optimizer::Sgd(_) => 0,
        Optimizer::Adam(_) => 1,
    }
}

/// Payload bytes of an optimizer section with `state` floats.
pub(super) const fn optimizer_payload(state: usize) -> usize {
    12 + 4 * state
}

/// Writes an optimizer section: the code, the step count and the state.
pub(super) fn write_optimizer(
    w: &mut Writer<'_>,
    code: u32,
    steps: u32,
    state: &[f32],
) -> Result<(), Error> {
    write_section_header(w, tag::OPTIMIZER, optimizer_payload(state.len()))?;
    w.u32(code)?;
    w.u32(steps)?;
    w.size(state.len())?;
    w.f32s(state)
}

/// An optimizer section: its code, step count and (finite) state as bytes.
#[derive(Clone, Copy)]
pub(super) struct SavedOptimizer<'b> {
    pub code: u32,
    pub steps: u32,
    pub state: &'b [u8],
}

/// Reads an optimizer section. With `params`, its state must be the code's
/// floats per parameter (SGD's momentum 1, Adam's moments 2) times that
/// many; without, any length.
pub(super) fn read_optimizer<'b>(
    body: &mut Reader<'b>,
    params: Option<usize>,
) -> Result<SavedOptimizer<'b>, Error> {
    let mut r = section(body, tag::OPTIMIZER)?;
    let code = r.u32()?;
    let per_param = match code {
        0 => 1,
        1 => 2,
        _ => return Err(Error::Corrupt("unknown optimizer code")),
    };
    let steps = r.u32()?;
    let len = r.size()?;
    if params.is_some_and(|p| p.checked_mul(per_param) != Some(len)) {
        return Err(Error::Corrupt("optimizer state length"));
    }
    let state = r.f32_bytes(len)?;
    r.finish("optimizer section length")?;
    check_f32s(state)?;
    Ok(SavedOptimizer { code, steps, state })
}

// --- Counters and the generator (the front of a state section) -------------

/// Bytes of the counters: steps, episodes and updates as `u64`.
pub(super) const COUNTS_LEN: usize = 3 * 8;

/// Writes the counters.
pub(super) fn write_counts(w: &mut Writer<'_>, c: &Counters) -> Result<(), Error> {
    w.u64(c.steps)?;
    w.u64(c.episodes)?;
    w.u64(c.updates)
}

/// Reads the counters.
pub(super) fn read_counts(r: &mut Reader<'_>) -> Result<Counters, Error> {
    Ok(Counters {
        steps: r.u64()?,
        episodes: r.u64()?,
        updates: r.u64()?,
    })
}

/// An off-policy agent's clock: its counters, the updates due and not yet
/// run, the replay capacity (a check against the replay section) and the
/// generator. DQN's state section is this; DDPG's, TD3's and SAC's start
/// with it.
pub(super) struct SavedClock {
    pub counters: Counters,
    pub pending: u32,
    pub capacity: usize,
    pub rng: Rng,
}

/// Bytes of a [`SavedClock`].
pub(super) const CLOCK_LEN: usize = COUNTS_LEN + 4 + 4 + RNG_STATE_PADDED;

impl SavedClock {
    pub(super) fn write(
        w: &mut Writer<'_>,
        counters: &Counters,
        pending: u32,
        capacity: usize,
        rng: &Rng,
    ) -> Result<(), Error> {
        write_counts(w, counters)?;
        w.u32(pending)?;
        w.size(capacity)?;
        write_rng(w, rng)
    }

    pub(super) fn read(r: &mut Reader<'_>) -> Result<Self, Error> {
        Ok(Self {
            counters: read_counts(r)?,
            pending: r.u32()?,
            capacity: r.size()?,
            rng: read_rng(r)?,
        })
    }
}

// --- The replay (tag 5) -----------------------------------------------------

/// Payload bytes of the replay section of `replay` now, or `None` if that
/// overflows.
pub(super) fn replay_payload(replay: &Replay<'_>) -> Option<usize> {
    replay
        .len
        .checked_mul(replay.shape().floats_per_transition())?
        .checked_mul(4)?
        .checked_add(20)
}

/// Writes the replay section: the shape, the count, the next slot, then
/// the first `len` slots of each column.
pub(super) fn write_replay(w: &mut Writer<'_>, replay: &Replay<'_>) -> Result<(), Error> {
    let s = *replay.shape();
    let payload = replay_payload(replay).ok_or(Error::Corrupt("size"))?;
    let (n, od, ad) = (replay.len, s.obs_dim, s.action_dim);
    write_section_header(w, tag::REPLAY, payload)?;
    w.size(s.capacity)?;
    w.size(od)?;
    w.size(ad)?;
    w.size(n)?;
    w.size(replay.head)?;
    w.f32s(column(replay.obs, n * od))?;
    w.f32s(column(replay.next_obs, n * od))?;
    w.f32s(column(replay.actions, n * ad))?;
    w.f32s(column(replay.rewards, n))?;
    w.f32s(column(replay.flags, n))
}

/// A replay section, checked: its columns as (finite) bytes.
pub(super) struct SavedReplayColumns<'b> {
    shape: ReplayShape,
    pub len: usize,
    head: usize,
    obs: &'b [u8],
    next_obs: &'b [u8],
    actions: &'b [u8],
    rewards: &'b [u8],
    flags: &'b [u8],
}

/// Reads a replay section of `shape`, each stored action refused unless
/// `action_ok` (a discrete index in range, a unit action in `[−1, 1]`).
pub(super) fn read_replay<'b>(
    body: &mut Reader<'b>,
    shape: ReplayShape,
    action_ok: impl Fn(f32) -> bool,
) -> Result<SavedReplayColumns<'b>, Error> {
    let (capacity, od, ad) = (shape.capacity, shape.obs_dim, shape.action_dim);
    let mut r = section(body, tag::REPLAY)?;
    expect_size(&mut r, capacity, "replay capacity")?;
    expect_size(&mut r, od, "replay observation length")?;
    expect_size(&mut r, ad, "replay action length")?;
    let len = r.size()?;
    let head = r.size()?;
    // A ring that only ever grows from slot 0: until it is full, the next
    // slot is the count; once full, any slot.
    let consistent =
        capacity > 0 && len <= capacity && head < capacity && (len == capacity || head == len);
    if !consistent {
        return Err(Error::Corrupt("replay position"));
    }
    let obs_floats = len.checked_mul(od).ok_or(Error::Corrupt("size"))?;
    let action_floats = len.checked_mul(ad).ok_or(Error::Corrupt("size"))?;
    let obs = r.f32_bytes(obs_floats)?;
    let next_obs = r.f32_bytes(obs_floats)?;
    let actions = r.f32_bytes(action_floats)?;
    let rewards = r.f32_bytes(len)?;
    let flags = r.f32_bytes(len)?;
    r.finish("replay section length")?;
    for bytes in [obs, next_obs, actions, rewards] {
        check_f32s(bytes)?;
    }
    for i in 0..action_floats {
        let a = float_at(actions, i).ok_or(Error::Corrupt("actions"))?;
        if !action_ok(a) {
            return Err(Error::Corrupt("replay action"));
        }
    }
    for i in 0..len {
        let flag = float_at(flags, i).ok_or(Error::Corrupt("flags"))?;
        if ![0.0, TERMINATED, TRUNCATED, TERMINATED + TRUNCATED].contains(&flag) {
            return Err(Error::Corrupt("replay flags"));
        }
    }
    Ok(SavedReplayColumns {
        shape,
        len,
        head,
        obs,
        next_obs,
        actions,
        rewards,
        flags,
    })
}

impl SavedReplayColumns<'_> {
    /// Restores the columns and the ring position into `replay`, whose
    /// shape must be the section's (else `ShapeMismatch`, before anything
    /// is written).
    pub(super) fn restore(&self, replay: &mut Replay<'_>) -> Result<(), Error> {
        if *replay.shape() != self.shape {
            return Err(Error::ShapeMismatch);
        }
        let (n, od, ad) = (self.len, self.shape.obs_dim, self.shape.action_dim);
        copy_prefix(self.obs, replay.obs, n * od)?;
        copy_prefix(self.next_obs, replay.next_obs, n * od)?;
        copy_prefix(self.actions, replay.actions, n * ad)?;
        copy_prefix(self.rewards, replay.rewards, n)?;
        copy_prefix(self.flags, replay.flags, n)?;
        replay.len = n;
        replay.head = self.head;
        Ok(())
    }
}

// --- The priorities of a prioritised replay (tag 12) ------------------------

/// Payload bytes of the priorities section for `len` stored transitions:
/// capacity, count, the maximum and a float per transition.
pub(super) const fn priorities_payload(len: usize) -> usize {
    len.saturating_mul(4).saturating_add(12)
}

/// Writes the priorities section of a replay of `capacity` slots holding
/// `len`.
pub(super) fn write_priorities(
    w: &mut Writer<'_>,
    p: &Priorities<'_>,
    capacity: usize,
    len: usize,
) -> Result<(), Error> {
    write_section_header(w, tag::PRIORITIES, priorities_payload(len))?;
    w.size(capacity)?;
    w.size(len)?;
    w.f32(p.max_priority)?;
    w.f32s(column(p.tree.priorities(), len))
}

/// A priorities section, checked: the running maximum and the stored
/// priorities as bytes.
#[derive(Clone, Copy)]
pub(super) struct SavedPriorities<'b> {
    max: f32,
    leaves: &'b [u8],
}

/// Reads the priorities section of a replay of `capacity` slots holding
/// `len`: the running maximum, finite and at most what the tree can sum,
/// and `len` priorities between the smallest kept and that maximum (every
/// stored priority is at most the running maximum).
pub(super) fn read_priorities<'b>(
    body: &mut Reader<'b>,
    capacity: usize,
    len: usize,
) -> Result<SavedPriorities<'b>, Error> {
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
    Ok(SavedPriorities { max, leaves })
}

impl SavedPriorities<'_> {
    /// Restores the priorities of a replay of `capacity` slots; the sum
    /// tree's inner nodes are recomputed from them, which gives the saved
    /// tree's bits.
    pub(super) fn restore(&self, p: &mut Priorities<'_>, capacity: usize) -> Result<(), Error> {
        let tree = &mut p.tree;
        let held = tree.nodes.get_mut(capacity..).ok_or(Error::ShapeMismatch)?;
        let n = self.leaves.len() / 4;
        let (loaded, empty) = held.split_at_mut(n.min(held.len()));
        read_f32s(self.leaves, loaded)?;
        empty.fill(0.0);
        tree.rebuild();
        p.max_priority = self.max;
        Ok(())
    }
}
