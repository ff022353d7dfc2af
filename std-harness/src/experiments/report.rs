//! `reproduce`'s Markdown report.

use std::fmt::Write as _;

use super::presets::{Metric, Preset};
use super::{mean, std_dev};

/// One row of the report: a preset over several seeds.
#[derive(Clone, Debug)]
pub struct Row {
    /// The preset.
    pub preset: Preset,
    /// The metric of each seed's run.
    pub scores: Vec<f64>,
    /// The random agent's metric over the same seeds.
    pub random_scores: Vec<f64>,
    /// Training wall time of each run, in seconds.
    pub wall_s: Vec<f64>,
    /// Training CPU time of each run, in seconds, where the platform
    /// reports it (empty elsewhere).
    pub cpu_s: Vec<f64>,
    /// Environment steps of each run.
    pub env_steps: Vec<u64>,
    /// Greedy evaluation mean of each run.
    pub eval_means: Vec<f64>,
    /// Directories of the runs, relative to the report.
    pub run_dirs: Vec<String>,
    /// Whether the budget was the quick one.
    pub quick: bool,
}

/// The median of `values` (the upper one of an even count; NaN if empty).
fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted.get(sorted.len() / 2).copied().unwrap_or(f64::NAN)
}

fn fmt_mean_std(values: &[f64]) -> String {
    format!("{:.1} ± {:.1}", mean(values), std_dev(values))
}

/// Renders the rows as a Markdown document.
pub fn markdown(rows: &[Row], command: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# rlcore: the seed project's experiments\n");
    let _ = writeln!(out, "Produced by `{command}`. Mean ± sample standard deviation over seeds; wall and CPU time are of training alone (the episode loop, not the evaluation or the outputs), median over seeds; CPU time is the training thread's, which other jobs on the machine do not stretch.\n");
    let _ = writeln!(out, "| preset | env | metric | seed reported | ours | target | random agent | eval mean | wall s | cpu s | env steps | seeds |");
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    for row in rows {
        let p = &row.preset;
        let steps = row.env_steps.iter().sum::<u64>() / row.env_steps.len().max(1) as u64;
        let _ = writeln!(
            out,
            "| {}{} | {} | {} | {} | {} | {} | {} | {} | {:.3} | {} | {} | {} |",
            p.name,
            if row.quick { " (quick)" } else { "" },
            p.env,
            p.metric.describe(p.eval_episodes),
            p.seed_figure
                .map_or("–".into(), |f| format!("{} ({})", f.value, f.what)),
            fmt_mean_std(&row.scores),
            match (p.target, p.metric) {
                (None, _) => "–".into(),
                (Some(t), Metric::TimeToSolve) => format!("≤ {t} s"),
                (Some(t), _) => format!("≥ {t}"),
            },
            if p.metric == Metric::TimeToSolve {
                "–".into()
            } else {
                fmt_mean_std(&row.random_scores)
            },
            fmt_mean_std(&row.eval_means),
            median(&row.wall_s),
            if row.cpu_s.is_empty() {
                "–".into()
            } else {
                format!("{:.3}", median(&row.cpu_s))
            },
            steps,
            row.scores.len(),
        );
    }
    let _ = writeln!(out, "\n## Runs\n");
    for row in rows {
        let _ = writeln!(
            out,
            "### {}\n\n{}\n",
            row.preset.name, row.preset.description
        );
        for (dir, score) in row.run_dirs.iter().zip(&row.scores) {
            let _ = writeln!(out, "- [{dir}]({dir}/reward.png): {score:.1}");
        }
        let _ = writeln!(out);
    }
    out
}
