//! The random agent: the seed project's baseline (`env.action_space.sample()`),
//! for discrete and for continuous (box) action spaces.
//!
//! Both follow the agent convention of [`crate::agents`] so that a training
//! loop or the C API can swap them in for a learning agent: they need no
//! memory (`mem_len` is 0), `observe` checks and counts transitions, and
//! `act_greedy` is `act` (a random policy is its own evaluation policy).

use super::{Counters, Transition};
use crate::error::{check_finite, check_len};
use crate::{Error, Rng};

/// Most action dimensions of [`ContinuousRandom`].
pub const MAX_ACTION_DIMS: usize = 8;

/// Configuration of [`DiscreteRandom`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DiscreteRandomConfig {
    /// Number of actions (at least 1).
    pub actions: u32,
}

impl Default for DiscreteRandomConfig {
    /// CartPole's two actions (the seed's Figure 3 baseline).
    fn default() -> Self {
        Self { actions: 2 }
    }
}

impl DiscreteRandomConfig {
    /// Checks that there is at least one action.
    pub fn validate(&self) -> Result<(), Error> {
        if self.actions == 0 {
            return Err(Error::InvalidConfig {
                field: "actions",
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}

/// Uniform over `0..actions`, whatever the observation.
///
/// ```
/// use rlcore::agents::random::{DiscreteRandom, DiscreteRandomConfig};
/// let cfg = DiscreteRandomConfig { actions: 3 };
/// let mut agent = DiscreteRandom::new(cfg, &mut [], 7).unwrap();
/// let a = agent.act(&[-0.5, 0.0]).unwrap();
/// assert!(a < 3);
/// ```
#[derive(Clone, Debug)]
pub struct DiscreteRandom {
    cfg: DiscreteRandomConfig,
    rng: Rng,
    counters: Counters,
}

impl DiscreteRandom {
    /// No memory is needed.
    pub const fn mem_len(_cfg: &DiscreteRandomConfig) -> usize {
        0
    }

    /// An agent drawing from `Rng::new(seed)`; `mem` is not used.
    pub fn new(cfg: DiscreteRandomConfig, _mem: &mut [f32], seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        Ok(Self {
            cfg,
            rng: Rng::new(seed),
            counters: Counters::default(),
        })
    }

    /// A uniform action; refuses an observation with NaN or infinities.
    pub fn act(&mut self, obs: &[f32]) -> Result<u32, Error> {
        check_finite("observation", obs)?;
        Ok(self.rng.below(self.cfg.actions))
    }

    /// The same as [`DiscreteRandom::act`].
    pub fn act_greedy(&mut self, obs: &[f32]) -> Result<u32, Error> {
        self.act(obs)
    }

    /// Checks and counts the transition (nothing is learned).
    pub fn observe(&mut self, t: &Transition<'_, u32>) -> Result<(), Error> {
        check_transition(t.obs, t.next_obs, t.reward)?;
        if t.action >= self.cfg.actions {
            return Err(Error::InvalidAction);
        }
        self.counters.steps += 1;
        if t.terminated || t.truncated {
            self.counters.episodes += 1;
        }
        Ok(())
    }

    /// Nothing is ever due.
    pub fn train_when_due(&mut self) -> Option<f32> {
        None
    }

    /// Counts an episode abandoned without a terminated or truncated
    /// transition.
    pub fn end_episode(&mut self) {
        self.counters.episodes += 1;
    }

    /// Steps and episodes (no updates).
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The configuration the agent was built with.
    pub fn config(&self) -> &DiscreteRandomConfig {
        &self.cfg
    }
}

/// Configuration of [`ContinuousRandom`]: the action box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuousRandomConfig {
    dims: usize,
    low: [f32; MAX_ACTION_DIMS],
    high: [f32; MAX_ACTION_DIMS],
}

impl Default for ContinuousRandomConfig {
    /// One action in `[−1, 1]` (MountainCarContinuous-v0).
    fn default() -> Self {
        match Self::new(&[-1.0], &[1.0]) {
            Ok(c) => c,
            Err(_) => unreachable!("the default box is valid"),
        }
    }
}

impl ContinuousRandomConfig {
    /// Actions in `[low[j], high[j])`; fails unless both have the same
    /// length in `1..=MAX_ACTION_DIMS` and each `low[j] < high[j]`, finite.
    pub const fn new(low: &[f32], high: &[f32]) -> Result<Self, Error> {
        if low.len() != high.len() || low.is_empty() || low.len() > MAX_ACTION_DIMS {
            return Err(Error::InvalidConfig {
                field: "action bounds",
                reason: "low and high must have the same length, 1 to MAX_ACTION_DIMS",
            });
        }
        let mut out = Self {
            dims: low.len(),
            low: [0.0; MAX_ACTION_DIMS],
            high: [0.0; MAX_ACTION_DIMS],
        };
        let mut j = 0;
        while j < low.len() {
            let width = high[j] - low[j];
            if !(low[j].is_finite() && high[j].is_finite() && width > 0.0 && width.is_finite()) {
                return Err(Error::InvalidConfig {
                    field: "action bounds",
                    reason: "every low must be finite and below a finite high",
                });
            }
            out.low[j] = low[j];
            out.high[j] = high[j];
            j += 1;
        }
        Ok(out)
    }

    /// Action dimensions.
    pub const fn dims(&self) -> usize {
        self.dims
    }

    /// Lower corner of the box.
    pub fn low(&self) -> &[f32] {
        &self.low[..self.dims]
    }

    /// Upper corner of the box.
    pub fn high(&self) -> &[f32] {
        &self.high[..self.dims]
    }

    /// Checks the box (always valid when built by [`Self::new`]).
    pub fn validate(&self) -> Result<(), Error> {
        Self::new(&self.low[..self.dims], &self.high[..self.dims]).map(|_| ())
    }
}

/// Uniform in the action box, whatever the observation.
///
/// ```
/// use rlcore::agents::random::{ContinuousRandom, ContinuousRandomConfig};
/// let cfg = ContinuousRandomConfig::new(&[-2.0], &[2.0]).unwrap(); // Pendulum
/// let mut agent = ContinuousRandom::new(cfg, &mut [], 7).unwrap();
/// let mut torque = [0.0f32];
/// agent.act(&[1.0, 0.0, 0.0], &mut torque).unwrap();
/// assert!((-2.0..2.0).contains(&torque[0]));
/// ```
#[derive(Clone, Debug)]
pub struct ContinuousRandom {
    cfg: ContinuousRandomConfig,
    rng: Rng,
    counters: Counters,
}

impl ContinuousRandom {
    /// No memory is needed.
    pub const fn mem_len(_cfg: &ContinuousRandomConfig) -> usize {
        0
    }

    /// An agent drawing from `Rng::new(seed)`; `mem` is not used.
    pub fn new(cfg: ContinuousRandomConfig, _mem: &mut [f32], seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        Ok(Self {
            cfg,
            rng: Rng::new(seed),
            counters: Counters::default(),
        })
    }

    /// Writes a uniform action into `action` (`dims` elements); refuses an
    /// observation with NaN or infinities, writing nothing.
    pub fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        check_finite("observation", obs)?;
        check_len("action", self.cfg.dims, action.len())?;
        // Zipped rather than indexed: no bounds check on the C API's path.
        let bounds = self.cfg.low.iter().zip(&self.cfg.high);
        for (a, (&low, &high)) in action.iter_mut().zip(bounds) {
            *a = self.rng.uniform_in(low, high);
        }
        Ok(())
    }

    /// The same as [`ContinuousRandom::act`].
    pub fn act_greedy(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.act(obs, action)
    }

    /// Checks and counts the transition: the action must lie in the box
    /// (closed, since environments clip to it).
    pub fn observe(&mut self, t: &Transition<'_, &[f32]>) -> Result<(), Error> {
        check_transition(t.obs, t.next_obs, t.reward)?;
        check_len("action", self.cfg.dims, t.action.len())?;
        let bounds = self.cfg.low.iter().zip(&self.cfg.high);
        let inside = t
            .action
            .iter()
            .zip(bounds)
            .all(|(&a, (&low, &high))| a >= low && a <= high);
        if !inside {
            return Err(Error::InvalidAction);
        }
        self.counters.steps += 1;
        if t.terminated || t.truncated {
            self.counters.episodes += 1;
        }
        Ok(())
    }

    /// Nothing is ever due.
    pub fn train_when_due(&mut self) -> Option<f32> {
        None
    }

    /// Counts an episode abandoned without a terminated or truncated
    /// transition.
    pub fn end_episode(&mut self) {
        self.counters.episodes += 1;
    }

    /// Steps and episodes (no updates).
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The configuration the agent was built with.
    pub fn config(&self) -> &ContinuousRandomConfig {
        &self.cfg
    }
}

fn check_transition(obs: &[f32], next_obs: &[f32], reward: f32) -> Result<(), Error> {
    check_finite("observation", obs)?;
    check_finite("next observation", next_obs)?;
    if !reward.is_finite() {
        return Err(Error::NonFinite("reward"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn discrete_is_uniform_and_deterministic() {
        let cfg = DiscreteRandomConfig { actions: 3 };
        let mut a = DiscreteRandom::new(cfg, &mut [], 5).unwrap();
        let mut b = DiscreteRandom::new(cfg, &mut [], 5).unwrap();
        let mut counts = [0u32; 3];
        for _ in 0..30_000 {
            let x = a.act(&[0.0]).unwrap();
            assert_eq!(x, b.act_greedy(&[0.0]).unwrap());
            counts[x as usize] += 1;
        }
        // Each count is Binomial(30000, 1/3): σ ≈ 82; 5σ bounds.
        for c in counts {
            assert!((9_590..=10_410).contains(&c), "{counts:?}");
        }
        assert!(DiscreteRandom::new(DiscreteRandomConfig { actions: 0 }, &mut [], 0).is_err());
    }

    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn continuous_stays_in_the_box_and_covers_it() {
        let cfg = ContinuousRandomConfig::new(&[-2.0, 0.0], &[2.0, 0.5]).unwrap();
        let mut agent = ContinuousRandom::new(cfg, &mut [], 9).unwrap();
        let mut act = [0.0f32; 2];
        let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
        let mut sum = [0.0f64; 2];
        for _ in 0..20_000 {
            agent.act(&[0.3], &mut act).unwrap();
            for j in 0..2 {
                assert!(act[j] >= cfg.low[j] && act[j] < cfg.high[j]);
                lo[j] = lo[j].min(act[j]);
                hi[j] = hi[j].max(act[j]);
                sum[j] += f64::from(act[j]);
            }
        }
        assert!(lo[0] < -1.99 && hi[0] > 1.99 && lo[1] < 0.01 && hi[1] > 0.49);
        // Means 0 and 0.25, standard errors 0.008 and 0.001.
        assert!((sum[0] / 20_000.0).abs() < 0.04);
        assert!((sum[1] / 20_000.0 - 0.25).abs() < 0.006);
    }

    #[test]
    fn bad_inputs_are_refused() {
        let mut d = DiscreteRandom::new(DiscreteRandomConfig::default(), &mut [], 1).unwrap();
        assert_eq!(d.act(&[f32::NAN]), Err(Error::NonFinite("observation")));
        let ok = Transition {
            obs: &[0.0][..],
            action: 1u32,
            reward: 1.0,
            next_obs: &[0.1][..],
            terminated: false,
            truncated: false,
        };
        assert!(d.observe(&ok).is_ok());
        assert_eq!(
            d.observe(&Transition { action: 2, ..ok }),
            Err(Error::InvalidAction)
        );
        assert_eq!(
            d.observe(&Transition {
                reward: f32::INFINITY,
                ..ok
            }),
            Err(Error::NonFinite("reward"))
        );
        assert_eq!(
            d.observe(&Transition {
                next_obs: &[f32::NAN][..],
                ..ok
            }),
            Err(Error::NonFinite("next observation"))
        );
        d.end_episode();
        assert_eq!(
            d.counters(),
            Counters {
                steps: 1,
                episodes: 1,
                updates: 0
            }
        );

        let mut c = ContinuousRandom::new(ContinuousRandomConfig::default(), &mut [], 1).unwrap();
        let mut act = [7.0f32];
        assert!(c.act(&[f32::INFINITY], &mut act).is_err());
        assert!(c.act(&[0.0], &mut [0.0; 2]).is_err());
        assert_eq!(act, [7.0], "a refused call wrote an action");
        let t = Transition {
            obs: &[0.0][..],
            action: &[1.0f32][..],
            reward: 0.0,
            next_obs: &[0.0][..],
            terminated: true,
            truncated: false,
        };
        assert!(c.observe(&t).is_ok());
        let outside = [1.5f32];
        assert_eq!(
            c.observe(&Transition {
                action: &outside[..],
                ..t
            }),
            Err(Error::InvalidAction)
        );
        let nan = [f32::NAN];
        assert_eq!(
            c.observe(&Transition {
                action: &nan[..],
                ..t
            }),
            Err(Error::InvalidAction)
        );
        assert_eq!(c.counters().steps, 1);
        assert!(ContinuousRandomConfig::new(&[1.0], &[1.0]).is_err());
        assert!(ContinuousRandomConfig::new(&[0.0; 9], &[1.0; 9]).is_err());
    }

    /// The contract every agent keeps (`src/agents/conformance.rs`), on its
    /// made-up problem.
    mod contract {
        use crate::agents::conformance::*;
        use crate::agents::random::{
            ContinuousRandom, ContinuousRandomConfig, DiscreteRandom, DiscreteRandomConfig,
        };

        #[test]
        fn keeps_the_contract() {
            discrete_contract::<DiscreteRandom>(DiscreteRandomConfig { actions: 3 }, 3);
            let cfg = ContinuousRandomConfig::new(&[-LIMIT; 2], &[LIMIT; 2]).unwrap();
            continuous_contract::<ContinuousRandom>(cfg, 2, LIMIT);
        }
    }
}
