//! SARSA checkpoints: the linear action-value function and everything else
//! that a SARSA(λ) agent's future depends on, so that an agent loaded from a
//! checkpoint continues bit for bit as the saved one would have.
//!
//! Saved: the feature constructor and action count (the shape the weights
//! belong to), the weights, the eligibility traces (when λ > 0), the
//! counters, the A′ chosen for the next observation (mid-episode saves) and
//! the generator's state. Not saved: the hyperparameters (γ, λ, the trace
//! kind, the α and ε schedules), which come from the configuration of the
//! agent loaded into, and the feature cache, which only saves recomputation.
//! α and ε are recomputed from the loaded episode count. Resumption is
//! bit-exact when the configuration is the one the checkpoint was trained
//! with.

use super::bytes::{check_f32s, read_f32s, Reader, Writer};
use super::components::{read_counts, write_counts, COUNTS_LEN};
use super::{
    check_room, container_len, open, read_rng, section, tag, write_crc, write_header, write_rng,
    write_section_header, SavedKind, RNG_STATE_PADDED,
};
use crate::agents::sarsa::{ObsKey, Sarsa, MAX_ACTIONS};
use crate::agents::Counters;
use crate::features::{Features, Rbf, StateBox, TileCoder, MAX_DIMS};
use crate::{Error, Rng};

/// Sections of a SARSA checkpoint.
pub(super) const SECTIONS: u32 = 4;

/// Feature-kind codes in the features section.
const RBF: u32 = 0;
const TILES: u32 = 1;

/// What a SARSA checkpoint was saved from: the sizes an agent must have to
/// load it ([`inspect`](super::inspect) reports it).
///
/// ```
/// use rlcore::agents::sarsa::{Sarsa, SarsaConfig};
/// use rlcore::persist::{inspect, SarsaShape, SavedKind};
/// const CFG: SarsaConfig = SarsaConfig::CARTPOLE_TILES;
/// let mut mem = vec![0.0f32; Sarsa::mem_len(&CFG)];
/// let agent = Sarsa::new(CFG, &mut mem, 7)?;
/// let mut bytes = vec![0u8; agent.saved_len()?];
/// agent.save(&mut bytes)?;
/// let info = inspect(&bytes)?;
/// assert_eq!(info.kind, SavedKind::SarsaCheckpoint);
/// let shape = SarsaShape { features: CFG.features, actions: 2, traces: true }; // λ = 0.8
/// assert_eq!(info.sarsa, Some(shape));
/// # Ok::<(), rlcore::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SarsaShape {
    /// The feature constructor x(s) (kind, box, sizes, RBF variance).
    pub features: Features,
    /// Number of actions.
    pub actions: u32,
    /// The checkpoint holds eligibility traces (it was saved by an agent
    /// with λ > 0, and loads only into one).
    pub traces: bool,
}

/// Payload bytes of the features section for `dims` dimensions: kind,
/// actions, dims, the box, three kind-specific words, the feature count.
const fn features_payload(dims: usize) -> usize {
    4 * 3 + 8 * dims + 4 * 3 + 4
}

/// Payload bytes of the state section: steps, episodes and updates (`u64`),
/// the pending flag and action, the pending observation's bits, the
/// generator.
const fn state_payload(dims: usize) -> usize {
    COUNTS_LEN + 4 + 4 + 4 * dims + RNG_STATE_PADDED
}

/// A checkpoint's sections, checked for internal consistency; the arrays
/// still as (finite) bytes.
pub(super) struct Checkpoint<'a> {
    pub(super) shape: SarsaShape,
    weights: &'a [u8],
    traces: &'a [u8],
    counters: Counters,
    pending: Option<(ObsKey, u32)>,
    rng: Rng,
}

