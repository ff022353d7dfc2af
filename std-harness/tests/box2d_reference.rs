//! Replays Gymnasium 1.4.0's recorded Box2D episodes on the ports and
//! requires the same bits: every observation, reward and flag.
//!
//! Two ways to drive the randomness:
//! - from the recorded draws (`reset_tape` and each step's `tape`), which
//!   tests the physics and the order of draws whatever the generator;
//! - from the seed, through the numpy-compatible generator, which also
//!   tests that `reset(seed)` means what it means in Gymnasium.
//!
//! Sources: `tests/data/gymnasium-1.4.0/` (Gymnasium's own recordings,
//! made by `tools/record_reference.py`: LunarLander-v3,
//! LunarLanderContinuous-v3, BipedalWalker-v3, fresh environment per
//! episode) and `tests/data/box2d_extra.jsonl` (made by
//! `tests/data/record_box2d_extra.py`: wind and turbulence, another gravity,
//! hardcore terrain, and several episodes on one environment object).

#[path = "box2d_common/mod.rs"]
mod common;

use common::{Draw, Episode, RecordedAction, Recorder, TapeSource};
use rlcore_harness::envs::bipedal_walker::BipedalWalker;
use rlcore_harness::envs::lunar_lander::{LunarLander, LunarLanderConfig};
use rlcore_harness::envs::{Action, Env, RandomSource};
use serde_json::Value;

/// The environment Gymnasium's `gym.make(id, **kwargs)` gives.
fn make(id: &str, kwargs: &Value) -> Box<dyn Env> {
    match id {
        "LunarLander-v3" | "LunarLanderContinuous-v3" => {
            Box::new(make_lander(id, kwargs).expect("recorded configurations are valid"))
        }
        "BipedalWalker-v3" => Box::new(BipedalWalker::new(
            kwargs.get("hardcore").and_then(Value::as_bool) == Some(true),
        )),
        "BipedalWalkerHardcore-v3" => Box::new(BipedalWalker::new(true)),
        other => panic!("not a Box2D id: {other}"),
    }
}

fn as_action(a: &RecordedAction) -> Action<'_> {
    match a {
        RecordedAction::Discrete(i) => Action::Discrete(*i),
        RecordedAction::Continuous(v) => Action::Continuous(v),
    }
}

fn first_difference(ours: &[f64], theirs: &[f64]) -> String {
    for (i, (a, b)) in ours.iter().zip(theirs).enumerate() {
        if a.to_bits() != b.to_bits() {
            return format!("obs[{i}] = {a:e}, Gymnasium {b:e} (difference {:e})", a - b);
        }
    }
    format!("lengths {} and {}", ours.len(), theirs.len())
}

/// Where randomness comes from in a replay.
enum Randomness {
    /// Each reset and step gets exactly its recorded draws.
    Tape,
    /// One generator seeded as `reset(seed=episode.seed)`; its draws must
    /// equal the recorded ones.
    Seed,
}

/// Replays `ep` on `env`; the first disagreement, if any.
fn replay(env: &mut dyn Env, ep: &Episode, randomness: &Randomness) -> Result<(), String> {
    let dim = env.observation_space().dim();
    let mut obs = vec![0.0; dim];
    let mut seeded = Recorder {
        inner: common::seeded(ep.seed),
        log: Vec::new(),
    };
    match randomness {
        Randomness::Tape => {
            let mut tape =
                TapeSource::new(&ep.reset_tape, format!("{} seed {} reset", ep.env, ep.seed));
            env.reset(&mut tape, &mut obs);
            if !tape.finished() {
                return Err(format!(
                    "reset drew {} of the {} recorded numbers",
                    tape.used(),
                    ep.reset_tape.len()
                ));
            }
        }
        Randomness::Seed => {
            env.reset(&mut seeded, &mut obs);
            check_draws(&seeded.log, &ep.reset_tape, "reset")?;
            seeded.log.clear();
        }
    }
    if !common::same_bits(&obs, &ep.obs0) {
        return Err(format!("reset: {}", first_difference(&obs, &ep.obs0)));
    }
    for (t, step) in ep.steps.iter().enumerate() {
        let r = match randomness {
            Randomness::Tape => {
                let mut tape =
                    TapeSource::new(&step.tape, format!("{} seed {} step {t}", ep.env, ep.seed));
                let r = env.step(as_action(&step.action), &mut tape, &mut obs);
                if !tape.finished() {
                    return Err(format!(
                        "step {t} drew {} of {} numbers",
                        tape.used(),
                        step.tape.len()
                    ));
                }
                r
            }
            Randomness::Seed => {
                let r = env.step(
                    as_action(&step.action),
                    &mut seeded as &mut dyn RandomSource,
                    &mut obs,
                );
                check_draws(&seeded.log, &step.tape, &format!("step {t}"))?;
                seeded.log.clear();
                r
            }
        };
        if !common::same_bits(&obs, &step.obs) {
            return Err(format!("step {t}: {}", first_difference(&obs, &step.obs)));
        }
        if r.reward.to_bits() != step.reward.to_bits() {
            return Err(format!(
                "step {t}: reward {:e}, Gymnasium {:e}",
                r.reward, step.reward
            ));
        }
        if (r.terminated, r.truncated) != (step.terminated, step.truncated) {
            return Err(format!(
                "step {t}: terminated/truncated {:?}, Gymnasium {:?}",
                (r.terminated, r.truncated),
                (step.terminated, step.truncated)
            ));
        }
    }
    Ok(())
}

