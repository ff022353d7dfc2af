//! `rlcore-harness replay`: re-run recorded Gymnasium episodes on the ports.
//!
//! Each episode of the input (the reference format, [`crate::reference`]) is
//! reset from its seed through [`NumpyGenerator`], so the initial state is
//! the port's own, and then driven by the recorded actions. The output file
//! holds the same episodes with the port's observations, rewards and flags;
//! the command prints, per environment, how many episodes matched (every
//! number within the tolerance, every flag equal) and how many of those were
//! bit-exact. Exit status: 0 if all matched, 1 if any did not, 2 if the input
//! could not be read or names an environment or action the ports do not have.

use std::collections::BTreeMap;
use std::fs;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use clap::Args;

use crate::envs::{make, StepResult};
use crate::np_random::NumpyGenerator;
use crate::reference::{parse_jsonl, Episode, Step};

/// Arguments of `rlcore-harness replay`.
#[derive(Args, Debug, Clone)]
pub struct ReplayArgs {
    /// Episodes in the reference format (JSON lines).
    #[arg(long)]
    pub input: PathBuf,
    /// Where to write the port's episodes, in the same format.
    #[arg(long)]
    pub output: PathBuf,
    /// Largest absolute difference in an observation or reward that still
    /// counts as a match.
    #[arg(long, default_value_t = 1e-6)]
    pub tolerance: f64,
}

/// How a replayed episode compares with the recording.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Every number equal to the bit, every flag equal.
    BitExact,
    /// Every flag equal, every number within the tolerance.
    Close {
        /// Largest absolute difference met.
        max_difference: f64,
    },
    /// Something differed: the first difference, described.
    Mismatch(String),
}

impl Outcome {
    /// Whether the episode counts as matched.
    pub fn matched(&self) -> bool {
        !matches!(self, Outcome::Mismatch(_))
    }
}

/// The port's run of one recorded episode.
#[derive(Clone, Debug)]
pub struct Replayed {
    /// The port's episode, in the reference format.
    pub port: Episode,
    /// How it compares with the recording.
    pub outcome: Outcome,
}

/// Re-runs `recorded` on the port from its seed and actions.
///
/// `Err` means the episode cannot be replayed at all: an unknown environment,
/// or an action outside the environment's action space.
pub fn replay_episode(recorded: &Episode, tolerance: f64) -> Result<Replayed, String> {
    let mut env = make(&recorded.env).map_err(|e| e.to_string())?;
    let action_space = env.action_space();
    let mut rng = NumpyGenerator::new(recorded.seed);
    let mut obs = vec![0.0; env.observation_space().dim()];
    env.reset(&mut rng, &mut obs);
    let state0 = (!env.state().is_empty()).then(|| env.state().to_vec());
    let obs0 = obs.clone();
    let mut steps = Vec::with_capacity(recorded.steps.len());
    let mut action_buffer = Vec::new();
    for (i, step) in recorded.steps.iter().enumerate() {
        let action = step.action.to_action(&mut action_buffer);
        if !action_space.accepts(&action) {
            return Err(format!(
                "step {i}: action {:?} is not in {}'s action space {action_space:?}",
                step.action, recorded.env
            ));
        }
        let StepResult {
            reward,
            terminated,
            truncated,
        } = env.step(action, &mut rng, &mut obs);
        steps.push(Step {
            action: step.action.clone(),
            obs: obs.clone(),
            reward,
            terminated,
            truncated,
            tape: Vec::new(),
        });
    }
    let port = Episode {
        env: recorded.env.clone(),
        seed: recorded.seed,
        policy: recorded.policy.clone(),
        obs0,
        // The port draws from the seeded generator, not from a tape.
        reset_tape: Vec::new(),
        steps,
        state0,
    };
    let outcome = compare(recorded, &port, tolerance);
    Ok(Replayed { port, outcome })
}

