//! Exploration noise for deterministic policies (DDPG, TD3), in the
//! normalised action space `[−1, 1]`: a standard deviation of 0.1 is a
//! tenth of each dimension's half-range, as in Stable-Baselines3.
//!
//! Every process here has mean zero. The seed's code drew its noise with
//! `np.random.normal(self.action_dim)`, which is one draw of mean
//! `action_dim` and unit deviation: a constant push of +1 per step on a
//! one-dimensional action. That is not reproduced; its ε schedule is, as
//! [`EpsilonUse::Gate`].

use super::actor::{invalid, MAX_ACTION_DIM};
use crate::{Clock, Error, Rng, Schedule};

/// The random process added to the actor's output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NoiseProcess {
    /// No noise.
    None,
    /// Independent `N(0, std_dev²)` per dimension and step (Fujimoto et
    /// al. 2018, §6.1: `std_dev` 0.1).
    Gaussian {
        /// Standard deviation, ≥ 0.
        std_dev: f32,
    },
    /// Ornstein–Uhlenbeck (Uhlenbeck & Ornstein 1930), temporally
    /// correlated, mean 0, restarted at 0 with every episode (Lillicrap et
    /// al. 2015, §7: θ = 0.15, σ = 0.2), in SB3's discretisation:
    /// `x ← x − θ·x·dt + σ·√dt·N(0, 1)`.
    OrnsteinUhlenbeck {
        /// Mean reversion rate θ, ≥ 0.
        theta: f32,
        /// σ, ≥ 0.
        std_dev: f32,
        /// Time step, > 0 (SB3's default 10⁻²).
        dt: f32,
    },
}

/// How the exploration rate ε(t) acts on the noise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EpsilonUse {
    /// The noise is multiplied by ε(t) (with ε constant at 1, plain noise).
    Scale,
    /// The seed's schedule: with probability ε(t) the noise is added, else
    /// the action is the actor's (report §II.D.2: "the rate of this is
    /// controlled with a variable, ε, similar to DQN").
    Gate,
}

/// Exploration: a noise process and an ε schedule acting on it.
///
/// ```
/// use rlcore::agents::noise::{EpsilonUse, Exploration, Noise, NoiseProcess};
/// use rlcore::{Clock, Rng, Schedule};
/// // The seed's DDPG: noise with probability ε, ε ← 0.993·ε per episode.
/// let seed = Exploration {
///     noise: NoiseProcess::Gaussian { std_dev: 1.0 },
///     epsilon: Schedule::Exponential { start: 1.0, decay: 0.993, floor: 0.01 },
///     epsilon_clock: Clock::Episodes,
///     epsilon_use: EpsilonUse::Gate,
/// };
/// assert!(seed.validate().is_ok());
/// let mut noise = Noise::new(Exploration::gaussian(0.1), 1).unwrap();
/// let mut action = [0.5];
/// noise.perturb(1.0, &mut Rng::new(3), &mut action);
/// assert!(action[0] != 0.5 && (-1.0..=1.0).contains(&action[0]));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exploration {
    /// The process.
    pub noise: NoiseProcess,
    /// The exploration rate ε(t), in `[0, 1]`.
    pub epsilon: Schedule,
    /// What ε's schedule counts.
    pub epsilon_clock: Clock,
    /// How ε acts.
    pub epsilon_use: EpsilonUse,
}

impl Exploration {
    /// Gaussian noise of the given deviation on every step.
    pub const fn gaussian(std_dev: f32) -> Self {
        Self {
            noise: NoiseProcess::Gaussian { std_dev },
            epsilon: Schedule::Constant(1.0),
            epsilon_clock: Clock::Steps,
            epsilon_use: EpsilonUse::Scale,
        }
    }

