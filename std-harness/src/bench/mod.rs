//! Benchmarks that print figures. Nothing here asserts a time.

pub mod actor_critic;
pub mod box2d;
pub mod bridge;
pub mod envs;

use actor_critic::{AgentKind, BenchAcArgs, Preset};
use envs::BenchEnvsArgs;

/// `rlcore-harness bench`: every harness benchmark at a short default, in
/// about 30 seconds: the environment ports (`bench-envs`, 200,000 steps
/// each), the Box2D ports against Gymnasium's figures (`bench-box2d`,
/// 20,000 steps each) and a training run of DDPG, TD3
/// and SAC at RLtools' Pendulum sizes (`bench-ac --preset rltools`, 10
/// evaluation episodes). Each has its own command for longer or other runs;
/// the core's kernels have `cargo bench -p rlcore`. Returns the exit code.
pub fn all() -> i32 {
    println!("== bench-envs (200,000 steps each)");
    let envs = BenchEnvsArgs {
        steps: 200_000,
        envs: Vec::new(),
        gymnasium_python: None,
        gymnasium_steps: 0,
    };
    let code = envs::run(&envs);
    if code != 0 {
        return code;
    }
    println!("\n== bench-box2d (20,000 steps each)");
    box2d::print(&box2d::run(20_000));
    for (agent, name) in [
        (AgentKind::Ddpg, "ddpg"),
        (AgentKind::Td3, "td3"),
        (AgentKind::Sac, "sac"),
    ] {
        println!("\n== bench-ac --agent {name} --preset rltools --eval-episodes 10");
        let args = BenchAcArgs {
            agent,
            preset: Preset::Rltools,
            env: "Pendulum-v1".into(),
            steps: None,
            batch_size: None,
            seed: 0,
            runs: 1,
            eval_episodes: 10,
        };
        let code = actor_critic::run(&args);
        if code != 0 {
            return code;
        }
    }
    0
}