fn write_features(w: &mut Writer<'_>, features: &Features, actions: u32) -> Result<(), Error> {
    let bounds = features.bounds();
    w.u32(match features {
        Features::Rbf(_) => RBF,
        Features::Tiles(_) => TILES,
    })?;
    w.u32(actions)?;
    w.size(bounds.dims())?;
    w.f32s(bounds.low())?;
    w.f32s(bounds.high())?;
    match features {
        Features::Rbf(r) => {
            w.size(r.per_dim())?;
            w.u32(r.variance().to_bits())?;
            w.u32(0)?;
        }
        Features::Tiles(t) => {
            w.size(t.tilings())?;
            w.size(t.tiles_per_dim())?;
            w.size(t.table().unwrap_or(0))?;
        }
    }
    w.size(features.feature_count())
}

fn read_features(r: &mut Reader<'_>) -> Result<(Features, u32), Error> {
    let kind = r.u32()?;
    let actions = r.u32()?;
    if actions == 0 || actions > MAX_ACTIONS {
        return Err(Error::Corrupt("action count"));
    }
    let dims = r.size()?;
    if dims == 0 || dims > MAX_DIMS {
        return Err(Error::Corrupt("observation dimensions"));
    }
    let (mut low, mut high) = ([0.0f32; MAX_DIMS], [0.0f32; MAX_DIMS]);
    for v in low.iter_mut().take(dims) {
        *v = r.f32()?;
    }
    for v in high.iter_mut().take(dims) {
        *v = r.f32()?;
    }
    let bounds = StateBox::new(
        low.get(..dims).unwrap_or(&[]),
        high.get(..dims).unwrap_or(&[]),
    )
    .map_err(|_| Error::Corrupt("feature bounds"))?;
    // RBF: centres per dimension, the variance's bits, 0. Tiles: tilings,
    // tiles per dimension, the hash table size (0: direct indexing).
    let (a, b, c) = (r.size()?, r.u32()?, r.size()?);
    let invalid = |_| Error::Corrupt("feature parameters");
    let features = match (kind, c) {
        (RBF, 0) => Features::Rbf(
            Rbf::new(bounds, a)
                .and_then(|rbf| rbf.with_variance(f32::from_bits(b)))
                .map_err(invalid)?,
        ),
        (TILES, 0) => Features::Tiles(TileCoder::new(bounds, a, b as usize).map_err(invalid)?),
        (TILES, table) => {
            Features::Tiles(TileCoder::hashed(bounds, a, b as usize, table).map_err(invalid)?)
        }
        (RBF, _) => return Err(Error::Corrupt("feature parameters")),
        _ => return Err(Error::Corrupt("unknown feature kind")),
    };
    if r.size()? != features.feature_count() {
        return Err(Error::Corrupt("feature count"));
    }
    Ok((features, actions))
}

impl<'a> Checkpoint<'a> {
    /// Parses the sections of a SARSA checkpoint (after the header).
    // Not inlined: `rlc_saved_inspect` calls every kind's parse from one
    // function, whose stack frame would otherwise hold all of them at once
    // (2.6 KB instead of 1.3 on a Cortex-M4).
    #[inline(never)]
    pub(super) fn parse(body: &mut Reader<'a>) -> Result<Self, Error> {
        let mut r = section(body, tag::FEATURES)?;
        let (features, actions) = read_features(&mut r)?;
        r.finish("features section length")?;
        let dims = features.dims();
        let weight_count = features
            .feature_count()
            .checked_mul(actions as usize)
            .ok_or(Error::Corrupt("weight count"))?;

        let mut r = section(body, tag::WEIGHTS)?;
        if r.size()? != weight_count {
            return Err(Error::Corrupt("weight count"));
        }
        let weights = r.f32_bytes(weight_count)?;
        r.finish("weights section length")?;
        check_f32s(weights)?;

        let mut r = section(body, tag::TRACES)?;
        let trace_count = r.size()?;
        if trace_count != 0 && trace_count != weight_count {
            return Err(Error::Corrupt("trace count"));
        }
        let traces = r.f32_bytes(trace_count)?;
        r.finish("traces section length")?;
        check_f32s(traces)?;

        let mut r = section(body, tag::SARSA_STATE)?;
        let counters = read_counts(&mut r)?;
        let has_pending = r.u32()?;
        let pending_action = r.u32()?;
        let mut key: ObsKey = [0; MAX_DIMS];
        for k in key.iter_mut().take(dims) {
            *k = r.u32()?;
        }
        let pending = match has_pending {
            0 if pending_action == 0 && key.iter().all(|&k| k == 0) => None,
            1 if pending_action < actions => Some((key, pending_action)),
            _ => return Err(Error::Corrupt("pending action")),
        };
        let rng = read_rng(&mut r)?;
        r.finish("state section length")?;

        Ok(Self {
            shape: SarsaShape {
                features,
                actions,
                traces: trace_count > 0,
            },
            weights,
            traces,
            counters,
            pending,
            rng,
        })
    }
}

