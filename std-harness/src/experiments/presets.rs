//! Named presets: the seed project's table rows with its hyperparameters,
//! and beside them the best configurations found here.
//!
//! Each preset fixes the environment, the agent's configuration and the
//! budget, and says how `reproduce` scores it and what the seed reported.

use rlcore::agents::actor::ActionBounds;
use rlcore::agents::ddpg::DdpgConfig;
use rlcore::agents::dqn::{DqnConfig, TargetUpdate};
use rlcore::agents::noise::{EpsilonUse, Exploration, NoiseProcess};
use rlcore::agents::ppo::{ObsNorm, PpoConfig, PpoPolicy, RewardNorm, Sde};
use rlcore::agents::sac::SacConfig;
use rlcore::agents::sarsa::SarsaConfig;
use rlcore::agents::td3::Td3Config;
use rlcore::nn::loss::Regression;
use rlcore::nn::{Activation, Activation::*, CriticShape, Dense, Init, MlpShape};
use rlcore::optim::{AdamConfig, Optimizer};
use rlcore::prioritized::PrioritizedConfig;
use rlcore::{Clock, Schedule};

use super::agents::AgentConfig;
use super::run::PERIODIC_SEED_OFFSET;
use super::{Budget, Periodic, SolveCheck};

/// How `reproduce` turns a run into one number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Metric {
    /// Mean training return over episodes `from..to` (the seed's measure).
    TrainingWindow {
        /// First episode (from 0).
        from: usize,
        /// One past the last episode.
        to: usize,
    },
    /// Mean training return over the last `n` episodes.
    LastEpisodes(usize),
    /// Mean return of the evaluation episodes after training (greedy).
    Evaluation,
    /// The same episodes played by the agent of the best periodic
    /// evaluation ([`Preset::keep_best`](Preset#structfield.keep_best)); by
    /// the final agent if there was none.
    BestEvaluation,
    /// Training wall time, in seconds, until the preset's solve check
    /// first passed (infinite if it never did).
    TimeToSolve,
}

impl Metric {
    /// Human-readable description.
    pub fn describe(&self, eval_episodes: usize) -> String {
        match self {
            Metric::TrainingWindow { from, to } => {
                format!("mean training return, episodes {from}–{}", to - 1)
            }
            Metric::LastEpisodes(n) => format!("mean training return, last {n} episodes"),
            Metric::Evaluation => {
                format!("mean greedy return over {eval_episodes} evaluation episodes")
            }
            Metric::BestEvaluation => format!(
                "mean greedy return over {eval_episodes} evaluation episodes of the best periodic evaluation's agent"
            ),
            Metric::TimeToSolve => "training wall s until a greedy evaluation solves it".into(),
        }
    }
}

/// A figure the seed project reported for a row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeedFigure {
    /// The number.
    pub value: f64,
    /// What it measured, in the report's words.
    pub what: &'static str,
}

/// A named configuration.
#[derive(Clone, Debug)]
pub struct Preset {
    /// Name, as `--preset` takes it.
    pub name: &'static str,
    /// Gymnasium id.
    pub env: &'static str,
    /// The agent and its hyperparameters.
    pub agent: AgentConfig,
    /// Full training budget.
    pub budget: Budget,
    /// The budget of `reproduce --quick`; `None` leaves the preset out of
    /// the quick run (its full budget takes more than a few minutes).
    pub quick_budget: Option<Budget>,
    /// Greedy evaluation episodes after training.
    pub eval_episodes: usize,
    /// How `reproduce` scores a run.
    pub metric: Metric,
    /// The return that counts as solving the environment, if any.
    pub solve_threshold: Option<f64>,
    /// Stop training once greedy evaluations reach the threshold.
    pub solve: Option<SolveCheck>,
    /// Evaluate while training and keep the best agent (`train` does so
    /// unless `--eval-every` says otherwise; `reproduce` always).
    pub keep_best: Option<KeepBest>,
    /// The seed's reported figure, for seed rows.
    pub seed_figure: Option<SeedFigure>,
    /// The target this project set for the row (the issues' numbers).
    pub target: Option<f64>,
    /// One line on where the values come from.
    pub description: &'static str,
}

/// Greedy evaluations at intervals of training, keeping the agent of the
/// best, as RL-Zoo's `EvalCallback` keeps `best_model`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KeepBest {
    /// Evaluate after the episode that crosses each multiple of this many
    /// environment steps, and at the end.
    pub every_steps: u64,
    /// Greedy episodes in each evaluation.
    pub episodes: usize,
}

impl Preset {
    /// A preset scored by 100 greedy evaluation episodes after training,
    /// left out of the quick run, with no threshold, seed figure or target.
    pub fn new(
        name: &'static str,
        env: &'static str,
        agent: AgentConfig,
        budget: Budget,
        description: &'static str,
    ) -> Self {
        Preset {
            name,
            env,
            agent,
            budget,
            quick_budget: None,
            eval_episodes: 100,
            metric: Metric::Evaluation,
            solve_threshold: None,
            solve: None,
            keep_best: None,
            seed_figure: None,
            target: None,
            description,
        }
    }

    /// Runs in `reproduce --quick` with `budget`.
    pub fn quick(mut self, budget: Budget) -> Self {
        self.quick_budget = Some(budget);
        self
    }

    /// Runs in `reproduce --quick` with the full budget.
    pub fn quick_in_full(self) -> Self {
        let budget = self.budget;
        self.quick(budget)
    }

    /// Plays `n` greedy evaluation episodes after training.
    pub fn eval_episodes(mut self, n: usize) -> Self {
        self.eval_episodes = n;
        self
    }

    /// Scores a run by `metric`.
    pub fn metric(mut self, metric: Metric) -> Self {
        self.metric = metric;
        self
    }

    /// Counts a return of `threshold` as solving the environment.
    pub fn solved_at(mut self, threshold: f64) -> Self {
        self.solve_threshold = Some(threshold);
        self
    }

    /// Stops training once a greedy evaluation passes `check`, whose
    /// threshold counts as solving the environment.
    pub fn stop_when_solved(mut self, check: SolveCheck) -> Self {
        self.solve = Some(check);
        self.solved_at(check.threshold)
    }

    /// Evaluates while training and keeps the best agent.
    pub fn keep_best(mut self, keep: KeepBest) -> Self {
        self.keep_best = Some(keep);
        self
    }

    /// The figure the seed reported for the row.
    pub fn seed_figure(mut self, figure: SeedFigure) -> Self {
        self.seed_figure = Some(figure);
        self
    }

    /// The target this project set for the row.
    pub fn target(mut self, target: f64) -> Self {
        self.target = Some(target);
        self
    }

    /// The periodic evaluations of
    /// [`Preset::keep_best`](Preset#structfield.keep_best) for `seed`, as
    /// `train --eval-every` makes them.
    pub fn periodic(&self, seed: u64) -> Option<Periodic> {
        self.keep_best.map(|k| Periodic {
            every_steps: k.every_steps,
            episodes: k.episodes,
            seed: seed + PERIODIC_SEED_OFFSET,
        })
    }
}

