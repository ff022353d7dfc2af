//! `rlcore-harness reproduce`: the seed project's experiments over several
//! seeds, with a Markdown report.

use std::fs;
use std::path::PathBuf;

use clap::Args;
use indicatif::ProgressBar;

use super::train::progress_bar;
use crate::experiments::output::{self, RunOutput};
use crate::experiments::presets::{self, AgentConfig, Metric, Preset};
use crate::experiments::report::{markdown, Row};
use crate::experiments::run::{run, RunResult, RunSpec};
use crate::experiments::{mean, Budget};

/// Arguments of `reproduce`.
#[derive(Args, Debug, Clone)]
pub struct ReproduceArgs {
    /// Every preset at its full budget (default: `--quick`).
    #[arg(long, conflicts_with = "quick")]
    pub full: bool,
    /// Reduced budgets that finish in minutes (the default).
    #[arg(long)]
    pub quick: bool,
    /// Seeds per preset (default 3 with --quick, 5 with --full).
    #[arg(long)]
    pub seeds: Option<u64>,
    /// Only presets whose name contains this (a comma-separated list: any
    /// of these).
    #[arg(long)]
    pub only: Option<String>,
    /// Where runs and `report.md` go.
    #[arg(long, default_value = "runs/reproduce")]
    pub out: PathBuf,
}

/// `true` if `--only` is absent or names a part of `name`.
fn selected(args: &ReproduceArgs, name: &str) -> bool {
    args.only
        .as_deref()
        .is_none_or(|only| only.split(',').any(|o| !o.is_empty() && name.contains(o)))
}

/// `true` if `--quick` runs `preset`: it has a quick budget, and it does
/// not need Python (a bridged `gym:` environment) unless `--only` names it,
/// so that the README's main command depends on Rust alone.
fn in_quick(args: &ReproduceArgs, preset: &Preset) -> bool {
    preset.quick_budget.is_some() && (args.only.is_some() || !preset.env.starts_with("gym:"))
}

fn score(preset: &Preset, result: &RunResult) -> f64 {
    match preset.metric {
        Metric::TrainingWindow { from, to } => {
            let rewards: Vec<f64> = result.episodes.iter().map(|e| e.reward).collect();
            let to = to.min(rewards.len());
            let from = from.min(to.saturating_sub(1));
            mean(&rewards[from..to])
        }
        Metric::LastEpisodes(n) => {
            let rewards: Vec<f64> = result.episodes.iter().map(|e| e.reward).collect();
            mean(&rewards[rewards.len().saturating_sub(n)..])
        }
        Metric::Evaluation => mean(&result.eval),
        Metric::TimeToSolve => result.solved.map_or(f64::INFINITY, |s| s.wall_s),
    }
}

