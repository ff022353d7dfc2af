//! `rlcore-harness eval`: a saved agent's greedy returns on an environment.

use std::path::PathBuf;

use clap::Args;

use crate::envs::make;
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
    let bytes = std::fs::read(&args.agent_file)
        .map_err(|e| format!("{}: {e}", args.agent_file.display()))?;
    let mut env = make(&args.env).map_err(|e| e.to_string())?;
    let mut policy = PolicyLearner::load(&bytes, env.action_space())
        .map_err(|e| format!("{}: {e}", args.agent_file.display()))?;
    let dim = env.observation_space().dim();
    if policy.inputs() != dim {
        return Err(format!(
            "{}: the saved policy takes {} inputs; {} observations have {dim}",
            args.agent_file.display(),
            policy.inputs(),
            args.env
        ));
    }
    let returns =
        evaluate(&mut *env, &mut policy, args.seed, args.episodes).map_err(|e| e.to_string())?;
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
