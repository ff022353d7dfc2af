//! Every classic-control episode recorded from Gymnasium 1.4.0, replayed on
//! the ports: the initial observation and state from the seed alone, then
//! every observation, reward and flag from the recorded actions.

mod common;

use rlcore_harness::envs::{make, Action, CartPole, Env};
use rlcore_harness::np_random::{NumpyGenerator, TapeSource};
use rlcore_harness::reference::Episode;

/// The tolerance for observations and rewards.
const TOLERANCE: f64 = 1e-6;

/// How close the port must come.
#[derive(Clone, Copy, PartialEq)]
enum Strictness {
    Tolerance,
    Bits,
}

fn assert_close(want: &[f64], got: &[f64], strictness: Strictness, what: &dyn Fn() -> String) {
    assert_eq!(want.len(), got.len(), "{}: length", what());
    for (j, (&w, &g)) in want.iter().zip(got).enumerate() {
        let ok = match strictness {
            Strictness::Tolerance => (w - g).abs() <= TOLERANCE,
            Strictness::Bits => w.to_bits() == g.to_bits(),
        };
        assert!(ok, "{}[{j}]: Gymnasium {w:?}, port {g:?}", what());
    }
}

/// Replays one episode and fails on the first difference.
fn replay(line: usize, episode: &Episode, strictness: Strictness) {
    let at = |what: &str| format!("{} seed {} (line {line}) {what}", episode.env, episode.seed);
    let mut env = make(&episode.env).unwrap();
    let mut obs = vec![0.0; env.observation_space().dim()];

    // The reset draws, fed from the recording, land in the recorded state.
    let mut tape = TapeSource::new(&episode.reset_tape);
    env.reset(&mut tape, &mut obs);
    tape.finish()
        .unwrap_or_else(|e| panic!("{}: {e}", at("reset")));
    let state0 = episode
        .state0
        .as_ref()
        .unwrap_or_else(|| panic!("{}: no state0", at("record")));
    assert_close(state0, env.state(), Strictness::Bits, &|| {
        at("state0 from reset_tape")
    });

    // The seed alone gives the same state and observation, through numpy's
    // generator.
    let mut rng = NumpyGenerator::new(episode.seed);
    env.reset(&mut rng, &mut obs);
    assert_close(state0, env.state(), strictness, &|| at("state0 from seed"));
    assert_close(&episode.obs0, &obs, strictness, &|| at("obs0 from seed"));

    let mut action_buffer = Vec::new();
    for (i, step) in episode.steps.iter().enumerate() {
        let action = step.action.to_action(&mut action_buffer);
        // Whatever the step draws must be what Gymnasium drew (nothing, for
        // these environments).
        let mut step_tape = TapeSource::new(&step.tape);
        let result = env.step(action, &mut step_tape, &mut obs);
        step_tape
            .finish()
            .unwrap_or_else(|e| panic!("{}: {e}", at(&format!("step {i} draws"))));
        assert_close(&step.obs, &obs, strictness, &|| {
            at(&format!("step {i} obs"))
        });
        assert_close(&[step.reward], &[result.reward], strictness, &|| {
            at(&format!("step {i} reward"))
        });
        assert_eq!(
            (result.terminated, result.truncated),
            (step.terminated, step.truncated),
            "{}: (terminated, truncated)",
            at(&format!("step {i}"))
        );
    }
    let last = episode
        .steps
        .last()
        .unwrap_or_else(|| panic!("{}: no steps", at("record")));
    assert!(
        last.terminated || last.truncated,
        "{}: recording does not end an episode",
        at("record")
    );
}

fn replay_all(env_id: &str, strictness: Strictness) -> usize {
    let episodes = common::episodes(env_id);
    for (line, episode) in &episodes {
        replay(*line, episode, strictness);
    }
    episodes.len()
}

#[test]
fn cartpole_v1_reference_episodes() {
    replay_all("CartPole-v1", Strictness::Tolerance);
}

#[test]
fn mountain_car_v0_reference_episodes() {
    replay_all("MountainCar-v0", Strictness::Tolerance);
}

#[test]
fn mountain_car_continuous_v0_reference_episodes() {
    replay_all("MountainCarContinuous-v0", Strictness::Tolerance);
}

#[test]
fn pendulum_v1_reference_episodes() {
    replay_all("Pendulum-v1", Strictness::Tolerance);
}

#[test]
fn acrobot_v1_reference_episodes() {
    replay_all("Acrobot-v1", Strictness::Tolerance);
}

