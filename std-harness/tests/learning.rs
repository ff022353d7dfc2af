//! Learning tests: each agent, from a fixed seed and a small budget, on the
//! harness's ports, must clear a threshold far from the random agent's.
//! (The full experiments are `rlcore-harness reproduce`.)

use indicatif::ProgressBar;
use rlcore_harness::experiments::agents::AgentConfig;
use rlcore_harness::experiments::presets;
use rlcore_harness::experiments::run::{run, RunResult, RunSpec};
use rlcore_harness::experiments::{mean, Budget};

fn train(env: &str, agent: AgentConfig, budget: Budget, eval_episodes: usize) -> RunResult {
    let spec = RunSpec {
        env: env.into(),
        agent,
        seed: 1,
        budget,
        eval_episodes,
        solve: None,
        periodic: None,
        checkpoint: None,
    };
    run(&spec, &ProgressBar::hidden()).unwrap()
}

fn rewards(r: &RunResult) -> Vec<f64> {
    r.episodes.iter().map(|e| e.reward).collect()
}

fn random_mean(env: &str, episodes: usize) -> f64 {
    mean(&rewards(&train(
        env,
        AgentConfig::Random,
        Budget::Episodes(episodes),
        0,
    )))
}

/// The seed's Table II CartPole run: 400 episodes of CartPole-v0. The
/// random agent averages about 22; the last 100 training episodes must
/// average at least 120.
#[test]
fn dqn_is_far_above_random_on_cartpole() {
    let r = train(
        "CartPole-v0",
        AgentConfig::Dqn(presets::seed_cartpole_dqn()),
        Budget::Episodes(400),
        0,
    );
    let last = mean(&rewards(&r)[300..]);
    let random = random_mean("CartPole-v0", 100);
    println!("DQN last 100: {last:.1}, random {random:.1}");
    assert!(random < 30.0);
    assert!(last >= 120.0, "DQN last 100 episodes: {last}");
}

/// Tile-coded SARSA on MountainCar-v0: from −200 (every episode times out
/// at first) to at least −150 over episodes 201–300.
#[test]
fn sarsa_with_tiles_improves_on_mountain_car() {
    let cfg = rlcore::agents::sarsa::SarsaConfig::MOUNTAIN_CAR_TILES;
    let r = train(
        "MountainCar-v0",
        AgentConfig::Sarsa(cfg),
        Budget::Episodes(300),
        0,
    );
    let rw = rewards(&r);
    let (first, last) = (mean(&rw[..50]), mean(&rw[200..]));
    println!("SARSA first 50: {first:.1}, last 100: {last:.1}");
    assert!(
        last >= -150.0 && last > first + 30.0,
        "first {first}, last {last}"
    );
}

/// DDPG at RLtools' sizes on Pendulum-v1 for 6,000 steps: the greedy policy
/// over 10 evaluation episodes must average at least −600 (the random
/// agent's mean is about −1,240).
#[test]
fn ddpg_improves_on_pendulum() {
    let cfg = presets::small_ddpg(3, 1, rlcore::agents::actor::ActionBounds::symmetric(1, 2.0));
    let r = train(
        "Pendulum-v1",
        AgentConfig::Ddpg(cfg),
        Budget::Steps(6_000),
        10,
    );
    let eval = mean(&r.eval);
    let random = random_mean("Pendulum-v1", 20);
    println!("DDPG greedy {eval:.1}, random {random:.1}");
    assert!(random < -1000.0);
    assert!(eval >= -600.0, "DDPG greedy evaluation: {eval}");
}

/// PPO with gSDE on MountainCarContinuous-v0 (RL-Zoo's preset, 20,000
/// steps): the greedy policy must drive up to the flag, averaging at least
/// 80 over 10 evaluation episodes. With independent noise at every step
/// (the preset before gSDE) PPO learned to stand still: −0.0 on 5 seeds.
#[test]
fn ppo_with_gsde_reaches_the_flag_on_mountain_car_continuous() {
    let agent = presets::find("zoo-mountaincarcontinuous-ppo")
        .unwrap()
        .agent;
    let r = train("MountainCarContinuous-v0", agent, Budget::Steps(20_000), 10);
    let eval = mean(&r.eval);
    println!("PPO gSDE greedy {eval:.1}");
    assert!(eval >= 80.0, "PPO gSDE greedy evaluation: {eval}");
}
