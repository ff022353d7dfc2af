//! `rlcore-harness random`: the random agent's returns on an environment.

use clap::Args;
use indicatif::ProgressBar;

use crate::experiments::agents::AgentConfig;
use crate::experiments::run::{run, RunSpec};
use crate::experiments::{mean, std_dev, Budget};

/// Arguments of `random`.
#[derive(Args, Debug, Clone)]
pub struct RandomArgs {
    /// Gymnasium id.
    #[arg(long)]
    pub env: String,
    /// Episodes.
    #[arg(long, default_value_t = 100)]
    pub episodes: usize,
    /// Seed of the agent and of the environment's resets.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Runs `random`; returns the process exit status.
pub fn main(args: &RandomArgs) -> i32 {
    let spec = RunSpec {
        env: args.env.clone(),
        agent: AgentConfig::Random,
        seed: args.seed,
        budget: Budget::Episodes(args.episodes),
        eval_episodes: 0,
        solve: None,
        periodic: None,
        checkpoint: None,
    };
    match run(&spec, &ProgressBar::hidden()) {
        Ok(r) => {
            let rewards: Vec<f64> = r.episodes.iter().map(|e| e.reward).collect();
            println!(
                "random agent on {}: {:.2} ± {:.2} over {} episodes (min {:.1}, max {:.1}), {} steps",
                args.env,
                mean(&rewards),
                std_dev(&rewards),
                rewards.len(),
                rewards.iter().cloned().fold(f64::INFINITY, f64::min),
                rewards.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
                r.env_steps
            );
            0
        }
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}