/// Runs `reproduce`; returns the process exit status.
pub fn main(args: &ReproduceArgs) -> i32 {
    match reproduce(args) {
        Ok(path) => {
            println!("wrote {}", path.display());
            0
        }
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

fn reproduce(args: &ReproduceArgs) -> Result<PathBuf, String> {
    let quick = !args.full;
    let seeds = args.seeds.unwrap_or(if quick { 3 } else { 5 });
    if seeds == 0 {
        return Err("--seeds must be at least 1".into());
    }
    let chosen: Vec<Preset> = presets::all()
        .into_iter()
        .filter(|p| selected(args, p.name))
        .filter(|p| !quick || in_quick(args, p))
        .collect();
    if chosen.is_empty() {
        return Err(format!(
            "no preset matches; known presets: {}",
            presets::names().join(", ")
        ));
    }
    fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let mut rows = Vec::new();
    let mut skipped = Vec::new();
    for preset in chosen {
        // An environment that cannot be made here (a bridged one without
        // Python and Gymnasium) skips its preset, said in the report.
        if let Err(e) = crate::envs::make(preset.env) {
            println!("skipping {}: {e}", preset.name);
            skipped.push(format!("{} ({e})", preset.name));
            continue;
        }
        let budget = match (quick, preset.quick_budget) {
            (true, Some(b)) => b,
            _ => preset.budget,
        };
        let mut row = Row {
            preset: preset.clone(),
            scores: vec![],
            random_scores: vec![],
            wall_s: vec![],
            cpu_s: vec![],
            env_steps: vec![],
            eval_means: vec![],
            run_dirs: vec![],
            quick: quick && preset.quick_budget != Some(preset.budget),
        };
        for seed in 0..seeds {
            let spec = RunSpec {
                env: preset.env.to_string(),
                agent: preset.agent.clone(),
                seed,
                budget,
                eval_episodes: preset.eval_episodes,
                solve: preset.solve,
                periodic: None,
                checkpoint: None,
            };
            let bar = progress_bar(budget, &format!("{} seed {seed}", preset.name));
            let result = run(&spec, &bar)?;
            bar.finish_and_clear();
            let random_budget = Budget::Episodes(result.episodes.len());
            let random = run(
                &RunSpec {
                    agent: AgentConfig::Random,
                    budget: random_budget,
                    solve: None,
                    ..spec.clone()
                },
                &ProgressBar::hidden(),
            )?;
            let s = score(&preset, &result);
            let random_rewards: Vec<f64> = random.episodes.iter().map(|e| e.reward).collect();
            let random_score = match preset.metric {
                Metric::TrainingWindow { .. } | Metric::LastEpisodes(_) => score(&preset, &random),
                // The random agent's "evaluation" is its own returns.
                Metric::Evaluation => mean(&random_rewards),
                Metric::TimeToSolve => f64::INFINITY,
            };
            println!(
                "{} seed {seed}: {s:.1} (random {random_score:.1}), {} episodes, {} steps, {:.3} s{}",
                preset.name,
                result.episodes.len(),
                result.env_steps,
                result.train_wall_s,
                result
                    .train_cpu_s
                    .map_or(String::new(), |c| format!(" (cpu {c:.3} s)"))
            );
            let dir = output::write(
                &args.out,
                &RunOutput {
                    env: preset.env,
                    agent: preset.agent.agent_name(),
                    preset: Some(preset.name),
                    seed,
                    config: format!("{:#?}\n\nbudget {budget:?}\nseed {seed}\n", preset.agent),
                    episodes: &result.episodes,
                    eval: &result.eval,
                    random: Some(&random_rewards),
                    threshold: preset.solve_threshold,
                    saved_agent: result.saved_agent.as_deref(),
                    cost_to_go: result.cost_to_go.as_ref(),
                    evaluations: &result.evaluations,
                    best: result.best.as_ref(),
                },
            )
            .map_err(|e| format!("writing the run: {e}"))?;
            row.scores.push(s);
            row.random_scores.push(random_score);
            row.wall_s.push(result.train_wall_s);
            row.cpu_s.extend(result.train_cpu_s);
            row.env_steps.push(result.env_steps);
            row.eval_means.push(mean(&result.eval));
            row.run_dirs.push(
                dir.file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            );
        }
        rows.push(row);
    }
    let command = format!(
        "rlcore-harness reproduce {}--seeds {seeds}{}",
        if quick { "--quick " } else { "--full " },
        args.only
            .as_ref()
            .map_or(String::new(), |o| format!(" --only {o}"))
    );
    let path = args.out.join("report.md");
    let mut report = markdown(&rows, &command);
    if quick {
        let left_out: Vec<&str> = presets::all()
            .iter()
            .filter(|p| !in_quick(args, p) && selected(args, p.name))
            .map(|p| p.name)
            .collect();
        if !left_out.is_empty() {
            report.push_str(&format!(
                "\nLeft out of `--quick` (their budgets take longer, or they need Python: run `--full`, or name them with `--only`): {}.\n",
                left_out.join(", ")
            ));
        }
    }
    if !skipped.is_empty() {
        report.push_str(&format!(
            "\nSkipped, their environment being unavailable here: {}.\n",
            skipped.join("; ")
        ));
    }
    fs::write(&path, &report).map_err(|e| format!("{}: {e}", path.display()))?;
    print!(
        "{}",
        markdown(&rows, &command)
            .split("\n## Runs")
            .next()
            .unwrap_or_default()
    );
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(only: Option<&str>) -> ReproduceArgs {
        ReproduceArgs {
            full: false,
            quick: false,
            seeds: None,
            only: only.map(str::to_owned),
            out: PathBuf::from("unused"),
        }
    }

    #[test]
    fn only_selects_any_of_a_comma_separated_list() {
        assert!(selected(&args(None), "seed-cartpole-dqn"));
        assert!(selected(&args(Some("cartpole")), "seed-cartpole-dqn"));
        assert!(!selected(&args(Some("pendulum")), "seed-cartpole-dqn"));
        let list = args(Some("sarsa,rltools"));
        assert!(selected(&list, "tiles-mountaincar-sarsa"));
        assert!(selected(&list, "rltools-pendulum-td3"));
        assert!(!selected(&list, "best-lunarlander-dqn"));
        assert!(!selected(&args(Some(",")), "best-lunarlander-dqn"));
    }

    #[test]
    fn quick_runs_bridged_presets_only_when_named() {
        let breakout = presets::all()
            .into_iter()
            .find(|p| p.name == "seed-breakout-ram-dqn")
            .expect("the Breakout preset");
        let cartpole = presets::all()
            .into_iter()
            .find(|p| p.name == "seed-cartpole-dqn")
            .expect("the CartPole preset");
        assert!(!in_quick(&args(None), &breakout));
        assert!(in_quick(&args(Some("breakout")), &breakout));
        assert!(in_quick(&args(None), &cartpole));
    }
}