    /// Checks every value.
    pub fn validate(&self) -> Result<(), Error> {
        let ok = |v: f32| v.is_finite() && v >= 0.0;
        match self.noise {
            NoiseProcess::None => {}
            NoiseProcess::Gaussian { std_dev } => {
                if !ok(std_dev) {
                    return Err(invalid("exploration", "std_dev must be finite and >= 0"));
                }
            }
            NoiseProcess::OrnsteinUhlenbeck { theta, std_dev, dt } => {
                if !(ok(theta) && ok(std_dev) && dt.is_finite() && dt > 0.0) {
                    return Err(invalid(
                        "exploration",
                        "theta and std_dev must be finite and >= 0, dt finite and > 0",
                    ));
                }
            }
        }
        self.epsilon.validate("exploration.epsilon", 0.0, 1.0)
    }
}

/// The running state of an [`Exploration`] over `dim` action dimensions
/// (the example of [`Exploration`] uses one).
///
/// The process advances on every [`Noise::perturb`] whatever ε decides, so
/// that the stream of random draws does not depend on ε.
#[derive(Clone, Debug, PartialEq)]
pub struct Noise {
    cfg: Exploration,
    dim: usize,
    // The Ornstein–Uhlenbeck state, saved by checkpoints (`crate::persist`).
    pub(crate) ou: [f32; MAX_ACTION_DIM],
}

