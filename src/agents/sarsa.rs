//! Episodic semi-gradient SARSA and SARSA(λ) with a linear action-value
//! function (Sutton & Barto 2018, §10.1 and §12.7; the seed project's
//! Algorithm 1), over radial basis functions or tile coding.

use super::{Counters, Transition};
use crate::error::{check_len, check_min_len};
use crate::features::{Features, Rbf, StateBox, TileCoder, MAX_DIMS, MAX_TILINGS};
use crate::{Error, Rng, Schedule};

/// Most actions.
pub const MAX_ACTIONS: u32 = 1 << 16;

/// Most `f32` of agent memory (2²⁸, 1 GiB).
pub const MAX_MEM: usize = 1 << 28;

/// How eligibility traces take the gradient of the current step (Sutton &
/// Barto 2018, §12.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Traces {
    /// `z ← γλz + ∇q̂(S, A)`: valid for any features.
    Accumulating,
    /// `zᵢ ← 1` for the active features of (S, A), `γλzᵢ` elsewhere: for
    /// binary features (tile coding) only, where it avoids traces above 1
    /// when a state is revisited within an episode.
    Replacing,
}

/// Hyperparameters of [`Sarsa`].
///
/// Schedules count episodes (the seed decayed ε once per episode), read at
/// construction and at the end of each episode.
///
/// **Step size.** `alpha` is the fraction of the TD error by which one
/// update moves q̂(S, A) at most: the agent divides it by the largest
/// ‖x(s)‖² of its features, so that each weight moves by α/k for tile
/// coding with k tilings, as Sutton & Barto recommend (§9.5.4, and §9.6,
/// eq. 9.19, α = (τ·E\[xᵀx\])⁻¹ with xᵀx = k), and by α/max‖x‖² for RBF
/// ([`Rbf::max_sq_norm`]), whose dense, overlapping features would
/// otherwise make any fixed α diverge as n and d grow (‖x‖² is 21 for the
/// seed's MountainCar grid and 455 for its CartPole grid).
///
/// ```
/// use rlcore::agents::sarsa::SarsaConfig;
/// use rlcore::Schedule;
/// let cfg = SarsaConfig::default(); // the seed's Table I, MountainCar row
/// assert_eq!(cfg.alpha, Schedule::Constant(0.05));
/// assert_eq!(cfg.gamma, 1.0);
/// assert_eq!(cfg.epsilon.value(0), 1.0);
/// assert!(cfg.validate().is_ok());
/// let bad = SarsaConfig { gamma: 1.5, ..cfg };
/// assert!(bad.validate().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SarsaConfig {
    /// The feature constructor x(s).
    pub features: Features,
    /// Number of discrete actions |A|.
    pub actions: u32,
    /// Discount γ in `[0, 1]`.
    pub gamma: f32,
    /// Trace decay λ in `[0, 1]`; 0 is one-step SARSA and keeps no traces.
    pub lambda: f32,
    /// Trace kind (when λ > 0).
    pub traces: Traces,
    /// Step size α in `[0, 1]`, per episode (see the step-size note).
    pub alpha: Schedule,
    /// Exploration ε in `[0, 1]`, per episode.
    pub epsilon: Schedule,
}

impl Default for SarsaConfig {
    /// [`SarsaConfig::SEED_MOUNTAIN_CAR`].
    fn default() -> Self {
        Self::SEED_MOUNTAIN_CAR
    }
}

const fn unwrap<T: Copy>(r: Result<T, Error>) -> T {
    match r {
        Ok(v) => v,
        Err(_) => panic!("invalid SARSA preset"),
    }
}

/// The seed's ε: 1, times 0.995 per episode down to 0.1 (its code:
/// `if epsilon > 0.1: epsilon *= 0.995` once per episode).
const SEED_EPSILON: Schedule = Schedule::Exponential {
    start: 1.0,
    decay: 0.995,
    floor: 0.1,
};

impl SarsaConfig {
    /// The seed's Table I for MountainCar-v0: RBF with n = 6 per
    /// dimension, α = 0.05 (constant: its learning-rate decay was commented
    /// out), γ = 1, ε from 1 to 0.1, one-step SARSA. On the harness's
    /// MountainCar-v0 it barely learns: mean return over episodes 901–1000
    /// −195.9 ± 2.1 over 20 seeds (`rlcore-harness reproduce --full --only sarsa --seeds 20`); see [`Rbf`] for narrower
    /// Gaussians.
    pub const SEED_MOUNTAIN_CAR: SarsaConfig = SarsaConfig {
        features: Features::Rbf(unwrap(Rbf::new(StateBox::MOUNTAIN_CAR, 6))),
        actions: 3,
        gamma: 1.0,
        lambda: 0.0,
        traces: Traces::Accumulating,
        alpha: Schedule::Constant(0.05),
        epsilon: SEED_EPSILON,
    };

    /// The seed's Table I for CartPole-v1: as [`Self::SEED_MOUNTAIN_CAR`]
    /// with 6⁴ = 1296 features over [`StateBox::CARTPOLE`] and 2 actions.
    /// Like the seed's, it does no better than the random agent: mean
    /// return over episodes 301–400 11.3 ± 1.1 against the random agent's
    /// 21.8, 20 seeds on the harness's CartPole-v1 (`rlcore-harness reproduce --full --only sarsa --seeds 20`).
    pub const SEED_CARTPOLE: SarsaConfig = SarsaConfig {
        features: Features::Rbf(unwrap(Rbf::new(StateBox::CARTPOLE, 6))),
        actions: 2,
        ..Self::SEED_MOUNTAIN_CAR
    };

    /// Tile coding for MountainCar-v0, as in Sutton & Barto's Example 10.1:
    /// 8 tilings of 8 × 8 tiles, α = 0.5 (0.5/8 per weight, their fastest
    /// curve in Figure 10.2), γ = 1, ε = 0 (zero weights are optimistic
    /// when every reward is −1, which explores), one-step SARSA. On the
    /// harness's MountainCar-v0 its mean return over episodes 901–1000 is
    /// −114.8 ± 2.3 over 20 seeds (`rlcore-harness reproduce --full --only sarsa --seeds 20`); the random agent's is −200.
    pub const MOUNTAIN_CAR_TILES: SarsaConfig = SarsaConfig {
        features: Features::Tiles(unwrap(TileCoder::new(StateBox::MOUNTAIN_CAR, 8, 8))),
        actions: 3,
        gamma: 1.0,
        lambda: 0.0,
        traces: Traces::Replacing,
        alpha: Schedule::Constant(0.5),
        epsilon: Schedule::Constant(0.0),
    };

    /// SARSA(λ) with tile coding for CartPole-v1: 16 tilings (Sutton &
    /// Barto's k ≥ 4d) of 4⁴ tiles over [`StateBox::CARTPOLE`], indexed
    /// directly (16·5⁴ = 10 000 weights per action; 160 KB of memory with
    /// the traces), λ = 0.8 with replacing traces, α = 0.7, γ = 0.99, ε =
    /// 0.03. Chosen by a sweep on a port of the dynamics (8 seeds, 1000
    /// episodes; α from 0.05 to 1, λ ∈ {0.6, 0.8, 0.9}, ε ∈ {0, 0.01,
    /// 0.03}, 3 to 8 tiles, 8 or 16 tilings, hashed or not). On the
    /// harness's CartPole-v1 its mean return over episodes 901–1000 is
    /// 491.0 ± 8.9 over 20 seeds (`rlcore-harness reproduce --full --only sarsa --seeds 20`; the time limit is 500); the
    /// random agent's is 22.
    pub const CARTPOLE_TILES: SarsaConfig = SarsaConfig {
        features: Features::Tiles(unwrap(TileCoder::new(StateBox::CARTPOLE, 16, 4))),
        actions: 2,
        gamma: 0.99,
        lambda: 0.8,
        traces: Traces::Replacing,
        alpha: Schedule::Constant(0.7),
        epsilon: Schedule::Constant(0.03),
    };

