//! Checkpoints of a run (`train --checkpoint-every`, `train --resume`): a
//! run stopped part-way and resumed must end with exactly the bits of one
//! that ran straight through, and a checkpoint that is missing, damaged or
//! of another run must be refused with a clear error.

use std::path::{Path, PathBuf};

use indicatif::ProgressBar;
use rlcore::agents::actor::ActionBounds;
use rlcore::agents::sarsa::SarsaConfig;
use rlcore_harness::experiments::agents::AgentConfig;
use rlcore_harness::experiments::presets;
use rlcore_harness::experiments::run::{
    run, CheckpointSpec, RunResult, RunSpec, PERIODIC_SEED_OFFSET,
};
use rlcore_harness::experiments::{Budget, Periodic, SolveCheck};

const SEED: u64 = 5;

/// A fresh directory for one test's checkpoints.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rlcore-resume-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn spec(
    env: &str,
    agent: &AgentConfig,
    budget: Budget,
    checkpoint: Option<CheckpointSpec>,
) -> RunSpec {
    RunSpec {
        env: env.into(),
        agent: agent.clone(),
        seed: SEED,
        budget,
        eval_episodes: 3,
        solve: None,
        periodic: Some(Periodic {
            every_steps: 300,
            episodes: 2,
            seed: SEED + PERIODIC_SEED_OFFSET,
        }),
        checkpoint,
    }
}

fn saving(dir: &Path, every: u64) -> Option<CheckpointSpec> {
    Some(CheckpointSpec {
        dir: dir.to_path_buf(),
        every_steps: Some(every),
        resume: false,
    })
}

fn resuming(dir: &Path) -> Option<CheckpointSpec> {
    Some(CheckpointSpec {
        dir: dir.to_path_buf(),
        every_steps: None,
        resume: true,
    })
}

/// Everything a run produced that its seed determines (not its times),
/// part by part, so that a failure names the first part that differs.
fn bits(r: &RunResult) -> Vec<(&'static str, String)> {
    let episodes: Vec<_> = r
        .episodes
        .iter()
        .map(|e| {
            (
                e.episode,
                e.reward.to_bits(),
                e.steps,
                e.loss.map(f64::to_bits),
            )
        })
        .collect();
    let evals: Vec<_> = r
        .evaluations
        .iter()
        .map(|e| {
            (
                e.steps,
                e.episodes,
                e.mean.to_bits(),
                e.std.to_bits(),
                e.min.to_bits(),
            )
        })
        .collect();
    let eval: Vec<u64> = r.eval.iter().map(|v| v.to_bits()).collect();
    let digest = |bytes: Option<&Vec<u8>>| {
        bytes.map(|b| {
            b.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &x| {
                (h ^ u64::from(x)).wrapping_mul(0x100_0000_01b3)
            })
        })
    };
    let best = r
        .best
        .as_ref()
        .map(|b| (b.index, digest(Some(&b.saved)), b.eval.clone()));
    let mut parts = vec![];
    for (i, e) in episodes.iter().enumerate() {
        parts.push(("episode", format!("{i}: {e:?}")));
    }
    parts.push(("episodes", format!("{}", episodes.len())));
    parts.push(("periodic evaluations", format!("{evals:?}")));
    parts.push(("final evaluation", format!("{eval:?}")));
    parts.push((
        "saved agent",
        format!("{:?}", digest(r.saved_agent.as_ref())),
    ));
    parts.push(("best agent", format!("{best:?}")));
    parts
}

fn assert_same(name: &str, a: &RunResult, b: &RunResult) {
    for ((what, x), (_, y)) in bits(a).iter().zip(bits(b).iter()) {
        assert_eq!(x, y, "{name}: the resumed run's {what} differs");
    }
    assert_eq!(
        bits(a).len(),
        bits(b).len(),
        "{name}: episode counts differ"
    );
}

