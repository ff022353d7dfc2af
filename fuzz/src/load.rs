//! The `load` target: saved bytes into every load entry point.
//!
//! The first byte chooses a repair: bit 0 recomputes the CRC (so that the
//! fuzzer gets past it into the section parsers), bit 1 first sets the
//! stored total length to the input's. The rest are the saved bytes, which
//! go to `persist::inspect`, `rlc_saved_inspect`, `persist::load_policy`,
//! `rlc_mlp_load`, `rlc_agent_load` and `rlc_agent_load` (the objects built
//! from the configs the seed corpus was saved with, `seeds.rs`), and
//! the checks:
//!
//! - `inspect` and `rlc_saved_inspect` agree (the replay's capacity,
//!   length and priorities included); an object `inspect` accepts
//!   is at most the input's length;
//! - what `inspect` accepts as a network loads with `load_policy` into the
//!   shape it reports, and through `rlc_mlp_init` + `rlc_mlp_load` from the
//!   `rlc_saved_info` it reports; a SARSA checkpoint loads into an agent
//!   of the features it reports;
//! - a refused load leaves the destination bit-identical; an accepted one
//!   leaves only finite values that save and inspect again.

use core::ffi::c_void;
use core::ptr;

use rlcore::agents::sarsa::{Sarsa, SarsaConfig, Traces};
use rlcore::ffi::*;
use rlcore::persist::{self, SavedKind};

use crate::saved;
use crate::seeds;

/// Object memory, 8-aligned.
fn memory(bytes: usize) -> Vec<u64> {
    vec![0u64; bytes.div_ceil(8)]
}

/// Runs one input.
pub fn run(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let mut bytes = rest.to_vec();
    if mode & 2 != 0 && bytes.len() >= persist::HEADER_LEN {
        let len = u32::try_from(bytes.len()).unwrap_or(u32::MAX);
        bytes[16..20].copy_from_slice(&len.to_le_bytes());
    }
    if mode & 1 != 0 {
        saved::fix_crc(&mut bytes);
    }
    inspect(&bytes);
    into_mlp(&bytes);
    into_dqn(&bytes);
    into_sarsa(&bytes);
}

fn inspect(bytes: &[u8]) {
    let rust = persist::inspect(bytes);
    let mut info = core::mem::MaybeUninit::<rlc_saved_info>::uninit();
    // Safety: live buffers.
    let c = unsafe { rlc_saved_inspect(bytes.as_ptr(), bytes.len(), info.as_mut_ptr()) };
    let Ok(found) = rust else {
        assert_ne!(c, rlc_status::RLC_OK, "C accepts what Rust refuses");
        return;
    };
    assert_eq!(c, rlc_status::RLC_OK, "C refuses what Rust accepts");
    // Safety: written on success.
    let info = unsafe { info.assume_init() };
    assert!(found.len <= bytes.len() && found.len == info.size);
    assert_eq!(info.kind, found.kind as u32);
    let replay = found.replay.map_or((0, 0, 0), |r| {
        assert!(r.len <= r.capacity && r.capacity > 0);
        (r.capacity, r.len, u32::from(r.prioritized))
    });
    assert_eq!(
        (info.replay_capacity, info.replay_len, info.prioritized),
        replay
    );
    assert_eq!(
        found.replay.is_some(),
        !matches!(
            found.kind,
            SavedKind::Policy | SavedKind::SarsaCheckpoint | SavedKind::PpoCheckpoint
        )
    );
    match found.kind {
        // DDPG, TD3, SAC and PPO checkpoints hold their actor as the policy
        // section: they load as policies too.
        SavedKind::Policy
        | SavedKind::DqnCheckpoint
        | SavedKind::DdpgCheckpoint
        | SavedKind::Td3Checkpoint
        | SavedKind::SacCheckpoint
        | SavedKind::PpoCheckpoint => {
            let count = found.shape.param_count();
            let mut params = vec![f32::NAN; count];
            persist::load_policy(bytes, &found.shape, &mut params)
                .expect("inspected bytes load as the shape they report");
            assert!(params.iter().all(|p| p.is_finite()));
            let (mut size, mut align) = (0, 0);
            // Safety: live locals and buffers.
            unsafe {
                assert_eq!(
                    rlc_mlp_mem_size(&info.network, &mut size, &mut align),
                    rlc_status::RLC_OK
                );
                let mut mem = memory(size);
                let mut mlp = ptr::null_mut();
                assert_eq!(
                    rlc_mlp_init(&info.network, 0, mem.as_mut_ptr().cast(), size, &mut mlp),
                    rlc_status::RLC_OK
                );
                assert_eq!(
                    rlc_mlp_load(mlp, bytes.as_ptr(), bytes.len()),
                    rlc_status::RLC_OK
                );
                let mut loaded = vec![0.0f32; count];
                assert_eq!(
                    rlc_mlp_params(mlp, loaded.as_mut_ptr(), count),
                    rlc_status::RLC_OK
                );
                assert!(loaded
                    .iter()
                    .zip(&params)
                    .all(|(a, b)| a.to_bits() == b.to_bits()));
            }
        }
        SavedKind::SarsaCheckpoint => {
            let shape = found
                .sarsa
                .expect("a SARSA checkpoint describes its features");
            let cfg = SarsaConfig {
                features: shape.features,
                actions: shape.actions,
                lambda: if shape.traces { 0.5 } else { 0.0 },
                traces: Traces::Accumulating,
                ..SarsaConfig::default()
            };
            let mut mem = vec![0.0f32; Sarsa::mem_len(&cfg)];
            let mut agent = Sarsa::new(cfg, &mut mem, 0).expect("the features it reports");
            agent
                .load(bytes)
                .expect("inspected bytes load into the features they report");
        }
    }
}