/// A dense ReLU layer with Xavier initialisation, as the seed initialised
/// every non-tanh layer (`np.sqrt(6/(input_size + nodes))`).
const fn xavier_relu(units: usize) -> Dense {
    let mut d = Dense::new(units, Relu);
    d.init = Init::XavierUniform;
    d
}

/// The seed's Table II CartPole row as its code ran it (see
/// [`DqnConfig::default`]), with the seed's Xavier initialisation, its
/// per-episode schedules to the episode, and its blended target.
///
/// `train_dqn` (appendix M) decays before each episode, the first one
/// included, while `epsilon > 0.01`: `epsilon -= 0.99 / 300` and
/// `learning_rate -= 0.00015 / 300`. Episode `k` (from 0) therefore runs
/// with ε = 1 − 0.0033·(k + 1) and α = 0.002 − 5·10⁻⁷·(k + 1), and the
/// float64 sum leaves ε at 0.0100000000000028 after 300 decrements, so a
/// 301st brings both to their floors from episode 300 on: ε = 0.0067
/// (Table II says 1 → 0.1; the script never goes there), α = 0.0018495.
/// The update regresses on `0.1·Q(s, a) + 0.9·y` (appendix I, `rate =
/// 0.9`), which under Adam changes little more than the logged loss.
pub fn seed_cartpole_dqn() -> DqnConfig {
    DqnConfig {
        network: MlpShape::new(4)
            .layer(xavier_relu(12))
            .layer(xavier_relu(24))
            .dense(2, Linear),
        learning_rate: Schedule::Linear {
            start: 0.0019995,
            end: 0.0018495,
            steps: 300,
        },
        learning_rate_clock: Clock::Episodes,
        epsilon: Schedule::Linear {
            start: 0.9967,
            end: 0.0067,
            steps: 300,
        },
        epsilon_clock: Clock::Episodes,
        seed_blended_target: true,
        ..DqnConfig::default()
    }
}

/// The seed's Table II LunarLander row (α 0.001, γ 0.95, ε 1 → 0.01, batch
/// 64, C = 100) on the network of its appendix R (4 × 128 ReLU; that
/// appendix reproduces the Breakout script, whose network it shares).
pub fn seed_lunarlander_dqn() -> DqnConfig {
    DqnConfig {
        network: MlpShape::new(8)
            .layer(xavier_relu(128))
            .layer(xavier_relu(128))
            .layer(xavier_relu(128))
            .layer(xavier_relu(128))
            .dense(4, Linear),
        replay_capacity: 100_000,
        batch_size: 64,
        gamma: 0.95,
        optimizer: Optimizer::Adam(AdamConfig {
            learning_rate: 1e-3,
            ..AdamConfig::default()
        }),
        learning_rate: Schedule::Constant(1e-3),
        epsilon: Schedule::Linear {
            start: 1.0,
            end: 0.01,
            steps: 300,
        },
        epsilon_clock: Clock::Episodes,
        learning_starts: 64,
        target_update: TargetUpdate::Hard { every: 100 },
        ..DqnConfig::default()
    }
}

/// The environment of the seed's Breakout row: Breakout's RAM through the
/// Gymnasium bridge. Gymnasium 1.4 with ale-py 0.12 no longer registers
/// `Breakout-ram-v0`; `Breakout-v0` with `obs_type="ram"` is the same
/// environment (frame skip 2–4, sticky actions 0.25, game over ends it).
pub const BREAKOUT_RAM: &str = "gym:Breakout-v0,obs_type=ram";

/// The seed's Table II Breakout row as its code (appendix Q) ran it: 4 ×
/// 128 ReLU on the raw RAM bytes, MSE, Adam, γ 0.99, batch 32 (the table
/// says 128; the script passes 32), an update every step once 32
/// transitions are stored, a target copy every 100 updates (the script's
/// C = 100 counts steps, which differ from updates only by those first 32),
/// replay of 10⁶ transitions, and, per episode, ε 1 → 0.01 and α 2·10⁻⁴ →
/// 5·10⁻⁵ linearly over 300 episodes (`epsilon -= 0.99 / 300`,
/// `learning_rate -= 0.00015 / 300` while `epsilon > 0.01` and
/// `learning_rate > lr_low`).
///
/// As in [`seed_cartpole_dqn`], `train_dqn` decays before each episode, the
/// first one included, so episode `k` (from 0) runs with ε = 1 −
/// 0.0033·(k + 1) and α = 2·10⁻⁴ − 5·10⁻⁷·(k + 1). Here the float64 sums
/// leave α at 4.99999999999983·10⁻⁵ after 300 decrements, below `lr_low`,
/// so the decay stops there: from episode 299 on, ε = 0.0100000000000028
/// and α = 5·10⁻⁵. (Until 2026-12-14 this preset started at ε = 1 and
/// α = 2·10⁻⁴, one episode behind the script.)
pub fn seed_breakout_ram_dqn() -> DqnConfig {
    DqnConfig {
        network: MlpShape::new(128)
            .layer(xavier_relu(128))
            .layer(xavier_relu(128))
            .layer(xavier_relu(128))
            .layer(xavier_relu(128))
            .dense(4, Linear),
        replay_capacity: 1_000_000,
        batch_size: 32,
        gamma: 0.99,
        optimizer: Optimizer::Adam(AdamConfig {
            learning_rate: 2e-4,
            ..AdamConfig::default()
        }),
        learning_rate: Schedule::Linear {
            start: 1.995e-4,
            end: 5e-5,
            steps: 299,
        },
        learning_rate_clock: Clock::Episodes,
        epsilon: Schedule::Linear {
            start: 0.9967,
            end: 0.01,
            steps: 299,
        },
        epsilon_clock: Clock::Episodes,
        learning_starts: 32,
        target_update: TargetUpdate::Hard { every: 100 },
        seed_blended_target: true,
        ..DqnConfig::default()
    }
}

/// CartPole-v1 tuned for wall time to a solved greedy policy.
pub fn fast_cartpole_dqn() -> DqnConfig {
    DqnConfig {
        network: MlpShape::new(4)
            .dense(64, Relu)
            .dense(64, Relu)
            .dense(2, Linear),
        replay_capacity: 50_000,
        batch_size: 64,
        gamma: 0.99,
        optimizer: Optimizer::Adam(AdamConfig {
            learning_rate: 2.3e-3,
            ..AdamConfig::default()
        }),
        learning_rate: Schedule::Constant(2.3e-3),
        epsilon: Schedule::Linear {
            start: 1.0,
            end: 0.04,
            steps: 8_000,
        },
        epsilon_clock: Clock::Steps,
        learning_starts: 1_000,
        train_every: 4,
        gradient_steps: 2,
        target_update: TargetUpdate::Hard { every: 20 },
        loss: Regression::Mse,
        max_grad_norm: 10.0,
        double_dqn: true,
        ..DqnConfig::default()
    }
}

/// The seed's CartPole-v0 protocol (400 episodes, scored over episodes
/// 250–350) with [`fast_cartpole_dqn`]'s hyperparameters and a target
/// network copied every 100 updates.
pub fn tuned_cartpole_v0_dqn() -> DqnConfig {
    DqnConfig {
        target_update: TargetUpdate::Hard { every: 100 },
        ..fast_cartpole_dqn()
    }
}

