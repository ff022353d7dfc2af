//! The `rlc_agent_*` verbs every agent answers, with the arguments drawn
//! and the checks made once for every subject that makes them: each
//! subject's `Subject::op` calls these from its match arms, with its own
//! sizes, so that each subject keeps its own op numbers and draws.
//!
//! The contract of every `unsafe fn` here that calls a verb (its
//! `# Safety`: "a verb's"): `h` is the driver's handle, as in
//! [`Subject::op`](crate::driver::Subject::op) (NULL, misaligned, or at
//! least 16 readable bytes), and the live agent when `real`; the pointers
//! the verb draws into `call` are then NULL, misaligned or valid for their
//! length.

use rlcore::ffi::*;

use crate::call::{floats, read_out, Call};
use crate::input::Input;
use crate::saved;

/// A query writing one value (ε, SAC's α).
pub type QueryFn<T> = unsafe extern "C" fn(*const rlc_agent, *mut T) -> rlc_status;

/// The live agent's counters.
///
/// # Safety
/// `handle` is the live agent.
pub unsafe fn counters(handle: *mut rlc_agent) -> rlc_counters {
    let mut c = rlc_counters::default();
    // Safety: `handle` is the live agent; `c` a live local.
    assert_eq!(
        unsafe { rlc_agent_counters(handle, &mut c) },
        rlc_status::RLC_OK
    );
    c
}

/// The agent's checkpoint.
///
/// # Safety
/// `handle` is the live agent.
pub unsafe fn checkpoint(handle: *mut rlc_agent) -> Vec<u8> {
    let mut size = 0;
    // Safety: `handle` is the live agent; the buffers are live locals.
    unsafe {
        assert_eq!(rlc_agent_saved_size(handle, &mut size), rlc_status::RLC_OK);
        let mut bytes = vec![0u8; size];
        let mut written = 0;
        assert_eq!(
            rlc_agent_save(handle, bytes.as_mut_ptr(), size, &mut written),
            rlc_status::RLC_OK
        );
        assert_eq!(written, size);
        bytes
    }
}

/// `Subject::check` of an agent with a checkpoint of `kind`: it saves,
/// passes a full inspection and loads back unchanged.
///
/// # Safety
/// `h` is the live agent.
pub unsafe fn check_reload(h: *mut rlc_agent, kind: u32) {
    // Safety: the live agent and a live buffer.
    unsafe {
        let bytes = checkpoint(h);
        saved::assert_valid(&bytes, kind);
        let s = rlc_agent_load(h, bytes.as_ptr(), bytes.len());
        assert_eq!(s, rlc_status::RLC_OK, "its own checkpoint");
        assert!(
            checkpoint(h) == bytes,
            "a reloaded checkpoint changed the agent"
        );
    }
}

/// ε is a probability.
pub fn check_epsilon(e: f32) {
    assert!((0.0..=1.0).contains(&e), "epsilon {e}");
}

/// `rlc_agent_act_discrete` (`act_greedy_discrete` if `greedy`) on an
/// observation about `obs_dim` long; a success writes an action below
/// `actions`. Returns the status and, after a real success, the action
/// (`None` if its slot was NULL or misaligned).
///
/// # Safety
/// A verb's (see the module).
pub unsafe fn act_discrete(
    h: *mut rlc_agent,
    greedy: bool,
    real: bool,
    obs_dim: usize,
    actions: u32,
    inp: &mut Input<'_>,
    call: &mut Call,
) -> (rlc_status, Option<u32>) {
    let (obs, len) = call.floats(inp, obs_dim);
    let out = call.out::<u32>(inp);
    // Safety: see the module.
    unsafe {
        let s = if greedy {
            rlc_agent_act_greedy_discrete(h, obs, len, out)
        } else {
            rlc_agent_act_discrete(h, obs, len, out)
        };
        if !(real && s == rlc_status::RLC_OK) {
            return (s, None);
        }
        let a = read_out(out);
        if let Some(a) = a {
            assert!(a < actions, "action {a} of {actions}");
        }
        (s, a)
    }
}

