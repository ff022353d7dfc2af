//! The agent contract's tests, written once and run over every agent:
//! the same seed gives the same bits; bad input is refused with the
//! agent unchanged (its checkpoint, counters and generator) and no output
//! written; an update that diverges is refused with the agent unchanged;
//! a checkpoint, loaded into another agent, continues bit for bit;
//! damaged checkpoint bytes are refused with the agent unchanged.
//!
//! Each agent's own tests call them (a `contract` module in its file, with
//! a small configuration for the problem here), so adding an agent touches
//! no list. Each agent is driven through [`DiscreteAgent`] or
//! [`ContinuousAgent`] alone, on a made-up problem whose observations
//! follow the step count (episodes end by termination and by truncation),
//! long enough for the replay agents to make updates. Agent-specific
//! behaviour (learning, the ways an update can diverge past its loss, the
//! layout of buffers) stays in each agent's own tests.

use std::vec;
use std::vec::Vec;

use super::random::{ContinuousRandom, DiscreteRandom};
use super::{ActionSpace, Agent, Checkpoint, ContinuousAgent, DiscreteAgent, Transition};
use crate::nn::{Activation, CriticShape, MlpShape};
use crate::Error;

/// Observation length of the made-up problem.
pub(super) const OBS: usize = 3;
/// Steps driven before each check: past every agent's learning start.
const WARM_UP: u64 = 150;

fn obs_at(t: u64) -> [f32; OBS] {
    core::array::from_fn(|i| 0.8 * libm::sinf(0.37 * t as f32 + i as f32))
}

fn ends(t: u64) -> (bool, bool) {
    (t % 17 == 16, t % 23 == 22)
}

/// Memory for an agent that lives as long as the test process (tests
/// only: the agents borrow their memory).
fn memory(len: usize) -> &'static mut [f32] {
    vec![0.0f32; len].leak()
}

fn build<A: Agent<'static>>(cfg: &A::Config, seed: u64) -> A {
    match A::new(cfg.clone(), memory(A::mem_len(cfg)), seed) {
        Ok(agent) => agent,
        Err(e) => panic!("{}: {e}", A::NAME),
    }
}

/// What is compared: the checkpoint where the agent has one, and the
/// counters.
fn state<A: Probe>(agent: &A) -> (Option<Vec<u8>>, super::Counters) {
    (agent.checkpoint_bytes(), agent.probe_counters())
}

/// The checks' view of an agent: its counters and, if it has them,
/// checkpoint bytes.
pub(super) trait Probe {
    fn checkpoint_bytes(&self) -> Option<Vec<u8>>;
    fn probe_counters(&self) -> super::Counters;
}

fn saved<C: Checkpoint>(agent: &C) -> Vec<u8> {
    let mut bytes = vec![0u8; agent.saved_len().unwrap()];
    let len = agent.save(&mut bytes).unwrap();
    assert_eq!(len, bytes.len());
    bytes
}

// ---------------------------------------------------------------- discrete

fn drive_discrete<'m, A: DiscreteAgent<'m>>(agent: &mut A, from: u64, steps: u64) -> Vec<u32> {
    let mut actions = Vec::new();
    for t in from..from + steps {
        let (obs, next) = (obs_at(t), obs_at(t + 1));
        let action = agent.act(&obs).unwrap();
        let (terminated, truncated) = ends(t);
        let reward = if action == 0 { obs[0] } else { -obs[1] };
        let tr = Transition {
            obs: &obs,
            action,
            reward,
            next_obs: &next,
            terminated,
            truncated,
        };
        agent.observe(&tr).unwrap();
        agent.train_when_due().unwrap();
        actions.push(action);
    }
    actions
}

