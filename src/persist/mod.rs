//! Saved policies and agents: one versioned, CRC-protected, little-endian
//! byte format, the same on every target, so that bytes saved on a laptop
//! load on a Cortex-M4F and back.
//!
//! # Layout
//!
//! Every integer is an unsigned little-endian `u32` unless marked `u64`;
//! every float is an IEEE 754 `f32` stored as its little-endian bits (so a
//! round trip is bit-exact). All offsets are multiples of 4.
//!
//! | offset | bytes | field |
//! |---|---|---|
//! | 0 | 8 | magic `52 4C 43 53 41 56 45 1A` (`"RLCSAVE"`, then 0x1A) |
//! | 8 | 4 | format version, [`FORMAT_VERSION`] |
//! | 12 | 4 | kind: 1 policy, 2 DQN, 3 SARSA, 4 DDPG, 5 TD3, 6 SAC, 7 PPO checkpoint ([`SavedKind`]) |
//! | 16 | 4 | total length in bytes, this header and the CRC included |
//! | 20 | 4 | number of sections |
//! | 24 | … | sections, each: tag, payload length in bytes, payload |
//! | total − 4 | 4 | CRC-32 (IEEE, as zlib) of bytes `0 .. total − 4` |
//!
//! A checkpoint is the list of its agent's components, each saved as its
//! own section by code written once for every agent that has it: the
//! network sections in `policy.rs`; a target, an optimizer's state, the
//! counters and generator, the replay and the priorities in
//! `components.rs`. Each agent's file (`dqn.rs`, `actor_critic.rs`,
//! `ppo.rs`, `sarsa.rs`) lists its sections in order and adds what only it
//! has.
//!
//! The first section of every kind that holds a network is the **policy**
//! (tag 1), so that any saved network agent loads as an inference-only
//! network:
//!
//! | bytes | field |
//! |---|---|
//! | 4 | inputs |
//! | 4 | layers `L` (1 to [`MAX_LAYERS`](crate::nn::MAX_LAYERS)) |
//! | 20·L | per layer: units, activation code, init code, init limit (`f32`), dropout (`f32`) |
//! | 4 | parameter count `P` (must equal the shape's) |
//! | 4·P | parameters (`f32`), layer after layer: `W` row-major (`inputs × units`), then `b` |
//!
//! A DQN checkpoint ([`Dqn::save`](crate::agents::dqn::Dqn::save)) adds, in
//! this order: the target network (tag 2: `P`, then `P` floats); the
//! optimizer (tag 3: kind 0 SGD / 1 Adam, its step count, state length `S`,
//! `S` floats); the counters (tag 4: steps, episodes, updates as `u64`,
//! pending updates, replay capacity, then the generator's 21 state bytes
//! padded with zeros to 24); the replay (tag 5: capacity, observation
//! length, action length, transitions held `n`, next slot, then the first
//! `n` slots of each column: observations, next observations, actions,
//! rewards, flags). An agent with prioritised replay adds a sixth section
//! (the header then counts 6), the priorities (tag 12: replay capacity,
//! transitions held `n`, the largest priority so far (`f32`), then the
//! priorities of the first `n` slots, each in
//! `[f32::MIN_POSITIVE, that maximum]`); the sum tree's inner nodes are
//! not saved but recomputed from them on load, which gives the same bits.
//! A library without prioritised replay refuses such a checkpoint (as
//! `Corrupt`: its section count); one of an agent without it is byte for
//! byte what such a library saves.
//!
//! A SARSA checkpoint ([`Sarsa::save`](crate::agents::sarsa::Sarsa::save))
//! holds no network; its four sections are: the features (tag 6: feature
//! kind 0 RBF / 1 tiles, actions, observation dimensions `d`, the box's
//! `d` low and `d` high bounds (`f32`), three words — RBF: centres per
//! dimension, the variance's `f32` bits, 0; tiles: tilings, tiles per
//! dimension, hash table size or 0 for direct indexing — and the feature
//! count `F`); the weights (tag 7: `W = F·actions`, then `W` floats, action
//! by action); the traces (tag 8: `T`, 0 when λ = 0 else `W`, then `T`
//! floats); the state (tag 9: steps, episodes, updates as `u64`; 1 if an
//! A′ is pending for the next observation, else 0; that action; the
//! pending observation's `d` `f32` bit patterns; the generator's 21 state
//! bytes padded with zeros to 24).
//!
//! A DDPG, TD3 or SAC checkpoint ([`Ddpg::save`](crate::agents::ddpg::Ddpg::save),
//! [`Td3::save`](crate::agents::td3::Td3::save),
//! [`Sac::save`](crate::agents::sac::Sac::save)) holds, in this order: the
//! actor as the policy section; its target (tag 2; DDPG and TD3 only) and
//! its optimizer (tag 3); then for each critic (one for DDPG, two for TD3
//! and SAC) the critic section (tag 10: form 0 concatenated / 1 branched,
//! the state dimension, the parts' descriptors as in the policy section —
//! the trunk, or the state branch, the action branch and the trunk — the
//! parameter count `C` and `C` floats), its target (tag 2) and its
//! optimizer (tag 3); the state (tag 11: steps, episodes, updates as
//! `u64`, pending updates, replay capacity, the generator's 24 bytes; then
//! for DDPG and TD3 the action dimension `d` and the `d` floats of the
//! Ornstein–Uhlenbeck noise state, for SAC the step count of `ln α`'s
//! optimizer, `ln α` and that optimizer's 2 state floats); the replay (tag
//! 5, as DQN's, with `d` floats per action, stored in `[−1, 1]`). That is 8
//! sections for DDPG, 11 for TD3, 10 for SAC.
//!
//! A PPO checkpoint ([`Ppo::save`](crate::agents::ppo::Ppo::save)) holds
//! five sections: the actor as the policy section, the critic, the
//! optimizer, the state and the rollout (their layout is in
//! `src/persist/ppo.rs`).
//!
//! # Checks on load
//!
//! In this order, so each fault gets its own error: fewer bytes than a
//! header, or than the header's total length: [`Error::Corrupt`]
//! ("truncated"); another magic: `Corrupt`; another format version:
//! [`Error::Version`] (checked before the CRC, whose place a future version
//! may change); a CRC mismatch: `Corrupt`; a section out of place or of the
//! wrong length, an invalid shape, NaN or infinite values: `Corrupt` or
//! [`Error::NonFinite`]; a kind other than the one asked for:
//! [`Error::WrongKind`]; an architecture other than the destination's:
//! [`Error::ShapeMismatch`]. Nothing is written to the destination unless
//! every check passed. Bytes after the total length are ignored, so a flash
//! region larger than the saved object can be passed whole.

