//! Proportional prioritised experience replay (Schaul et al. 2016, §3.3 and
//! Algorithm 1): transition `i` is replayed with probability
//! `P(i) = pᵢ / Σₖ pₖ`, where `pᵢ = (|δᵢ| + ε)^α` and `δᵢ` is its TD error
//! when it was last replayed, and its update is weighted by the importance
//! sampling weight `wᵢ = (N·P(i))^(−β) / maxⱼ wⱼ`, which undoes the bias of
//! the non-uniform sampling as β is annealed to 1.
//!
//! The priorities live in a [`SumTree`] over the replay's slots, in caller
//! memory. What this module chooses where the paper leaves a choice:
//!
//! - A new transition gets the largest priority stored so far (a running
//!   maximum that starts at 1, as the OpenAI Baselines implementation
//!   does), so that it is replayed at least about as soon as any other.
//! - A batch is stratified: the total is cut into as many equal segments as
//!   the batch has rows and one prefix sum is drawn uniformly in each
//!   (appendix B.2.1), one draw of the generator per row.
//! - `maxⱼ wⱼ` is the batch's largest weight (as Dopamine's Rainbow
//!   normalises), so that `wᵢ = (p_min / pᵢ)^β` with `p_min` the batch's
//!   smallest priority: `N` and the total cancel, every weight is in
//!   `(0, 1]`, and no power of a tiny probability can overflow.
//! - Priorities are kept in `[f32::MIN_POSITIVE, f32::MAX / (2·N)]`: a
//!   transition is never starved by an underflowing power, and no sum in
//!   the tree can overflow.
//! - The TD errors of a batch are turned into priorities before the
//!   agent's update is taken, and written only after it was: a NaN or
//!   infinite error refuses the update, and a refused update leaves the
//!   priorities as they were. A slot drawn twice in a batch keeps the
//!   priority of its last row.

use crate::error::check_len;
use crate::linalg::simd::clamp;
use crate::sum_tree::SumTree;
use crate::{Clock, Error, Rng, Schedule};

/// Hyperparameters of proportional prioritised replay. `Default` is Schaul
/// et al.'s proportional variant, α = 0.6 and β annealed linearly from 0.4
/// to 1 (here over 100,000 environment steps), with ε = 10⁻⁶ (OpenAI
/// Baselines' `prioritized_replay_eps`).
///
/// ```
/// use rlcore::prioritized::PrioritizedConfig;
/// use rlcore::Schedule;
/// let cfg = PrioritizedConfig::default();
/// assert_eq!((cfg.alpha, cfg.epsilon), (0.6, 1e-6));
/// assert!(cfg.validate().is_ok());
/// let bad = PrioritizedConfig { beta: Schedule::Constant(1.5), ..cfg };
/// assert!(bad.validate().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrioritizedConfig {
    /// How much prioritisation is used, α ≥ 0 (0 samples uniformly).
    pub alpha: f32,
    /// Importance-sampling exponent β, values in `[0, 1]` (1 corrects the
    /// sampling bias fully); usually annealed towards 1.
    pub beta: Schedule,
    /// What the β schedule counts.
    pub beta_clock: Clock,
    /// ε > 0 added to `|δ|`, so that no transition's priority is 0.
    pub epsilon: f32,
}

impl Default for PrioritizedConfig {
    fn default() -> Self {
        Self {
            alpha: 0.6,
            beta: Schedule::Linear {
                start: 0.4,
                end: 1.0,
                steps: 100_000,
            },
            beta_clock: Clock::Steps,
            epsilon: 1e-6,
        }
    }
}

impl PrioritizedConfig {
    /// Checks every value: α finite and ≥ 0, β's values in `[0, 1]`, ε
    /// finite and > 0 (NaN fails each).
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |field, reason| Err(Error::InvalidConfig { field, reason });
        if !(self.alpha.is_finite() && self.alpha >= 0.0) {
            return bad("prioritized.alpha", "must be finite and >= 0");
        }
        self.beta.validate("prioritized.beta", 0.0, 1.0)?;
        if !(self.epsilon.is_finite() && self.epsilon > 0.0) {
            return bad("prioritized.epsilon", "must be finite and > 0");
        }
        Ok(())
    }
}