/// LunarLander-v3 tuned for the evaluation target: Double DQN after
/// RL-Zoo's preset (256-256, batch 128, Adam 6.3·10⁻⁴, target every 250
/// updates), with the learning rate decayed linearly to 0 over the 300,000
/// steps so that the policy settles (greedy 235.5 ± 28.5 over seeds 0–2,
/// against 199.4 ± 52.4 at a constant rate).
pub fn best_lunarlander_dqn() -> DqnConfig {
    DqnConfig {
        network: MlpShape::new(8)
            .dense(256, Relu)
            .dense(256, Relu)
            .dense(4, Linear),
        replay_capacity: 100_000,
        batch_size: 128,
        gamma: 0.99,
        optimizer: Optimizer::Adam(AdamConfig {
            learning_rate: 6.3e-4,
            ..AdamConfig::default()
        }),
        learning_rate: Schedule::Linear {
            start: 6.3e-4,
            end: 0.0,
            steps: 300_000,
        },
        learning_rate_clock: Clock::Steps,
        epsilon: Schedule::Linear {
            start: 1.0,
            end: 0.05,
            steps: 60_000,
        },
        epsilon_clock: Clock::Steps,
        learning_starts: 5_000,
        train_every: 4,
        gradient_steps: 1,
        target_update: TargetUpdate::Hard { every: 250 },
        loss: Regression::Huber { delta: 1.0 },
        max_grad_norm: 10.0,
        double_dqn: true,
        ..DqnConfig::default()
    }
}

/// Schaul et al.'s proportional prioritised replay (α 0.6, β 0.4 → 1,
/// annealed over `steps` environment steps, ε 10⁻⁶).
fn schaul_prioritized(steps: u32) -> PrioritizedConfig {
    PrioritizedConfig {
        alpha: 0.6,
        beta: Schedule::Linear {
            start: 0.4,
            end: 1.0,
            steps,
        },
        beta_clock: Clock::Steps,
        epsilon: 1e-6,
    }
}

/// [`fast_cartpole_dqn`] with prioritised replay, β reaching 1 at its
/// 30,000-step budget; nothing else changed, so that the two compare.
pub fn per_cartpole_dqn() -> DqnConfig {
    DqnConfig {
        prioritized: Some(schaul_prioritized(30_000)),
        ..fast_cartpole_dqn()
    }
}

/// [`best_lunarlander_dqn`] with prioritised replay, β reaching 1 at its
/// 300,000-step budget; nothing else changed (Schaul et al. also divide
/// the learning rate by 4; not done here, to compare like with like).
pub fn per_lunarlander_dqn() -> DqnConfig {
    DqnConfig {
        prioritized: Some(schaul_prioritized(300_000)),
        ..best_lunarlander_dqn()
    }
}

/// A two-hidden-layer ReLU network.
pub const fn mlp(inputs: usize, hidden: [usize; 2], outputs: usize, out: Activation) -> MlpShape {
    MlpShape::new(inputs)
        .dense(hidden[0], Relu)
        .dense(hidden[1], Relu)
        .dense(outputs, out)
}

/// A critic over the concatenated `[s, a]` with two hidden ReLU layers.
pub const fn concat_critic(obs: usize, act: usize, hidden: [usize; 2]) -> CriticShape {
    CriticShape::Concat {
        state_dim: obs,
        trunk: mlp(obs + act, hidden, 1, Linear),
    }
}

/// Symmetric bounds `±bound` in `dims` dimensions.
fn bounds(dims: usize, bound: f32) -> ActionBounds {
    ActionBounds::symmetric(dims, bound)
}

/// RLtools' TD3 for Pendulum (`td3/cpu/training.h` and the library's
/// `td3::DefaultParameters`): 64-64 ReLU actor and critics, γ 0.99, τ 0.005,
/// Adam 10⁻³, delay 2, target noise 0.2 clipped at 0.5, exploration noise
/// 0.1 from the first step, batch 100, replay 10,000, updates from the
/// 102nd transition. (RLtools samples a separate batch for each critic;
/// this TD3, as Fujimoto et al.'s, shares one.)
pub fn rltools_td3(obs: usize, act: usize, action_bounds: ActionBounds) -> Td3Config {
    Td3Config {
        actor: mlp(obs, [64, 64], act, Tanh),
        critic: concat_critic(obs, act, [64, 64]),
        action_bounds,
        replay_capacity: 10_000,
        batch_size: 100,
        gamma: 0.99,
        tau: 0.005,
        learning_starts: 102,
        random_steps: 0,
        ..Td3Config::default()
    }
}

/// RL-Zoo's TD3 for Pendulum and BipedalWalker (SB3 defaults, [400, 300]):
/// the agent's `Default`. RL-Zoo's BipedalWalker preset trains once per
/// episode, as many updates as the episode had steps; this one updates after
/// every step, as Fujimoto et al. do: the same number of updates.
pub fn zoo_td3(obs: usize, act: usize, action_bounds: ActionBounds) -> Td3Config {
    Td3Config {
        actor: mlp(obs, [400, 300], act, Tanh),
        critic: concat_critic(obs, act, [400, 300]),
        action_bounds,
        ..Td3Config::default()
    }
}

/// RL-Zoo's BipedalWalker TD3 given 500,000 steps, with both learning rates
/// decayed linearly from 1e-3 to 0 over them. At 300,000 steps and a
/// constant rate one seed in three passed 300 (312.1, 251.2, 260.5): seed 1
/// was still climbing, seed 2 swinging between 180 and 290.
pub fn best_bipedalwalker_td3() -> Td3Config {
    let decay = Schedule::Linear {
        start: 1e-3,
        end: 0.0,
        steps: 500_000,
    };
    Td3Config {
        actor_learning_rate: decay,
        critic_learning_rate: decay,
        ..zoo_td3(24, 4, bounds(4, 1.0))
    }
}

/// RL-Zoo's Pendulum DDPG preset: TD3's without the twin, the delay and the
/// target smoothing.
pub fn zoo_ddpg(obs: usize, act: usize, action_bounds: ActionBounds) -> DdpgConfig {
    let td3 = Td3Config::default();
    DdpgConfig {
        actor: mlp(obs, [400, 300], act, Tanh),
        critic: concat_critic(obs, act, [400, 300]),
        action_bounds,
        replay_capacity: td3.replay_capacity,
        batch_size: td3.batch_size,
        gamma: td3.gamma,
        tau: td3.tau,
        optimizer: td3.optimizer,
        actor_learning_rate: Schedule::Constant(1e-3),
        critic_learning_rate: Schedule::Constant(1e-3),
        learning_rate_clock: Clock::Steps,
        exploration: Exploration::gaussian(0.1),
        learning_starts: td3.learning_starts,
        random_steps: td3.random_steps,
        ..DdpgConfig::default()
    }
}

/// RL-Zoo's Pendulum SAC ([256, 256], SB3 defaults): the agent's `Default`.
pub fn zoo_sac(obs: usize, act: usize, action_bounds: ActionBounds) -> SacConfig {
    SacConfig {
        actor: mlp(obs, [256, 256], 2 * act, Linear),
        critic: concat_critic(obs, act, [256, 256]),
        action_bounds,
        ..SacConfig::default()
    }
}