// Saved bytes come from outside: no path that parses them may panic. Tests
// may (a failed assertion is how a test fails).
#![cfg_attr(
    not(test),
    deny(
        clippy::indexing_slicing,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

mod actor_critic;
mod bytes;
pub mod c_source;
mod components;
mod crc32;
mod dqn;
mod policy;
mod ppo;
mod sarsa;

pub use crc32::crc32;
pub use policy::{load_policy, policy_saved_len, save_policy};
pub use sarsa::SarsaShape;

use crate::nn::MlpShape;
use crate::{Error, Rng, RNG_STATE_BYTES};
use bytes::{Reader, Writer};

/// The first eight bytes of every saved object.
pub const MAGIC: [u8; 8] = *b"RLCSAVE\x1a";

/// The format version this library writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// Bytes of the fixed header.
pub const HEADER_LEN: usize = 24;

/// Bytes before each section's payload (tag and length).
const SECTION_HEADER_LEN: usize = 8;

/// Bytes of the trailing CRC.
const CRC_LEN: usize = 4;

/// What a saved object holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum SavedKind {
    /// A network's architecture and weights only.
    Policy = 1,
    /// A DQN agent's whole training state (networks, optimizer, counters,
    /// generator, replay), for bit-exact resumption.
    DqnCheckpoint = 2,
    /// A SARSA agent's whole training state (features, weights, traces,
    /// counters, pending action, generator), for bit-exact resumption.
    SarsaCheckpoint = 3,
    /// A DDPG agent's whole training state (actor, critic, targets,
    /// optimizers, counters, generator, noise, replay).
    DdpgCheckpoint = 4,
    /// A TD3 agent's whole training state (as DDPG's, with two critics).
    Td3Checkpoint = 5,
    /// A SAC agent's whole training state (policy, two critics and their
    /// targets, optimizers, `ln α`, counters, generator, replay).
    SacCheckpoint = 6,
    /// A PPO agent's whole training state (actor, critic, optimizer, log
    /// standard deviations, observation statistics, counters, generator,
    /// rollout).
    PpoCheckpoint = 7,
}