impl Noise {
    /// A process at rest over `dim` dimensions.
    pub fn new(cfg: Exploration, dim: usize) -> Result<Self, Error> {
        cfg.validate()?;
        if dim == 0 || dim > MAX_ACTION_DIM {
            return Err(invalid(
                "exploration",
                "need 1 to MAX_ACTION_DIM dimensions",
            ));
        }
        Ok(Self {
            cfg,
            dim,
            ou: [0.0; MAX_ACTION_DIM],
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Exploration {
        &self.cfg
    }

    /// Restarts the process (Ornstein–Uhlenbeck at 0); call at episode
    /// boundaries.
    pub fn reset(&mut self) {
        self.ou = [0.0; MAX_ACTION_DIM];
    }

    /// Adds the noise for ε = `epsilon` to the normalised `action` and
    /// clips it to `[−1, 1]` (SB3: `clip(a + noise, −1, 1)`).
    pub fn perturb(&mut self, epsilon: f32, rng: &mut Rng, action: &mut [f32]) {
        let dim = self.dim.min(action.len());
        let (scale, gate) = match self.cfg.epsilon_use {
            EpsilonUse::Scale => (epsilon, true),
            EpsilonUse::Gate => (1.0, rng.uniform() < epsilon),
        };
        for (i, a) in action[..dim].iter_mut().enumerate() {
            let n = match self.cfg.noise {
                NoiseProcess::None => 0.0,
                NoiseProcess::Gaussian { std_dev } => std_dev * rng.normal(),
                NoiseProcess::OrnsteinUhlenbeck { theta, std_dev, dt } => {
                    let x = self.ou[i];
                    let next = x - theta * x * dt
                        + std_dev * crate::linalg::simd::sqrtf(dt) * rng.normal();
                    self.ou[i] = next;
                    next
                }
            };
            if gate {
                *a = (*a + scale * n).clamp(-1.0, 1.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn moments(samples: &[f32]) -> (f64, f64) {
        let n = samples.len() as f64;
        let mean = samples.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
        let var = samples
            .iter()
            .map(|&x| (f64::from(x) - mean).powi(2))
            .sum::<f64>()
            / n;
        (mean, var.sqrt())
    }

    /// Zero mean (the seed's noise had mean `action_dim`) and the stated
    /// deviation, measured on 20,000 draws around an action of 0.
    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn gaussian_noise_has_zero_mean_and_the_stated_deviation() {
        let mut noise = Noise::new(Exploration::gaussian(0.2), 1).unwrap();
        let mut rng = Rng::new(5);
        let samples: std::vec::Vec<f32> = (0..20_000)
            .map(|_| {
                let mut a = [0.0];
                noise.perturb(1.0, &mut rng, &mut a);
                a[0]
            })
            .collect();
        let (mean, std) = moments(&samples);
        assert!(mean.abs() < 0.005, "mean {mean}");
        assert!((std - 0.2).abs() < 0.005, "std {std}");
        // Scaled by ε = 0.5: half the deviation.
        let samples: std::vec::Vec<f32> = (0..20_000)
            .map(|_| {
                let mut a = [0.0];
                noise.perturb(0.5, &mut rng, &mut a);
                a[0]
            })
            .collect();
        let (_, std) = moments(&samples);
        assert!((std - 0.1).abs() < 0.003, "std {std}");
    }

    /// The stationary deviation of the discretised OU process is
    /// `σ·√(dt / (1 − (1 − θdt)²))`; its lag-1 correlation is `1 − θ·dt`.
    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn ornstein_uhlenbeck_is_zero_mean_correlated_and_resets() {
        // σ small enough that clipping at ±1 (over 5 deviations) never bites.
        let (theta, sigma, dt) = (0.15f32, 0.1f32, 1.0f32);
        let cfg = Exploration {
            noise: NoiseProcess::OrnsteinUhlenbeck {
                theta,
                std_dev: sigma,
                dt,
            },
            ..Exploration::gaussian(0.0)
        };
        let mut noise = Noise::new(cfg, 2).unwrap();
        let mut rng = Rng::new(9);
        let mut xs = std::vec::Vec::new();
        for _ in 0..100_000 {
            let mut a = [0.0, 0.0];
            noise.perturb(1.0, &mut rng, &mut a);
            xs.push(a[0]);
        }
        let (mean, std) = moments(&xs[1000..]);
        let decay = 1.0 - f64::from(theta * dt);
        let want = f64::from(sigma) * (f64::from(dt) / (1.0 - decay * decay)).sqrt();
        assert!(mean.abs() < 0.05, "mean {mean}");
        assert!((std - want).abs() < 0.03 * want, "std {std} want {want}");
        let lag1 = xs[1000..]
            .windows(2)
            .map(|w| f64::from(w[0]) * f64::from(w[1]))
            .sum::<f64>()
            / (xs.len() - 1001) as f64
            / (std * std);
        assert!((lag1 - decay).abs() < 0.02, "lag-1 correlation {lag1}");
        noise.reset();
        assert_eq!(noise.ou, [0.0; MAX_ACTION_DIM]);
    }

    /// With the seed's gate, the fraction of perturbed actions is ε.
    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn gate_perturbs_with_probability_epsilon() {
        let cfg = Exploration {
            epsilon_use: EpsilonUse::Gate,
            ..Exploration::gaussian(0.3)
        };
        let mut noise = Noise::new(cfg, 1).unwrap();
        let mut rng = Rng::new(11);
        let perturbed = (0..10_000)
            .filter(|_| {
                let mut a = [0.25];
                noise.perturb(0.3, &mut rng, &mut a);
                a[0] != 0.25
            })
            .count();
        assert!((2800..3200).contains(&perturbed), "{perturbed}");
    }

    #[test]
    fn clipping_and_validation() {
        let mut noise = Noise::new(Exploration::gaussian(100.0), 1).unwrap();
        let mut rng = Rng::new(1);
        for _ in 0..100 {
            let mut a = [0.9];
            noise.perturb(1.0, &mut rng, &mut a);
            assert!((-1.0..=1.0).contains(&a[0]));
        }
        assert!(Exploration::gaussian(-0.1).validate().is_err());
        assert!(Exploration::gaussian(f32::NAN).validate().is_err());
        let bad_eps = Exploration {
            epsilon: Schedule::Constant(1.5),
            ..Exploration::gaussian(0.1)
        };
        assert!(bad_eps.validate().is_err());
        let bad_dt = Exploration {
            noise: NoiseProcess::OrnsteinUhlenbeck {
                theta: 0.15,
                std_dev: 0.2,
                dt: 0.0,
            },
            ..Exploration::gaussian(0.1)
        };
        assert!(bad_dt.validate().is_err());
        assert!(Noise::new(Exploration::gaussian(0.1), 0).is_err());
    }
}