/// DDPG at RLtools' sizes: 64-64 networks, batch 100, replay 10,000.
pub fn small_ddpg(obs: usize, act: usize, action_bounds: ActionBounds) -> DdpgConfig {
    let td3 = rltools_td3(obs, act, action_bounds);
    DdpgConfig {
        actor: td3.actor,
        critic: td3.critic,
        replay_capacity: td3.replay_capacity,
        batch_size: td3.batch_size,
        gamma: td3.gamma,
        tau: td3.tau,
        learning_starts: td3.learning_starts,
        random_steps: 0,
        ..zoo_ddpg(obs, act, action_bounds)
    }
}

/// SAC at RLtools' sizes: 64-64 networks, batch 100, replay 10,000.
pub fn small_sac(obs: usize, act: usize, action_bounds: ActionBounds) -> SacConfig {
    let td3 = rltools_td3(obs, act, action_bounds);
    SacConfig {
        actor: mlp(obs, [64, 64], 2 * act, Linear),
        critic: td3.critic,
        action_bounds,
        replay_capacity: td3.replay_capacity,
        batch_size: td3.batch_size,
        learning_starts: td3.learning_starts,
        ..SacConfig::default()
    }
}

/// SAC for LunarLanderContinuous-v3, after RL-Zoo's preset (lr 7.3·10⁻⁴,
/// batch 256, τ 0.01, γ 0.99, 10,000 random steps first) with 256-256
/// networks instead of 400-300.
pub fn lunarlander_continuous_sac() -> SacConfig {
    let lr = Schedule::Constant(7.3e-4);
    SacConfig {
        actor: mlp(8, [256, 256], 4, Linear),
        critic: concat_critic(8, 2, [256, 256]),
        action_bounds: bounds(2, 1.0),
        replay_capacity: 300_000,
        batch_size: 256,
        gamma: 0.99,
        tau: 0.01,
        actor_learning_rate: lr,
        critic_learning_rate: lr,
        alpha_learning_rate: lr,
        learning_starts: 10_000,
        random_steps: 10_000,
        ..SacConfig::default()
    }
}

/// The seed's Table III BipedalWalker row (critic α 0.001, actor α 0.0001,
/// γ 0.99, batch 128, τ 0.001, ε 1 →ᴸ 0.01) with the networks of its DDPG
/// script (appendix T, the uncommented set): actor 320-640 ReLU with a tanh
/// output; critic with a state branch 320 ReLU → 640 linear, an action
/// branch 640 linear and a trunk 640 ReLU → 1. The noise is zero-mean (the
/// seed's was not) and gated by ε, decayed linearly over the 2000 episodes.
pub fn seed_bipedal_ddpg() -> DdpgConfig {
    let (obs, act) = (24, 4);
    DdpgConfig {
        actor: MlpShape::new(obs)
            .dense(320, Relu)
            .dense(640, Relu)
            .dense(act, Tanh)
            .init(Init::DDPG_OUTPUT),
        critic: CriticShape::Branched {
            state: MlpShape::new(obs).dense(320, Relu).dense(640, Linear),
            action: MlpShape::new(act).dense(640, Linear),
            trunk: MlpShape::new(1280)
                .dense(640, Relu)
                .dense(1, Linear)
                .init(Init::DDPG_OUTPUT),
        },
        action_bounds: bounds(act, 1.0),
        replay_capacity: 1_000_000,
        batch_size: 128,
        exploration: Exploration {
            noise: NoiseProcess::Gaussian { std_dev: 1.0 },
            epsilon: Schedule::Linear {
                start: 1.0,
                end: 0.01,
                steps: 2000,
            },
            epsilon_clock: Clock::Episodes,
            epsilon_use: EpsilonUse::Gate,
        },
        ..DdpgConfig::default()
    }
}

/// RL-Zoo's PPO (`hyperparams/ppo.yml`) with SB3's `MlpPolicy`: separate
/// 64-64 tanh actor and critic, the actor's output layer drawn small
/// (±0.01, for SB3's orthogonal gain 0.01: a near-uniform first policy),
/// Adam ε 10⁻⁵, clip range 0.2, batch 64, 10 epochs, GAE λ 0.95, γ 0.99,
/// value weight 0.5, gradient norm 0.5 unless the row says otherwise.
/// RL-Zoo's `normalize: true` (VecNormalize: observations, and rewards by
/// the discounted return with the agent's γ) is `obs_norm` and
/// `reward_norm` with SB3's defaults.
fn zoo_ppo(
    obs: usize,
    policy: PpoPolicy,
    outputs: usize,
    n_envs: usize,
    n_steps: usize,
    tweak: impl FnOnce(&mut PpoConfig),
) -> PpoConfig {
    let hidden = |inputs| MlpShape::new(inputs).dense(64, Tanh).dense(64, Tanh);
    let mut cfg = PpoConfig {
        actor: hidden(obs).layer(Dense {
            units: outputs,
            activation: Linear,
            init: Init::Uniform(0.01),
            dropout: 0.0,
        }),
        critic: hidden(obs).dense(1, Linear),
        policy,
        n_envs,
        n_steps,
        batch_size: 64,
        n_epochs: 10,
        gamma: 0.99,
        gae_lambda: 0.95,
        clip_range: Schedule::Constant(0.2),
        learning_rate: Schedule::Constant(3e-4),
        ..PpoConfig::default()
    };
    tweak(&mut cfg);
    cfg
}

/// `shape` with torch's default `nn.Linear` initialisation (SB3's
/// `ortho_init=False`): weights and biases uniform in ±1/√fan_in.
fn torch_default_init(shape: &MlpShape) -> MlpShape {
    let mut out = MlpShape::new(shape.inputs());
    for (i, layer) in shape.layers().iter().enumerate() {
        let limit = 1.0 / (shape.layer_inputs(i) as f32).sqrt();
        out = out.layer(Dense {
            init: Init::Uniform(limit),
            ..*layer
        });
    }
    out
}

/// `lin_x` of RL-Zoo: from `x` to 0 over the run's steps.
fn lin(start: f32, steps: u32) -> Schedule {
    Schedule::Linear {
        start,
        end: 0.0,
        steps,
    }
}

fn gaussian(dims: usize, bound: f32, log_std_init: f32) -> PpoPolicy {
    PpoPolicy::Gaussian {
        bounds: bounds(dims, bound),
        log_std_init,
        squash: false,
    }
}

/// SB3's default PPO for `obs` observations and `outputs` policy outputs
/// (actions for a categorical policy, dimensions for a Gaussian one): one
/// environment × 2,048 steps, 10 epochs of batch 64, 64-64 tanh networks,
/// γ 0.99, λ 0.95, clip 0.2, Adam at 3·10⁻⁴ (`train --agent ppo`).
pub fn sb3_default_ppo(obs: usize, policy: PpoPolicy, outputs: usize) -> PpoConfig {
    zoo_ppo(obs, policy, outputs, 1, 2048, |_| {})
}