pub(super) fn discrete_contract<A>(cfg: A::Config, actions: u32)
where
    A: DiscreteAgent<'static> + Probe,
{
    let name = A::NAME;
    let (obs_len, space) = A::spaces(&cfg);
    assert!(
        obs_len == OBS || obs_len == 0,
        "{name}: {obs_len} observations"
    );
    assert_eq!(space, ActionSpace::Discrete(actions as usize), "{name}");
    // Same seed, same bits; another seed, other actions.
    let (mut a, mut b, mut c) = (
        build::<A>(&cfg, 3),
        build::<A>(&cfg, 3),
        build::<A>(&cfg, 4),
    );
    let trace = drive_discrete(&mut a, 0, WARM_UP);
    assert_eq!(trace, drive_discrete(&mut b, 0, WARM_UP), "{name}");
    assert_ne!(trace, drive_discrete(&mut c, 0, WARM_UP), "{name}");
    assert_eq!(state(&a), state(&b), "{name}");
    assert!(
        a.counters().steps == WARM_UP && a.counters().episodes > 0,
        "{name}"
    );

    // Bad input: refused, nothing changed (b is the twin that saw none).
    let before = state(&a);
    let obs = obs_at(WARM_UP);
    let nan = [f32::NAN, 0.0, 0.0];
    assert!(matches!(a.act(&nan), Err(Error::NonFinite(_))), "{name}");
    assert!(
        matches!(
            a.act_greedy(&[0.0, f32::INFINITY, 0.0]),
            Err(Error::NonFinite(_))
        ),
        "{name}"
    );
    if A::spaces(&cfg).0 != 0 {
        assert!(
            matches!(a.act(&obs[..2]), Err(Error::BufferSize { .. })),
            "{name}"
        );
    }
    let good = Transition {
        obs: &obs,
        action: 0,
        reward: 0.5,
        next_obs: &obs,
        terminated: false,
        truncated: false,
    };
    let refused = [
        Transition {
            action: actions,
            ..good
        },
        Transition {
            reward: f32::NAN,
            ..good
        },
        Transition { obs: &nan, ..good },
        Transition {
            next_obs: &nan,
            ..good
        },
    ];
    for t in &refused {
        assert!(a.observe(t).is_err(), "{name}: {t:?}");
    }
    assert_eq!(a.observe(&refused[0]), Err(Error::InvalidAction), "{name}");
    assert_eq!(
        state(&a),
        before,
        "{name}: a refused call changed the agent"
    );
    // ... and the generator did not move: both go on alike.
    assert_eq!(
        drive_discrete(&mut a, WARM_UP, 40),
        drive_discrete(&mut b, WARM_UP, 40),
        "{name}"
    );
    assert_eq!(state(&a), state(&b), "{name}");
}

pub(super) fn discrete_checkpoint<A>(cfg: A::Config)
where
    A: DiscreteAgent<'static> + Checkpoint,
{
    let name = A::NAME;
    let mut a = build::<A>(&cfg, 5);
    drive_discrete(&mut a, 0, WARM_UP);
    assert!(a.counters().updates > 0, "{name} made no updates");
    let bytes = saved(&a);
    // Loaded into an agent of another seed, it continues as `a` does.
    let mut b = build::<A>(&cfg, 6);
    b.load(&bytes).unwrap();
    assert_eq!(saved(&b), bytes, "{name}");
    assert_eq!(
        drive_discrete(&mut a, WARM_UP, 60),
        drive_discrete(&mut b, WARM_UP, 60),
        "{name}"
    );
    assert_eq!(saved(&a), saved(&b), "{name}");
    checkpoint_refusals(&mut b, &bytes, name);
}

// -------------------------------------------------------------- continuous

fn drive_continuous<'m, A: ContinuousAgent<'m>>(
    agent: &mut A,
    dim: usize,
    from: u64,
    steps: u64,
) -> Vec<u32> {
    let mut bits = Vec::new();
    let mut action = vec![0.0f32; dim];
    for t in from..from + steps {
        let (obs, next) = (obs_at(t), obs_at(t + 1));
        agent.act(&obs, &mut action).unwrap();
        let (terminated, truncated) = ends(t);
        let reward = -(action[0] - obs[0]) * (action[0] - obs[0]);
        let tr = Transition {
            obs: &obs,
            action: &action[..],
            reward,
            next_obs: &next,
            terminated,
            truncated,
        };
        agent.observe(&tr).unwrap();
        agent.train_when_due().unwrap();
        bits.extend(action.iter().map(|a| a.to_bits()));
    }
    bits
}

