//! Trains every learning agent of the core from fixed seeds on small
//! built-in problems and prints, per agent, a hash of every bit it produced:
//! each update's loss, each action, the final parameters (and DQN's
//! priorities with prioritised replay).
//!
//! `scripts/check-determinism` runs it in a debug build (no optimisation)
//! and a release build (LTO, one codegen unit) and requires the two outputs
//! to be identical: the library's results must not depend on how it was
//! compiled. Each agent's unit tests check the same seed twice in one
//! build (`same_seed_same_bits`, `determinism`).
//!
//! ```sh
//! cargo run --example determinism            # debug
//! cargo run --example determinism --release  # release
//! RLCORE_KERNELS=portable cargo run --example determinism --release
//! ```
//!
//! `RLCORE_KERNELS` (`portable`, `avx2`, `avx512`, `neon`) makes another
//! kernel path run (see `rlcore::linalg::KernelPath`); every path must
//! print the same. The path that ran goes to standard error, so that the
//! outputs of two paths can be compared as they are. Arguments name the
//! agents to run (`determinism dqn td3`: the lines that start so), for the
//! emulated targets' shorter checks; `--paths` lists the kernel paths this
//! CPU runs and exits.

use rlcore::agents::actor::ActionBounds;
use rlcore::agents::ddpg::{Ddpg, DdpgConfig};
use rlcore::agents::dqn::{Dqn, DqnConfig};
use rlcore::agents::noise::Exploration;
use rlcore::agents::ppo::{ObsNorm, Ppo, PpoConfig, PpoPolicy, RewardNorm, Sde};
use rlcore::agents::sac::{Sac, SacConfig};
use rlcore::agents::sarsa::{Sarsa, SarsaConfig};
use rlcore::agents::td3::{Td3, Td3Config};
use rlcore::agents::{ContinuousAgent, DiscreteAgent, Transition};
use rlcore::features::{Features, Rbf, StateBox};
use rlcore::linalg::{force_kernel_path, kernel_path, KernelPath};
use rlcore::nn::{Activation, CriticShape, MlpShape};
use rlcore::prioritized::PrioritizedConfig;
use rlcore::{Rng, Schedule};

/// FNV-1a over the bits of everything an agent produced.
struct Hash {
    state: u64,
    words: u64,
}