/// RL-Zoo's CartPole-v1 PPO: 8 environments of 32 steps, batch 256, 20
/// epochs, γ 0.98, λ 0.8, learning rate and clip range linear to 0.
pub fn zoo_cartpole_ppo() -> PpoConfig {
    zoo_ppo(4, PpoPolicy::Categorical, 2, 8, 32, |c| {
        c.batch_size = 256;
        c.n_epochs = 20;
        c.gamma = 0.98;
        c.gae_lambda = 0.8;
        c.learning_rate = lin(1e-3, 100_000);
        c.clip_range = lin(0.2, 100_000);
    })
}

/// RL-Zoo's published PPO score for an environment (`benchmark.md`: mean
/// and standard deviation of the evaluation episodes of its one trained
/// agent; LunarLander's are for v2, the environment before v3).
fn zoo_ppo_score(env: &str) -> Option<(f64, f64)> {
    Some(match env {
        "CartPole-v1" => (500.0, 0.0),
        "Pendulum-v1" => (-172.225, 104.159),
        "Acrobot-v1" => (-73.506, 18.201),
        "MountainCarContinuous-v0" => (88.343, 2.572),
        "LunarLander-v3" => (242.119, 31.823),
        "LunarLanderContinuous-v3" => (270.863, 32.072),
        "BipedalWalker-v3" => (213.299, 129.490),
        _ => return None,
    })
}

/// A PPO preset, scored by its greedy evaluation; its target is RL-Zoo's
/// published score less one standard deviation (within one of it, or
/// better).
fn ppo_preset(
    name: &'static str,
    env: &'static str,
    cfg: PpoConfig,
    steps: u64,
    description: &'static str,
) -> Preset {
    let budget = Budget::Steps(steps);
    Preset {
        target: zoo_ppo_score(env).map(|(mean, sd)| mean - sd),
        ..Preset::new(name, env, AgentConfig::Ppo(cfg), budget, description)
    }
}

/// RL-Zoo's MountainCarContinuous-v0 PPO (gSDE), its Gaussian squashed by
/// `tanh` onto the bounds if `squash` (SB3's `squash_output`).
fn zoo_mountaincar_continuous_ppo(squash: bool) -> PpoConfig {
    let policy = PpoPolicy::Gaussian {
        bounds: bounds(1, 1.0),
        log_std_init: -3.29,
        squash,
    };
    zoo_ppo(2, policy, 1, 1, 8, |c| {
        c.actor = torch_default_init(&c.actor);
        c.critic = torch_default_init(&c.critic);
        c.sde = Some(Sde { sample_freq: 0 });
        c.batch_size = 8;
        c.gamma = 0.9999;
        c.learning_rate = Schedule::Constant(7.77e-5);
        c.ent_coef = 0.00429;
        c.clip_range = Schedule::Constant(0.1);
        c.gae_lambda = 0.9;
        c.max_grad_norm = 5.0;
        c.vf_coef = 0.19;
        c.obs_norm = Some(ObsNorm::default());
        c.reward_norm = Some(RewardNorm::default());
    })
}

/// The PPO presets: RL-Zoo's hyperparameters at its budgets.
fn ppo_presets() -> Vec<Preset> {
    let n = ObsNorm::default();
    let r = RewardNorm::default();
    vec![
        ppo_preset(
            "fast-cartpole-v1-ppo",
            "CartPole-v1",
            zoo_cartpole_ppo(),
            100_000,
            "zoo-cartpole-v1-ppo stopped at the first greedy evaluation (20 episodes, every 1,024 steps) whose mean reaches 475",
        )
        .quick_in_full()
        .metric(Metric::TimeToSolve)
        .stop_when_solved(SolveCheck {
            every_steps: 1_024,
            episodes: 20,
            threshold: 475.0,
            seed: 10_000,
        })
        .target(1.0),
        ppo_preset(
            "zoo-cartpole-v1-ppo",
            "CartPole-v1",
            zoo_cartpole_ppo(),
            100_000,
            "RL-Zoo's CartPole-v1 PPO: 8 envs x 32 steps, batch 256, 20 epochs, gamma 0.98, lambda 0.8, lr and clip linear from 1e-3 and 0.2, 100k steps",
        )
        .quick_in_full(),
        ppo_preset(
            "cartpole-v1-ppo-shared",
            "CartPole-v1",
            PpoConfig {
                shared: true,
                actor: zoo_ppo(4, PpoPolicy::Categorical, 3, 8, 32, |_| {}).actor,
                vf_coef: 0.05,
                ..zoo_cartpole_ppo()
            },
            100_000,
            "zoo-cartpole-v1-ppo with one 64-64 tanh network for policy and value (a third, linear output, initialised as the logits; SB3's shared net_arch) and vf_coef 0.05 (at RL-Zoo's 0.5 the value loss swamped the shared layers: 245.9 +- 245.6 over 5 seeds, two collapsing)",
        ),
        ppo_preset(
            "zoo-pendulum-ppo",
            "Pendulum-v1",
            zoo_ppo(3, gaussian(1, 2.0, 0.0), 1, 4, 1024, |c| {
                c.gamma = 0.9;
                c.learning_rate = Schedule::Constant(1e-3);
                c.sde = Some(Sde { sample_freq: 4 });
            }),
            100_000,
            "RL-Zoo's Pendulum-v1 PPO: 4 envs x 1024 steps, batch 64, 10 epochs, gamma 0.9, lr 1e-3, gSDE with new noise every 4 steps, 100k steps",
        ),
        ppo_preset(
            "zoo-acrobot-ppo",
            "Acrobot-v1",
            zoo_ppo(6, PpoPolicy::Categorical, 3, 16, 256, |c| {
                c.n_epochs = 4;
                c.gae_lambda = 0.94;
                c.obs_norm = Some(n);
                c.reward_norm = Some(r);
            }),
            1_000_000,
            "RL-Zoo's Acrobot-v1 PPO: 16 envs x 256 steps, 4 epochs, lambda 0.94, observations and rewards normalised, 1M steps",
        ),
        ppo_preset(
            "zoo-mountaincarcontinuous-ppo",
            "MountainCarContinuous-v0",
            zoo_mountaincar_continuous_ppo(false),
            20_000,
            "RL-Zoo's MountainCarContinuous-v0 PPO: 1 env x 8 steps, 10 epochs, gamma 0.9999, lr 7.77e-5, ent 0.00429, clip 0.1, gSDE with log std from -3.29 (new noise each rollout), SB3's non-orthogonal init, observations and rewards normalised, 20k steps; batch 8 (SB3 takes RL-Zoo's 256 as the whole 8-step rollout)",
        ),
        ppo_preset(
            "best-mountaincarcontinuous-ppo",
            "MountainCarContinuous-v0",
            zoo_mountaincar_continuous_ppo(false),
            20_000,
            "zoo-mountaincarcontinuous-ppo with greedy evaluations of 10 episodes every 1,000 steps keeping the best agent (SB3's EvalCallback with a best-model path), which the row scores: a seed that reaches the flag and later forgets it keeps the agent that reached it",
        )
        .metric(Metric::BestEvaluation)
        .keep_best(KeepBest {
            every_steps: 1_000,
            episodes: 10,
        }),
        ppo_preset(
            "mountaincarcontinuous-ppo-tanh",
            "MountainCarContinuous-v0",
            zoo_mountaincar_continuous_ppo(true),
            20_000,
            "zoo-mountaincarcontinuous-ppo with its Gaussian squashed by tanh onto the bounds (SB3's squash_output, which SB3 allows only with gSDE)",
        ),
        ppo_preset(
            "zoo-lunarlander-ppo",
            "LunarLander-v3",
            zoo_ppo(8, PpoPolicy::Categorical, 4, 16, 1024, |c| {
                c.n_epochs = 4;
                c.gamma = 0.999;
                c.gae_lambda = 0.98;
                c.ent_coef = 0.01;
            }),
            1_000_000,
            "RL-Zoo's LunarLander PPO: 16 envs x 1024 steps, batch 64, 4 epochs, gamma 0.999, lambda 0.98, ent 0.01, 1M steps",
        ),
        ppo_preset(
            "zoo-lunarlandercontinuous-ppo",
            "LunarLanderContinuous-v3",
            zoo_ppo(8, gaussian(2, 1.0, 0.0), 2, 16, 1024, |c| {
                c.n_epochs = 4;
                c.gamma = 0.999;
                c.gae_lambda = 0.98;
                c.ent_coef = 0.01;
            }),
            1_000_000,
            "RL-Zoo's LunarLanderContinuous PPO: 16 envs x 1024 steps, batch 64, 4 epochs, gamma 0.999, lambda 0.98, ent 0.01, 1M steps",
        ),
        ppo_preset(
            "zoo-bipedalwalker-ppo",
            "BipedalWalker-v3",
            zoo_ppo(24, gaussian(4, 1.0, 0.0), 4, 32, 2048, |c| {
                c.gamma = 0.999;
                c.clip_range = Schedule::Constant(0.18);
                c.obs_norm = Some(n);
                c.reward_norm = Some(r);
            }),
            5_000_000,
            "RL-Zoo's BipedalWalker-v3 PPO: 32 envs x 2048 steps, batch 64, 10 epochs, gamma 0.999, lr 3e-4, clip 0.18, observations and rewards normalised, 5M steps",
        ),
    ]
}