/// Compares every number and flag, reporting the first difference.
fn compare(recorded: &Episode, port: &Episode, tolerance: f64) -> Outcome {
    let mut worst = 0.0f64;
    let mut check = |what: &dyn Fn() -> String, want: &[f64], got: &[f64]| -> Result<(), String> {
        if want.len() != got.len() {
            return Err(format!(
                "{}: {} values recorded, port gave {}",
                what(),
                want.len(),
                got.len()
            ));
        }
        for (j, (&w, &g)) in want.iter().zip(got).enumerate() {
            let difference = (w - g).abs();
            if difference.is_nan() || difference > tolerance {
                return Err(format!("{}[{j}]: recorded {w:?}, port {g:?}", what()));
            }
            worst = worst.max(difference);
        }
        Ok(())
    };
    let result = (|| {
        check(&|| "obs0".to_string(), &recorded.obs0, &port.obs0)?;
        if let (Some(want), Some(got)) = (&recorded.state0, &port.state0) {
            check(&|| "state0".to_string(), want, got)?;
        }
        for (i, (want, got)) in recorded.steps.iter().zip(&port.steps).enumerate() {
            check(&|| format!("step {i} obs"), &want.obs, &got.obs)?;
            check(
                &|| format!("step {i} reward"),
                &[want.reward],
                &[got.reward],
            )?;
            if (want.terminated, want.truncated) != (got.terminated, got.truncated) {
                return Err(format!(
                    "step {i}: recorded terminated={} truncated={}, port terminated={} truncated={}",
                    want.terminated, want.truncated, got.terminated, got.truncated
                ));
            }
        }
        Ok(())
    })();
    match result {
        Err(message) => Outcome::Mismatch(message),
        Ok(()) if worst == 0.0 => Outcome::BitExact,
        Ok(()) => Outcome::Close {
            max_difference: worst,
        },
    }
}

#[derive(Default)]
struct Tally {
    episodes: usize,
    matched: usize,
    bit_exact: usize,
    max_difference: f64,
}

/// Runs the command; returns the process exit status.
pub fn run(args: &ReplayArgs) -> i32 {
    let input = args.input.display();
    let text = match fs::read_to_string(&args.input) {
        Ok(text) => text,
        Err(e) => {
            eprintln!("error: cannot read {input}: {e}");
            return 2;
        }
    };
    let episodes = match parse_jsonl(&text) {
        Ok(episodes) => episodes,
        Err(e) => {
            eprintln!("error: {input}:{}: {}", e.line, e.message);
            return 2;
        }
    };
    if episodes.is_empty() {
        eprintln!("error: {input}: no episodes");
        return 2;
    }
    let mut replays = Vec::with_capacity(episodes.len());
    for (line, episode) in &episodes {
        match replay_episode(episode, args.tolerance) {
            Ok(replayed) => replays.push((*line, replayed)),
            Err(message) => {
                eprintln!(
                    "error: {input}:{line}: {} seed {}: {message}",
                    episode.env, episode.seed
                );
                return 2;
            }
        }
    }
    if let Err(e) = write_output(args, &replays) {
        eprintln!("error: cannot write {}: {e}", args.output.display());
        return 2;
    }

    let mut tallies: BTreeMap<&str, Tally> = BTreeMap::new();
    for (line, replayed) in &replays {
        let tally = tallies.entry(replayed.port.env.as_str()).or_default();
        tally.episodes += 1;
        match &replayed.outcome {
            Outcome::BitExact => {
                tally.matched += 1;
                tally.bit_exact += 1;
            }
            Outcome::Close { max_difference } => {
                tally.matched += 1;
                tally.max_difference = tally.max_difference.max(*max_difference);
            }
            Outcome::Mismatch(message) => {
                println!(
                    "MISMATCH {input}:{line} ({} seed {}): {message}",
                    replayed.port.env, replayed.port.seed
                );
            }
        }
    }
    let mut all_matched = true;
    for (env, tally) in &tallies {
        all_matched &= tally.matched == tally.episodes;
        println!(
            "{env}: {}/{} episodes matched within {:e} ({} bit-exact, largest difference {:e})",
            tally.matched, tally.episodes, args.tolerance, tally.bit_exact, tally.max_difference
        );
    }
    if all_matched {
        0
    } else {
        1
    }
}

fn write_output(args: &ReplayArgs, replays: &[(usize, Replayed)]) -> std::io::Result<()> {
    let mut out = BufWriter::new(fs::File::create(&args.output)?);
    for (_, replayed) in replays {
        serde_json::to_writer(&mut out, &replayed.port)?;
        out.write_all(b"\n")?;
    }
    out.flush()
}
