//! One run from a configuration: build the agent in its own memory, train,
//! evaluate, and hand back what happened.

use indicatif::ProgressBar;

use super::agents::AgentConfig;
use super::{
    checkpoint, evaluate, train, train_lockstep, Budget, Checks, EpisodeRecord, EvalRecord,
    Periodic, Persist, SolveCheck, Solved,
};
use crate::envs::{make, Env, Space};
use crate::learners::Learner;

/// What to run.
#[derive(Clone, Debug)]
pub struct RunSpec {
    /// Gymnasium id.
    pub env: String,
    /// The agent and its configuration.
    pub agent: AgentConfig,
    /// The seed of the agent and of the environment's resets.
    pub seed: u64,
    /// Training budget.
    pub budget: Budget,
    /// Greedy evaluation episodes after training.
    pub eval_episodes: usize,
    /// Stop early once greedy evaluations reach a threshold.
    pub solve: Option<SolveCheck>,
    /// Evaluate at intervals during training and keep the best agent.
    pub periodic: Option<Periodic>,
    /// Save the run part-way, or continue a saved one.
    pub checkpoint: Option<CheckpointSpec>,
}

/// Where a run keeps its checkpoint, how often it writes one, and whether it
/// starts from the one there (see [`checkpoint`]).
#[derive(Clone, Debug, PartialEq)]
pub struct CheckpointSpec {
    /// The checkpoint's directory.
    pub dir: std::path::PathBuf,
    /// Write a checkpoint every this many environment steps (at the next
    /// episode's end) and at the end of training; `None` writes none, or,
    /// when resuming, keeps the interval of the checkpoint resumed.
    pub every_steps: Option<u64>,
    /// Continue from the checkpoint in `dir`.
    pub resume: bool,
}

/// What a checkpoint must agree with to be resumed by `spec`: everything
/// that shapes training except the budget (which a resumed run may
/// extend) and the final evaluation.
pub fn run_key(spec: &RunSpec) -> String {
    format!(
        "env {}; seed {}; solve {:?}; periodic {:?}; agent {:?}",
        spec.env, spec.seed, spec.solve, spec.periodic, spec.agent
    )
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Training episodes.
    pub episodes: Vec<EpisodeRecord>,
    /// Greedy evaluation returns (evaluation resets from `seed + 10_000`,
    /// so its initial states differ from training's).
    pub eval: Vec<f64>,
    /// Wall time of training alone, in seconds (the episode loop: acting,
    /// environment steps, storing, updates; not the evaluation, the
    /// outputs or the process start).
    pub train_wall_s: f64,
    /// CPU time of the same training, in seconds, where the platform
    /// reports it (Linux): the figure to compare when other jobs share the
    /// cores, which stretch wall time but not this.
    pub train_cpu_s: Option<f64>,
    /// Environment steps taken in training.
    pub env_steps: u64,
    /// The saved agent, when the agent can be saved.
    pub saved_agent: Option<Vec<u8>>,
    /// When the solve check passed, if it did.
    pub solved: Option<Solved>,
    /// MountainCar's cost-to-go `−maxₐ q̂(s, a)` over a grid of (position,
    /// velocity), for agents with action values (the seed's Figure 2b).
    pub cost_to_go: Option<CostToGo>,
    /// The periodic evaluations during training, if asked for.
    pub evaluations: Vec<EvalRecord>,
    /// The agent of the best periodic evaluation, if it can be saved.
    pub best: Option<Best>,
    /// The episodes and steps of the checkpoint this run resumed, if any.
    pub resumed_from: Option<(usize, u64)>,
}

/// The agent of the best periodic evaluation.
#[derive(Clone, Debug)]
pub struct Best {
    /// Its index in [`RunResult::evaluations`].
    pub index: usize,
    /// The agent saved then (the format of `agent.rlc`).
    pub saved: Vec<u8>,
    /// Its greedy returns on the final evaluation's episodes (the same
    /// resets as [`RunResult::eval`], none of them the periodic ones).
    pub eval: Vec<f64>,
}

