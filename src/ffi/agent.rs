//! `rlc_agent`: every agent behind one handle and one set of verbs.
//!
//! Each kind has four entry points of its own, the ones that name its
//! configuration type: `rlc_<kind>_config_default`, `_mem_size`, `_init`
//! and `_config_of`. Its `_init` returns an `rlc_agent *` and installs,
//! in the object's header, the kind's table of verbs (a Rust trait
//! object: [`CAgent`]). Everything else an agent does is one function
//! here, written once over the core's agent traits
//! (`crate::agents::contract`), that calls through that table:
//! `rlc_agent_act_discrete`, `rlc_agent_observe_continuous`,
//! `rlc_agent_train_when_due`, `rlc_agent_save`, ...
//!
//! Why a table rather than a `switch` over kinds: a program links only
//! the kinds it initialises (the table is reached from `_init` alone), so
//! a firmware image with one DQN carries no SAC. The price is that it
//! links every verb of the kinds it uses; checkpoints are the one large
//! verb (about 13 KB of Cortex-M4 flash for DQN), so they sit behind the
//! crate feature `c-checkpoints` (on by default; the firmware builds
//! without it, and its `rlc_agent_save` then answers
//! `RLC_ERR_UNSUPPORTED`).
//!
//! A verb the kind does not have (a discrete action from a continuous
//! agent, Q-values from an actor-critic, a policy from the random agent)
//! is refused with `RLC_ERR_UNSUPPORTED` and changes nothing.

use core::ffi::c_void;
use core::ptr::NonNull;

use super::args::{array, array_mut, flag, read, Out};
use super::config::rlc_counters;
use super::object::{self, Header, Object, RLC_MEM_ALIGN};
use super::{rlc_status, status_of};
use crate::agents::ddpg::Ddpg;
use crate::agents::dqn::Dqn;
use crate::agents::ppo::Ppo;
use crate::agents::random::{ContinuousRandom, DiscreteRandom};
use crate::agents::sac::Sac;
use crate::agents::sarsa::Sarsa;
use crate::agents::td3::Td3;
use crate::agents::{ActionSpace, Agent, Checkpoint, ContinuousAgent, DiscreteAgent};
use crate::agents::{Counters, Transition};
use crate::nn::{MlpRef, MlpShape};
use crate::{persist, Error};

/// An agent of any kind living in caller memory (opaque; a pointer to the
/// start of that memory), made by a kind's `_init` (`rlc_dqn_init`,
/// `rlc_ppo_init`, ...). Not thread-safe: one call at a time per agent;
/// distinct agents are independent.
///
/// # A kind's own entry points
/// Each kind (`dqn`, `sarsa`, `random_discrete`, `random_continuous`,
/// `ddpg`, `td3`, `sac`, `ppo`) has four entry points of its own, over its
/// `rlc_<kind>_config` (the random agents have no `_config_of`). Their
/// docs say what is particular to the kind; what they share is here:
///
/// - `rlc_<kind>_config_default` fills `*out_config` with the kind's
///   defaults.
/// - `rlc_<kind>_mem_size` validates `config` and writes the bytes
///   (`*out_size`) and alignment (`*out_align`, always `RLC_MEM_ALIGN`) of
///   the memory an agent of it needs.
/// - `rlc_<kind>_init` makes an agent of `config` in `mem`: `mem_len`
///   bytes, at least what `_mem_size` said, aligned to `RLC_MEM_ALIGN`.
///   Every random draw, at init and later, comes from a generator seeded
///   by `seed`. It writes the handle (`mem` itself) to `*out_agent`. The
///   caller owns `mem`: it must stay valid and unmoved, and be used for
///   nothing else, while the agent is in use (a `static` array works).
///   After init no call allocates. On failure `*out_agent` is untouched
///   and `mem` holds no agent (calls on it are refused with
///   `RLC_ERR_NOT_INITIALIZED`).
/// - `rlc_<kind>_config_of` writes the agent's configuration to
///   `*out_config`.
///
/// Each lists the statuses it can return; for these entry points they
/// mean:
///
/// - `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`: a NULL or misaligned pointer.
/// - `RLC_ERR_UNKNOWN_CODE`: a config field holding no known code.
/// - `RLC_ERR_INVALID_SHAPE`: a network that cannot be built.
/// - `RLC_ERR_INVALID_CONFIG`: a value out of its domain, a flag other
///   than 0 or 1, networks that do not fit the agent, or a memory larger
///   than the address space.
/// - `RLC_ERR_BUFFER_TOO_SMALL`: `mem_len` below what `_mem_size` says.
/// - `RLC_ERR_NOT_INITIALIZED`, `RLC_ERR_MOVED` (`_config_of`): a handle
///   that is not an initialised agent of that kind, or whose memory was
///   moved.
///
/// `_init` refuses a config as `_mem_size` does. Nothing changes on a
/// refusal (but a refused `_init` leaves no agent in `mem`).
///
/// Safety, for every kind's entry points: each pointer must be NULL or
/// valid, `config` for reading, the outputs for writing, `mem` for reads
/// and writes of `mem_len` bytes; `agent` NULL, a handle from the kind's
/// `_init`, or any memory of at least 8 readable bytes (which is then
/// refused).
// Not `#[repr(C)]`: cbindgen then declares it as an incomplete type.
pub struct rlc_agent {
    _private: [u8; 0],
}