/// The priorities of a replay's slots and the largest one stored so far.
///
/// ```
/// use rlcore::prioritized::{PrioritizedConfig, Priorities};
/// use rlcore::Rng;
/// let cfg = PrioritizedConfig { alpha: 1.0, ..PrioritizedConfig::default() };
/// let mut mem = [0.0f32; Priorities::mem_len(4)];
/// let mut priorities = Priorities::new(&cfg, 4, &mut mem)?;
/// priorities.on_push(0); // a new transition: the largest priority so far, 1
/// priorities.on_push(1);
/// let p = priorities.priority(3.0).unwrap(); // |δ| = 3
/// priorities.update(&[1], &[p]);
/// assert_eq!(priorities.max_priority(), p);
/// let (mut indices, mut weights) = ([0u32; 4], [0.0f32; 4]);
/// priorities.sample(&mut Rng::new(1), 2, 1.0, &mut indices, &mut weights)?;
/// // About four units of priority: [0, 1) is slot 0's, [1, 4) slot 1's;
/// // one draw in each quarter.
/// assert_eq!(indices, [0, 1, 1, 1]);
/// assert_eq!(weights[0], 1.0);
/// assert!((weights[1] - 1.0 / 3.0).abs() < 1e-6);
/// # Ok::<(), rlcore::Error>(())
/// ```
#[derive(Debug)]
pub struct Priorities<'a> {
    alpha: f32,
    epsilon: f32,
    ceiling: f32,
    // Saved and restored by checkpoints (`crate::persist`).
    pub(crate) tree: SumTree<'a>,
    pub(crate) max_priority: f32,
}

/// The smallest priority kept.
pub const MIN_PRIORITY: f32 = f32::MIN_POSITIVE;

/// The largest priority kept for a replay of `capacity` slots: the sums of
/// the tree over them then stay finite.
pub fn max_priority_for(capacity: usize) -> f32 {
    f32::MAX / (2.0 * capacity as f32)
}

impl<'a> Priorities<'a> {
    /// Floats of memory for the priorities of `capacity` slots (the sum
    /// tree's, `2·capacity`).
    pub const fn mem_len(capacity: usize) -> usize {
        SumTree::mem_len(capacity)
    }

    /// Every slot at priority 0 (never sampled) over `mem`
    /// ([`Priorities::mem_len`] floats), the running maximum at 1. `cfg` is
    /// validated.
    pub fn new(
        cfg: &PrioritizedConfig,
        capacity: usize,
        mem: &'a mut [f32],
    ) -> Result<Self, Error> {
        cfg.validate()?;
        Ok(Self {
            alpha: cfg.alpha,
            epsilon: cfg.epsilon,
            ceiling: max_priority_for(capacity),
            tree: SumTree::new(capacity, mem)?,
            max_priority: 1.0,
        })
    }

