//! Properties of the saved format over many random objects (drawn with the
//! crate's seeded generator, so every run checks the same cases and a
//! failure names its case):
//!
//! - round trips: a policy of any valid shape and any finite weights, and
//!   DQN (with and without prioritised replay) and SARSA checkpoints of
//!   random configurations after random training, save, inspect as what
//!   they are, load bit for bit, and save again to the same bytes;
//! - every single-bit flip of a small saved policy, DQN checkpoint (with
//!   and without priorities) and SARSA checkpoint, and every truncation, is refused and leaves the
//!   destination bit-identical; another format version is refused as such;
//!   another shape is refused as a mismatch; trailing bytes are ignored.

use rlcore::agents::dqn::{Dqn, DqnConfig, TargetUpdate};
use rlcore::agents::sarsa::{Sarsa, SarsaConfig, Traces};
use rlcore::agents::Transition;
use rlcore::features::{Features, Rbf, StateBox, TileCoder};
use rlcore::nn::{Activation, Dense, Init, MlpRef, MlpShape};
use rlcore::optim::{AdamConfig, Optimizer, SgdConfig};
use rlcore::persist::{self, SavedKind};
use rlcore::prioritized::PrioritizedConfig;
use rlcore::{Error, Rng, Schedule};

const ACTIVATIONS: [Activation; 7] = [
    Activation::Linear,
    Activation::Relu,
    Activation::LeakyRelu,
    Activation::Silu,
    Activation::Tanh,
    Activation::Sigmoid,
    Activation::Softmax,
];

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// A valid shape: 1 to 6 inputs, 1 to 4 layers of 1 to 12 units, any
/// activation and initialiser, dropout on some layers.
fn random_shape(rng: &mut Rng, linear_output: Option<usize>) -> MlpShape {
    let mut shape = MlpShape::new(1 + rng.below(6) as usize);
    let depth = 1 + rng.below(4) as usize;
    for layer in 0..depth {
        let last = layer + 1 == depth;
        let (units, activation) = match (last, linear_output) {
            (true, Some(outputs)) => (outputs, Activation::Linear),
            _ => (
                1 + rng.below(12) as usize,
                ACTIVATIONS[rng.below(7) as usize],
            ),
        };
        let init = match rng.below(3) {
            0 => Init::XavierUniform,
            1 => Init::HeUniform,
            _ => Init::Uniform(rng.uniform_in(0.01, 2.0)),
        };
        let dropout = if rng.bernoulli(0.25) {
            rng.uniform_in(0.0, 0.9)
        } else {
            0.0
        };
        shape
            .push(Dense {
                units,
                activation,
                init,
                dropout,
            })
            .unwrap();
    }
    shape.validate().unwrap();
    shape
}

/// Any finite bit pattern, subnormals, zeros of both signs and the extremes
/// included.
fn random_finite(rng: &mut Rng) -> f32 {
    loop {
        let v = match rng.below(8) {
            0 => f32::MAX,
            1 => -0.0,
            2 => f32::from_bits(rng.next_u32() & 0x807f_ffff),
            _ => f32::from_bits(rng.next_u32()),
        };
        if v.is_finite() {
            return v;
        }
    }
}

fn save_policy(shape: &MlpShape, params: &[f32]) -> Vec<u8> {
    let mut out = vec![0u8; persist::policy_saved_len(shape)];
    let len = persist::save_policy(MlpRef::new(shape, params).unwrap(), &mut out).unwrap();
    assert_eq!(len, out.len());
    out
}

#[test]
fn policies_of_any_shape_and_weights_round_trip() {
    let mut rng = Rng::new(2024);
    for case in 0..300 {
        let shape = random_shape(&mut rng, None);
        let params: Vec<f32> = (0..shape.param_count())
            .map(|_| random_finite(&mut rng))
            .collect();
        let bytes = save_policy(&shape, &params);
        let info = persist::inspect(&bytes).unwrap();
        assert_eq!(
            (info.kind, info.len, info.shape),
            (SavedKind::Policy, bytes.len(), shape),
            "case {case}"
        );
        let mut loaded = vec![f32::NAN; params.len()];
        persist::load_policy(&bytes, &shape, &mut loaded).unwrap();
        assert_eq!(bits(&loaded), bits(&params), "case {case}");
        assert_eq!(save_policy(&shape, &loaded), bytes, "case {case}");
        // A flash sector longer than the object loads the same.
        let mut padded = bytes.clone();
        padded.extend((0..rng.below(64)).map(|_| rng.next_u32() as u8));
        let mut again = vec![0.0f32; params.len()];
        persist::load_policy(&padded, &shape, &mut again).unwrap();
        assert_eq!(bits(&again), bits(&params), "case {case}");
    }
}

