//! `rlc_dqn_*`: every entry point, with small networks and replays so that
//! training, saving and loading happen within a few calls.

use core::ffi::c_void;
use rlcore::ffi::*;

use super::verbs::{self, checkpoint, Model, PolicyBuffer};
use super::{network, optimizer, schedule, small};
use crate::call::Call;
use crate::driver::Subject;
use crate::input::Input;

/// The model of a live DQN agent; `PER` draws prioritised-replay configs
/// (the `ffi_dqn_per` target) after the fields `ffi_dqn` draws, so that
/// `ffi_dqn`'s corpus keeps its meaning.
pub struct Dqn<const PER: bool = false> {
    obs_dim: usize,
    actions: u32,
    model: Model,
}

impl<const PER: bool> Subject for Dqn<PER> {
    type Config = rlc_dqn_config;
    type Handle = rlc_agent;

    fn config(inp: &mut Input<'_>) -> rlc_dqn_config {
        let mut c = unsafe {
            let mut c = core::mem::MaybeUninit::<rlc_dqn_config>::zeroed();
            // Safety: a live local.
            assert_eq!(rlc_dqn_config_default(c.as_mut_ptr()), rlc_status::RLC_OK);
            c.assume_init()
        };
        let obs = inp.range(1, 4);
        let actions = inp.range(2, 4);
        c.network = network(inp, c.network, obs, actions, true);
        c.replay_capacity = inp.u32_in(1, 48);
        c.batch_size = inp.u32_in(1, c.replay_capacity.clamp(1, 16));
        c.gamma = inp.float_in(0.0, 1.0);
        c.optimizer = optimizer(inp, c.optimizer);
        c.learning_rate = schedule(inp, c.learning_rate, 0.0, 0.1);
        c.epsilon = schedule(inp, c.epsilon, 0.0, 1.0);
        c.learning_starts = inp.u32_in(0, 24);
        c.train_every = inp.u32_in(1, 3);
        c.gradient_steps = inp.count_in(1, 3);
        c.target_update = inp.u32_in(0, 1);
        c.target_update_every = inp.u32_in(1, 5);
        c.tau = inp.float_in(0.0, 1.0);
        c.loss = inp.u32_in(0, 1);
        c.huber_delta = inp.float_in(0.1, 2.0);
        c.max_grad_norm = if inp.chance(1, 2) {
            0.0
        } else {
            inp.float_in(0.0, 5.0)
        };
        c.double_dqn = inp.flag();
        c.seed_blended_target = inp.flag();
        if PER {
            // `float_in` and `schedule` go out of range now and then.
            c.prioritized = 1;
            c.priority_alpha = inp.float_in(0.0, 1.0);
            c.priority_beta = schedule(inp, c.priority_beta, 0.0, 1.0);
            c.priority_epsilon = inp.float_in(1e-6, 0.1);
        }
        c
    }

    unsafe fn mem_size(
        c: *const rlc_dqn_config,
        size: *mut usize,
        align: *mut usize,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_dqn_mem_size(c, size, align) }
    }

    unsafe fn init(
        c: *const rlc_dqn_config,
        seed: u64,
        mem: *mut c_void,
        len: usize,
        out: *mut *mut rlc_agent,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_dqn_init(c, seed, mem, len, out) }
    }

    fn new(c: &rlc_dqn_config) -> Self {
        let count = (c.network.layer_count as usize).clamp(1, RLC_MAX_LAYERS);
        Self {
            obs_dim: small(c.network.inputs),
            actions: c.network.layers[count - 1].units.min(1 << 20),
            model: Model::default(),
        }
    }

    const OPS: u32 = 18;

    fn mutates(op: u32) -> bool {
        matches!(op, 0 | 3..=9 | 15)
    }

    fn partial(op: u32, status: rlc_status) -> bool {
        // Updates before a refused one stay applied (checked in
        // `Model::train_when_due`).
        matches!(op, 7 | 8) && status == rlc_status::RLC_ERR_DIVERGED
    }

    unsafe fn op(
        &mut self,
        op: u32,
        h: *mut rlc_agent,
        real: bool,
        inp: &mut Input<'_>,
        call: &mut Call,
    ) -> rlc_status {
        let actions = self.actions;
        let model = &mut self.model;
        // Safety (every call below): the handle is the driver's, each
        // pointer from `call` is NULL, misaligned or valid for its length.
        unsafe {
            match op {
                0 | 1 => verbs::act_discrete(h, op == 1, real, self.obs_dim, actions, inp, call).0,
                2 => verbs::q_values(h, self.obs_dim, actions, inp, call),
                3..=6 => {
                    let max_action = actions.saturating_sub(1);
                    let (s, _, ended) =
                        verbs::observe_discrete(h, self.obs_dim, max_action, inp, call);
                    if real && s == rlc_status::RLC_OK {
                        model.observed(h, ended, 0);
                    }
                    s
                }
                7 | 8 => model.train_when_due(h, real, inp, call),
                9 => model.end_episode(h, real),
                10 => rlc_agent_counters(h, call.out(inp)),
                11 => {
                    verbs::query_rate(h, real, rlc_agent_epsilon, verbs::check_epsilon, inp, call)
                }
                12 => rlc_dqn_config_of(h, call.out(inp)),
                13 => rlc_agent_saved_size(h, call.out(inp)),
                14 => model.save(h, real, RLC_SAVED_DQN_CHECKPOINT, inp, call),
                15 => model.load(h, real, inp, call),
                16 => rlc_agent_policy_saved_size(h, call.out(inp)),
                _ => model.save_policy(h, real, PolicyBuffer::KiB, inp, call),
            }
        }
    }

    unsafe fn state(&mut self, h: *mut rlc_agent) -> Vec<u8> {
        // Safety: the live agent.
        unsafe { checkpoint(h) }
    }

    unsafe fn check(&mut self, h: *mut rlc_agent) {
        // Safety: the live agent.
        unsafe { verbs::check_reload(h, RLC_SAVED_DQN_CHECKPOINT) };
    }
}