/// [`rlc_agent_kind`]: a DQN agent (`rlc_dqn_init`).
pub const RLC_AGENT_DQN: u32 = 1;
/// [`rlc_agent_kind`]: a SARSA agent (`rlc_sarsa_init`).
pub const RLC_AGENT_SARSA: u32 = 2;
/// [`rlc_agent_kind`]: the random agent over discrete actions.
pub const RLC_AGENT_RANDOM_DISCRETE: u32 = 3;
/// [`rlc_agent_kind`]: the random agent over a box of actions.
pub const RLC_AGENT_RANDOM_CONTINUOUS: u32 = 4;
/// [`rlc_agent_kind`]: a DDPG agent (`rlc_ddpg_init`).
pub const RLC_AGENT_DDPG: u32 = 5;
/// [`rlc_agent_kind`]: a TD3 agent (`rlc_td3_init`).
pub const RLC_AGENT_TD3: u32 = 6;
/// [`rlc_agent_kind`]: a SAC agent (`rlc_sac_init`).
pub const RLC_AGENT_SAC: u32 = 7;
/// [`rlc_agent_kind`]: a PPO agent (`rlc_ppo_init`).
pub const RLC_AGENT_PPO: u32 = 8;

// No two kinds share a code.
const _: () = assert!(object::distinct(&[
    RLC_AGENT_DQN as u64,
    RLC_AGENT_SARSA as u64,
    RLC_AGENT_RANDOM_DISCRETE as u64,
    RLC_AGENT_RANDOM_CONTINUOUS as u64,
    RLC_AGENT_DDPG as u64,
    RLC_AGENT_TD3 as u64,
    RLC_AGENT_SAC as u64,
    RLC_AGENT_PPO as u64,
]));

/// [`rlc_agent_spaces`]: actions are indices `0..n` (the `_discrete`
/// verbs).
pub const RLC_ACTIONS_DISCRETE: u32 = 0;
/// [`rlc_agent_spaces`]: actions are vectors of `n` floats in a box (the
/// `_continuous` verbs).
pub const RLC_ACTIONS_CONTINUOUS: u32 = 1;

const UNSUPPORTED: rlc_status = rlc_status::RLC_ERR_UNSUPPORTED;

/// The verbs of an agent as the C API sees it: the core's traits, with
/// the action space decided at run time. Implemented for every kind by
/// `c_agent!` below, never by hand.
pub(crate) trait CAgent {
    /// The `RLC_AGENT_*` code.
    fn kind(&self) -> u32;
    /// Observation length and action space.
    fn spaces(&self) -> (usize, ActionSpace);
    fn act_discrete(&mut self, _greedy: bool, _obs: &[f32]) -> Result<u32, rlc_status> {
        Err(UNSUPPORTED)
    }
    fn act_continuous(
        &mut self,
        _greedy: bool,
        _obs: &[f32],
        _action: &mut [f32],
    ) -> Result<(), rlc_status> {
        Err(UNSUPPORTED)
    }
    fn observe_discrete(&mut self, _t: &Transition<'_, u32>) -> Result<(), rlc_status> {
        Err(UNSUPPORTED)
    }
    fn observe_continuous(&mut self, _t: &Transition<'_, &[f32]>) -> Result<(), rlc_status> {
        Err(UNSUPPORTED)
    }
    fn q_values(&mut self, _obs: &[f32], _q: &mut [f32]) -> Result<(), rlc_status> {
        Err(UNSUPPORTED)
    }
    fn epsilon(&self) -> Option<f32>;
    fn train_when_due(&mut self) -> Result<Option<f32>, Error>;
    fn end_episode(&mut self);
    fn counters(&self) -> Counters;
    /// The network `rlc_agent_save_policy` exports, if the kind has one.
    fn policy(&self) -> Option<(&MlpShape, &[f32])>;
    /// The checkpoint verbs, if the kind has them and the build keeps them.
    fn checkpoint(&mut self) -> Option<&mut dyn Checkpoint>;
}

/// Refuses a discrete verb on an agent over a box (PPO has both verbs and
/// one space, chosen by its configuration).
fn discrete(a: &dyn CAgent) -> Result<(), rlc_status> {
    match a.spaces().1 {
        ActionSpace::Discrete(_) => Ok(()),
        ActionSpace::Continuous(_) => Err(UNSUPPORTED),
    }
}

