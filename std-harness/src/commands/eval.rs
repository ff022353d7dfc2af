//! `rlcore-harness eval`: a saved agent's greedy returns on an environment.

use std::path::PathBuf;

use clap::Args;

use rlcore::agents::sarsa::{Sarsa, SarsaConfig, Traces};
use rlcore::persist::SavedKind;

use crate::envs::{make, Space};
use crate::experiments::{evaluate, mean, std_dev};
use crate::learners::{ActionBuf, Discrete, Learner, PolicyLearner};

/// Arguments of `eval`.
#[derive(Args, Debug, Clone)]
pub struct EvalArgs {
    /// Saved agent (the C ABI's format; a run directory's `agent.rlc`).
    #[arg(long)]
    pub agent_file: PathBuf,
    /// Gymnasium id.
    #[arg(long)]
    pub env: String,
    /// Episodes.
    #[arg(long, default_value_t = 100)]
    pub episodes: usize,
    /// Seed of the environment's resets.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Also record one greedy episode (from `--seed`) as an animated GIF
    /// (`.gif`) or a PNG strip (any other name); the Box2D environments
    /// only.
    #[arg(long)]
    pub render: Option<std::path::PathBuf>,
    /// The preset the agent was trained with: needed for a PPO checkpoint
    /// (what `train` saves for a PPO that normalises its observations), to
    /// rebuild the agent that applies its saved statistics. The run's
    /// `summary.txt` names it.
    #[arg(long)]
    pub preset: Option<String>,
}

