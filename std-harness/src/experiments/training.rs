//! The training loop: episodes until the budget is spent, with the
//! evaluations, solve checks and checkpoints between them.

use std::time::Instant;

use indicatif::ProgressBar;

use super::history::History;
use super::{
    checkpoint, evaluate, mean, std_dev, thread_cpu_seconds, Budget, Checks, EpisodeRecord,
    Episodes, EvalRecord, Periodic, Persist, Solved, Training,
};
use crate::envs::Env;
use crate::learners::Learner;
use crate::np_random::NumpyGenerator;

/// Trains `learner` on `env` for `budget`, resetting the environment from
/// `env_seed` (Gymnasium's `reset(seed=env_seed)` then plain resets).
/// `progress` advances by episodes or steps as the budget counts. The
/// `checks` run greedy evaluations on their own environment between
/// training episodes; greedy acting changes no agent state, so training
/// takes the same steps with them as without (until a solve check stops
/// it). With a solve check, training stops at the first evaluation that
/// reaches its threshold; periodic evaluations run at their interval and
/// once more when training stops.
pub fn train(
    env: &mut dyn Env,
    learner: &mut dyn Learner,
    env_seed: u64,
    budget: Budget,
    progress: &ProgressBar,
    checks: Option<Checks<'_>>,
    persist: Persist<'_>,
) -> Result<Training, String> {
    let make_env = checks.as_ref().map(|c| c.make_env);
    let solve = checks.as_ref().and_then(|c| c.solve);
    let periodic = checks.as_ref().and_then(|c| c.periodic);
    // The actions taken, kept for checkpoints where the environment's
    // episodes depend on those before them (see `history`).
    let keeps_history =
        env.carries_history() && (persist.every_steps.is_some() || persist.resume.is_some());
    let (mut at, clock) = match persist.resume {
        Some(saved) => At::resumed(saved, env, env_seed, keeps_history)?,
        None => At::fresh(env, env_seed, &checks, keeps_history),
    };
    match budget {
        Budget::Episodes(_) => progress.inc(at.out.episodes.len() as u64),
        Budget::Steps(_) => progress.inc(at.total_steps),
    }
    let mut checkpoints = persist
        .every_steps
        .zip(persist.save)
        .map(|(every, save)| Checkpoints::new(every.max(1), save, at.total_steps));
    let mut episodes = Episodes::new(env);
    loop {
        let done = at.out.solved.is_some()
            || match budget {
                Budget::Episodes(n) => at.out.episodes.len() >= n,
                Budget::Steps(n) => at.total_steps >= n,
            };
        if let (Some(make_env), Some(p)) = (make_env, &periodic) {
            if at.total_steps >= at.next_periodic {
                at.next_periodic = next_multiple(at.total_steps, p.every_steps);
                at.evaluate_periodically(p, &mut *make_env()?, learner, &clock)?;
            }
        }
        // Between episodes, the loop's whole state is `at` and the agent: a
        // checkpoint here resumes exactly.
        if let Some(checkpoints) = checkpoints.as_mut() {
            checkpoints.save_if_due(&at, learner, done, &clock)?;
        }
        if done {
            // One more evaluation at the end, unless one just ran. It comes
            // after the checkpoint: a run resumed from there to a larger
            // budget would not make it.
            if let (Some(make_env), Some(p)) = (make_env, &periodic) {
                if at.out.evaluations.last().map(|e| e.steps) != Some(at.total_steps) {
                    at.evaluate_periodically(p, &mut *make_env()?, learner, &clock)?;
                }
            }
            break;
        }
        let limit = match budget {
            Budget::Steps(n) => Some(n - at.total_steps),
            Budget::Episodes(_) => None,
        };
        let (reward, steps, loss, cut) = episodes
            .run(env, learner, &mut at.rng, true, limit, at.history.as_mut())
            .map_err(|e| e.to_string())?;
        at.last_cut = cut;
        at.total_steps += u64::from(steps);
        at.out.episodes.push(EpisodeRecord {
            episode: at.out.episodes.len(),
            reward,
            steps,
            loss,
            wall_s: clock.wall(),
        });
        match budget {
            Budget::Episodes(_) => progress.inc(1),
            Budget::Steps(_) => progress.inc(u64::from(steps)),
        }
        if let (Some(make_env), Some(check)) = (make_env, &solve) {
            if at.total_steps >= at.next_solve {
                at.next_solve = next_multiple(at.total_steps, check.every_steps);
                let returns = evaluate(&mut *make_env()?, learner, check.seed, check.episodes)
                    .map_err(|e| format!("solve check: {e}"))?;
                let mean_return = mean(&returns);
                if mean_return >= check.threshold {
                    at.out.solved = Some(Solved {
                        steps: at.total_steps,
                        wall_s: clock.wall(),
                        mean_return,
                    });
                }
            }
        }
    }
    at.out.cpu_s = clock.cpu();
    Ok(at.out)
}