    /// The sum tree.
    pub fn tree(&self) -> &SumTree<'a> {
        &self.tree
    }

    /// The largest priority stored so far (what a new transition gets).
    pub fn max_priority(&self) -> f32 {
        self.max_priority
    }

    /// `(|δ| + ε)^α` for a TD error `δ`, kept in `[MIN_PRIORITY,
    /// max_priority_for(capacity)]`; `None` if `δ` is NaN or infinite.
    pub fn priority(&self, td_error: f32) -> Option<f32> {
        if !td_error.is_finite() {
            return None;
        }
        // The base is ≥ ε > 0 (∞ if the sum overflows), so the power is
        // never NaN; an overflow to ∞ is capped, an underflow raised.
        let p = power(libm::fabsf(td_error) + self.epsilon, self.alpha);
        Some(clamp(p, MIN_PRIORITY, self.ceiling))
    }

    /// Gives `slot` (just written by the replay) the largest priority so
    /// far. `slot` must be below the capacity.
    pub fn on_push(&mut self, slot: usize) {
        self.tree.set_unchecked(slot, self.max_priority);
    }

    /// Writes the priorities of the slots at `indices` (from
    /// [`Priorities::priority`]) and raises the running maximum. Slots past
    /// the capacity, and priorities outside the kept range, are ignored.
    pub fn update(&mut self, indices: &[u32], priorities: &[f32]) {
        for (&i, &p) in indices.iter().zip(priorities) {
            let valid = (MIN_PRIORITY..=self.ceiling).contains(&p);
            if valid && (i as usize) < self.tree.len() {
                self.tree.set_unchecked(i as usize, p);
                if p > self.max_priority {
                    self.max_priority = p;
                }
            }
        }
    }

    /// Draws a stratified batch of slots among the first `held` and their
    /// importance-sampling weights at exponent `beta`: row `k` takes the
    /// slot where the prefix sum `(k + u)·total / rows` lands, `u` uniform
    /// in `[0, 1)`, and the weight `(p_min / pₖ)^β` (see the [module
    /// documentation](self)). Were every priority 0, the slots would be
    /// drawn uniformly with weights 1. Refused: `held` 0 or past the
    /// capacity, `indices` and `weights` of different lengths.
    pub fn sample(
        &self,
        rng: &mut Rng,
        held: usize,
        beta: f32,
        indices: &mut [u32],
        weights: &mut [f32],
    ) -> Result<(), Error> {
        if held == 0 || held > self.tree.len() {
            return Err(Error::InvalidConfig {
                field: "replay",
                reason: "cannot sample from an empty buffer",
            });
        }
        check_len("weights", indices.len(), weights.len())?;
        let total = self.tree.total();
        if total.is_nan() || total <= 0.0 {
            for (index, weight) in indices.iter_mut().zip(weights.iter_mut()) {
                *index = rng.index(held) as u32;
                *weight = 1.0;
            }
            return Ok(());
        }
        // The prefix sums, kept in `weights` until the searches are done.
        let segment = total / indices.len() as f32;
        for (k, x) in weights.iter_mut().enumerate() {
            *x = segment * (k as f32 + rng.uniform());
        }
        self.tree.find_each(weights, indices)?;
        let mut p_min = f32::INFINITY;
        for (index, weight) in indices.iter_mut().zip(weights.iter_mut()) {
            // Slots from `held` on have priority 0 and are never found; the
            // bound keeps the gather in range whatever the tree holds.
            let slot = (*index as usize).min(held - 1);
            let p = self.tree.get(slot).unwrap_or(0.0);
            *index = slot as u32;
            *weight = p;
            if p < p_min {
                p_min = p;
            }
        }
        for weight in weights.iter_mut() {
            *weight = if *weight > 0.0 {
                power(p_min / *weight, beta)
            } else {
                1.0
            };
        }
        Ok(())
    }
}

