//! `rlcore-harness bench-bridge`: steps per second through the Gymnasium
//! bridge against Gymnasium alone.
//!
//! Both loops run in the same subprocess on the same environment object:
//! first this process drives it through the bridge (random actions drawn
//! with [`NumpyGenerator`], `reset(seed=0)` once and plain `reset()` on
//! `terminated` or `truncated`), then the subprocess runs the same loop on
//! its own (`action_space.sample()`), so the difference is the bridge's
//! cost: two pipe writes and reads and the packing at both ends. Where the
//! id has a Rust port, the port's figure (through `Box<dyn Env>`) is printed
//! too. Build with `--release` for figures that mean anything.

use std::hint::black_box;
use std::time::{Duration, Instant};

use clap::Args;

use crate::envs::gym_bridge::GymBridge;
use crate::envs::{make, Action, Env, Space};
use crate::np_random::NumpyGenerator;

/// Arguments of `rlcore-harness bench-bridge`.
#[derive(Args, Debug, Clone)]
pub struct BenchBridgeArgs {
    /// Steps to time per environment and loop.
    #[arg(long, default_value_t = 20_000)]
    pub steps: u64,
    /// `gym:` specs to time (default: CartPole-v1 and Breakout's RAM).
    #[arg(long = "env")]
    pub envs: Vec<String>,
}

/// Specs timed when none is given.
pub const DEFAULT_ENVS: [&str; 2] = ["gym:CartPole-v1", "gym:Breakout-v0,obs_type=ram"];

/// Steps per second of the bridge loop described in the module docs.
pub fn bridge_steps_per_second(bridge: &mut GymBridge, steps: u64) -> Result<f64, String> {
    let mut actions = NumpyGenerator::new(1);
    let action_space = bridge.action_space();
    let mut obs = vec![0.0; bridge.observation_space().dim()];
    let mut continuous = match &action_space {
        Space::Box { low, .. } => vec![0.0f32; low.len()],
        Space::Discrete { .. } => Vec::new(),
    };
    bridge
        .try_reset(Some(0), &mut obs)
        .map_err(|e| e.to_string())?;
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
        let result = bridge
            .try_step(action, &mut obs)
            .map_err(|e| e.to_string())?;
        if result.terminated || result.truncated {
            bridge
                .try_reset(None, &mut obs)
                .map_err(|e| e.to_string())?;
        }
        black_box(&obs);
    }
    Ok(steps as f64 / start.elapsed().as_secs_f64())
}

/// One row of the benchmark: (bridge, Gymnasium, port) steps per second.
fn measure(spec: &str, steps: u64) -> Result<(f64, f64, Option<f64>), String> {
    let mut bridge = GymBridge::new(spec).map_err(|e| e.to_string())?;
    let through_bridge = bridge_steps_per_second(&mut bridge, steps)?;
    // A generous allowance: Gymnasium's loop may be slower than its
    // per-step timeout suggests, but not by a thousand.
    let timeout = Duration::from_secs(60).max(Duration::from_millis(steps));
    let seconds = bridge
        .time_native_loop(steps, timeout)
        .map_err(|e| e.to_string())?;
    let port = match make(bridge.gymnasium_id()) {
        Ok(mut env) => Some(super::envs::steps_per_second(env.as_mut(), steps.max(200_000), 0).0),
        Err(_) => None,
    };
    Ok((through_bridge, steps as f64 / seconds, port))
}

/// Runs the benchmark; returns the process exit status.
pub fn run(args: &BenchBridgeArgs) -> i32 {
    let specs: Vec<String> = if args.envs.is_empty() {
        DEFAULT_ENVS.iter().map(|s| s.to_string()).collect()
    } else {
        args.envs.clone()
    };
    if cfg!(debug_assertions) {
        println!(
            "warning: debug build; use `cargo run --release -p rlcore-harness -- bench-bridge`"
        );
    }
    println!(
        "single thread, {} steps per loop, random actions, reset on done",
        args.steps
    );
    println!(
        "{:<32}{:>12}{:>14}{:>19}{:>14}",
        "environment", "bridge/s", "gymnasium/s", "overhead µs/step", "rust port/s"
    );
    let mut status = 0;
    for spec in &specs {
        match measure(spec, args.steps) {
            Ok((bridge, gym, port)) => {
                let overhead_us = 1e6 * (1.0 / bridge - 1.0 / gym);
                let port = port.map_or("-".to_string(), |p| format!("{p:.0}"));
                println!("{spec:<32}{bridge:>12.0}{gym:>14.0}{overhead_us:>19.1}{port:>14}");
            }
            Err(e) => {
                eprintln!("error: {e}");
                status = 2;
            }
        }
    }
    status
}
