//! SARSA: median time of one training step (`act` on the state, then
//! `observe`: features of the next state, ε-greedy choice of A′ there, and
//! the update) for MountainCar (d = 2) and CartPole (d = 4) with the
//! seed's RBF (n = 6) and with 8 tilings.
//!
//! Run with `cargo bench -p rlcore --bench sarsa`. Observations are drawn
//! uniformly in the preset's box beforehand, so environment time is not
//! counted; episodes are cut every 200 steps (a truncation, which clears
//! the traces as a real episode end does).

use rlcore::agents::sarsa::{Sarsa, SarsaConfig, Traces};
use rlcore::agents::Transition;
use rlcore::features::{Features, StateBox, TileCoder};
use rlcore::Rng;
use std::hint::black_box;
use std::time::Instant;

/// Median over `rounds` of the mean time per call of `f` over `iters` calls.
fn median_ns(rounds: usize, iters: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..iters {
        f();
    }
    let mut samples: Vec<f64> = (0..rounds)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..iters {
                f();
            }
            start.elapsed().as_nanos() as f64 / iters as f64
        })
        .collect();
    samples.sort_by(|a, b| a.partial_cmp(b).unwrap());
    samples[rounds / 2]
}

/// Nanoseconds per training step of `cfg`.
fn step_ns(name: &str, cfg: SarsaConfig) -> f64 {
    let bounds = *cfg.features.bounds();
    let mut rng = Rng::new(1);
    let observations: Vec<Vec<f32>> = (0..4096)
        .map(|_| {
            (0..bounds.dims())
                .map(|j| rng.uniform_in(bounds.low()[j], bounds.high()[j]))
                .collect()
        })
        .collect();
    let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
    let mut agent = Sarsa::new(cfg, &mut mem, 2).unwrap();
    let mut i = 0usize;
    let ns = median_ns(31, 20_000, || {
        let obs = &observations[i % 4096];
        let next_obs = &observations[(i + 1) % 4096];
        let action = agent.act(black_box(obs)).unwrap();
        let truncated = i % 200 == 199;
        agent
            .observe(&Transition {
                obs,
                action,
                reward: -1.0,
                next_obs,
                terminated: false,
                truncated,
            })
            .unwrap();
        i += 1;
    });
    black_box(agent.weights());
    println!(
        "{name:<44} {:>5} weights  {:>9.3} us/step",
        cfg.weight_count(),
        ns / 1e3
    );
    ns
}

fn main() {
    let mc_tiles = SarsaConfig::MOUNTAIN_CAR_TILES;
    let cp_preset = SarsaConfig::CARTPOLE_TILES;
    let cp_eight = SarsaConfig {
        features: Features::Tiles(TileCoder::new(StateBox::CARTPOLE, 8, 4).unwrap()),
        lambda: 0.0,
        ..cp_preset
    };
    let cp_hashed = SarsaConfig {
        features: Features::Tiles(TileCoder::hashed(StateBox::CARTPOLE, 8, 8, 4096).unwrap()),
        ..cp_eight
    };
    let with_lambda = |cfg: SarsaConfig| SarsaConfig {
        lambda: 0.9,
        traces: Traces::Accumulating,
        ..cfg
    };

    step_ns("MountainCar RBF n=6 (seed)", SarsaConfig::SEED_MOUNTAIN_CAR);
    step_ns(
        "MountainCar RBF n=6, λ=0.9",
        with_lambda(SarsaConfig::SEED_MOUNTAIN_CAR),
    );
    step_ns("MountainCar 8 tilings of 8x8", mc_tiles);
    step_ns("MountainCar 8 tilings of 8x8, λ=0.9", with_lambda(mc_tiles));
    let cp_rbf = step_ns("CartPole RBF n=6 (seed)", SarsaConfig::SEED_CARTPOLE);
    step_ns(
        "CartPole RBF n=6, λ=0.9",
        with_lambda(SarsaConfig::SEED_CARTPOLE),
    );
    step_ns("CartPole 8 tilings of 4^4", cp_eight);
    step_ns("CartPole 8 tilings of 4^4, λ=0.9", with_lambda(cp_eight));
    step_ns("CartPole 8 tilings of 8^4 hashed to 4096", cp_hashed);
    step_ns("CartPole 8 tilings hashed, λ=0.9", with_lambda(cp_hashed));
    step_ns("CartPole 16 tilings of 4^4, λ=0.8 (preset)", cp_preset);

    // The seed's SARSA did as well as the random agent on CartPole, about
    // 22 steps an episode (`rlcore-harness random --env CartPole-v1`).
    let seconds = cp_rbf * 1e-9 * 22.0 * 1000.0;
    println!(
        "1000 CartPole episodes of 22 steps with RBF n=6: {seconds:.3} s of agent time \
         (the seed reported about 300 s)"
    );
}
