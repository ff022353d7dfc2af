//! PPO: CPU time of one update of RL-Zoo's CartPole-v1 configuration (the
//! harness's zoo-cartpole-v1-ppo: a rollout of 8 × 32 transitions, 20
//! epochs of one minibatch of 256, 4-64-64 tanh actor and critic), and per
//! epoch, for comparison with `std-harness/tools/sb3_ppo_cartpole.py`
//! (Stable-Baselines3's `PPO.train` at the same sizes).
//!
//! Run with `cargo bench -p rlcore --bench ppo`. Each timed call restores
//! a checkpoint holding the full rollout, then makes the update; the
//! restore alone is timed too and subtracted.

use rlcore::agents::ppo::{Ppo, PpoConfig};
use rlcore::agents::{DiscreteAgent, Transition};
use std::hint::black_box;

mod common;

fn main() {
    let path = common::kernel_path_from_env();
    println!("kernel path: {}", path.name());
    let cfg = PpoConfig::default();
    let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
    let mut agent = Ppo::new(cfg, &mut mem, 1).unwrap();
    let mut t = 0u32;
    while !agent.update_due() {
        let x = (t as f32 * 0.37).sin();
        let obs = [x, 0.5 * x, -x, 0.1];
        let action = agent.act(&obs).unwrap();
        let tr = Transition {
            obs: &obs,
            action,
            reward: 1.0,
            next_obs: &obs,
            terminated: t % 29 == 28,
            truncated: false,
        };
        agent.observe(&tr).unwrap();
        t += 1;
    }
    let mut saved = vec![0u8; agent.saved_len().unwrap()];
    agent.save(&mut saved).unwrap();
    let restore = common::time(9, || agent.load(black_box(&saved)).unwrap());
    let update = common::time(9, || {
        agent.load(black_box(&saved)).unwrap();
        black_box(agent.train_when_due().unwrap());
    });
    println!(
        "restoring the checkpoint ({} bytes): {:.3} ms (cpu, fastest of 9)",
        saved.len(),
        restore.cpu * 1e-6
    );
    let cpu = update.cpu - restore.cpu;
    let epochs = f64::from(cfg.n_epochs);
    println!(
        "update, rollout {} x {}, {} epochs of batch {}: {:.3} ms (cpu, fastest of 9; median {:.3} ms), {:.3} ms an epoch",
        cfg.n_envs,
        cfg.n_steps,
        cfg.n_epochs,
        cfg.batch_size,
        cpu * 1e-6,
        (update.median_cpu - restore.cpu) * 1e-6,
        cpu * 1e-6 / epochs
    );
}