/// Every preset.
pub fn all() -> Vec<Preset> {
    let pendulum = || bounds(1, 2.0);
    // The seed's CartPole-v0 protocol: 400 episodes, scored over 250–350.
    let cartpole_v0 = |name, cfg, description| {
        Preset::new(
            name,
            "CartPole-v0",
            AgentConfig::Dqn(cfg),
            Budget::Episodes(400),
            description,
        )
        .quick_in_full()
        .eval_episodes(20)
        .metric(Metric::TrainingWindow { from: 250, to: 350 })
        .solved_at(195.0)
        .seed_figure(SeedFigure {
            value: 174.0,
            what: "mean reward, episodes 250–350 (Table II)",
        })
        .target(174.0)
    };
    // CartPole-v1 timed to the first greedy evaluation (every 1,000 steps,
    // 20 episodes) that reaches 475.
    let cartpole_v1 = |name, cfg, description| {
        Preset::new(
            name,
            "CartPole-v1",
            AgentConfig::Dqn(cfg),
            Budget::Steps(30_000),
            description,
        )
        .quick_in_full()
        .eval_episodes(20)
        .metric(Metric::TimeToSolve)
        .stop_when_solved(SolveCheck {
            every_steps: 1_000,
            episodes: 20,
            threshold: 475.0,
            seed: 10_000,
        })
    };
    // LunarLander-v3 over 300,000 steps, scored by greedy evaluation.
    let lunarlander_v3 = |name, cfg, description| {
        Preset::new(
            name,
            "LunarLander-v3",
            AgentConfig::Dqn(cfg),
            Budget::Steps(300_000),
            description,
        )
        .quick(Budget::Steps(30_000))
        .solved_at(200.0)
        .target(200.0)
    };
    [
        Preset::new(
            "seed-pendulum-ddpg",
            "Pendulum-v1",
            AgentConfig::Ddpg(DdpgConfig::default()),
            Budget::Episodes(120),
            "Table III Pendulum row: actor 256-256 tanh, branched critic (16-32 | 32 | 256-256), critic α 0.001, actor α 0.0001, γ 0.99, τ 0.001, batch 64, ε-gated unit noise (zero-mean)",
        )
        .quick(Budget::Episodes(30))
        .seed_figure(SeedFigure {
            value: -384.0,
            what: "average reward over 100 episodes (§III.D.1)",
        })
        .target(-200.0),
        Preset::new(
            "rltools-pendulum-ddpg",
            "Pendulum-v1",
            AgentConfig::Ddpg(small_ddpg(3, 1, pendulum())),
            Budget::Steps(10_001),
            "DDPG at RLtools' TD3 sizes: 64-64, batch 100, replay 10,000, Gaussian noise 0.1, 10,001 steps",
        )
        .quick_in_full()
        .target(-200.0),
        Preset::new(
            "rltools-pendulum-td3",
            "Pendulum-v1",
            AgentConfig::Td3(rltools_td3(3, 1, pendulum())),
            Budget::Steps(10_001),
            "RLtools' TD3 Pendulum configuration: 64-64, batch 100, replay 10,000, delay 2, noise 0.1, target noise 0.2 clipped at 0.5, 10,001 steps",
        )
        .quick_in_full()
        .target(-170.0),
        Preset::new(
            "rltools-pendulum-sac",
            "Pendulum-v1",
            AgentConfig::Sac(small_sac(3, 1, pendulum())),
            Budget::Steps(10_001),
            "SAC with automatic entropy tuning at RLtools' sizes: 64-64, batch 100, replay 10,000, 10,001 steps",
        )
        .quick_in_full()
        .target(-170.0),
        Preset::new(
            "zoo-pendulum-td3",
            "Pendulum-v1",
            AgentConfig::Td3(zoo_td3(3, 1, pendulum())),
            Budget::Steps(20_000),
            "RL-Zoo's Pendulum TD3: [400, 300], batch 256, 10,000 random steps first, 20,000 steps",
        )
        .target(-170.0),
        Preset::new(
            "zoo-pendulum-sac",
            "Pendulum-v1",
            AgentConfig::Sac(zoo_sac(3, 1, pendulum())),
            Budget::Steps(20_000),
            "RL-Zoo's Pendulum SAC: [256, 256], batch 256, 20,000 steps",
        )
        .target(-170.0),
        Preset::new(
            "best-lunarlandercontinuous-sac",
            "LunarLanderContinuous-v3",
            AgentConfig::Sac(lunarlander_continuous_sac()),
            Budget::Steps(300_000),
            "SAC after RL-Zoo's preset with 256-256 networks, 300,000 steps",
        )
        .quick(Budget::Steps(15_000))
        .solved_at(200.0)
        .target(200.0),
        Preset::new(
            "seed-bipedalwalker-ddpg",
            "BipedalWalker-v3",
            AgentConfig::Ddpg(seed_bipedal_ddpg()),
            Budget::Episodes(2000),
            "Table III BipedalWalker row with the seed's DDPG script networks (appendix T), zero-mean noise",
        )
        .eval_episodes(10)
        .solved_at(300.0)
        .seed_figure(SeedFigure {
            value: -104.0,
            what: "average reward over 100 episodes (§III.D.2)",
        }),
        Preset::new(
            "zoo-bipedalwalker-td3",
            "BipedalWalker-v3",
            AgentConfig::Td3(zoo_td3(24, 4, bounds(4, 1.0))),
            Budget::Steps(300_000),
            "RL-Zoo's BipedalWalker TD3: [400, 300], batch 256, γ 0.98, 10,000 random steps first, one update per step, 300,000 steps",
        )
        .solved_at(300.0)
        .target(300.0),
        Preset::new(
            "best-bipedalwalker-td3",
            "BipedalWalker-v3",
            AgentConfig::Td3(best_bipedalwalker_td3()),
            Budget::Steps(500_000),
            "zoo-bipedalwalker-td3 over 500,000 steps, both learning rates decayed linearly from 1e-3 to 0 over them; greedy evaluations of 10 episodes every 25,000 steps keep the best agent, which the row scores",
        )
        .metric(Metric::BestEvaluation)
        .solved_at(300.0)
        .keep_best(KeepBest {
            every_steps: 25_000,
            episodes: 10,
        })
        .target(300.0),
        Preset::new(
            "seed-mountaincar-sarsa",
            "MountainCar-v0",
            AgentConfig::Sarsa(SarsaConfig::SEED_MOUNTAIN_CAR),
            Budget::Episodes(1000),
            "Table I MountainCar row: RBF n = 6 (variance 2/(n−1)), α 0.05, γ 1, ε 1→0.1, one-step SARSA; the seed reached its plateau after 400 episodes (no figure)",
        )
        .quick_in_full()
        .eval_episodes(20)
        .metric(Metric::LastEpisodes(100))
        .solved_at(-110.0),
        Preset::new(
            "tiles-mountaincar-sarsa",
            "MountainCar-v0",
            AgentConfig::Sarsa(SarsaConfig::MOUNTAIN_CAR_TILES),
            Budget::Episodes(1000),
            "Tile coding, 8 tilings of 8 × 8, α 0.5/8 per weight, ε 0 (Sutton & Barto Example 10.1)",
        )
        .quick_in_full()
        .eval_episodes(20)
        .metric(Metric::LastEpisodes(100))
        .solved_at(-110.0)
        .target(-130.0),
        Preset::new(
            "seed-cartpole-sarsa",
            "CartPole-v1",
            AgentConfig::Sarsa(SarsaConfig::SEED_CARTPOLE),
            Budget::Episodes(400),
            "Table I CartPole row: RBF n = 6 over 6⁴ features, α 0.05, γ 1, ε 1→0.1; the seed's SARSA did no better than random (no figure)",
        )
        .quick_in_full()
        .eval_episodes(20)
        .metric(Metric::LastEpisodes(100))
        .solved_at(475.0),
        Preset::new(
            "tiles-cartpole-sarsa",
            "CartPole-v1",
            AgentConfig::Sarsa(SarsaConfig::CARTPOLE_TILES),
            Budget::Episodes(1000),
            "SARSA(λ = 0.8, replacing traces), 16 tilings of 4⁴, α 0.7, γ 0.99, ε 0.03",
        )
        .quick(Budget::Episodes(400))
        .eval_episodes(20)
        .metric(Metric::LastEpisodes(100))
        .solved_at(475.0),
        cartpole_v0(
            "seed-cartpole-dqn",
            seed_cartpole_dqn(),
            "Table II CartPole row as its script ran it: 4-12-24-2 ReLU, Adam α 0.002→0.00185 and ε 1→0.0067 per episode (decayed before each, 301 times), γ 0.95, batch 32, C = 4, target 0.1·Q + 0.9·y",
        ),
        cartpole_v0(
            "tuned-cartpole-dqn",
            tuned_cartpole_v0_dqn(),
            "The seed's CartPole protocol with tuned hyperparameters: Double DQN, 64-64 ReLU, γ 0.99, batch 64, 2 updates every 4 steps, target every 100 updates",
        ),
        cartpole_v1(
            "fast-cartpole-v1-dqn",
            fast_cartpole_dqn(),
            "Double DQN, 64-64 ReLU, batch 64, 2 updates every 4 steps, target copied every 20 updates; stops at the first greedy evaluation (every 1,000 steps, 20 episodes) ≥ 475",
        )
        .target(1.0),
        cartpole_v1(
            "per-cartpole-v1-dqn",
            per_cartpole_dqn(),
            "fast-cartpole-v1-dqn with proportional prioritised replay (Schaul et al. 2016: α 0.6, β 0.4→1 over 30,000 steps)",
        ),
        Preset::new(
            "seed-lunarlander-dqn",
            "LunarLander-v3",
            AgentConfig::Dqn(seed_lunarlander_dqn()),
            Budget::Episodes(500),
            "Table II LunarLander row: α 0.001, γ 0.95, ε 1→0.01, batch 64, C = 100; 4 × 128 ReLU (appendix R)",
        )
        .quick(Budget::Episodes(150))
        .metric(Metric::TrainingWindow { from: 215, to: 315 })
        .solved_at(200.0)
        .seed_figure(SeedFigure {
            value: 201.0,
            what: "mean reward, episodes 215–315 (§III.C.2)",
        }),
        lunarlander_v3(
            "best-lunarlander-dqn",
            best_lunarlander_dqn(),
            "Double DQN, 256-256 ReLU, Huber, batch 128, γ 0.99, target every 250 updates, learning rate 6.3e-4 decayed linearly to 0",
        ),
        lunarlander_v3(
            "per-lunarlander-v3-dqn",
            per_lunarlander_dqn(),
            "best-lunarlander-dqn with proportional prioritised replay (Schaul et al. 2016: α 0.6, β 0.4→1 over 300,000 steps)",
        ),
        Preset::new(
            "seed-breakout-ram-dqn",
            BREAKOUT_RAM,
            AgentConfig::Dqn(seed_breakout_ram_dqn()),
            Budget::Episodes(1500),
            "Table II Breakout-ram row as its code ran it: 4 × 128 ReLU on raw RAM, Adam α 2e-4→5e-5 and ε 1→0.01 per episode (decayed before each, 300 times), γ 0.99, batch 32, C = 100, target 0.1·Q + 0.9·y (needs Python, gymnasium, ale-py)",
        )
        // The pipeline end to end in about a minute per seed (ε is still
        // near 0.7 after 100 episodes: not a learning result).
        .quick(Budget::Episodes(100))
        .eval_episodes(10)
        .metric(Metric::LastEpisodes(100)),
    ]
    .into_iter()
    .chain(ppo_presets())
    .collect()
}

