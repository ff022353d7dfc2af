//! One run from a configuration: build the agent in its own memory, train,
//! evaluate, and hand back what happened.

use indicatif::ProgressBar;
use rlcore::agents::ddpg::Ddpg;
use rlcore::agents::dqn::Dqn;
use rlcore::agents::sac::Sac;
use rlcore::agents::sarsa::Sarsa;
use rlcore::agents::td3::Td3;

use super::presets::AgentConfig;
use super::{evaluate, thread_cpu_seconds, train, Budget, EpisodeRecord, SolveCheck, Solved};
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
    /// Wall time of training alone, in seconds (the episode loop: acting,
    /// environment steps, storing, updates; not the evaluation, the
    /// outputs or the process start).
    pub train_wall_s: f64,
    /// CPU time of the same training, in seconds, where the platform
    /// reports it (Linux): the figure to compare when other jobs share the
    /// cores, which stretch wall time but not this.
    pub train_cpu_s: Option<f64>,
    /// Environment steps taken in training.
    pub env_steps: u64,
    /// The saved agent, when the agent can be saved.
    pub saved_agent: Option<Vec<u8>>,
    /// When the solve check passed, if it did.
    pub solved: Option<Solved>,
    /// MountainCar's cost-to-go `−maxₐ q̂(s, a)` over a grid of (position,
    /// velocity), for agents with action values (the seed's Figure 2b).
    pub cost_to_go: Option<CostToGo>,
}

/// A surface over MountainCar's state space.
#[derive(Clone, Debug)]
pub struct CostToGo {
    /// Position range.
    pub position: (f64, f64),
    /// Velocity range.
    pub velocity: (f64, f64),
    /// `values[j][i]`: velocity row `j`, position column `i`.
    pub values: Vec<Vec<f64>>,
}

/// Grid points per axis of [`CostToGo`].
const COST_TO_GO_GRID: usize = 60;