    /// Checks every field.
    pub fn validate(&self) -> Result<(), Error> {
        if self.actions == 0 || self.actions > MAX_ACTIONS {
            return Err(Error::InvalidConfig {
                field: "actions",
                reason: "must be in 1..=MAX_ACTIONS",
            });
        }
        for (field, v) in [("gamma", self.gamma), ("lambda", self.lambda)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(Error::InvalidConfig {
                    field,
                    reason: "must be in [0, 1]",
                });
            }
        }
        self.alpha.validate("alpha", 0.0, 1.0)?;
        self.epsilon.validate("epsilon", 0.0, 1.0)?;
        if self.lambda > 0.0
            && self.traces == Traces::Replacing
            && matches!(self.features, Features::Rbf(_))
        {
            return Err(Error::InvalidConfig {
                field: "traces",
                reason: "replacing traces need binary features (tile coding)",
            });
        }
        if Sarsa::mem_len(self) > MAX_MEM {
            return Err(Error::InvalidConfig {
                field: "features",
                reason: "features·actions exceeds the agent memory limit MAX_MEM",
            });
        }
        Ok(())
    }

    /// Weights of the linear q̂: features × actions.
    pub const fn weight_count(&self) -> usize {
        self.features
            .feature_count()
            .saturating_mul(self.actions as usize)
    }
}

/// An observation's identity: its bits, so that −0.0 and 0.0 differ and a
/// NaN is never equal to anything (NaN observations are refused anyway).
pub(crate) type ObsKey = [u32; MAX_DIMS];

pub(crate) fn key(obs: &[f32]) -> ObsKey {
    let mut k = [0u32; MAX_DIMS];
    for (k, v) in k.iter_mut().zip(obs) {
        *k = v.to_bits();
    }
    k
}

/// Episodic semi-gradient SARSA(λ) with a linear q̂(s, a, w) = w_aᵀ x(s).
///
/// The weights form the seed's (d × |A|) matrix, stored action by action:
/// `weights()[a·d .. (a+1)·d]` is w_a, so q̂(s, a) is one dot product (RBF)
/// or the sum of k weights (tile coding). They start at zero.
///
/// **On-policy protocol.** [`Sarsa::observe`] is Sutton & Barto's inner
/// loop: when the next state is not terminal it chooses A′ by the ε-greedy
/// policy at S′ (with the weights before the update), updates with
/// δ = R + γ q̂(S′, A′) − q̂(S, A) (eq. 10.1, or with traces eqs. 12.5–12.7
/// with q̂ for v̂), and remembers A′, so that the next [`Sarsa::act`] on
/// S′ returns that same A′. A terminated transition updates with
/// δ = R − q̂(S, A); a truncated one (a time limit) bootstraps from S′ like
/// any other, since S′ is a real state; both clear the traces.
///
/// **Ties.** [`Sarsa::act`] breaks ties among greedy actions uniformly at
/// random with the agent's [`Rng`] (zero weights would otherwise always
/// favour action 0); [`Sarsa::act_greedy`] takes the lowest tied index and
/// draws nothing, so evaluating never changes the training stream.
///
/// **Cost per step.** One-step SARSA touches the k active weights of one
/// action with tile coding, or the nᵈ weights of one action with RBF; with
/// λ > 0 every trace and weight is swept (decay and update), features ×
/// actions per step. Feature vectors of the last two observations are kept
/// (in the struct for tiles, in caller memory for RBF), so each state's
/// features are computed once.
///
/// ```
/// use rlcore::agents::sarsa::{Sarsa, SarsaConfig};
/// use rlcore::agents::Transition;
/// const CFG: SarsaConfig = SarsaConfig::MOUNTAIN_CAR_TILES;
/// # fn main() -> Result<(), rlcore::Error> {
/// // Sized at compile time (a `static` on a microcontroller works alike).
/// let mut mem = [0.0f32; Sarsa::mem_len(&CFG)];
/// let mut agent = Sarsa::new(CFG, &mut mem, 42)?;
/// let obs = [-0.5, 0.0];
/// let action = agent.act(&obs)?;
/// let next_obs = [-0.51, -0.01];
/// agent.observe(&Transition {
///     obs: &obs,
///     action,
///     reward: -1.0,
///     next_obs: &next_obs,
///     terminated: false,
///     truncated: false,
/// })?;
/// let next_action = agent.act(&next_obs)?; // the A′ the update used
/// assert!(next_action < 3);
/// assert_eq!(agent.counters().updates, 1);
/// agent.end_episode();
/// # Ok(())
/// # }
/// ```
// The fields that a checkpoint saves or restores are visible to
// `persist::sarsa`.
pub struct Sarsa<'a> {
    cfg: SarsaConfig,
    /// Features per action, d.
    features: usize,
    pub(crate) weights: &'a mut [f32],
    /// Eligibility traces, the shape of `weights`; empty when λ = 0.
    pub(crate) traces: &'a mut [f32],
    /// Two dense feature vectors (RBF), slot after slot; empty for tiles.
    dense: &'a mut [f32],
    /// Two sets of active tiles (tile coding).
    sparse: [[u32; MAX_TILINGS]; 2],
    /// The observation whose features each slot holds (a cache: clearing
    /// it changes no result).
    pub(crate) slot_obs: [Option<ObsKey>; 2],
    /// The slot used last (the other is overwritten next).
    recent: usize,
    /// A′ chosen by the last `observe`, for its next observation.
    pub(crate) pending: Option<(ObsKey, u32)>,
    /// Some trace may be non-zero.
    pub(crate) traces_live: bool,
    /// 1 / max ‖x‖² (see [`SarsaConfig`]).
    step_scale: f32,
    pub(crate) alpha: f32,
    pub(crate) epsilon: f32,
    pub(crate) rng: Rng,
    pub(crate) counters: Counters,
}

