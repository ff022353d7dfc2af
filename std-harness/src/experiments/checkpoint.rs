//! Saving a run part-way and continuing it (`train --checkpoint-every`,
//! `train --resume`).
//!
//! A checkpoint is taken between two training episodes, where the only
//! state outside the agent is the episode loop's: the episodes so far, the
//! environment's generator (the next reset draws from it), and where the
//! evaluations stand. With the agent's own checkpoint (the C API's format:
//! networks, optimizer moments, replay, generator, counters) that is all a
//! run needs to continue exactly as if it had not stopped: a run resumed
//! from a checkpoint takes the same steps, draws the same numbers and ends
//! with the same bits as one that ran straight through (wall and CPU times
//! aside). `std-harness/tests/resume.rs` checks that.
//!
//! One environment needs more: the BipedalWalker port keeps one `b2World`
//! for the environment's life, as Gymnasium does, and Box2D's broad phase
//! reuses the proxies of destroyed bodies last-freed first, so an episode's
//! numbers depend on every episode before it on that environment. Its
//! checkpoints also hold every action taken, and a resumed run replays them
//! on a new environment before it continues ([`super::history`]), which
//! rebuilds the world's history exactly. (LunarLander builds a new world at
//! every reset and needs no replay.)
//!
//! A run on environments stepped in lockstep (PPO's `n_envs`) is
//! checkpointed between two rounds, every environment part-way through an
//! episode: its checkpoint holds every environment's actions and where its
//! episode stands ([`LaneProgress`]), and a resumed run replays each
//! environment's actions on a new one.
//!
//! A checkpoint is a directory holding
//!
//! - `agent-S.ckpt`: the agent's checkpoint after `S` steps;
//! - `best-S.rlc`: the agent of the best periodic evaluation so far, if any;
//! - `actions-S.bin`: for an environment that carries history, and for
//!   environments in lockstep, every action of training so far
//!   (little-endian `f32`, the action's floats a step; in lockstep the
//!   environments' actions one after the other);
//! - `checkpoint.json`: which files those are, a description of the run
//!   that a resumed run must match, and [`Progress`].
//!
//! The agent files go under new names first; `checkpoint.json` is then
//! written to a temporary name and renamed over the old one, and only then
//! are the files it no longer names deleted. A run killed at any point
//! therefore leaves one whole checkpoint, the new one or the previous.

use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::history::History;
use super::{EpisodeRecord, EvalRecord, Solved};
use crate::np_random::NumpyGenerator;

/// Version of `progress.json`'s layout.
const FORMAT: u32 = 1;

/// `checkpoint.json`.
#[derive(Serialize, Deserialize)]
struct Manifest {
    /// Layout version ([`FORMAT`]).
    format: u32,
    /// What run this is (see [`read`]).
    run: String,
    /// The agent's checkpoint file, in the same directory.
    agent_file: String,
    /// The best periodic evaluation's agent file, if any.
    best_file: Option<String>,
    /// The action history's file, if the environment carries history
    /// (absent from checkpoints written before histories were kept).
    #[serde(default)]
    history_file: Option<String>,
    progress: Progress,
}

/// The episode loop's state between two episodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// The training episodes so far.
    pub episodes: Vec<EpisodeRecord>,
    /// Environment steps so far.
    pub total_steps: u64,
    /// The training environment's generator ([`NumpyGenerator::saved`]).
    pub env_rng: String,
    /// Steps at which the next solve check is due.
    pub next_solve: u64,
    /// Steps at which the next periodic evaluation is due.
    pub next_periodic: u64,
    /// The solve check's success, if it came.
    pub solved: Option<Solved>,
    /// The periodic evaluations so far.
    pub evaluations: Vec<EvalRecord>,
    /// Index of the best of them.
    pub best: Option<usize>,
    /// Wall time of training so far, in seconds.
    pub wall_s: f64,
    /// CPU time of training so far, in seconds, where measured.
    pub cpu_s: Option<f64>,
    /// The run's interval between checkpoints, in environment steps (a
    /// resumed run keeps it unless given another).
    pub checkpoint_every: u64,
    /// The environments stepped in lockstep (PPO's `n_envs`), each
    /// part-way through an episode; empty for a run on one environment.
    #[serde(default)]
    pub lanes: Vec<LaneProgress>,
}

/// One of the environments of a run in lockstep, between two rounds. Its
/// actions are the checkpoint's action history (the lanes' one after the
/// other): replayed on a new environment reset from its seed, they bring
/// it back to where it stood, part-way through an episode, and they must
/// end with its episode's steps and return and its generator as saved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LaneProgress {
    /// Steps this environment has taken in all (its actions in the
    /// history).
    pub total_steps: u64,
    /// Steps of its current episode.
    pub steps: u32,
    /// Return of its current episode so far.
    pub reward: f64,
    /// The sum and count of the losses over its current episode.
    pub loss_sum: f64,
    /// (See `loss_sum`.)
    pub losses: u32,
    /// Its generator ([`NumpyGenerator::saved`]).
    pub env_rng: String,
}

/// What a checkpoint holds.
#[derive(Clone, Debug)]
pub struct Saved {
    /// The episode loop's state.
    pub progress: Progress,
    /// The agent's checkpoint.
    pub agent: Vec<u8>,
    /// The agent of the best periodic evaluation so far.
    pub best: Option<Vec<u8>>,
    /// Every action of training so far, for an environment that carries
    /// history ([`super::history::History`]).
    pub history: Option<Vec<f32>>,
}

