//! `rlcore-harness bench-ac`: wall time of whole DDPG, TD3 and SAC training
//! runs on a continuous-control port, then the greedy policy's mean return
//! over evaluation episodes.
//!
//! The timed loop is the whole run, as RLtools and SB3 time theirs:
//! `act`, the environment step, `observe`, `train_when_due`, resets. Wall
//! time is printed, and on Linux the thread's CPU time too (from
//! `/proc/thread-self/schedstat`), which stays meaningful when other jobs
//! share the cores. The evaluation runs after the clock stops, on
//! environments seeded apart from training. Build with `--release` for
//! figures that mean anything:
//!
//! ```text
//! cargo run --release -p rlcore-harness -- bench-ac --agent td3 --preset rltools
//! cargo run --release -p rlcore-harness -- bench-ac --agent ddpg --preset zoo --runs 3
//! ```

use std::time::Instant;

use clap::{Args, ValueEnum};

use rlcore::agents::ddpg::{Ddpg, DdpgConfig};
use rlcore::agents::sac::{Sac, SacConfig};
use rlcore::agents::td3::{Td3, Td3Config};
use rlcore::agents::{ContinuousAgent, Counters, Transition};
use rlcore::Error;

use crate::envs::{make, Action, Env, Space};
use crate::experiments::{presets, thread_cpu_seconds};
use crate::np_random::NumpyGenerator;

/// Which agent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AgentKind {
    /// Deep Deterministic Policy Gradient.
    Ddpg,
    /// Twin Delayed DDPG.
    Td3,
    /// Soft Actor-Critic.
    Sac,
}

/// Which hyperparameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Preset {
    /// RLtools' Pendulum TD3 example (`src/rl/environments/pendulum/td3`):
    /// 64-64 ReLU networks, batch 100, replay 10,000, 10,001 steps,
    /// training from step 101.
    Rltools,
    /// RL-Zoo's Pendulum presets with SB3 defaults: [400, 300] for DDPG and
    /// TD3 (20,000 steps, the first 10,000 random and without updates),
    /// [256, 256] for SAC (20,000 steps); the agents' `Default`s.
    Zoo,
    /// The seed project's DDPG (Table III Pendulum row): `DdpgConfig::default()`
    /// for 120 episodes.
    Seed,
}

/// Arguments of `rlcore-harness bench-ac`.
#[derive(Args, Debug, Clone)]
pub struct BenchAcArgs {
    /// The agent.
    #[arg(long, value_enum)]
    pub agent: AgentKind,
    /// The hyperparameters.
    #[arg(long, value_enum, default_value = "zoo")]
    pub preset: Preset,
    /// The environment (a Box action space).
    #[arg(long, default_value = "Pendulum-v1")]
    pub env: String,
    /// Training steps; the preset's if not given.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Transitions per update; the preset's if not given (SB3 ≥ 2.3 uses
    /// 256 for DDPG and TD3, earlier versions 100).
    #[arg(long)]
    pub batch_size: Option<usize>,
    /// Seed of the first run (agent and environment); run k uses seed + k.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Independent runs.
    #[arg(long, default_value_t = 1)]
    pub runs: u64,
    /// Greedy evaluation episodes after each run (0 skips evaluation).
    #[arg(long, default_value_t = 100)]
    pub eval_episodes: u64,
}

/// A run's outcome.
struct Outcome {
    seconds: f64,
    cpu_seconds: Option<f64>,
    counters: Counters,
    final_loss: Option<f32>,
    returns: Vec<f64>,
}

fn env_dims(env: &dyn Env) -> Result<(usize, Vec<f32>, Vec<f32>), String> {
    match env.action_space() {
        Space::Box { low, high } => Ok((
            env.observation_space().dim(),
            low.iter().map(|&v| v as f32).collect(),
            high.iter().map(|&v| v as f32).collect(),
        )),
        Space::Discrete { .. } => Err(format!("{} has a discrete action space", env.id())),
    }
}

