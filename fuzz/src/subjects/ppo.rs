//! `rlc_ppo_*` with the `rlc_agent_*` verbs: categorical and Gaussian
//! policies, small networks and rollouts (so that updates, saves and loads
//! happen within a few calls), observation normalisation on or off, and
//! transitions that mostly carry the action just drawn (PPO refuses any
//! other) and sometimes not.

use core::ffi::c_void;

use rlcore::ffi::*;

use super::verbs::{self, checkpoint, counters, ActionLen, Model, PolicyBuffer};
use super::{network, schedule, small};
use crate::call::{read_out, Call};
use crate::driver::Subject;
use crate::input::Input;

/// The model of a live PPO agent.
pub struct Ppo {
    obs_dim: usize,
    gaussian: bool,
    /// Actions (categorical) or dimensions (Gaussian).
    actions: u32,
    low: Vec<f32>,
    high: Vec<f32>,
    /// The last action drawn, to observe it back.
    last: Vec<f32>,
    model: Model,
}

impl Subject for Ppo {
    type Config = rlc_ppo_config;
    type Handle = rlc_agent;

    fn config(inp: &mut Input<'_>) -> rlc_ppo_config {
        let mut c = unsafe {
            let mut c = core::mem::MaybeUninit::<rlc_ppo_config>::zeroed();
            // Safety: a live local.
            assert_eq!(rlc_ppo_config_default(c.as_mut_ptr()), rlc_status::RLC_OK);
            c.assume_init()
        };
        let obs = inp.range(1, 4);
        c.policy = if inp.chance(1, 16) {
            inp.u32_in(0, 4)
        } else {
            inp.u32_in(0, 2)
        };
        let outputs = if c.policy == RLC_PPO_GAUSSIAN || c.policy == RLC_PPO_SQUASHED_GAUSSIAN {
            inp.range(1, 3)
        } else {
            inp.range(2, 4)
        };
        c.actor = network(inp, c.actor, obs, outputs, true);
        c.critic = network(inp, c.critic, obs, 1, true);
        c.action_bounds.dims = inp.u32_in(outputs, outputs);
        for i in 0..RLC_MAX_ACTOR_ACTION_DIMS.min(4) {
            c.action_bounds.low[i] = inp.float_in(-2.0, 0.0);
            c.action_bounds.high[i] = inp.float_in(0.1, 2.0);
        }
        c.log_std_init = inp.float_in(-1.0, 0.5);
        c.n_envs = inp.u32_in(1, 3);
        c.n_steps = inp.u32_in(1, 8);
        c.batch_size = inp.u32_in(1, c.n_envs.saturating_mul(c.n_steps).clamp(1, 24));
        c.n_epochs = inp.u32_in(1, 3);
        c.gamma = inp.float_in(0.0, 1.0);
        c.gae_lambda = inp.float_in(0.0, 1.0);
        c.clip_range = schedule(inp, c.clip_range, 0.05, 0.5);
        c.clip_range_vf = if inp.chance(1, 2) {
            0.0
        } else {
            inp.float_in(0.0, 1.0)
        };
        c.normalize_advantage = inp.flag();
        c.sde = inp.flag();
        c.sde_sample_freq = inp.u32_in(0, 5);
        // One network with the value as an extra last output.
        c.shared = inp.flag();
        if c.shared == 1 {
            let last = (c.actor.layer_count as usize).clamp(1, RLC_MAX_LAYERS) - 1;
            c.actor.layers[last].units = c.actor.layers[last].units.saturating_add(1);
        }
        c.ent_coef = inp.float_in(0.0, 0.1);
        c.vf_coef = inp.float_in(0.0, 1.0);
        c.max_grad_norm = inp.float_in(0.0, 2.0);
        c.target_kl = if inp.chance(1, 2) {
            0.0
        } else {
            inp.float_in(0.0, 0.1)
        };
        c.learning_rate = schedule(inp, c.learning_rate, 0.0, 0.05);
        c.obs_norm = inp.flag();
        c.obs_norm_clip = inp.float_in(0.5, 10.0);
        c.obs_norm_epsilon = inp.float_in(1e-8, 1e-2);
        // Drawn last, so the committed corpus decodes as before up to here.
        c.reward_norm = inp.flag();
        c.reward_norm_clip = inp.float_in(0.5, 10.0);
        c.reward_norm_epsilon = inp.float_in(1e-8, 1e-2);
        c
    }