/// A small DQN configuration of random shape, optimizer, target update
/// and replay capacity.
fn random_dqn_config(rng: &mut Rng) -> DqnConfig {
    let actions = 2 + rng.below(3) as usize;
    let replay_capacity = 1 + rng.below(24) as usize;
    let optimizer = if rng.bernoulli(0.5) {
        Optimizer::Adam(AdamConfig::default())
    } else {
        Optimizer::Sgd(SgdConfig::default())
    };
    DqnConfig {
        network: random_shape(rng, Some(actions)),
        replay_capacity,
        batch_size: 1 + rng.below(replay_capacity as u32) as usize,
        optimizer,
        learning_rate: Schedule::Constant(1e-3),
        learning_starts: u64::from(rng.below(8)),
        target_update: if rng.bernoulli(0.5) {
            TargetUpdate::Hard {
                every: 1 + rng.below(4),
            }
        } else {
            TargetUpdate::Polyak { tau: 0.1 }
        },
        double_dqn: rng.bernoulli(0.5),
        ..DqnConfig::default()
    }
}

fn dqn_steps(agent: &mut Dqn<'_>, rng: &mut Rng, steps: u32) {
    let dims = agent.config().obs_dim();
    for _ in 0..steps {
        let obs: Vec<f32> = (0..dims).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
        let next: Vec<f32> = (0..dims).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
        let action = agent.act(&obs).unwrap();
        let end = rng.bernoulli(0.1);
        agent
            .observe(&Transition {
                obs: &obs,
                action,
                reward: rng.uniform_in(-1.0, 1.0),
                next_obs: &next,
                terminated: end && rng.bernoulli(0.5),
                truncated: end,
            })
            .unwrap();
        agent.train_when_due().unwrap();
    }
}

fn dqn_checkpoint(agent: &Dqn<'_>) -> Vec<u8> {
    let mut out = vec![0u8; agent.saved_len().unwrap()];
    let len = agent.save(&mut out).unwrap();
    assert_eq!(len, out.len());
    out
}

#[test]
fn dqn_checkpoints_of_random_agents_round_trip_and_resume_exactly() {
    let mut rng = Rng::new(7);
    for case in 0..60 {
        let cfg = random_dqn_config(&mut rng);
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, rng.next_u64()).unwrap();
        let steps = rng.below(60);
        dqn_steps(&mut agent, &mut rng, steps);
        let bytes = dqn_checkpoint(&agent);
        let info = persist::inspect(&bytes).unwrap();
        assert_eq!(
            (info.kind, info.len, info.shape),
            (SavedKind::DqnCheckpoint, bytes.len(), cfg.network),
            "case {case}"
        );
        let mut mem2 = vec![0.0; Dqn::mem_len(&cfg)];
        let mut copy = Dqn::new(cfg, &mut mem2, 0).unwrap();
        copy.load(&bytes).unwrap();
        assert_eq!(dqn_checkpoint(&copy), bytes, "case {case}");
        // Both continue the same way, bit for bit.
        let seed = rng.next_u64();
        dqn_steps(&mut agent, &mut Rng::new(seed), 20);
        dqn_steps(&mut copy, &mut Rng::new(seed), 20);
        assert_eq!(dqn_checkpoint(&copy), dqn_checkpoint(&agent), "case {case}");
    }
}

/// Random prioritised replay for a random DQN configuration.
fn random_prioritized(rng: &mut Rng) -> PrioritizedConfig {
    PrioritizedConfig {
        alpha: rng.uniform_in(0.0, 1.5),
        beta: Schedule::Linear {
            start: rng.uniform_in(0.0, 1.0),
            end: 1.0,
            steps: rng.below(100),
        },
        epsilon: rng.uniform_in(1e-6, 0.1),
        ..PrioritizedConfig::default()
    }
}