/// The active features of one slot.
enum Active<'s> {
    Dense(&'s [f32]),
    Sparse(&'s [u32]),
}

impl<'a> Sarsa<'a> {
    /// `f32` of caller memory that [`Sarsa::new`] needs: the weights,
    /// traces when λ > 0, and two feature vectors for RBF.
    pub const fn mem_len(cfg: &SarsaConfig) -> usize {
        let weights = cfg.weight_count();
        let traces = if cfg.lambda > 0.0 { weights } else { 0 };
        let dense = match cfg.features {
            Features::Rbf(r) => r.feature_count().saturating_mul(2),
            Features::Tiles(_) => 0,
        };
        weights.saturating_add(traces).saturating_add(dense)
    }

    /// An agent with zero weights in the first [`Sarsa::mem_len`] floats
    /// of `mem`, drawing from `Rng::new(seed)`.
    pub fn new(cfg: SarsaConfig, mem: &'a mut [f32], seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        let len = Self::mem_len(&cfg);
        check_min_len("agent memory", len, mem.len())?;
        let mem = &mut mem[..len];
        mem.fill(0.0);
        let weight_count = cfg.weight_count();
        let (weights, rest) = mem.split_at_mut(weight_count);
        let (traces, dense) = rest.split_at_mut(if cfg.lambda > 0.0 { weight_count } else { 0 });
        let step_scale = match cfg.features {
            Features::Rbf(r) => 1.0 / r.max_sq_norm(),
            Features::Tiles(t) => 1.0 / t.tilings() as f32,
        };
        Ok(Self {
            features: cfg.features.feature_count(),
            weights,
            traces,
            dense,
            sparse: [[0; MAX_TILINGS]; 2],
            slot_obs: [None; 2],
            recent: 0,
            pending: None,
            traces_live: false,
            step_scale,
            alpha: cfg.alpha.value(0),
            epsilon: cfg.epsilon.value(0),
            rng: Rng::new(seed),
            counters: Counters::default(),
            cfg,
        })
    }

    /// An ε-greedy action at `obs`: the A′ chosen by the last
    /// [`Sarsa::observe`] if `obs` is its next observation, else a new draw.
    pub fn act(&mut self, obs: &[f32]) -> Result<u32, Error> {
        self.cfg.features.bounds().check_obs("observation", obs)?;
        if let Some((k, a)) = self.pending {
            if k == key(obs) {
                return Ok(a);
            }
        }
        let slot = self.featurize(obs, None);
        Ok(self.select(slot, true).0)
    }

    /// The greedy action at `obs` (lowest index among ties; no draw).
    pub fn act_greedy(&mut self, obs: &[f32]) -> Result<u32, Error> {
        self.cfg.features.bounds().check_obs("observation", obs)?;
        let slot = self.featurize(obs, None);
        Ok(self.select(slot, false).0)
    }

    /// q̂(`obs`, a) for every action, into `out` (|A| elements).
    pub fn q_values(&mut self, obs: &[f32], out: &mut [f32]) -> Result<(), Error> {
        self.cfg.features.bounds().check_obs("observation", obs)?;
        check_len("q values", self.cfg.actions as usize, out.len())?;
        let slot = self.featurize(obs, None);
        for (a, q) in out.iter_mut().enumerate() {
            *q = self.q(slot, a as u32);
        }
        Ok(())
    }

    /// One SARSA update from `t` (see the type's documentation). Refuses,
    /// changing nothing, observations of the wrong length or with NaN or
    /// infinities, a non-finite reward, an action out of range
    /// ([`Error::InvalidAction`]), and an update whose TD error is not
    /// finite ([`Error::Diverged`]).
    pub fn observe(&mut self, t: &Transition<'_, u32>) -> Result<(), Error> {
        let bounds = self.cfg.features.bounds();
        bounds.check_obs("observation", t.obs)?;
        bounds.check_obs("next observation", t.next_obs)?;
        if !t.reward.is_finite() {
            return Err(Error::NonFinite("reward"));
        }
        if t.action >= self.cfg.actions {
            return Err(Error::InvalidAction);
        }
        let rng_before = self.rng.clone();
        let s = self.featurize(t.obs, None);
        let q_sa = self.q(s, t.action);
        let (target, next_action) = if t.terminated {
            (t.reward, None)
        } else {
            let s_next = self.featurize(t.next_obs, Some(s));
            let (a_next, q_next) = self.select(s_next, true);
            (t.reward + self.cfg.gamma * q_next, Some(a_next))
        };
        let delta = target - q_sa;
        if !(delta.is_finite() && self.update_stays_finite(s, t.action, delta)) {
            self.rng = rng_before;
            return Err(Error::Diverged);
        }
        self.update(s, t.action, delta);
        self.counters.steps += 1;
        self.counters.updates += 1;
        if t.terminated || t.truncated {
            self.end_episode();
        } else {
            self.pending = next_action.map(|a| (key(t.next_obs), a));
        }
        Ok(())
    }

    /// SARSA learns in [`Sarsa::observe`]; nothing is ever due here.
    pub fn train_when_due(&mut self) -> Option<f32> {
        None
    }

    /// Ends an episode that the caller abandons without a terminated or
    /// truncated transition (which end it inside [`Sarsa::observe`]): clears
    /// the traces and the pending A′, counts the episode and moves α and ε
    /// along their schedules.
    pub fn end_episode(&mut self) {
        self.clear_traces();
        self.pending = None;
        self.counters.episodes += 1;
        self.follow_schedules();
    }

    /// Sets α and ε to their schedules' values at the episode count.
    pub(crate) fn follow_schedules(&mut self) {
        let t = u32::try_from(self.counters.episodes).unwrap_or(u32::MAX);
        self.alpha = self.cfg.alpha.value(t);
        self.epsilon = self.cfg.epsilon.value(t);
    }

    /// Steps, episodes and updates so far.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The configuration.
    pub fn config(&self) -> &SarsaConfig {
        &self.cfg
    }

    /// The weights, action by action (see the type's documentation).
    pub fn weights(&self) -> &[f32] {
        self.weights
    }

    /// The current α (before the feature normalisation) and ε.
    pub fn alpha_epsilon(&self) -> (f32, f32) {
        (self.alpha, self.epsilon)
    }

    /// The slot holding x(`obs`), computing it unless a slot other than
    /// `keep` already holds it.
    fn featurize(&mut self, obs: &[f32], keep: Option<usize>) -> usize {
        let k = key(obs);
        for slot in 0..2 {
            if Some(slot) != keep && self.slot_obs[slot] == Some(k) {
                self.recent = slot;
                return slot;
            }
        }
        let slot = match keep {
            Some(kept) => 1 - kept,
            None => 1 - self.recent,
        };
        match self.cfg.features {
            Features::Rbf(r) => {
                let n = self.features;
                r.write(obs, &mut self.dense[slot * n..(slot + 1) * n]);
            }
            Features::Tiles(t) => {
                t.write(obs, &mut self.sparse[slot][..t.tilings()]);
            }
        }
        self.slot_obs[slot] = Some(k);
        self.recent = slot;
        slot
    }

    fn active(&self, slot: usize) -> Active<'_> {
        match self.cfg.features {
            Features::Rbf(_) => {
                let n = self.features;
                Active::Dense(&self.dense[slot * n..(slot + 1) * n])
            }
            Features::Tiles(t) => Active::Sparse(&self.sparse[slot][..t.tilings()]),
        }
    }

    /// q̂(s, a) = w_aᵀ x(s) for the state in `slot`.
    fn q(&self, slot: usize, action: u32) -> f32 {
        let n = self.features;
        let w = &self.weights[action as usize * n..(action as usize + 1) * n];
        match self.active(slot) {
            Active::Dense(x) => crate::linalg::dot(x, w),
            Active::Sparse(tiles) => {
                let mut q = 0.0;
                for &i in tiles {
                    q += w[i as usize];
                }
                q
            }
        }
    }

    /// ε-greedy (`explore`) or greedy action at the state in `slot`, and
    /// its value.
    fn select(&mut self, slot: usize, explore: bool) -> (u32, f32) {
        if explore && self.rng.bernoulli(self.epsilon) {
            let a = self.rng.below(self.cfg.actions);
            return (a, self.q(slot, a));
        }
        let mut best_action = 0;
        let mut best = self.q(slot, 0);
        let mut ties = 1;
        for a in 1..self.cfg.actions {
            let q = self.q(slot, a);
            if q > best {
                best = q;
                best_action = a;
                ties = 1;
            } else if q == best {
                ties += 1;
                // Reservoir sampling: each tied action is kept with
                // probability 1/ties, so the survivor is uniform.
                if explore && self.rng.below(ties) == 0 {
                    best_action = a;
                }
            }
        }
        (best_action, best)
    }

    /// w ← w + α δ ∇q̂ (eq. 10.1), or with traces z ← γλz + ∇q̂ (accumulating)
    /// or the replacing variant, then w ← w + α δ z (eqs. 12.5–12.7); α
    /// divided by max ‖x‖².
    fn update(&mut self, slot: usize, action: u32, delta: f32) {
        let step = self.alpha * self.step_scale * delta;
        let n = self.features;
        let range = action as usize * n..(action as usize + 1) * n;
        if self.traces.is_empty() {
            // Split borrows: `active` reads the feature slots, the update
            // writes the weights.
            let w = &mut self.weights[range];
            match self.cfg.features {
                Features::Rbf(_) => {
                    let x = &self.dense[slot * n..(slot + 1) * n];
                    for (w, &x) in w.iter_mut().zip(x) {
                        *w += step * x;
                    }
                }
                Features::Tiles(t) => {
                    for &i in &self.sparse[slot][..t.tilings()] {
                        w[i as usize] += step;
                    }
                }
            }
            return;
        }
        let decay = self.cfg.gamma * self.cfg.lambda;
        for z in self.traces.iter_mut() {
            *z *= decay;
        }
        let z = &mut self.traces[range];
        match self.cfg.features {
            Features::Rbf(_) => {
                let x = &self.dense[slot * n..(slot + 1) * n];
                for (z, &x) in z.iter_mut().zip(x) {
                    *z += x;
                }
            }
            Features::Tiles(t) => {
                for &i in &self.sparse[slot][..t.tilings()] {
                    match self.cfg.traces {
                        Traces::Accumulating => z[i as usize] += 1.0,
                        Traces::Replacing => z[i as usize] = 1.0,
                    }
                }
            }
        }
        for (w, &z) in self.weights.iter_mut().zip(self.traces.iter()) {
            *w += step * z;
        }
        self.traces_live = true;
    }

    /// `true` if every weight and trace [`Sarsa::update`] would write is
    /// finite: the same operations in the same order, nothing written. (The
    /// TD error can be finite while `w + α·δ·z` overflows, for weights near
    /// `f32::MAX` whose values cancel in q̂.)
    fn update_stays_finite(&self, slot: usize, action: u32, delta: f32) -> bool {
        let step = self.alpha * self.step_scale * delta;
        let n = self.features;
        let (start, end) = (action as usize * n, (action as usize + 1) * n);
        let (tiles, x): (Option<&[u32]>, &[f32]) = match self.cfg.features {
            Features::Rbf(_) => (None, &self.dense[slot * n..(slot + 1) * n]),
            Features::Tiles(t) => (Some(&self.sparse[slot][..t.tilings()]), &[]),
        };
        let w = &self.weights[start..end];
        if self.traces.is_empty() {
            return match tiles {
                None => w.iter().zip(x).all(|(&w, &x)| (w + step * x).is_finite()),
                // Each active weight gains `step` once per tiling that hit
                // it (hashed tilings can collide), in order.
                Some(active) => active.iter().enumerate().all(|(j, &i)| {
                    let repeats = active[j..].iter().filter(|&&k| k == i).count();
                    let mut v = w[i as usize];
                    for _ in 0..repeats {
                        v += step;
                    }
                    v.is_finite()
                }),
            };
        }
        // With traces every weight moves: z ← γλz (+ ∇q̂ for the action
        // taken), then w ← w + α δ z. A non-finite value times 0 is NaN.
        let decay = self.cfg.gamma * self.cfg.lambda;
        let moved = |w: f32, z: f32| (w + step * z) * 0.0 + z * 0.0;
        let mut acc = 0.0f32;
        for (&w, &z) in self.weights[..start]
            .iter()
            .chain(&self.weights[end..])
            .zip(self.traces[..start].iter().chain(&self.traces[end..]))
        {
            acc += moved(w, z * decay);
        }
        let z = &self.traces[start..end];
        match tiles {
            None => {
                for ((&w, &z), &x) in w.iter().zip(z).zip(x) {
                    acc += moved(w, z * decay + x);
                }
            }
            Some(active) => {
                for (i, (&w, &z)) in w.iter().zip(z).enumerate() {
                    // Active tiles are checked below with their increments.
                    if !moved(w, z * decay).is_finite() && !active.contains(&(i as u32)) {
                        return false;
                    }
                }
                for (j, &i) in active.iter().enumerate() {
                    if active[..j].contains(&i) {
                        continue;
                    }
                    let mut zi = z[i as usize] * decay;
                    for _ in active[j..].iter().filter(|&&k| k == i) {
                        zi = match self.cfg.traces {
                            Traces::Accumulating => zi + 1.0,
                            Traces::Replacing => 1.0,
                        };
                    }
                    acc += moved(w[i as usize], zi);
                }
            }
        }
        acc == 0.0
    }

    fn clear_traces(&mut self) {
        if self.traces_live {
            self.traces.fill(0.0);
            self.traces_live = false;
        }
    }
}

