//! Training and evaluation runs: the episode loop, what a run records, and
//! where it writes it.
//!
//! A run is one agent on one environment from one seed. The environment's
//! generator is numpy's, seeded once as Gymnasium's `reset(seed=seed)` is and
//! then carried across episodes; the agent is seeded from the same number.

pub mod agents;
pub mod checkpoint;
pub mod history;
pub mod output;
pub mod presets;
pub mod report;
pub mod run;
mod training;

use rlcore::Error;
use serde::{Deserialize, Serialize};

use crate::envs::Env;
use crate::learners::{ActionBuf, Learner};
use crate::np_random::NumpyGenerator;
use history::History;
pub use training::{train, train_lockstep};

/// How long a run trains.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Budget {
    /// This many whole episodes.
    Episodes(usize),
    /// Episodes until this many environment steps have been taken (the last
    /// episode is cut, without a flag, when the budget runs out).
    Steps(u64),
}

/// One training episode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Index from 0.
    pub episode: usize,
    /// Undiscounted return.
    pub reward: f64,
    /// Environment steps.
    pub steps: u32,
    /// Mean training loss over the episode's updates, if any ran.
    pub loss: Option<f64>,
    /// Wall time since the start of the run, in seconds, at the episode's end.
    pub wall_s: f64,
}

/// Stop training as soon as a greedy evaluation reaches a threshold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveCheck {
    /// Evaluate after the episode that crosses each multiple of this many
    /// environment steps.
    pub every_steps: u64,
    /// Greedy episodes per evaluation.
    pub episodes: usize,
    /// Mean return that counts as solved.
    pub threshold: f64,
    /// Seed of the evaluation resets (the same episodes every time).
    pub seed: u64,
}

/// When a [`SolveCheck`] first passed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Solved {
    /// Environment steps of training by then.
    pub steps: u64,
    /// Wall time since the start of training, evaluations included, in s.
    pub wall_s: f64,
    /// The evaluation's mean return.
    pub mean_return: f64,
}

/// Greedy evaluations at fixed intervals of training, keeping the policy
/// of the best one (as RL-Zoo's `EvalCallback` keeps `best_model`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Periodic {
    /// Evaluate after the episode that crosses each multiple of this many
    /// environment steps, and once more after the last episode.
    pub every_steps: u64,
    /// Greedy episodes per evaluation.
    pub episodes: usize,
    /// Seed of the evaluation resets (the same episodes every time).
    pub seed: u64,
}

/// One periodic evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalRecord {
    /// Environment steps of training by then.
    pub steps: u64,
    /// Training episodes by then.
    pub episodes: usize,
    /// Wall time since the start of training, evaluations included, in s.
    pub wall_s: f64,
    /// Mean greedy return.
    pub mean: f64,
    /// Sample standard deviation of the returns.
    pub std: f64,
    /// Lowest return.
    pub min: f64,
}

/// The evaluations made while training, each on a new environment.
pub struct Checks<'e> {
    /// Makes the environment of one evaluation: not the training one, whose
    /// episodes they would otherwise interrupt, and a new one each time,
    /// because an environment can carry state from one episode to the
    /// next (the BipedalWalker port keeps Gymnasium's one `b2World`, whose
    /// broad phase reuses proxies): each evaluation then depends only on
    /// the agent and its seed, as `eval --seed` reproduces it.
    #[allow(clippy::type_complexity)]
    pub make_env: &'e dyn Fn() -> Result<Box<dyn Env>, String>,
    /// Stop at the first evaluation that reaches a threshold.
    pub solve: Option<SolveCheck>,
    /// Evaluate at intervals and keep the best policy.
    pub periodic: Option<Periodic>,
}

/// What [`train`] did.
#[derive(Clone, Debug, Default)]
pub struct Training {
    /// Training episodes.
    pub episodes: Vec<EpisodeRecord>,
    /// When the solve check passed, if it did.
    pub solved: Option<Solved>,
    /// The periodic evaluations, in order.
    pub evaluations: Vec<EvalRecord>,
    /// Index in `evaluations` of the best (the highest mean; the first of
    /// equals).
    pub best: Option<usize>,
    /// The agent saved at the best evaluation (the format of `agent.rlc`),
    /// for learners that can be saved.
    pub best_saved: Option<Vec<u8>>,
    /// CPU time of training in seconds (evaluations included), where the
    /// platform reports it; a resumed run adds the time before.
    pub cpu_s: Option<f64>,
}

/// Saving the run part-way, and continuing a saved one.
#[derive(Default)]
pub struct Persist<'p> {
    /// Continue from this checkpoint (its agent already restored into the
    /// learner).
    pub resume: Option<checkpoint::Saved>,
    /// Save a checkpoint after the first episode to end at or past each
    /// multiple of `every_steps` environment steps, and at the end of
    /// training if its last episode ended by itself (not cut by a step
    /// budget), through the callback.
    pub every_steps: Option<u64>,
    /// Receives each checkpoint.
    #[allow(clippy::type_complexity)]
    pub save: Option<&'p mut dyn FnMut(&checkpoint::Saved) -> Result<(), String>>,
}

