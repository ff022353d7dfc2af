//! `rlcore-harness bench-envs`: environment steps per second.
//!
//! One thread, one environment, random actions from the action space (drawn
//! with [`NumpyGenerator`], as `action_space.sample()` would), reset on
//! `terminated` or `truncated`: the loop `scripts/gym_steps.py` runs on
//! Gymnasium itself, which `--gymnasium-python` times alongside. Build with
//! `--release` for figures that mean anything.

use std::hint::black_box;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use clap::Args;

use crate::envs::{
    ids, make, Acrobot, Action, CartPole, Env, MountainCar, MountainCarContinuous, Pendulum, Space,
    UnknownEnv,
};
use crate::np_random::NumpyGenerator;

/// Arguments of `rlcore-harness bench-envs`.
#[derive(Args, Debug, Clone)]
pub struct BenchEnvsArgs {
    /// Steps to time per environment.
    #[arg(long, default_value_t = 2_000_000)]
    pub steps: u64,
    /// Only these environments (Gymnasium ids); all classic control if none.
    #[arg(long = "env")]
    pub envs: Vec<String>,
    /// A Python with `gymnasium[classic-control]==1.4.0` installed: also time
    /// Gymnasium with the same loop and print the ratio (of the `dyn Env`
    /// figure, the one comparable with `gymnasium.make`).
    #[arg(long)]
    pub gymnasium_python: Option<PathBuf>,
    /// Steps per environment for the Gymnasium run.
    #[arg(long, default_value_t = 200_000)]
    pub gymnasium_steps: u64,
}

/// Times `steps` steps of `env`; returns (steps per second, episodes).
///
/// Generic over the environment so that `step` is called directly, as a
/// program built on one environment would; `make`'s `Box<dyn Env>` adds
/// one indirect call per step.
pub fn steps_per_second<E: Env + ?Sized>(env: &mut E, steps: u64, seed: u64) -> (f64, u64) {
    let mut rng = NumpyGenerator::new(seed);
    let mut actions = NumpyGenerator::new(seed + 1);
    let action_space = env.action_space();
    let mut obs = vec![0.0; env.observation_space().dim()];
    let mut continuous = match &action_space {
        Space::Box { low, .. } => vec![0.0f32; low.len()],
        Space::Discrete { .. } => Vec::new(),
    };
    env.reset(&mut rng, &mut obs);
    let mut episodes = 0;
    let start = Instant::now();
    for _ in 0..steps {
        let action = match &action_space {
            Space::Discrete { n } => Action::Discrete(actions.integers(0, *n as i64) as usize),
            Space::Box { low, high } => {
                for ((a, &lo), &hi) in continuous.iter_mut().zip(low).zip(high) {
                    *a = actions.uniform(lo, hi) as f32;
                }
                Action::Continuous(&continuous)
            }
        };
        let result = env.step(action, &mut rng, &mut obs);
        if result.terminated || result.truncated {
            env.reset(&mut rng, &mut obs);
            episodes += 1;
        }
        black_box(&obs);
    }
    let elapsed = start.elapsed().as_secs_f64();
    (steps as f64 / elapsed, episodes)
}

/// Steps per second called directly on the concrete type, where there is
/// one here, and through `make`'s `Box<dyn Env>`; `None` for an unknown id.
fn measure_port(id: &str, steps: u64) -> Option<(Option<f64>, f64)> {
    let statically = match id {
        "CartPole-v0" => Some(steps_per_second(&mut CartPole::v0(), steps, 0).0),
        "CartPole-v1" => Some(steps_per_second(&mut CartPole::v1(), steps, 0).0),
        "MountainCar-v0" => Some(steps_per_second(&mut MountainCar::v0(), steps, 0).0),
        "MountainCarContinuous-v0" => {
            Some(steps_per_second(&mut MountainCarContinuous::v0(), steps, 0).0)
        }
        "Pendulum-v1" => Some(steps_per_second(&mut Pendulum::v1(), steps, 0).0),
        "Acrobot-v1" => Some(steps_per_second(&mut Acrobot::v1(), steps, 0).0),
        _ => None,
    };
    let mut boxed = make(id).ok()?;
    let dynamically = steps_per_second(boxed.as_mut(), steps, 0).0;
    Some((statically, dynamically))
}

fn measure_gymnasium(python: &PathBuf, id: &str, steps: u64) -> Result<f64, String> {
    let output = Command::new(python)
        .arg("-c")
        .arg(include_str!("../../scripts/gym_steps.py"))
        .arg(id)
        .arg(steps.to_string())
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !output.status.success() {
        return Err(String::from_utf8_lossy(&output.stderr).trim().to_string());
    }
    let text = String::from_utf8_lossy(&output.stdout);
    let seconds: f64 = text
        .split_whitespace()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("unexpected output from gym_steps.py: {text}"))?;
    Ok(steps as f64 / seconds)
}

/// Runs the benchmark; returns the process exit status.
pub fn run(args: &BenchEnvsArgs) -> i32 {
    let selected: Vec<String> = if args.envs.is_empty() {
        ids()
            .filter(|id| *id != "CartPole-v0")
            .map(str::to_string)
            .collect()
    } else {
        args.envs.clone()
    };
    if cfg!(debug_assertions) {
        println!("warning: debug build; use `cargo run --release -p rlcore-harness -- bench-envs`");
    }
    println!(
        "single thread, {} steps per environment, random actions, reset on done",
        args.steps
    );
    let header_gym = if args.gymnasium_python.is_some() {
        format!("  {:>14}  {:>8}", "gymnasium/s", "dyn/gym")
    } else {
        String::new()
    };
    println!(
        "{:<26}{:>14}  {:>14}{header_gym}",
        "environment", "port steps/s", "via dyn Env"
    );
    let mut status = 0;
    for id in &selected {
        let Some((statically, dynamically)) = measure_port(id, args.steps) else {
            eprintln!("error: {}", UnknownEnv { id: id.clone() });
            status = 2;
            continue;
        };
        let direct = statically.map_or("-".to_string(), |s| format!("{s:.0}"));
        let mut line = format!("{id:<26}{direct:>14}  {dynamically:>14.0}");
        if let Some(python) = &args.gymnasium_python {
            match measure_gymnasium(python, id, args.gymnasium_steps) {
                Ok(gym) => {
                    line += &format!("  {gym:>14.0}  {:>7.0}x", dynamically / gym);
                }
                Err(e) => {
                    eprintln!("error: Gymnasium {id}: {e}");
                    status = 2;
                }
            }
        }
        println!("{line}");
    }
    status
}