impl SavedKind {
    /// The kind with the given code.
    pub const fn from_code(code: u32) -> Option<Self> {
        match code {
            1 => Some(SavedKind::Policy),
            2 => Some(SavedKind::DqnCheckpoint),
            3 => Some(SavedKind::SarsaCheckpoint),
            4 => Some(SavedKind::DdpgCheckpoint),
            5 => Some(SavedKind::Td3Checkpoint),
            6 => Some(SavedKind::SacCheckpoint),
            7 => Some(SavedKind::PpoCheckpoint),
            _ => None,
        }
    }
}

/// Section tags.
mod tag {
    pub(super) const POLICY: u32 = 1;
    pub(super) const TARGET: u32 = 2;
    pub(super) const OPTIMIZER: u32 = 3;
    pub(super) const DQN_STATE: u32 = 4;
    pub(super) const REPLAY: u32 = 5;
    pub(super) const FEATURES: u32 = 6;
    pub(super) const WEIGHTS: u32 = 7;
    pub(super) const TRACES: u32 = 8;
    pub(super) const SARSA_STATE: u32 = 9;
    pub(super) const CRITIC: u32 = 10;
    pub(super) const AC_STATE: u32 = 11;
    pub(super) const PRIORITIES: u32 = 12;
    pub(super) const VALUE: u32 = 13;
    pub(super) const PPO_STATE: u32 = 14;
    pub(super) const ROLLOUT: u32 = 15;
}

/// What [`inspect`] finds in saved bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SavedInfo {
    /// What the bytes hold.
    pub kind: SavedKind,
    /// The format version.
    pub version: u32,
    /// Bytes the object occupies (the input may be longer).
    pub len: usize,
    /// The policy's architecture, for the kinds that hold a network; an
    /// empty shape (no inputs, no layers) for a SARSA checkpoint.
    pub shape: MlpShape,
    /// A SARSA checkpoint's features and sizes; `None` for the other kinds.
    pub sarsa: Option<SarsaShape>,
    /// A DQN, DDPG, TD3 or SAC checkpoint's replay; `None` for a policy
    /// and a SARSA checkpoint.
    pub replay: Option<SavedReplay>,
}

/// The replay memory a checkpoint holds: an agent that loads it needs the
/// same capacity and, for DQN, prioritised replay if and only if the
/// checkpoint has priorities.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SavedReplay {
    /// Slots (the configuration's `replay_capacity`).
    pub capacity: usize,
    /// Transitions held, at most `capacity`.
    pub len: usize,
    /// Whether the checkpoint holds priorities (DQN with prioritised
    /// replay).
    pub prioritized: bool,
}

