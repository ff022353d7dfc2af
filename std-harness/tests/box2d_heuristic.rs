//! Gymnasium's heuristic controllers, closed loop on the ports, reproduce
//! `ENV.heuristic.json`: the return and length of each of the 100 episodes
//! (seeds 0-99), exactly.
//!
//! Closed loop means every action comes from our controller port reading our
//! observation, and every random draw from the seeded generator
//! (`common::seeded`), so an error anywhere (physics, draws, controller)
//! changes the trajectory and, almost surely, the return's bits.

#[path = "box2d_common/mod.rs"]
mod common;

use common::RecordedAction;
use rlcore_harness::envs::bipedal_walker::{BipedalWalker, WalkerHeuristic};
use rlcore_harness::envs::lunar_lander::{
    heuristic, HeuristicAction, LunarLander, LunarLanderConfig,
};
use rlcore_harness::envs::{Action, Env};
use serde_json::Value;

struct Stats {
    seeds: (u64, u64),
    returns: Vec<f64>,
    lengths: Vec<usize>,
    mean_return: f64,
}

fn load_stats(env: &str) -> Stats {
    let path = common::reference_dir().join(format!("{env}.heuristic.json"));
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let v: Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let seeds = v["seeds"].as_array().expect("seeds");
    Stats {
        seeds: (
            seeds[0].as_u64().expect("first seed"),
            seeds[1].as_u64().expect("last seed"),
        ),
        returns: v["returns"]
            .as_array()
            .expect("returns")
            .iter()
            .map(|x| x.as_f64().expect("return"))
            .collect(),
        lengths: v["lengths"]
            .as_array()
            .expect("lengths")
            .iter()
            .map(|x| x.as_u64().expect("length") as usize)
            .collect(),
        mean_return: v["mean_return"].as_f64().expect("mean_return"),
    }
}

/// Runs one whole episode (until terminated or truncated) from
/// `reset(seed)`; returns (return, length) summed as the recorder does:
/// Python's `sum` of the rewards, in order.
fn run(
    env: &mut dyn Env,
    seed: u64,
    mut policy: impl FnMut(&[f64]) -> Vec<f32>,
    discrete: bool,
) -> (f64, usize) {
    let mut rng = common::seeded(seed);
    let mut obs = vec![0.0; env.observation_space().dim()];
    env.reset(&mut rng, &mut obs);
    let mut total = 0.0;
    let mut length = 0;
    loop {
        let a = policy(&obs);
        let action = if discrete {
            Action::Discrete(a[0] as usize)
        } else {
            Action::Continuous(&a)
        };
        let r = env.step(action, &mut rng, &mut obs);
        total += r.reward;
        length += 1;
        if r.terminated || r.truncated {
            return (total, length);
        }
    }
}

fn check(env_id: &str, mut episode: impl FnMut(u64) -> (f64, usize)) {
    let stats = load_stats(env_id);
    let mut exact = 0;
    let mut ours = Vec::new();
    let mut mismatches = Vec::new();
    for (k, seed) in (stats.seeds.0..=stats.seeds.1).enumerate() {
        let (ret, len) = episode(seed);
        ours.push(ret);
        if ret.to_bits() == stats.returns[k].to_bits() && len == stats.lengths[k] {
            exact += 1;
        } else {
            mismatches.push(format!(
                "seed {seed}: return {ret} in {len} steps, Gymnasium {} in {}",
                stats.returns[k], stats.lengths[k]
            ));
        }
    }
    let mean = ours.iter().sum::<f64>() / ours.len() as f64;
    println!(
        "{env_id}: {exact} of {} heuristic episodes exact; mean return {mean:.4} (Gymnasium {:.4})",
        ours.len(),
        stats.mean_return
    );
    assert!(mismatches.is_empty(), "{}", mismatches.join("\n"));
}

#[test]
fn lunar_lander_heuristic_returns_match_gymnasium() {
    check("LunarLander-v3", |seed| {
        let mut env = LunarLander::new(LunarLanderConfig::discrete()).expect("default config");
        run(
            &mut env,
            seed,
            |obs| match heuristic(false, obs) {
                HeuristicAction::Discrete(a) => vec![a as f32],
                HeuristicAction::Continuous(_) => unreachable!("discrete controller"),
            },
            true,
        )
    });
}

#[test]
fn lunar_lander_continuous_heuristic_returns_match_gymnasium() {
    check("LunarLanderContinuous-v3", |seed| {
        let mut env = LunarLander::new(LunarLanderConfig::continuous()).expect("default config");
        run(
            &mut env,
            seed,
            |obs| match heuristic(true, obs) {
                HeuristicAction::Continuous(a) => a.to_vec(),
                HeuristicAction::Discrete(_) => unreachable!("continuous controller"),
            },
            false,
        )
    });
}

#[test]
fn bipedal_walker_heuristic_returns_match_gymnasium() {
    check("BipedalWalker-v3", |seed| {
        let mut env = BipedalWalker::new(false);
        let mut controller = WalkerHeuristic::new();
        run(&mut env, seed, |obs| controller.act(obs).to_vec(), false)
    });
}

/// Open loop, the controller ports give Gymnasium's actions on Gymnasium's
/// observations (the reference episodes with policy "heuristic").
#[test]
fn controllers_reproduce_the_recorded_heuristic_actions() {
    let mut compared = 0;
    for file in [
        "LunarLander-v3",
        "LunarLanderContinuous-v3",
        "BipedalWalker-v3",
    ] {
        for ep in common::load(&common::reference_dir().join(format!("{file}.jsonl"))) {
            if ep.policy != "heuristic" {
                continue;
            }
            let mut walker = WalkerHeuristic::new();
            let mut obs = ep.obs0.clone();
            for (t, step) in ep.steps.iter().enumerate() {
                let ours = match file {
                    "LunarLander-v3" => match heuristic(false, &obs) {
                        HeuristicAction::Discrete(a) => RecordedAction::Discrete(a),
                        other => panic!("{other:?}"),
                    },
                    "LunarLanderContinuous-v3" => match heuristic(true, &obs) {
                        HeuristicAction::Continuous(a) => RecordedAction::Continuous(a.to_vec()),
                        other => panic!("{other:?}"),
                    },
                    _ => RecordedAction::Continuous(walker.act(&obs).to_vec()),
                };
                assert_eq!(ours, step.action, "{file} seed {} step {t}", ep.seed);
                obs = step.obs.clone();
                compared += 1;
            }
        }
    }
    assert!(compared > 2000, "compared {compared} actions");
}