/// The first multiple of `every` above `steps`.
fn next_multiple(steps: u64, every: u64) -> u64 {
    (steps / every + 1) * every
}

/// Where a run stands between episodes: with the agent, all that a
/// checkpoint keeps.
struct At {
    /// The environment's generator.
    rng: NumpyGenerator,
    total_steps: u64,
    /// The steps at which the next solve check and periodic evaluation are
    /// due (`u64::MAX`: never).
    next_solve: u64,
    next_periodic: u64,
    /// Whether the budget cut the last episode (no checkpoint then: the
    /// episode would not resume).
    last_cut: bool,
    /// The actions taken so far, where the environment needs them.
    history: Option<History>,
    /// What the run has recorded so far.
    out: Training,
}

impl At {
    /// A run at step 0.
    fn fresh(
        env: &dyn Env,
        env_seed: u64,
        checks: &Option<Checks<'_>>,
        keeps_history: bool,
    ) -> (At, Clock) {
        let first = |every: Option<u64>| every.unwrap_or(u64::MAX);
        let at = At {
            rng: NumpyGenerator::new(env_seed),
            total_steps: 0,
            next_solve: first(checks.as_ref().and_then(|c| c.solve.map(|s| s.every_steps))),
            next_periodic: first(
                checks
                    .as_ref()
                    .and_then(|c| c.periodic.map(|p| p.every_steps)),
            ),
            last_cut: false,
            history: keeps_history.then(|| History::new(&env.action_space())),
            out: Training::default(),
        };
        (at, Clock::start(0.0, Some(0.0)))
    }

    /// The run a checkpoint saved (its agent already restored). Where the
    /// environment carries history, its saved actions are replayed first,
    /// which brings `env` to the state it had at the checkpoint.
    fn resumed(
        saved: checkpoint::Saved,
        env: &mut dyn Env,
        env_seed: u64,
        keeps_history: bool,
    ) -> Result<(At, Clock), String> {
        let rng = saved.env_rng()?;
        let history = match (keeps_history, saved.history) {
            (true, Some(actions)) => {
                let replay = History::from_actions(&env.action_space(), actions);
                let replayed = replay.replay(env, env_seed, &saved.progress.episodes)?;
                if replayed.saved() != saved.progress.env_rng {
                    return Err("replaying the checkpoint's action history left the environment's generator elsewhere than the checkpoint's".into());
                }
                Some(replay)
            }
            // A checkpoint from before histories were kept: the run
            // continues, but not bit for bit (`run` says so).
            (true, None) => None,
            (false, Some(_)) => {
                return Err(
                    "the checkpoint holds an action history, which this environment does not use"
                        .into(),
                )
            }
            (false, None) => None,
        };
        let p = saved.progress;
        let at = At {
            rng,
            total_steps: p.total_steps,
            next_solve: p.next_solve,
            next_periodic: p.next_periodic,
            last_cut: false,
            history,
            out: Training {
                episodes: p.episodes,
                solved: p.solved,
                evaluations: p.evaluations,
                best: p.best,
                best_saved: saved.best,
                cpu_s: None,
            },
        };
        Ok((at, Clock::start(p.wall_s, p.cpu_s)))
    }

    /// One periodic evaluation, recorded with the agent if it is the best
    /// so far.
    fn evaluate_periodically(
        &mut self,
        p: &Periodic,
        eval_env: &mut dyn Env,
        learner: &mut dyn Learner,
        clock: &Clock,
    ) -> Result<(), String> {
        evaluate_periodically(&mut self.out, self.total_steps, p, eval_env, learner, clock)
    }
}

/// One periodic evaluation after `total_steps` of training, recorded in
/// `out` with the agent if it is the best so far.
fn evaluate_periodically(
    out: &mut Training,
    total_steps: u64,
    p: &Periodic,
    eval_env: &mut dyn Env,
    learner: &mut dyn Learner,
    clock: &Clock,
) -> Result<(), String> {
    let wall_s = clock.wall();
    let returns = evaluate(eval_env, learner, p.seed, p.episodes)
        .map_err(|e| format!("periodic evaluation: {e}"))?;
    let record = EvalRecord {
        steps: total_steps,
        episodes: out.episodes.len(),
        wall_s,
        mean: mean(&returns),
        std: std_dev(&returns),
        min: returns.iter().copied().fold(f64::INFINITY, f64::min),
    };
    let improved = out
        .best
        .is_none_or(|i| record.mean > out.evaluations[i].mean);
    out.evaluations.push(record);
    if improved {
        out.best = Some(out.evaluations.len() - 1);
        out.best_saved = learner
            .save()
            .transpose()
            .map_err(|e| format!("saving the best agent: {e}"))?;
    }
    Ok(())
}

