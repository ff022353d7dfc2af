//! `rlc_sarsa_*`: every entry point, RBF and tile features, with and without
//! traces.

use core::ffi::c_void;

use rlcore::ffi::*;

use super::small;
use super::verbs::{self, checkpoint, Model};
use crate::call::{read_out, Call};
use crate::driver::Subject;
use crate::input::Input;

/// The model of a live SARSA agent (it saves no policy: its model's
/// stays empty).
pub struct Sarsa {
    dims: usize,
    actions: u32,
    model: Model,
}

impl Subject for Sarsa {
    type Config = rlc_sarsa_config;
    type Handle = rlc_agent;

    fn config(inp: &mut Input<'_>) -> rlc_sarsa_config {
        let mut c = unsafe {
            let mut c = core::mem::MaybeUninit::<rlc_sarsa_config>::zeroed();
            // Safety: a live local.
            let preset = inp.u32_in(0, 3);
            let s = rlc_sarsa_config_preset(preset, c.as_mut_ptr());
            if s != rlc_status::RLC_OK {
                assert_eq!(s, rlc_status::RLC_ERR_UNKNOWN_CODE);
                assert_eq!(rlc_sarsa_config_default(c.as_mut_ptr()), rlc_status::RLC_OK);
            }
            c.assume_init()
        };
        if inp.chance(3, 4) {
            // Small features, so that every call is fast.
            let f = &mut c.features;
            f.kind = inp.u32_in(0, 1);
            f.dims = inp.u32_in(1, 3);
            for d in 0..RLC_MAX_OBS_DIMS {
                f.low[d] = inp.float_in(-2.0, 0.0);
                f.high[d] = inp.float_in(0.5, 2.0);
            }
            f.rbf_per_dim = inp.u32_in(2, 4);
            f.rbf_variance = if inp.chance(1, 2) {
                0.0
            } else {
                inp.float_in(0.01, 1.0)
            };
            f.tilings = inp.u32_in(1, 4);
            f.tiles_per_dim = inp.u32_in(1, 4);
            f.tile_table = if inp.chance(1, 2) {
                0
            } else {
                inp.u32_in(1, 64)
            };
        }
        c.actions = inp.u32_in(1, 4);
        c.gamma = inp.float_in(0.0, 1.0);
        c.lambda = if inp.chance(1, 2) {
            0.0
        } else {
            inp.float_in(0.0, 1.0)
        };
        c.traces = inp.u32_in(0, 1);
        c.alpha = super::schedule(inp, c.alpha, 0.0, 1.0);
        c.epsilon = super::schedule(inp, c.epsilon, 0.0, 1.0);
        if !inp.chance(1, 8) {
            c.alpha.clock = RLC_CLOCK_EPISODES;
            c.epsilon.clock = RLC_CLOCK_EPISODES;
        }
        c
    }

    unsafe fn mem_size(
        c: *const rlc_sarsa_config,
        size: *mut usize,
        align: *mut usize,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_sarsa_mem_size(c, size, align) }
    }

    unsafe fn init(
        c: *const rlc_sarsa_config,
        seed: u64,
        mem: *mut c_void,
        len: usize,
        out: *mut *mut rlc_agent,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_sarsa_init(c, seed, mem, len, out) }
    }

    fn new(c: &rlc_sarsa_config) -> Self {
        Self {
            dims: small(c.features.dims),
            actions: c.actions.min(1 << 20),
            model: Model::default(),
        }
    }

    const OPS: u32 = 18;

    fn mutates(op: u32) -> bool {
        matches!(op, 0 | 3..=8 | 17)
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
                0 | 1 => verbs::act_discrete(h, op == 1, real, self.dims, actions, inp, call).0,
                2 => verbs::q_values(h, self.dims, actions, inp, call),
                3..=6 => {
                    let max_action = actions.saturating_sub(1);
                    let (s, _, ended) =
                        verbs::observe_discrete(h, self.dims, max_action, inp, call);
                    if real && s == rlc_status::RLC_OK {
                        // SARSA updates in observe.
                        model.observed(h, ended, 1);
                    }
                    s
                }
                7 => {
                    let updates = call.out::<u32>(inp);
                    let loss = call.out::<f32>(inp);
                    let s = rlc_agent_train_when_due(h, updates, loss);
                    if real && s == rlc_status::RLC_OK {
                        assert_eq!(read_out(updates), Some(0));
                    }
                    s
                }
                8 => model.end_episode(h, real),
                9 => rlc_agent_counters(h, call.out(inp)),
                10 => rlc_agent_epsilon(h, call.out(inp)),
                11 => rlc_sarsa_alpha(h, call.out(inp)),
                12 => rlc_sarsa_config_of(h, call.out(inp)),
                13 => rlc_sarsa_weight_count(h, call.out(inp)),
                14 => {
                    let mut count = 0usize;
                    let expected =
                        if real && rlc_sarsa_weight_count(h, &mut count) == rlc_status::RLC_OK {
                            count
                        } else {
                            16
                        };
                    let (out, len) = call.out_near::<f32>(inp, expected);
                    rlc_sarsa_weights(h, out, len)
                }
                15 => rlc_agent_saved_size(h, call.out(inp)),
                16 => model.save(h, real, RLC_SAVED_SARSA_CHECKPOINT, inp, call),
                _ => model.load(h, real, inp, call),
            }
        }
    }

    unsafe fn state(&mut self, h: *mut rlc_agent) -> Vec<u8> {
        // Safety: the live agent.
        unsafe { checkpoint(h) }
    }

    unsafe fn check(&mut self, h: *mut rlc_agent) {
        // Safety: the live agent.
        unsafe { verbs::check_reload(h, RLC_SAVED_SARSA_CHECKPOINT) };
    }
}
