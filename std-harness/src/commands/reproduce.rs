//! `rlcore-harness reproduce`: the seed project's experiments over several
//! seeds, with a Markdown report.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::thread;

use clap::Args;
use indicatif::{MultiProgress, ProgressBar};
use serde::{Deserialize, Serialize};

use super::train::progress_bar;
use crate::experiments::agents::AgentConfig;
use crate::experiments::checkpoint;
use crate::experiments::output::{self, RunOutput};
use crate::experiments::presets::{self, Metric, Preset};
use crate::experiments::report::{markdown, Row};
use crate::experiments::run::{run, run_key, CheckpointSpec, RunResult, RunSpec};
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
    /// Save each run's checkpoint (`<run dir>/checkpoint/`) every this many
    /// environment steps, so that `--resume` can continue it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub checkpoint_every: Option<u64>,
    /// Continue an interrupted `reproduce` with the same options: runs that
    /// finished (their `finished.json` matches) are not run again, runs with
    /// a checkpoint continue from it, and the rest start afresh.
    #[arg(long)]
    pub resume: bool,
    /// Runs (seeds of presets) trained at once, one thread each (default:
    /// the machine's cores). Each run's results depend only on its seed, so
    /// the figures are the same for any number; wall times stretch when
    /// runs share the memory system, CPU times are each run's own thread's.
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// A finished run's figures for the report, kept in its directory
/// (`finished.json`) so that `--resume` need not run it again. Floats are
/// kept as their bits: a run that never solves scores +∞, which JSON
/// cannot hold.
#[derive(Serialize, Deserialize, PartialEq, Debug)]
struct Finished {
    /// The run ([`run_key`]) and its budget.
    run: String,
    score: u64,
    random_score: u64,
    wall_s: u64,
    cpu_s: Option<u64>,
    env_steps: u64,
    eval_mean: u64,
}

/// What identifies a run of `reproduce` for `--resume`.
fn finished_key(spec: &RunSpec) -> String {
    format!("{}; budget {:?}", run_key(spec), spec.budget)
}

/// The figures of the finished run in `dir`, if they are of `key`.
fn read_finished(dir: &Path, key: &str) -> Option<Finished> {
    let bytes = fs::read(dir.join("finished.json")).ok()?;
    let finished: Finished = serde_json::from_slice(&bytes).ok()?;
    (finished.run == key).then_some(finished)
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
        Metric::BestEvaluation => mean(result.best.as_ref().map_or(&result.eval, |b| &b.eval)),
        Metric::TimeToSolve => result.solved.map_or(f64::INFINITY, |s| s.wall_s),
    }
}