/// Runs `budget` straight through, then again in two legs: to `first`
/// with checkpoints every `every` steps, and from the last checkpoint to
/// `budget`. Both must give the same bits.
fn check_resume(
    name: &str,
    env: &str,
    agent: AgentConfig,
    first: Budget,
    budget: Budget,
    every: u64,
) {
    let dir = scratch(name);
    let hidden = ProgressBar::hidden();
    let straight = run(&spec(env, &agent, budget, None), &hidden).unwrap();
    let leg1 = run(&spec(env, &agent, first, saving(&dir, every)), &hidden).unwrap();
    assert!(leg1.resumed_from.is_none());
    assert!(
        dir.join("checkpoint.json").exists(),
        "{name}: no checkpoint written"
    );
    let leg2 = run(&spec(env, &agent, budget, resuming(&dir)), &hidden).unwrap();
    let (episodes, steps) = leg2.resumed_from.expect("resumed");
    assert!(
        episodes > 0 && steps > 0 && steps <= leg1.env_steps,
        "{name}: {episodes} {steps}"
    );
    assert!(
        leg2.env_steps > leg1.env_steps,
        "{name}: the second leg trained nothing"
    );
    assert_same(name, &straight, &leg2);
    // One checkpoint's files only: the manifest, one agent, one best, and
    // for BipedalWalker one action history.
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let history = names.iter().filter(|n| n.starts_with("actions-")).count();
    let lockstep = matches!(&agent, AgentConfig::Ppo(cfg) if cfg.n_envs > 1);
    assert_eq!(
        (names.len(), history),
        if env.starts_with("BipedalWalker") || lockstep {
            (4, 1)
        } else {
            (3, 0)
        },
        "{name}: {names:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dqn_resumes_bit_for_bit_from_an_episode_budget() {
    // The first leg ends at an episode boundary, so its final checkpoint
    // is where the second leg starts.
    check_resume(
        "dqn",
        "CartPole-v1",
        AgentConfig::Dqn(presets::fast_cartpole_dqn()),
        Budget::Episodes(40),
        Budget::Episodes(70),
        400,
    );
}

#[test]
fn td3_resumes_bit_for_bit_after_a_cut_episode() {
    // Pendulum's episodes are 200 steps: the first leg's last episode is
    // cut at 1,100, so the second leg starts from the checkpoint at 1,000
    // and trains those steps again, uncut.
    let cfg = presets::rltools_td3(3, 1, ActionBounds::symmetric(1, 2.0));
    check_resume(
        "td3",
        "Pendulum-v1",
        AgentConfig::Td3(cfg),
        Budget::Steps(1_100),
        Budget::Steps(1_800),
        500,
    );
}

#[test]
fn sac_resumes_bit_for_bit() {
    let cfg = presets::small_sac(3, 1, ActionBounds::symmetric(1, 2.0));
    check_resume(
        "sac",
        "Pendulum-v1",
        AgentConfig::Sac(cfg),
        Budget::Steps(800),
        Budget::Steps(1_400),
        400,
    );
}

#[test]
fn ddpg_resumes_bit_for_bit() {
    let cfg = presets::small_ddpg(3, 1, ActionBounds::symmetric(1, 2.0));
    check_resume(
        "ddpg",
        "Pendulum-v1",
        AgentConfig::Ddpg(cfg),
        Budget::Steps(600),
        Budget::Steps(1_000),
        200,
    );
}

/// LunarLander builds a new `b2World` at every reset (as Gymnasium does),
/// so a Box2D environment resumes exactly without a replay.
#[test]
fn lunar_lander_resumes_bit_for_bit() {
    let mut cfg = presets::fast_cartpole_dqn();
    cfg.network = rlcore::nn::MlpShape::new(8)
        .dense(32, rlcore::nn::Activation::Relu)
        .dense(4, rlcore::nn::Activation::Linear);
    check_resume(
        "lunar",
        "LunarLander-v3",
        AgentConfig::Dqn(cfg),
        Budget::Steps(1_300),
        Budget::Steps(2_500),
        400,
    );
}

/// BipedalWalker keeps one `b2World`, whose broad phase remembers every
/// episode's bodies: its checkpoints keep the actions taken, and the
/// resumed run replays them on a new world before it continues.
#[test]
fn bipedal_walker_resumes_bit_for_bit_by_replaying_its_history() {
    let mut cfg = presets::rltools_td3(24, 4, ActionBounds::symmetric(4, 1.0));
    cfg.actor = rlcore::nn::MlpShape::new(24)
        .dense(16, rlcore::nn::Activation::Relu)
        .dense(4, rlcore::nn::Activation::Tanh);
    cfg.critic = rlcore::nn::CriticShape::Concat {
        state_dim: 24,
        trunk: rlcore::nn::MlpShape::new(28)
            .dense(16, rlcore::nn::Activation::Relu)
            .dense(1, rlcore::nn::Activation::Linear),
    };
    cfg.batch_size = 16;
    // Uniform actions first: the walker falls within the first leg, so its
    // checkpoints come after whole episodes.
    cfg.random_steps = 600;
    check_resume(
        "bipedal",
        "BipedalWalker-v3",
        AgentConfig::Td3(cfg),
        Budget::Steps(1_200),
        Budget::Steps(2_000),
        300,
    );
}

/// A history that does not reproduce the checkpoint's episodes is refused,
/// not trained on.
#[test]
fn a_damaged_action_history_is_refused() {
    let dir = scratch("history");
    let hidden = ProgressBar::hidden();
    let mut cfg = presets::rltools_td3(24, 4, ActionBounds::symmetric(4, 1.0));
    cfg.random_steps = 10_000;
    let agent = AgentConfig::Td3(cfg);
    let env = "BipedalWalker-v3";
    run(
        &spec(env, &agent, Budget::Steps(400), saving(&dir, 100)),
        &hidden,
    )
    .unwrap();
    let resume = spec(env, &agent, Budget::Steps(800), resuming(&dir));
    let file = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "bin"))
        .expect("an action history");
    let good = std::fs::read(&file).unwrap();
    let err = |bytes: &[u8]| {
        std::fs::write(&file, bytes).unwrap();
        run(&resume, &hidden).unwrap_err()
    };
    // Another action in the first step: another episode.
    let mut changed = good.clone();
    changed[..4].copy_from_slice(&(-0.75f32).to_le_bytes());
    let e = err(&changed);
    assert!(
        e.contains("replaying the checkpoint's action history"),
        "{e}"
    );
    // One step short, and a partial float.
    let e = err(&good[..good.len() - 16]);
    assert!(e.contains("not the"), "{e}");
    let e = err(&good[..good.len() - 1]);
    assert!(e.contains("whole number of floats"), "{e}");
    std::fs::write(&file, &good).unwrap();
    assert!(run(&resume, &hidden).unwrap().resumed_from.is_some());
    let _ = std::fs::remove_dir_all(&dir);
}