/// As the test above, with prioritised replay: the priorities and their
/// running maximum resume too (the continued runs sample the same
/// batches and end with the same checkpoints, priorities included).
#[test]
fn prioritized_dqn_checkpoints_round_trip_and_resume_exactly() {
    let mut rng = Rng::new(17);
    for case in 0..40 {
        let cfg = DqnConfig {
            prioritized: Some(random_prioritized(&mut rng)),
            ..random_dqn_config(&mut rng)
        };
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, rng.next_u64()).unwrap();
        let steps = rng.below(60);
        dqn_steps(&mut agent, &mut rng, steps);
        let bytes = dqn_checkpoint(&agent);
        assert_eq!(persist::inspect(&bytes).unwrap().len, bytes.len());
        let mut mem2 = vec![0.0; Dqn::mem_len(&cfg)];
        let mut copy = Dqn::new(cfg, &mut mem2, 0).unwrap();
        copy.load(&bytes).unwrap();
        assert_eq!(dqn_checkpoint(&copy), bytes, "case {case}");
        let tree_bits = |a: &Dqn<'_>| {
            let p = a.priorities().unwrap();
            let mut v = bits(p.tree().priorities());
            v.push(p.tree().total().to_bits());
            v.push(p.max_priority().to_bits());
            v
        };
        assert_eq!(tree_bits(&copy), tree_bits(&agent), "case {case}");
        let seed = rng.next_u64();
        dqn_steps(&mut agent, &mut Rng::new(seed), 20);
        dqn_steps(&mut copy, &mut Rng::new(seed), 20);
        assert_eq!(dqn_checkpoint(&copy), dqn_checkpoint(&agent), "case {case}");
        assert_eq!(tree_bits(&copy), tree_bits(&agent), "case {case}");
    }
}

fn random_sarsa_config(rng: &mut Rng) -> SarsaConfig {
    let dims = 1 + rng.below(3) as usize;
    let low: Vec<f32> = (0..dims).map(|_| rng.uniform_in(-2.0, 0.0)).collect();
    let high: Vec<f32> = (0..dims).map(|_| rng.uniform_in(0.5, 2.0)).collect();
    let bounds = StateBox::new(&low, &high).unwrap();
    let tiles = rng.bernoulli(0.5);
    let features = if tiles {
        let (tilings, per_dim) = (1 + rng.below(4) as usize, 1 + rng.below(4) as usize);
        Features::Tiles(if rng.bernoulli(0.5) {
            TileCoder::new(bounds, tilings, per_dim).unwrap()
        } else {
            TileCoder::hashed(bounds, tilings, per_dim, 1 + rng.below(64) as usize).unwrap()
        })
    } else {
        Features::Rbf(Rbf::new(bounds, 2 + rng.below(3) as usize).unwrap())
    };
    SarsaConfig {
        features,
        actions: 1 + rng.below(4),
        gamma: 0.95,
        lambda: if rng.bernoulli(0.5) { 0.0 } else { 0.8 },
        traces: if tiles && rng.bernoulli(0.5) {
            Traces::Replacing
        } else {
            Traces::Accumulating
        },
        alpha: Schedule::Constant(0.1),
        epsilon: Schedule::Constant(0.2),
    }
}

fn sarsa_steps(agent: &mut Sarsa<'_>, rng: &mut Rng, steps: u32) {
    let dims = agent.config().features.bounds().dims();
    let mut obs: Vec<f32> = (0..dims).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
    for _ in 0..steps {
        let next: Vec<f32> = (0..dims).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
        let action = agent.act(&obs).unwrap();
        let end = rng.bernoulli(0.1);
        agent
            .observe(&Transition {
                obs: &obs,
                action,
                reward: rng.uniform_in(-1.0, 1.0),
                next_obs: &next,
                terminated: end,
                truncated: false,
            })
            .unwrap();
        obs = next;
    }
}

fn sarsa_checkpoint(agent: &Sarsa<'_>) -> Vec<u8> {
    let mut out = vec![0u8; agent.saved_len().unwrap()];
    let len = agent.save(&mut out).unwrap();
    assert_eq!(len, out.len());
    out
}

