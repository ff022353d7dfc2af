//! A fixed-capacity ring of transitions in caller memory.
//!
//! Storage is struct-of-arrays inside one `f32` slice: observations,
//! next observations, actions, rewards and flags, each a contiguous column,
//! so that pushing is a few copies and a sampled batch is gathered row by
//! row into caller scratch. Discrete actions are stored as `f32`, which is
//! exact for indices below 2²⁴.

use crate::error::{check_len, check_min_len};
use crate::{Error, Rng};

/// `flags` value bit: the next state is terminal.
pub const TERMINATED: f32 = 1.0;
/// `flags` value bit: the episode was cut by a time limit.
pub const TRUNCATED: f32 = 2.0;

/// Sizes of a replay buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReplayShape {
    /// Transitions kept; the oldest is overwritten first.
    pub capacity: usize,
    /// Observation length.
    pub obs_dim: usize,
    /// Action length (1 for a discrete action).
    pub action_dim: usize,
}

impl ReplayShape {
    /// Floats of storage: `capacity × (2·obs_dim + action_dim + 2)`
    /// (`usize::MAX` if that overflows).
    pub const fn mem_len(&self) -> usize {
        self.capacity.saturating_mul(self.floats_per_transition())
    }

    /// Floats stored per transition.
    pub const fn floats_per_transition(&self) -> usize {
        2 * self.obs_dim + self.action_dim + 2
    }

    /// Checks that every size is nonzero.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |field, reason| Err(Error::InvalidConfig { field, reason });
        if self.capacity == 0 {
            return bad("replay_capacity", "must be > 0");
        }
        if self.obs_dim == 0 || self.action_dim == 0 {
            return bad("obs_dim", "observation and action sizes must be > 0");
        }
        Ok(())
    }
}

/// A sampled batch, gathered into caller buffers (rows of `obs_dim` and
/// `action_dim`). `not_done[i]` is 0 where the next state is terminal and 1
/// otherwise (truncation keeps the bootstrap).
#[derive(Debug)]
pub struct Batch<'a> {
    /// Observations (`batch × obs_dim`).
    pub obs: &'a mut [f32],
    /// Actions (`batch × action_dim`).
    pub actions: &'a mut [f32],
    /// Rewards (`batch`).
    pub rewards: &'a mut [f32],
    /// Next observations (`batch × obs_dim`).
    pub next_obs: &'a mut [f32],
    /// Bootstrap masks (`batch`).
    pub not_done: &'a mut [f32],
}

/// A ring buffer of transitions over borrowed storage.
///
/// ```
/// use rlcore::replay::{Replay, ReplayShape};
/// use rlcore::Rng;
/// let shape = ReplayShape { capacity: 4, obs_dim: 2, action_dim: 1 };
/// let mut mem = [0.0; 4 * 7];
/// let mut replay = Replay::new(shape, &mut mem).unwrap();
/// replay.push(&[0.0, 1.0], &[1.0], 0.5, &[1.0, 1.0], false, false).unwrap();
/// assert_eq!(replay.len(), 1);
/// let mut indices = [0usize; 3];
/// replay.sample_indices(&mut Rng::new(1), &mut indices).unwrap();
/// assert_eq!(indices, [0, 0, 0]);
/// ```
#[derive(Debug)]
pub struct Replay<'a> {
    shape: ReplayShape,
    // The columns and the ring position are visible to `crate::persist`,
    // which saves and restores them.
    pub(crate) obs: &'a mut [f32],
    pub(crate) next_obs: &'a mut [f32],
    pub(crate) actions: &'a mut [f32],
    pub(crate) rewards: &'a mut [f32],
    pub(crate) flags: &'a mut [f32],
    pub(crate) len: usize,
    pub(crate) head: usize,
}

impl<'a> Replay<'a> {
    /// An empty buffer over `mem` ([`ReplayShape::mem_len`] floats).
    pub fn new(shape: ReplayShape, mem: &'a mut [f32]) -> Result<Self, Error> {
        shape.validate()?;
        check_len("replay memory", shape.mem_len(), mem.len())?;
        let cap = shape.capacity;
        let (obs, rest) = mem.split_at_mut(cap * shape.obs_dim);
        let (next_obs, rest) = rest.split_at_mut(cap * shape.obs_dim);
        let (actions, rest) = rest.split_at_mut(cap * shape.action_dim);
        let (rewards, flags) = rest.split_at_mut(cap);
        Ok(Self {
            shape,
            obs,
            next_obs,
            actions,
            rewards,
            flags,
            len: 0,
            head: 0,
        })
    }

