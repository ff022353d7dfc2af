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
                let env = &mut *make_env()?;
                evaluate_periodically(&mut at.out, at.total_steps, p, env, learner, &clock)?;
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
                    let env = &mut *make_env()?;
                    evaluate_periodically(&mut at.out, at.total_steps, p, env, learner, &clock)?;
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
        if !saved.progress.lanes.is_empty() {
            return Err(format!(
                "the checkpoint is of {} environments in lockstep, not one",
                saved.progress.lanes.len()
            ));
        }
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
        if at.last_cut {
            return Ok(());
        }
        let out = &at.out;
        self.save_state_if_due(at.total_steps, done, learner, |agent, every| {
            checkpoint::Saved {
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
                    checkpoint_every: every,
                    lanes: Vec::new(),
                },
                agent,
                best: out.best_saved.clone(),
                history: at.history.as_ref().map(|h| h.actions().to_vec()),
            }
        })
    }

    /// Saves the checkpoint `saved(agent's checkpoint, interval)` makes, if
    /// one is due at `total_steps` (or training is `done`) and this state
    /// was not saved already.
    fn save_state_if_due(
        &mut self,
        total_steps: u64,
        done: bool,
        learner: &mut dyn Learner,
        saved: impl FnOnce(Vec<u8>, u64) -> checkpoint::Saved,
    ) -> Result<(), String> {
        let due = total_steps >= self.next || done;
        if !due || self.saved_at == total_steps {
            return Ok(());
        }
        self.next = next_multiple(total_steps, self.every);
        let agent = match learner.checkpoint() {
            Some(bytes) => bytes.map_err(|e| format!("checkpointing the agent: {e}"))?,
            None => return Err("this agent cannot be checkpointed".into()),
        };
        (self.save)(&saved(agent, self.every))?;
        self.saved_at = total_steps;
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
    /// Steps taken in all.
    total_steps: u64,
    /// Every action taken, where the run keeps checkpoints.
    history: Option<History>,
}

impl Lane {
    fn new(mut env: Box<dyn Env>, seed: u64, keeps_history: bool) -> Lane {
        let dim = env.observation_space().dim();
        let space = env.action_space();
        let action = crate::learners::ActionBuf::for_space(&space);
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
            total_steps: 0,
            history: keeps_history.then(|| History::new(&space)),
        }
    }

    /// The lane a checkpoint saved as `saved`, whose actions are
    /// `actions`: a new environment reset from `seed` and stepped with them
    /// as training did, which must end where the checkpoint says (the same
    /// step of an episode with the same return, the same generator).
    fn resumed(
        env: Box<dyn Env>,
        seed: u64,
        saved: &checkpoint::LaneProgress,
        actions: &[f32],
    ) -> Result<Lane, String> {
        let mut lane = Lane::new(env, seed, true);
        let width = match &lane.action {
            crate::learners::ActionBuf::Discrete(_) => 1,
            crate::learners::ActionBuf::Continuous(v) => v.len(),
        };
        let refused = |what: &str| format!("resuming environment {seed} of the lockstep: {what}");
        if width == 0 || actions.len() as u64 != saved.total_steps.saturating_mul(width as u64) {
            return Err(refused("the action history does not hold its steps"));
        }
        for a in actions.chunks_exact(width) {
            match &mut lane.action {
                crate::learners::ActionBuf::Discrete(d) => *d = a[0] as u32,
                crate::learners::ActionBuf::Continuous(v) => v.copy_from_slice(a),
            }
            let r = lane.step();
            lane.advance(r.terminated || r.truncated);
        }
        let same = lane.steps == saved.steps
            && lane.reward.to_bits() == saved.reward.to_bits()
            && lane.rng.saved() == saved.env_rng;
        if !same {
            return Err(refused(
                "replaying its actions does not end where it stood (its episode's steps or return, or its generator, differ)",
            ));
        }
        (lane.loss_sum, lane.losses) = (saved.loss_sum, saved.losses);
        Ok(lane)
    }

    /// Steps the environment with `self.action` from `self.obs`: the next
    /// observation in `self.next`, the action kept in the history.
    fn step(&mut self) -> crate::envs::StepResult {
        let r = self
            .env
            .step(self.action.as_env_action(), &mut self.rng, &mut self.next64);
        super::to_f32(&self.next64, &mut self.next);
        if let Some(h) = self.history.as_mut() {
            h.push(&self.action);
        }
        self.reward += r.reward;
        self.steps += 1;
        self.total_steps += 1;
        r
    }

    /// Moves on after a step: a new episode if it `ended` (after
    /// [`Lane::close`] took its record, in training), else the next
    /// observation.
    fn advance(&mut self, ended: bool) {
        if ended {
            (self.reward, self.steps, self.loss_sum, self.losses) = (0.0, 0, 0.0, 0);
            self.env.reset(&mut self.rng, &mut self.obs64);
            super::to_f32(&self.obs64, &mut self.obs);
        } else {
            std::mem::swap(&mut self.obs, &mut self.next);
        }
    }

    /// The episode so far as a record.
    fn record(&self, episode: usize, wall_s: f64) -> EpisodeRecord {
        EpisodeRecord {
            episode,
            reward: self.reward,
            steps: self.steps,
            loss: (self.losses > 0).then(|| self.loss_sum / f64::from(self.losses)),
            wall_s,
        }
    }

    /// Where the lane stands, for a checkpoint.
    fn progress(&self) -> checkpoint::LaneProgress {
        checkpoint::LaneProgress {
            total_steps: self.total_steps,
            steps: self.steps,
            reward: self.reward,
            loss_sum: self.loss_sum,
            losses: self.losses,
            env_rng: self.rng.saved(),
        }
    }
}