impl Hash {
    fn new() -> Self {
        Self {
            state: 0xcbf2_9ce4_8422_2325,
            words: 0,
        }
    }
    fn word(&mut self, w: u32) {
        for b in w.to_le_bytes() {
            self.state = (self.state ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
        self.words += 1;
    }
    fn floats(&mut self, values: &[f32]) {
        values.iter().for_each(|v| self.word(v.to_bits()));
    }
}

/// Gymnasium's CartPole-v1 (Euler integration, 500-step limit), in `f32`.
struct CartPole {
    s: [f32; 4],
    t: u32,
}

impl CartPole {
    fn reset(rng: &mut Rng) -> Self {
        Self {
            s: core::array::from_fn(|_| rng.uniform_in(-0.05, 0.05)),
            t: 0,
        }
    }
    /// Returns (reward, terminated, truncated).
    fn step(&mut self, action: u32) -> (f32, bool, bool) {
        let [x, x_dot, theta, theta_dot] = self.s;
        let force = if action == 1 { 10.0 } else { -10.0 };
        let (cos, sin) = (libm::cosf(theta), libm::sinf(theta));
        let (total_mass, pole_mass_length, length) = (1.1f32, 0.05f32, 0.5f32);
        let temp = (force + pole_mass_length * theta_dot * theta_dot * sin) / total_mass;
        let theta_acc =
            (9.8 * sin - cos * temp) / (length * (4.0 / 3.0 - 0.1 * cos * cos / total_mass));
        let x_acc = temp - pole_mass_length * theta_acc * cos / total_mass;
        let tau = 0.02;
        self.s = [
            x + tau * x_dot,
            x_dot + tau * x_acc,
            theta + tau * theta_dot,
            theta_dot + tau * theta_acc,
        ];
        self.t += 1;
        let terminated = self.s[0].abs() > 2.4 || self.s[2].abs() > 0.2095;
        (1.0, terminated, self.t >= 500)
    }
}

/// Gymnasium's Pendulum-v1 (200-step limit), in `f32`.
struct Pendulum {
    theta: f32,
    theta_dot: f32,
    t: u32,
}

impl Pendulum {
    fn reset(rng: &mut Rng) -> Self {
        Self {
            theta: rng.uniform_in(-core::f32::consts::PI, core::f32::consts::PI),
            theta_dot: rng.uniform_in(-1.0, 1.0),
            t: 0,
        }
    }
    fn obs(&self) -> [f32; 3] {
        [
            libm::cosf(self.theta),
            libm::sinf(self.theta),
            self.theta_dot,
        ]
    }
    fn step(&mut self, torque: f32) -> (f32, bool, bool) {
        let u = torque.clamp(-2.0, 2.0);
        let pi = core::f32::consts::PI;
        let angle = (self.theta + pi).rem_euclid(2.0 * pi) - pi;
        let cost = angle * angle + 0.1 * self.theta_dot * self.theta_dot + 0.001 * u * u;
        let dt = 0.05;
        self.theta_dot = (self.theta_dot
            + (3.0 * 10.0 / 2.0 * libm::sinf(self.theta) + 3.0 * u) * dt)
            .clamp(-8.0, 8.0);
        self.theta += self.theta_dot * dt;
        self.t += 1;
        (-cost, false, self.t >= 200)
    }
}

/// Runs `steps` CartPole steps; hashes actions, losses and returns.
fn cartpole<'m>(
    agent: &mut impl DiscreteAgent<'m>,
    steps: usize,
    seed: u64,
    hash: &mut Hash,
) -> f32 {
    let mut rng = Rng::new(seed);
    let mut env = CartPole::reset(&mut rng);
    let (mut episode, mut last) = (0.0, 0.0);
    for _ in 0..steps {
        let obs = env.s;
        let action = agent.act(&obs).unwrap();
        let (reward, terminated, truncated) = env.step(action);
        agent
            .observe(&Transition {
                obs: &obs,
                action,
                reward,
                next_obs: &env.s,
                terminated,
                truncated,
            })
            .unwrap();
        hash.word(action);
        if let Some(loss) = agent.train_when_due().unwrap() {
            hash.word(loss.to_bits());
        }
        episode += reward;
        if terminated || truncated {
            hash.word(f32::to_bits(episode));
            (last, episode) = (episode, 0.0);
            env = CartPole::reset(&mut rng);
        }
    }
    last
}

fn pendulum<'m>(
    agent: &mut impl ContinuousAgent<'m>,
    steps: usize,
    seed: u64,
    hash: &mut Hash,
) -> f32 {
    let mut rng = Rng::new(seed);
    let mut env = Pendulum::reset(&mut rng);
    let (mut episode, mut last) = (0.0, 0.0);
    for _ in 0..steps {
        let obs = env.obs();
        let mut action = [0.0];
        agent.act(&obs, &mut action).unwrap();
        let (reward, terminated, truncated) = env.step(action[0]);
        let next = env.obs();
        agent
            .observe(&Transition {
                obs: &obs,
                action: &action,
                reward,
                next_obs: &next,
                terminated,
                truncated,
            })
            .unwrap();
        hash.floats(&action);
        if let Some(loss) = agent.train_when_due().unwrap() {
            hash.word(loss.to_bits());
        }
        episode += reward;
        if terminated || truncated {
            hash.word(f32::to_bits(episode));
            (last, episode) = (episode, 0.0);
            env = Pendulum::reset(&mut rng);
        }
    }
    last
}

fn report(name: &str, hash: &Hash, last_return: f32) {
    println!(
        "{name:<22} {:016x}  ({} words hashed, last episode's return {last_return:.3})",
        hash.state, hash.words
    );
}

fn small_actor(outputs: usize, last: Activation) -> MlpShape {
    MlpShape::new(3)
        .dense(32, Activation::Relu)
        .dense(32, Activation::Relu)
        .dense(outputs, last)
}