/// A surface over MountainCar's state space.
#[derive(Clone, Debug)]
pub struct CostToGo {
    /// Position range.
    pub position: (f64, f64),
    /// Velocity range.
    pub velocity: (f64, f64),
    /// `values[j][i]`: velocity row `j`, position column `i`.
    pub values: Vec<Vec<f64>>,
}

/// Grid points per axis of [`CostToGo`].
const COST_TO_GO_GRID: usize = 60;

fn cost_to_go(learner: &mut dyn Learner, actions: usize) -> Option<CostToGo> {
    let (position, velocity) = ((-1.2, 0.6), (-0.07, 0.07));
    let mut q = vec![0.0f32; actions];
    let mut values = Vec::with_capacity(COST_TO_GO_GRID);
    for j in 0..COST_TO_GO_GRID {
        let v = velocity.0 + (velocity.1 - velocity.0) * (j as f64 + 0.5) / COST_TO_GO_GRID as f64;
        let mut row = Vec::with_capacity(COST_TO_GO_GRID);
        for i in 0..COST_TO_GO_GRID {
            let p =
                position.0 + (position.1 - position.0) * (i as f64 + 0.5) / COST_TO_GO_GRID as f64;
            learner.q_values(&[p as f32, v as f32], &mut q)?.ok()?;
            let best = q.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            row.push(-f64::from(best));
        }
        values.push(row);
    }
    Some(CostToGo {
        position,
        velocity,
        values,
    })
}

/// Seed offset of the evaluation episodes' resets.
pub const EVAL_SEED_OFFSET: u64 = 10_000;

/// Seed offset of the periodic evaluations' resets: other episodes than
/// the final evaluation's, so that the best agent is chosen on one set of
/// episodes and scored on another.
pub const PERIODIC_SEED_OFFSET: u64 = 20_000;

/// The final evaluation of an agent saved during training.
fn best_eval(spec: &RunSpec, saved: &[u8], env: &mut dyn Env) -> Result<Vec<f64>, String> {
    let seed = spec.seed + EVAL_SEED_OFFSET;
    evaluate_saved(&spec.agent, saved, env, seed, spec.eval_episodes)
        .map_err(|e| format!("evaluating the best agent: {e}"))
}

/// The greedy returns on `episodes` resets of `env` from `seed` of the
/// agent in `saved`, as a run of `agent` saves it (see [`AgentConfig::with_saved`]).
pub fn evaluate_saved(
    agent: &AgentConfig,
    saved: &[u8],
    env: &mut dyn Env,
    seed: u64,
    episodes: usize,
) -> Result<Vec<f64>, String> {
    agent.with_saved(saved, env, |learner, env| {
        evaluate(env, learner, seed, episodes).map_err(|e| e.to_string())
    })?
}

