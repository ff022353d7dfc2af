//! Where a run writes what it did: its directory, the configuration, a CSV
//! of episodes, the evaluation returns, the saved agent and the plots.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use super::{mean, std_dev, EpisodeRecord, EvalRecord};
use crate::plots;

/// Everything a finished run hands to the writer.
#[derive(Clone, Debug)]
pub struct RunOutput<'a> {
    /// Gymnasium id.
    pub env: &'a str,
    /// Agent name.
    pub agent: &'a str,
    /// Preset name, if any.
    pub preset: Option<&'a str>,
    /// The seed.
    pub seed: u64,
    /// The configuration as text (its `Debug` form).
    pub config: String,
    /// Training episodes.
    pub episodes: &'a [EpisodeRecord],
    /// Greedy evaluation returns.
    pub eval: &'a [f64],
    /// The random agent's training-episode returns, for the plot.
    pub random: Option<&'a [f64]>,
    /// The return that counts as solved.
    pub threshold: Option<f64>,
    /// The saved agent (the C ABI's format), if the agent can be saved.
    pub saved_agent: Option<&'a [u8]>,
    /// MountainCar's cost-to-go surface, if computed.
    pub cost_to_go: Option<&'a crate::experiments::run::CostToGo>,
    /// Periodic evaluations during training (none if not asked for).
    pub evaluations: &'a [EvalRecord],
    /// The agent of the best periodic evaluation.
    pub best: Option<&'a crate::experiments::run::Best>,
}

/// The directory name of a run: env, agent, preset and seed.
pub fn run_name(env: &str, agent: &str, preset: Option<&str>, seed: u64) -> String {
    let env: String = env
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    match preset {
        Some(p) => format!("{env}-{agent}-{p}-seed{seed}"),
        None => format!("{env}-{agent}-seed{seed}"),
    }
}

/// Writes the run under `root` and returns its directory.
pub fn write(root: &Path, run: &RunOutput<'_>) -> std::io::Result<PathBuf> {
    let dir = root.join(run_name(run.env, run.agent, run.preset, run.seed));
    fs::create_dir_all(&dir)?;
    fs::write(dir.join("config.txt"), &run.config)?;
    let mut csv = String::from("episode,reward,steps,loss,wall_s\n");
    for e in run.episodes {
        let loss = e.loss.map_or(String::new(), |l| format!("{l}"));
        let _ = writeln!(
            csv,
            "{},{},{},{},{:.6}",
            e.episode, e.reward, e.steps, loss, e.wall_s
        );
    }
    fs::write(dir.join("episodes.csv"), csv)?;
    let mut eval = String::from("episode,reward\n");
    for (i, r) in run.eval.iter().enumerate() {
        let _ = writeln!(eval, "{i},{r}");
    }
    fs::write(dir.join("eval.csv"), eval)?;
    if let Some(bytes) = run.saved_agent {
        fs::write(dir.join("agent.rlc"), bytes)?;
    }
    if !run.evaluations.is_empty() {
        let mut csv = String::from("steps,episodes,wall_s,mean,std,min,best\n");
        let best = run.best.map(|b| b.index);
        for (i, e) in run.evaluations.iter().enumerate() {
            let _ = writeln!(
                csv,
                "{},{},{:.6},{},{},{},{}",
                e.steps,
                e.episodes,
                e.wall_s,
                e.mean,
                e.std,
                e.min,
                u8::from(best == Some(i))
            );
        }
        fs::write(dir.join("evals.csv"), csv)?;
    }
    if let Some(best) = run.best {
        fs::write(dir.join("best.rlc"), &best.saved)?;
        let mut eval = String::from("episode,reward\n");
        for (i, r) in best.eval.iter().enumerate() {
            let _ = writeln!(eval, "{i},{r}");
        }
        fs::write(dir.join("best_eval.csv"), eval)?;
    }
    let rewards: Vec<f64> = run.episodes.iter().map(|e| e.reward).collect();
    let steps: Vec<f64> = run.episodes.iter().map(|e| f64::from(e.steps)).collect();
    let losses: Vec<f64> = run
        .episodes
        .iter()
        .map(|e| e.loss.unwrap_or(f64::NAN))
        .collect();
    let title = format!("{} on {} (seed {})", run.agent, run.env, run.seed);
    let plot = |result: Result<(), Box<dyn std::error::Error>>, name: &str| {
        result.map_err(|e| std::io::Error::other(format!("plot {name}: {e}")))
    };
    plot(
        plots::rewards(
            &dir.join("reward.png"),
            &title,
            &rewards,
            run.random,
            run.threshold,
        ),
        "reward",
    )?;
    plot(
        plots::series(&dir.join("steps.png"), &title, "steps", &steps),
        "steps",
    )?;
    if let Some(surface) = run.cost_to_go {
        plot(
            plots::heat_map(
                &dir.join("cost_to_go.png"),
                &format!("cost-to-go −max_a q(s, a): {title}"),
                ("position", "velocity"),
                surface.position,
                surface.velocity,
                &surface.values,
            ),
            "cost-to-go",
        )?;
    }
    if !run.evaluations.is_empty() {
        plot(
            plots::evaluations(
                &dir.join("evals.png"),
                &title,
                run.evaluations,
                run.threshold,
            ),
            "evaluations",
        )?;
    }
    if losses.iter().any(|l| l.is_finite()) {
        plot(
            plots::series(&dir.join("loss.png"), &title, "loss", &losses),
            "loss",
        )?;
    }
    let summary = format!(
        "env {}\nagent {}\npreset {}\nseed {}\nepisodes {}\nenv steps {}\ntraining wall s {:.3}\nmean training reward {:.2}\neval episodes {}\neval mean {:.2}\neval std {:.2}\n",
        run.env,
        run.agent,
        run.preset.unwrap_or("-"),
        run.seed,
        run.episodes.len(),
        run.episodes.iter().map(|e| u64::from(e.steps)).sum::<u64>(),
        run.episodes.last().map_or(0.0, |e| e.wall_s),
        mean(&rewards),
        run.eval.len(),
        mean(run.eval),
        std_dev(run.eval),
    );
    let mut summary = summary;
    if let Some(best) = run.best {
        let e = &run.evaluations[best.index];
        let _ = write!(
            summary,
            "periodic evaluations {}\nbest periodic steps {}\nbest periodic mean {:.2}\nbest eval mean {:.2}\nbest eval std {:.2}\n",
            run.evaluations.len(),
            e.steps,
            e.mean,
            mean(&best.eval),
            std_dev(&best.eval),
        );
    }
    fs::write(dir.join("summary.txt"), summary)?;
    Ok(dir)
}