pub(super) fn continuous_contract<A>(cfg: A::Config, dim: usize, limit: f32)
where
    A: ContinuousAgent<'static> + Probe,
{
    let name = A::NAME;
    let (obs_len, space) = A::spaces(&cfg);
    assert!(
        obs_len == OBS || obs_len == 0,
        "{name}: {obs_len} observations"
    );
    assert_eq!(space, ActionSpace::Continuous(dim), "{name}");
    let (mut a, mut b, mut c) = (
        build::<A>(&cfg, 3),
        build::<A>(&cfg, 3),
        build::<A>(&cfg, 4),
    );
    let trace = drive_continuous(&mut a, dim, 0, WARM_UP);
    assert_eq!(trace, drive_continuous(&mut b, dim, 0, WARM_UP), "{name}");
    assert_ne!(trace, drive_continuous(&mut c, dim, 0, WARM_UP), "{name}");
    assert_eq!(state(&a), state(&b), "{name}");

    let before = state(&a);
    let obs = obs_at(WARM_UP);
    let nan = [f32::NAN, 0.0, 0.0];
    // Outputs are written only on success.
    let mut out = vec![7.0f32; dim];
    assert!(
        matches!(a.act(&nan, &mut out), Err(Error::NonFinite(_))),
        "{name}"
    );
    assert!(
        matches!(
            a.act(&obs, &mut out[..dim - 1]),
            Err(Error::BufferSize { .. })
        ),
        "{name}"
    );
    if A::spaces(&cfg).0 != 0 {
        assert!(
            matches!(
                a.act_greedy(&obs[..2], &mut out),
                Err(Error::BufferSize { .. })
            ),
            "{name}"
        );
    }
    assert!(
        out.iter().all(|&v| v == 7.0),
        "{name}: a refused act wrote its output"
    );
    let zero = vec![0.0f32; dim];
    let (mut outside, mut nan_action) = (zero.clone(), zero.clone());
    outside[0] = 2.0 * limit;
    nan_action[0] = f32::NAN;
    let good = Transition {
        obs: &obs,
        action: &zero[..],
        reward: 0.5,
        next_obs: &obs,
        terminated: false,
        truncated: false,
    };
    let refused = [
        Transition {
            action: &outside[..],
            ..good
        },
        Transition {
            action: &nan_action[..],
            ..good
        },
        Transition {
            action: &zero[..dim - 1],
            ..good
        },
        Transition {
            reward: f32::INFINITY,
            ..good
        },
        Transition { obs: &nan, ..good },
        Transition {
            next_obs: &nan,
            ..good
        },
    ];
    for t in &refused {
        assert!(a.observe(t).is_err(), "{name}: {t:?}");
    }
    assert_eq!(a.observe(&refused[0]), Err(Error::InvalidAction), "{name}");
    assert_eq!(
        state(&a),
        before,
        "{name}: a refused call changed the agent"
    );
    assert_eq!(
        drive_continuous(&mut a, dim, WARM_UP, 40),
        drive_continuous(&mut b, dim, WARM_UP, 40),
        "{name}"
    );
    assert_eq!(state(&a), state(&b), "{name}");
}

pub(super) fn continuous_checkpoint<A>(cfg: A::Config, dim: usize)
where
    A: ContinuousAgent<'static> + Checkpoint,
{
    let name = A::NAME;
    let mut a = build::<A>(&cfg, 5);
    drive_continuous(&mut a, dim, 0, WARM_UP);
    assert!(a.counters().updates > 0, "{name} made no updates");
    let bytes = saved(&a);
    let mut b = build::<A>(&cfg, 6);
    b.load(&bytes).unwrap();
    assert_eq!(
        drive_continuous(&mut a, dim, WARM_UP, 60),
        drive_continuous(&mut b, dim, WARM_UP, 60),
        "{name}"
    );
    assert_eq!(saved(&a), saved(&b), "{name}");
    checkpoint_refusals(&mut b, &bytes, name);
}

/// Truncated and bit-flipped checkpoints are refused, the agent unchanged.
/// Whether `call` (made once already, with `first` as its result) diverged;
/// if so, that it changed nothing and is refused again the same way.
fn diverged<A: Agent<'static> + Checkpoint>(
    a: &mut A,
    before: &[u8],
    first: Result<(), Error>,
    mut call: impl FnMut(&mut A) -> Result<(), Error>,
) -> bool {
    let name = A::NAME;
    match first {
        Ok(()) => return false,
        Err(e) => assert_eq!(e, Error::Diverged, "{name}"),
    }
    assert!(
        saved(a) == before,
        "{name}: a diverged call changed the agent"
    );
    assert_eq!(call(a), Err(Error::Diverged), "{name}: asked again");
    assert!(
        saved(a) == before,
        "{name}: asked again, it changed the agent"
    );
    true
}

/// Transitions whose reward is `f32::MAX` (finite, so observed) until an
/// update runs: its loss overflows, and the update (SARSA's, in
/// `observe`) is refused with [`Error::Diverged`], the agent unchanged;
/// asked again, it is refused again the same way.
fn diverged_contract<A: Agent<'static> + Checkpoint>(
    cfg: &A::Config,
    mut act: impl FnMut(&mut A, &[f32]),
    mut observe: impl FnMut(&mut A, &[f32], &[f32], (bool, bool)) -> Result<(), Error>,
) {
    let mut a = build::<A>(cfg, 3);
    for t in 0..WARM_UP {
        let (obs, next) = (obs_at(t), obs_at(t + 1));
        act(&mut a, &obs);
        let before = saved(&a);
        let first = observe(&mut a, &obs, &next, ends(t));
        let again = |a: &mut A| observe(a, &obs, &next, ends(t));
        if diverged(&mut a, &before, first, again) {
            return;
        }
        let before = saved(&a);
        let train = |a: &mut A| a.train_when_due().map(|_| ());
        let first = train(&mut a);
        if diverged(&mut a, &before, first, train) {
            return;
        }
    }
    panic!(
        "{}: nothing diverged in {WARM_UP} steps of reward f32::MAX",
        A::NAME
    );
}

