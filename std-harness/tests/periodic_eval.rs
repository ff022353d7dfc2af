//! Periodic evaluation during training (`train --eval-every`): it must not
//! change what training does, it must run at its interval and at the end,
//! and the agent it keeps must be the one that made the best evaluation.

use indicatif::ProgressBar;
use rlcore::agents::actor::ActionBounds;
use rlcore::agents::sarsa::{Sarsa, SarsaConfig};
use rlcore_harness::envs::make;
use rlcore_harness::experiments::agents::AgentConfig;
use rlcore_harness::experiments::presets;
use rlcore_harness::experiments::run::{
    evaluate_saved, run, RunResult, RunSpec, PERIODIC_SEED_OFFSET,
};
use rlcore_harness::experiments::{evaluate, mean, Budget, Periodic};
use rlcore_harness::learners::{Discrete, PolicyLearner};

const SEED: u64 = 3;

fn spec(env: &str, agent: AgentConfig, budget: Budget, periodic: Option<Periodic>) -> RunSpec {
    RunSpec {
        env: env.into(),
        agent,
        seed: SEED,
        budget,
        eval_episodes: 5,
        solve: None,
        periodic,
        checkpoint: None,
    }
}

/// The greedy returns of a saved agent on `episodes` resets from `seed`.
fn replay_saved(
    env: &str,
    agent: &AgentConfig,
    saved: &[u8],
    seed: u64,
    episodes: usize,
) -> Vec<f64> {
    let mut env = make(env).unwrap();
    match agent {
        AgentConfig::Sarsa(cfg) => {
            let mut mem = vec![0.0f32; Sarsa::mem_len(cfg)];
            let mut sarsa = Sarsa::new(*cfg, &mut mem, 0).unwrap();
            sarsa.load(saved).unwrap();
            evaluate(&mut *env, &mut Discrete(sarsa), seed, episodes).unwrap()
        }
        _ => {
            let mut policy = PolicyLearner::load(saved, env.action_space()).unwrap();
            evaluate(&mut *env, &mut policy, seed, episodes).unwrap()
        }
    }
}

/// The run of `agent` without periodic evaluations, then with them,
/// after checking that training is untouched: the same episodes, the same
/// final agent, the same final evaluation.
fn with_and_without(
    env: &str,
    agent: &AgentConfig,
    budget: Budget,
    periodic: Periodic,
) -> (RunResult, RunResult) {
    let plain = run(
        &spec(env, agent.clone(), budget, None),
        &ProgressBar::hidden(),
    )
    .unwrap();
    let with = run(
        &spec(env, agent.clone(), budget, Some(periodic)),
        &ProgressBar::hidden(),
    )
    .unwrap();
    let key = |r: &RunResult| -> Vec<(u64, u32, Option<u64>)> {
        r.episodes
            .iter()
            .map(|e| (e.reward.to_bits(), e.steps, e.loss.map(f64::to_bits)))
            .collect()
    };
    assert_eq!(
        key(&plain),
        key(&with),
        "{env}: periodic evaluation changed training"
    );
    assert_eq!(plain.saved_agent, with.saved_agent);
    assert_eq!(plain.eval, with.eval);
    assert!(plain.evaluations.is_empty() && plain.best.is_none());
    (plain, with)
}

fn check(env: &str, agent: AgentConfig, budget: Budget, every_steps: u64) -> RunResult {
    let periodic = Periodic {
        every_steps,
        episodes: 3,
        seed: SEED + PERIODIC_SEED_OFFSET,
    };
    let (_, with) = with_and_without(env, &agent, budget, periodic);
    let spec = spec(env, agent.clone(), budget, Some(periodic));

    // One evaluation after the episode that crosses each multiple of the
    // interval, and one at the end.
    let evals = &with.evaluations;
    let mut crossings = Vec::new();
    let (mut total, mut next) = (0u64, every_steps);
    for (i, e) in with.episodes.iter().enumerate() {
        total += u64::from(e.steps);
        if total >= next {
            crossings.push((total, i + 1));
            next = (total / every_steps + 1) * every_steps;
        }
    }
    if crossings.last().map(|c| c.0) != Some(total) {
        crossings.push((total, with.episodes.len()));
    }
    let at: Vec<(u64, usize)> = evals.iter().map(|e| (e.steps, e.episodes)).collect();
    assert_eq!(at, crossings, "{env}: evaluation points");
    assert!(evals.len() >= 3, "{env}: only {} evaluations", evals.len());

    // The best is the first of the highest means, and the agent kept is
    // the one evaluated then: replayed on the periodic episodes it gives
    // that evaluation's mean, bit for bit.
    let best = with.best.as_ref().expect("a best agent");
    let top = evals
        .iter()
        .map(|e| e.mean)
        .fold(f64::NEG_INFINITY, f64::max);
    let first_top = evals.iter().position(|e| e.mean == top).unwrap();
    assert_eq!(best.index, first_top, "{env}: best index");
    let replayed = replay_saved(env, &agent, &best.saved, periodic.seed, periodic.episodes);
    assert_eq!(
        mean(&replayed).to_bits(),
        evals[best.index].mean.to_bits(),
        "{env}"
    );
    // Its final score is on the final evaluation's episodes.
    let final_seed = SEED + rlcore_harness::experiments::run::EVAL_SEED_OFFSET;
    let scored = replay_saved(env, &agent, &best.saved, final_seed, spec.eval_episodes);
    assert_eq!(
        scored, best.eval,
        "{env}: the best agent's final evaluation"
    );
    with
}