/// Checks saved bytes completely (header, length, CRC, every section) and
/// describes them, so that a caller can size and initialise the object to
/// load them into.
///
/// ```
/// use rlcore::nn::{Activation::*, MlpRef, MlpShape};
/// use rlcore::persist::{inspect, policy_saved_len, save_policy, SavedKind};
/// const SHAPE: MlpShape = MlpShape::new(2).dense(3, Relu).dense(2, Linear);
/// let params = [0.5f32; SHAPE.param_count()];
/// let mut bytes = [0u8; 256];
/// let len = save_policy(MlpRef::new(&SHAPE, &params)?, &mut bytes)?;
/// assert_eq!(len, policy_saved_len(&SHAPE));
/// let info = inspect(&bytes[..len])?;
/// assert_eq!((info.kind, info.len, info.shape), (SavedKind::Policy, len, SHAPE));
/// bytes[40] ^= 1; // one flipped bit
/// assert!(inspect(&bytes[..len]).is_err());
/// # Ok::<(), rlcore::Error>(())
/// ```
pub fn inspect(bytes: &[u8]) -> Result<SavedInfo, Error> {
    let mut saved = open(bytes)?;
    let (shape, sarsa, replay) = match saved.kind {
        SavedKind::Policy => (policy::read_section(&mut saved.body)?.shape, None, None),
        SavedKind::DqnCheckpoint => {
            let policy = policy::read_section(&mut saved.body)?;
            let c = dqn::Checkpoint::parse(&mut saved.body, &policy.shape, saved.sections)?;
            (policy.shape, None, Some(c.replay()))
        }
        SavedKind::SarsaCheckpoint => {
            let c = sarsa::Checkpoint::parse(&mut saved.body)?;
            (MlpShape::new(0), Some(c.shape), None)
        }
        kind
        @ (SavedKind::DdpgCheckpoint | SavedKind::Td3Checkpoint | SavedKind::SacCheckpoint) => {
            let policy = policy::read_section(&mut saved.body)?;
            let c = actor_critic::Checkpoint::parse(&mut saved.body, kind, &policy)?;
            (policy.shape, None, Some(c.replay()))
        }
        SavedKind::PpoCheckpoint => {
            let policy = policy::read_section(&mut saved.body)?;
            ppo::Checkpoint::parse(&mut saved.body, saved.sections)?;
            (policy.shape, None, None)
        }
    };
    saved.body.finish("bytes after the last section")?;
    Ok(SavedInfo {
        kind: saved.kind,
        version: FORMAT_VERSION,
        len: saved.len,
        shape,
        sarsa,
        replay,
    })
}

/// Saved bytes whose header and CRC were checked.
struct Opened<'a> {
    kind: SavedKind,
    len: usize,
    /// The header's section count (checked against the kind).
    sections: u32,
    /// The sections.
    body: Reader<'a>,
}

/// Checks the header, the length and the CRC (see the module documentation
/// for the order) and returns the sections.
fn open(bytes: &[u8]) -> Result<Opened<'_>, Error> {
    let mut header = Reader::new(bytes);
    if bytes.len() < HEADER_LEN + CRC_LEN {
        return Err(Error::Corrupt("truncated"));
    }
    if header.take(MAGIC.len())? != MAGIC {
        return Err(Error::Corrupt("not rlcore saved bytes (magic)"));
    }
    if header.u32()? != FORMAT_VERSION {
        return Err(Error::Version);
    }
    let kind_code = header.u32()?;
    let len = header.size()?;
    let sections = header.u32()?;
    if len > bytes.len() {
        return Err(Error::Corrupt("truncated"));
    }
    if len < HEADER_LEN + CRC_LEN || len % 4 != 0 {
        return Err(Error::Corrupt("bad total length"));
    }
    let body_end = len - CRC_LEN;
    let covered = bytes.get(..body_end).ok_or(Error::Corrupt("truncated"))?;
    let stored = Reader::new(bytes.get(body_end..len).unwrap_or(&[])).u32()?;
    if crc32(covered) != stored {
        return Err(Error::Corrupt("checksum mismatch"));
    }
    let kind = SavedKind::from_code(kind_code).ok_or(Error::Corrupt("unknown kind"))?;
    let sections_fit = match kind {
        SavedKind::Policy => sections == 1,
        // Without and with prioritised replay's priorities.
        SavedKind::DqnCheckpoint => sections == dqn::SECTIONS || sections == dqn::SECTIONS + 1,
        SavedKind::SarsaCheckpoint => sections == sarsa::SECTIONS,
        SavedKind::DdpgCheckpoint | SavedKind::Td3Checkpoint | SavedKind::SacCheckpoint => {
            sections == actor_critic::sections(kind)
        }
        // With and without the critic's section (`shared`).
        SavedKind::PpoCheckpoint => sections == ppo::SECTIONS || sections == ppo::SECTIONS - 1,
    };
    if !sections_fit {
        return Err(Error::Corrupt("section count"));
    }
    let body = covered.get(HEADER_LEN..).unwrap_or(&[]);
    Ok(Opened {
        kind,
        len,
        sections,
        body: Reader::new(body),
    })
}

