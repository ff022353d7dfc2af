//! `rlc_ddpg_*`, `rlc_td3_*` and `rlc_sac_*`: every entry point, with small
//! actors, critics (concatenated and branched) and replays so that
//! training, saving and loading happen within a few calls.
//!
//! The three agents share the `rlc_agent_*` verbs (`src/ffi/agent.rs`),
//! so one subject, [`ActorCritic`], drives them all; an [`Agent`] names the
//! entry points one agent has of its own and draws the fields of its config
//! that the others do not have.

use core::ffi::c_void;
use core::marker::PhantomData;

use rlcore::ffi::*;

use super::verbs::{self, checkpoint, ActionLen, InBox, Model, PolicyBuffer, QueryFn};
use super::{network, optimizer, schedule, small};
use crate::call::{read_out, Call};
use crate::driver::Subject;
use crate::input::Input;

/// One agent of the three: its config, the entry points of its own (the
/// shared `rlc_agent_*` verbs are called through [`verbs`]) and its config
/// fields.
pub trait Agent {
    /// Its `#[repr(C)]` config.
    type Config: Copy + core::fmt::Debug;
    /// `RLC_SAVED_<AGENT>_CHECKPOINT`.
    const SAVED_KIND: u32;
    /// The actor's outputs per action dimension (DDPG, TD3: 1, tanh; SAC:
    /// 2, linear: means and log standard deviations).
    const ACTOR_OUTPUTS_PER_DIM: u32;

    const CONFIG_DEFAULT: unsafe extern "C" fn(*mut Self::Config) -> rlc_status;
    const MEM_SIZE: unsafe extern "C" fn(
        *const Self::Config,
        *mut usize,
        *mut usize,
    ) -> rlc_status;
    const INIT: unsafe extern "C" fn(
        *const Self::Config,
        u64,
        *mut c_void,
        usize,
        *mut *mut rlc_agent,
    ) -> rlc_status;
    /// DDPG, TD3: ε; SAC: α.
    const RATE: QueryFn<f32>;
    const CONFIG_OF: QueryFn<Self::Config>;

    /// The fields the three share.
    fn common(c: &mut Self::Config) -> Common<'_>;
    /// Draws the fields of this agent alone.
    fn specific(inp: &mut Input<'_>, c: &mut Self::Config);
    /// Checks the value `RATE` wrote.
    fn check_rate(value: f32);
}

/// Mutable references to the config fields DDPG, TD3 and SAC share.
pub struct Common<'a> {
    pub actor: &'a mut rlc_mlp_config,
    pub critic: &'a mut rlc_critic_config,
    pub action_bounds: &'a mut rlc_action_bounds,
    pub replay_capacity: &'a mut u32,
    pub batch_size: &'a mut u32,
    pub gamma: &'a mut f32,
    pub tau: &'a mut f32,
    pub optimizer: &'a mut rlc_optimizer,
    pub actor_learning_rate: &'a mut rlc_schedule,
    pub critic_learning_rate: &'a mut rlc_schedule,
    pub learning_starts: &'a mut u32,
    pub random_steps: &'a mut u32,
    pub train_every: &'a mut u32,
    pub gradient_steps: &'a mut u32,
    pub max_grad_norm: &'a mut f32,
}

/// A learning-rate schedule on `clock` (mostly: the schedules of one agent
/// must share their clock, so a different one is refused).
fn learning_rate(inp: &mut Input<'_>, base: rlc_schedule, clock: u32) -> rlc_schedule {
    let mut s = schedule(inp, base, 0.0, 0.1);
    if !inp.chance(1, 16) {
        s.clock = clock;
    }
    s
}