/// Refuses a continuous verb on an agent over discrete actions.
fn continuous(a: &dyn CAgent) -> Result<(), rlc_status> {
    match a.spaces().1 {
        ActionSpace::Continuous(_) => Ok(()),
        ActionSpace::Discrete(_) => Err(UNSUPPORTED),
    }
}

/// Implements [`CAgent`] for a kind from its trait implementations: its
/// `RLC_AGENT_*` code, whether it has checkpoints, and its action spaces.
macro_rules! c_agent {
    ($agent:ty, $kind:expr, checkpoint: $checkpoint:tt, $($space:ident),+) => {
        impl CAgent for $agent {
            fn kind(&self) -> u32 {
                $kind
            }
            fn spaces(&self) -> (usize, ActionSpace) {
                <$agent as Agent>::spaces(Agent::config(self))
            }
            fn epsilon(&self) -> Option<f32> {
                Agent::epsilon(self)
            }
            fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
                Agent::train_when_due(self)
            }
            fn end_episode(&mut self) {
                Agent::end_episode(self)
            }
            fn counters(&self) -> Counters {
                Agent::counters(self)
            }
            c_agent!(@checkpoint $checkpoint);
            $(c_agent!(@space $space);)+
        }
    };
    (@checkpoint true) => {
        fn policy(&self) -> Option<(&MlpShape, &[f32])> {
            Checkpoint::policy(self)
        }
        #[cfg(feature = "c-checkpoints")]
        fn checkpoint(&mut self) -> Option<&mut dyn Checkpoint> {
            Some(self)
        }
        #[cfg(not(feature = "c-checkpoints"))]
        fn checkpoint(&mut self) -> Option<&mut dyn Checkpoint> {
            None
        }
    };
    (@checkpoint false) => {
        fn policy(&self) -> Option<(&MlpShape, &[f32])> {
            None
        }
        fn checkpoint(&mut self) -> Option<&mut dyn Checkpoint> {
            None
        }
    };
    (@space discrete) => {
        fn act_discrete(&mut self, greedy: bool, obs: &[f32]) -> Result<u32, rlc_status> {
            discrete(&*self)?;
            Ok(if greedy {
                DiscreteAgent::act_greedy(self, obs)?
            } else {
                DiscreteAgent::act(self, obs)?
            })
        }
        fn observe_discrete(&mut self, t: &Transition<'_, u32>) -> Result<(), rlc_status> {
            discrete(&*self)?;
            Ok(DiscreteAgent::observe(self, t)?)
        }
        fn q_values(&mut self, obs: &[f32], q: &mut [f32]) -> Result<(), rlc_status> {
            discrete(&*self)?;
            Ok(DiscreteAgent::q_values(self, obs, q).ok_or(UNSUPPORTED)??)
        }
    };
    (@space continuous) => {
        fn act_continuous(
            &mut self,
            greedy: bool,
            obs: &[f32],
            action: &mut [f32],
        ) -> Result<(), rlc_status> {
            continuous(&*self)?;
            if greedy {
                ContinuousAgent::act_greedy(self, obs, action)?;
            } else {
                ContinuousAgent::act(self, obs, action)?;
            }
            Ok(())
        }
        fn observe_continuous(&mut self, t: &Transition<'_, &[f32]>) -> Result<(), rlc_status> {
            continuous(&*self)?;
            Ok(ContinuousAgent::observe(self, t)?)
        }
    };
}

