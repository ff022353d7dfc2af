//! Episodic semi-gradient SARSA and SARSA(λ) with a linear action-value
//! function (Sutton & Barto 2018, §10.1 and §12.7; the seed project's
//! Algorithm 1), over radial basis functions or tile coding.

use super::{Counters, Transition};
use crate::error::{check_len, check_min_len};
use crate::features::{Features, Rbf, StateBox, TileCoder, MAX_DIMS};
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
/// construction and after each [`Sarsa::end_episode`].
///
/// **Step size.** `alpha` is the fraction of the TD error by which one
/// update moves q̂(S, A) at most: the agent divides it by the largest
/// ‖x(s)‖² of its features, so that each weight moves by α/k for tile
/// coding with k tilings, as Sutton & Barto recommend (§9.5.4, and §9.6,
/// eq. 9.19, α = (τ·E[xᵀx])⁻¹ with xᵀx = k), and by α/max‖x‖² for RBF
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
    /// out), γ = 1, ε from 1 to 0.1, one-step SARSA.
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
    pub const SEED_CARTPOLE: SarsaConfig = SarsaConfig {
        features: Features::Rbf(unwrap(Rbf::new(StateBox::CARTPOLE, 6))),
        actions: 2,
        ..Self::SEED_MOUNTAIN_CAR
    };

    /// Tile coding for MountainCar-v0, after Sutton & Barto's Figure 10.1:
    /// 8 tilings of 8 × 8 tiles, α = 0.5 (so 0.5/8 per weight), γ = 1,
    /// ε = 0 (zero weights are optimistic when every reward is −1, which
    /// explores), one-step SARSA. See the crate's
    /// `examples/sarsa_classic_control.rs` for what it reaches.
    pub const MOUNTAIN_CAR_TILES: SarsaConfig = SarsaConfig {
        features: Features::Tiles(unwrap(TileCoder::new(StateBox::MOUNTAIN_CAR, 8, 8))),
        actions: 3,
        gamma: 1.0,
        lambda: 0.0,
        traces: Traces::Replacing,
        alpha: Schedule::Constant(0.5),
        epsilon: Schedule::Constant(0.0),
    };

    /// SARSA(λ) with tile coding for CartPole-v1: 8 tilings of 8⁴ tiles
    /// hashed into 4096 weights per action, λ = 0.9 with replacing traces,
    /// α = 0.1, γ = 0.99, ε from 0.1 down to 0.001. See the crate's
    /// `examples/sarsa_classic_control.rs` for what it reaches.
    pub const CARTPOLE_TILES: SarsaConfig = SarsaConfig {
        features: Features::Tiles(unwrap(TileCoder::hashed(StateBox::CARTPOLE, 8, 8, 4096))),
        actions: 2,
        gamma: 0.99,
        lambda: 0.9,
        traces: Traces::Replacing,
        alpha: Schedule::Constant(0.1),
        epsilon: Schedule::Exponential {
            start: 0.1,
            decay: 0.99,
            floor: 0.001,
        },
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
type ObsKey = [u32; MAX_DIMS];

fn key(obs: &[f32]) -> ObsKey {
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
pub struct Sarsa<'a> {
    cfg: SarsaConfig,
    /// Features per action, d.
    features: usize,
    weights: &'a mut [f32],
    /// Eligibility traces, the shape of `weights`; empty when λ = 0.
    traces: &'a mut [f32],
    /// Two dense feature vectors (RBF), slot after slot; empty for tiles.
    dense: &'a mut [f32],
    /// Two sets of active tiles (tile coding).
    sparse: [[u32; TileCoder::MAX_TILINGS]; 2],
    /// The observation whose features each slot holds.
    slot_obs: [Option<ObsKey>; 2],
    /// The slot used last (the other is overwritten next).
    recent: usize,
    /// A′ chosen by the last `observe`, for its next observation.
    pending: Option<(ObsKey, u32)>,
    /// Some trace may be non-zero.
    traces_live: bool,
    /// 1 / max ‖x‖² (see [`SarsaConfig`]).
    step_scale: f32,
    alpha: f32,
    epsilon: f32,
    rng: Rng,
    counters: Counters,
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
            sparse: [[0; TileCoder::MAX_TILINGS]; 2],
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
        let slot = self.load(obs, None);
        Ok(self.select(slot, true).0)
    }

    /// The greedy action at `obs` (lowest index among ties; no draw).
    pub fn act_greedy(&mut self, obs: &[f32]) -> Result<u32, Error> {
        self.cfg.features.bounds().check_obs("observation", obs)?;
        let slot = self.load(obs, None);
        Ok(self.select(slot, false).0)
    }

    /// q̂(`obs`, a) for every action, into `out` (|A| elements).
    pub fn q_values(&mut self, obs: &[f32], out: &mut [f32]) -> Result<(), Error> {
        self.cfg.features.bounds().check_obs("observation", obs)?;
        check_len("q values", self.cfg.actions as usize, out.len())?;
        let slot = self.load(obs, None);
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
        let s = self.load(t.obs, None);
        let q_sa = self.q(s, t.action);
        let (target, next_action) = if t.terminated {
            (t.reward, None)
        } else {
            let s_next = self.load(t.next_obs, Some(s));
            let (a_next, q_next) = self.select(s_next, true);
            (t.reward + self.cfg.gamma * q_next, Some(a_next))
        };
        let delta = target - q_sa;
        if !delta.is_finite() {
            self.rng = rng_before;
            return Err(Error::Diverged);
        }
        self.update(s, t.action, delta);
        self.counters.steps += 1;
        self.counters.updates += 1;
        if t.terminated || t.truncated {
            self.clear_traces();
            self.pending = None;
        } else {
            self.pending = next_action.map(|a| (key(t.next_obs), a));
        }
        Ok(())
    }

    /// SARSA learns in [`Sarsa::observe`]; nothing is ever due here.
    pub fn train_when_due(&mut self) -> Option<f32> {
        None
    }

    /// Ends the episode: clears the traces and the pending A′, counts the
    /// episode and moves α and ε along their schedules.
    pub fn end_episode(&mut self) {
        self.clear_traces();
        self.pending = None;
        self.counters.episodes += 1;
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
    fn load(&mut self, obs: &[f32], keep: Option<usize>) -> usize {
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

    fn clear_traces(&mut self) {
        if self.traces_live {
            self.traces.fill(0.0);
            self.traces_live = false;
        }
    }
}