#[cfg(test)]
// Index loops keep the hand computations in the formulas' notation.
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use std::vec;
    use std::vec::Vec;

    /// A corridor of `CELLS` states, start at the left end, actions left (0)
    /// and right (1); stepping left at the left wall stays put, stepping
    /// right from the last cell terminates; every step costs 1. Cell `i` is
    /// observed as `i + ½` in the box `[0, CELLS]`, so a tile coder with
    /// one tiling of `CELLS` tiles is a table with one tile per cell.
    const CELLS: usize = 6;

    fn corridor_box() -> StateBox {
        StateBox::new(&[0.0], &[CELLS as f32]).unwrap()
    }

    fn tabular() -> Features {
        Features::Tiles(TileCoder::new(corridor_box(), 1, CELLS).unwrap())
    }

    fn corridor_config(lambda: f32, epsilon: f32) -> SarsaConfig {
        SarsaConfig {
            features: tabular(),
            actions: 2,
            gamma: 1.0,
            lambda,
            traces: Traces::Replacing,
            alpha: Schedule::Exponential {
                start: 0.5,
                decay: 0.998,
                floor: 0.005,
            },
            epsilon: Schedule::Constant(epsilon),
        }
    }

    /// The fixed point of SARSA with a constant ε: the action values of the
    /// best ε-greedy policy, q(s, a) = −1 + V(s′) with V(s) = (1 − ε)·max_a
    /// q(s, a) + ε·mean_a q(s, a) and V(terminal) = 0 (value iteration in
    /// f64 until it stops changing).
    fn q_epsilon(epsilon: f64) -> [[f64; 2]; CELLS] {
        let mut q = [[0.0f64; 2]; CELLS];
        let v = |q: &[[f64; 2]; CELLS], s: usize| {
            let (a, b) = (q[s][0], q[s][1]);
            (1.0 - epsilon) * a.max(b) + epsilon * (a + b) / 2.0
        };
        for _ in 0..10_000 {
            let mut next = q;
            for s in 0..CELLS {
                next[s][0] = -1.0 + v(&q, s.saturating_sub(1));
                next[s][1] = -1.0 + if s + 1 == CELLS { 0.0 } else { v(&q, s + 1) };
            }
            q = next;
        }
        q
    }

    /// Runs `episodes` corridor episodes (cut at 100 steps, a truncation)
    /// and returns the steps of each.
    fn run_corridor(agent: &mut Sarsa<'_>, episodes: usize) -> Vec<usize> {
        let mut lengths = Vec::new();
        for _ in 0..episodes {
            let mut cell = 0usize;
            let mut steps = 0;
            loop {
                let obs = [cell as f32 + 0.5];
                let action = agent.act(&obs).unwrap();
                let terminated = action == 1 && cell + 1 == CELLS;
                cell = match action {
                    0 => cell.saturating_sub(1),
                    _ => (cell + 1).min(CELLS - 1),
                };
                steps += 1;
                let truncated = !terminated && steps == 100;
                let next_obs = [cell as f32 + 0.5];
                agent
                    .observe(&Transition {
                        obs: &obs,
                        action,
                        reward: -1.0,
                        next_obs: &next_obs,
                        terminated,
                        truncated,
                    })
                    .unwrap();
                if terminated || truncated {
                    break;
                }
            }
            lengths.push(steps);
        }
        lengths
    }

    /// Largest |w − q_ε| over every (state, action).
    fn max_error(agent: &Sarsa<'_>, q: &[[f64; 2]; CELLS]) -> f64 {
        let w = agent.weights();
        let per_action = CELLS + 1; // a tiling has T + 1 tiles
        (0..CELLS)
            .flat_map(|s| (0..2).map(move |a| (s, a)))
            .map(|(s, a)| (f64::from(w[a * per_action + s]) - q[s][a]).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    #[cfg_attr(
        miri,
        ignore = "a learning run of thousands of updates: hours under Miri; the same code runs in the small tests"
    )]
    fn converges_to_q_epsilon_on_a_corridor() {
        let q = q_epsilon(0.1);
        // Hand check of the fixed point's shape: right from the last cell
        // is exactly one step; the greedy values lie just below the ε = 0
        // distance −(CELLS − s).
        assert_eq!(q[CELLS - 1][1], -1.0);
        assert!(q[0][1] < -(CELLS as f64) && q[0][1] > -(CELLS as f64) - 1.5);
        for lambda in [0.0, 0.9] {
            let cfg = corridor_config(lambda, 0.1);
            let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
            let mut agent = Sarsa::new(cfg, &mut mem, 1).unwrap();
            run_corridor(&mut agent, 6000);
            let err = max_error(&agent, &q);
            // α ends at 0.005 (from episode 2300 on), so the weights keep
            // fluctuating around q_ε, most for the rarely taken "left"
            // actions (we measured 0.074 for λ = 0 and 0.068 for λ = 0.9);
            // a wrong target (no bootstrap, a bootstrap through the
            // terminal, Q-learning's max, whose fixed point q* differs from
            // q_ε by 0.55 at the start) is off by 0.3 or more somewhere.
            assert!(err < 0.1, "λ = {lambda}: max |w − q_ε| = {err}");
        }
    }

    /// At a small budget SARSA(λ) has carried the cost of the corridor
    /// back further than one-step SARSA: the root-mean-square error of the
    /// weights against q_ε after 5 episodes, averaged over 20 seeds (we
    /// measured 2.38 for λ = 0 and 1.24 for λ = 0.9).
    #[test]
    #[cfg_attr(
        miri,
        ignore = "a learning run of thousands of updates: hours under Miri; the same code runs in the small tests"
    )]
    fn sarsa_lambda_converges_faster() {
        let q = q_epsilon(0.1);
        let mean_rms_error = |lambda: f32| {
            let mut total = 0.0;
            for seed in 0..20 {
                let cfg = corridor_config(lambda, 0.1);
                let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
                let mut agent = Sarsa::new(cfg, &mut mem, seed).unwrap();
                run_corridor(&mut agent, 5);
                let w = agent.weights();
                let mut sum_sq = 0.0;
                for s in 0..CELLS {
                    for a in 0..2 {
                        let e = f64::from(w[a * (CELLS + 1) + s]) - q[s][a];
                        sum_sq += e * e;
                    }
                }
                total += (sum_sq / (2 * CELLS) as f64).sqrt();
            }
            total / 20.0
        };
        let (one_step, lambda) = (mean_rms_error(0.0), mean_rms_error(0.9));
        assert!(lambda < 0.7 * one_step, "λ=0.9 {lambda} vs λ=0 {one_step}");
    }

    /// A tabular agent on the corridor with constant α, γ, λ and ε.
    fn hand_config(alpha: f32, gamma: f32, lambda: f32, traces: Traces, eps: f32) -> SarsaConfig {
        SarsaConfig {
            features: tabular(),
            actions: 2,
            gamma,
            lambda,
            traces,
            alpha: Schedule::Constant(alpha),
            epsilon: Schedule::Constant(eps),
        }
    }

    /// Observes cell `s` → cell `next` (cells, not observations).
    fn observe(
        agent: &mut Sarsa<'_>,
        s: usize,
        action: u32,
        reward: f32,
        next: usize,
        terminated: bool,
        truncated: bool,
    ) -> Result<(), Error> {
        agent.observe(&Transition {
            obs: &[s as f32 + 0.5],
            action,
            reward,
            next_obs: &[next as f32 + 0.5],
            terminated,
            truncated,
        })
    }

    /// w[action][cell] of a tabular corridor agent.
    fn w(agent: &Sarsa<'_>, action: usize, cell: usize) -> f32 {
        agent.weights()[action * (CELLS + 1) + cell]
    }

    /// Terminal updates do not bootstrap; truncated ones do, from the
    /// greedy (ε = 0) A′ at the next state. α = 1, γ = ½, by hand.
    #[test]
    fn terminal_and_truncated_updates_by_hand() {
        for truncated in [false, true] {
            let cfg = hand_config(1.0, 0.5, 0.0, Traces::Replacing, 0.0);
            let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
            let mut agent = Sarsa::new(cfg, &mut mem, 3).unwrap();
            // w[0][2] ← 0 + 1·(4 − 0) = 4.
            observe(&mut agent, 2, 0, 4.0, 3, true, false).unwrap();
            assert_eq!(w(&agent, 0, 2), 4.0);
            // Truncated: A′ = argmax(4, 0) = 0, δ = 1 + ½·4 − 0 = 3.
            // Terminated: δ = 1 − 0 = 1.
            observe(&mut agent, 1, 1, 1.0, 2, !truncated, truncated).unwrap();
            assert_eq!(w(&agent, 1, 1), if truncated { 3.0 } else { 1.0 });
            let mut q = [0.0; 2];
            agent.q_values(&[1.5], &mut q).unwrap();
            assert_eq!(q, [0.0, w(&agent, 1, 1)]);
        }
    }

    /// Traces by hand, α = 1, γ = ½, λ = 1 (so γλ = ½), ε = 0:
    ///
    /// 1. (1, right, −1, 0): δ = −1 (A′ at 0 ties at 0); z[1][1] = 1;
    ///    w[1][1] = −1.
    /// 2. (0, left, −1, 0): δ = −1 + ½·0 − 0 = −1; z[1][1] = ½,
    ///    z[0][0] = 1; w[1][1] = −1.5, w[0][0] = −1.
    /// 3. (0, left, −2, terminal): δ = −2 − (−1) = −1; z[1][1] = ¼ and
    ///    z[0][0] = 1 (replacing) or ½ + 1 (accumulating); w[1][1] = −1.75,
    ///    w[0][0] = −2 or −2.5.
    /// 4. A new episode, (1, right, 0, terminal): δ = 0 − (−1.75), so
    ///    w[1][1] = 0 and, the traces having been cleared, w[0][0] stays.
    #[test]
    fn replacing_and_accumulating_traces_by_hand() {
        for (traces, w00) in [(Traces::Replacing, -2.0), (Traces::Accumulating, -2.5)] {
            let cfg = hand_config(1.0, 0.5, 1.0, traces, 0.0);
            let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
            let mut agent = Sarsa::new(cfg, &mut mem, 4).unwrap();
            observe(&mut agent, 1, 1, -1.0, 0, false, false).unwrap();
            assert_eq!(w(&agent, 1, 1), -1.0);
            observe(&mut agent, 0, 0, -1.0, 0, false, false).unwrap();
            assert_eq!((w(&agent, 1, 1), w(&agent, 0, 0)), (-1.5, -1.0));
            observe(&mut agent, 0, 0, -2.0, 0, true, false).unwrap();
            assert_eq!((w(&agent, 1, 1), w(&agent, 0, 0)), (-1.75, w00));
            observe(&mut agent, 1, 1, 0.0, 2, true, false).unwrap();
            assert_eq!((w(&agent, 1, 1), w(&agent, 0, 0)), (0.0, w00));
            assert_eq!(agent.counters().updates, 4);
        }
    }

    /// Dense features: one accumulating-trace SARSA(λ) episode of two
    /// steps against the formulas evaluated in f64 (α/max‖x‖² per weight).
    #[test]
    fn dense_updates_match_the_formulas() {
        let rbf = Rbf::new(StateBox::MOUNTAIN_CAR, 4).unwrap();
        let cfg = SarsaConfig {
            features: Features::Rbf(rbf),
            actions: 3,
            gamma: 0.9,
            lambda: 0.8,
            traces: Traces::Accumulating,
            alpha: Schedule::Constant(0.5),
            epsilon: Schedule::Constant(0.0),
        };
        let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
        let mut agent = Sarsa::new(cfg, &mut mem, 5).unwrap();
        let states = [[-0.5f32, 0.01], [-0.45, 0.02], [-0.3, 0.03]];
        let features: Vec<Vec<f64>> = states
            .iter()
            .map(|s| {
                let mut x = vec![0.0f32; 16];
                rbf.features(s, &mut x).unwrap();
                x.into_iter().map(f64::from).collect()
            })
            .collect();
        let c = 0.5 / f64::from(rbf.max_sq_norm());
        let mut w = [[0.0f64; 16]; 3];
        let mut z = [[0.0f64; 16]; 3];
        let dot = |w: &[f64; 16], x: &[f64]| w.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
        // Step 1: (s0, action 2, −1, s1); q is 0 everywhere, so A′ = 0
        // (ties; the value is 0 whichever is drawn); δ = −1.
        agent
            .observe(&Transition {
                obs: &states[0],
                action: 2,
                reward: -1.0,
                next_obs: &states[1],
                terminated: false,
                truncated: false,
            })
            .unwrap();
        z[2] = core::array::from_fn(|i| features[0][i]);
        for i in 0..16 {
            w[2][i] -= c * z[2][i]; // δ = −1
        }
        // Step 2: (s1, action 0, −1, s2 terminal): δ = −1 − q(s1, 0) = −1;
        // z ← 0.72·z + x(s1) on action 0.
        let q_s1 = dot(&w[0], &features[1]);
        agent
            .observe(&Transition {
                obs: &states[1],
                action: 0,
                reward: -1.0,
                next_obs: &states[2],
                terminated: true,
                truncated: false,
            })
            .unwrap();
        let delta = -1.0 - q_s1;
        for a in 0..3 {
            for i in 0..16 {
                z[a][i] *= 0.9 * 0.8;
                if a == 0 {
                    z[a][i] += features[1][i];
                }
                w[a][i] += c * delta * z[a][i];
            }
        }
        for a in 0..3 {
            for i in 0..16 {
                let got = f64::from(agent.weights()[a * 16 + i]);
                assert!(
                    (got - w[a][i]).abs() < 1e-6,
                    "w[{a}][{i}] {got} vs {}",
                    w[a][i]
                );
            }
        }
        assert!(agent.weights()[..16].iter().any(|&v| v != 0.0));
    }

    /// `act` on the next observation returns the A′ the update used.
    /// With ε = 1, A′ is a uniform draw; q̂(cell 2, ·) = (4, 0) makes the
    /// update reveal it: w[1][1] = ½·4 = 2 if A′ = 0, else 0.
    #[test]
    fn act_returns_the_action_the_update_used() {
        let mut seen = [false; 2];
        for seed in 0..16 {
            let cfg = hand_config(1.0, 0.5, 0.0, Traces::Replacing, 1.0);
            let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
            let mut agent = Sarsa::new(cfg, &mut mem, seed).unwrap();
            observe(&mut agent, 2, 0, 4.0, 3, true, false).unwrap();
            observe(&mut agent, 1, 1, 0.0, 2, false, false).unwrap();
            let used = if w(&agent, 1, 1) == 2.0 { 0 } else { 1 };
            assert_eq!(agent.act(&[2.5]).unwrap(), used, "seed {seed}");
            assert_eq!(agent.act(&[2.5]).unwrap(), used, "seed {seed}");
            seen[used as usize] = true;
        }
        assert_eq!(seen, [true, true], "both actions were drawn as A′");
    }

    /// Same seed, same bits (tile coding with traces; RBF); another seed
    /// explores differently.
    #[test]
    fn determinism() {
        let run = |cfg: SarsaConfig, seed: u64| {
            let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
            let mut agent = Sarsa::new(cfg, &mut mem, seed).unwrap();
            let lengths = run_corridor(&mut agent, 30);
            let bits: Vec<u32> = agent.weights().iter().map(|w| w.to_bits()).collect();
            (lengths, bits)
        };
        let rbf = SarsaConfig {
            features: Features::Rbf(Rbf::new(corridor_box(), 4).unwrap()),
            traces: Traces::Accumulating,
            ..corridor_config(0.5, 0.2)
        };
        for cfg in [corridor_config(0.9, 0.2), rbf] {
            assert_eq!(run(cfg, 7), run(cfg, 7));
            assert_ne!(run(cfg, 7), run(cfg, 8));
        }
    }

    /// `act_greedy` takes the lowest tied action and draws nothing; `act`
    /// with ε = 0 breaks the same ties at random.
    #[test]
    fn act_greedy_breaks_ties_low_and_draws_nothing() {
        let cfg = hand_config(0.5, 1.0, 0.0, Traces::Replacing, 0.0);
        let (mut m1, mut m2) = (vec![0.0; Sarsa::mem_len(&cfg)], vec![0.0; 16]);
        let mut a = Sarsa::new(cfg, &mut m1, 9).unwrap();
        let mut b = Sarsa::new(cfg, &mut m2, 9).unwrap();
        for _ in 0..100 {
            assert_eq!(a.act_greedy(&[0.5]).unwrap(), 0);
        }
        let draws_a: Vec<u32> = (0..100).map(|_| a.act(&[0.5]).unwrap()).collect();
        let draws_b: Vec<u32> = (0..100).map(|_| b.act(&[0.5]).unwrap()).collect();
        assert_eq!(draws_a, draws_b);
        // Random tie-breaking: all-zero weights, both actions appear.
        assert!(draws_a.contains(&0) && draws_a.contains(&1));
    }

    /// Refused calls change nothing: an agent that also received them
    /// behaves bit for bit like one that did not.
    #[test]
    fn bad_inputs_are_refused_and_change_nothing() {
        let cfg = hand_config(1.0, 1.0, 0.5, Traces::Replacing, 0.3);
        let (mut m1, mut m2) = (
            vec![0.0; Sarsa::mem_len(&cfg)],
            vec![0.0; Sarsa::mem_len(&cfg)],
        );
        let mut bad = Sarsa::new(cfg, &mut m1, 11).unwrap();
        let mut good = Sarsa::new(cfg, &mut m2, 11).unwrap();
        let ok = Transition {
            obs: &[1.5][..],
            action: 1,
            reward: -1.0,
            next_obs: &[2.5][..],
            terminated: false,
            truncated: false,
        };
        let nan = [f32::NAN];
        let two = [1.0, 2.0];
        assert_eq!(bad.act(&nan), Err(Error::NonFinite("observation")));
        assert!(matches!(bad.act(&two), Err(Error::BufferSize { .. })));
        assert!(matches!(
            bad.act_greedy(&[f32::INFINITY]),
            Err(Error::NonFinite(_))
        ));
        assert!(bad.q_values(&[0.5], &mut [0.0; 3]).is_err());
        let refused = [
            (Transition { action: 2, ..ok }, Error::InvalidAction),
            (
                Transition {
                    reward: f32::NAN,
                    ..ok
                },
                Error::NonFinite("reward"),
            ),
            (
                Transition { obs: &nan, ..ok },
                Error::NonFinite("observation"),
            ),
            (
                Transition {
                    next_obs: &nan,
                    ..ok
                },
                Error::NonFinite("next observation"),
            ),
        ];
        for (t, e) in &refused {
            assert_eq!(bad.observe(t), Err(*e));
        }
        assert!(matches!(
            bad.observe(&Transition { obs: &two, ..ok }),
            Err(Error::BufferSize { .. })
        ));
        assert_eq!(bad.counters(), Counters::default());
        // A TD error that overflows: α = 1 puts f32::MAX in w[0][0]; then
        // R + γ q̂(S′, A′) = MAX + MAX is infinite.
        for agent in [&mut bad, &mut good] {
            observe(agent, 0, 0, f32::MAX, 1, true, false).unwrap();
        }
        let cfg_greedy = hand_config(1.0, 1.0, 0.0, Traces::Replacing, 0.0);
        let mut m3 = vec![0.0; Sarsa::mem_len(&cfg_greedy)];
        let mut overflow = Sarsa::new(cfg_greedy, &mut m3, 1).unwrap();
        observe(&mut overflow, 0, 0, f32::MAX, 1, true, false).unwrap();
        let before: Vec<f32> = overflow.weights().to_vec();
        assert_eq!(
            observe(&mut overflow, 1, 0, f32::MAX, 0, false, false),
            Err(Error::Diverged)
        );
        assert_eq!(overflow.weights(), &before[..]);
        assert_eq!(overflow.counters().updates, 1);

        // The twins still agree bit for bit.
        for _ in 0..20 {
            let (x, y) = (bad.act(&[1.5]).unwrap(), good.act(&[1.5]).unwrap());
            assert_eq!(x, y);
            let t = Transition { action: x, ..ok };
            bad.observe(&t).unwrap();
            good.observe(&t).unwrap();
        }
        assert_eq!(bad.weights(), good.weights());
        assert_eq!(bad.counters(), good.counters());
    }

    #[test]
    fn schedules_move_per_episode() {
        let cfg = SarsaConfig {
            alpha: Schedule::Linear {
                start: 0.5,
                end: 0.1,
                steps: 4,
            },
            ..SarsaConfig::default()
        };
        let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
        let mut agent = Sarsa::new(cfg, &mut mem, 0).unwrap();
        assert_eq!(agent.alpha_epsilon(), (0.5, 1.0));
        for e in 1..=600u32 {
            agent.end_episode();
            assert_eq!(
                agent.alpha_epsilon(),
                (cfg.alpha.value(e), cfg.epsilon.value(e))
            );
        }
        // The seed's ε: 0.995 per episode to the 0.1 floor.
        assert_eq!(agent.alpha_epsilon(), (0.1, 0.1));
        assert_eq!(agent.counters().episodes, 600);
    }

    #[test]
    fn configuration_and_memory() {
        for cfg in [
            SarsaConfig::default(),
            SarsaConfig::SEED_CARTPOLE,
            SarsaConfig::MOUNTAIN_CAR_TILES,
            SarsaConfig::CARTPOLE_TILES,
        ] {
            assert!(cfg.validate().is_ok());
        }
        // 6² RBF × 3 actions + two feature vectors; 8·9² tiles × 3; 6⁴ RBF
        // × 2 + 2·6⁴; 16·5⁴ tiles × 2 actions, weights and traces.
        assert_eq!(Sarsa::mem_len(&SarsaConfig::default()), 108 + 72);
        assert_eq!(Sarsa::mem_len(&SarsaConfig::MOUNTAIN_CAR_TILES), 1944);
        assert_eq!(Sarsa::mem_len(&SarsaConfig::SEED_CARTPOLE), 2592 + 2592);
        assert_eq!(Sarsa::mem_len(&SarsaConfig::CARTPOLE_TILES), 40_000);

        let base = SarsaConfig::default();
        let field = |cfg: SarsaConfig| match cfg.validate() {
            Err(Error::InvalidConfig { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        assert_eq!(field(SarsaConfig { actions: 0, ..base }), "actions");
        assert_eq!(
            field(SarsaConfig {
                gamma: 1.01,
                ..base
            }),
            "gamma"
        );
        assert_eq!(
            field(SarsaConfig {
                lambda: f32::NAN,
                ..base
            }),
            "lambda"
        );
        assert_eq!(
            field(SarsaConfig {
                alpha: Schedule::Constant(2.0),
                ..base
            }),
            "alpha"
        );
        assert_eq!(
            field(SarsaConfig {
                epsilon: Schedule::Constant(-0.1),
                ..base
            }),
            "epsilon"
        );
        assert_eq!(
            field(SarsaConfig {
                lambda: 0.5,
                traces: Traces::Replacing,
                ..base
            }),
            "traces"
        );
        let huge =
            Features::Rbf(Rbf::new(StateBox::new(&[0.0; 8], &[1.0; 8]).unwrap(), 8).unwrap());
        assert_eq!(
            field(SarsaConfig {
                features: huge,
                actions: 64,
                ..base
            }),
            "features"
        );
        let mut small = vec![0.0; Sarsa::mem_len(&base) - 1];
        assert!(matches!(
            Sarsa::new(base, &mut small, 0),
            Err(Error::BufferSize { .. })
        ));
        // Larger memory is fine; only the first mem_len floats are used.
        let mut large = vec![3.0; Sarsa::mem_len(&base) + 5];
        assert!(Sarsa::new(base, &mut large, 0).is_ok());
        assert_eq!(&large[Sarsa::mem_len(&base)..], &[3.0; 5]);
    }

    /// The agent-beats-random check of the test budget: on the corridor,
    /// the random agent needs about CELLS·(CELLS + 1) = 42 steps an episode
    /// (a reflected random walk); SARSA's last 50 of 200 episodes take
    /// about CELLS / (1 − ε)-ish steps.
    #[test]
    #[cfg_attr(
        miri,
        ignore = "a learning run of thousands of updates: hours under Miri; the same code runs in the small tests"
    )]
    fn beats_the_random_agent() {
        use crate::agents::random::{DiscreteRandom, DiscreteRandomConfig};
        let cfg = corridor_config(0.0, 0.1);
        let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
        let mut agent = Sarsa::new(cfg, &mut mem, 21).unwrap();
        let lengths = run_corridor(&mut agent, 200);
        let sarsa = lengths[150..].iter().sum::<usize>() as f64 / 50.0;

        let mut random =
            DiscreteRandom::new(DiscreteRandomConfig { actions: 2 }, &mut [], 21).unwrap();
        let mut total = 0usize;
        for _ in 0..200 {
            let mut cell = 0usize;
            loop {
                let a = random.act(&[cell as f32 + 0.5]).unwrap();
                total += 1;
                if a == 1 && cell + 1 == CELLS {
                    break;
                }
                cell = if a == 0 {
                    cell.saturating_sub(1)
                } else {
                    cell + 1
                };
            }
        }
        let random_mean = total as f64 / 200.0;
        assert!(random_mean > 30.0, "random {random_mean}");
        assert!(sarsa < 8.0, "SARSA {sarsa} vs random {random_mean}");
    }

    /// With k tilings each active weight moves by α/k, so one update moves
    /// q̂(S, A) by α·δ exactly (Sutton & Barto §9.5.4).
    #[test]
    fn tile_step_is_alpha_over_tilings() {
        let cfg = SarsaConfig {
            alpha: Schedule::Constant(0.5),
            ..SarsaConfig::MOUNTAIN_CAR_TILES
        };
        let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
        let mut agent = Sarsa::new(cfg, &mut mem, 0).unwrap();
        let obs = [-0.5f32, 0.01];
        agent
            .observe(&Transition {
                obs: &obs,
                action: 2,
                reward: -8.0,
                next_obs: &[0.5, 0.02],
                terminated: true,
                truncated: false,
            })
            .unwrap();
        // −8 · 0.5 / 8 tilings on each of the 8 active weights of action 2.
        let moved: Vec<f32> = agent
            .weights()
            .iter()
            .copied()
            .filter(|&w| w != 0.0)
            .collect();
        assert_eq!(moved, vec![-0.5; 8]);
        let mut q = [0.0; 3];
        agent.q_values(&obs, &mut q).unwrap();
        assert_eq!(q, [0.0, 0.0, -4.0]);
    }

    fn checkpoint(agent: &Sarsa<'_>) -> Vec<u8> {
        let mut bytes = vec![0u8; agent.saved_len().unwrap()];
        let len = agent.save(&mut bytes).unwrap();
        bytes.truncate(len);
        bytes
    }

    /// A TD error can be finite while the step it drives overflows a weight
    /// (weights near f32::MAX whose values cancel in q̂). Such an update is
    /// refused with `Diverged` and changes no bit of the agent (its
    /// checkpoint: weights, traces, counters, the pending A′, the
    /// generator), for tiles and RBF, one-step and with either trace;
    /// before, the TD error was the only check and the weight became
    /// infinite.
    #[test]
    fn an_update_that_overflows_a_weight_changes_nothing() {
        let square = StateBox::new(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
        let tiles = Features::Tiles(TileCoder::new(square, 2, 4).unwrap());
        let rbf = Features::Rbf(Rbf::new(square, 3).unwrap());
        for (features, lambda, traces) in [
            (tiles, 0.0, Traces::Accumulating),
            (tiles, 0.7, Traces::Accumulating),
            (tiles, 0.7, Traces::Replacing),
            (rbf, 0.0, Traces::Accumulating),
            (rbf, 0.7, Traces::Accumulating),
        ] {
            let cfg = SarsaConfig {
                features,
                actions: 2,
                gamma: 1.0,
                lambda,
                traces,
                alpha: Schedule::Constant(1.0),
                epsilon: Schedule::Constant(0.0),
            };
            let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
            let mut agent = Sarsa::new(cfg, &mut mem, 3).unwrap();
            let (o, next) = ([0.3f32, 0.6], [0.35f32, 0.6]);
            // One ordinary step first, so that traces are live.
            let step = Transition {
                obs: &o[..],
                action: 0,
                reward: -1.0,
                next_obs: &next[..],
                terminated: false,
                truncated: false,
            };
            agent.observe(&step).unwrap();
            // Two weights of action 0 at o that cancel in q̂(o, 0).
            let slot = agent.featurize(&o, None);
            let (i, j, xi, xj) = match features {
                Features::Tiles(_) => {
                    let a = &agent.sparse[slot];
                    (a[0] as usize, a[1] as usize, 1.0, 1.0)
                }
                Features::Rbf(_) => {
                    let x = &agent.dense[slot * agent.features..(slot + 1) * agent.features];
                    let mut order: Vec<usize> = (0..x.len()).collect();
                    order.sort_by(|&a, &b| x[b].total_cmp(&x[a]));
                    (order[1], order[0], x[order[1]], x[order[0]])
                }
            };
            agent.weights[i] = 3.3e38;
            agent.weights[j] = -3.3e38 * xi / xj;
            let q = agent.q(slot, 0);
            let reward = 3e38;
            let delta = reward - q;
            let step_size = agent.alpha * agent.step_scale * delta;
            assert!(delta.is_finite(), "the TD error is finite");
            assert!(
                (agent.weights[i] + step_size * xi).is_infinite(),
                "the step would overflow w[{i}]"
            );
            let before = checkpoint(&agent);
            let t = Transition {
                reward,
                terminated: true,
                ..step
            };
            for _ in 0..2 {
                assert_eq!(
                    agent.observe(&t),
                    Err(Error::Diverged),
                    "{features:?} λ {lambda}"
                );
                assert!(
                    checkpoint(&agent) == before,
                    "{features:?} λ {lambda}: changed"
                );
            }
        }
    }

    /// The contract every agent keeps (`src/agents/conformance.rs`), on its
    /// made-up problem.
    mod contract {
        use crate::agents::conformance::*;
        use crate::agents::sarsa::{Sarsa, SarsaConfig, Traces};
        use crate::features::{Features, StateBox, TileCoder};
        use crate::Schedule;

        fn sarsa_config(traces: Traces, lambda: f32) -> SarsaConfig {
            let bounds = StateBox::new(&[-1.0; OBS], &[1.0; OBS]).unwrap();
            SarsaConfig {
                features: Features::Tiles(TileCoder::new(bounds, 4, 4).unwrap()),
                actions: 3,
                lambda,
                traces,
                epsilon: Schedule::Constant(0.2),
                ..SarsaConfig::default()
            }
        }

        #[test]
        fn keeps_the_contract() {
            for (traces, lambda) in [(Traces::Replacing, 0.0), (Traces::Replacing, 0.9)] {
                keeps_discrete_contract::<Sarsa<'static>>(sarsa_config(traces, lambda), 3);
            }
        }
    }
}