c_agent!(Dqn<'static>, RLC_AGENT_DQN, checkpoint: true, discrete);
c_agent!(Sarsa<'static>, RLC_AGENT_SARSA, checkpoint: true, discrete);
c_agent!(DiscreteRandom, RLC_AGENT_RANDOM_DISCRETE, checkpoint: false, discrete);
c_agent!(ContinuousRandom, RLC_AGENT_RANDOM_CONTINUOUS, checkpoint: false, continuous);
c_agent!(Ddpg<'static>, RLC_AGENT_DDPG, checkpoint: true, continuous);
c_agent!(Td3<'static>, RLC_AGENT_TD3, checkpoint: true, continuous);
c_agent!(Sac<'static>, RLC_AGENT_SAC, checkpoint: true, continuous);
c_agent!(Ppo<'static>, RLC_AGENT_PPO, checkpoint: true, discrete, continuous);

// ---------------------------------------------------------------------
// What each kind's four entry points share.

/// A kind of agent as its own entry points see it: its object tag and the
/// conversions of its configuration. Each kind's file has one as a
/// `const`, and its `_config_default`, `_mem_size`, `_init` and
/// `_config_of` are one call each.
pub(crate) struct Kind<A: Agent<'static>, C> {
    /// The object tag (`object::tag`).
    pub(crate) tag: u64,
    /// The C configuration to the core's, validated.
    pub(crate) to_core: fn(C) -> Result<A::Config, rlc_status>,
    /// The core configuration to the C one.
    pub(crate) from_core: fn(&A::Config) -> C,
}

impl<A: Agent<'static> + CAgent + 'static, C: Copy> Kind<A, C> {
    /// `rlc_<kind>_config_default`: the core's default configuration.
    ///
    /// # Safety
    /// `out_config` must be NULL or valid for writing.
    pub(crate) unsafe fn config_default(&self, out_config: *mut C) -> rlc_status {
        status_of((|| {
            // Safety: the caller's contract.
            let out = unsafe { Out::new(out_config)? };
            out.write((self.from_core)(&A::Config::default()));
            Ok(())
        })())
    }

    /// `rlc_<kind>_mem_size`: validates the configuration and writes the
    /// object's bytes and alignment.
    ///
    /// # Safety
    /// `config` must be NULL or valid for reading; `out_size` and
    /// `out_align` NULL or valid for writing.
    pub(crate) unsafe fn mem_size(
        &self,
        config: *const C,
        out_size: *mut usize,
        out_align: *mut usize,
    ) -> rlc_status {
        status_of((|| {
            // Safety: the caller's contract.
            let (config, size_slot, align_slot) =
                unsafe { (read(config)?, Out::new(out_size)?, Out::new(out_align)?) };
            let cfg = (self.to_core)(config)?;
            let size = Object::<A>::mem_size(A::mem_len(&cfg))
                .ok_or(rlc_status::RLC_ERR_INVALID_CONFIG)?;
            size_slot.write(size);
            align_slot.write(RLC_MEM_ALIGN);
            Ok(())
        })())
    }

    /// `rlc_<kind>_init`: validates the configuration and builds the agent
    /// in `mem`, its verbs installed.
    ///
    /// # Safety
    /// `config` must be NULL or valid for reading; `mem` NULL or valid for
    /// reads and writes of `mem_len` bytes (and then owned by the agent);
    /// `out_agent` NULL or valid for writing.
    pub(crate) unsafe fn init(
        &self,
        config: *const C,
        seed: u64,
        mem: *mut c_void,
        mem_len: usize,
        out_agent: *mut *mut rlc_agent,
    ) -> rlc_status {
        status_of((|| {
            // Safety: the caller's contract.
            unsafe { object::claim(mem, mem_len)? };
            // Safety: the caller's contract.
            let (config, out) = unsafe { (read(config)?, Out::new(out_agent)?) };
            let cfg = (self.to_core)(config)?;
            let floats = A::mem_len(&cfg);
            let build = |arena: &'static mut [f32]| Ok(A::new(cfg, arena, seed)?);
            let erase = |place: NonNull<A>| Some(place as NonNull<dyn CAgent>);
            // Safety: `mem` was checked by `claim`; its validity is the
            // caller's contract.
            let object = unsafe { object::build(mem, mem_len, self.tag, floats, build, erase)? };
            out.write(object.cast::<rlc_agent>());
            Ok(())
        })())
    }

    /// The agent behind a handle if it is of this kind, for the kind's own
    /// entry points (`rlc_sarsa_weights`, ...).
    ///
    /// # Safety
    /// See [`object::get`].
    pub(crate) unsafe fn get<'a>(&self, handle: *const rlc_agent) -> Result<&'a mut A, rlc_status> {
        // Safety: forwarded contract.
        unsafe { object::get(handle.cast_mut().cast::<Object<A>>(), self.tag) }
    }

    /// `rlc_<kind>_config_of`: the agent's configuration.
    ///
    /// # Safety
    /// See [`object::get`]; `out_config` NULL or valid for writing.
    pub(crate) unsafe fn config_of(
        &self,
        handle: *const rlc_agent,
        out_config: *mut C,
    ) -> rlc_status {
        status_of((|| {
            // Safety: the caller's contract.
            let (a, out) = unsafe { (self.get(handle)?, Out::new(out_config)?) };
            out.write((self.from_core)(a.config()));
            Ok(())
        })())
    }
}

/// The agent behind a handle, of whatever kind.
///
/// # Safety
/// `handle` must be NULL or a handle from a kind's `_init` (or any memory
/// of at least 8 readable bytes, which is then refused), used by no one
/// else during the call.
// Not inlined: every verb shares one copy of the checks (flash on a
// microcontroller).
#[inline(never)]
unsafe fn agent<'a>(handle: *const rlc_agent) -> Result<&'a mut dyn CAgent, rlc_status> {
    // Safety: the caller's contract.
    let (_, erased) = unsafe { object::header(handle.cast_mut().cast::<Header>())? };
    let mut erased = erased.ok_or(rlc_status::RLC_ERR_NOT_INITIALIZED)?;
    // Safety: installed by `init` over this very object, which has not
    // moved (checked by `header`); exclusive for the call (the contract).
    Ok(unsafe { erased.as_mut() })
}

// ---------------------------------------------------------------------
// The verbs.
//
// Every entry point below refuses a NULL or misaligned pointer
// (`RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`) and an `agent` that is not an
// initialised agent (`RLC_ERR_NOT_INITIALIZED`) or was moved
// (`RLC_ERR_MOVED`); each lists what else it refuses.
//
// Safety, for every entry point: `agent` must be NULL or a handle from a
// kind's `_init` (or any memory of at least 8 readable bytes, which is
// then refused); every other pointer NULL or valid for its stated length,
// outputs not overlapping any input.

/// Writes the agent's kind (an `RLC_AGENT_*` code) to `*out_kind`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// As every `rlc_agent_*` entry point: `agent` NULL or a handle from an
/// `_init` (or at least 8 readable bytes), `out_kind` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_kind(agent: *const rlc_agent, out_kind: *mut u32) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (self::agent(agent)?, Out::new(out_kind)?) };
        out.write(a.kind());
        Ok(())
    })())
}

/// Writes the observation length the agent reads (`*out_obs_len`; 0 for
/// the random agents, which read none and accept any length), its action
/// space (`*out_actions`, `RLC_ACTIONS_DISCRETE` or
/// `RLC_ACTIONS_CONTINUOUS`) and its size (`*out_action_len`: the number
/// of actions, or the dimensions of the box).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; the three outputs NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_spaces(
    agent: *const rlc_agent,
    out_obs_len: *mut usize,
    out_actions: *mut u32,
    out_action_len: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs_slot, kind_slot, len_slot) = unsafe {
            (
                self::agent(agent)?,
                Out::new(out_obs_len)?,
                Out::new(out_actions)?,
                Out::new(out_action_len)?,
            )
        };
        let (obs_len, space) = a.spaces();
        let (kind, len) = match space {
            ActionSpace::Discrete(n) => (RLC_ACTIONS_DISCRETE, n),
            ActionSpace::Continuous(n) => (RLC_ACTIONS_CONTINUOUS, n),
        };
        obs_slot.write(obs_len);
        kind_slot.write(kind);
        len_slot.write(len);
        Ok(())
    })())
}

