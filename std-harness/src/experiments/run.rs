//! One run from a configuration: build the agent in its own memory, train,
//! evaluate, and hand back what happened.

use indicatif::ProgressBar;
use rlcore::agents::dqn::Dqn;

use super::presets::AgentConfig;
use super::{evaluate, train, Budget, EpisodeRecord, SolveCheck, Solved};
use crate::envs::{make, Space};
use crate::learners::{Learner, RandomLearner};

/// What to run.
#[derive(Clone, Debug)]
pub struct RunSpec {
    /// Gymnasium id.
    pub env: String,
    /// The agent and its configuration.
    pub agent: AgentConfig,
    /// The seed of the agent and of the environment's resets.
    pub seed: u64,
    /// Training budget.
    pub budget: Budget,
    /// Greedy evaluation episodes after training.
    pub eval_episodes: usize,
    /// Stop early once greedy evaluations reach a threshold.
    pub solve: Option<SolveCheck>,
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Training episodes.
    pub episodes: Vec<EpisodeRecord>,
    /// Greedy evaluation returns (evaluation resets from `seed + 10_000`,
    /// so its initial states differ from training's).
    pub eval: Vec<f64>,
    /// Wall time of training alone, in seconds.
    pub train_wall_s: f64,
    /// Environment steps taken in training.
    pub env_steps: u64,
    /// The saved agent, when the agent can be saved.
    pub saved_agent: Option<Vec<u8>>,
    /// When the solve check passed, if it did.
    pub solved: Option<Solved>,
}

/// Seed offset of the evaluation episodes' resets.
pub const EVAL_SEED_OFFSET: u64 = 10_000;

/// Runs `spec`, advancing `progress` by the budget's unit.
pub fn run(spec: &RunSpec, progress: &ProgressBar) -> Result<RunResult, String> {
    let mut env = make(&spec.env).map_err(|e| e.to_string())?;
    let mut eval_env = make(&spec.env).map_err(|e| e.to_string())?;
    let mut finish =
        |learner: &mut dyn Learner, env: &mut dyn crate::envs::Env| -> Result<RunResult, String> {
            let solve = spec
                .solve
                .map(|check| (check, &mut *eval_env as &mut dyn crate::envs::Env));
            let (episodes, solved) = train(env, learner, spec.seed, spec.budget, progress, solve)
                .map_err(|e| format!("training failed: {e}"))?;
            let eval = evaluate(
                &mut *eval_env,
                learner,
                spec.seed + EVAL_SEED_OFFSET,
                spec.eval_episodes,
            )
            .map_err(|e| format!("evaluation failed: {e}"))?;
            Ok(RunResult {
                train_wall_s: episodes.last().map_or(0.0, |e| e.wall_s),
                env_steps: episodes.iter().map(|e| u64::from(e.steps)).sum(),
                episodes,
                eval,
                saved_agent: None,
                solved,
            })
        };
    match &spec.agent {
        AgentConfig::Dqn(cfg) => {
            check_discrete(
                &env.action_space(),
                cfg.actions(),
                env.observation_space().dim(),
                cfg.obs_dim(),
            )?;
            let mut mem = vec![0.0f32; Dqn::mem_len(cfg)];
            let mut agent = Dqn::new(*cfg, &mut mem, spec.seed)
                .map_err(|e| format!("invalid DQN configuration: {e}"))?;
            finish(&mut agent, &mut *env)
        }
        AgentConfig::Random => {
            let mut agent = RandomLearner::new(env.action_space(), spec.seed);
            finish(&mut agent, &mut *env)
        }
    }
}

fn check_discrete(
    space: &Space,
    actions: usize,
    env_obs: usize,
    agent_obs: usize,
) -> Result<(), String> {
    match space {
        Space::Discrete { n } if *n == actions && env_obs == agent_obs => Ok(()),
        Space::Discrete { n } => Err(format!(
            "the agent expects {agent_obs} observations and {actions} actions; the environment has {env_obs} and {n}"
        )),
        Space::Box { .. } => Err("this agent needs a discrete action space".into()),
    }
}