/// A refused load changes nothing; an accepted one leaves finite weights.
fn into_mlp(bytes: &[u8]) {
    let config = seeds::mlp_config();
    let (mut size, mut align) = (0, 0);
    // Safety: live locals and buffers throughout.
    unsafe {
        assert_eq!(
            rlc_mlp_mem_size(&config, &mut size, &mut align),
            rlc_status::RLC_OK
        );
        let mut mem = memory(size);
        let mut mlp = ptr::null_mut();
        assert_eq!(
            rlc_mlp_init(&config, 3, mem.as_mut_ptr().cast(), size, &mut mlp),
            rlc_status::RLC_OK
        );
        let mut count = 0;
        assert_eq!(rlc_mlp_param_count(mlp, &mut count), rlc_status::RLC_OK);
        let params = |mlp| {
            let mut p = vec![0.0f32; count];
            assert_eq!(
                rlc_mlp_params(mlp, p.as_mut_ptr(), count),
                rlc_status::RLC_OK
            );
            p.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        };
        let before = params(mlp);
        let s = rlc_mlp_load(mlp, bytes.as_ptr(), bytes.len());
        if s == rlc_status::RLC_OK {
            assert!(params(mlp).iter().all(|&b| f32::from_bits(b).is_finite()));
        } else {
            assert_eq!(params(mlp), before, "a refused load changed the network");
        }
    }
}

fn dqn_checkpoint(agent: *mut rlc_agent) -> Vec<u8> {
    let mut size = 0;
    // Safety: the live agent; live buffers.
    unsafe {
        assert_eq!(rlc_agent_saved_size(agent, &mut size), rlc_status::RLC_OK);
        let mut out = vec![0u8; size];
        let mut written = 0;
        assert_eq!(
            rlc_agent_save(agent, out.as_mut_ptr(), size, &mut written),
            rlc_status::RLC_OK
        );
        out
    }
}

fn into_dqn(bytes: &[u8]) {
    let config = seeds::dqn_config();
    let (mut size, mut align) = (0, 0);
    // Safety: live locals and buffers throughout.
    unsafe {
        assert_eq!(
            rlc_dqn_mem_size(&config, &mut size, &mut align),
            rlc_status::RLC_OK
        );
        let mut mem = memory(size);
        let mut agent = ptr::null_mut();
        assert_eq!(
            rlc_dqn_init(
                &config,
                5,
                mem.as_mut_ptr().cast::<c_void>(),
                size,
                &mut agent
            ),
            rlc_status::RLC_OK
        );
        let before = dqn_checkpoint(agent);
        let s = rlc_agent_load(agent, bytes.as_ptr(), bytes.len());
        let after = dqn_checkpoint(agent);
        if s == rlc_status::RLC_OK {
            saved::assert_valid(&after, RLC_SAVED_DQN_CHECKPOINT);
        } else {
            assert!(after == before, "a refused load changed the agent");
        }
    }
}

fn sarsa_checkpoint(agent: *mut rlc_agent) -> Vec<u8> {
    let mut size = 0;
    // Safety: the live agent; live buffers.
    unsafe {
        assert_eq!(rlc_agent_saved_size(agent, &mut size), rlc_status::RLC_OK);
        let mut out = vec![0u8; size];
        let mut written = 0;
        assert_eq!(
            rlc_agent_save(agent, out.as_mut_ptr(), size, &mut written),
            rlc_status::RLC_OK
        );
        out
    }
}

fn into_sarsa(bytes: &[u8]) {
    for config in seeds::sarsa_configs() {
        let (mut size, mut align) = (0, 0);
        // Safety: live locals and buffers throughout.
        unsafe {
            assert_eq!(
                rlc_sarsa_mem_size(&config, &mut size, &mut align),
                rlc_status::RLC_OK
            );
            let mut mem = memory(size);
            let mut agent = ptr::null_mut();
            assert_eq!(
                rlc_sarsa_init(
                    &config,
                    5,
                    mem.as_mut_ptr().cast::<c_void>(),
                    size,
                    &mut agent
                ),
                rlc_status::RLC_OK
            );
            let before = sarsa_checkpoint(agent);
            let s = rlc_agent_load(agent, bytes.as_ptr(), bytes.len());
            let after = sarsa_checkpoint(agent);
            if s == rlc_status::RLC_OK {
                saved::assert_valid(&after, RLC_SAVED_SARSA_CHECKPOINT);
            } else {
                assert!(after == before, "a refused load changed the agent");
            }
        }
    }
}
