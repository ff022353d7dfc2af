//! `rlcore-harness train`: one agent on one environment, written to its
//! run directory.

use std::path::PathBuf;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::experiments::agents::AgentConfig;
use crate::experiments::checkpoint;
use crate::experiments::output::{self, RunOutput};
use crate::experiments::presets;
use crate::experiments::run::{run, CheckpointSpec, RunSpec, PERIODIC_SEED_OFFSET};
use crate::experiments::{mean, std_dev, Budget, Periodic};

/// Arguments of `train`.
#[derive(Args, Debug, Clone)]
pub struct TrainArgs {
    /// Agent: `dqn`, `ddpg`, `td3`, `sac`, `ppo` or `random`, with default
    /// sizes for the environment (ignored with --preset, which names its own;
    /// SARSA runs through its presets).
    #[arg(long)]
    pub agent: Option<String>,
    /// Gymnasium id (defaults to the preset's).
    #[arg(long)]
    pub env: Option<String>,
    /// A named preset (see `rlcore-harness presets`).
    #[arg(long)]
    pub preset: Option<String>,
    /// Seed of the agent and of the environment's resets.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Train for this many episodes.
    #[arg(long, conflicts_with = "steps")]
    pub episodes: Option<usize>,
    /// Train for this many environment steps.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Greedy evaluation episodes after training.
    #[arg(long)]
    pub eval_episodes: Option<usize>,
    /// Root directory of run directories.
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// Skip the random agent's baseline run (used in the reward plot).
    #[arg(long)]
    pub no_baseline: bool,
    /// Evaluate the greedy agent every this many environment steps of
    /// training (and after the last episode), writing `evals.csv` and
    /// `evals.png`, and keep the agent of the best evaluation as
    /// `best.rlc`, itself scored on the final evaluation's episodes.
    /// Training takes the same steps as without it; its reported times
    /// then include the evaluations. A preset that keeps its best agent
    /// (best-bipedalwalker-td3) does this by default, at its own interval.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub eval_every: Option<u64>,
    /// Greedy episodes in each periodic evaluation (`--eval-every`); their
    /// resets come from the seed + 20,000, not the final evaluation's
    /// seed + 10,000.
    #[arg(long, default_value_t = 10, requires = "eval_every",
          value_parser = clap::value_parser!(u64).range(1..))]
    pub eval_every_episodes: u64,
    /// Save the whole run (the agent with its replay, optimizer and
    /// generator state, and the episode loop's) to `<run dir>/checkpoint/`
    /// every this many environment steps, at the end of the episode that
    /// reaches them, and at the end of training.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub checkpoint_every: Option<u64>,
    /// Continue the run from its checkpoint (`<run dir>/checkpoint/`), to
    /// this command's budget: give the same agent, environment, seed and
    /// evaluation options as the run that wrote it. The result is the one
    /// the run would have reached without stopping.
    #[arg(long)]
    pub resume: bool,
}