impl Sarsa<'_> {
    /// Bytes of a checkpoint ([`Sarsa::save`]); fixed by the configuration.
    pub fn saved_len(&self) -> Result<usize, Error> {
        let dims = self.config().features.dims();
        container_len(&[
            features_payload(dims),
            4 + 4 * self.weights.len(),
            4 + 4 * self.traces.len(),
            state_payload(dims),
        ])
        .ok_or(Error::InvalidConfig {
            field: "features",
            reason: "a checkpoint would exceed the format's 32-bit length",
        })
    }

    /// Saves a checkpoint (weights, traces, counters, the pending A′, the
    /// generator) to the front of `out`, which needs [`Sarsa::saved_len`]
    /// bytes; returns the bytes written. `out` is untouched on failure.
    ///
    /// ```
    /// use rlcore::agents::sarsa::{Sarsa, SarsaConfig};
    /// use rlcore::agents::Transition;
    /// const CFG: SarsaConfig = SarsaConfig::MOUNTAIN_CAR_TILES;
    /// let (mut mem_a, mut mem_b) = ([0.0f32; Sarsa::mem_len(&CFG)], [0.0f32; Sarsa::mem_len(&CFG)]);
    /// let mut a = Sarsa::new(CFG, &mut mem_a, 1)?;
    /// let (obs, next) = ([-0.5, 0.0], [-0.49, 0.01]);
    /// let action = a.act(&obs)?;
    /// a.observe(&Transition { obs: &obs, action, reward: -1.0, next_obs: &next, terminated: false, truncated: false })?;
    /// let mut bytes = vec![0u8; a.saved_len()?];
    /// a.save(&mut bytes)?;
    /// let mut b = Sarsa::new(CFG, &mut mem_b, 99)?; // another seed: everything is replaced
    /// b.load(&bytes)?;
    /// assert_eq!(a.weights(), b.weights());
    /// assert_eq!(a.act(&next)?, b.act(&next)?); // the same pending A′
    /// # Ok::<(), rlcore::Error>(())
    /// ```
    pub fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
        let total = self.saved_len()?;
        check_room(out, total)?;
        crate::error::check_finite("agent state", self.weights)?;
        crate::error::check_finite("agent state", self.traces)?;
        let cfg = self.config();
        let dims = cfg.features.dims();
        let mut w = Writer::new(out);
        write_header(&mut w, SavedKind::SarsaCheckpoint, total, SECTIONS)?;

        write_section_header(&mut w, tag::FEATURES, features_payload(dims))?;
        write_features(&mut w, &cfg.features, cfg.actions)?;

        write_section_header(&mut w, tag::WEIGHTS, 4 + 4 * self.weights.len())?;
        w.size(self.weights.len())?;
        w.f32s(self.weights)?;

        write_section_header(&mut w, tag::TRACES, 4 + 4 * self.traces.len())?;
        w.size(self.traces.len())?;
        w.f32s(self.traces)?;

        write_section_header(&mut w, tag::SARSA_STATE, state_payload(dims))?;
        write_counts(&mut w, &self.counters)?;
        let (flag, (key, action)) = match self.pending {
            Some(p) => (1, p),
            None => (0, ([0; MAX_DIMS], 0)),
        };
        w.u32(flag)?;
        w.u32(action)?;
        for &k in key.iter().take(dims) {
            w.u32(k)?;
        }
        write_rng(&mut w, &self.rng)?;
        write_crc(&mut w)
    }

    /// Restores a checkpoint made by [`Sarsa::save`]. The agent's
    /// configuration must have the checkpoint's features (kind, box, sizes,
    /// RBF variance), action count and trace storage (λ > 0 or not), else
    /// [`Error::ShapeMismatch`]; another kind of saved object is refused
    /// with [`Error::WrongKind`]. Every check runs before anything is
    /// written: on failure the agent is unchanged. The agent's own
    /// hyperparameters apply from then on; α and ε are those of its
    /// schedules at the loaded episode count.
    pub fn load(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let mut saved = open(bytes)?;
        if saved.kind != SavedKind::SarsaCheckpoint {
            return Err(Error::WrongKind);
        }
        let c = Checkpoint::parse(&mut saved.body)?;
        saved.body.finish("bytes after the last section")?;
        let cfg = *self.config();
        let shape = c.shape;
        let keeps_traces = !self.traces.is_empty();
        if shape.features != cfg.features
            || shape.actions != cfg.actions
            || shape.traces != keeps_traces
        {
            return Err(Error::ShapeMismatch);
        }
        // The sizes match the agent's buffers now, so neither copy can fail
        // halfway.
        read_f32s(c.weights, self.weights)?;
        read_f32s(c.traces, self.traces)?;
        self.traces_live = self.traces.iter().any(|&z| z != 0.0);
        self.slot_obs = [None; 2];
        self.pending = c.pending;
        self.counters = c.counters;
        self.rng = c.rng;
        self.follow_schedules();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{crc32, inspect, load_policy};
    use super::*;
    use crate::agents::sarsa::{SarsaConfig, Traces};
    use crate::agents::Transition;
    use crate::nn::{Activation, MlpShape};
    use crate::Schedule;
    use std::vec;
    use std::vec::Vec;

    /// SARSA(λ) with tiles and exploration, so that traces, pending A′ and
    /// the generator all matter.
    fn tiles_lambda() -> SarsaConfig {
        SarsaConfig {
            lambda: 0.8,
            epsilon: Schedule::Exponential {
                start: 0.5,
                decay: 0.9,
                floor: 0.05,
            },
            ..SarsaConfig::MOUNTAIN_CAR_TILES
        }
    }

    fn rbf() -> SarsaConfig {
        SarsaConfig {
            features: Features::Rbf(
                Rbf::new(StateBox::MOUNTAIN_CAR, 4)
                    .unwrap()
                    .with_variance(0.05)
                    .unwrap(),
            ),
            lambda: 0.5,
            traces: Traces::Accumulating,
            epsilon: Schedule::Constant(0.2),
            ..SarsaConfig::MOUNTAIN_CAR_TILES
        }
    }

    /// `steps` steps of a deterministic toy dynamics on the MountainCar box
    /// (episodes of 17 steps, some terminated, some truncated); returns the
    /// actions.
    fn run(agent: &mut Sarsa<'_>, start: u32, steps: u32) -> Vec<u32> {
        let obs_at = |i: u32| [-1.0 + (i % 17) as f32 * 0.09, ((i % 5) as f32 - 2.0) * 0.03];
        let mut actions = Vec::new();
        for i in start..start + steps {
            let obs = obs_at(i);
            let action = agent.act(&obs).unwrap();
            let end = i % 17 == 16;
            agent
                .observe(&Transition {
                    obs: &obs,
                    action,
                    reward: if action == 2 { -0.5 } else { -1.0 },
                    next_obs: &obs_at(i + 1),
                    terminated: end && i % 2 == 0,
                    truncated: end && i % 2 == 1,
                })
                .unwrap();
            actions.push(action);
        }
        actions
    }

    fn checkpoint(agent: &Sarsa<'_>) -> Vec<u8> {
        let mut bytes = vec![0u8; agent.saved_len().unwrap()];
        assert_eq!(agent.save(&mut bytes).unwrap(), bytes.len());
        bytes
    }

    /// Saved mid-episode (a pending A′, live traces) and at an episode's
    /// end: the loaded agent continues with the same actions and weights,
    /// bit for bit.
    #[test]
    fn resumption_is_bit_exact() {
        for cfg in [tiles_lambda(), rbf(), SarsaConfig::MOUNTAIN_CAR_TILES] {
            for before in [40, 51] {
                let mut mem_a = vec![0.0; Sarsa::mem_len(&cfg)];
                let mut a = Sarsa::new(cfg, &mut mem_a, 3).unwrap();
                run(&mut a, 0, before);
                assert_eq!(a.pending.is_some(), before == 40);
                let bytes = checkpoint(&a);
                let info = inspect(&bytes).unwrap();
                assert_eq!(info.kind, SavedKind::SarsaCheckpoint);
                assert_eq!(info.len, bytes.len());
                assert_eq!(
                    info.sarsa,
                    Some(SarsaShape {
                        features: cfg.features,
                        actions: 3,
                        traces: cfg.lambda > 0.0
                    })
                );
                assert_eq!(info.shape, MlpShape::new(0));
                let mut mem_b = vec![0.0; Sarsa::mem_len(&cfg)];
                let mut b = Sarsa::new(cfg, &mut mem_b, 4).unwrap();
                run(&mut b, 5, 7); // state that the load must replace
                b.load(&bytes).unwrap();
                assert_eq!(checkpoint(&b), bytes);
                assert_eq!(a.alpha_epsilon(), b.alpha_epsilon());
                assert_eq!(run(&mut a, before, 90), run(&mut b, before, 90));
                assert_eq!(a.weights(), b.weights());
                assert_eq!(a.counters(), b.counters());
            }
        }
    }

    #[test]
    fn layout_is_as_documented() {
        let cfg = SarsaConfig::MOUNTAIN_CAR_TILES;
        let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
        let mut agent = Sarsa::new(cfg, &mut mem, 1).unwrap();
        run(&mut agent, 0, 10);
        let bytes = checkpoint(&agent);
        let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        assert_eq!((word(12), word(16) as usize, word(20)), (3, bytes.len(), 4));
        // Features: tag 6, payload 28 + 8·2; tiles, 3 actions, 2 dims,
        // the box, 8 tilings of 8 tiles, direct, 8·9² features.
        assert_eq!((word(24), word(28)), (6, 44));
        assert_eq!((word(32), word(36), word(40)), (1, 3, 2));
        assert_eq!(f32::from_bits(word(44)), -1.2);
        assert_eq!(f32::from_bits(word(56)), 0.07);
        assert_eq!((word(60), word(64), word(68), word(72)), (8, 8, 0, 648));
        // Weights: tag 7, 3·648 floats.
        assert_eq!((word(76), word(80), word(84)), (7, 4 + 4 * 1944, 1944));
        let traces_at = 88 + 4 * 1944;
        assert_eq!((word(traces_at), word(traces_at + 4)), (8, 4));
        assert_eq!(word(traces_at + 8), 0); // λ = 0: no traces
        let state_at = traces_at + 12;
        assert_eq!((word(state_at), word(state_at + 4)), (9, 64));
        assert_eq!(word(state_at + 8), 10); // steps
        assert_eq!(bytes.len(), state_at + 8 + 64 + 4);
    }

    fn reseal(bytes: &mut [u8]) {
        let n = bytes.len();
        let crc = crc32(&bytes[..n - 4]);
        bytes[n - 4..].copy_from_slice(&crc.to_le_bytes());
    }

    #[test]
    fn faults_are_refused_and_the_agent_unchanged() {
        let cfg = tiles_lambda();
        let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
        let mut agent = Sarsa::new(cfg, &mut mem, 6).unwrap();
        run(&mut agent, 0, 30);
        let bytes = checkpoint(&agent);

        let mut mem_b = vec![0.0; Sarsa::mem_len(&cfg)];
        let mut other = Sarsa::new(cfg, &mut mem_b, 7).unwrap();
        run(&mut other, 3, 5);
        let before = checkpoint(&other);
        let mut refused = |b: &[u8]| {
            let r = other.load(b);
            assert_eq!(checkpoint(&other), before);
            r
        };
        assert_eq!(
            refused(&bytes[..bytes.len() - 1]),
            Err(Error::Corrupt("truncated"))
        );
        for at in (0..bytes.len()).step_by(61) {
            let mut b = bytes.clone();
            b[at] ^= 0x10;
            assert!(refused(&b).is_err(), "byte {at}");
        }
        // A NaN weight, resealed.
        let mut b = bytes.clone();
        b[88..92].copy_from_slice(&f32::NAN.to_le_bytes());
        reseal(&mut b);
        assert_eq!(refused(&b), Err(Error::NonFinite("saved values")));
        // Zero tilings, resealed.
        let mut b = bytes.clone();
        b[60..64].copy_from_slice(&0u32.to_le_bytes());
        reseal(&mut b);
        assert_eq!(refused(&b), Err(Error::Corrupt("feature parameters")));
        // An unknown feature kind, resealed.
        let mut b = bytes.clone();
        b[32] = 2;
        reseal(&mut b);
        assert_eq!(refused(&b), Err(Error::Corrupt("unknown feature kind")));
        // A policy is another kind.
        let shape = MlpShape::new(2)
            .dense(4, Activation::Relu)
            .dense(3, Activation::Linear);
        let params = vec![0.1; shape.param_count()];
        let mut policy = vec![0u8; super::super::policy_saved_len(&shape)];
        super::super::save_policy(
            crate::nn::MlpRef::new(&shape, &params).unwrap(),
            &mut policy,
        )
        .unwrap();
        assert_eq!(refused(&policy), Err(Error::WrongKind));

        // And a SARSA checkpoint is not a policy.
        let mut params = vec![0.0; shape.param_count()];
        assert_eq!(
            load_policy(&bytes, &shape, &mut params),
            Err(Error::WrongKind)
        );

        // Another tile count, another box, no traces, another action count,
        // RBF: shape mismatches.
        let tiles = |t| Features::Tiles(TileCoder::new(StateBox::MOUNTAIN_CAR, 8, t).unwrap());
        let wider = StateBox::new(&[-1.2, -0.08], &[0.6, 0.07]).unwrap();
        for cfg_b in [
            SarsaConfig {
                features: tiles(7),
                ..cfg
            },
            SarsaConfig {
                features: Features::Tiles(TileCoder::new(wider, 8, 8).unwrap()),
                ..cfg
            },
            SarsaConfig { lambda: 0.0, ..cfg },
            SarsaConfig { actions: 4, ..cfg },
            rbf(),
        ] {
            let mut mem_c = vec![0.0; Sarsa::mem_len(&cfg_b)];
            let mut c = Sarsa::new(cfg_b, &mut mem_c, 8).unwrap();
            assert_eq!(c.load(&bytes), Err(Error::ShapeMismatch));
        }
        // Other hyperparameters (γ, α, ε) are not part of the shape.
        let cfg_d = SarsaConfig {
            gamma: 0.5,
            alpha: Schedule::Constant(0.1),
            ..cfg
        };
        let mut mem_d = vec![0.0; Sarsa::mem_len(&cfg_d)];
        let mut d = Sarsa::new(cfg_d, &mut mem_d, 8).unwrap();
        assert_eq!(d.load(&bytes), Ok(()));
        assert_eq!(d.weights(), agent.weights());
    }

    #[test]
    fn save_refuses_small_buffers() {
        let cfg = rbf();
        let mut mem = vec![0.0; Sarsa::mem_len(&cfg)];
        let agent = Sarsa::new(cfg, &mut mem, 1).unwrap();
        let mut out = vec![0u8; agent.saved_len().unwrap() - 1];
        assert!(matches!(
            agent.save(&mut out),
            Err(Error::BufferSize { .. })
        ));
        assert!(out.iter().all(|&b| b == 0));
    }
}