/// Acting over discrete actions, exploring (`greedy` false) or not.
///
/// # Safety
/// As every `rlc_agent_*` entry point.
unsafe fn act_discrete(
    agent: *mut rlc_agent,
    greedy: bool,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe {
            (
                self::agent(agent)?,
                array(obs, obs_len)?,
                Out::new(out_action)?,
            )
        };
        out.write(a.act_discrete(greedy, obs)?);
        Ok(())
    })())
}

/// Writes an exploratory action for one observation (`obs_len` floats) to
/// `*out_action`: ε-greedy for DQN and SARSA, a sample of the policy for
/// PPO, uniform for the random agent. Draws from the agent's generator.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an agent over
/// a box of actions (`RLC_ERR_UNSUPPORTED`); `obs_len` not the agent's
/// observation length (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`); a network output that is not finite
/// (`RLC_ERR_DIVERGED`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `obs` NULL or `obs_len` readable
/// floats, `out_action` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_act_discrete(
    agent: *mut rlc_agent,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut u32,
) -> rlc_status {
    // Safety: forwarded contract.
    unsafe { act_discrete(agent, false, obs, obs_len, out_action) }
}

/// Writes the greedy action for one observation to `*out_action` (the
/// first largest Q-value, or the policy's most likely action); draws
/// nothing from the generator.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an agent over
/// a box of actions (`RLC_ERR_UNSUPPORTED`); `obs_len` not the agent's
/// observation length (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`); a network output that is not finite
/// (`RLC_ERR_DIVERGED`).
///
/// # Safety
/// As [`rlc_agent_act_discrete`].
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_act_greedy_discrete(
    agent: *mut rlc_agent,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut u32,
) -> rlc_status {
    // Safety: forwarded contract.
    unsafe { act_discrete(agent, true, obs, obs_len, out_action) }
}

/// Acting over a box, exploring (`greedy` false) or not.
///
/// # Safety
/// As every `rlc_agent_*` entry point.
unsafe fn act_continuous(
    agent: *mut rlc_agent,
    greedy: bool,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut f32,
    action_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe {
            (
                self::agent(agent)?,
                array(obs, obs_len)?,
                array_mut(out_action, action_len)?,
            )
        };
        // Written to `out` only on success.
        let mut action = [0.0; crate::agents::actor::MAX_ACTION_DIM];
        let action = action
            .get_mut(..action_len)
            .ok_or(rlc_status::RLC_ERR_LENGTH)?;
        a.act_continuous(greedy, obs, action)?;
        out.copy_from_slice(action);
        Ok(())
    })())
}

