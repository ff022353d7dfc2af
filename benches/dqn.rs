//! DQN: gradient updates per second, replay bytes per transition, and the
//! agent's whole memory at the seed's and at a microcontroller
//! configuration, each with uniform and with prioritised replay.
//!
//! Run with `cargo bench -p rlcore --bench dqn`. An update is one sampled
//! batch: target-network forward pass, online forward and backward passes,
//! Adam step and target bookkeeping (what `train_when_due` runs per due
//! update); with prioritised replay also the stratified sample from the sum
//! tree, the weights and the batch's priority updates. Times are per
//! update: the median of 11 rounds, wall and thread CPU time.

use rlcore::agents::dqn::{Dqn, DqnConfig};
use rlcore::agents::Transition;
use rlcore::nn::{Activation::*, MlpShape};
use rlcore::prioritized::{Priorities, PrioritizedConfig};
use rlcore::Rng;
use std::time::Instant;

fn cpu_ns() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// An agent whose replay holds `fill` random transitions and which runs
/// `per_call` updates per `train_when_due`: learning starts once the replay
/// is filled, then every observed transition makes `per_call` updates due.
fn updates_per_second(name: &str, cfg: DqnConfig, fill: usize, per_call: u32) {
    let cfg = DqnConfig {
        learning_starts: fill as u64 + 1,
        gradient_steps: per_call,
        ..cfg
    };
    let mut mem = vec![0.0f32; Dqn::mem_len(&cfg)];
    let mut agent = Dqn::new(cfg, &mut mem, 1).unwrap();
    let mut rng = Rng::new(2);
    let dim = cfg.obs_dim();
    let mut obs = vec![0.0f32; dim];
    let mut next = vec![0.0f32; dim];
    for _ in 0..fill {
        obs.iter_mut().for_each(|v| *v = rng.uniform_in(-1.0, 1.0));
        next.iter_mut().for_each(|v| *v = rng.uniform_in(-1.0, 1.0));
        let action = rng.below(cfg.actions() as u32);
        let t = Transition {
            obs: &obs,
            action,
            reward: 1.0,
            next_obs: &next,
            terminated: rng.bernoulli(0.05),
            truncated: false,
        };
        agent.observe(&t).unwrap();
    }
    assert_eq!(agent.train_when_due().unwrap(), None);
    let t = Transition {
        obs: &obs,
        action: 0,
        reward: 1.0,
        next_obs: &next,
        terminated: false,
        truncated: false,
    };
    let mut wall = Vec::new();
    let mut cpu = Vec::new();
    for _ in 0..11 {
        agent.observe(&t).unwrap();
        let (start, cpu_start) = (Instant::now(), cpu_ns());
        assert!(agent.train_when_due().unwrap().is_some());
        let w = start.elapsed().as_secs_f64() / f64::from(per_call);
        wall.push(w);
        cpu.push(
            cpu_ns()
                .zip(cpu_start)
                .map_or(w, |(e, s)| (e - s) * 1e-9 / f64::from(per_call)),
        );
    }
    wall.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    let name = if cfg.prioritized.is_some() {
        format!("{name}, prioritized")
    } else {
        format!("{name}, uniform")
    };
    println!(
        "{name:<40} batch {:>3}: {:>8.2} us/update wall, {:>8.2} us cpu ({:>7.0} updates/s by cpu)",
        cfg.batch_size,
        wall[5] * 1e6,
        cpu[5] * 1e6,
        1.0 / cpu[5]
    );
}

fn memory(name: &str, cfg: &DqnConfig) {
    let floats = Dqn::mem_len(cfg);
    let per_transition = 2 * cfg.obs_dim() + 1 + 2;
    let replay = cfg.replay_capacity * per_transition;
    println!(
        "{name:<40} {:>10} bytes of agent memory ({} in the replay: {} bytes per transition) + {} bytes of agent struct",
        4 * floats,
        4 * replay,
        4 * per_transition,
        core::mem::size_of::<Dqn<'static>>()
    );
    let per = DqnConfig {
        prioritized: Some(PrioritizedConfig::default()),
        ..*cfg
    };
    let tree = Priorities::mem_len(cfg.replay_capacity);
    println!(
        "{:<40} {:>10} bytes of agent memory ({} in the replay and its sum tree: {} bytes per transition)",
        "  with prioritized replay",
        4 * Dqn::mem_len(&per),
        4 * (replay + tree),
        4 * (replay + tree) / cfg.replay_capacity,
    );
}

fn main() {
    println!("rlcore {} DQN", rlcore::VERSION);
    let seed = DqnConfig::default();
    let small = DqnConfig {
        replay_capacity: 10_000,
        ..seed
    };
    let zoo = DqnConfig {
        network: MlpShape::new(4)
            .dense(256, Relu)
            .dense(256, Relu)
            .dense(2, Linear),
        batch_size: 64,
        replay_capacity: 10_000,
        ..seed
    };
    // Uniform, then prioritised (Schaul et al.'s α 0.6, β 0.4 → 1) on the
    // same configuration.
    let prioritized = Some(PrioritizedConfig::default());
    for (name, cfg, per_call) in [
        ("seed 4-12-24-2", small, 10_000),
        ("RL-Zoo [256, 256]", zoo, 200),
    ] {
        updates_per_second(name, cfg, 10_000, per_call);
        updates_per_second(name, DqnConfig { prioritized, ..cfg }, 10_000, per_call);
    }
    memory("seed (N = 80,000, 4-12-24-2)", &seed);
    let mcu = DqnConfig {
        network: MlpShape::new(4)
            .dense(32, Relu)
            .dense(32, Relu)
            .dense(2, Linear),
        replay_capacity: 1_000,
        ..seed
    };
    memory("microcontroller (N = 1,000, 4-32-32-2)", &mcu);
}
