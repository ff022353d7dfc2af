//! `rlc_dqn_*`: every entry point, with small networks and replays so that
//! training, saving and loading happen within a few calls.

use core::ffi::c_void;
use rlcore::ffi::*;

use super::{checkpoint, counters, network, optimizer, schedule, small};
use crate::call::{read_out, Call};
use crate::driver::Subject;
use crate::input::Input;
use crate::saved;

/// The model of a live DQN agent; `PER` draws prioritised-replay configs
/// (the `ffi_dqn_per` target) after the fields `ffi_dqn` draws, so that
/// `ffi_dqn`'s corpus keeps its meaning.
pub struct Dqn<const PER: bool = false> {
    obs_dim: usize,
    actions: u32,
    counters: rlc_counters,
    /// The last checkpoint it saved (for loads, intact or damaged).
    saved: Vec<u8>,
    /// The last policy it saved (a kind `rlc_agent_load` must refuse).
    policy: Vec<u8>,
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
            counters: rlc_counters::default(),
            saved: Vec::new(),
            policy: Vec::new(),
        }
    }

    const OPS: u32 = 18;

    fn mutates(op: u32) -> bool {
        matches!(op, 0 | 3..=9 | 15)
    }

    fn partial(op: u32, status: rlc_status) -> bool {
        // Updates before a refused one stay applied (checked in `op`).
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
        // Safety (every call below): the handle is the driver's, each
        // pointer from `call` is NULL, misaligned or valid for its length.
        unsafe {
            match op {
                0 | 1 => {
                    let (obs, len) = call.floats(inp, self.obs_dim);
                    let out = call.out::<u32>(inp);
                    let s = if op == 0 {
                        rlc_agent_act_discrete(h, obs, len, out)
                    } else {
                        rlc_agent_act_greedy_discrete(h, obs, len, out)
                    };
                    if real && s == rlc_status::RLC_OK {
                        if let Some(a) = read_out(out) {
                            assert!(a < actions, "action {a} of {actions}");
                        }
                    }
                    s
                }
                2 => {
                    let (obs, len) = call.floats(inp, self.obs_dim);
                    let (q, q_len) = call.out_near::<f32>(inp, actions as usize);
                    rlc_agent_q_values(h, obs, len, q, q_len)
                }
                3..=6 => {
                    let (obs, obs_len) = call.floats(inp, self.obs_dim);
                    let (next, next_len) = call.floats(inp, self.obs_dim);
                    let action = inp.u32_in(0, actions.saturating_sub(1));
                    let reward = inp.float_in(-1.0, 1.0);
                    let (terminated, truncated) = (inp.flag(), inp.flag());
                    let s = rlc_agent_observe_discrete(
                        h, obs, obs_len, action, reward, next, next_len, terminated, truncated,
                    );
                    if real && s == rlc_status::RLC_OK {
                        self.counters.steps += 1;
                        self.counters.episodes += u64::from(terminated == 1 || truncated == 1);
                        assert_eq!(counters(h), self.counters);
                    }
                    s
                }
                7 | 8 => {
                    let updates = call.out::<u32>(inp);
                    let loss = call.out::<f32>(inp);
                    let before = real.then(|| checkpoint(h));
                    let s = rlc_agent_train_when_due(h, updates, loss);
                    if let (Some(before), rlc_status::RLC_ERR_DIVERGED) = (before, s) {
                        // The updates before the refused one stay applied
                        // (the gradient steps of one call); the refused one
                        // changed nothing and is still due, so asking again
                        // is refused again, changing nothing.
                        let now = counters(h);
                        assert_eq!(
                            (now.steps, now.episodes),
                            (self.counters.steps, self.counters.episodes)
                        );
                        let after = checkpoint(h);
                        if now.updates == self.counters.updates {
                            assert!(after == before, "a refused first update changed the agent");
                        }
                        self.counters = now;
                        let (mut n, mut l) = (u32::MAX, f32::NAN);
                        let again = rlc_agent_train_when_due(h, &mut n, &mut l);
                        assert_eq!(again, rlc_status::RLC_ERR_DIVERGED, "asked again");
                        assert_eq!((n, l.to_bits()), (u32::MAX, f32::NAN.to_bits()));
                        assert!(checkpoint(h) == after, "a refused update changed the agent");
                    }
                    if real && s == rlc_status::RLC_OK {
                        let n = read_out(updates).expect("valid on success");
                        let l = read_out(loss).expect("valid on success");
                        assert!(l.is_finite(), "loss {l}");
                        if n == 0 {
                            assert_eq!(l, 0.0);
                        }
                        self.counters.updates += u64::from(n);
                        assert_eq!(counters(h), self.counters);
                    }
                    s
                }
                9 => {
                    let s = rlc_agent_end_episode(h);
                    if real && s == rlc_status::RLC_OK {
                        self.counters.episodes += 1;
                        assert_eq!(counters(h), self.counters);
                    }
                    s
                }
                10 => rlc_agent_counters(h, call.out(inp)),
                11 => {
                    let out = call.out::<f32>(inp);
                    let s = rlc_agent_epsilon(h, out);
                    if real && s == rlc_status::RLC_OK {
                        let e = read_out(out).expect("valid on success");
                        assert!((0.0..=1.0).contains(&e), "epsilon {e}");
                    }
                    s
                }
                12 => rlc_dqn_config_of(h, call.out(inp)),
                13 => rlc_agent_saved_size(h, call.out(inp)),
                14 => {
                    let expected = if real { checkpoint(h).len() } else { 64 };
                    let (out, out_len) = call.out_near::<u8>(inp, expected);
                    let written = call.out::<usize>(inp);
                    let s = rlc_agent_save(h, out, out_len, written);
                    if real && s == rlc_status::RLC_OK {
                        let n = read_out(written).expect("valid on success");
                        assert_eq!(n, expected);
                        let bytes = core::slice::from_raw_parts(out, n).to_vec();
                        saved::assert_valid(&bytes, RLC_SAVED_DQN_CHECKPOINT);
                        self.saved = bytes;
                    }
                    s
                }
                15 => {
                    let (bytes, must_fail) = saved::damaged(inp, &self.saved, &self.policy);
                    let (p, len) = call.input(inp, &bytes);
                    let s = rlc_agent_load(h, p, len);
                    if real {
                        if must_fail {
                            assert_ne!(s, rlc_status::RLC_OK, "damaged checkpoint loaded");
                        }
                        if s == rlc_status::RLC_OK {
                            self.counters = counters(h);
                        }
                    }
                    s
                }
                16 => rlc_agent_policy_saved_size(h, call.out(inp)),
                _ => {
                    let (out, out_len) = call.out_near::<u8>(inp, 1024);
                    let written = call.out::<usize>(inp);
                    let s = rlc_agent_save_policy(h, out, out_len, written);
                    if real && s == rlc_status::RLC_OK {
                        let n = read_out(written).expect("valid on success");
                        let bytes = core::slice::from_raw_parts(out, n).to_vec();
                        saved::assert_valid(&bytes, RLC_SAVED_POLICY);
                        self.policy = bytes;
                    }
                    s
                }
            }
        }
    }

    unsafe fn state(&mut self, h: *mut rlc_agent) -> Vec<u8> {
        checkpoint(h)
    }

    unsafe fn check(&mut self, h: *mut rlc_agent) {
        let bytes = checkpoint(h);
        saved::assert_valid(&bytes, RLC_SAVED_DQN_CHECKPOINT);
        // Safety: the live agent and a live buffer.
        let s = unsafe { rlc_agent_load(h, bytes.as_ptr(), bytes.len()) };
        assert_eq!(s, rlc_status::RLC_OK, "its own checkpoint");
        assert!(
            checkpoint(h) == bytes,
            "a reloaded checkpoint changed the agent"
        );
    }
}