/// Writes an exploratory action for one observation (`obs_len` floats) to
/// `out_action` (`action_len` floats, the box's dimensions), in the box:
/// uniform during the first `random_steps` steps, then the actor plus its
/// noise (DDPG, TD3), a sample of the policy (SAC, PPO), or uniform (the
/// random agent). Draws from the agent's generator.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an agent over
/// discrete actions (`RLC_ERR_UNSUPPORTED`); `obs_len` not the agent's
/// observation length or `action_len` not the box's dimensions
/// (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`); a network output that is not finite
/// (`RLC_ERR_DIVERGED`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `obs` NULL or `obs_len` readable
/// floats, `out_action` NULL or `action_len` writable floats.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_act_continuous(
    agent: *mut rlc_agent,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut f32,
    action_len: usize,
) -> rlc_status {
    // Safety: forwarded contract.
    unsafe { act_continuous(agent, false, obs, obs_len, out_action, action_len) }
}

/// Writes the greedy action for one observation to `out_action`: the
/// actor's output (DDPG, TD3), the squashed mean (SAC), the mean clipped
/// to the box (PPO), the box's centre (the random agent); draws nothing
/// from the generator.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an agent over
/// discrete actions (`RLC_ERR_UNSUPPORTED`); `obs_len` not the agent's
/// observation length or `action_len` not the box's dimensions
/// (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`); a network output that is not finite
/// (`RLC_ERR_DIVERGED`).
///
/// # Safety
/// As [`rlc_agent_act_continuous`].
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_act_greedy_continuous(
    agent: *mut rlc_agent,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut f32,
    action_len: usize,
) -> rlc_status {
    // Safety: forwarded contract.
    unsafe { act_continuous(agent, true, obs, obs_len, out_action, action_len) }
}

/// Records a transition with a discrete action: `obs` (`obs_len` floats),
/// the `action` taken, the `reward`, `next_obs` (`next_obs_len` floats),
/// `terminated` (1 if `next_obs` is terminal: no bootstrap) and
/// `truncated` (1 if the episode was cut at a time limit: bootstrap from
/// `next_obs`). Either ends the episode. SARSA learns here; the others
/// store the transition (PPO in its rollout, for the next environment in
/// turn). Nothing changes on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an agent over
/// a box of actions (`RLC_ERR_UNSUPPORTED`); a length that is not the
/// agent's observation length (`RLC_ERR_LENGTH`); `action` not below the
/// number of actions, or, for PPO, not the action it drew last for this
/// environment (`RLC_ERR_INVALID_ACTION`); `terminated` or `truncated`
/// other than 0 or 1 (`RLC_ERR_INVALID_ARGUMENT`); a NaN or infinite value
/// (`RLC_ERR_NON_FINITE`); a SARSA update that would not be finite
/// (`RLC_ERR_DIVERGED`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `obs` and `next_obs` NULL or their
/// lengths of readable floats.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one per field of a transition
pub unsafe extern "C" fn rlc_agent_observe_discrete(
    agent: *mut rlc_agent,
    obs: *const f32,
    obs_len: usize,
    action: u32,
    reward: f32,
    next_obs: *const f32,
    next_obs_len: usize,
    terminated: u32,
    truncated: u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, next_obs) = unsafe {
            (
                self::agent(agent)?,
                array(obs, obs_len)?,
                array(next_obs, next_obs_len)?,
            )
        };
        let (terminated, truncated) = (flag(terminated)?, flag(truncated)?);
        a.observe_discrete(&Transition {
            obs,
            action,
            reward,
            next_obs,
            terminated,
            truncated,
        })
    })())
}

/// Records a transition with an action from the box (`action_len`
/// floats, in environment units, within the bounds); the other arguments
/// as [`rlc_agent_observe_discrete`]'s. Nothing changes on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an agent over
/// discrete actions (`RLC_ERR_UNSUPPORTED`); a length that is not the
/// agent's (`RLC_ERR_LENGTH`); an action outside the bounds, or, for
/// PPO, not the action it returned last (`RLC_ERR_INVALID_ACTION`);
/// `terminated` or `truncated` other than 0 or 1
/// (`RLC_ERR_INVALID_ARGUMENT`); a NaN or infinite value
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `obs`, `action` and `next_obs`
/// NULL or their lengths of readable floats.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one per field of a transition
pub unsafe extern "C" fn rlc_agent_observe_continuous(
    agent: *mut rlc_agent,
    obs: *const f32,
    obs_len: usize,
    action: *const f32,
    action_len: usize,
    reward: f32,
    next_obs: *const f32,
    next_obs_len: usize,
    terminated: u32,
    truncated: u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, action, next_obs) = unsafe {
            (
                self::agent(agent)?,
                array(obs, obs_len)?,
                array(action, action_len)?,
                array(next_obs, next_obs_len)?,
            )
        };
        let (terminated, truncated) = (flag(terminated)?, flag(truncated)?);
        a.observe_continuous(&Transition {
            obs,
            action,
            reward,
            next_obs,
            terminated,
            truncated,
        })
    })())
}