/// Trains `learner` on `lanes` environments from `make_env` stepped in
/// lockstep, as Stable-Baselines3's vectorised environments: environment
/// `i` resets from `env_seed + i` (as `make_vec_env`), then plain resets;
/// each round acts and observes on environment 0, 1, …, `lanes − 1` in
/// turn, then runs the updates due. Episodes are recorded as they end, in
/// that order. The budget counts steps over all environments (checked
/// after each round) or finished episodes. Episodes still running when the
/// budget is spent are recorded as cut. Solve checks, periodic evaluations
/// and checkpoints run as in [`train`], between rounds instead of between
/// episodes (an evaluation's `episodes` counts those finished by then); a
/// checkpoint keeps every environment's actions, which a resumed run
/// replays on new environments (see [`checkpoint`]).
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
    persist: Persist<'_>,
) -> Result<Training, String> {
    let keeps_history = persist.every_steps.is_some() || persist.resume.is_some();
    let first = |every: Option<u64>| every.unwrap_or(u64::MAX);
    let (mut all, mut out, mut total_steps, mut next_solve, mut next_periodic, clock) =
        match persist.resume {
            None => (
                (0..lanes as u64)
                    .map(|i| Ok(Lane::new(make_env()?, env_seed + i, keeps_history)))
                    .collect::<Result<Vec<_>, String>>()?,
                Training::default(),
                0u64,
                first(solve.map(|s| s.every_steps)),
                first(periodic.map(|p| p.every_steps)),
                Clock::start(0.0, Some(0.0)),
            ),
            Some(saved) => {
                let p = saved.progress;
                if p.lanes.len() != lanes {
                    return Err(format!(
                        "the checkpoint is of {} environments in lockstep, not {lanes}",
                        p.lanes.len()
                    ));
                }
                let actions = saved.history.unwrap_or_default();
                let mut rest = actions.as_slice();
                let mut all = Vec::with_capacity(lanes);
                let width = match make_env()?.action_space() {
                    crate::envs::Space::Discrete { .. } => 1,
                    crate::envs::Space::Box { low, .. } => low.len(),
                };
                for (i, lane) in p.lanes.iter().enumerate() {
                    let n = usize::try_from(lane.total_steps)
                        .ok()
                        .and_then(|n| n.checked_mul(width))
                        .filter(|&n| n <= rest.len())
                        .ok_or("the checkpoint's action history is shorter than its steps")?;
                    let (mine, others) = rest.split_at(n);
                    rest = others;
                    all.push(Lane::resumed(make_env()?, env_seed + i as u64, lane, mine)?);
                }
                if !rest.is_empty() {
                    return Err("the checkpoint's action history is longer than its steps".into());
                }
                progress.inc(match budget {
                    Budget::Episodes(_) => p.episodes.len() as u64,
                    Budget::Steps(_) => p.total_steps,
                });
                let out = Training {
                    episodes: p.episodes,
                    solved: p.solved,
                    evaluations: p.evaluations,
                    best: p.best,
                    best_saved: saved.best,
                    cpu_s: None,
                };
                (
                    all,
                    out,
                    p.total_steps,
                    p.next_solve,
                    p.next_periodic,
                    Clock::start(p.wall_s, p.cpu_s),
                )
            }
        };
    let mut checkpoints = persist
        .every_steps
        .zip(persist.save)
        .map(|(every, save)| Checkpoints::new(every.max(1), save, total_steps));
    let fail = |e: rlcore::Error| e.to_string();
    loop {
        let spent = match budget {
            Budget::Steps(n) => total_steps >= n,
            Budget::Episodes(n) => out.episodes.len() >= n,
        };
        let done = spent || out.solved.is_some();
        if let Some(p) = &periodic {
            if total_steps >= next_periodic {
                next_periodic = next_multiple(total_steps, p.every_steps);
                let env = &mut *make_env()?;
                evaluate_periodically(&mut out, total_steps, p, env, learner, &clock)?;
            }
        }
        // Between rounds, the loop's whole state is the lanes, the
        // counters and the agent: a checkpoint here resumes exactly.
        if let Some(checkpoints) = checkpoints.as_mut() {
            checkpoints.save_state_if_due(total_steps, done, learner, |agent, every| {
                let mut history = Vec::new();
                for lane in &all {
                    history
                        .extend_from_slice(lane.history.as_ref().map_or(&[][..], |h| h.actions()));
                }
                checkpoint::Saved {
                    progress: checkpoint::Progress {
                        episodes: out.episodes.clone(),
                        total_steps,
                        env_rng: all[0].rng.saved(),
                        next_solve,
                        next_periodic,
                        solved: out.solved,
                        evaluations: out.evaluations.clone(),
                        best: out.best,
                        wall_s: clock.wall(),
                        cpu_s: clock.cpu(),
                        checkpoint_every: every,
                        lanes: all.iter().map(Lane::progress).collect(),
                    },
                    agent,
                    best: out.best_saved.clone(),
                    history: Some(history),
                }
            })?;
        }
        if done {
            // One more evaluation at the end, unless one just ran (after the
            // checkpoint, as in `train`).
            if let Some(p) = &periodic {
                if out.evaluations.last().map(|e| e.steps) != Some(total_steps) {
                    let env = &mut *make_env()?;
                    evaluate_periodically(&mut out, total_steps, p, env, learner, &clock)?;
                }
            }
            break;
        }
        for lane in all.iter_mut() {
            learner
                .act(&lane.obs, true, &mut lane.action)
                .map_err(fail)?;
            let r = lane.step();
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
            total_steps += 1;
            if let Budget::Steps(_) = budget {
                progress.inc(1);
            }
            let ended = r.terminated || r.truncated;
            if ended {
                out.episodes
                    .push(lane.record(out.episodes.len(), clock.wall()));
                if let Budget::Episodes(_) = budget {
                    progress.inc(1);
                }
            }
            lane.advance(ended);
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
    for lane in all.iter().filter(|lane| lane.steps > 0) {
        out.episodes
            .push(lane.record(out.episodes.len(), clock.wall()));
    }
    out.cpu_s = clock.cpu();
    Ok(out)
}