/// Runs `eval`; returns the process exit status.
pub fn main(args: &EvalArgs) -> i32 {
    match eval(args) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

fn eval(args: &EvalArgs) -> Result<(), String> {
    let file = args.agent_file.display();
    let bytes = std::fs::read(&args.agent_file).map_err(|e| format!("{file}: {e}"))?;
    let mut env = make(&args.env).map_err(|e| e.to_string())?;
    let dim = env.observation_space().dim();
    let info = rlcore::persist::inspect(&bytes)
        .map_err(|e| format!("{file}: not a loadable agent: {e}"))?;
    let returns = match (info.kind, info.sarsa) {
        (SavedKind::SarsaCheckpoint, Some(shape)) => {
            // A linear agent: rebuild it from the saved features and load
            // its weights (hyperparameters do not matter to act greedily).
            let cfg = SarsaConfig {
                features: shape.features,
                actions: shape.actions,
                lambda: if shape.traces { 0.5 } else { 0.0 },
                traces: match shape.features {
                    rlcore::features::Features::Tiles(_) => Traces::Replacing,
                    _ => Traces::Accumulating,
                },
                ..SarsaConfig::default()
            };
            check_io(
                &env.action_space(),
                shape.actions as usize,
                shape.features.bounds().dims(),
                dim,
                &args.agent_file,
            )?;
            let mut mem = vec![0.0f32; Sarsa::mem_len(&cfg)];
            let mut agent =
                Discrete(Sarsa::new(cfg, &mut mem, args.seed).map_err(|e| format!("{file}: {e}"))?);
            agent
                .0
                .load(&bytes)
                .map_err(|e| format!("{file}: loading the agent: {e}"))?;
            let returns = evaluate(&mut *env, &mut agent, args.seed, args.episodes)
                .map_err(|e| e.to_string())?;
            if let Some(path) = &args.render {
                render(&args.env, &mut agent, args.seed, path)?;
            }
            returns
        }
        (SavedKind::PpoCheckpoint, _) => {
            let name = args.preset.as_deref().ok_or_else(|| {
                format!("{file}: a PPO checkpoint (a PPO that normalises its observations saves one): give --preset, the preset it was trained with (its run's summary.txt names it), to rebuild the agent that applies its statistics")
            })?;
            let preset = crate::experiments::presets::find(name)
                .ok_or_else(|| format!("unknown preset `{name}`"))?;
            preset
                .agent
                .with_saved(&bytes, &mut *env, |learner, env| {
                    let returns = evaluate(env, learner, args.seed, args.episodes)
                        .map_err(|e| e.to_string())?;
                    if let Some(path) = &args.render {
                        render(&args.env, learner, args.seed, path)?;
                    }
                    Ok::<_, String>(returns)
                })
                .map_err(|e| format!("{file}: {e}"))??
        }
        _ => {
            let mut policy = PolicyLearner::load(&bytes, env.action_space())
                .map_err(|e| format!("{file}: {e}"))?;
            if policy.inputs() != dim {
                return Err(format!(
                    "{file}: the saved policy takes {} inputs; {} observations have {dim}",
                    policy.inputs(),
                    args.env
                ));
            }
            let returns = evaluate(&mut *env, &mut policy, args.seed, args.episodes)
                .map_err(|e| e.to_string())?;
            if let Some(path) = &args.render {
                render(&args.env, &mut policy, args.seed, path)?;
            }
            returns
        }
    };
    println!(
        "{} on {}: {:.2} ± {:.2} over {} episodes (min {:.1}, max {:.1})",
        args.agent_file.display(),
        args.env,
        mean(&returns),
        std_dev(&returns),
        returns.len(),
        returns.iter().copied().fold(f64::INFINITY, f64::min),
        returns.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    Ok(())
}

fn check_io(
    space: &Space,
    actions: usize,
    agent_obs: usize,
    env_obs: usize,
    file: &std::path::Path,
) -> Result<(), String> {
    match space {
        Space::Discrete { n } if *n == actions && agent_obs == env_obs => Ok(()),
        _ => Err(format!(
            "{}: the saved agent has {agent_obs} inputs and {actions} actions; the environment has {env_obs} observations and {space:?}",
            file.display()
        )),
    }
}

/// Records one greedy episode of `learner` on the Box2D environment `id`
/// and writes it to `path`.
fn render(
    id: &str,
    learner: &mut dyn Learner,
    seed: u64,
    path: &std::path::Path,
) -> Result<(), String> {
    use crate::envs::bipedal_walker::BipedalWalker;
    use crate::envs::lunar_lander::{LunarLander, LunarLanderConfig};
    use crate::render::{record_episode, save_frames, OwnedAction};
    let lander = |config| LunarLander::new(config).map_err(|e| format!("{e:?}"));
    let mut env: Box<dyn RenderEnv> = match id {
        "LunarLander-v3" => Box::new(lander(LunarLanderConfig::discrete())?),
        "LunarLanderContinuous-v3" => Box::new(lander(LunarLanderConfig::continuous())?),
        "BipedalWalker-v3" => Box::new(BipedalWalker::new(false)),
        "BipedalWalkerHardcore-v3" => Box::new(BipedalWalker::new(true)),
        other => {
            return Err(format!(
                "--render draws the Box2D environments (LunarLander, BipedalWalker), not {other}"
            ))
        }
    };
    let mut action = ActionBuf::for_space(&env.action_space());
    let mut obs32 = Vec::new();
    let mut failure = None;
    let mut rng = crate::np_random::NumpyGenerator::new(seed);
    let (frames, total) = record_episode(&mut *env, &mut rng, 2_000, |obs: &[f64]| {
        obs32.clear();
        obs32.extend(obs.iter().map(|&v| v as f32));
        if let Err(e) = learner.act(&obs32, false, &mut action) {
            failure.get_or_insert(e);
        }
        match &action {
            ActionBuf::Discrete(a) => OwnedAction::Discrete(*a as usize),
            ActionBuf::Continuous(v) => OwnedAction::Continuous(v.clone()),
        }
    });
    if let Some(e) = failure {
        return Err(format!("acting while rendering: {e}"));
    }
    save_frames(&frames, path, 50).map_err(|e| format!("{}: {e}", path.display()))?;
    println!(
        "rendered one episode ({} frames, return {total:.1}) to {}",
        frames.len(),
        path.display()
    );
    Ok(())
}

/// An environment that can also draw itself.
trait RenderEnv: crate::envs::Env + crate::render::Render {}
impl<T: crate::envs::Env + crate::render::Render> RenderEnv for T {}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::agents::AgentConfig;
    use crate::experiments::presets;
    use crate::learners::Continuous;
    use rlcore::agents::ppo::{Ppo, PpoConfig, PpoPolicy};
    use rlcore::agents::{Checkpoint, DiscreteAgent, Transition};

    /// A PPO checkpoint is evaluated through the preset's agent, which
    /// applies its saved observation statistics; without `--preset` it is
    /// refused with the reason, not evaluated as its actor alone.
    #[test]
    fn a_ppo_checkpoint_needs_its_preset() {
        let name = "zoo-acrobot-ppo";
        let Some(AgentConfig::Ppo(cfg)) = presets::find(name).map(|p| p.agent) else {
            panic!("{name} is a PPO preset");
        };
        assert!(cfg.obs_norm.is_some());
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 1).unwrap();
        for t in 0..40 {
            let x = (t as f32 * 0.3).sin();
            // Far from 0, so that the statistics move the probes below.
            let obs = [5.0 + 0.1 * x, -4.0 - 0.1 * x, 3.0, 0.2, 6.0 + x, -5.0];
            let action = agent.act(&obs).unwrap();
            let tr = Transition {
                obs: &obs,
                action,
                reward: -1.0,
                next_obs: &obs,
                terminated: false,
                truncated: false,
            };
            agent.observe(&tr).unwrap();
        }
        let mut bytes = vec![0u8; agent.saved_len().unwrap()];
        let len = Checkpoint::save(&agent, &mut bytes).unwrap();
        bytes.truncate(len);
        // What `eval` acts with is the agent, observation statistics and
        // all, not its actor alone (which acts otherwise on large raw
        // observations).
        let probes: Vec<[f32; 6]> = (0..64)
            .map(|i| {
                let x = (i as f32 * 0.7).sin() * 12.0;
                [x, -x, 0.5 * x, 9.0, 3.0 * x, -2.0 * x]
            })
            .collect();
        let greedy = |learner: &mut dyn Learner| -> Vec<u32> {
            let mut action = ActionBuf::Discrete(0);
            probes
                .iter()
                .map(|obs| {
                    learner.act(obs, false, &mut action).unwrap();
                    match action {
                        ActionBuf::Discrete(a) => a,
                        ActionBuf::Continuous(_) => unreachable!(),
                    }
                })
                .collect()
        };
        let own = greedy(&mut Discrete(agent));
        let mut env = make("Acrobot-v1").unwrap();
        let preset_agent = presets::find(name).unwrap().agent;
        let rebuilt = preset_agent
            .with_saved(&bytes, &mut *env, |l, _| greedy(l))
            .unwrap();
        assert_eq!(rebuilt, own);
        let space = env.action_space();
        let actor_alone = greedy(&mut PolicyLearner::load(&bytes, space).unwrap());
        assert_ne!(actor_alone, own, "the probes do not tell the two apart");
        let path = std::env::temp_dir().join(format!("rlcore-eval-ppo-{}.rlc", std::process::id()));
        std::fs::write(&path, &bytes).unwrap();
        let mut args = EvalArgs {
            agent_file: path.clone(),
            env: "Acrobot-v1".into(),
            episodes: 1,
            seed: 0,
            render: None,
            preset: None,
        };
        let err = eval(&args).unwrap_err();
        assert!(err.contains("--preset"), "{err}");
        args.preset = Some(name.into());
        let done = eval(&args);
        std::fs::remove_file(&path).unwrap();
        done.unwrap();
    }

    /// A Gaussian PPO saves its checkpoint as its agent even without
    /// observation statistics: its actor's output is the mean in the
    /// bounds' own units (or squashed onto them), which a saved policy's
    /// reading (outputs in `[−1, 1]` mapped onto the bounds) gets wrong on
    /// Pendulum's `[−2, 2]`. The saved agent acts as the agent, clipped or
    /// squashed.
    #[test]
    fn a_gaussian_ppo_is_saved_and_evaluated_whole() {
        let Some(AgentConfig::Ppo(zoo)) = presets::find("zoo-pendulum-ppo").map(|p| p.agent) else {
            panic!("zoo-pendulum-ppo is a PPO preset");
        };
        let PpoPolicy::Gaussian { bounds, .. } = zoo.policy else {
            panic!("a Gaussian preset");
        };
        for squash in [false, true] {
            let cfg = PpoConfig {
                obs_norm: None,
                reward_norm: None,
                sde: None,
                policy: PpoPolicy::Gaussian {
                    bounds,
                    log_std_init: 0.0,
                    squash,
                },
                ..zoo
            };
            let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
            let mut agent = Continuous(Ppo::new(cfg, &mut mem, 1).unwrap());
            let bytes = agent.save().unwrap().unwrap();
            let kind = rlcore::persist::inspect(&bytes).unwrap().kind;
            assert_eq!(kind, rlcore::persist::SavedKind::PpoCheckpoint);
            let probes: Vec<[f32; 3]> = (0..64)
                .map(|i| {
                    let x = (i as f32 * 0.7).sin() * 8.0;
                    [x, -0.5 * x, 3.0 * x]
                })
                .collect();
            let greedy = |learner: &mut dyn Learner| -> Vec<f32> {
                let mut action = ActionBuf::Continuous(vec![0.0]);
                probes
                    .iter()
                    .map(|obs| {
                        learner.act(obs, false, &mut action).unwrap();
                        match &action {
                            ActionBuf::Continuous(a) => a[0],
                            ActionBuf::Discrete(_) => unreachable!(),
                        }
                    })
                    .collect()
            };
            let own = greedy(&mut agent);
            let mut env = make("Pendulum-v1").unwrap();
            let saved = AgentConfig::Ppo(cfg);
            let rebuilt = saved
                .with_saved(&bytes, &mut *env, |l, _| greedy(l))
                .unwrap();
            assert_eq!(rebuilt, own);
            let space = env.action_space();
            let actor_alone = greedy(&mut PolicyLearner::load(&bytes, space).unwrap());
            assert_ne!(actor_alone, own, "the probes do not tell the two apart");
        }
    }
}