#[test]
fn sarsa_checkpoints_of_random_agents_round_trip_and_resume_exactly() {
    let mut rng = Rng::new(11);
    for case in 0..100 {
        let cfg = random_sarsa_config(&mut rng);
        let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
        let mut agent = Sarsa::new(cfg, &mut mem, rng.next_u64()).unwrap();
        let steps = rng.below(40);
        sarsa_steps(&mut agent, &mut rng, steps);
        let bytes = sarsa_checkpoint(&agent);
        let info = persist::inspect(&bytes).unwrap();
        assert_eq!(
            (info.kind, info.len),
            (SavedKind::SarsaCheckpoint, bytes.len()),
            "case {case}"
        );
        let shape = info.sarsa.unwrap();
        assert_eq!(
            (shape.features, shape.actions, shape.traces),
            (cfg.features, cfg.actions, cfg.lambda > 0.0),
            "case {case}"
        );
        let mut mem2 = vec![0.0; Sarsa::mem_len(&cfg)];
        let mut copy = Sarsa::new(cfg, &mut mem2, 0).unwrap();
        copy.load(&bytes).unwrap();
        assert_eq!(sarsa_checkpoint(&copy), bytes, "case {case}");
        let seed = rng.next_u64();
        sarsa_steps(&mut agent, &mut Rng::new(seed), 20);
        sarsa_steps(&mut copy, &mut Rng::new(seed), 20);
        assert_eq!(
            sarsa_checkpoint(&copy),
            sarsa_checkpoint(&agent),
            "case {case}"
        );
    }
}

/// Every damaged copy of `bytes` is refused by `load`, which must leave
/// the destination's `state` as it was; so is every truncation. Returns how
/// many bits were flipped.
fn every_damage_is_refused(
    bytes: &[u8],
    mut load: impl FnMut(&[u8]) -> Result<(), Error>,
    mut state: impl FnMut() -> Vec<u8>,
) -> usize {
    let before = state();
    let mut damaged = bytes.to_vec();
    for bit in 0..bytes.len() * 8 {
        damaged[bit / 8] ^= 1 << (bit % 8);
        assert!(persist::inspect(&damaged).is_err(), "bit {bit} flipped");
        assert!(load(&damaged).is_err(), "bit {bit} flipped");
        assert!(state() == before, "bit {bit} flipped: destination changed");
        damaged[bit / 8] ^= 1 << (bit % 8);
    }
    for len in 0..bytes.len() {
        assert_eq!(
            load(&bytes[..len]),
            Err(Error::Corrupt("truncated")),
            "cut to {len}"
        );
        assert!(state() == before, "cut to {len}: destination changed");
    }
    // Another format version, even with a valid CRC.
    let mut other = bytes.to_vec();
    other[8..12].copy_from_slice(&2u32.to_le_bytes());
    let total = other.len();
    let crc = persist::crc32(&other[..total - 4]);
    other[total - 4..].copy_from_slice(&crc.to_le_bytes());
    assert_eq!(load(&other), Err(Error::Version));
    assert!(state() == before);
    bytes.len() * 8
}

#[test]
fn every_bit_flip_of_a_saved_policy_is_refused() {
    let shape = MlpShape::new(2)
        .dense(3, Activation::Relu)
        .dense(2, Activation::Linear);
    let params: Vec<f32> = (0..shape.param_count()).map(|i| i as f32 * 0.1).collect();
    let bytes = save_policy(&shape, &params);
    let dest = core::cell::RefCell::new(vec![0.5f32; params.len()]);
    let flips = every_damage_is_refused(
        &bytes,
        |b| persist::load_policy(b, &shape, &mut dest.borrow_mut()),
        || dest.borrow().iter().flat_map(|v| v.to_le_bytes()).collect(),
    );
    assert!(flips > 1000);
    let mut dest = dest.into_inner();
    assert!(dest.iter().all(|&v| v == 0.5));
    // Another architecture: a mismatch, not damage.
    let other = MlpShape::new(2)
        .dense(3, Activation::Tanh)
        .dense(2, Activation::Linear);
    assert_eq!(
        persist::load_policy(&bytes, &other, &mut dest),
        Err(Error::ShapeMismatch)
    );
}

/// A small DQN for the checkpoint tests, with or without prioritised
/// replay.
fn tiny_dqn(prioritized: Option<PrioritizedConfig>) -> DqnConfig {
    DqnConfig {
        network: MlpShape::new(2)
            .dense(3, Activation::Relu)
            .dense(2, Activation::Linear),
        replay_capacity: 3,
        batch_size: 2,
        learning_starts: 2,
        prioritized,
        ..DqnConfig::default()
    }
}

