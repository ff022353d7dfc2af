//! The Gymnasium bridge against live Gymnasium: the ports give the same
//! bits as Gymnasium for fresh seeds, and a subprocess that crashes, hangs,
//! raises or is missing its packages is reported and cleaned up.
//!
//! These tests need a Python with `gymnasium==1.4.0` (and `ale-py==0.12.1`
//! for Breakout, `box2d` for the Box2D environments): `RLCORE_PYTHON`, or
//! `python3`. Without one, each prints `skipped: ...` and passes. The seeds
//! are new on every run (printed; `RLCORE_BRIDGE_SEED=N` repeats one).

use std::io::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use rlcore_harness::envs::gym_bridge::{BridgeErrorKind, BridgeOptions, GymBridge};
use rlcore_harness::envs::{make, Action, Env, MakeError, Space};
use rlcore_harness::np_random::NumpyGenerator;

fn python() -> PathBuf {
    BridgeOptions::from_env()
        .expect("RLCORE_PYTHON and RLCORE_GYM_TIMEOUT_S are valid")
        .python
}

/// Whether `python` can import every module of `modules`.
fn imports(python: &Path, modules: &str) -> bool {
    Command::new(python)
        .args(["-c", &format!("import {modules}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The interpreter if it has Gymnasium (and `extra`), else prints why the
/// test is skipped.
fn gymnasium_python(test: &str, extra: &str) -> Option<PathBuf> {
    let python = python();
    let modules = if extra.is_empty() {
        "gymnasium".to_string()
    } else {
        format!("gymnasium, {extra}")
    };
    if imports(&python, &modules) {
        Some(python)
    } else {
        println!(
            "skipped: {test}: `{}` cannot import {modules} (set RLCORE_PYTHON, or: {})",
            python.display(),
            rlcore_harness::envs::gym_bridge::INSTALL_COMMAND
        );
        None
    }
}

/// Seeds nobody recorded: from the clock, or `RLCORE_BRIDGE_SEED`.
fn fresh_seeds(count: u64) -> Vec<u64> {
    if let Ok(seed) = std::env::var("RLCORE_BRIDGE_SEED") {
        return vec![seed.parse().expect("RLCORE_BRIDGE_SEED is an integer")];
    }
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    let mut rng = NumpyGenerator::new(nanos);
    (0..count)
        .map(|_| rng.integers(0, 1 << 31) as u64)
        .collect()
}

/// A random action for `space`, drawn from `rng` (not the env's stream).
fn random_action<'a>(space: &Space, rng: &mut NumpyGenerator, buf: &'a mut Vec<f32>) -> Action<'a> {
    match space {
        Space::Discrete { n } => Action::Discrete(rng.integers(0, *n as i64) as usize),
        Space::Box { low, high } => {
            buf.clear();
            buf.extend(
                low.iter()
                    .zip(high)
                    .map(|(&lo, &hi)| rng.uniform(lo, hi) as f32),
            );
            Action::Continuous(buf)
        }
    }
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Two episodes from `seed` on the port and through the bridge: the first
/// from `reset(seed=seed)`, the second from a plain `reset()` (the port's
/// generator carries on, as Gymnasium's `np_random` does); returns the
/// steps compared. Both objects are reused across seeds, in step: a Box2D
/// world keeps state across resets, in Gymnasium as in the ports.
fn compare_episodes(id: &str, port: &mut dyn Env, bridge: &mut GymBridge, seed: u64) -> usize {
    assert_eq!(port.observation_space(), bridge.observation_space(), "{id}");
    assert_eq!(port.action_space(), bridge.action_space(), "{id}");
    let dim = port.observation_space().dim();
    let (mut ours, mut theirs) = (vec![0.0; dim], vec![0.0; dim]);
    let mut rng = NumpyGenerator::new(seed);
    let mut actions = NumpyGenerator::new(seed ^ 0x5eed);
    let mut buf = Vec::new();
    let space = port.action_space();
    let mut compared = 0;
    for episode in 0..2 {
        let at = |step: &str| format!("{id} seed {seed} episode {episode} {step}");
        port.reset(&mut rng, &mut ours);
        bridge
            .try_reset((episode == 0).then_some(seed), &mut theirs)
            .unwrap();
        assert!(
            same_bits(&ours, &theirs),
            "{}: port {ours:?}, Gymnasium {theirs:?}",
            at("reset")
        );
        for t in 0.. {
            let action = random_action(&space, &mut actions, &mut buf);
            let a = port.step(action, &mut rng, &mut ours);
            let b = bridge.try_step(action, &mut theirs).unwrap();
            let step = format!("step {t} ({action:?})");
            assert!(
                same_bits(&ours, &theirs),
                "{}: port {ours:?}, Gymnasium {theirs:?}",
                at(&step)
            );
            assert_eq!(
                a.reward.to_bits(),
                b.reward.to_bits(),
                "{}: reward {} vs {}",
                at(&step),
                a.reward,
                b.reward
            );
            assert_eq!(
                (a.terminated, a.truncated),
                (b.terminated, b.truncated),
                "{}: flags",
                at(&step)
            );
            compared += 1;
            if a.terminated || a.truncated {
                break;
            }
        }
    }
    compared
}

#[test]
fn ports_match_live_gymnasium_for_fresh_seeds() {
    let Some(_) = gymnasium_python("ports against live Gymnasium", "") else {
        return;
    };
    let box2d = imports(&python(), "Box2D");
    let seeds = fresh_seeds(3);
    for id in [
        "CartPole-v1",
        "MountainCar-v0",
        "MountainCarContinuous-v0",
        "Pendulum-v1",
        "Acrobot-v1",
        "LunarLander-v3",
        "LunarLanderContinuous-v3",
        "BipedalWalker-v3",
    ] {
        if (id.contains("Lunar") || id.contains("Bipedal")) && !box2d {
            println!("skipped: {id}: no Box2D in Python (pip install \"gymnasium[box2d]==1.4.0\")");
            continue;
        }
        let mut bridge = GymBridge::new(&format!("gym:{id}")).unwrap();
        let mut port = make(id).unwrap();
        for &seed in &seeds {
            let steps = compare_episodes(id, port.as_mut(), &mut bridge, seed);
            println!("{id} seed {seed}: 2 episodes, {steps} steps, every bit equal");
        }
    }
}

#[test]
fn env_reset_seeds_gymnasium_from_the_callers_generator() {
    let Some(_) = gymnasium_python("bridge seeding", "") else {
        return;
    };
    // Env::reset draws rng.integers(0, 2**63 - 1) and resets with it.
    let mut bridged = make("gym:CartPole-v1").unwrap();
    assert_eq!(bridged.id(), "gym:CartPole-v1");
    let mut obs = [0.0; 4];
    bridged.reset(&mut NumpyGenerator::new(11), &mut obs);
    let drawn = NumpyGenerator::new(11).integers(0, i64::MAX) as u64;
    let mut want = [0.0; 4];
    make("CartPole-v1")
        .unwrap()
        .reset(&mut NumpyGenerator::new(drawn), &mut want);
    assert!(same_bits(&obs, &want), "{obs:?} vs {want:?}");
    // A fresh generator from the same seed replays the same episode.
    let mut again = [0.0; 4];
    bridged.reset(&mut NumpyGenerator::new(11), &mut again);
    assert!(same_bits(&obs, &again));
    bridged.reset(&mut NumpyGenerator::new(12), &mut again);
    assert!(!same_bits(&obs, &again), "another seed, another episode");
}

#[test]
fn breakout_ram_comes_through_as_its_bytes_and_replays_from_a_seed() {
    let Some(_) = gymnasium_python("Breakout RAM", "ale_py") else {
        return;
    };
    let spec = "gym:Breakout-v0,obs_type=ram";
    let mut a = GymBridge::new(spec).unwrap();
    let mut b = GymBridge::new(spec).unwrap();
    assert_eq!(a.gymnasium_id(), "Breakout-v0");
    assert_eq!(a.observation_dtype(), "uint8");
    assert_eq!(a.observation_shape(), &[128]);
    assert_eq!(
        a.observation_space(),
        Space::Box {
            low: vec![0.0; 128],
            high: vec![255.0; 128]
        }
    );
    assert_eq!(a.action_space(), Space::Discrete { n: 4 });
    let seed = fresh_seeds(1)[0];
    let (mut oa, mut ob) = (vec![0.0; 128], vec![0.0; 128]);
    a.try_reset(Some(seed), &mut oa).unwrap();
    b.try_reset(Some(seed), &mut ob).unwrap();
    let mut actions = NumpyGenerator::new(seed);
    let (mut total, mut changed) = (0.0, false);
    for _ in 0..2_000 {
        let action = Action::Discrete(actions.integers(0, 4) as usize);
        let before = oa.clone();
        let ra = a.try_step(action, &mut oa).unwrap();
        let rb = b.try_step(action, &mut ob).unwrap();
        assert_eq!(
            ra, rb,
            "seed {seed}: sticky actions and frame skips come from the seed"
        );
        assert!(same_bits(&oa, &ob), "seed {seed}");
        assert!(oa
            .iter()
            .all(|&v| v.fract() == 0.0 && (0.0..=255.0).contains(&v)));
        changed |= before != oa;
        total += ra.reward;
        if ra.terminated || ra.truncated {
            break;
        }
    }
    assert!(changed, "the RAM changes as the game runs");
    println!("Breakout-v0 RAM, seed {seed}: random actions scored {total}");
}

/// Whether process `pid` still exists (a zombie counts: not reaped).
fn process_exists(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

fn signal(pid: u32, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &pid.to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
}

#[test]
fn a_killed_subprocess_is_reported_and_reaped() {
    let Some(_) = gymnasium_python("killed subprocess", "") else {
        return;
    };
    let mut bridge = GymBridge::new("gym:CartPole-v1").unwrap();
    let mut obs = [0.0; 4];
    bridge.try_reset(Some(1), &mut obs).unwrap();
    let pid = bridge.pid().unwrap();
    signal(pid, "KILL");
    let e = bridge.try_step(Action::Discrete(0), &mut obs).unwrap_err();
    assert_eq!(e.kind, BridgeErrorKind::Exited, "{e}");
    assert!(e.to_string().contains("ended (signal: 9"), "{e}");
    assert_eq!(bridge.pid(), None);
    assert!(!cfg!(target_os = "linux") || !process_exists(pid), "reaped");
    let again = bridge.try_reset(None, &mut obs).unwrap_err();
    assert_eq!(again.kind, BridgeErrorKind::Closed, "{again}");

    // Through the Env trait, which has no error channel: a panic with the
    // message, after the subprocess is gone.
    let mut bridge = GymBridge::new("gym:CartPole-v1").unwrap();
    bridge.reset(&mut NumpyGenerator::new(0), &mut obs);
    let pid = bridge.pid().unwrap();
    signal(pid, "KILL");
    let panic = catch_unwind(AssertUnwindSafe(|| {
        bridge.step(Action::Discrete(1), &mut NumpyGenerator::new(0), &mut obs)
    }))
    .unwrap_err();
    let message = panic.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(message.contains("the Python subprocess ended"), "{message}");
    assert!(
        !cfg!(target_os = "linux") || !process_exists(pid),
        "reaped before the panic"
    );
}

#[test]
fn a_hung_subprocess_times_out_and_is_killed() {
    let Some(python) = gymnasium_python("hung subprocess", "") else {
        return;
    };
    let options = BridgeOptions {
        python,
        step_timeout: Duration::from_millis(500),
        ..BridgeOptions::default()
    };
    let mut bridge = GymBridge::with_options("gym:CartPole-v1", options).unwrap();
    let mut obs = [0.0; 4];
    bridge.try_reset(Some(2), &mut obs).unwrap();
    let pid = bridge.pid().unwrap();
    signal(pid, "STOP");
    let start = Instant::now();
    let e = bridge.try_step(Action::Discrete(0), &mut obs).unwrap_err();
    let waited = start.elapsed();
    assert_eq!(e.kind, BridgeErrorKind::TimedOut, "{e}");
    assert!(e.to_string().contains("no reply within 0.5 s"), "{e}");
    assert!(waited >= Duration::from_millis(500), "{waited:?}");
    assert!(
        waited < Duration::from_secs(30),
        "{waited:?}: not waited on forever"
    );
    assert!(
        !cfg!(target_os = "linux") || !process_exists(pid),
        "killed and reaped"
    );
}

#[test]
fn dropping_the_bridge_ends_the_subprocess() {
    let Some(_) = gymnasium_python("drop", "") else {
        return;
    };
    let bridge = GymBridge::new("gym:MountainCar-v0").unwrap();
    let pid = bridge.pid().unwrap();
    assert!(!cfg!(target_os = "linux") || process_exists(pid));
    drop(bridge);
    assert!(!cfg!(target_os = "linux") || !process_exists(pid));
}

/// A shell script that runs `python` with its own folder first on
/// `PYTHONPATH`, so that the modules written there shadow or add to the
/// installed ones. The folder goes when this is dropped.
struct ScratchPython {
    dir: PathBuf,
    python: PathBuf,
}

impl ScratchPython {
    fn new(name: &str, python: &Path, modules: &[(&str, &str)]) -> ScratchPython {
        let dir = std::env::temp_dir().join(format!("rlcore-bridge-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (module, source) in modules {
            std::fs::write(dir.join(format!("{module}.py")), source).unwrap();
        }
        let wrapper = dir.join("python");
        let mut file = std::fs::File::create(&wrapper).unwrap();
        writeln!(
            file,
            "#!/bin/sh\nPYTHONPATH='{}' exec '{}' \"$@\"",
            dir.display(),
            python.display()
        )
        .unwrap();
        drop(file);
        let made_executable = Command::new("chmod").arg("+x").arg(&wrapper).status();
        assert!(made_executable.is_ok_and(|s| s.success()));
        ScratchPython {
            dir,
            python: wrapper,
        }
    }
}

impl Drop for ScratchPython {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn options_for(python: PathBuf) -> BridgeOptions {
    BridgeOptions {
        python,
        ..BridgeOptions::default()
    }
}

#[test]
fn missing_python_and_packages_say_what_to_install() {
    // No Python at all: no Python needed for this one.
    let e = GymBridge::with_options(
        "gym:CartPole-v1",
        options_for(PathBuf::from("/nonexistent/python3")),
    )
    .unwrap_err();
    assert_eq!(e.kind, BridgeErrorKind::PythonNotFound);
    assert!(e.to_string().contains("RLCORE_PYTHON"), "{e}");
    assert!(
        e.to_string()
            .contains("pip install \"gymnasium==1.4.0\" \"ale-py==0.12.1\""),
        "{e}"
    );

    let python = python();
    if !imports(&python, "sys") {
        println!(
            "skipped: missing packages: no Python at `{}`",
            python.display()
        );
        return;
    }
    // Gymnasium missing (shadowed by a module that fails to import).
    let no_gym = ScratchPython::new(
        "no-gymnasium",
        &python,
        &[(
            "gymnasium",
            "raise ImportError(\"No module named 'gymnasium'\", name='gymnasium')",
        )],
    );
    let e =
        GymBridge::with_options("gym:CartPole-v1", options_for(no_gym.python.clone())).unwrap_err();
    assert_eq!(e.kind, BridgeErrorKind::MissingPackage, "{e}");
    assert!(
        e.to_string()
            .contains("-m pip install \"gymnasium==1.4.0\""),
        "{e}"
    );

    if !imports(&python, "gymnasium") {
        println!(
            "skipped: missing ale-py: `{}` has no Gymnasium",
            python.display()
        );
        return;
    }
    // ale-py missing: Breakout is unknown, and the message says why.
    let no_ale = ScratchPython::new(
        "no-ale",
        &python,
        &[(
            "ale_py",
            "raise ImportError(\"No module named 'ale_py'\", name='ale_py')",
        )],
    );
    let e = GymBridge::with_options(
        "gym:Breakout-v0,obs_type=ram",
        options_for(no_ale.python.clone()),
    )
    .unwrap_err();
    assert_eq!(e.kind, BridgeErrorKind::UnknownEnv, "{e}");
    assert!(
        e.to_string().contains("pip install \"ale-py==0.12.1\""),
        "{e}"
    );

    // Through the registry, as `train --env` reaches it.
    match make("gym:NoSuchEnv-v0") {
        Err(MakeError::Bridge(e)) => assert_eq!(e.kind, BridgeErrorKind::UnknownEnv, "{e}"),
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("an unknown id made an environment"),
    }
}

#[test]
fn python_errors_are_reported_with_their_traceback() {
    let Some(python) = gymnasium_python("Python errors", "") else {
        return;
    };
    let e = GymBridge::with_options(
        "gym:CartPole-v1,no_such_argument=1",
        options_for(python.clone()),
    )
    .unwrap_err();
    assert_eq!(e.kind, BridgeErrorKind::MakeFailed, "{e}");
    assert!(e.to_string().contains("no_such_argument"), "{e}");

    let e = GymBridge::with_options("gym:Blackjack-v1", options_for(python.clone())).unwrap_err();
    assert_eq!(e.kind, BridgeErrorKind::UnsupportedSpace, "{e}");

    // An environment whose step raises (`module:Id` makes Gymnasium import
    // the module, which registers it).
    let boom = ScratchPython::new(
        "boom",
        &python,
        &[(
            "boom_env",
            "import gymnasium as gym\n\
             import numpy as np\n\
             class Boom(gym.Env):\n\
             \x20   observation_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)\n\
             \x20   action_space = gym.spaces.Discrete(2)\n\
             \x20   def reset(self, seed=None, options=None):\n\
             \x20       super().reset(seed=seed)\n\
             \x20       return np.zeros(2, np.float32), {}\n\
             \x20   def step(self, action):\n\
             \x20       raise RuntimeError('boom at step')\n\
             gym.register('Boom-v0', entry_point=Boom)\n",
        )],
    );
    let mut bridge =
        GymBridge::with_options("gym:boom_env:Boom-v0", options_for(boom.python.clone())).unwrap();
    let mut obs = [0.0; 2];
    bridge.try_reset(Some(0), &mut obs).unwrap();
    let pid = bridge.pid().unwrap();
    let e = bridge.try_step(Action::Discrete(1), &mut obs).unwrap_err();
    assert_eq!(e.kind, BridgeErrorKind::EnvException, "{e}");
    assert!(e.to_string().contains("RuntimeError: boom at step"), "{e}");
    assert!(!cfg!(target_os = "linux") || !process_exists(pid));

    // Misuse is refused on this side, without a round trip.
    let mut bridge = GymBridge::with_options("gym:CartPole-v1", options_for(python)).unwrap();
    let mut obs = [0.0; 4];
    bridge.try_reset(Some(0), &mut obs).unwrap();
    let e = bridge.try_step(Action::Discrete(2), &mut obs).unwrap_err();
    assert_eq!(e.kind, BridgeErrorKind::InvalidCall);
    let e = bridge.try_reset(None, &mut [0.0; 3]).unwrap_err();
    assert_eq!(e.kind, BridgeErrorKind::InvalidCall);
    assert!(
        bridge.try_step(Action::Discrete(1), &mut obs).is_ok(),
        "still usable"
    );
}

#[test]
fn malformed_specs_fail_before_python_starts() {
    for bad in ["gym:", "gym:CartPole-v1,a", "gym:CartPole-v1,a=1,a=2"] {
        let e =
            GymBridge::with_options(bad, options_for(PathBuf::from("/nonexistent"))).unwrap_err();
        assert_eq!(e.kind, BridgeErrorKind::InvalidSpec, "{bad}: {e}");
    }
}