fn small_critic() -> CriticShape {
    CriticShape::Concat {
        state_dim: 3,
        trunk: MlpShape::new(4)
            .dense(32, Activation::Relu)
            .dense(32, Activation::Relu)
            .dense(1, Activation::Linear),
    }
}

fn main() {
    let filters: Vec<String> = std::env::args().skip(1).collect();
    if filters.iter().any(|f| f == "--paths") {
        for path in KernelPath::ALL.into_iter().filter(|p| p.is_available()) {
            println!("{}", path.name());
        }
        return;
    }
    let wanted = |name: &str| filters.is_empty() || filters.iter().any(|f| name.starts_with(f));
    if let Ok(name) = std::env::var("RLCORE_KERNELS") {
        let path = KernelPath::from_name(&name)
            .unwrap_or_else(|| panic!("RLCORE_KERNELS={name}: no such kernel path"));
        force_kernel_path(Some(path)).unwrap_or_else(|e| panic!("RLCORE_KERNELS={name}: {e}"));
    }
    eprintln!("kernel path: {}", kernel_path().name());
    let seed = 7;

    // Uniform, then prioritised replay, whose sum tree's priorities and
    // their running maximum are hashed too.
    for (name, prioritized) in [
        ("dqn cartpole", None),
        ("dqn per cartpole", Some(PrioritizedConfig::default())),
    ] {
        if !wanted(name) {
            continue;
        }
        let cfg = DqnConfig {
            replay_capacity: 10_000,
            prioritized,
            ..DqnConfig::default()
        };
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, seed).unwrap();
        let mut hash = Hash::new();
        let last = cartpole(&mut agent, 3_000, seed, &mut hash);
        hash.floats(agent.params());
        hash.floats(agent.target_params());
        if let Some(p) = agent.priorities() {
            hash.floats(p.tree().priorities());
            hash.floats(&[p.tree().total(), p.max_priority()]);
        }
        report(name, &hash, last);
    }

    for (name, cfg) in [
        ("sarsa(λ) tiles cartpole", SarsaConfig::CARTPOLE_TILES),
        (
            "sarsa rbf cartpole",
            SarsaConfig {
                features: Features::Rbf(Rbf::new(StateBox::CARTPOLE, 4).unwrap()),
                ..SarsaConfig::SEED_CARTPOLE
            },
        ),
    ] {
        if !wanted(name) {
            continue;
        }
        let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
        let mut agent = Sarsa::new(cfg, &mut mem, seed).unwrap();
        let mut hash = Hash::new();
        let last = cartpole(&mut agent, 5_000, seed, &mut hash);
        hash.floats(agent.weights());
        report(name, &hash, last);
    }

    let steps = 1_500;
    if wanted("ddpg pendulum") {
        ddpg(steps, seed);
    }
    if wanted("td3 pendulum") {
        td3(steps, seed);
    }
    if wanted("sac pendulum") {
        sac(steps, seed);
    }
    if wanted("ppo cartpole") {
        ppo_cartpole(seed, false, "ppo cartpole");
    }
    if wanted("ppo cartpole shared") {
        ppo_cartpole(seed, true, "ppo cartpole shared");
    }
    if wanted("ppo pendulum") {
        ppo_pendulum(seed, None, None, false, "ppo pendulum");
    }
    if wanted("ppo pendulum rnorm") {
        ppo_pendulum(
            seed,
            Some(RewardNorm::default()),
            None,
            false,
            "ppo pendulum rnorm",
        );
    }
    if wanted("ppo pendulum sde") {
        let sde = Some(Sde { sample_freq: 4 });
        ppo_pendulum(seed, None, sde, false, "ppo pendulum sde");
    }
    if wanted("ppo pendulum tanh") {
        ppo_pendulum(seed, None, None, true, "ppo pendulum tanh");
    }
}