fn cost_to_go(learner: &mut dyn Learner, actions: usize) -> Option<CostToGo> {
    let (position, velocity) = ((-1.2, 0.6), (-0.07, 0.07));
    let mut q = vec![0.0f32; actions];
    let mut values = Vec::with_capacity(COST_TO_GO_GRID);
    for j in 0..COST_TO_GO_GRID {
        let v = velocity.0 + (velocity.1 - velocity.0) * (j as f64 + 0.5) / COST_TO_GO_GRID as f64;
        let mut row = Vec::with_capacity(COST_TO_GO_GRID);
        for i in 0..COST_TO_GO_GRID {
            let p =
                position.0 + (position.1 - position.0) * (i as f64 + 0.5) / COST_TO_GO_GRID as f64;
            learner.q_values(&[p as f32, v as f32], &mut q)?.ok()?;
            let best = q.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            row.push(-f64::from(best));
        }
        values.push(row);
    }
    Some(CostToGo {
        position,
        velocity,
        values,
    })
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
            let cpu_start = thread_cpu_seconds();
            let (episodes, solved) = train(env, learner, spec.seed, spec.budget, progress, solve)
                .map_err(|e| format!("training failed: {e}"))?;
            let train_cpu_s = thread_cpu_seconds()
                .zip(cpu_start)
                .map(|(end, start)| end - start);
            let eval = evaluate(
                &mut *eval_env,
                learner,
                spec.seed + EVAL_SEED_OFFSET,
                spec.eval_episodes,
            )
            .map_err(|e| format!("evaluation failed: {e}"))?;
            Ok(RunResult {
                train_wall_s: episodes.last().map_or(0.0, |e| e.wall_s),
                train_cpu_s,
                env_steps: episodes.iter().map(|e| u64::from(e.steps)).sum(),
                episodes,
                eval,
                saved_agent: None,
                solved,
                cost_to_go: match (spec.env.as_str(), env.action_space()) {
                    ("MountainCar-v0", Space::Discrete { n }) => cost_to_go(learner, n),
                    _ => None,
                },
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
            let mut result = finish(&mut agent, &mut *env)?;
            result.saved_agent = Some(saved_policy(&cfg.network, agent.params())?);
            Ok(result)
        }
        AgentConfig::Sarsa(cfg) => {
            let obs_dim = cfg.features.bounds().dims();
            check_discrete(
                &env.action_space(),
                cfg.actions as usize,
                env.observation_space().dim(),
                obs_dim,
            )?;
            let mut mem = vec![0.0f32; Sarsa::mem_len(cfg)];
            let mut agent = Sarsa::new(*cfg, &mut mem, spec.seed)
                .map_err(|e| format!("invalid SARSA configuration: {e}"))?;
            let mut result = finish(&mut agent, &mut *env)?;
            let mut bytes = vec![0u8; agent.saved_len().map_err(|e| e.to_string())?];
            let len = agent
                .save(&mut bytes)
                .map_err(|e| format!("saving the agent: {e}"))?;
            bytes.truncate(len);
            result.saved_agent = Some(bytes);
            Ok(result)
        }
        AgentConfig::Ddpg(cfg) => {
            check_continuous(
                &env.action_space(),
                env.observation_space().dim(),
                cfg.actor.inputs(),
                cfg.action_bounds.dim(),
            )?;
            let mut mem = vec![0.0f32; Ddpg::mem_len(cfg)];
            let mut agent = Ddpg::new(*cfg, &mut mem, spec.seed)
                .map_err(|e| format!("invalid DDPG configuration: {e}"))?;
            let mut result = finish(&mut agent, &mut *env)?;
            result.saved_agent = Some(saved_policy(&cfg.actor, agent.actor_params())?);
            Ok(result)
        }
        AgentConfig::Td3(cfg) => {
            check_continuous(
                &env.action_space(),
                env.observation_space().dim(),
                cfg.actor.inputs(),
                cfg.action_bounds.dim(),
            )?;
            let mut mem = vec![0.0f32; Td3::mem_len(cfg)];
            let mut agent = Td3::new(*cfg, &mut mem, spec.seed)
                .map_err(|e| format!("invalid TD3 configuration: {e}"))?;
            let mut result = finish(&mut agent, &mut *env)?;
            result.saved_agent = Some(saved_policy(&cfg.actor, agent.actor_params())?);
            Ok(result)
        }
        AgentConfig::Sac(cfg) => {
            check_continuous(
                &env.action_space(),
                env.observation_space().dim(),
                cfg.actor.inputs(),
                cfg.action_bounds.dim(),
            )?;
            let mut mem = vec![0.0f32; Sac::mem_len(cfg)];
            let mut agent = Sac::new(*cfg, &mut mem, spec.seed)
                .map_err(|e| format!("invalid SAC configuration: {e}"))?;
            let mut result = finish(&mut agent, &mut *env)?;
            result.saved_agent = Some(saved_policy(&cfg.actor, agent.actor_params())?);
            Ok(result)
        }
        AgentConfig::Random => {
            let mut agent = RandomLearner::new(env.action_space(), spec.seed)
                .map_err(|e| format!("random agent for {}: {e}", spec.env))?;
            finish(&mut agent, &mut *env)
        }
    }
}

/// The policy network in the saved format (loadable by `eval`, the C API
/// and the firmware).
fn saved_policy(shape: &rlcore::nn::MlpShape, params: &[f32]) -> Result<Vec<u8>, String> {
    let net = rlcore::nn::MlpRef::new(shape, params).map_err(|e| e.to_string())?;
    let mut bytes = vec![0u8; rlcore::persist::policy_saved_len(shape)];
    let len = rlcore::persist::save_policy(net, &mut bytes)
        .map_err(|e| format!("saving the policy: {e}"))?;
    bytes.truncate(len);
    Ok(bytes)
}

fn check_continuous(
    space: &Space,
    env_obs: usize,
    agent_obs: usize,
    dims: usize,
) -> Result<(), String> {
    match space {
        Space::Box { low, .. } if low.len() == dims && env_obs == agent_obs => Ok(()),
        Space::Box { low, .. } => Err(format!(
            "the agent expects {agent_obs} observations and {dims} action dimensions; the environment has {env_obs} and {}",
            low.len()
        )),
        Space::Discrete { .. } => Err("this agent needs a continuous (box) action space".into()),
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