/// Draws the shared fields: `obs` observations, `dims` action dimensions
/// (mostly), a concatenated or branched critic.
fn draw_common<A: Agent>(inp: &mut Input<'_>, c: &mut A::Config) {
    let f = A::common(c);
    let obs = inp.range(1, 4);
    let dims = inp.range(1, 3);

    let outputs = dims * A::ACTOR_OUTPUTS_PER_DIM;
    let deterministic = A::ACTOR_OUTPUTS_PER_DIM == 1;
    *f.actor = network(inp, *f.actor, obs, outputs, !deterministic);
    if deterministic {
        // A tanh output layer, mostly.
        let last = (f.actor.layer_count as usize).clamp(1, RLC_MAX_LAYERS) - 1;
        if !inp.chance(1, 16) {
            f.actor.layers[last].activation = RLC_ACTIVATION_TANH;
        }
    }

    f.critic.form = inp.u32_in(0, 1);
    if f.critic.form == RLC_CRITIC_BRANCHED {
        let state_out = inp.range(1, 4);
        let action_out = inp.range(1, 4);
        f.critic.state = network(inp, f.critic.state, obs, state_out, false);
        f.critic.action = network(inp, f.critic.action, dims, action_out, false);
        f.critic.trunk = network(inp, f.critic.trunk, state_out + action_out, 1, true);
        f.critic.state_dim = inp.u32_in(obs, obs); // ignored
    } else {
        f.critic.trunk = network(inp, f.critic.trunk, obs + dims, 1, true);
        f.critic.state_dim = inp.u32_in(obs, obs);
    }

    f.action_bounds.dims = inp.u32_in(dims, dims);
    for d in 0..RLC_MAX_ACTOR_ACTION_DIMS {
        f.action_bounds.low[d] = inp.float_in(-3.0, -0.01);
        f.action_bounds.high[d] = inp.float_in(0.01, 3.0);
    }

    *f.replay_capacity = inp.u32_in(1, 48);
    *f.batch_size = inp.u32_in(1, (*f.replay_capacity).clamp(1, 16));
    *f.gamma = inp.float_in(0.0, 1.0);
    *f.tau = inp.float_in(0.0, 1.0);
    *f.optimizer = optimizer(inp, *f.optimizer);
    *f.actor_learning_rate = schedule(inp, *f.actor_learning_rate, 0.0, 0.1);
    let clock = f.actor_learning_rate.clock;
    *f.critic_learning_rate = learning_rate(inp, *f.critic_learning_rate, clock);
    *f.learning_starts = inp.u32_in(0, 24);
    *f.random_steps = inp.u32_in(0, 8);
    *f.train_every = inp.u32_in(1, 3);
    *f.gradient_steps = inp.count_in(1, 3);
    *f.max_grad_norm = if inp.chance(1, 2) {
        0.0
    } else {
        inp.float_in(0.0, 5.0)
    };
}

/// DDPG's and TD3's exploration.
fn exploration(inp: &mut Input<'_>, base: rlc_exploration) -> rlc_exploration {
    rlc_exploration {
        noise: inp.u32_in(0, 2),
        std_dev: inp.float_in(0.0, 1.0),
        theta: inp.float_in(0.0, 1.0),
        dt: inp.float_in(0.001, 0.1),
        epsilon: schedule(inp, base.epsilon, 0.0, 1.0),
        epsilon_use: inp.u32_in(0, 1),
    }
}

macro_rules! common_fields {
    ($c:expr) => {
        Common {
            actor: &mut $c.actor,
            critic: &mut $c.critic,
            action_bounds: &mut $c.action_bounds,
            replay_capacity: &mut $c.replay_capacity,
            batch_size: &mut $c.batch_size,
            gamma: &mut $c.gamma,
            tau: &mut $c.tau,
            optimizer: &mut $c.optimizer,
            actor_learning_rate: &mut $c.actor_learning_rate,
            critic_learning_rate: &mut $c.critic_learning_rate,
            learning_starts: &mut $c.learning_starts,
            random_steps: &mut $c.random_steps,
            train_every: &mut $c.train_every,
            gradient_steps: &mut $c.gradient_steps,
            max_grad_norm: &mut $c.max_grad_norm,
        }
    };
}

/// DDPG.
pub struct DdpgApi;
/// TD3.
pub struct Td3Api;
/// SAC.
pub struct SacApi;

impl Agent for DdpgApi {
    type Config = rlc_ddpg_config;
    const SAVED_KIND: u32 = RLC_SAVED_DDPG_CHECKPOINT;
    const ACTOR_OUTPUTS_PER_DIM: u32 = 1;
    const CONFIG_DEFAULT: unsafe extern "C" fn(*mut rlc_ddpg_config) -> rlc_status =
        rlc_ddpg_config_default;
    const MEM_SIZE: unsafe extern "C" fn(
        *const rlc_ddpg_config,
        *mut usize,
        *mut usize,
    ) -> rlc_status = rlc_ddpg_mem_size;
    const INIT: unsafe extern "C" fn(
        *const rlc_ddpg_config,
        u64,
        *mut c_void,
        usize,
        *mut *mut rlc_agent,
    ) -> rlc_status = rlc_ddpg_init;
    const RATE: QueryFn<f32> = rlc_agent_epsilon;
    const CONFIG_OF: QueryFn<rlc_ddpg_config> = rlc_ddpg_config_of;