/// Wall and CPU time of a run, continuing from the times a checkpoint
/// recorded.
struct Clock {
    start: Instant,
    cpu_start: Option<f64>,
    wall_before: f64,
    cpu_before: Option<f64>,
}

impl Clock {
    fn start(wall_before: f64, cpu_before: Option<f64>) -> Clock {
        Clock {
            start: Instant::now(),
            cpu_start: thread_cpu_seconds(),
            wall_before,
            cpu_before,
        }
    }

    fn wall(&self) -> f64 {
        self.wall_before + self.start.elapsed().as_secs_f64()
    }

    /// `None` where the platform does not report a thread's CPU time.
    fn cpu(&self) -> Option<f64> {
        let now = thread_cpu_seconds().zip(self.cpu_start).map(|(n, s)| n - s);
        self.cpu_before.zip(now).map(|(b, n)| b + n)
    }
}

/// Saves a checkpoint at each multiple of an interval of steps.
#[allow(clippy::type_complexity)]
struct Checkpoints<'p> {
    every: u64,
    next: u64,
    save: &'p mut dyn FnMut(&checkpoint::Saved) -> Result<(), String>,
    /// The step of the state last saved, or resumed from (none is saved
    /// twice).
    saved_at: u64,
}

impl<'p> Checkpoints<'p> {
    #[allow(clippy::type_complexity)]
    fn new(
        every: u64,
        save: &'p mut dyn FnMut(&checkpoint::Saved) -> Result<(), String>,
        total_steps: u64,
    ) -> Self {
        Checkpoints {
            every,
            next: next_multiple(total_steps, every),
            save,
            saved_at: total_steps,
        }
    }

    /// Saves a checkpoint if one is due (or training is `done`), unless the
    /// last episode was cut or this state was saved already.
    fn save_if_due(
        &mut self,
        at: &At,
        learner: &mut dyn Learner,
        done: bool,
        clock: &Clock,
    ) -> Result<(), String> {
        let due = at.total_steps >= self.next || done;
        if !due || at.last_cut || self.saved_at == at.total_steps {
            return Ok(());
        }
        self.next = next_multiple(at.total_steps, self.every);
        let agent = match learner.checkpoint() {
            Some(bytes) => bytes.map_err(|e| format!("checkpointing the agent: {e}"))?,
            None => return Err("this agent cannot be checkpointed".into()),
        };
        let out = &at.out;
        (self.save)(&checkpoint::Saved {
            progress: checkpoint::Progress {
                episodes: out.episodes.clone(),
                total_steps: at.total_steps,
                env_rng: at.rng.saved(),
                next_solve: at.next_solve,
                next_periodic: at.next_periodic,
                solved: out.solved,
                evaluations: out.evaluations.clone(),
                best: out.best,
                wall_s: clock.wall(),
                cpu_s: clock.cpu(),
                checkpoint_every: self.every,
            },
            agent,
            best: out.best_saved.clone(),
            history: at.history.as_ref().map(|h| h.actions().to_vec()),
        })?;
        self.saved_at = at.total_steps;
        Ok(())
    }
}

/// One of the environments [`train_lockstep`] steps.
struct Lane {
    env: Box<dyn Env>,
    rng: NumpyGenerator,
    obs64: Vec<f64>,
    next64: Vec<f64>,
    obs: Vec<f32>,
    next: Vec<f32>,
    action: crate::learners::ActionBuf,
    reward: f64,
    steps: u32,
    loss_sum: f64,
    losses: u32,
}

impl Lane {
    fn new(mut env: Box<dyn Env>, seed: u64) -> Lane {
        let dim = env.observation_space().dim();
        let action = crate::learners::ActionBuf::for_space(&env.action_space());
        let mut rng = NumpyGenerator::new(seed);
        let mut obs64 = vec![0.0; dim];
        env.reset(&mut rng, &mut obs64);
        let mut obs = vec![0.0; dim];
        super::to_f32(&obs64, &mut obs);
        Lane {
            env,
            rng,
            obs64,
            next64: vec![0.0; dim],
            obs,
            next: vec![0.0; dim],
            action,
            reward: 0.0,
            steps: 0,
            loss_sum: 0.0,
            losses: 0,
        }
    }

    /// The episode so far as a record; starts the next one.
    fn close(&mut self, episode: usize, wall_s: f64) -> EpisodeRecord {
        let record = EpisodeRecord {
            episode,
            reward: self.reward,
            steps: self.steps,
            loss: (self.losses > 0).then(|| self.loss_sum / f64::from(self.losses)),
            wall_s,
        };
        (self.reward, self.steps, self.loss_sum, self.losses) = (0.0, 0, 0.0, 0);
        record
    }
}