/// Writes the Q-values of one observation to `out_q` (`q_len`, the number
/// of actions): DQN's online network, SARSA's linear values.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an agent with
/// no Q-values (`RLC_ERR_UNSUPPORTED`); `obs_len` or `q_len` not the
/// agent's (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `obs` NULL or `obs_len` readable
/// floats, `out_q` NULL or `q_len` writable floats.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_q_values(
    agent: *mut rlc_agent,
    obs: *const f32,
    obs_len: usize,
    out_q: *mut f32,
    q_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe {
            (
                self::agent(agent)?,
                array(obs, obs_len)?,
                array_mut(out_q, q_len)?,
            )
        };
        a.q_values(obs, out)
    })())
}

/// Runs the training the schedule says is due now (none, one or more
/// updates: `train_every`, `gradient_steps`, `learning_starts`; PPO's
/// whole update when its rollout is full) and writes how many ran
/// (`*out_updates`) and their mean loss (`*out_loss`, 0 if none ran).
/// SARSA and the random agent learn in `observe` or not at all, and
/// report no updates here.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an update
/// that would make a value not finite (`RLC_ERR_DIVERGED`: that update
/// is not applied; the ones before it in this call are kept and counted
/// in the agent's counters; PPO refuses its whole update).
///
/// # Safety
/// As every `rlc_agent_*` entry point; both outputs NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_train_when_due(
    agent: *mut rlc_agent,
    out_updates: *mut u32,
    out_loss: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, updates_slot, loss_slot) = unsafe {
            (
                self::agent(agent)?,
                Out::new(out_updates)?,
                Out::new(out_loss)?,
            )
        };
        let before = a.counters().updates;
        let loss = a.train_when_due()?;
        let ran = a.counters().updates.saturating_sub(before);
        updates_slot.write(u32::try_from(ran).unwrap_or(u32::MAX));
        loss_slot.write(loss.unwrap_or(0.0));
        Ok(())
    })())
}

/// Ends an episode that was abandoned without a terminated or truncated
/// transition (a reset from outside); the episode counter and per-episode
/// schedules advance.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// As every `rlc_agent_*` entry point.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_end_episode(agent: *mut rlc_agent) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { self::agent(agent)? };
        a.end_episode();
        Ok(())
    })())
}

/// Writes the steps, episodes and updates so far to `*out_counters`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `out_counters` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_counters(
    agent: *const rlc_agent,
    out_counters: *mut rlc_counters,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (self::agent(agent)?, Out::new(out_counters)?) };
        out.write(a.counters().into());
        Ok(())
    })())
}

/// Writes the exploration rate ε now to `*out_epsilon` (DQN, SARSA, DDPG
/// and TD3, whose exploration follows an ε schedule).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an agent with
/// no ε (`RLC_ERR_UNSUPPORTED`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `out_epsilon` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_epsilon(
    agent: *const rlc_agent,
    out_epsilon: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (self::agent(agent)?, Out::new(out_epsilon)?) };
        out.write(a.epsilon().ok_or(UNSUPPORTED)?);
        Ok(())
    })())
}

/// The checkpoint verbs of the agent behind a handle.
///
/// # Safety
/// As every `rlc_agent_*` entry point.
unsafe fn checkpoint<'a>(handle: *const rlc_agent) -> Result<&'a mut dyn Checkpoint, rlc_status> {
    // Safety: forwarded contract.
    let a = unsafe { agent(handle)? };
    a.checkpoint().ok_or(UNSUPPORTED)
}

/// Writes the bytes of a checkpoint now ([`rlc_agent_save`]) to
/// `*out_size`. It grows with a replay until the replay is full.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); the random
/// agent, which has no state to save, or a library built without the
/// `c-checkpoints` feature (`RLC_ERR_UNSUPPORTED`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `out_size` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_saved_size(
    agent: *const rlc_agent,
    out_size: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (checkpoint(agent)?, Out::new(out_size)?) };
        out.write(a.saved_len()?);
        Ok(())
    })())
}

