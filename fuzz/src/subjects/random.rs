//! `rlc_random_discrete_*` and `rlc_random_continuous_*`. The continuous one
//! shows the verbs of a continuous-action agent (actions written to and
//! read from float arrays, checked against the box), which DDPG, TD3 and
//! SAC share.

use core::ffi::c_void;

use rlcore::ffi::*;

use super::small;
use super::verbs::{self, counters, ActionLen, InBox};
use crate::call::Call;
use crate::driver::Subject;
use crate::input::Input;

/// The model of a live discrete random agent.
pub struct Discrete {
    actions: u32,
    counters: rlc_counters,
}

/// The model of a live continuous random agent.
pub struct Continuous {
    low: Vec<f32>,
    high: Vec<f32>,
    counters: rlc_counters,
}

fn counter_bytes(c: rlc_counters) -> Vec<u8> {
    [c.steps, c.episodes, c.updates]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect()
}

/// The ops both random agents answer alike, from 3 on: train_when_due
/// (nothing to check), end_episode (counted; `Subject::check` compares the
/// counters after it), counters (the model's).
///
/// # Safety
/// As [`Subject::op`].
unsafe fn common_op(
    op: u32,
    h: *mut rlc_agent,
    real: bool,
    model: &mut rlc_counters,
    inp: &mut Input<'_>,
    call: &mut Call,
) -> rlc_status {
    // Safety (every call below): the handle is the driver's, each pointer
    // from `call` is NULL, misaligned or valid for its length.
    unsafe {
        match op {
            3 => {
                let updates = call.out::<u32>(inp);
                let loss = call.out::<f32>(inp);
                rlc_agent_train_when_due(h, updates, loss)
            }
            4 => {
                let s = rlc_agent_end_episode(h);
                if real && s == rlc_status::RLC_OK {
                    model.episodes += 1;
                }
                s
            }
            _ => verbs::query_counters(h, real, model, inp, call),
        }
    }
}

impl Subject for Discrete {
    type Config = rlc_random_discrete_config;
    type Handle = rlc_agent;

    fn config(inp: &mut Input<'_>) -> rlc_random_discrete_config {
        rlc_random_discrete_config {
            actions: inp.u32_in(0, 6),
        }
    }

    unsafe fn mem_size(
        c: *const rlc_random_discrete_config,
        size: *mut usize,
        align: *mut usize,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_random_discrete_mem_size(c, size, align) }
    }

    unsafe fn init(
        c: *const rlc_random_discrete_config,
        seed: u64,
        mem: *mut c_void,
        len: usize,
        out: *mut *mut rlc_agent,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_random_discrete_init(c, seed, mem, len, out) }
    }

    fn new(c: &rlc_random_discrete_config) -> Self {
        Self {
            actions: c.actions,
            counters: rlc_counters::default(),
        }
    }

    const OPS: u32 = 7;

    fn mutates(op: u32) -> bool {
        matches!(op, 0..=2 | 4)
    }

    unsafe fn op(
        &mut self,
        op: u32,
        h: *mut rlc_agent,
        real: bool,
        inp: &mut Input<'_>,
        call: &mut Call,
    ) -> rlc_status {
        // Safety (every call below): the handle is the driver's, each
        // pointer from `call` is NULL, misaligned or valid for its length.
        unsafe {
            match op {
                0 | 1 => {
                    let len = inp.below(6) as usize;
                    verbs::act_discrete(h, op == 1, real, len, self.actions, inp, call).0
                }
                2 => {
                    let len = inp.below(6) as usize;
                    // Actions in 0..=count: the count itself must be refused.
                    let (s, action, ended) =
                        verbs::observe_discrete(h, len, self.actions, inp, call);
                    if real && s == rlc_status::RLC_OK {
                        assert!(action < self.actions);
                        self.counters.steps += 1;
                        self.counters.episodes += u64::from(ended);
                    }
                    s
                }
                _ => common_op(op, h, real, &mut self.counters, inp, call),
            }
        }
    }

    unsafe fn state(&mut self, h: *mut rlc_agent) -> Vec<u8> {
        // Safety: the live agent.
        counter_bytes(unsafe { counters(h) })
    }

    unsafe fn check(&mut self, h: *mut rlc_agent) {
        // Safety: forwarded.
        let now = unsafe { self.state(h) };
        assert_eq!(now, counter_bytes(self.counters));
    }
}

impl Subject for Continuous {
    type Config = rlc_random_continuous_config;
    type Handle = rlc_agent;

    fn config(inp: &mut Input<'_>) -> rlc_random_continuous_config {
        let mut c = rlc_random_continuous_config {
            dims: inp.u32_in(1, 4),
            low: [0.0; RLC_MAX_ACTION_DIMS],
            high: [0.0; RLC_MAX_ACTION_DIMS],
        };
        for d in 0..RLC_MAX_ACTION_DIMS {
            c.low[d] = inp.float_in(-3.0, 0.0);
            c.high[d] = inp.float_in(0.0, 3.0);
        }
        c
    }

    unsafe fn mem_size(
        c: *const rlc_random_continuous_config,
        size: *mut usize,
        align: *mut usize,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_random_continuous_mem_size(c, size, align) }
    }

    unsafe fn init(
        c: *const rlc_random_continuous_config,
        seed: u64,
        mem: *mut c_void,
        len: usize,
        out: *mut *mut rlc_agent,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_random_continuous_init(c, seed, mem, len, out) }
    }

    fn new(c: &rlc_random_continuous_config) -> Self {
        let dims = small(c.dims).min(RLC_MAX_ACTION_DIMS);
        Self {
            low: c.low[..dims].to_vec(),
            high: c.high[..dims].to_vec(),
            counters: rlc_counters::default(),
        }
    }

    const OPS: u32 = 7;

    fn mutates(op: u32) -> bool {
        matches!(op, 0..=2 | 4)
    }

    unsafe fn op(
        &mut self,
        op: u32,
        h: *mut rlc_agent,
        real: bool,
        inp: &mut Input<'_>,
        call: &mut Call,
    ) -> rlc_status {
        let dims = self.low.len();
        // Safety (every call below): the handle is the driver's, each
        // pointer from `call` is NULL, misaligned or valid for its length.
        unsafe {
            match op {
                0 | 1 => {
                    let len = inp.below(6) as usize;
                    let out = ActionLen::Exactly(dims);
                    let (s, a) = verbs::act_continuous(h, op == 1, real, len, out, inp, call);
                    if let Some(a) = a {
                        for ((&a, &lo), &hi) in a.iter().zip(&self.low).zip(&self.high) {
                            assert!(lo <= a && a < hi, "{a} outside [{lo}, {hi})");
                        }
                    }
                    s
                }
                2 => {
                    let len = inp.below(6) as usize;
                    let (s, ended) = verbs::observe_continuous(
                        h,
                        len,
                        &self.low,
                        &self.high,
                        InBox::Uniform,
                        inp,
                        call,
                    );
                    if real && s == rlc_status::RLC_OK {
                        self.counters.steps += 1;
                        self.counters.episodes += u64::from(ended);
                    }
                    s
                }
                _ => common_op(op, h, real, &mut self.counters, inp, call),
            }
        }
    }

    unsafe fn state(&mut self, h: *mut rlc_agent) -> Vec<u8> {
        // Safety: the live agent.
        counter_bytes(unsafe { counters(h) })
    }

    unsafe fn check(&mut self, h: *mut rlc_agent) {
        // Safety: forwarded.
        let now = unsafe { self.state(h) };
        assert_eq!(now, counter_bytes(self.counters));
    }
}