/// Trains for `steps` steps, timed; then evaluates the greedy policy.
fn run_one<'m>(
    agent: &mut impl ContinuousAgent<'m>,
    env_id: &str,
    steps: u64,
    seed: u64,
    eval_episodes: u64,
) -> Result<Outcome, String> {
    let mut env = make(env_id).map_err(|e| e.to_string())?;
    let (obs_dim, low, _) = env_dims(env.as_ref())?;
    let act_dim = low.len();
    let mut rng = NumpyGenerator::new(seed);
    let (mut obs64, mut next64) = (vec![0.0f64; obs_dim], vec![0.0f64; obs_dim]);
    let (mut obs, mut next) = (vec![0.0f32; obs_dim], vec![0.0f32; obs_dim]);
    let mut action = vec![0.0f32; act_dim];
    let narrow = |from: &[f64], to: &mut [f32]| {
        to.iter_mut().zip(from).for_each(|(t, &f)| *t = f as f32);
    };
    let err = |e: Error| e.to_string();
    let mut final_loss = None;
    let cpu_start = thread_cpu_seconds();
    let start = Instant::now();
    env.reset(&mut rng, &mut obs64);
    narrow(&obs64, &mut obs);
    for _ in 0..steps {
        agent.act(&obs, &mut action).map_err(err)?;
        let result = env.step(Action::Continuous(&action), &mut rng, &mut next64);
        narrow(&next64, &mut next);
        agent
            .observe(&Transition {
                obs: &obs,
                action: &action,
                reward: result.reward as f32,
                next_obs: &next,
                terminated: result.terminated,
                truncated: result.truncated,
            })
            .map_err(err)?;
        if let Some(loss) = agent.train_when_due().map_err(err)? {
            final_loss = Some(loss);
        }
        if result.terminated || result.truncated {
            env.reset(&mut rng, &mut obs64);
            narrow(&obs64, &mut obs);
        } else {
            std::mem::swap(&mut obs, &mut next);
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    let cpu_seconds = thread_cpu_seconds()
        .zip(cpu_start)
        .map(|(end, start)| end - start);
    let counters = agent.counters();

    // Evaluation environments are seeded apart from the training stream.
    let mut eval_rng = NumpyGenerator::new(seed.wrapping_add(1_000_003));
    let mut returns = Vec::new();
    for _ in 0..eval_episodes {
        env.reset(&mut eval_rng, &mut obs64);
        let mut total = 0.0;
        loop {
            narrow(&obs64, &mut obs);
            agent.act_greedy(&obs, &mut action).map_err(err)?;
            let result = env.step(Action::Continuous(&action), &mut eval_rng, &mut obs64);
            total += result.reward;
            if result.terminated || result.truncated {
                break;
            }
        }
        returns.push(total);
    }
    Ok(Outcome {
        seconds,
        cpu_seconds,
        counters,
        final_loss,
        returns,
    })
}

fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len().max(1) as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// Runs the benchmark; returns the process exit status.
pub fn run(args: &BenchAcArgs) -> i32 {
    match run_inner(args) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

fn run_inner(args: &BenchAcArgs) -> Result<(), String> {
    if cfg!(debug_assertions) {
        println!("warning: debug build; use `cargo run --release -p rlcore-harness -- bench-ac`");
    }
    let probe = make(&args.env).map_err(|e| e.to_string())?;
    let (obs, low, high) = env_dims(probe.as_ref())?;
    let act = low.len();
    let bounds =
        rlcore::agents::actor::ActionBounds::new(&low, &high).map_err(|e| e.to_string())?;
    let (ddpg, td3, sac, default_steps) = match args.preset {
        Preset::Rltools => (
            presets::small_ddpg(obs, act, bounds),
            presets::rltools_td3(obs, act, bounds),
            presets::small_sac(obs, act, bounds),
            10_001,
        ),
        Preset::Zoo => (
            presets::zoo_ddpg(obs, act, bounds),
            presets::zoo_td3(obs, act, bounds),
            presets::zoo_sac(obs, act, bounds),
            20_000,
        ),
        Preset::Seed => {
            if args.agent != AgentKind::Ddpg {
                return Err("the seed preset exists for DDPG only".into());
            }
            // 120 episodes of Pendulum-v1's 200 steps.
            let d = DdpgConfig::default();
            (d, Td3Config::default(), SacConfig::default(), 24_000)
        }
    };
    let ddpg = DdpgConfig {
        action_bounds: bounds,
        batch_size: args.batch_size.unwrap_or(ddpg.batch_size),
        ..ddpg
    };
    let td3 = Td3Config {
        action_bounds: bounds,
        batch_size: args.batch_size.unwrap_or(td3.batch_size),
        ..td3
    };
    let sac = SacConfig {
        action_bounds: bounds,
        batch_size: args.batch_size.unwrap_or(sac.batch_size),
        ..sac
    };
    let steps = args.steps.unwrap_or(default_steps);
    println!(
        "bench-ac: {:?} on {}, preset {:?}, {} steps, {} run(s) from seed {}, {} evaluation episodes",
        args.agent, args.env, args.preset, steps, args.runs, args.seed, args.eval_episodes
    );
    match args.agent {
        AgentKind::Ddpg => println!("{ddpg:#?}"),
        AgentKind::Td3 => println!("{td3:#?}"),
        AgentKind::Sac => println!("{sac:#?}"),
    }
    let mut seconds = Vec::new();
    let mut cpu = Vec::new();
    let mut means = Vec::new();
    println!(
        "{:>6} {:>9} {:>9} {:>10} {:>9} {:>12} {:>10} {:>9}",
        "seed", "wall s", "cpu s", "steps/s", "updates", "final loss", "eval mean", "eval std"
    );
    for k in 0..args.runs {
        let seed = args.seed + k;
        let outcome = match args.agent {
            AgentKind::Ddpg => {
                let mut mem = vec![0.0f32; Ddpg::mem_len(&ddpg)];
                let mut agent = Ddpg::new(ddpg, &mut mem, seed).map_err(|e| e.to_string())?;
                run_one(&mut agent, &args.env, steps, seed, args.eval_episodes)?
            }
            AgentKind::Td3 => {
                let mut mem = vec![0.0f32; Td3::mem_len(&td3)];
                let mut agent = Td3::new(td3, &mut mem, seed).map_err(|e| e.to_string())?;
                run_one(&mut agent, &args.env, steps, seed, args.eval_episodes)?
            }
            AgentKind::Sac => {
                let mut mem = vec![0.0f32; Sac::mem_len(&sac)];
                let mut agent = Sac::new(sac, &mut mem, seed).map_err(|e| e.to_string())?;
                run_one(&mut agent, &args.env, steps, seed, args.eval_episodes)?
            }
        };
        let (mean, std) = mean_std(&outcome.returns);
        println!(
            "{seed:>6} {:>9.3} {:>9} {:>10.0} {:>9} {:>12} {:>10} {:>9}",
            outcome.seconds,
            outcome
                .cpu_seconds
                .map_or("-".into(), |s| format!("{s:.3}")),
            steps as f64 / outcome.seconds,
            outcome.counters.updates,
            outcome.final_loss.map_or("-".into(), |l| format!("{l:.4}")),
            if outcome.returns.is_empty() {
                "-".into()
            } else {
                format!("{mean:.1}")
            },
            if outcome.returns.is_empty() {
                "-".into()
            } else {
                format!("{std:.1}")
            },
        );
        seconds.push(outcome.seconds);
        cpu.extend(outcome.cpu_seconds);
        means.push(mean);
    }
    if args.runs > 1 {
        let (lo, hi) = seconds
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), &s| (lo.min(s), hi.max(s)));
        let median_s = median(&mut seconds.clone());
        print!("wall time: median {median_s:.3} s, range {lo:.3}-{hi:.3} s");
        if !cpu.is_empty() {
            print!("; cpu time: median {:.3} s", median(&mut cpu.clone()));
        }
        if args.eval_episodes > 0 {
            let median_return = median(&mut means.clone());
            let (mean_of_means, _) = mean_std(&means);
            print!("; evaluation mean return: median over runs {median_return:.1}, mean {mean_of_means:.1}");
        }
        println!();
    }
    Ok(())
}