/// `rlc_agent_q_values` of an observation about `obs_dim` long, into an
/// output array about `actions` long.
///
/// # Safety
/// A verb's (see the module).
pub unsafe fn q_values(
    h: *mut rlc_agent,
    obs_dim: usize,
    actions: u32,
    inp: &mut Input<'_>,
    call: &mut Call,
) -> rlc_status {
    let (obs, len) = call.floats(inp, obs_dim);
    let (q, q_len) = call.out_near::<f32>(inp, actions as usize);
    // Safety: see the module.
    unsafe { rlc_agent_q_values(h, obs, len, q, q_len) }
}

/// The output array of [`act_continuous`].
#[derive(Clone, Copy)]
pub enum ActionLen {
    /// About `n` values long; a success must have been told exactly `n`
    /// (asserted before the action is read).
    Exactly(usize),
    /// About `n` values long, the length a success was told not checked.
    About(usize),
}

/// `rlc_agent_act_continuous` (`act_greedy_continuous` if `greedy`) on an
/// observation about `obs_dim` long, into an output array of `out`.
/// Returns the status and, after a real success, the action written (as
/// many values as the call was told); its bounds are the caller's to check.
///
/// # Safety
/// A verb's (see the module).
pub unsafe fn act_continuous(
    h: *mut rlc_agent,
    greedy: bool,
    real: bool,
    obs_dim: usize,
    out: ActionLen,
    inp: &mut Input<'_>,
    call: &mut Call,
) -> (rlc_status, Option<Vec<f32>>) {
    let (ActionLen::Exactly(n) | ActionLen::About(n)) = out;
    let (obs, len) = call.floats(inp, obs_dim);
    let (p, p_len) = call.out_near::<f32>(inp, n);
    // Safety: see the module.
    unsafe {
        let s = if greedy {
            rlc_agent_act_greedy_continuous(h, obs, len, p, p_len)
        } else {
            rlc_agent_act_continuous(h, obs, len, p, p_len)
        };
        if !(real && s == rlc_status::RLC_OK) {
            return (s, None);
        }
        if let ActionLen::Exactly(n) = out {
            assert_eq!(p_len, n);
        }
        (s, Some(core::slice::from_raw_parts(p, p_len).to_vec()))
    }
}

/// `rlc_agent_observe_discrete` of a transition with observations about
/// `obs_dim` long and an action in `0..=max_action` (that is, sometimes
/// out of range when `max_action` is the action count). Returns the
/// status, the action and whether the transition ended the episode.
///
/// # Safety
/// A verb's (see the module).
pub unsafe fn observe_discrete(
    h: *mut rlc_agent,
    obs_dim: usize,
    max_action: u32,
    inp: &mut Input<'_>,
    call: &mut Call,
) -> (rlc_status, u32, bool) {
    let (obs, obs_len) = call.floats(inp, obs_dim);
    let (next, next_len) = call.floats(inp, obs_dim);
    let action = inp.u32_in(0, max_action);
    let reward = inp.float_in(-1.0, 1.0);
    let (terminated, truncated) = (inp.flag(), inp.flag());
    // Safety: see the module.
    let s = unsafe {
        rlc_agent_observe_discrete(
            h, obs, obs_len, action, reward, next, next_len, terminated, truncated,
        )
    };
    (s, action, terminated == 1 || truncated == 1)
}

/// How [`observe_continuous`] draws an action inside the box (7 in 8
/// transitions; the others carry any floats, of a length near the box's).
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum InBox {
    /// Each value uniform in `[low, high]`.
    Uniform,
    /// Each value `low` or `high` one time in 8 each, else uniform.
    WithCorners,
}