#[test]
fn dqn_periodic_evaluation_keeps_the_best_agent_without_changing_training() {
    let r = check(
        "CartPole-v1",
        AgentConfig::Dqn(presets::fast_cartpole_dqn()),
        Budget::Episodes(60),
        500,
    );
    // The kept agent differs from the final one unless the last was best.
    let best = r.best.as_ref().unwrap();
    if best.index + 1 < r.evaluations.len() {
        assert_ne!(Some(&best.saved), r.saved_agent.as_ref());
    }
}

#[test]
fn sarsa_periodic_evaluation_keeps_the_best_agent_without_changing_training() {
    check(
        "MountainCar-v0",
        AgentConfig::Sarsa(SarsaConfig::MOUNTAIN_CAR_TILES),
        Budget::Episodes(12),
        500,
    );
}

#[test]
fn td3_periodic_evaluation_keeps_the_best_agent_without_changing_training() {
    let cfg = presets::rltools_td3(3, 1, ActionBounds::symmetric(1, 2.0));
    check(
        "Pendulum-v1",
        AgentConfig::Td3(cfg),
        Budget::Steps(1_500),
        400,
    );
}

#[test]
fn sac_periodic_evaluation_keeps_the_best_agent_without_changing_training() {
    let cfg = presets::small_sac(3, 1, ActionBounds::symmetric(1, 2.0));
    check(
        "Pendulum-v1",
        AgentConfig::Sac(cfg),
        Budget::Steps(1_000),
        400,
    );
}

/// BipedalWalker's port keeps one `b2World` across resets, as Gymnasium
/// does, so an episode's numbers depend on the episodes run on the same
/// environment before it: evaluations on a shared environment would
/// change the final evaluation. Each runs on a new one.
#[test]
fn bipedal_walker_evaluations_do_not_change_the_final_one() {
    let cfg = presets::rltools_td3(24, 4, ActionBounds::symmetric(4, 1.0));
    check(
        "BipedalWalker-v3",
        AgentConfig::Td3(cfg),
        Budget::Steps(4_000),
        300,
    );
}

#[test]
fn a_zero_interval_is_an_error_not_a_panic() {
    for (every_steps, episodes) in [(0, 3), (100, 0)] {
        let periodic = Some(Periodic {
            every_steps,
            episodes,
            seed: 0,
        });
        let s = spec(
            "CartPole-v1",
            AgentConfig::Random,
            Budget::Episodes(2),
            periodic,
        );
        let err = run(&s, &ProgressBar::hidden()).unwrap_err();
        assert!(err.contains("at least 1"), "{err}");
    }
}

/// PPO over 8 environments in lockstep, normalising its observations:
/// evaluations after the round that crosses each multiple of the
/// interval and at the end, training untouched, and the saved agents
/// (`agent.rlc`, `best.rlc`) whole checkpoints that evaluate as the agent
/// did, since the actor alone would act on raw observations.
#[test]
fn ppo_in_lockstep_evaluates_periodically_and_saves_its_statistics() {
    let mut cfg = presets::zoo_cartpole_ppo();
    cfg.obs_norm = Some(rlcore::agents::ppo::ObsNorm::default());
    let agent = AgentConfig::Ppo(cfg);
    let (budget, every_steps) = (Budget::Steps(2_560), 600);
    let periodic = Periodic {
        every_steps,
        episodes: 3,
        seed: SEED + PERIODIC_SEED_OFFSET,
    };
    let (plain, with) = with_and_without("CartPole-v1", &agent, budget, periodic);

    // Rounds of 8 steps: 600 is crossed at 600, 1,200 at 1,200, 1,800 at
    // 1,800, 2,400 at 2,400, and training ends at 2,560.
    let at: Vec<u64> = with.evaluations.iter().map(|e| e.steps).collect();
    assert_eq!(at, [600, 1_200, 1_800, 2_400, 2_560]);
    assert!(with
        .evaluations
        .windows(2)
        .all(|w| w[0].episodes <= w[1].episodes));

    // agent.rlc is the checkpoint, and it evaluates as the agent did.
    let saved = plain.saved_agent.as_ref().unwrap();
    let kind = rlcore::persist::inspect(saved).unwrap().kind;
    assert_eq!(kind, rlcore::persist::SavedKind::PpoCheckpoint);
    let final_seed = SEED + rlcore_harness::experiments::run::EVAL_SEED_OFFSET;
    let mut env = make("CartPole-v1").unwrap();
    let again = evaluate_saved(&agent, saved, &mut *env, final_seed, 5).unwrap();
    assert_eq!(again, plain.eval);

    // The best agent: chosen on the periodic episodes, scored on the final.
    let best = with.best.as_ref().unwrap();
    let top = with
        .evaluations
        .iter()
        .map(|e| e.mean)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(with.evaluations[best.index].mean, top);
    let replayed = evaluate_saved(&agent, &best.saved, &mut *env, periodic.seed, 3).unwrap();
    assert_eq!(
        mean(&replayed).to_bits(),
        with.evaluations[best.index].mean.to_bits()
    );
    let scored = evaluate_saved(&agent, &best.saved, &mut *env, final_seed, 5).unwrap();
    assert_eq!(scored, best.eval);
}