    /// The sizes.
    pub fn shape(&self) -> &ReplayShape {
        &self.shape
    }

    /// Transitions held (at most the capacity).
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` before the first push.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Slot the next push writes (the oldest transition once full).
    pub fn head(&self) -> usize {
        self.head
    }

    /// Appends a transition in O(1), overwriting the oldest when full.
    /// Inputs are checked for length and finiteness first; a refused
    /// transition changes nothing.
    pub fn push(
        &mut self,
        obs: &[f32],
        action: &[f32],
        reward: f32,
        next_obs: &[f32],
        terminated: bool,
        truncated: bool,
    ) -> Result<(), Error> {
        let (od, ad) = (self.shape.obs_dim, self.shape.action_dim);
        check_len("obs", od, obs.len())?;
        check_len("next_obs", od, next_obs.len())?;
        check_len("action", ad, action.len())?;
        crate::error::check_finite("obs", obs)?;
        crate::error::check_finite("next_obs", next_obs)?;
        crate::error::check_finite("action", action)?;
        if !reward.is_finite() {
            return Err(Error::NonFinite("reward"));
        }
        let i = self.head;
        self.obs[i * od..(i + 1) * od].copy_from_slice(obs);
        self.next_obs[i * od..(i + 1) * od].copy_from_slice(next_obs);
        self.actions[i * ad..(i + 1) * ad].copy_from_slice(action);
        self.rewards[i] = reward;
        let mut flags = 0.0;
        if terminated {
            flags += TERMINATED;
        }
        if truncated {
            flags += TRUNCATED;
        }
        self.flags[i] = flags;
        self.head = if i + 1 == self.shape.capacity {
            0
        } else {
            i + 1
        };
        self.len = (self.len + 1).min(self.shape.capacity);
        Ok(())
    }

    /// Fills `indices` with slots drawn uniformly **with replacement** from
    /// the transitions held (as Stable-Baselines3 does; with replacement
    /// keeps a draw O(1) and needs no scratch).
    pub fn sample_indices(&self, rng: &mut Rng, indices: &mut [usize]) -> Result<(), Error> {
        if self.len == 0 {
            return Err(Error::InvalidConfig {
                field: "replay",
                reason: "cannot sample from an empty buffer",
            });
        }
        for index in indices.iter_mut() {
            *index = rng.index(self.len);
        }
        Ok(())
    }

    /// Draws `batch_size` transitions uniformly with replacement and copies
    /// them into `batch` (the draws [`Replay::sample_indices`] would make,
    /// without an index buffer).
    pub fn sample(
        &self,
        rng: &mut Rng,
        batch_size: usize,
        batch: &mut Batch<'_>,
    ) -> Result<(), Error> {
        if self.len == 0 {
            return Err(Error::InvalidConfig {
                field: "replay",
                reason: "cannot sample from an empty buffer",
            });
        }
        let (od, ad) = (self.shape.obs_dim, self.shape.action_dim);
        check_min_len("batch obs", batch_size * od, batch.obs.len())?;
        check_min_len("batch next_obs", batch_size * od, batch.next_obs.len())?;
        check_min_len("batch actions", batch_size * ad, batch.actions.len())?;
        check_min_len("batch rewards", batch_size, batch.rewards.len())?;
        check_min_len("batch not_done", batch_size, batch.not_done.len())?;
        let mut ahead = rng.clone();
        self.prefetch((0..batch_size).map(|_| ahead.index(self.len)));
        for row in 0..batch_size {
            let i = rng.index(self.len);
            self.copy_row(i, row, batch);
        }
        Ok(())
    }

    /// Asks the caches for the rows at `slots` (for [`Replay::sample`], the
    /// draws of a copy of its generator: the same ones). On a replay larger
    /// than the level-2 cache each sampled row misses in each of its five
    /// columns, and the copy, one row after another, then waits for them
    /// about one at a time; requested together they arrive together. Changes
    /// no value, only when the lines arrive.
    #[inline]
    fn prefetch(&self, slots: impl Iterator<Item = usize>) {
        #[cfg(all(target_arch = "x86_64", not(miri)))]
        {
            use core::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            let (od, ad) = (self.shape.obs_dim, self.shape.action_dim);
            let columns: [(&[f32], usize); 5] = [
                (self.obs, od),
                (self.next_obs, od),
                (self.actions, ad),
                (self.rewards, 1),
                (self.flags, 1),
            ];
            for i in slots {
                for (column, width) in columns {
                    if let Some(value) = column.get(i * width) {
                        // Safety: a prefetch reads nothing architecturally
                        // and never faults; the pointer is to an element of
                        // the column (SSE, part of every x86-64).
                        unsafe { _mm_prefetch::<_MM_HINT_T0>((value as *const f32).cast()) };
                    }
                }
            }
        }
        #[cfg(not(all(target_arch = "x86_64", not(miri))))]
        slots.for_each(drop);
    }

    fn copy_row(&self, i: usize, row: usize, batch: &mut Batch<'_>) {
        let (od, ad) = (self.shape.obs_dim, self.shape.action_dim);
        batch.obs[row * od..(row + 1) * od].copy_from_slice(&self.obs[i * od..(i + 1) * od]);
        batch.next_obs[row * od..(row + 1) * od]
            .copy_from_slice(&self.next_obs[i * od..(i + 1) * od]);
        batch.actions[row * ad..(row + 1) * ad]
            .copy_from_slice(&self.actions[i * ad..(i + 1) * ad]);
        batch.rewards[row] = self.rewards[i];
        let terminated = self.flags[i] == TERMINATED || self.flags[i] == TERMINATED + TRUNCATED;
        batch.not_done[row] = if terminated { 0.0 } else { 1.0 };
    }

    /// Copies the transitions at `indices` into `batch`.
    pub fn gather(&self, indices: &[usize], batch: &mut Batch<'_>) -> Result<(), Error> {
        self.gather_rows(indices.len(), |row| indices[row], batch)
    }

    /// [`Replay::gather`] for slots kept as `u32` (a prioritised batch's).
    pub(crate) fn gather_slots(&self, slots: &[u32], batch: &mut Batch<'_>) -> Result<(), Error> {
        self.gather_rows(slots.len(), |row| slots[row] as usize, batch)
    }

    fn gather_rows(
        &self,
        n: usize,
        slot: impl Fn(usize) -> usize,
        batch: &mut Batch<'_>,
    ) -> Result<(), Error> {
        let (od, ad) = (self.shape.obs_dim, self.shape.action_dim);
        check_min_len("batch obs", n * od, batch.obs.len())?;
        check_min_len("batch next_obs", n * od, batch.next_obs.len())?;
        check_min_len("batch actions", n * ad, batch.actions.len())?;
        check_min_len("batch rewards", n, batch.rewards.len())?;
        check_min_len("batch not_done", n, batch.not_done.len())?;
        if (0..n).any(|row| slot(row) >= self.len) {
            return Err(Error::InvalidConfig {
                field: "indices",
                reason: "must be below the number of transitions held",
            });
        }
        self.prefetch((0..n).map(&slot));
        for row in 0..n {
            self.copy_row(slot(row), row, batch);
        }
        Ok(())
    }

    /// The stored transition at slot `i`: observation, action, reward, next
    /// observation, terminated, truncated.
    #[allow(clippy::type_complexity)]
    pub fn get(&self, i: usize) -> Option<(&[f32], &[f32], f32, &[f32], bool, bool)> {
        if i >= self.len {
            return None;
        }
        let (od, ad) = (self.shape.obs_dim, self.shape.action_dim);
        let flags = self.flags[i];
        Some((
            &self.obs[i * od..(i + 1) * od],
            &self.actions[i * ad..(i + 1) * ad],
            self.rewards[i],
            &self.next_obs[i * od..(i + 1) * od],
            flags == TERMINATED || flags == TERMINATED + TRUNCATED,
            flags == TRUNCATED || flags == TERMINATED + TRUNCATED,
        ))
    }

    /// Forgets every transition (storage is kept).
    pub fn clear(&mut self) {
        self.len = 0;
        self.head = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec;

    fn shape(capacity: usize) -> ReplayShape {
        ReplayShape {
            capacity,
            obs_dim: 2,
            action_dim: 1,
        }
    }

    #[test]
    fn wraps_around_and_overwrites_the_oldest() {
        let mut mem = vec![0.0; shape(3).mem_len()];
        let mut r = Replay::new(shape(3), &mut mem).unwrap();
        for t in 0..5 {
            let x = t as f32;
            r.push(&[x, -x], &[x], 10.0 * x, &[x + 1.0, 0.0], t == 4, t == 3)
                .unwrap();
        }
        assert_eq!((r.len(), r.head()), (3, 2));
        // Slots hold t = 3, 4 (in slots 0, 1) and t = 2 (slot 2).
        let (obs, action, reward, next, term, trunc) = r.get(0).unwrap();
        assert_eq!(
            (obs, action, reward, next, term, trunc),
            (
                &[3.0, -3.0][..],
                &[3.0][..],
                30.0,
                &[4.0, 0.0][..],
                false,
                true
            )
        );
        assert!(r.get(1).unwrap().4);
        assert_eq!(r.get(2).unwrap().2, 20.0);
        assert!(r.get(3).is_none());
        let mut b = (
            vec![0.0; 4],
            vec![0.0; 2],
            vec![0.0; 2],
            vec![0.0; 4],
            vec![0.0; 2],
        );
        let mut batch = Batch {
            obs: &mut b.0,
            actions: &mut b.1,
            rewards: &mut b.2,
            next_obs: &mut b.3,
            not_done: &mut b.4,
        };
        r.gather(&[1, 0], &mut batch).unwrap();
        // Terminated cuts the bootstrap; truncated does not.
        assert_eq!(b.4, [0.0, 1.0]);
        assert_eq!(b.2, [40.0, 30.0]);
        assert_eq!(b.0, [4.0, -4.0, 3.0, -3.0]);
    }

    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn sampling_is_uniform_over_held_transitions() {
        let mut mem = vec![0.0; shape(10).mem_len()];
        let mut r = Replay::new(shape(10), &mut mem).unwrap();
        for t in 0..7 {
            r.push(&[t as f32, 0.0], &[0.0], 0.0, &[0.0, 0.0], false, false)
                .unwrap();
        }
        let mut rng = Rng::new(4);
        let mut counts = [0u32; 10];
        let mut idx = [0usize; 70];
        for _ in 0..1000 {
            r.sample_indices(&mut rng, &mut idx).unwrap();
            for &i in &idx {
                counts[i] += 1;
            }
        }
        // 70,000 draws over 7 slots: each near 10,000 (chi-square, 6 dof, p ≈ 1e-4).
        assert!(counts[7..].iter().all(|&c| c == 0));
        let chi2: f64 = counts[..7]
            .iter()
            .map(|&c| (f64::from(c) - 10_000.0).powi(2) / 10_000.0)
            .sum();
        assert!(chi2 < 27.9, "{counts:?}");
    }

    #[test]
    fn bad_input_changes_nothing() {
        let mut mem = vec![0.0; shape(2).mem_len()];
        let mut r = Replay::new(shape(2), &mut mem).unwrap();
        assert!(r
            .push(&[f32::NAN, 0.0], &[0.0], 0.0, &[0.0, 0.0], false, false)
            .is_err());
        assert!(r
            .push(
                &[0.0, 0.0],
                &[0.0],
                f32::INFINITY,
                &[0.0, 0.0],
                false,
                false
            )
            .is_err());
        assert!(r
            .push(&[0.0], &[0.0], 0.0, &[0.0, 0.0], false, false)
            .is_err());
        assert_eq!(r.len(), 0);
        assert!(r.sample_indices(&mut Rng::new(1), &mut [0]).is_err());
        assert!(Replay::new(shape(0), &mut []).is_err());
        assert!(Replay::new(shape(2), &mut mem[1..]).is_err());
    }
}