pub(super) fn diverged_discrete<A: DiscreteAgent<'static> + Checkpoint>(cfg: A::Config) {
    // Acted in one closure, observed in the other.
    let action = core::cell::Cell::new(0);
    diverged_contract::<A>(
        &cfg,
        |a, obs| action.set(a.act(obs).unwrap()),
        |a, obs, next_obs, (terminated, truncated)| {
            a.observe(&Transition {
                obs,
                action: action.get(),
                reward: f32::MAX,
                next_obs,
                terminated,
                truncated,
            })
        },
    );
}

pub(super) fn diverged_continuous<A: ContinuousAgent<'static> + Checkpoint>(
    cfg: A::Config,
    dim: usize,
) {
    let action = core::cell::RefCell::new(vec![0.0f32; dim]);
    diverged_contract::<A>(
        &cfg,
        |a, obs| a.act(obs, &mut action.borrow_mut()).unwrap(),
        |a, obs, next_obs, (terminated, truncated)| {
            a.observe(&Transition {
                obs,
                action: &action.borrow(),
                reward: f32::MAX,
                next_obs,
                terminated,
                truncated,
            })
        },
    );
}

fn checkpoint_refusals<C: Checkpoint>(agent: &mut C, bytes: &[u8], name: &str) {
    let before = saved(agent);
    assert!(agent.load(&bytes[..bytes.len() - 1]).is_err(), "{name}");
    for at in [0, 9, bytes.len() / 2, bytes.len() - 1] {
        let mut damaged = bytes.to_vec();
        damaged[at] ^= 0x10;
        assert!(agent.load(&damaged).is_err(), "{name}: flip at {at}");
    }
    assert_eq!(
        saved(agent),
        before,
        "{name}: a refused load changed the agent"
    );
}

// ------------------------------------------------ what the agents' tests use

impl<A: Agent<'static> + Checkpoint> Probe for A {
    fn checkpoint_bytes(&self) -> Option<Vec<u8>> {
        Some(saved(self))
    }
    fn probe_counters(&self) -> super::Counters {
        Agent::counters(self)
    }
}

impl Probe for DiscreteRandom {
    fn checkpoint_bytes(&self) -> Option<Vec<u8>> {
        None
    }
    fn probe_counters(&self) -> super::Counters {
        self.counters()
    }
}

impl Probe for ContinuousRandom {
    fn checkpoint_bytes(&self) -> Option<Vec<u8>> {
        None
    }
    fn probe_counters(&self) -> super::Counters {
        self.counters()
    }
}

/// The action bound of the continuous agents' configurations.
pub(super) const LIMIT: f32 = 2.0;

pub(super) fn actor(outputs: usize, last: Activation) -> MlpShape {
    MlpShape::new(OBS)
        .dense(8, Activation::Relu)
        .dense(outputs, last)
}

pub(super) fn critic() -> CriticShape {
    CriticShape::Concat {
        state_dim: OBS,
        trunk: MlpShape::new(OBS + 2)
            .dense(8, Activation::Relu)
            .dense(1, Activation::Linear),
    }
}

/// A small actor-critic configuration of type `$config` for the problem
/// here: an actor of `$outputs` outputs (`$last` their activation), the
/// concatenated [`critic`], two action dimensions in `±LIMIT`, 128
/// transitions of replay in batches of 8, updates from the 40th step,
/// the first 20 random; then any other fields, and the defaults.
macro_rules! small_actor_critic {
    ($config:ident, $outputs:expr, $last:expr $(, $field:ident: $value:expr)* $(,)?) => {
        $config {
            actor: actor($outputs, $last),
            critic: critic(),
            action_bounds: crate::agents::actor::ActionBounds::symmetric(2, LIMIT),
            replay_capacity: 128,
            batch_size: 8,
            learning_starts: 40,
            random_steps: 20,
            $($field: $value,)*
            ..$config::default()
        }
    };
}
pub(super) use small_actor_critic;

/// Every check of the contract on a discrete agent with checkpoints, of
/// `actions` actions.
pub(super) fn keeps_discrete_contract<A>(cfg: A::Config, actions: u32)
where
    A: DiscreteAgent<'static> + Checkpoint,
{
    discrete_contract::<A>(cfg.clone(), actions);
    discrete_checkpoint::<A>(cfg.clone());
    diverged_discrete::<A>(cfg);
}

/// Every check of the contract on a continuous agent with checkpoints.
pub(super) fn keeps_continuous_contract<A>(cfg: A::Config, dim: usize)
where
    A: ContinuousAgent<'static> + Checkpoint,
{
    continuous_contract::<A>(cfg.clone(), dim, LIMIT);
    continuous_checkpoint::<A>(cfg.clone(), dim);
    diverged_continuous::<A>(cfg, dim);
}