    unsafe fn mem_size(
        c: *const rlc_ppo_config,
        size: *mut usize,
        align: *mut usize,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_ppo_mem_size(c, size, align) }
    }

    unsafe fn init(
        c: *const rlc_ppo_config,
        seed: u64,
        mem: *mut c_void,
        len: usize,
        out: *mut *mut rlc_agent,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { rlc_ppo_init(c, seed, mem, len, out) }
    }

    fn new(c: &rlc_ppo_config) -> Self {
        let count = (c.actor.layer_count as usize).clamp(1, RLC_MAX_LAYERS);
        let gaussian = c.policy == RLC_PPO_GAUSSIAN || c.policy == RLC_PPO_SQUASHED_GAUSSIAN;
        let units = c.actor.layers[count - 1].units;
        let actions = units.saturating_sub(u32::from(c.shared == 1)).min(1 << 20);
        let dims = if gaussian { small(actions) } else { 0 };
        let dims = dims.min(RLC_MAX_ACTOR_ACTION_DIMS);
        Self {
            obs_dim: small(c.actor.inputs),
            gaussian,
            actions,
            low: c.action_bounds.low[..dims].to_vec(),
            high: c.action_bounds.high[..dims].to_vec(),
            last: Vec::new(),
            model: Model::default(),
        }
    }

    const OPS: u32 = 17;

    fn mutates(op: u32) -> bool {
        matches!(op, 0 | 2 | 4..=9 | 14)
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
        let model = &mut self.model;
        // Safety (every call below): the handle is the driver's, each
        // pointer from `call` is NULL, misaligned or valid for its length.
        unsafe {
            match op {
                0 | 1 => {
                    let (s, a) = verbs::act_discrete(
                        h,
                        op == 1,
                        real,
                        self.obs_dim,
                        self.actions,
                        inp,
                        call,
                    );
                    if real && s == rlc_status::RLC_OK {
                        assert!(!self.gaussian, "a discrete action from a Gaussian PPO");
                        let a = a.expect("valid on success");
                        if op == 0 {
                            self.last = vec![a as f32];
                        }
                    }
                    s
                }
                2 | 3 => {
                    let out = ActionLen::About(dims.max(1));
                    let (s, a) =
                        verbs::act_continuous(h, op == 3, real, self.obs_dim, out, inp, call);
                    if let Some(a) = a {
                        assert!(self.gaussian, "a continuous action from a categorical PPO");
                        for (i, v) in a.iter().enumerate() {
                            assert!(
                                *v >= self.low[i] && *v <= self.high[i],
                                "action {v} outside [{}, {}]",
                                self.low[i],
                                self.high[i]
                            );
                        }
                        if op == 2 {
                            self.last = a;
                        }
                    }
                    s
                }
                4..=7 => {
                    let (obs, obs_len) = call.floats(inp, self.obs_dim);
                    let (next, next_len) = call.floats(inp, self.obs_dim);
                    let reward = inp.float_in(-1.0, 1.0);
                    let (terminated, truncated) = (inp.flag(), inp.flag());
                    // Mostly the action just drawn, else any.
                    let own = !self.last.is_empty() && !inp.chance(1, 8);
                    let s = if op <= 5 {
                        let action = if own {
                            self.last[0] as u32
                        } else {
                            inp.u32_in(0, self.actions.saturating_sub(1))
                        };
                        rlc_agent_observe_discrete(
                            h, obs, obs_len, action, reward, next, next_len, terminated, truncated,
                        )
                    } else {
                        let action: Vec<f32> = if own {
                            self.last.clone()
                        } else {
                            (0..dims)
                                .map(|i| inp.float_in(self.low[i], self.high[i]))
                                .collect()
                        };
                        let (a, a_len) = call.input(inp, &action);
                        rlc_agent_observe_continuous(
                            h, obs, obs_len, a, a_len, reward, next, next_len, terminated,
                            truncated,
                        )
                    };
                    if real && s == rlc_status::RLC_OK {
                        self.last.clear();
                        model.counters.steps += 1;
                        let now = counters(h);
                        assert_eq!(now.steps, model.counters.steps);
                        model.counters = now;
                    }
                    s
                }
                8 => {
                    let updates = call.out::<u32>(inp);
                    let loss = call.out::<f32>(inp);
                    let s = rlc_agent_train_when_due(h, updates, loss);
                    if real && s == rlc_status::RLC_OK {
                        let n = read_out(updates).expect("valid on success");
                        let l = read_out(loss).expect("valid on success");
                        assert!(l.is_finite(), "loss {l}");
                        model.counters.updates += u64::from(n);
                        assert_eq!(counters(h), model.counters);
                    }
                    s
                }
                9 => {
                    let s = rlc_agent_end_episode(h);
                    if real && s == rlc_status::RLC_OK {
                        model.counters = counters(h);
                    }
                    s
                }
                10 => rlc_agent_counters(h, call.out(inp)),
                11 => rlc_ppo_config_of(h, call.out(inp)),
                12 => rlc_agent_saved_size(h, call.out(inp)),
                13 => model.save(h, real, RLC_SAVED_PPO_CHECKPOINT, inp, call),
                14 => {
                    let s = model.load(h, real, inp, call);
                    if real && s == rlc_status::RLC_OK {
                        self.last.clear();
                    }
                    s
                }
                15 => rlc_agent_policy_saved_size(h, call.out(inp)),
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
        unsafe { verbs::check_reload(h, RLC_SAVED_PPO_CHECKPOINT) };
    }
}
