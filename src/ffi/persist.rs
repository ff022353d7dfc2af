//! Saved bytes without an object: what they hold, so that a program can
//! size and initialise the object to load them into.

use super::args::{array, Out};
use super::config::rlc_mlp_config;
use super::{rlc_status, status_of};
use crate::persist::{self, SavedKind};

/// Saved bytes hold a policy (a network alone).
pub const RLC_SAVED_POLICY: u32 = 1;
/// Saved bytes hold a DQN checkpoint.
pub const RLC_SAVED_DQN_CHECKPOINT: u32 = 2;
/// Saved bytes hold a SARSA checkpoint (no network).
pub const RLC_SAVED_SARSA_CHECKPOINT: u32 = 3;
/// Saved bytes hold a DDPG checkpoint.
pub const RLC_SAVED_DDPG_CHECKPOINT: u32 = 4;
/// Saved bytes hold a TD3 checkpoint.
pub const RLC_SAVED_TD3_CHECKPOINT: u32 = 5;
/// Saved bytes hold a SAC checkpoint.
pub const RLC_SAVED_SAC_CHECKPOINT: u32 = 6;
/// Saved bytes hold a PPO checkpoint (the Rust core's `Ppo::save`; the C
/// API has no PPO object yet: its policy section loads with
/// [`rlc_mlp_load`](super::mlp::rlc_mlp_load)).
pub const RLC_SAVED_PPO_CHECKPOINT: u32 = 7;
const _: () = assert!(
    RLC_SAVED_POLICY == SavedKind::Policy as u32
        && RLC_SAVED_DQN_CHECKPOINT == SavedKind::DqnCheckpoint as u32
        && RLC_SAVED_SARSA_CHECKPOINT == SavedKind::SarsaCheckpoint as u32
        && RLC_SAVED_DDPG_CHECKPOINT == SavedKind::DdpgCheckpoint as u32
        && RLC_SAVED_TD3_CHECKPOINT == SavedKind::Td3Checkpoint as u32
        && RLC_SAVED_SAC_CHECKPOINT == SavedKind::SacCheckpoint as u32
        && RLC_SAVED_PPO_CHECKPOINT == SavedKind::PpoCheckpoint as u32
);

/// What saved bytes hold.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_saved_info {
    /// `RLC_SAVED_POLICY`, `RLC_SAVED_DQN_CHECKPOINT`,
    /// `RLC_SAVED_SARSA_CHECKPOINT`, `RLC_SAVED_DDPG_CHECKPOINT`,
    /// `RLC_SAVED_TD3_CHECKPOINT`, `RLC_SAVED_SAC_CHECKPOINT` or
    /// `RLC_SAVED_PPO_CHECKPOINT`.
    pub kind: u32,
    /// The format version (`RLC_SAVE_FORMAT_VERSION`).
    pub version: u32,
    /// Bytes the saved object occupies.
    pub size: usize,
    /// The policy's architecture (for DDPG, TD3 and SAC checkpoints the
    /// actor's), for the kinds that hold a network: pass
    /// it to `rlc_mlp_mem_size` and `rlc_mlp_init`, then `rlc_mlp_load`. A
    /// SARSA checkpoint holds none: `inputs` and `layer_count` are 0 (load
    /// it with `rlc_agent_load` into an agent of its configuration).
    pub network: rlc_mlp_config,
    /// A DQN, DDPG, TD3 or SAC checkpoint's replay capacity: the agent that
    /// loads it needs the same `replay_capacity`. 0 for a policy and a SARSA
    /// checkpoint.
    pub replay_capacity: usize,
    /// Transitions the checkpoint's replay holds, at most
    /// `replay_capacity`.
    pub replay_len: usize,
    /// 1 if the checkpoint holds priorities (a DQN agent with
    /// `prioritized` = 1 loads it; an agent without, not), else 0.
    pub prioritized: u32,
}

/// Checks saved bytes completely (header, version, CRC, every section) and
/// writes what they hold to `*out_info`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `bytes_len` above `PTRDIFF_MAX`
/// (`RLC_ERR_LENGTH`); bytes that are truncated, damaged or malformed
/// (`RLC_ERR_CORRUPT`), of another format version (`RLC_ERR_VERSION`) or
/// that hold a NaN or infinity (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `bytes` must be NULL or `bytes_len` readable bytes; `out_info` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_saved_inspect(
    bytes: *const u8,
    bytes_len: usize,
    out_info: *mut rlc_saved_info,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (bytes, out) = unsafe { (array(bytes, bytes_len)?, Out::new(out_info)?) };
        let info = persist::inspect(bytes)?;
        let (replay_capacity, replay_len, prioritized) = info
            .replay
            .map_or((0, 0, 0), |r| (r.capacity, r.len, u32::from(r.prioritized)));
        out.write(rlc_saved_info {
            kind: info.kind as u32,
            version: info.version,
            size: info.len,
            network: rlc_mlp_config::from_shape(&info.shape),
            replay_capacity,
            replay_len,
            prioritized,
        });
        Ok(())
    })())
}