/// The preset called `name`.
pub fn find(name: &str) -> Option<Preset> {
    all().into_iter().find(|p| p.name == name)
}

/// Names of every preset, for error messages.
pub fn names() -> Vec<&'static str> {
    all().iter().map(|p| p.name).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::make;

    /// best-bipedalwalker-td3 keeps its best agent with the periodic
    /// evaluations of `train --eval-every 25000 --eval-every-episodes 10`
    /// (the README's BipedalWalker runs), best-mountaincarcontinuous-ppo
    /// with those of `--eval-every 1000`, and only they keep one, each
    /// scored by it.
    #[test]
    fn only_the_best_presets_keep_their_best_agent() {
        for p in all() {
            let every_steps = match p.name {
                "best-bipedalwalker-td3" => Some(25_000),
                "best-mountaincarcontinuous-ppo" => Some(1_000),
                _ => None,
            };
            let expected = every_steps.map(|every_steps| Periodic {
                every_steps,
                episodes: 10,
                seed: 3 + PERIODIC_SEED_OFFSET,
            });
            assert_eq!(p.periodic(3), expected, "{}", p.name);
            assert_eq!(
                p.metric == Metric::BestEvaluation,
                p.keep_best.is_some(),
                "{}",
                p.name
            );
        }
    }

    fn check_continuous(
        p: &Preset,
        env: &dyn crate::envs::Env,
        valid: Result<(), rlcore::Error>,
        obs: usize,
        act: usize,
    ) {
        valid.unwrap_or_else(|e| panic!("{}: {e}", p.name));
        assert_eq!(obs, env.observation_space().dim(), "{}", p.name);
        let crate::envs::Space::Box { low, high } = env.action_space() else {
            panic!("{}: needs a box action space", p.name)
        };
        assert_eq!(act, low.len(), "{}", p.name);
        let (low32, high32) = match &p.agent {
            AgentConfig::Ddpg(c) => (
                c.action_bounds.low().to_vec(),
                c.action_bounds.high().to_vec(),
            ),
            AgentConfig::Td3(c) => (
                c.action_bounds.low().to_vec(),
                c.action_bounds.high().to_vec(),
            ),
            AgentConfig::Sac(c) => (
                c.action_bounds.low().to_vec(),
                c.action_bounds.high().to_vec(),
            ),
            _ => unreachable!(),
        };
        let widen = |v: &[f32]| v.iter().map(|&x| f64::from(x)).collect::<Vec<f64>>();
        assert_eq!(
            (widen(&low32), widen(&high32)),
            (low, high),
            "{}: action bounds",
            p.name
        );
    }

    /// Replays the seed's `train_dqn` decay (appendix M) in float64, as
    /// Python runs it, from α `learning_rate` with floor `lr_low`, and
    /// checks `cfg`'s schedules against it episode by episode; returns how
    /// many decrements the loop made.
    fn assert_follows_seed_loop(
        cfg: &DqnConfig,
        mut learning_rate: f64,
        lr_low: f64,
        episodes: u32,
        alpha_tolerance: f64,
    ) -> u32 {
        assert_eq!(cfg.epsilon_clock, Clock::Episodes);
        assert_eq!(cfg.learning_rate_clock, Clock::Episodes);
        let mut epsilon = 1.0f64;
        let mut decrements = 0;
        for episode in 0..episodes {
            if epsilon > 0.01 && learning_rate > lr_low {
                epsilon -= 0.99 / 300.0;
                learning_rate -= 0.00015 / 300.0;
                decrements += 1;
            }
            let (e, a) = (cfg.epsilon.value(episode), cfg.learning_rate.value(episode));
            assert!(
                (f64::from(e) - epsilon).abs() < 1e-6,
                "episode {episode}: ε {e} vs {epsilon}"
            );
            assert!(
                (f64::from(a) - learning_rate).abs() < alpha_tolerance,
                "episode {episode}: α {a} vs {learning_rate}"
            );
        }
        decrements
    }

    /// The CartPole row's schedules give, episode by episode, the ε and α
    /// of the seed's loop.
    #[test]
    fn seed_cartpole_schedules_follow_the_seed_loop() {
        let cfg = seed_cartpole_dqn();
        assert_eq!(
            assert_follows_seed_loop(&cfg, 0.002, 0.0005, 400, 1e-9),
            301
        );
        assert!(cfg.seed_blended_target);
    }

    /// The Breakout script (appendix Q) runs the same loop with α from
    /// 2·10⁻⁴ and `lr_low` 5·10⁻⁵, which stops it after 300 decrements.
    #[test]
    fn seed_breakout_schedules_follow_the_seed_loop() {
        let cfg = seed_breakout_ram_dqn();
        assert_eq!(
            assert_follows_seed_loop(&cfg, 0.0002, 0.00005, 1500, 1e-10),
            300
        );
        assert!(cfg.seed_blended_target);
    }

    /// Every preset's configuration is valid and fits its environment.
    #[test]
    fn presets_are_valid_for_their_environments() {
        for p in all() {
            let env = match make(p.env) {
                Ok(env) => env,
                // A bridged environment needs Python and Gymnasium, which
                // a machine may lack; its configuration is still checked.
                Err(crate::envs::MakeError::Bridge(e)) => {
                    println!("skipped: {}'s environment: {e}", p.name);
                    if let AgentConfig::Dqn(cfg) = &p.agent {
                        cfg.validate().unwrap_or_else(|e| panic!("{}: {e}", p.name));
                    }
                    continue;
                }
                Err(e) => panic!("{}: {e}", p.name),
            };
            match &p.agent {
                AgentConfig::Dqn(cfg) => {
                    cfg.validate().unwrap_or_else(|e| panic!("{}: {e}", p.name));
                    assert_eq!(cfg.obs_dim(), env.observation_space().dim(), "{}", p.name);
                    assert_eq!(
                        env.action_space(),
                        crate::envs::Space::Discrete { n: cfg.actions() },
                        "{}",
                        p.name
                    );
                }
                AgentConfig::Sarsa(cfg) => {
                    cfg.validate().unwrap_or_else(|e| panic!("{}: {e}", p.name));
                    assert_eq!(
                        cfg.features.bounds().dims(),
                        env.observation_space().dim(),
                        "{}",
                        p.name
                    );
                    assert_eq!(
                        env.action_space(),
                        crate::envs::Space::Discrete {
                            n: cfg.actions as usize
                        },
                        "{}",
                        p.name
                    );
                }
                AgentConfig::Ddpg(cfg) => check_continuous(
                    &p,
                    &*env,
                    cfg.validate(),
                    cfg.actor.inputs(),
                    cfg.action_bounds.dim(),
                ),
                AgentConfig::Td3(cfg) => check_continuous(
                    &p,
                    &*env,
                    cfg.validate(),
                    cfg.actor.inputs(),
                    cfg.action_bounds.dim(),
                ),
                AgentConfig::Sac(cfg) => check_continuous(
                    &p,
                    &*env,
                    cfg.validate(),
                    cfg.actor.inputs(),
                    cfg.action_bounds.dim(),
                ),
                AgentConfig::Ppo(cfg) => {
                    use rlcore::agents::{ActionSpace, Agent};
                    cfg.validate().unwrap_or_else(|e| panic!("{}: {e}", p.name));
                    let (obs, actions) = <rlcore::agents::ppo::Ppo as Agent>::spaces(cfg);
                    assert_eq!(obs, env.observation_space().dim(), "{}", p.name);
                    match (actions, env.action_space()) {
                        (ActionSpace::Discrete(n), crate::envs::Space::Discrete { n: m }) => {
                            assert_eq!(n, m, "{}", p.name)
                        }
                        (ActionSpace::Continuous(d), crate::envs::Space::Box { low, .. }) => {
                            assert_eq!(d, low.len(), "{}", p.name)
                        }
                        _ => panic!("{}: the action space", p.name),
                    }
                }
                AgentConfig::Random => {}
            }
        }
    }
}