/// The progress bar of a run.
pub fn progress_bar(budget: Budget, label: &str) -> ProgressBar {
    let (len, unit) = match budget {
        Budget::Episodes(n) => (n as u64, "episodes"),
        Budget::Steps(n) => (n, "steps"),
    };
    let bar = ProgressBar::new(len);
    let template = format!("{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit} ({{elapsed}})");
    if let Ok(style) = ProgressStyle::with_template(&template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(label.to_string());
    bar
}

/// Runs `train`; returns the process exit status.
pub fn main(args: &TrainArgs) -> i32 {
    match train(args) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

fn train(args: &TrainArgs) -> Result<(), String> {
    let (env, agent, budget, eval_episodes, threshold, preset_name, solve, periodic) =
        match &args.preset {
            Some(name) => {
                let p = presets::find(name).ok_or_else(|| {
                    format!(
                        "unknown preset `{name}`; known presets: {}",
                        presets::names().join(", ")
                    )
                })?;
                if let Some(env) = &args.env {
                    if env != p.env {
                        return Err(format!("preset `{name}` is for {}, not {env}", p.env));
                    }
                }
                let periodic = p.periodic(args.seed);
                (
                    p.env.to_string(),
                    p.agent,
                    p.budget,
                    p.eval_episodes,
                    p.solve_threshold,
                    Some(p.name),
                    p.solve,
                    periodic,
                )
            }
            None => {
                let env = args.env.clone().ok_or("give --env (or --preset)")?;
                let agent = args.agent.as_deref().ok_or("give --agent (or --preset)")?;
                (
                    env.clone(),
                    AgentConfig::default_for(agent, &env)?,
                    Budget::Episodes(200),
                    20,
                    None,
                    None,
                    None,
                    None,
                )
            }
        };
    let budget = match (args.episodes, args.steps) {
        (Some(n), _) => Budget::Episodes(n),
        (_, Some(n)) => Budget::Steps(n),
        _ => budget,
    };
    let spec = RunSpec {
        env: env.clone(),
        agent: agent.clone(),
        seed: args.seed,
        budget,
        eval_episodes: args.eval_episodes.unwrap_or(eval_episodes),
        solve,
        // `--eval-every` replaces the preset's periodic evaluations.
        periodic: args
            .eval_every
            .map(|every_steps| Periodic {
                every_steps,
                episodes: args.eval_every_episodes as usize,
                seed: args.seed + PERIODIC_SEED_OFFSET,
            })
            .or(periodic),
        checkpoint: (args.checkpoint_every.is_some() || args.resume).then(|| CheckpointSpec {
            dir: checkpoint::dir(&args.out.join(output::run_name(
                &env,
                agent.agent_name(),
                preset_name,
                args.seed,
            ))),
            every_steps: args.checkpoint_every,
            resume: args.resume,
        }),
    };
    println!(
        "train {} on {env}, seed {}, {budget:?}\nconfig: {agent:#?}",
        agent.agent_name(),
        args.seed
    );
    let bar = progress_bar(budget, agent.agent_name());
    let result = run(&spec, &bar)?;
    bar.finish();
    let episodes: Vec<usize> = vec![result.episodes.len()];
    let random = if args.no_baseline || matches!(agent, AgentConfig::Random) {
        None
    } else {
        let random_spec = RunSpec {
            agent: AgentConfig::Random,
            budget: Budget::Episodes(episodes[0]),
            eval_episodes: 0,
            solve: None,
            periodic: None,
            checkpoint: None,
            ..spec.clone()
        };
        let r = run(&random_spec, &ProgressBar::hidden())?;
        Some(r.episodes.iter().map(|e| e.reward).collect::<Vec<f64>>())
    };
    let config = format!("{agent:#?}\n\nbudget {budget:?}\nseed {}\n", args.seed);
    let dir = output::write(
        &args.out,
        &RunOutput {
            env: &env,
            agent: agent.agent_name(),
            preset: preset_name,
            seed: args.seed,
            config,
            episodes: &result.episodes,
            eval: &result.eval,
            random: random.as_deref(),
            threshold,
            saved_agent: result.saved_agent.as_deref(),
            cost_to_go: result.cost_to_go.as_ref(),
            evaluations: &result.evaluations,
            best: result.best.as_ref(),
        },
    )
    .map_err(|e| format!("writing the run: {e}"))?;
    if let Some((episodes, steps)) = result.resumed_from {
        println!("resumed from the checkpoint after {episodes} episodes, {steps} steps");
    }
    let rewards: Vec<f64> = result.episodes.iter().map(|e| e.reward).collect();
    println!(
        "{} episodes, {} steps in {:.3} s{} ({:.0} steps/s); mean training reward {:.1}; last 100 {:.1}",
        result.episodes.len(),
        result.env_steps,
        result.train_wall_s,
        result
            .train_cpu_s
            .map_or(String::new(), |c| format!(", cpu {c:.3} s")),
        result.env_steps as f64 / result.train_wall_s.max(1e-9),
        mean(&rewards),
        mean(&rewards[rewards.len().saturating_sub(100)..]),
    );
    if !result.eval.is_empty() {
        println!(
            "greedy evaluation over {} episodes: {:.1} ± {:.1}",
            result.eval.len(),
            mean(&result.eval),
            std_dev(&result.eval)
        );
    }
    if let Some(e) = result.evaluations.last() {
        println!(
            "{} periodic evaluations of {} episodes; the last, after {} steps: {:.1} ± {:.1}",
            result.evaluations.len(),
            args.eval_every_episodes,
            e.steps,
            e.mean,
            e.std
        );
    }
    if let Some(best) = &result.best {
        let e = &result.evaluations[best.index];
        println!(
            "best periodic evaluation after {} steps: {:.1} ± {:.1}; that agent (best.rlc) over the final {} episodes: {:.1} ± {:.1}",
            e.steps,
            e.mean,
            e.std,
            best.eval.len(),
            mean(&best.eval),
            std_dev(&best.eval)
        );
    }
    if let Some(s) = result.solved {
        println!(
            "solved (greedy mean {:.1}) after {} steps, {:.3} s",
            s.mean_return, s.steps, s.wall_s
        );
    } else if spec.solve.is_some() {
        println!("not solved within the budget");
    }
    if let Some(r) = &random {
        println!(
            "random agent: mean {:.1} over {} episodes",
            mean(r),
            r.len()
        );
    }
    println!("wrote {}", dir.display());
    Ok(())
}