impl Saved {
    /// The training environment's generator.
    pub fn env_rng(&self) -> Result<NumpyGenerator, String> {
        NumpyGenerator::from_saved(&self.progress.env_rng).ok_or_else(|| {
            format!(
                "the checkpoint's generator state `{}` is not one",
                self.progress.env_rng
            )
        })
    }
}

/// Where a run's checkpoint lives.
pub fn dir(run_dir: &Path) -> PathBuf {
    run_dir.join("checkpoint")
}

/// Writes a checkpoint of `run` (see [`read`]) to `dir`, replacing the one
/// there.
pub fn write(dir: &Path, run: &str, saved: &Saved) -> Result<(), String> {
    let context = |e: std::io::Error| format!("writing the checkpoint in {}: {e}", dir.display());
    fs::create_dir_all(dir).map_err(context)?;
    let steps = saved.progress.total_steps;
    let agent_file = format!("agent-{steps}.ckpt");
    let best_file = saved.best.as_ref().map(|_| format!("best-{steps}.rlc"));
    let history_file = saved
        .history
        .as_ref()
        .map(|_| format!("actions-{steps}.bin"));
    fs::write(dir.join(&agent_file), &saved.agent).map_err(context)?;
    if let (Some(name), Some(bytes)) = (&best_file, &saved.best) {
        fs::write(dir.join(name), bytes).map_err(context)?;
    }
    if let (Some(name), Some(actions)) = (&history_file, &saved.history) {
        fs::write(dir.join(name), History::actions_to_bytes(actions)).map_err(context)?;
    }
    let manifest = Manifest {
        format: FORMAT,
        run: run.to_string(),
        agent_file: agent_file.clone(),
        best_file: best_file.clone(),
        history_file: history_file.clone(),
        progress: saved.progress.clone(),
    };
    let json = serde_json::to_vec_pretty(&manifest)
        .map_err(|e| format!("encoding the checkpoint: {e}"))?;
    let tmp = dir.join("checkpoint.json.tmp");
    fs::write(&tmp, json).map_err(context)?;
    fs::rename(&tmp, dir.join("checkpoint.json")).map_err(context)?;
    // The files of earlier checkpoints, which nothing names now.
    for entry in fs::read_dir(dir).map_err(context)? {
        let name = entry.map_err(context)?.file_name();
        let name = name.to_string_lossy();
        let ours = name == agent_file.as_str()
            || Some(name.as_ref()) == best_file.as_deref()
            || Some(name.as_ref()) == history_file.as_deref();
        let stale = (name.starts_with("agent-") && name.ends_with(".ckpt"))
            || (name.starts_with("best-") && name.ends_with(".rlc"))
            || (name.starts_with("actions-") && name.ends_with(".bin"));
        if stale && !ours {
            fs::remove_file(dir.join(name.as_ref())).map_err(context)?;
        }
    }
    Ok(())
}

/// Reads the checkpoint in `dir`, which must be of `run`: a description of
/// the environment, the agent's configuration, the seed and the evaluation
/// settings (everything but the budget, which a resumed run may extend).
pub fn read(dir: &Path, run: &str) -> Result<Saved, String> {
    let read = |name: &str| {
        let path = dir.join(name);
        fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))
    };
    let json = read("checkpoint.json").map_err(|e| format!("no checkpoint to resume: {e}"))?;
    let manifest: Manifest = serde_json::from_slice(&json)
        .map_err(|e| format!("{}: not a checkpoint: {e}", dir.display()))?;
    if manifest.format != FORMAT {
        return Err(format!(
            "{}: checkpoint format {} (this harness reads {FORMAT})",
            dir.display(),
            manifest.format
        ));
    }
    if manifest.run != run {
        return Err(format!(
            "{}: the checkpoint is of another run (resume with the same agent, environment, seed and evaluation options; only the budget may change)\ncheckpoint: {}\nthis run:   {run}",
            dir.display(),
            manifest.run
        ));
    }
    let progress = manifest.progress;
    let in_lanes: u64 = progress.lanes.iter().map(|l| u64::from(l.steps)).sum();
    let consistent = progress.total_steps
        == progress
            .episodes
            .iter()
            .map(|e| u64::from(e.steps))
            .sum::<u64>()
            + in_lanes
        && (progress.lanes.is_empty()
            || (manifest.history_file.is_some()
                && progress.lanes.iter().map(|l| l.total_steps).sum::<u64>()
                    == progress.total_steps))
        && progress.best.is_none_or(|i| i < progress.evaluations.len())
        && progress.best.is_some() == manifest.best_file.is_some();
    if !consistent {
        return Err(format!(
            "{}: the checkpoint's progress does not add up (its steps or evaluations)",
            dir.display()
        ));
    }
    let plain = |name: &str| !name.contains(['/', '\\']) && !name.starts_with('.');
    if !plain(&manifest.agent_file)
        || !manifest.best_file.as_deref().is_none_or(plain)
        || !manifest.history_file.as_deref().is_none_or(plain)
    {
        return Err(format!(
            "{}: the checkpoint names files outside it",
            dir.display()
        ));
    }
    let agent = read(&manifest.agent_file)?;
    let best = match &manifest.best_file {
        Some(name) => Some(read(name)?),
        None => None,
    };
    let history = match &manifest.history_file {
        Some(name) => Some(History::actions_from_bytes(&read(name)?).ok_or_else(|| {
            format!(
                "{}: the action history `{name}` is not a whole number of floats",
                dir.display()
            )
        })?),
        None => None,
    };
    let saved = Saved {
        progress,
        agent,
        best,
        history,
    };
    saved.env_rng()?;
    Ok(saved)
}