/// `rlc_agent_observe_continuous` of a transition with observations about
/// `obs_dim` long and an action mostly inside the box `[low, high]`
/// (drawn as `in_box` says). Returns the status and whether the
/// transition ended the episode.
///
/// # Safety
/// A verb's (see the module).
pub unsafe fn observe_continuous(
    h: *mut rlc_agent,
    obs_dim: usize,
    low: &[f32],
    high: &[f32],
    in_box: InBox,
    inp: &mut Input<'_>,
    call: &mut Call,
) -> (rlc_status, bool) {
    let (obs, obs_len) = call.floats(inp, obs_dim);
    let (next, next_len) = call.floats(inp, obs_dim);
    let action_len = inp.len_near(low.len());
    let mut action = floats(inp, action_len);
    if inp.chance(7, 8) {
        for ((a, &lo), &hi) in action.iter_mut().zip(low).zip(high) {
            let corner = match in_box {
                InBox::Uniform => 2,
                InBox::WithCorners => inp.below(8),
            };
            *a = match corner {
                0 => lo,
                1 => hi,
                _ => lo + (hi - lo) * inp.finite_in(0.0, 1.0),
            };
        }
    }
    let (a, a_len) = call.input(inp, &action);
    let reward = inp.float_in(-1.0, 1.0);
    let (terminated, truncated) = (inp.flag(), inp.flag());
    // Safety: see the module.
    let s = unsafe {
        rlc_agent_observe_continuous(
            h, obs, obs_len, a, a_len, reward, next, next_len, terminated, truncated,
        )
    };
    (s, terminated == 1 || truncated == 1)
}

/// `rlc_agent_counters` into an output slot; a real success writes the
/// model's counters (for the agents whose every counting verb the model
/// follows exactly).
///
/// # Safety
/// A verb's (see the module).
pub unsafe fn query_counters(
    h: *mut rlc_agent,
    real: bool,
    model: &rlc_counters,
    inp: &mut Input<'_>,
    call: &mut Call,
) -> rlc_status {
    let out = call.out::<rlc_counters>(inp);
    // Safety: see the module.
    unsafe {
        let s = rlc_agent_counters(h, out);
        if real && s == rlc_status::RLC_OK {
            if let Some(c) = read_out(out) {
                assert_eq!(c, *model);
            }
        }
        s
    }
}

/// A query writing one float (`rlc_agent_epsilon`, `rlc_sac_alpha`) into
/// an output slot; a real success writes it, and a value `check` accepts.
///
/// # Safety
/// A verb's (see the module).
pub unsafe fn query_rate(
    h: *mut rlc_agent,
    real: bool,
    query: QueryFn<f32>,
    check: fn(f32),
    inp: &mut Input<'_>,
    call: &mut Call,
) -> rlc_status {
    let out = call.out::<f32>(inp);
    // Safety: see the module.
    unsafe {
        let s = query(h, out);
        if real && s == rlc_status::RLC_OK {
            check(read_out(out).expect("valid on success"));
        }
        s
    }
}

/// The output buffer of [`Model::save_policy`].
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum PolicyBuffer {
    /// Near the size `rlc_agent_policy_saved_size` reports (asked first,
    /// on the live agent), which a success must have written.
    Sized,
    /// Near 1 KiB, whatever the policy's size.
    KiB,
}

/// What the model of an agent with a checkpoint keeps: its counters as
/// the verbs that succeeded moved them, the last checkpoint it saved and
/// the last policy it saved (for loads, intact or damaged; a policy is a
/// kind `rlc_agent_load` must refuse; empty for an agent that saves none).
#[derive(Default)]
pub struct Model {
    pub counters: rlc_counters,
    pub saved: Vec<u8>,
    pub policy: Vec<u8>,
}

impl Model {
    /// After a real successful observe: one step, `updates` updates, an
    /// episode if `ended`; the agent's counters are the model's.
    ///
    /// # Safety
    /// `h` is the live agent.
    pub unsafe fn observed(&mut self, h: *mut rlc_agent, ended: bool, updates: u64) {
        self.counters.steps += 1;
        self.counters.updates += updates;
        self.counters.episodes += u64::from(ended);
        // Safety: the caller's.
        assert_eq!(unsafe { counters(h) }, self.counters);
    }