fn check_draws(ours: &[Draw], theirs: &[Draw], when: &str) -> Result<(), String> {
    if ours == theirs {
        Ok(())
    } else {
        let at = ours
            .iter()
            .zip(theirs)
            .position(|(a, b)| a != b)
            .unwrap_or(ours.len().min(theirs.len()));
        Err(format!(
            "{when}: draw {at} differs (ours {:?}, Gymnasium {:?}; {} and {} draws)",
            ours.get(at),
            theirs.get(at),
            ours.len(),
            theirs.len()
        ))
    }
}

/// Replays every episode of a reference file, each on a new environment
/// (as the recorder made a new one for each), and requires all to match.
fn replay_file(file: &str, randomness: Randomness) {
    let episodes = common::load(&common::reference_dir().join(file));
    assert!(!episodes.is_empty(), "{file} holds no episodes");
    let mut failures = Vec::new();
    let mut steps = 0;
    for ep in &episodes {
        let mut env = make(&ep.env, &Value::Null);
        match replay(env.as_mut(), ep, &randomness) {
            Ok(()) => steps += ep.steps.len(),
            Err(why) => failures.push(format!(
                "{} seed {} ({}): {why}",
                ep.env, ep.seed, ep.policy
            )),
        }
    }
    println!(
        "{file}: {} of {} episodes exact ({steps} steps)",
        episodes.len() - failures.len(),
        episodes.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn lunar_lander_episodes_are_exact_from_recorded_draws() {
    replay_file("LunarLander-v3.jsonl", Randomness::Tape);
}

#[test]
fn lunar_lander_continuous_episodes_are_exact_from_recorded_draws() {
    replay_file("LunarLanderContinuous-v3.jsonl", Randomness::Tape);
}

#[test]
fn bipedal_walker_episodes_are_exact_from_recorded_draws() {
    replay_file("BipedalWalker-v3.jsonl", Randomness::Tape);
}

#[test]
fn lunar_lander_episodes_are_exact_from_the_seed() {
    replay_file("LunarLander-v3.jsonl", Randomness::Seed);
}

#[test]
fn lunar_lander_continuous_episodes_are_exact_from_the_seed() {
    replay_file("LunarLanderContinuous-v3.jsonl", Randomness::Seed);
}

#[test]
fn bipedal_walker_episodes_are_exact_from_the_seed() {
    replay_file("BipedalWalker-v3.jsonl", Randomness::Seed);
}

/// Wind, turbulence, gravity, hardcore terrain and consecutive episodes on
/// one environment object (tests/data/box2d_extra.jsonl).
#[test]
fn extra_recordings_are_exact() {
    let episodes = common::load(&common::data_dir().join("box2d_extra.jsonl"));
    assert!(
        episodes.len() >= 20,
        "box2d_extra.jsonl holds {} episodes",
        episodes.len()
    );
    let mut failures = Vec::new();
    let mut current: Option<(u64, Box<dyn Env>)> = None;
    let mut consecutive = 0;
    for ep in &episodes {
        let instance = ep.instance.expect("extra recordings name their instance");
        let reuse = matches!(&current, Some((i, _)) if *i == instance);
        if reuse {
            consecutive += 1;
        } else {
            current = Some((instance, make(&ep.env, &ep.kwargs)));
        }
        let env = &mut current.as_mut().expect("set above").1;
        for randomness in [Randomness::Tape] {
            if let Err(why) = replay(env.as_mut(), ep, &randomness) {
                failures.push(format!(
                    "{} {} seed {} ({}, instance {instance}): {why}",
                    ep.env, ep.kwargs, ep.seed, ep.policy
                ));
            }
        }
    }
    assert!(
        consecutive >= 4,
        "the file should hold episodes that reuse an environment"
    );
    println!(
        "box2d_extra.jsonl: {} of {} episodes exact ({consecutive} on a reused environment)",
        episodes.len() - failures.len(),
        episodes.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The same extra recordings, driven from the seed.
#[test]
fn extra_recordings_are_exact_from_the_seed() {
    let episodes = common::load(&common::data_dir().join("box2d_extra.jsonl"));
    let mut failures = Vec::new();
    let mut current: Option<(u64, Box<dyn Env>)> = None;
    for ep in &episodes {
        let instance = ep.instance.expect("extra recordings name their instance");
        if !matches!(&current, Some((i, _)) if *i == instance) {
            current = Some((instance, make(&ep.env, &ep.kwargs)));
        }
        let env = &mut current.as_mut().expect("set above").1;
        if let Err(why) = replay(env.as_mut(), ep, &Randomness::Seed) {
            failures.push(format!("{} {} seed {}: {why}", ep.env, ep.kwargs, ep.seed));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn points(v: &Value) -> Vec<(f64, f64)> {
    v.as_array()
        .expect("a list of points")
        .iter()
        .map(|p| (p[0].as_f64().expect("x"), p[1].as_f64().expect("y")))
        .collect()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("a list")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// The terrain reset builds, which observations show only where the lander
/// or the lidar reaches it: LunarLander's polyline (its first point uses
/// Python's `height[-1]`), BipedalWalker's profile (with hardcore
/// obstacles) and its clouds, all bit for bit.
#[test]
fn reset_builds_gymnasiums_terrain_and_clouds() {
    let episodes = common::load(&common::data_dir().join("box2d_extra.jsonl"));
    let mut checked = 0;
    for ep in &episodes {
        let mut tape = TapeSource::new(&ep.reset_tape, format!("{} seed {}", ep.env, ep.seed));
        if ep.env.starts_with("LunarLander") {
            let mut env = match make_lander(&ep.env, &ep.kwargs) {
                Some(env) => env,
                None => continue,
            };
            let mut obs = [0.0; 8];
            env.reset(&mut tape, &mut obs);
            let ours = env.terrain().expect("reset builds terrain").to_vec();
            assert_eq!(ours.len(), 11);
            let theirs = points(&ep.terrain);
            assert!(
                ours.iter()
                    .zip(&theirs)
                    .all(|(a, b)| a.0.to_bits() == b.0.to_bits() && a.1.to_bits() == b.1.to_bits()),
                "{} seed {}: terrain {ours:?}, Gymnasium {theirs:?}",
                ep.env,
                ep.seed
            );
        } else {
            let mut env = BipedalWalker::new(ep.env == "BipedalWalkerHardcore-v3");
            let mut obs = [0.0; 24];
            env.reset(&mut tape, &mut obs);
            let (x, y) = env.terrain_profile();
            assert_eq!(
                x,
                floats(&ep.terrain["x"]).as_slice(),
                "{} seed {}: terrain_x",
                ep.env,
                ep.seed
            );
            assert_eq!(
                y,
                floats(&ep.terrain["y"]).as_slice(),
                "{} seed {}: terrain_y",
                ep.env,
                ep.seed
            );
            let clouds: Vec<Vec<(f64, f64)>> = env.clouds().map(|c| c.to_vec()).collect();
            let theirs: Vec<Vec<(f64, f64)>> = ep.terrain["clouds"]
                .as_array()
                .expect("clouds")
                .iter()
                .map(points)
                .collect();
            assert_eq!(clouds, theirs, "{} seed {}: clouds", ep.env, ep.seed);
        }
        checked += 1;
    }
    assert!(checked >= 20, "checked {checked} terrains");
}

fn make_lander(id: &str, kwargs: &Value) -> Option<LunarLander> {
    let base = LunarLanderConfig::default();
    let config = LunarLanderConfig {
        continuous: id == "LunarLanderContinuous-v3",
        gravity: kwargs
            .get("gravity")
            .and_then(Value::as_f64)
            .unwrap_or(base.gravity),
        enable_wind: kwargs
            .get("enable_wind")
            .and_then(Value::as_bool)
            .unwrap_or(false),
        wind_power: kwargs
            .get("wind_power")
            .and_then(Value::as_f64)
            .unwrap_or(base.wind_power),
        turbulence_power: kwargs
            .get("turbulence_power")
            .and_then(Value::as_f64)
            .unwrap_or(base.turbulence_power),
    };
    LunarLander::new(config).ok()
}
