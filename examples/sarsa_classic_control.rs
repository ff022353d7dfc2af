//! SARSA presets on private ports of MountainCar-v0 and CartPole-v1, to
//! tune them and to measure what they reach; the harness's official ports
//! and learning tests come separately.
//!
//! ```text
//! cargo run --release --example sarsa_classic_control -- [EXPERIMENT] [SEEDS]
//! ```
//!
//! EXPERIMENT is one of `mc-tiles`, `mc-rbf`, `cp-tiles`, `cp-rbf`,
//! `random`, `all` (default), SEEDS the number of seeds (default 5). Each
//! run prints the mean return of its first and last 100 episodes; CartPole
//! runs also print the largest |velocities| observed, which the
//! `StateBox::CARTPOLE` bounds were chosen from.
//!
//! The dynamics follow Gymnasium's `mountain_car.py` and `cartpole.py`
//! (Euler integration), in f64 with f32 observations, with the registered
//! time limits (200 and 500 steps) as truncation.

use rlcore::agents::random::{DiscreteRandom, DiscreteRandomConfig};
use rlcore::agents::sarsa::{Sarsa, SarsaConfig};
use rlcore::agents::Transition;
use rlcore::Rng;
use std::time::Instant;

struct Step {
    obs: Vec<f32>,
    reward: f32,
    terminated: bool,
}

trait Env {
    const TIME_LIMIT: usize;
    fn reset(&mut self, rng: &mut Rng) -> Vec<f32>;
    fn step(&mut self, action: u32) -> Step;
}

/// MountainCar-v0.
struct MountainCar {
    position: f64,
    velocity: f64,
}

impl Env for MountainCar {
    const TIME_LIMIT: usize = 200;
    fn reset(&mut self, rng: &mut Rng) -> Vec<f32> {
        self.position = f64::from(rng.uniform_in(-0.6, -0.4));
        self.velocity = 0.0;
        vec![self.position as f32, 0.0]
    }
    fn step(&mut self, action: u32) -> Step {
        let (force, gravity, max_speed) = (0.001, 0.0025, 0.07);
        self.velocity += (f64::from(action) - 1.0) * force + (3.0 * self.position).cos() * -gravity;
        self.velocity = self.velocity.clamp(-max_speed, max_speed);
        self.position += self.velocity;
        self.position = self.position.clamp(-1.2, 0.6);
        if self.position == -1.2 && self.velocity < 0.0 {
            self.velocity = 0.0;
        }
        Step {
            obs: vec![self.position as f32, self.velocity as f32],
            reward: -1.0,
            terminated: self.position >= 0.5 && self.velocity >= 0.0,
        }
    }
}

/// CartPole-v1.
struct CartPole {
    state: [f64; 4],
}

impl Env for CartPole {
    const TIME_LIMIT: usize = 500;
    fn reset(&mut self, rng: &mut Rng) -> Vec<f32> {
        for s in &mut self.state {
            *s = f64::from(rng.uniform_in(-0.05, 0.05));
        }
        self.state.iter().map(|&s| s as f32).collect()
    }
    fn step(&mut self, action: u32) -> Step {
        let (gravity, mass_cart, mass_pole, half_length, force_mag, tau) =
            (9.8, 1.0, 0.1, 0.5, 10.0, 0.02);
        let total_mass = mass_cart + mass_pole;
        let pole_mass_length = mass_pole * half_length;
        let [x, x_dot, theta, theta_dot] = self.state;
        let force = if action == 1 { force_mag } else { -force_mag };
        let (sin, cos) = theta.sin_cos();
        let temp = (force + pole_mass_length * theta_dot * theta_dot * sin) / total_mass;
        let theta_acc = (gravity * sin - cos * temp)
            / (half_length * (4.0 / 3.0 - mass_pole * cos * cos / total_mass));
        let x_acc = temp - pole_mass_length * theta_acc * cos / total_mass;
        self.state = [
            x + tau * x_dot,
            x_dot + tau * x_acc,
            theta + tau * theta_dot,
            theta_dot + tau * theta_acc,
        ];
        let [x, _, theta, _] = self.state;
        let threshold = 12.0 * 2.0 * std::f64::consts::PI / 360.0;
        Step {
            obs: self.state.iter().map(|&s| s as f32).collect(),
            reward: 1.0,
            terminated: !(-2.4..=2.4).contains(&x) || !(-threshold..=threshold).contains(&theta),
        }
    }
}

/// What the runner needs of an agent.
trait Agent {
    fn act(&mut self, obs: &[f32]) -> u32;
    fn observe(&mut self, t: &Transition<'_, u32>);
}

impl Agent for Sarsa<'_> {
    fn act(&mut self, obs: &[f32]) -> u32 {
        Sarsa::act(self, obs).unwrap()
    }
    fn observe(&mut self, t: &Transition<'_, u32>) {
        Sarsa::observe(self, t).unwrap()
    }
}

impl Agent for DiscreteRandom {
    fn act(&mut self, obs: &[f32]) -> u32 {
        DiscreteRandom::act(self, obs).unwrap()
    }
    fn observe(&mut self, t: &Transition<'_, u32>) {
        DiscreteRandom::observe(self, t).unwrap()
    }
}