/// Runs `spec`, advancing `progress` by the budget's unit.
pub fn run(spec: &RunSpec, progress: &ProgressBar) -> Result<RunResult, String> {
    if let Some(p) = spec.periodic {
        if p.every_steps == 0 || p.episodes == 0 {
            return Err(format!(
                "periodic evaluation needs an interval and episodes of at least 1 (got every {} steps, {} episodes)",
                p.every_steps, p.episodes
            ));
        }
    }
    if spec
        .solve
        .is_some_and(|s| s.every_steps == 0 || s.episodes == 0)
    {
        return Err("a solve check needs an interval and episodes of at least 1".into());
    }
    if spec
        .checkpoint
        .as_ref()
        .is_some_and(|c| c.every_steps == Some(0))
    {
        return Err("checkpoints need an interval of at least 1 step".into());
    }
    let mut env = make(&spec.env).map_err(|e| e.to_string())?;
    // Every evaluation on a new environment (see `Checks::make_env`).
    let make_eval = || make(&spec.env).map_err(|e| e.to_string());
    // Environments stepped in lockstep (PPO's n_envs).
    let lanes = spec.agent.lanes();
    let finish = |learner: &mut dyn Learner, env: &mut dyn Env| -> Result<RunResult, String> {
        let checks = (spec.solve.is_some() || spec.periodic.is_some()).then_some(Checks {
            make_env: &make_eval,
            solve: spec.solve,
            periodic: spec.periodic,
        });
        let key = run_key(spec);
        let resume = match &spec.checkpoint {
            Some(c) if c.resume => {
                let saved = checkpoint::read(&c.dir, &key)?;
                let (episodes, steps) = (saved.progress.episodes.len(), saved.progress.total_steps);
                let past = match spec.budget {
                    Budget::Episodes(n) => episodes > n,
                    Budget::Steps(n) => steps > n,
                };
                if past {
                    return Err(format!(
                        "the checkpoint is past this run's budget ({:?}): it has {episodes} episodes, {steps} steps",
                        spec.budget
                    ));
                }
                if env.carries_history() && saved.history.is_none() {
                    eprintln!(
                        "note: {} keeps one b2World across episodes, and this checkpoint (from before checkpoints kept the actions that rebuild it) does not hold that history: the resumed run continues from the checkpoint's state, but not bit for bit as the run would have",
                        spec.env
                    );
                }
                learner
                    .restore(&saved.agent)
                    .ok_or("this agent cannot be resumed")?
                    .map_err(|e| format!("restoring the checkpoint's agent: {e}"))?;
                Some(saved)
            }
            _ => None,
        };
        let resumed_from = resume
            .as_ref()
            .map(|saved| (saved.progress.episodes.len(), saved.progress.total_steps));
        let every_steps = spec
            .checkpoint
            .as_ref()
            .and_then(|c| c.every_steps)
            .or(resume.as_ref().map(|saved| saved.progress.checkpoint_every));
        let dir = spec.checkpoint.as_ref().map(|c| c.dir.clone());
        let mut write = |saved: &checkpoint::Saved| match &dir {
            Some(dir) => checkpoint::write(dir, &key, saved),
            None => Ok(()),
        };
        let persist = Persist {
            resume,
            every_steps,
            save: Some(&mut write),
        };
        let training = match lanes {
            1 => train(
                env,
                learner,
                spec.seed,
                spec.budget,
                progress,
                checks,
                persist,
            ),
            _ => train_lockstep(
                &make_eval,
                lanes,
                learner,
                spec.seed,
                spec.budget,
                progress,
                spec.solve,
                spec.periodic,
                persist,
            ),
        }
        .map_err(|e| format!("training failed: {e}"))?;
        let train_cpu_s = training.cpu_s;
        let eval = evaluate(
            &mut *make_eval()?,
            learner,
            spec.seed + EVAL_SEED_OFFSET,
            spec.eval_episodes,
        )
        .map_err(|e| format!("evaluation failed: {e}"))?;
        let saved_agent = learner
            .save()
            .transpose()
            .map_err(|e| format!("saving the agent: {e}"))?;
        let best = match (training.best, training.best_saved) {
            (Some(index), Some(saved)) => Some(Best {
                eval: best_eval(spec, &saved, &mut *make_eval()?)?,
                index,
                saved,
            }),
            _ => None,
        };
        let episodes = training.episodes;
        Ok(RunResult {
            train_wall_s: episodes.last().map_or(0.0, |e| e.wall_s),
            train_cpu_s,
            env_steps: episodes.iter().map(|e| u64::from(e.steps)).sum(),
            episodes,
            eval,
            saved_agent,
            solved: training.solved,
            evaluations: training.evaluations,
            best,
            resumed_from,
            cost_to_go: match (spec.env.as_str(), env.action_space()) {
                ("MountainCar-v0", Space::Discrete { n }) => cost_to_go(learner, n),
                _ => None,
            },
        })
    };
    spec.agent.drive(spec.seed, &mut *env, finish)?
}