    fn common(c: &mut rlc_ddpg_config) -> Common<'_> {
        common_fields!(c)
    }

    fn specific(inp: &mut Input<'_>, c: &mut rlc_ddpg_config) {
        c.exploration = exploration(inp, c.exploration);
        c.loss = inp.u32_in(0, 1);
        c.huber_delta = inp.float_in(0.1, 2.0);
    }

    fn check_rate(e: f32) {
        verbs::check_epsilon(e);
    }
}

impl Agent for Td3Api {
    type Config = rlc_td3_config;
    const SAVED_KIND: u32 = RLC_SAVED_TD3_CHECKPOINT;
    const ACTOR_OUTPUTS_PER_DIM: u32 = 1;
    const CONFIG_DEFAULT: unsafe extern "C" fn(*mut rlc_td3_config) -> rlc_status =
        rlc_td3_config_default;
    const MEM_SIZE: unsafe extern "C" fn(
        *const rlc_td3_config,
        *mut usize,
        *mut usize,
    ) -> rlc_status = rlc_td3_mem_size;
    const INIT: unsafe extern "C" fn(
        *const rlc_td3_config,
        u64,
        *mut c_void,
        usize,
        *mut *mut rlc_agent,
    ) -> rlc_status = rlc_td3_init;
    const RATE: QueryFn<f32> = rlc_agent_epsilon;
    const CONFIG_OF: QueryFn<rlc_td3_config> = rlc_td3_config_of;

    fn common(c: &mut rlc_td3_config) -> Common<'_> {
        common_fields!(c)
    }

    fn specific(inp: &mut Input<'_>, c: &mut rlc_td3_config) {
        c.exploration = exploration(inp, c.exploration);
        c.policy_delay = inp.u32_in(1, 3);
        c.target_noise = inp.float_in(0.0, 0.5);
        c.target_noise_clip = inp.float_in(0.0, 1.0);
        c.loss = inp.u32_in(0, 1);
        c.huber_delta = inp.float_in(0.1, 2.0);
    }

    fn check_rate(e: f32) {
        verbs::check_epsilon(e);
    }
}

impl Agent for SacApi {
    type Config = rlc_sac_config;
    const SAVED_KIND: u32 = RLC_SAVED_SAC_CHECKPOINT;
    const ACTOR_OUTPUTS_PER_DIM: u32 = 2;
    const CONFIG_DEFAULT: unsafe extern "C" fn(*mut rlc_sac_config) -> rlc_status =
        rlc_sac_config_default;
    const MEM_SIZE: unsafe extern "C" fn(
        *const rlc_sac_config,
        *mut usize,
        *mut usize,
    ) -> rlc_status = rlc_sac_mem_size;
    const INIT: unsafe extern "C" fn(
        *const rlc_sac_config,
        u64,
        *mut c_void,
        usize,
        *mut *mut rlc_agent,
    ) -> rlc_status = rlc_sac_init;
    const RATE: QueryFn<f32> = rlc_sac_alpha;
    const CONFIG_OF: QueryFn<rlc_sac_config> = rlc_sac_config_of;

    fn common(c: &mut rlc_sac_config) -> Common<'_> {
        common_fields!(c)
    }

    fn specific(inp: &mut Input<'_>, c: &mut rlc_sac_config) {
        let clock = c.actor_learning_rate.clock;
        c.alpha_learning_rate = learning_rate(inp, c.alpha_learning_rate, clock);
        c.entropy = inp.u32_in(0, 1);
        c.alpha = inp.float_in(0.01, 1.0);
        c.auto_target_entropy = inp.flag();
        c.target_entropy = inp.float_in(-3.0, 0.0);
        c.target_update_every = inp.u32_in(1, 3);
    }

    fn check_rate(alpha: f32) {
        assert!(alpha.is_finite() && alpha >= 0.0, "alpha {alpha}");
    }
}

/// The model of a live DDPG, TD3 or SAC agent.
pub struct ActorCritic<A: Agent> {
    obs_dim: usize,
    low: Vec<f32>,
    high: Vec<f32>,
    /// `mem_size` of its config (`None` for the calls on memory without an
    /// object, whose config may be invalid).
    mem_size: Option<usize>,
    model: Model,
    agent: PhantomData<A>,
}

/// A DDPG subject.
pub type Ddpg = ActorCritic<DdpgApi>;
/// A TD3 subject.
pub type Td3 = ActorCritic<Td3Api>;
/// A SAC subject.
pub type Sac = ActorCritic<SacApi>;

fn mem_size_of<A: Agent>(c: &A::Config) -> Option<usize> {
    let (mut size, mut align) = (0, 0);
    // Safety: live locals.
    let s = unsafe { (A::MEM_SIZE)(c, &mut size, &mut align) };
    (s == rlc_status::RLC_OK).then_some(size)
}

