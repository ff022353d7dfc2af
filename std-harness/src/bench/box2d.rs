//! Steps per second of the Box2D ports, single thread, against the figures
//! Gymnasium reached on this machine (issue 7: LunarLander 17k-33k,
//! BipedalWalker 5.5k steps/s).
//!
//! Actions are uniform random (as `action_space.sample()` would give), the
//! episode is reset when it ends, and resets are timed with the steps: the
//! figure is what an agent's rollout loop sees.

use std::time::Instant;

use crate::envs::bipedal_walker::BipedalWalker;
use crate::envs::lunar_lander::{LunarLander, LunarLanderConfig};
use crate::envs::{Action, Env, RandomSource};

/// One measured environment.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// Gymnasium id.
    pub env: &'static str,
    /// Steps taken.
    pub steps: usize,
    /// Episodes started (resets).
    pub episodes: usize,
    /// Wall-clock seconds for all steps and resets.
    pub seconds: f64,
    /// Gymnasium's steps per second on this machine, lowest and highest
    /// (the figures of issue 7).
    pub gymnasium: (f64, f64),
}

impl Measurement {
    /// Steps per second.
    pub fn steps_per_second(&self) -> f64 {
        self.steps as f64 / self.seconds.max(f64::MIN_POSITIVE)
    }

    /// Speed-up over the lower and upper Gymnasium figure.
    pub fn speedup(&self) -> (f64, f64) {
        let s = self.steps_per_second();
        (s / self.gymnasium.0, s / self.gymnasium.1)
    }
}

/// splitmix64: a fast source for the actions and the environments' draws;
/// the benchmark measures physics, not the generator.
struct SplitMix(u64);

impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

impl RandomSource for SplitMix {
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.next_f64()
    }

    fn integers(&mut self, low: i64, high: i64) -> i64 {
        let span = (high - low).max(1) as f64;
        low + ((span * self.next_f64()) as i64).min(high - low - 1).max(0)
    }
}

fn measure(
    env: &mut dyn Env,
    name: &'static str,
    steps: usize,
    gymnasium: (f64, f64),
    seed: u64,
) -> Measurement {
    let mut rng = SplitMix(seed);
    let mut actions = SplitMix(seed ^ 0xA5A5_A5A5);
    let mut obs = vec![0.0; env.observation_space().dim()];
    let discrete = match env.action_space() {
        crate::envs::Space::Discrete { n } => Some(n),
        crate::envs::Space::Box { .. } => None,
    };
    let dims = env.action_space().dim();
    let mut continuous = vec![0.0f32; dims];
    let start = Instant::now();
    env.reset(&mut rng, &mut obs);
    let mut episodes = 1;
    for _ in 0..steps {
        let r = match discrete {
            Some(n) => {
                let a = ((actions.next_f64() * n as f64) as usize).min(n - 1);
                env.step(Action::Discrete(a), &mut rng, &mut obs)
            }
            None => {
                for a in continuous.iter_mut() {
                    *a = (actions.next_f64() * 2.0 - 1.0) as f32;
                }
                env.step(Action::Continuous(&continuous), &mut rng, &mut obs)
            }
        };
        if r.terminated || r.truncated {
            env.reset(&mut rng, &mut obs);
            episodes += 1;
        }
    }
    Measurement {
        env: name,
        steps,
        episodes,
        seconds: start.elapsed().as_secs_f64(),
        gymnasium,
    }
}

/// Measures LunarLander-v3, LunarLanderContinuous-v3 and BipedalWalker-v3
/// for `steps` steps each.
pub fn run(steps: usize) -> Vec<Measurement> {
    let lander = |config| LunarLander::new(config).unwrap_or_else(|e| unreachable!("{e}"));
    vec![
        measure(
            &mut lander(LunarLanderConfig::discrete()),
            "LunarLander-v3",
            steps,
            (17_000.0, 33_000.0),
            1,
        ),
        measure(
            &mut lander(LunarLanderConfig::continuous()),
            "LunarLanderContinuous-v3",
            steps,
            (17_000.0, 33_000.0),
            2,
        ),
        measure(
            &mut BipedalWalker::new(false),
            "BipedalWalker-v3",
            steps,
            (5_500.0, 5_500.0),
            3,
        ),
    ]
}

/// Prints one line per environment.
pub fn print(results: &[Measurement]) {
    println!(
        "{:<26} {:>9} {:>8} {:>12} {:>16} {:>12}",
        "env", "steps", "episodes", "steps/s", "Gymnasium", "speed-up"
    );
    for m in results {
        let (lo, hi) = m.gymnasium;
        let gym = if lo == hi {
            format!("{:.1}k", lo / 1000.0)
        } else {
            format!("{:.0}k-{:.0}k", lo / 1000.0, hi / 1000.0)
        };
        let (su_lo, su_hi) = m.speedup();
        let speedup = if lo == hi {
            format!("{su_lo:.1}x")
        } else {
            format!("{su_hi:.1}x-{su_lo:.1}x")
        };
        println!(
            "{:<26} {:>9} {:>8} {:>12.0} {:>16} {:>12}",
            m.env,
            m.steps,
            m.episodes,
            m.steps_per_second(),
            gym,
            speedup
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_every_step() {
        let results = run(50);
        assert_eq!(results.len(), 3);
        for m in &results {
            assert_eq!(m.steps, 50);
            assert!(m.episodes >= 1 && m.seconds > 0.0, "{m:?}");
        }
    }
}