struct Run {
    returns: Vec<f32>,
    steps: usize,
    max_abs_obs: Vec<f32>,
}

fn run<E: Env>(env: &mut E, agent: &mut dyn Agent, episodes: usize, seed: u64) -> Run {
    // The environment's draws come from their own stream.
    let mut env_rng = Rng::new(seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut returns = Vec::with_capacity(episodes);
    let mut steps = 0;
    let mut max_abs_obs: Vec<f32> = Vec::new();
    for _ in 0..episodes {
        let mut obs = env.reset(&mut env_rng);
        max_abs_obs.resize(obs.len(), 0.0);
        let mut total = 0.0;
        for t in 1..=E::TIME_LIMIT {
            let action = agent.act(&obs);
            let step = env.step(action);
            let truncated = !step.terminated && t == E::TIME_LIMIT;
            agent.observe(&Transition {
                obs: &obs,
                action,
                reward: step.reward,
                next_obs: &step.obs,
                terminated: step.terminated,
                truncated,
            });
            for (m, &o) in max_abs_obs.iter_mut().zip(&step.obs) {
                *m = m.max(o.abs());
            }
            total += step.reward;
            steps += 1;
            obs = step.obs;
            if step.terminated || truncated {
                break;
            }
        }
        returns.push(total);
    }
    Run {
        returns,
        steps,
        max_abs_obs,
    }
}

fn mean(x: &[f32]) -> f32 {
    x.iter().sum::<f32>() / x.len() as f32
}

fn report(name: &str, runs: &[Run], seconds: f64) {
    let first: Vec<f32> = runs.iter().map(|r| mean(&r.returns[..100])).collect();
    let last: Vec<f32> = runs
        .iter()
        .map(|r| mean(&r.returns[r.returns.len() - 100..]))
        .collect();
    let steps: usize = runs.iter().map(|r| r.steps).sum();
    let fmt = |v: &[f32]| {
        v.iter()
            .map(|x| format!("{x:.1}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!(
        "{name:<34} first100 {:>7.1}  last100 {:>7.1}  (per seed: {})  {:.2} us/step",
        mean(&first),
        mean(&last),
        fmt(&last),
        seconds * 1e6 / steps as f64
    );
    if runs[0].max_abs_obs.len() == 4 {
        let mut m = [0.0f32; 4];
        for r in runs {
            for (m, &o) in m.iter_mut().zip(&r.max_abs_obs) {
                *m = m.max(o);
            }
        }
        println!("{:<34} max |obs| over all runs: {m:?}", "");
    }
}

fn sarsa<E: Env>(name: &str, make: fn() -> E, cfg: SarsaConfig, episodes: usize, seeds: u64) {
    println!("{name}: {cfg:?}, {episodes} episodes");
    let start = Instant::now();
    let runs: Vec<Run> = (0..seeds)
        .map(|seed| {
            let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
            let mut agent = Sarsa::new(cfg, &mut mem, seed).unwrap();
            run(&mut make(), &mut agent, episodes, seed)
        })
        .collect();
    report(name, &runs, start.elapsed().as_secs_f64());
}

fn random<E: Env>(name: &str, make: fn() -> E, actions: u32, episodes: usize, seeds: u64) {
    let start = Instant::now();
    let runs: Vec<Run> = (0..seeds)
        .map(|seed| {
            let mut agent =
                DiscreteRandom::new(DiscreteRandomConfig { actions }, &mut [], seed).unwrap();
            run(&mut make(), &mut agent, episodes, seed)
        })
        .collect();
    report(name, &runs, start.elapsed().as_secs_f64());
}

fn mountain_car() -> MountainCar {
    MountainCar {
        position: 0.0,
        velocity: 0.0,
    }
}

fn cartpole() -> CartPole {
    CartPole { state: [0.0; 4] }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("all");
    let seeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let all = which == "all";
    if all || which == "random" {
        random("MountainCar random", mountain_car, 3, 1000, seeds);
        random("CartPole random", cartpole, 2, 1000, seeds);
    }
    if all || which == "mc-tiles" {
        let cfg = SarsaConfig::MOUNTAIN_CAR_TILES;
        sarsa("MountainCar SARSA tiles", mountain_car, cfg, 1000, seeds);
    }
    if all || which == "mc-rbf" {
        let cfg = SarsaConfig::SEED_MOUNTAIN_CAR;
        sarsa(
            "MountainCar SARSA RBF (seed)",
            mountain_car,
            cfg,
            1000,
            seeds,
        );
    }
    if all || which == "cp-tiles" {
        let cfg = SarsaConfig::CARTPOLE_TILES;
        sarsa("CartPole SARSA(λ) tiles", cartpole, cfg, 1000, seeds);
    }
    if all || which == "cp-rbf" {
        let cfg = SarsaConfig::SEED_CARTPOLE;
        sarsa("CartPole SARSA RBF (seed)", cartpole, cfg, 400, seeds);
    }
}