/// PPO with one environment: rollouts of 128 steps, minibatches of 32
/// (with `shared`, one network whose third output is the value).
fn ppo_cartpole(seed: u64, shared: bool, name: &str) {
    let mut cfg = PpoConfig {
        n_envs: 1,
        n_steps: 128,
        batch_size: 32,
        n_epochs: 4,
        shared,
        ..PpoConfig::default()
    };
    if shared {
        cfg.actor = MlpShape::new(4)
            .dense(64, Activation::Tanh)
            .dense(64, Activation::Tanh)
            .dense(3, Activation::Linear);
    }
    let mut mem = vec![0.0; Ppo::mem_len(&cfg)];
    let mut agent = Ppo::new(cfg, &mut mem, seed).unwrap();
    let mut hash = Hash::new();
    let last = cartpole(&mut agent, 2_000, seed, &mut hash);
    hash.floats(agent.actor_params());
    hash.floats(agent.critic_params());
    report(name, &hash, last);
}

/// A Gaussian PPO with observation normalisation and value clipping (and
/// reward normalisation, gSDE and squashing by tanh, if given).
fn ppo_pendulum(
    seed: u64,
    reward_norm: Option<RewardNorm>,
    sde: Option<Sde>,
    squash: bool,
    name: &str,
) {
    let cfg = PpoConfig {
        actor: small_actor(1, Activation::Linear),
        critic: MlpShape::new(3)
            .dense(32, Activation::Tanh)
            .dense(1, Activation::Linear),
        policy: PpoPolicy::Gaussian {
            bounds: ActionBounds::symmetric(1, 2.0),
            log_std_init: 0.0,
            squash,
        },
        n_envs: 1,
        n_steps: 256,
        batch_size: 64,
        n_epochs: 4,
        ent_coef: 0.01,
        clip_range_vf: Some(0.5),
        obs_norm: Some(ObsNorm::default()),
        reward_norm,
        sde,
        ..PpoConfig::default()
    };
    let mut mem = vec![0.0; Ppo::mem_len(&cfg)];
    let mut agent = Ppo::new(cfg, &mut mem, seed).unwrap();
    let mut hash = Hash::new();
    let last = pendulum(&mut agent, 1_500, seed, &mut hash);
    hash.floats(agent.actor_params());
    hash.floats(agent.log_std());
    report(name, &hash, last);
}

fn ddpg(steps: usize, seed: u64) {
    let cfg = DdpgConfig {
        actor: small_actor(1, Activation::Tanh),
        critic: small_critic(),
        replay_capacity: steps,
        learning_starts: 200,
        random_steps: 200,
        exploration: Exploration::gaussian(0.2),
        ..DdpgConfig::default()
    };
    let mut mem = vec![0.0; Ddpg::mem_len(&cfg)];
    let mut agent = Ddpg::new(cfg, &mut mem, seed).unwrap();
    let mut hash = Hash::new();
    let last = pendulum(&mut agent, steps, seed, &mut hash);
    hash.floats(agent.actor_params());
    hash.floats(agent.critic_params());
    report("ddpg pendulum", &hash, last);
}

fn td3(steps: usize, seed: u64) {
    let cfg = Td3Config {
        actor: small_actor(1, Activation::Tanh),
        critic: small_critic(),
        replay_capacity: steps,
        batch_size: 64,
        learning_starts: 200,
        random_steps: 200,
        ..Td3Config::default()
    };
    let mut mem = vec![0.0; Td3::mem_len(&cfg)];
    let mut agent = Td3::new(cfg, &mut mem, seed).unwrap();
    let mut hash = Hash::new();
    let last = pendulum(&mut agent, steps, seed, &mut hash);
    hash.floats(agent.actor_params());
    report("td3 pendulum", &hash, last);
}

fn sac(steps: usize, seed: u64) {
    let cfg = SacConfig {
        actor: small_actor(2, Activation::Linear),
        critic: small_critic(),
        replay_capacity: steps,
        batch_size: 64,
        learning_starts: 200,
        random_steps: 200,
        actor_learning_rate: Schedule::Constant(1e-3),
        ..SacConfig::default()
    };
    let mut mem = vec![0.0; Sac::mem_len(&cfg)];
    let mut agent = Sac::new(cfg, &mut mem, seed).unwrap();
    let mut hash = Hash::new();
    let last = pendulum(&mut agent, steps, seed, &mut hash);
    hash.floats(agent.actor_params());
    report("sac pendulum", &hash, last);
}