/// Trains `learner` on `lanes` environments from `make_env` stepped in
/// lockstep, as Stable-Baselines3's vectorised environments: environment
/// `i` resets from `env_seed + i` (as `make_vec_env`), then plain resets;
/// each round acts and observes on environment 0, 1, …, `lanes − 1` in
/// turn, then runs the updates due. Episodes are recorded as they end, in
/// that order. The budget counts steps over all environments (checked
/// after each round) or finished episodes. Episodes still running when the
/// budget is spent are recorded as cut. Solve checks and periodic
/// evaluations run as in [`train`], between rounds instead of between
/// episodes (an evaluation's `episodes` counts those finished by then);
/// checkpoints are not supported here (they would need every
/// environment's state part-way through its episode).
#[allow(clippy::too_many_arguments)]
pub fn train_lockstep(
    make_env: &dyn Fn() -> Result<Box<dyn Env>, String>,
    lanes: usize,
    learner: &mut dyn Learner,
    env_seed: u64,
    budget: Budget,
    progress: &ProgressBar,
    solve: Option<super::SolveCheck>,
    periodic: Option<Periodic>,
) -> Result<Training, String> {
    let clock = Clock::start(0.0, Some(0.0));
    let mut all = (0..lanes as u64)
        .map(|i| Ok(Lane::new(make_env()?, env_seed + i)))
        .collect::<Result<Vec<_>, String>>()?;
    let mut out = Training {
        episodes: Vec::new(),
        solved: None,
        evaluations: Vec::new(),
        best: None,
        best_saved: None,
        cpu_s: None,
    };
    let (mut total_steps, mut next_solve) = (0u64, solve.map_or(u64::MAX, |s| s.every_steps));
    let mut next_periodic = periodic.map_or(u64::MAX, |p| p.every_steps);
    let fail = |e: rlcore::Error| e.to_string();
    loop {
        let spent = match budget {
            Budget::Steps(n) => total_steps >= n,
            Budget::Episodes(n) => out.episodes.len() >= n,
        };
        let done = spent || out.solved.is_some();
        if let Some(p) = &periodic {
            // Due, or the end of training (unless one just ran).
            let last = out.evaluations.last().map(|e| e.steps);
            if total_steps >= next_periodic || (done && last != Some(total_steps)) {
                next_periodic = next_multiple(total_steps, p.every_steps);
                evaluate_periodically(
                    &mut out,
                    total_steps,
                    p,
                    &mut *make_env()?,
                    learner,
                    &clock,
                )?;
            }
        }
        if done {
            break;
        }
        for lane in all.iter_mut() {
            learner
                .act(&lane.obs, true, &mut lane.action)
                .map_err(fail)?;
            let r = lane
                .env
                .step(lane.action.as_env_action(), &mut lane.rng, &mut lane.next64);
            super::to_f32(&lane.next64, &mut lane.next);
            learner
                .observe(
                    &lane.obs,
                    &lane.action,
                    r.reward as f32,
                    &lane.next,
                    r.terminated,
                    r.truncated,
                )
                .map_err(fail)?;
            lane.reward += r.reward;
            lane.steps += 1;
            total_steps += 1;
            if let Budget::Steps(_) = budget {
                progress.inc(1);
            }
            if r.terminated || r.truncated {
                let record = lane.close(out.episodes.len(), clock.wall());
                out.episodes.push(record);
                if let Budget::Episodes(_) = budget {
                    progress.inc(1);
                }
                lane.env.reset(&mut lane.rng, &mut lane.obs64);
                super::to_f32(&lane.obs64, &mut lane.obs);
            } else {
                std::mem::swap(&mut lane.obs, &mut lane.next);
            }
        }
        if let Some(loss) = learner.train_when_due().map_err(fail)? {
            for lane in all.iter_mut() {
                lane.loss_sum += f64::from(loss);
                lane.losses += 1;
            }
        }
        if let Some(check) = solve {
            if total_steps >= next_solve {
                next_solve = next_multiple(total_steps, check.every_steps);
                let returns = evaluate(&mut *make_env()?, learner, check.seed, check.episodes)
                    .map_err(|e| format!("solve check: {e}"))?;
                let mean_return = mean(&returns);
                if mean_return >= check.threshold {
                    out.solved = Some(Solved {
                        steps: total_steps,
                        wall_s: clock.wall(),
                        mean_return,
                    });
                }
            }
        }
    }
    for lane in all.iter_mut().filter(|lane| lane.steps > 0) {
        let record = lane.close(out.episodes.len(), clock.wall());
        out.episodes.push(record);
    }
    out.cpu_s = clock.cpu();
    Ok(out)
}