impl<A: Agent> ActorCritic<A> {
    /// An action the agent wrote: finite, within the bounds.
    fn check_action(&self, action: &[f32]) {
        assert_eq!(action.len(), self.low.len());
        for ((&a, &lo), &hi) in action.iter().zip(&self.low).zip(&self.high) {
            assert!(lo <= a && a <= hi, "action {a} outside [{lo}, {hi}]");
        }
    }
}

impl<A: Agent> Subject for ActorCritic<A> {
    type Config = A::Config;
    type Handle = rlc_agent;

    fn config(inp: &mut Input<'_>) -> A::Config {
        let mut c = unsafe {
            let mut c = core::mem::MaybeUninit::<A::Config>::zeroed();
            // Safety: a live local.
            assert_eq!((A::CONFIG_DEFAULT)(c.as_mut_ptr()), rlc_status::RLC_OK);
            c.assume_init()
        };
        draw_common::<A>(inp, &mut c);
        A::specific(inp, &mut c);
        c
    }

    unsafe fn mem_size(c: *const A::Config, size: *mut usize, align: *mut usize) -> rlc_status {
        // Safety: forwarded.
        unsafe { (A::MEM_SIZE)(c, size, align) }
    }

    unsafe fn init(
        c: *const A::Config,
        seed: u64,
        mem: *mut c_void,
        len: usize,
        out: *mut *mut rlc_agent,
    ) -> rlc_status {
        // Safety: forwarded.
        unsafe { (A::INIT)(c, seed, mem, len, out) }
    }

    fn new(c: &A::Config) -> Self {
        let mut copy = *c;
        let f = A::common(&mut copy);
        let dims = small(f.action_bounds.dims).min(RLC_MAX_ACTOR_ACTION_DIMS);
        Self {
            obs_dim: small(f.actor.inputs),
            low: f.action_bounds.low[..dims].to_vec(),
            high: f.action_bounds.high[..dims].to_vec(),
            mem_size: mem_size_of::<A>(c),
            model: Model::default(),
            agent: PhantomData,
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
        let dims = self.low.len();
        let model = &mut self.model;
        // Safety (every call below): the handle is the driver's, each
        // pointer from `call` is NULL, misaligned or valid for its length.
        unsafe {
            match op {
                0..=2 => {
                    let greedy = op != 0;
                    // The greedy action draws nothing: the agent is unchanged.
                    let before = (real && greedy).then(|| checkpoint(h));
                    let out = ActionLen::Exactly(dims);
                    let (s, a) =
                        verbs::act_continuous(h, greedy, real, self.obs_dim, out, inp, call);
                    if let Some(a) = a {
                        self.check_action(&a);
                    }
                    if let Some(before) = before {
                        assert!(checkpoint(h) == before, "act_greedy changed the agent");
                    }
                    s
                }
                3..=6 => {
                    // Actions inside the box mostly (its corners sometimes),
                    // else anything.
                    let (s, ended) = verbs::observe_continuous(
                        h,
                        self.obs_dim,
                        &self.low,
                        &self.high,
                        InBox::WithCorners,
                        inp,
                        call,
                    );
                    if real && s == rlc_status::RLC_OK {
                        model.observed(h, ended, 0);
                    }
                    s
                }
                7 | 8 => model.train_when_due(h, real, inp, call),
                9 => model.end_episode(h, real),
                10 => verbs::query_counters(h, real, &model.counters, inp, call),
                11 => verbs::query_rate(h, real, A::RATE, A::check_rate, inp, call),
                12 => {
                    let out = call.out::<A::Config>(inp);
                    let s = (A::CONFIG_OF)(h, out);
                    if real && s == rlc_status::RLC_OK {
                        // The config it reports makes an agent of its size.
                        let c = read_out(out).expect("valid on success");
                        assert_eq!(mem_size_of::<A>(&c), self.mem_size, "config_of");
                    }
                    s
                }
                13 => rlc_agent_saved_size(h, call.out(inp)),
                14 => model.save(h, real, A::SAVED_KIND, inp, call),
                15 => model.load(h, real, inp, call),
                16 => rlc_agent_policy_saved_size(h, call.out(inp)),
                _ => model.save_policy(h, real, PolicyBuffer::Sized, inp, call),
            }
        }
    }

    unsafe fn state(&mut self, h: *mut rlc_agent) -> Vec<u8> {
        // Safety: the live agent.
        unsafe { checkpoint(h) }
    }

    unsafe fn check(&mut self, h: *mut rlc_agent) {
        // Safety: the live agent.
        unsafe { verbs::check_reload(h, A::SAVED_KIND) };
    }
}