/// The payload of the next section, which must carry `expected` as its tag.
fn section<'a>(body: &mut Reader<'a>, expected: u32) -> Result<Reader<'a>, Error> {
    if body.u32()? != expected {
        return Err(Error::Corrupt("unexpected section"));
    }
    let len = body.size()?;
    if len % 4 != 0 || len > body.remaining() {
        return Err(Error::Corrupt("section length"));
    }
    Ok(Reader::new(body.take(len)?))
}

/// Bytes of an object made of sections with these payload lengths.
fn container_len(payloads: &[usize]) -> Option<usize> {
    let mut total = HEADER_LEN + CRC_LEN;
    for &payload in payloads {
        total = total
            .checked_add(SECTION_HEADER_LEN)?
            .checked_add(payload)?;
    }
    // The header stores the length in 32 bits.
    u32::try_from(total).ok()?;
    Some(total)
}

/// Writes the header of an object of `total` bytes with `sections`
/// sections.
fn write_header(
    w: &mut Writer<'_>,
    kind: SavedKind,
    total: usize,
    sections: u32,
) -> Result<(), Error> {
    w.bytes(&MAGIC)?;
    w.u32(FORMAT_VERSION)?;
    w.u32(kind as u32)?;
    w.size(total)?;
    w.u32(sections)
}

fn write_section_header(w: &mut Writer<'_>, tag: u32, payload: usize) -> Result<(), Error> {
    w.u32(tag)?;
    w.size(payload)
}

/// Appends the CRC of everything written; returns the total length.
fn write_crc(w: &mut Writer<'_>) -> Result<usize, Error> {
    let crc = crc32(w.written());
    w.u32(crc)?;
    Ok(w.position())
}

/// The generator's state padded to a multiple of 4.
const RNG_STATE_PADDED: usize = RNG_STATE_BYTES.div_ceil(4) * 4;

/// Writes the generator's state, zero-padded to [`RNG_STATE_PADDED`].
fn write_rng(w: &mut Writer<'_>, rng: &Rng) -> Result<(), Error> {
    w.bytes(&rng.state())?;
    w.bytes(&[0u8; RNG_STATE_PADDED - RNG_STATE_BYTES])
}

/// Reads a generator written by [`write_rng`], refusing a state the
/// generator cannot have and non-zero padding.
fn read_rng(r: &mut Reader<'_>) -> Result<Rng, Error> {
    let mut state = [0u8; RNG_STATE_BYTES];
    state.copy_from_slice(r.take(RNG_STATE_BYTES)?);
    let rng = Rng::from_state(&state).ok_or(Error::Corrupt("generator state"))?;
    if r.take(RNG_STATE_PADDED - RNG_STATE_BYTES)?
        .iter()
        .any(|&b| b != 0)
    {
        return Err(Error::Corrupt("padding"));
    }
    Ok(rng)
}

/// `Err(BufferSize)` unless `out` can hold `needed` bytes.
fn check_room(out: &[u8], needed: usize) -> Result<(), Error> {
    crate::error::check_min_len("output bytes", needed, out.len())
}