/// Returns of `episodes` greedy episodes (no exploration, no learning),
/// resetting from `env_seed`.
pub fn evaluate(
    env: &mut dyn Env,
    learner: &mut dyn Learner,
    env_seed: u64,
    episodes: usize,
) -> Result<Vec<f64>, Error> {
    let mut rng = NumpyGenerator::new(env_seed);
    let mut loop_state = Episodes::new(env);
    (0..episodes)
        .map(|_| {
            loop_state
                .run_greedy(env, learner, &mut rng)
                .map(|(reward, _)| reward)
        })
        .collect()
}

/// The buffers of the episode loop, allocated once per run.
struct Episodes {
    obs64: Vec<f64>,
    next64: Vec<f64>,
    obs: Vec<f32>,
    next: Vec<f32>,
    action: ActionBuf,
}

impl Episodes {
    fn new(env: &dyn Env) -> Self {
        let dim = env.observation_space().dim();
        Self {
            obs64: vec![0.0; dim],
            next64: vec![0.0; dim],
            obs: vec![0.0; dim],
            next: vec![0.0; dim],
            action: ActionBuf::for_space(&env.action_space()),
        }
    }

    fn run_greedy(
        &mut self,
        env: &mut dyn Env,
        learner: &mut dyn Learner,
        rng: &mut NumpyGenerator,
    ) -> Result<(f64, u32), Error> {
        let (reward, steps, _, _) = self.run(env, learner, rng, false, None, None)?;
        Ok((reward, steps))
    }

    /// One episode; learns when `learn`, and records its actions in
    /// `history` if given. Returns the return, the steps, the mean loss of
    /// the updates made, and whether `step_limit` cut the episode (it
    /// neither terminated nor was truncated).
    fn run(
        &mut self,
        env: &mut dyn Env,
        learner: &mut dyn Learner,
        rng: &mut NumpyGenerator,
        learn: bool,
        step_limit: Option<u64>,
        mut history: Option<&mut History>,
    ) -> Result<(f64, u32, Option<f64>, bool), Error> {
        env.reset(rng, &mut self.obs64);
        to_f32(&self.obs64, &mut self.obs);
        let (mut total, mut steps) = (0.0, 0u32);
        let (mut loss_sum, mut losses) = (0.0, 0u32);
        loop {
            learner.act(&self.obs, learn, &mut self.action)?;
            if let Some(h) = history.as_deref_mut() {
                h.push(&self.action);
            }
            let r = env.step(self.action.as_env_action(), rng, &mut self.next64);
            to_f32(&self.next64, &mut self.next);
            total += r.reward;
            steps += 1;
            if learn {
                learner.observe(
                    &self.obs,
                    &self.action,
                    r.reward as f32,
                    &self.next,
                    r.terminated,
                    r.truncated,
                )?;
                if let Some(loss) = learner.train_when_due()? {
                    loss_sum += f64::from(loss);
                    losses += 1;
                }
            }
            std::mem::swap(&mut self.obs, &mut self.next);
            let ended = r.terminated || r.truncated;
            let out_of_budget = step_limit.is_some_and(|limit| u64::from(steps) >= limit);
            if ended || out_of_budget {
                let loss = (losses > 0).then(|| loss_sum / f64::from(losses));
                return Ok((total, steps, loss, !ended));
            }
        }
    }
}

fn to_f32(src: &[f64], dst: &mut [f32]) {
    for (d, &s) in dst.iter_mut().zip(src) {
        *d = s as f32;
    }
}

/// CPU time of the calling thread in seconds (Linux's
/// `/proc/thread-self/schedstat`), if readable. Unlike wall time it does
/// not count the time the thread waits for a core that other jobs hold.
pub fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

/// Mean of `values[range]` (NaN when empty).
pub fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// Sample standard deviation (0 for fewer than two values).
pub fn std_dev(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return 0.0;
    }
    let m = mean(values);
    (values.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (values.len() - 1) as f64).sqrt()
}

/// The seed project's `window_avg`: the mean of the last `window` values at
/// each index (fewer at the start).
pub fn window_avg(values: &[f64], window: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(values.len());
    let mut sum = 0.0;
    for (i, &v) in values.iter().enumerate() {
        sum += v;
        if i >= window {
            sum -= values[i - window];
        }
        out.push(sum / (i + 1).min(window) as f64);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_average_and_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(window_avg(&v, 2), vec![1.0, 1.5, 2.5, 3.5]);
        assert_eq!(mean(&v), 2.5);
        assert!((std_dev(&v) - 1.290_994_448_7).abs() < 1e-9);
        assert_eq!(std_dev(&[5.0]), 0.0);
    }
}