/// Saves a checkpoint (networks, optimizer moments, counters, generator,
/// replay or rollout, normaliser statistics: everything an exact
/// resumption needs; not the hyperparameters) to `out` (`out_len` bytes,
/// at least [`rlc_agent_saved_size`]); writes the bytes used to
/// `*out_written`. `out` is untouched on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); no checkpoints
/// (`RLC_ERR_UNSUPPORTED`, as for [`rlc_agent_saved_size`]); `out_len`
/// above `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); `out_len` below the
/// checkpoint's size (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `out` NULL or `out_len` writable
/// bytes, `out_written` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_save(
    agent: *const rlc_agent,
    out: *mut u8,
    out_len: usize,
    out_written: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out, written) = unsafe {
            (
                checkpoint(agent)?,
                array_mut(out, out_len)?,
                Out::new(out_written)?,
            )
        };
        if out.len() < a.saved_len()? {
            return Err(rlc_status::RLC_ERR_BUFFER_TOO_SMALL);
        }
        written.write(a.save(out)?);
        Ok(())
    })())
}

/// Restores a checkpoint from `bytes` (`bytes_len` bytes, possibly more
/// than the checkpoint) into an agent of the same kind and configuration
/// (networks, optimizer kind, replay capacity, ...). The agent is
/// unchanged on failure; on success it continues exactly as the saved one
/// would have.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); no checkpoints
/// (`RLC_ERR_UNSUPPORTED`, as for [`rlc_agent_saved_size`]); `bytes_len`
/// above `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); bytes that are truncated,
/// damaged or malformed, or state that breaks an invariant
/// (`RLC_ERR_CORRUPT`), of another format version (`RLC_ERR_VERSION`) or
/// that hold a NaN or infinity (`RLC_ERR_NON_FINITE`); a checkpoint of
/// other networks, features, optimizer kind, replay capacity or rollout
/// size, or with priorities into an agent without prioritised replay or
/// the other way round (`RLC_ERR_SHAPE_MISMATCH`); a policy or another
/// kind's checkpoint (`RLC_ERR_WRONG_KIND`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `bytes` NULL or `bytes_len`
/// readable bytes.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_load(
    agent: *mut rlc_agent,
    bytes: *const u8,
    bytes_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, bytes) = unsafe { (checkpoint(agent)?, array(bytes, bytes_len)?) };
        Ok(a.load(bytes)?)
    })())
}

/// The network a policy export writes.
///
/// # Safety
/// As every `rlc_agent_*` entry point.
unsafe fn policy<'a>(handle: *const rlc_agent) -> Result<(&'a MlpShape, &'a [f32]), rlc_status> {
    // Safety: forwarded contract.
    let a = unsafe { agent(handle)? };
    a.policy().ok_or(UNSUPPORTED)
}

/// Writes the bytes of the agent's policy network saved alone
/// ([`rlc_agent_save_policy`]) to `*out_size`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an agent with
/// no policy network (SARSA, the random agent: `RLC_ERR_UNSUPPORTED`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `out_size` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_policy_saved_size(
    agent: *const rlc_agent,
    out_size: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let ((shape, _), out) = unsafe { (policy(agent)?, Out::new(out_size)?) };
        out.write(persist::policy_saved_len(shape));
        Ok(())
    })())
}

/// Saves the agent's policy network alone (architecture and weights, the
/// kind `RLC_SAVED_POLICY`, loadable by `rlc_mlp_load` on any target) to
/// `out` (`out_len` bytes, at least [`rlc_agent_policy_saved_size`]);
/// writes the bytes used to `*out_written`. The network is DQN's online
/// network (`rlc_mlp_act` on it gives the greedy action); the actor of
/// DDPG and TD3 (outputs in `[−1, 1]`: `low + (u + 1)·(high − low)/2` is
/// the greedy action); SAC's actor (`2·dims` outputs, the means then the
/// log standard deviations: the greedy action is `tanh(mean)` mapped so);
/// PPO's actor (the logits, or the Gaussian's mean, clipped to the box
/// for the greedy action). PPO's observation normaliser is not part of it:
/// normalise before `rlc_mlp_predict` as the agent does. `out` is
/// untouched on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); no policy
/// network (`RLC_ERR_UNSUPPORTED`); `out_len` above `PTRDIFF_MAX`
/// (`RLC_ERR_LENGTH`); `out_len` below the policy's size
/// (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// As every `rlc_agent_*` entry point; `out` NULL or `out_len` writable
/// bytes, `out_written` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn rlc_agent_save_policy(
    agent: *const rlc_agent,
    out: *mut u8,
    out_len: usize,
    out_written: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let ((shape, params), out, written) = unsafe {
            (
                policy(agent)?,
                array_mut(out, out_len)?,
                Out::new(out_written)?,
            )
        };
        if out.len() < persist::policy_saved_len(shape) {
            return Err(rlc_status::RLC_ERR_BUFFER_TOO_SMALL);
        }
        written.write(persist::save_policy(MlpRef::new(shape, params)?, out)?);
        Ok(())
    })())
}