/// Runs `reproduce`; returns the process exit status.
pub fn main(args: &ReproduceArgs) -> i32 {
    match reproduce(args) {
        Ok((path, _)) => {
            println!("wrote {}", path.display());
            0
        }
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

/// One seed of one preset, as the report needs it.
struct SeedFigures {
    score: f64,
    random_score: f64,
    wall_s: f64,
    cpu_s: Option<f64>,
    env_steps: u64,
    eval_mean: f64,
    /// The run's directory name, under `--out`.
    run_dir: String,
    /// Taken from an earlier run's `finished.json`.
    reused: bool,
}

impl SeedFigures {
    /// The figures a run's `finished.json` keeps, whether this process
    /// wrote it or found it.
    fn new(f: &Finished, run_dir: String, reused: bool) -> Self {
        Self {
            score: f64::from_bits(f.score),
            random_score: f64::from_bits(f.random_score),
            wall_s: f64::from_bits(f.wall_s),
            cpu_s: f.cpu_s.map(f64::from_bits),
            env_steps: f.env_steps,
            eval_mean: f64::from_bits(f.eval_mean),
            run_dir,
            reused,
        }
    }
}

/// Runs `work(0)`, `work(1)`, … `work(count - 1)` on up to `workers`
/// threads, taking the jobs in order; returns their results in order, or
/// the error of the first job (in job order) that failed. Once a job has
/// failed no new job starts, but the running ones finish. Jobs share
/// nothing but their output directory, and every run's bits depend only
/// on its seed, so the results are those of running them one by one.
fn in_parallel<T: Send>(
    count: usize,
    workers: usize,
    work: impl Fn(usize) -> Result<T, String> + Sync,
) -> Result<Vec<T>, String> {
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let slots: Vec<Mutex<Option<Result<T, String>>>> =
        (0..count).map(|_| Mutex::new(None)).collect();
    thread::scope(|scope| {
        for _ in 0..workers.clamp(1, count.max(1)) {
            scope.spawn(|| {
                while !failed.load(Ordering::SeqCst) {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= count {
                        break;
                    }
                    let result = work(i);
                    if result.is_err() {
                        failed.store(true, Ordering::SeqCst);
                    }
                    *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(result);
                }
            });
        }
    });
    // Jobs start in order, so every job before the first failure ran.
    let mut out = Vec::with_capacity(count);
    for slot in slots {
        match slot.into_inner().unwrap_or_else(|e| e.into_inner()) {
            Some(Ok(t)) => out.push(t),
            Some(Err(e)) => return Err(e),
            None => return Err("a run was not started: an earlier one failed".into()),
        }
    }
    Ok(out)
}

/// Trains (or, with `--resume`, takes from `finished.json`) seed `seed` of
/// `preset` at `budget`, with its random-agent baseline, and writes its
/// run directory.
fn run_seed(
    args: &ReproduceArgs,
    preset: &Preset,
    budget: Budget,
    seed: u64,
    bars: &MultiProgress,
) -> Result<SeedFigures, String> {
    // Above the bars on a terminal; still printed when they are hidden
    // (output to a file or a pipe), where `MultiProgress::println` is not.
    let say = |line: String| bars.suspend(|| println!("{line}"));
    let name = output::run_name(
        preset.env,
        preset.agent.agent_name(),
        Some(preset.name),
        seed,
    );
    let run_dir = args.out.join(&name);
    let checkpoint_dir = checkpoint::dir(&run_dir);
    let mut spec = RunSpec {
        env: preset.env.to_string(),
        agent: preset.agent.clone(),
        seed,
        budget,
        eval_episodes: preset.eval_episodes,
        solve: preset.solve,
        periodic: preset.periodic(seed),
        checkpoint: None,
    };
    let key = finished_key(&spec);
    if let Some(f) = read_finished(&run_dir, &key).filter(|_| args.resume) {
        say(format!(
            "{} seed {seed}: finished before, {:.1} (random {:.1})",
            preset.name,
            f64::from_bits(f.score),
            f64::from_bits(f.random_score)
        ));
        return Ok(SeedFigures::new(&f, name, true));
    }
    if args.checkpoint_every.is_some() || args.resume {
        spec.checkpoint = Some(CheckpointSpec {
            resume: args.resume && checkpoint_dir.join("checkpoint.json").exists(),
            dir: checkpoint_dir,
            every_steps: args.checkpoint_every,
        });
    }
    let bar = bars.add(progress_bar(
        budget,
        &format!("{} seed {seed}", preset.name),
    ));
    let result = run(&spec, &bar);
    bar.finish_and_clear();
    bars.remove(&bar);
    let result = result?;
    let random_budget = Budget::Episodes(result.episodes.len());
    let random = run(
        &RunSpec {
            agent: AgentConfig::Random,
            budget: random_budget,
            solve: None,
            periodic: None,
            checkpoint: None,
            ..spec.clone()
        },
        &ProgressBar::hidden(),
    )?;
    let s = score(preset, &result);
    let random_rewards: Vec<f64> = random.episodes.iter().map(|e| e.reward).collect();
    let random_score = match preset.metric {
        Metric::TrainingWindow { .. } | Metric::LastEpisodes(_) => score(preset, &random),
        // The random agent's "evaluation" is its own returns.
        Metric::Evaluation | Metric::BestEvaluation => mean(&random_rewards),
        Metric::TimeToSolve => f64::INFINITY,
    };
    say(format!(
        "{} seed {seed}: {s:.1} (random {random_score:.1}), {} episodes, {} steps, {:.3} s{}",
        preset.name,
        result.episodes.len(),
        result.env_steps,
        result.train_wall_s,
        result
            .train_cpu_s
            .map_or(String::new(), |c| format!(" (cpu {c:.3} s)"))
    ));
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
    let finished = Finished {
        run: key,
        score: s.to_bits(),
        random_score: random_score.to_bits(),
        wall_s: result.train_wall_s.to_bits(),
        cpu_s: result.train_cpu_s.map(f64::to_bits),
        env_steps: result.env_steps,
        eval_mean: mean(&result.eval).to_bits(),
    };
    let json = serde_json::to_vec_pretty(&finished)
        .map_err(|e| format!("encoding the run's figures: {e}"))?;
    fs::write(dir.join("finished.json"), json).map_err(|e| format!("{}: {e}", dir.display()))?;
    // `output::write` made `dir` as `--out` joined with `name`.
    Ok(SeedFigures::new(&finished, name, false))
}

/// Runs the chosen presets; returns the report's path and how many runs
/// `--resume` found finished.
fn reproduce(args: &ReproduceArgs) -> Result<(PathBuf, usize), String> {
    let quick = !args.full;
    let seeds = args.seeds.unwrap_or(if quick { 3 } else { 5 });
    if seeds == 0 {
        return Err("--seeds must be at least 1".into());
    }
    let jobs = match args.jobs {
        Some(0) => return Err("--jobs must be at least 1".into()),
        Some(n) => n,
        None => thread::available_parallelism().map_or(1, |n| n.get()),
    };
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
    let mut runnable = Vec::new();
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
        runnable.push((preset, budget));
    }
    // One job per seed of each preset, in the report's order.
    let work: Vec<(usize, u64)> = (0..runnable.len())
        .flat_map(|p| (0..seeds).map(move |seed| (p, seed)))
        .collect();
    let bars = MultiProgress::new();
    let started = std::time::Instant::now();
    let figures = in_parallel(work.len(), jobs, |i| {
        let (p, seed) = work[i];
        let (preset, budget) = &runnable[p];
        run_seed(args, preset, *budget, seed, &bars)
    })?;
    let reused = figures.iter().filter(|f| f.reused).count();
    let mut figures = figures.into_iter();
    let mut rows = Vec::new();
    for (preset, _) in runnable {
        let mut row = Row {
            quick: quick && preset.quick_budget != Some(preset.budget),
            preset,
            scores: vec![],
            random_scores: vec![],
            wall_s: vec![],
            cpu_s: vec![],
            env_steps: vec![],
            eval_means: vec![],
            run_dirs: vec![],
        };
        for f in figures.by_ref().take(seeds as usize) {
            row.scores.push(f.score);
            row.random_scores.push(f.random_score);
            row.wall_s.push(f.wall_s);
            row.cpu_s.extend(f.cpu_s);
            row.env_steps.push(f.env_steps);
            row.eval_means.push(f.eval_mean);
            row.run_dirs.push(f.run_dir);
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
    println!(
        "{} runs ({reused} finished before) in {:.1} s of wall time, {} at once",
        work.len(),
        started.elapsed().as_secs_f64(),
        jobs.min(work.len()).max(1)
    );
    Ok((path, reused))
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
            checkpoint_every: None,
            resume: false,
            jobs: Some(1),
        }
    }

    /// A preset that keeps its best agent is scored on that agent's
    /// episodes, its random baseline on the random agent's returns.
    #[test]
    fn the_best_agents_episodes_score_a_keep_best_preset() {
        let preset = presets::find("best-bipedalwalker-td3").unwrap();
        assert_eq!(preset.metric, Metric::BestEvaluation);
        let mut result = RunResult {
            episodes: vec![],
            eval: vec![100.0, 200.0],
            train_wall_s: 0.0,
            train_cpu_s: None,
            env_steps: 0,
            saved_agent: None,
            solved: None,
            cost_to_go: None,
            evaluations: vec![],
            best: None,
            resumed_from: None,
        };
        // No periodic evaluation kept an agent: the final one's episodes.
        assert_eq!(score(&preset, &result), 150.0);
        result.best = Some(crate::experiments::run::Best {
            index: 0,
            saved: vec![],
            eval: vec![300.0, 310.0],
        });
        assert_eq!(score(&preset, &result), 305.0);
        let mut final_agent = preset.clone();
        final_agent.metric = Metric::Evaluation;
        assert_eq!(score(&final_agent, &result), 150.0);
    }

    /// `--resume` takes a finished run's figures from its directory, and
    /// continues a run from its checkpoint when they are missing: the report
    /// is the same either way, but for the training times.
    #[test]
    fn resume_reuses_finished_runs_and_continues_checkpointed_ones() {
        let out = std::env::temp_dir().join(format!("rlcore-reproduce-{}", std::process::id()));
        let _ = fs::remove_dir_all(&out);
        let mut a = args(Some("seed-cartpole-dqn"));
        a.seeds = Some(2);
        a.out = out.clone();
        a.checkpoint_every = Some(3_000);
        let scores = |path: &Path| {
            let report = fs::read_to_string(path).unwrap();
            // The results table's row, less its time columns.
            let row = report
                .lines()
                .find(|l| l.starts_with("| seed-cartpole-dqn"))
                .unwrap()
                .to_string();
            row.split('|').take(9).collect::<Vec<_>>().join("|")
        };
        let (path, reused) = reproduce(&a).unwrap();
        assert_eq!(reused, 0);
        let first = scores(&path);
        a.resume = true;
        let (path, reused) = reproduce(&a).unwrap();
        assert_eq!(reused, 2);
        assert_eq!(scores(&path), first);
        // Seed 1 loses its figures: it resumes from its last checkpoint.
        let seed1 = out.join(output::run_name(
            "CartPole-v0",
            "dqn",
            Some("seed-cartpole-dqn"),
            1,
        ));
        fs::remove_file(seed1.join("finished.json")).unwrap();
        assert!(checkpoint::dir(&seed1).join("checkpoint.json").exists());
        let (path, reused) = reproduce(&a).unwrap();
        assert_eq!(reused, 1);
        assert_eq!(scores(&path), first);
        assert!(seed1.join("finished.json").exists());
        // Another budget is another run: its key does not match.
        let stored: Finished =
            serde_json::from_slice(&fs::read(seed1.join("finished.json")).unwrap()).unwrap();
        assert!(read_finished(&seed1, &stored.run).is_some());
        let other = stored
            .run
            .replace("budget Episodes(400)", "budget Episodes(401)");
        assert_ne!(other, stored.run);
        assert!(read_finished(&seed1, &other).is_none());
        let _ = fs::remove_dir_all(&out);
    }

    /// Two runs at once give the report the same figures as one at a time.
    #[test]
    fn parallel_runs_give_the_same_figures() {
        let base = std::env::temp_dir().join(format!("rlcore-jobs-{}", std::process::id()));
        let row = |jobs: usize| {
            let mut a = args(Some("seed-cartpole-dqn"));
            a.seeds = Some(3);
            a.jobs = Some(jobs);
            a.out = base.join(jobs.to_string());
            let (path, _) = reproduce(&a).unwrap();
            let report = fs::read_to_string(path).unwrap();
            let row = report
                .lines()
                .find(|l| l.starts_with("| seed-cartpole-dqn"))
                .unwrap();
            // The row less its time columns, and each seed's run and score
            // in seed order.
            let mut figures = vec![row.split('|').take(9).collect::<Vec<_>>().join("|")];
            figures.extend(
                report
                    .lines()
                    .filter(|l| l.starts_with("- ["))
                    .map(String::from),
            );
            assert_eq!(figures.len(), 4);
            figures
        };
        assert_eq!(row(2), row(1));
        let _ = fs::remove_dir_all(&base);
    }

    #[test]
    fn in_parallel_keeps_the_order_and_the_first_error() {
        for workers in [1, 2, 5] {
            let squares = in_parallel(7, workers, |i| Ok(i * i)).unwrap();
            assert_eq!(squares, [0, 1, 4, 9, 16, 25, 36]);
            let failing = in_parallel(7, workers, |i| {
                if i >= 3 {
                    Err(format!("job {i}"))
                } else {
                    Ok(i)
                }
            });
            assert_eq!(failing, Err("job 3".to_string()));
            assert_eq!(in_parallel(0, workers, Ok::<usize, String>), Ok(vec![]));
        }
        let mut a = args(None);
        a.jobs = Some(0);
        assert!(reproduce(&a).unwrap_err().contains("--jobs"));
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
