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

/// The row's target and whether the mean over seeds meets it: ✓ or ✗.
/// A quick budget is not judged: the targets are for the full one.
fn target_cell(row: &Row) -> String {
    let Some(t) = row.preset.target else {
        return "–".into();
    };
    let m = mean(&row.scores);
    let (bound, met) = match row.preset.metric {
        Metric::TimeToSolve => (format!("≤ {t} s"), m <= t),
        _ => (format!("≥ {t}"), m >= t),
    };
    if row.quick {
        format!("{bound} (full budget)")
    } else {
        format!("{bound} {}", if met { "✓" } else { "✗" })
    }
}

/// Renders the rows as a Markdown document.
pub fn markdown(rows: &[Row], command: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# rlcore: the seed project's experiments\n");
    let _ = writeln!(out, "Produced by `{command}`. Mean ± sample standard deviation over seeds; wall and CPU time are of training alone (the episode loop, not the evaluation or the outputs), median over seeds; CPU time is the training thread's, which other jobs on the machine stretch far less than wall time (they still share its caches and memory).\n");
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
            target_cell(row),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::presets;

    fn row(name: &str, scores: &[f64], quick: bool) -> Row {
        Row {
            preset: presets::find(name).expect("a preset"),
            scores: scores.to_vec(),
            random_scores: vec![0.0; scores.len()],
            wall_s: vec![1.0; scores.len()],
            cpu_s: vec![],
            env_steps: vec![1; scores.len()],
            eval_means: scores.to_vec(),
            run_dirs: vec!["run".into(); scores.len()],
            quick,
        }
    }

    #[test]
    fn targets_are_judged_on_the_mean_over_seeds() {
        // Pendulum DDPG: at least −200.
        assert_eq!(
            target_cell(&row("seed-pendulum-ddpg", &[-150.0, -240.0], false)),
            "≥ -200 ✓"
        );
        assert_eq!(
            target_cell(&row("seed-pendulum-ddpg", &[-150.0, -260.0], false)),
            "≥ -200 ✗"
        );
        assert_eq!(
            target_cell(&row("seed-pendulum-ddpg", &[-150.0], true)),
            "≥ -200 (full budget)"
        );
        // Time to solve: at most 1 s; a seed that never solves is +∞.
        assert_eq!(
            target_cell(&row("fast-cartpole-v1-dqn", &[0.5, 0.9], false)),
            "≤ 1 s ✓"
        );
        assert_eq!(
            target_cell(&row("fast-cartpole-v1-dqn", &[0.5, f64::INFINITY], false)),
            "≤ 1 s ✗"
        );
        assert_eq!(
            target_cell(&row("seed-mountaincar-sarsa", &[-190.0], false)),
            "–"
        );
        let report = markdown(
            &[row("seed-pendulum-ddpg", &[-150.0, -160.0], false)],
            "cmd",
        );
        assert!(report.contains("| ≥ -200 ✓ |"), "{report}");
    }
}