/// `x^y` for `x` ≥ 0 (or +∞) and finite `y` ≥ 0, as `exp(y·ln x)` with
/// libm's `expf` and `logf` (their `powf` takes about 2.3 times as long;
/// the priorities and weights need a few ulp, not correct rounding), and
/// exactly for `y` = 0 (1, also for `x` = 0 or ∞) and `y` = 1 (`x`), the
/// usual ends of α and β. `x` = 0 gives 0 and `x` = ∞ gives ∞ for `y` > 0.
fn power(x: f32, y: f32) -> f32 {
    if y == 0.0 {
        1.0
    } else if y == 1.0 {
        x
    } else {
        libm::expf(y * libm::logf(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec;
    use std::vec::Vec;

    fn config(alpha: f32) -> PrioritizedConfig {
        PrioritizedConfig {
            alpha,
            ..PrioritizedConfig::default()
        }
    }

    /// 300,000 stratified draws (10,000 batches of 30) over 7 held slots
    /// (of 10) with priorities 1 to 7 (α = 1): each slot's count is within
    /// 1% of its expected share `pᵢ / 28` of the draws, and the slots not
    /// held are never drawn. (Independent draws would miss 1% for slot 0
    /// about a third of the time, its binomial standard deviation being
    /// 0.95%; stratified ones are far tighter: within 0.26% for this seed.
    /// Uniform sampling would be off by 300% for slot 0.)
    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn sampling_is_proportional_to_priority() {
        let mut mem = vec![0.0; Priorities::mem_len(10)];
        let mut pr = Priorities::new(&config(1.0), 10, &mut mem).unwrap();
        for slot in 0..7 {
            pr.on_push(slot);
            let p = pr.priority(slot as f32 + 1.0 - 1e-6).unwrap();
            pr.update(&[slot as u32], &[p]);
        }
        let mut rng = Rng::new(5);
        let mut counts = [0u64; 10];
        let (mut idx, mut w) = ([0u32; 30], [0.0f32; 30]);
        for _ in 0..10_000 {
            pr.sample(&mut rng, 7, 0.5, &mut idx, &mut w).unwrap();
            for &i in &idx {
                counts[i as usize] += 1;
            }
        }
        let draws: u64 = counts.iter().sum();
        assert!(counts[7..].iter().all(|&c| c == 0), "{counts:?}");
        for (slot, &c) in counts[..7].iter().enumerate() {
            let expected = draws as f64 * (slot + 1) as f64 / 28.0;
            let rel = (c as f64 - expected).abs() / expected;
            assert!(rel < 0.01, "slot {slot}: {c} vs {expected:.0} ({counts:?})");
        }
    }

    /// Weights against the paper's formula computed by hand in f64:
    /// `wᵢ = (N·P(i))^(−β) / maxⱼ wⱼ` over the batch, with `P(i) = pᵢ/Σp`.
    #[test]
    fn importance_weights_match_the_formula() {
        let cap = 4;
        let mut mem = vec![0.0; Priorities::mem_len(cap)];
        let cfg = PrioritizedConfig {
            alpha: 0.5,
            epsilon: 0.01,
            ..PrioritizedConfig::default()
        };
        let mut pr = Priorities::new(&cfg, cap, &mut mem).unwrap();
        let errors = [0.99f32, 3.99, -0.24, 8.99];
        for (slot, &d) in errors.iter().enumerate() {
            pr.on_push(slot);
            pr.update(&[slot as u32], &[pr.priority(d).unwrap()]);
        }
        // p = sqrt(|δ| + 0.01): 1, 2, 0.5, 3; total 6.5.
        let p = [1.0f64, 2.0, 0.5, 3.0];
        for (slot, &want) in p.iter().enumerate() {
            assert!((f64::from(pr.tree().get(slot).unwrap()) - want).abs() < 1e-6);
        }
        assert_eq!(pr.max_priority(), 3.0);
        let total: f64 = p.iter().sum();
        let (mut idx, mut w) = ([0u32; 4], [0.0f32; 4]);
        for beta in [0.0f32, 0.4, 1.0] {
            pr.sample(&mut Rng::new(9), cap, beta, &mut idx, &mut w)
                .unwrap();
            let raw: Vec<f64> = idx
                .iter()
                .map(|&i| (cap as f64 * p[i as usize] / total).powf(-f64::from(beta)))
                .collect();
            let max = raw.iter().cloned().fold(0.0, f64::max);
            for (k, &r) in raw.iter().enumerate() {
                let want = r / max;
                assert!(
                    (f64::from(w[k]) - want).abs() < 1e-6,
                    "β {beta}, row {k}: {} vs {want}",
                    w[k]
                );
            }
            assert!(w.contains(&1.0));
        }
        // By hand at β = 1 for a batch holding slots 2 (p 0.5) and 3 (p 3):
        // w = (4·0.5/6.5)⁻¹ / (4·0.5/6.5)⁻¹ = 1 and (4·3/6.5)⁻¹ / 3.25 = 1/6.
        let (mut idx, mut w) = ([0u32; 2], [0.0f32; 2]);
        let mut rng = Rng::new(3);
        loop {
            pr.sample(&mut rng, cap, 1.0, &mut idx, &mut w).unwrap();
            if idx == [2, 3] {
                break;
            }
        }
        assert_eq!(w[0], 1.0);
        assert!((w[1] - 1.0 / 6.0).abs() < 1e-7, "{}", w[1]);
    }

    /// New slots get the running maximum; priorities are clamped to the
    /// kept range; a non-finite TD error has no priority; all-zero trees
    /// sample uniformly with weights 1.
    #[test]
    fn priorities_and_edge_cases() {
        let cap = 3;
        let mut mem = vec![0.0; Priorities::mem_len(cap)];
        let mut pr = Priorities::new(&config(0.6), cap, &mut mem).unwrap();
        assert_eq!(pr.tree().total(), 0.0);
        let (mut idx, mut w) = ([9u32; 5], [0.0f32; 5]);
        let mut rng = Rng::new(2);
        pr.sample(&mut rng, 2, 1.0, &mut idx, &mut w).unwrap();
        assert!(idx.iter().all(|&i| i < 2) && w.iter().all(|&v| v == 1.0));
        assert!(pr.sample(&mut rng, 0, 1.0, &mut idx, &mut w).is_err());
        assert!(pr.sample(&mut rng, 4, 1.0, &mut idx, &mut w).is_err());
        assert!(pr.sample(&mut rng, 2, 1.0, &mut idx, &mut w[..4]).is_err());

        pr.on_push(0);
        assert_eq!(pr.tree().get(0), Some(1.0));
        let p = pr.priority(9.0).unwrap();
        assert!((p - libm::powf(9.000_001, 0.6)).abs() < 2e-6 * p);
        pr.update(&[0], &[p]);
        pr.on_push(1);
        assert_eq!(pr.tree().get(1), Some(p));
        assert_eq!(pr.priority(f32::NAN), None);
        assert_eq!(pr.priority(f32::INFINITY), None);
        // With α large, a small error underflows to 0 and a large one
        // overflows; they are kept at the smallest normal priority and at
        // the largest whose sums stay finite instead.
        let mut mem = vec![0.0; Priorities::mem_len(cap)];
        let steep = Priorities::new(&config(20.0), cap, &mut mem).unwrap();
        assert_eq!(steep.priority(0.0), Some(MIN_PRIORITY));
        assert_eq!(steep.priority(1e3), Some(max_priority_for(cap)));
        assert_eq!(steep.priority(-f32::MAX), Some(max_priority_for(cap)));
        assert!(max_priority_for(cap) * (2 * cap) as f32 <= f32::MAX);
        // Out-of-range updates are ignored.
        let before: Vec<f32> = pr.tree().priorities().to_vec();
        pr.update(&[7, 1, 2], &[1.0, -1.0, f32::INFINITY]);
        assert_eq!(pr.tree().priorities(), &before[..]);
    }

    /// The power against libm's `powf` over the ranges priorities and
    /// weights take, and at its exact ends.
    #[test]
    fn power_is_close_to_powf() {
        let mut rng = Rng::new(21);
        for _ in 0..100_000 {
            let x = libm::powf(10.0, rng.uniform_in(-37.0, 37.0));
            let y = rng.uniform_in(0.0, 1.0);
            let (got, want) = (power(x, y), libm::powf(x, y));
            assert!(
                (got - want).abs() <= 1e-5 * want,
                "{x}^{y}: {got} vs {want}"
            );
        }
        assert_eq!(power(0.3, 0.0), 1.0);
        assert_eq!(power(0.0, 0.0), 1.0);
        assert_eq!(power(f32::INFINITY, 0.0), 1.0);
        assert_eq!(power(0.3, 1.0), 0.3);
        assert_eq!(power(1.0, 0.4), 1.0);
        assert_eq!(power(0.0, 0.4), 0.0);
        assert_eq!(power(f32::INFINITY, 0.4), f32::INFINITY);
    }

    #[test]
    fn invalid_configs_are_refused() {
        let ok = PrioritizedConfig::default();
        let cases = [
            PrioritizedConfig { alpha: -0.1, ..ok },
            PrioritizedConfig {
                alpha: f32::NAN,
                ..ok
            },
            PrioritizedConfig {
                alpha: f32::INFINITY,
                ..ok
            },
            PrioritizedConfig {
                beta: Schedule::Constant(-0.1),
                ..ok
            },
            PrioritizedConfig {
                beta: Schedule::Linear {
                    start: 0.4,
                    end: 1.01,
                    steps: 10,
                },
                ..ok
            },
            PrioritizedConfig {
                beta: Schedule::Constant(f32::NAN),
                ..ok
            },
            PrioritizedConfig { epsilon: 0.0, ..ok },
            PrioritizedConfig {
                epsilon: -1e-6,
                ..ok
            },
            PrioritizedConfig {
                epsilon: f32::NAN,
                ..ok
            },
        ];
        for cfg in cases {
            assert!(
                matches!(cfg.validate(), Err(Error::InvalidConfig { .. })),
                "{cfg:?}"
            );
            let mut mem = [0.0; 4];
            assert!(Priorities::new(&cfg, 2, &mut mem).is_err());
        }
        assert!(PrioritizedConfig { alpha: 0.0, ..ok }.validate().is_ok());
    }
}
