//! `rlcore-harness eval`: a saved agent's greedy returns on an environment.

use std::path::PathBuf;

use clap::Args;

use rlcore::agents::sarsa::{Sarsa, SarsaConfig, Traces};
use rlcore::persist::SavedKind;

use crate::envs::{make, Space};
use crate::experiments::{evaluate, mean, std_dev};
use crate::learners::PolicyLearner;

/// Arguments of `eval`.
#[derive(Args, Debug, Clone)]
pub struct EvalArgs {
    /// Saved agent (the C ABI's format; a run directory's `agent.rlc`).
    #[arg(long)]
    pub agent_file: PathBuf,
    /// Gymnasium id.
    #[arg(long)]
    pub env: String,
    /// Episodes.
    #[arg(long, default_value_t = 100)]
    pub episodes: usize,
    /// Seed of the environment's resets.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Runs `eval`; returns the process exit status.
pub fn main(args: &EvalArgs) -> i32 {
    match eval(args) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

fn eval(args: &EvalArgs) -> Result<(), String> {
    let file = args.agent_file.display();
    let bytes = std::fs::read(&args.agent_file).map_err(|e| format!("{file}: {e}"))?;
    let mut env = make(&args.env).map_err(|e| e.to_string())?;
    let dim = env.observation_space().dim();
    let info = rlcore::persist::inspect(&bytes)
        .map_err(|e| format!("{file}: not a loadable agent: {e}"))?;
    let returns = match (info.kind, info.sarsa) {
        (SavedKind::SarsaCheckpoint, Some(shape)) => {
            // A linear agent: rebuild it from the saved features and load
            // its weights (hyperparameters do not matter to act greedily).
            let cfg = SarsaConfig {
                features: shape.features,
                actions: shape.actions,
                lambda: if shape.traces { 0.5 } else { 0.0 },
                traces: match shape.features {
                    rlcore::features::Features::Tiles(_) => Traces::Replacing,
                    _ => Traces::Accumulating,
                },
                ..SarsaConfig::default()
            };
            check_io(
                &env.action_space(),
                shape.actions as usize,
                shape.features.bounds().dims(),
                dim,
                &args.agent_file,
            )?;
            let mut mem = vec![0.0f32; Sarsa::mem_len(&cfg)];
            let mut agent =
                Sarsa::new(cfg, &mut mem, args.seed).map_err(|e| format!("{file}: {e}"))?;
            agent
                .load(&bytes)
                .map_err(|e| format!("{file}: loading the agent: {e}"))?;
            evaluate(&mut *env, &mut agent, args.seed, args.episodes).map_err(|e| e.to_string())?
        }
        _ => {
            let mut policy = PolicyLearner::load(&bytes, env.action_space())
                .map_err(|e| format!("{file}: {e}"))?;
            if policy.inputs() != dim {
                return Err(format!(
                    "{file}: the saved policy takes {} inputs; {} observations have {dim}",
                    policy.inputs(),
                    args.env
                ));
            }
            evaluate(&mut *env, &mut policy, args.seed, args.episodes).map_err(|e| e.to_string())?
        }
    };
    println!(
        "{} on {}: {:.2} ± {:.2} over {} episodes (min {:.1}, max {:.1})",
        args.agent_file.display(),
        args.env,
        mean(&returns),
        std_dev(&returns),
        returns.len(),
        returns.iter().copied().fold(f64::INFINITY, f64::min),
        returns.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    Ok(())
}

fn check_io(
    space: &Space,
    actions: usize,
    agent_obs: usize,
    env_obs: usize,
    file: &std::path::Path,
) -> Result<(), String> {
    match space {
        Space::Discrete { n } if *n == actions && agent_obs == env_obs => Ok(()),
        _ => Err(format!(
            "{}: the saved agent has {agent_obs} inputs and {actions} actions; the environment has {env_obs} observations and {space:?}",
            file.display()
        )),
    }
}