    /// `rlc_agent_train_when_due` of an agent whose updates may be refused
    /// as diverged (DQN, DDPG, TD3, SAC): updates and loss in output slots.
    /// A refused update changed nothing and is still due, so asking again
    /// is refused again, changing nothing; the updates before it in the
    /// same call stay applied (hence `Subject::partial`). A success writes
    /// the updates it ran and a finite loss, 0 if none ran.
    ///
    /// # Safety
    /// A verb's (see the module).
    pub unsafe fn train_when_due(
        &mut self,
        h: *mut rlc_agent,
        real: bool,
        inp: &mut Input<'_>,
        call: &mut Call,
    ) -> rlc_status {
        let updates = call.out::<u32>(inp);
        let loss = call.out::<f32>(inp);
        // Safety: see the module.
        unsafe {
            let before = real.then(|| checkpoint(h));
            let s = rlc_agent_train_when_due(h, updates, loss);
            if let (Some(before), rlc_status::RLC_ERR_DIVERGED) = (before, s) {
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
    }

    /// `rlc_agent_end_episode`: a real success counts an episode, and the
    /// agent's counters are the model's.
    ///
    /// # Safety
    /// A verb's (see the module).
    pub unsafe fn end_episode(&mut self, h: *mut rlc_agent, real: bool) -> rlc_status {
        // Safety: see the module.
        unsafe {
            let s = rlc_agent_end_episode(h);
            if real && s == rlc_status::RLC_OK {
                self.counters.episodes += 1;
                assert_eq!(counters(h), self.counters);
            }
            s
        }
    }

    /// `rlc_agent_save` into a buffer near the checkpoint's size (64 bytes
    /// on a handle that is not the live agent's); a real success writes
    /// exactly the checkpoint, valid as `kind`, which the model keeps.
    ///
    /// # Safety
    /// A verb's (see the module).
    pub unsafe fn save(
        &mut self,
        h: *mut rlc_agent,
        real: bool,
        kind: u32,
        inp: &mut Input<'_>,
        call: &mut Call,
    ) -> rlc_status {
        // Safety: see the module.
        unsafe {
            let expected = if real { checkpoint(h).len() } else { 64 };
            let (out, out_len) = call.out_near::<u8>(inp, expected);
            let written = call.out::<usize>(inp);
            let s = rlc_agent_save(h, out, out_len, written);
            if real && s == rlc_status::RLC_OK {
                let n = read_out(written).expect("valid on success");
                assert_eq!(n, expected);
                let bytes = core::slice::from_raw_parts(out, n).to_vec();
                saved::assert_valid(&bytes, kind);
                self.saved = bytes;
            }
            s
        }
    }

    /// `rlc_agent_load` of the last checkpoint saved, intact or damaged,
    /// the last policy saved, or any bytes ([`saved::damaged`]): damaged
    /// bytes must be refused; after a real success the model takes the
    /// loaded counters.
    ///
    /// # Safety
    /// A verb's (see the module).
    pub unsafe fn load(
        &mut self,
        h: *mut rlc_agent,
        real: bool,
        inp: &mut Input<'_>,
        call: &mut Call,
    ) -> rlc_status {
        let (bytes, must_fail) = saved::damaged(inp, &self.saved, &self.policy);
        let (p, len) = call.input(inp, &bytes);
        // Safety: see the module.
        unsafe {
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
    }

    /// `rlc_agent_save_policy` into a buffer of `buffer`; a real success
    /// writes a valid policy, which the model keeps.
    ///
    /// # Safety
    /// A verb's (see the module).
    pub unsafe fn save_policy(
        &mut self,
        h: *mut rlc_agent,
        real: bool,
        buffer: PolicyBuffer,
        inp: &mut Input<'_>,
        call: &mut Call,
    ) -> rlc_status {
        // Safety: see the module.
        unsafe {
            let expected = if real && buffer == PolicyBuffer::Sized {
                let mut n = 0;
                assert_eq!(rlc_agent_policy_saved_size(h, &mut n), rlc_status::RLC_OK);
                n
            } else {
                1024
            };
            let (out, out_len) = call.out_near::<u8>(inp, expected);
            let written = call.out::<usize>(inp);
            let s = rlc_agent_save_policy(h, out, out_len, written);
            if real && s == rlc_status::RLC_OK {
                let n = read_out(written).expect("valid on success");
                if buffer == PolicyBuffer::Sized {
                    assert_eq!(n, expected);
                }
                let bytes = core::slice::from_raw_parts(out, n).to_vec();
                saved::assert_valid(&bytes, RLC_SAVED_POLICY);
                self.policy = bytes;
            }
            s
        }
    }
}