/// PPO's environments in lockstep are checkpointed between rounds, each
/// part-way through an episode, and resumed by replaying each one's
/// actions: CartPole with observation normalisation (the first leg's
/// budget ends inside a rollout), and Pendulum's Gaussian policy.
#[test]
fn ppo_in_lockstep_resumes_bit_for_bit() {
    let mut cfg = presets::zoo_cartpole_ppo();
    cfg.obs_norm = Some(rlcore::agents::ppo::ObsNorm::default());
    check_resume(
        "ppo-cartpole",
        "CartPole-v1",
        AgentConfig::Ppo(cfg),
        Budget::Steps(1_500),
        Budget::Steps(3_000),
        700,
    );
    let pendulum = presets::find("zoo-pendulum-ppo").unwrap().agent;
    check_resume(
        "ppo-pendulum",
        "Pendulum-v1",
        pendulum,
        Budget::Steps(3_000),
        Budget::Steps(9_000),
        1_000,
    );
}

/// A lockstep checkpoint whose environments do not replay to where it
/// says they stood is refused, and so is one resumed on another count of
/// environments or by a run on one.
#[test]
fn a_lockstep_checkpoint_that_does_not_replay_is_refused() {
    let dir = scratch("lockstep");
    let hidden = ProgressBar::hidden();
    let cfg = presets::zoo_cartpole_ppo();
    let agent = AgentConfig::Ppo(cfg);
    let env = "CartPole-v1";
    run(
        &spec(env, &agent, Budget::Steps(500), saving(&dir, 200)),
        &hidden,
    )
    .unwrap();
    let resume = spec(env, &agent, Budget::Steps(900), resuming(&dir));
    let file = dir.join("checkpoint.json");
    let good = std::fs::read_to_string(&file).unwrap();
    let err = |json: &str| {
        std::fs::write(&file, json).unwrap();
        run(&resume, &hidden).unwrap_err()
    };
    let mut manifest: serde_json::Value = serde_json::from_str(&good).unwrap();
    // The third environment's return nudged: its replay ends elsewhere.
    let lane = &mut manifest["progress"]["lanes"][2];
    let reward = lane["reward"].as_f64().unwrap();
    lane["reward"] = serde_json::json!(reward + 0.5);
    let e = err(&manifest.to_string());
    assert!(e.contains("resuming environment 7"), "{e}");
    assert!(e.contains("does not end where it stood"), "{e}");
    // Fewer environments than the run steps.
    let mut fewer: serde_json::Value = serde_json::from_str(&good).unwrap();
    let lanes = fewer["progress"]["lanes"].as_array_mut().unwrap();
    let gone = lanes.pop().unwrap();
    let steps = gone["steps"].as_u64().unwrap();
    let total = fewer["progress"]["total_steps"].as_u64().unwrap();
    fewer["progress"]["total_steps"] = serde_json::json!(total - steps);
    let e = err(&fewer.to_string());
    assert!(
        e.contains("does not add up") || e.contains("environments in lockstep"),
        "{e}"
    );
    std::fs::write(&file, &good).unwrap();
    // A run on one environment refuses it.
    let mut one = presets::zoo_cartpole_ppo();
    one.n_envs = 1;
    let single = spec(
        env,
        &AgentConfig::Ppo(one),
        Budget::Steps(900),
        resuming(&dir),
    );
    assert!(run(&single, &hidden).is_err());
    assert!(run(&resume, &hidden).unwrap().resumed_from.is_some());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sarsa_resumes_bit_for_bit() {
    check_resume(
        "sarsa",
        "MountainCar-v0",
        AgentConfig::Sarsa(SarsaConfig::MOUNTAIN_CAR_TILES),
        Budget::Episodes(6),
        Budget::Episodes(10),
        300,
    );
}

#[test]
fn a_solve_check_stops_a_resumed_run_where_it_stopped_the_straight_one() {
    let mut agent = presets::fast_cartpole_dqn();
    agent.learning_starts = 200;
    let agent = AgentConfig::Dqn(agent);
    let solve = Some(SolveCheck {
        every_steps: 500,
        episodes: 5,
        threshold: 150.0,
        seed: 77,
    });
    let with_solve = |budget, checkpoint| RunSpec {
        solve,
        ..spec("CartPole-v1", &agent, budget, checkpoint)
    };
    let dir = scratch("solve");
    let hidden = ProgressBar::hidden();
    let straight = run(&with_solve(Budget::Steps(40_000), None), &hidden).unwrap();
    let solved = straight.solved.expect("the straight run solves CartPole");
    run(
        &with_solve(Budget::Steps(solved.steps / 2), saving(&dir, 300)),
        &hidden,
    )
    .unwrap();
    let resumed = run(&with_solve(Budget::Steps(40_000), resuming(&dir)), &hidden).unwrap();
    assert_same("solve", &straight, &resumed);
    assert_eq!(resumed.solved.map(|s| s.steps), Some(solved.steps));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_checkpoints_are_refused_with_what_is_wrong() {
    let dir = scratch("bad");
    let hidden = ProgressBar::hidden();
    let agent = AgentConfig::Dqn(presets::fast_cartpole_dqn());
    let err = |spec: &RunSpec| run(spec, &hidden).unwrap_err();

    // Nothing there yet.
    let resume = spec("CartPole-v1", &agent, Budget::Episodes(20), resuming(&dir));
    assert!(
        err(&resume).contains("no checkpoint to resume"),
        "{}",
        err(&resume)
    );

    run(
        &spec(
            "CartPole-v1",
            &agent,
            Budget::Episodes(10),
            saving(&dir, 100),
        ),
        &hidden,
    )
    .unwrap();
    // Another seed, another agent: another run.
    let other_seed = RunSpec {
        seed: SEED + 1,
        ..resume.clone()
    };
    assert!(
        err(&other_seed).contains("another run"),
        "{}",
        err(&other_seed)
    );
    let mut other = presets::fast_cartpole_dqn();
    other.gamma = 0.9;
    let other_agent = spec(
        "CartPole-v1",
        &AgentConfig::Dqn(other),
        Budget::Episodes(20),
        resuming(&dir),
    );
    assert!(
        err(&other_agent).contains("another run"),
        "{}",
        err(&other_agent)
    );

    // A budget the checkpoint has already passed.
    let smaller = RunSpec {
        budget: Budget::Episodes(5),
        ..resume.clone()
    };
    assert!(
        err(&smaller).contains("past this run's budget"),
        "{}",
        err(&smaller)
    );

    // A damaged agent file: the checkpoint's CRC catches it.
    let manifest = std::fs::read_to_string(dir.join("checkpoint.json")).unwrap();
    let agent_file = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "ckpt"))
        .unwrap();
    let good = std::fs::read(&agent_file).unwrap();
    let mut bad = good.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 0x40;
    std::fs::write(&agent_file, &bad).unwrap();
    assert!(
        err(&resume).contains("restoring the checkpoint's agent"),
        "{}",
        err(&resume)
    );
    std::fs::write(&agent_file, &good).unwrap();

    // A damaged manifest, one whose steps do not add up, one that points
    // outside its directory.
    std::fs::write(dir.join("checkpoint.json"), &manifest[..manifest.len() / 2]).unwrap();
    assert!(
        err(&resume).contains("not a checkpoint"),
        "{}",
        err(&resume)
    );
    let steps = manifest.replacen("\"total_steps\": ", "\"total_steps\": 1", 1);
    std::fs::write(dir.join("checkpoint.json"), steps).unwrap();
    assert!(err(&resume).contains("does not add up"), "{}", err(&resume));
    let outside = manifest.replacen("\"agent_file\": \"", "\"agent_file\": \"../", 1);
    std::fs::write(dir.join("checkpoint.json"), outside).unwrap();
    assert!(err(&resume).contains("outside"), "{}", err(&resume));

    // Restored, it resumes.
    std::fs::write(dir.join("checkpoint.json"), &manifest).unwrap();
    assert!(run(&resume, &hidden).unwrap().resumed_from.is_some());
    let _ = std::fs::remove_dir_all(&dir);
}