/// Stricter than the issue asks: the ports reproduce Gymnasium to the bit.
#[test]
fn reference_episodes_are_bit_exact() {
    for env_id in [
        "CartPole-v1",
        "MountainCar-v0",
        "MountainCarContinuous-v0",
        "Pendulum-v1",
        "Acrobot-v1",
    ] {
        replay_all(env_id, Strictness::Bits);
    }
}

/// Three more episodes, recorded with the same tool (`tools/
/// record_reference.py --seeds 10-509`, lines for seeds 19 and 32 of
/// Pendulum-v1 and 93 of Acrobot-v1): the main set never meets a state where numpy's
/// `x ** 2` (libm `pow`) differs from `x * x`, and these do, so a port that
/// squares by multiplying fails here.
#[test]
fn episodes_where_numpy_pow_is_not_a_product_are_bit_exact() {
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gymnasium-1.4.0-extra");
    for env_id in ["Pendulum-v1", "Acrobot-v1"] {
        let path = dir.join(format!("{env_id}.jsonl"));
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let episodes = rlcore_harness::reference::parse_jsonl(&text).unwrap();
        assert!(!episodes.is_empty());
        for (line, episode) in &episodes {
            replay(*line, episode, Strictness::Bits);
        }
    }
}

/// CartPole-v0 is CartPole-v1 with a 200-step limit: the recorded balancing
/// episodes (which run to v1's 500) must agree for 200 steps and be
/// truncated, not terminated, at the 200th.
#[test]
fn cartpole_v0_truncates_at_200_steps() {
    let episodes = common::episodes("CartPole-v1");
    let balanced: Vec<_> = episodes
        .iter()
        .filter(|(_, e)| e.steps.len() >= 200)
        .collect();
    assert!(
        !balanced.is_empty(),
        "no CartPole-v1 episode lasts 200 steps"
    );
    for (line, episode) in balanced {
        let mut env = CartPole::v0();
        let mut obs = [0.0; 4];
        let mut rng = NumpyGenerator::new(episode.seed);
        env.reset(&mut rng, &mut obs);
        let mut buffer = Vec::new();
        for (i, step) in episode.steps.iter().take(200).enumerate() {
            let result = env.step(step.action.to_action(&mut buffer), &mut rng, &mut obs);
            assert_eq!(obs.as_slice(), step.obs.as_slice(), "line {line} step {i}");
            assert!(!result.terminated, "line {line} step {i}");
            assert_eq!(
                result.truncated,
                i == 199,
                "line {line} step {i}: truncated"
            );
        }
        // A reset starts the count again.
        env.reset(&mut rng, &mut obs);
        let result = env.step(Action::Discrete(0), &mut rng, &mut obs);
        assert!(
            !result.truncated,
            "line {line}: truncated right after reset"
        );
    }
}

/// Stepping past termination is undefined in Gymnasium but deterministic:
/// CartPole pays 0 from the second step after termination on.
#[test]
fn cartpole_pays_nothing_after_termination() {
    let (_, episode) = common::episodes("CartPole-v1")
        .into_iter()
        .find(|(_, e)| e.steps.last().is_some_and(|s| s.terminated))
        .expect("a CartPole-v1 episode that terminates");
    let mut env = CartPole::v1();
    let mut obs = [0.0; 4];
    let mut rng = NumpyGenerator::new(episode.seed);
    env.reset(&mut rng, &mut obs);
    let mut buffer = Vec::new();
    for step in &episode.steps {
        env.step(step.action.to_action(&mut buffer), &mut rng, &mut obs);
    }
    let after = env.step(Action::Discrete(0), &mut rng, &mut obs);
    assert!(after.terminated);
    assert_eq!(after.reward, 0.0);
}

/// A reset from the seeded generator consumes as many 64-bit draws as
/// Gymnasium's reset recorded numbers (all of them are `uniform` draws), so
/// the generator is left where Gymnasium's is.
#[test]
fn reset_leaves_the_generator_where_gymnasium_does() {
    for env_id in [
        "CartPole-v1",
        "MountainCar-v0",
        "MountainCarContinuous-v0",
        "Pendulum-v1",
        "Acrobot-v1",
    ] {
        for (line, episode) in common::episodes(env_id) {
            assert!(!episode.reset_tape.is_empty());
            let mut expected = NumpyGenerator::new(episode.seed);
            for _ in &episode.reset_tape {
                expected.random();
            }
            let mut rng = NumpyGenerator::new(episode.seed);
            let mut env = make(env_id).unwrap();
            let mut obs = vec![0.0; env.observation_space().dim()];
            env.reset(&mut rng, &mut obs);
            assert_eq!(
                rng.random(),
                expected.random(),
                "{env_id} line {line}: draws consumed by reset"
            );
        }
    }
}