/// Saves an agent of `cfg` after a few steps; checks that every bit flip
/// and truncation of the checkpoint is refused by another agent, unchanged,
/// and that the intact one then loads into it exactly. Returns the bytes.
fn dqn_damage_is_refused(cfg: DqnConfig, check_saved: impl Fn(&Dqn<'_>)) -> Vec<u8> {
    let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
    let mut saved = Dqn::new(cfg, &mut mem, 1).unwrap();
    dqn_steps(&mut saved, &mut Rng::new(2), 4);
    check_saved(&saved);
    let bytes = dqn_checkpoint(&saved);
    let mut mem2 = vec![0.0; Dqn::mem_len(&cfg)];
    let dest = core::cell::RefCell::new(Dqn::new(cfg, &mut mem2, 3).unwrap());
    let flips = every_damage_is_refused(
        &bytes,
        |b| dest.borrow_mut().load(b),
        || dqn_checkpoint(&dest.borrow()),
    );
    assert_eq!(flips, bytes.len() * 8);
    dest.borrow_mut().load(&bytes).unwrap();
    assert_eq!(dqn_checkpoint(&dest.borrow()), bytes);
    bytes
}

#[test]
fn every_bit_flip_of_a_dqn_checkpoint_is_refused() {
    let cfg = tiny_dqn(None);
    let bytes = dqn_damage_is_refused(cfg, |_| {});
    let other = DqnConfig {
        replay_capacity: 4,
        ..cfg
    };
    let mut mem3 = vec![0.0; Dqn::mem_len(&other)];
    let mut wrong = Dqn::new(other, &mut mem3, 3).unwrap();
    assert_eq!(wrong.load(&bytes), Err(Error::ShapeMismatch));
}

/// The same with prioritised replay (its priorities section included);
/// and a checkpoint with priorities does not load into an agent without
/// prioritised replay, nor one without into an agent with it.
#[test]
fn every_bit_flip_of_a_prioritized_dqn_checkpoint_is_refused() {
    let (uniform, cfg) = (tiny_dqn(None), tiny_dqn(Some(PrioritizedConfig::default())));
    let bytes = dqn_damage_is_refused(cfg, |saved| assert!(saved.counters().updates > 0));

    let mut mem3 = vec![0.0; Dqn::mem_len(&uniform)];
    let mut plain = Dqn::new(uniform, &mut mem3, 1).unwrap();
    dqn_steps(&mut plain, &mut Rng::new(2), 4);
    let plain_bytes = dqn_checkpoint(&plain);
    assert_eq!(plain.load(&bytes), Err(Error::ShapeMismatch));
    let mut mem4 = vec![0.0; Dqn::mem_len(&cfg)];
    let mut prioritized = Dqn::new(cfg, &mut mem4, 3).unwrap();
    assert_eq!(prioritized.load(&plain_bytes), Err(Error::ShapeMismatch));
    // Four bytes per held transition and one section more than without.
    assert_eq!(bytes.len() - plain_bytes.len(), 8 + 12 + 4 * 3);
}

#[test]
fn every_bit_flip_of_a_sarsa_checkpoint_is_refused() {
    let bounds = StateBox::new(&[0.0, -1.0], &[1.0, 1.0]).unwrap();
    let cfg = SarsaConfig {
        features: Features::Tiles(TileCoder::new(bounds, 2, 2).unwrap()),
        actions: 2,
        gamma: 0.9,
        lambda: 0.5,
        traces: Traces::Replacing,
        alpha: Schedule::Constant(0.1),
        epsilon: Schedule::Constant(0.1),
    };
    let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
    let mut saved = Sarsa::new(cfg, &mut mem, 1).unwrap();
    sarsa_steps(&mut saved, &mut Rng::new(2), 5);
    let bytes = sarsa_checkpoint(&saved);
    let mut mem2 = vec![0.0; Sarsa::mem_len(&cfg)];
    let dest = core::cell::RefCell::new(Sarsa::new(cfg, &mut mem2, 3).unwrap());
    every_damage_is_refused(
        &bytes,
        |b| dest.borrow_mut().load(b),
        || sarsa_checkpoint(&dest.borrow()),
    );
    let one_step = SarsaConfig { lambda: 0.0, ..cfg };
    let mut mem3 = vec![0.0; Sarsa::mem_len(&one_step)];
    let mut wrong = Sarsa::new(one_step, &mut mem3, 3).unwrap();
    assert_eq!(wrong.load(&bytes), Err(Error::ShapeMismatch));
    dest.borrow_mut().load(&bytes).unwrap();
    assert_eq!(sarsa_checkpoint(&dest.borrow()), bytes);
}
