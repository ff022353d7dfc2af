//! One [`Subject`](crate::driver::Subject) per object type of the C API.
//!
//! To add an agent: a file here with its config drawn
//! from the fuzzer (start from `rlc_<agent>_config_default`, then
//! [`network`] for each network and small replay and batch sizes), its
//! operations (the verbs, with arguments from [`Call`](crate::call::Call);
//! the `rlc_agent_*` verbs every agent shares, with their checks, are in
//! [`verbs`], called from each subject's match arms), its state (its
//! checkpoint if it has one, else its parameters and counters), then
//! `fuzz_targets/ffi_<agent>.rs` calling `driver::run::<Agent>(data)` and
//! a `[[bin]]` entry in `Cargo.toml`; [`random::Continuous`] shows the
//! verbs of a continuous-action agent.
//! DDPG, TD3 and SAC share one subject ([`actor_critic::ActorCritic`]) and
//! one target (`ffi_actor_critic`, the first byte picks the agent).

pub mod actor_critic;
pub mod dqn;
pub mod mlp;
pub mod ppo;
pub mod random;
pub mod sarsa;
pub mod verbs;

use rlcore::ffi::*;

use crate::input::Input;

/// A network config: `inputs` inputs (usually), 1 to 3 small layers, the
/// last with `outputs` units (usually) and, if `linear_output`, usually a
/// linear activation; sometimes unknown codes, bad limits, dropout, any
/// sizes.
pub fn network(
    inp: &mut Input<'_>,
    base: rlc_mlp_config,
    inputs: u32,
    outputs: u32,
    linear_output: bool,
) -> rlc_mlp_config {
    let mut c = base;
    c.inputs = inp.u32_in(inputs, inputs);
    c.layer_count = inp.u32_in(1, 3);
    let count = (c.layer_count as usize).min(RLC_MAX_LAYERS);
    for (i, layer) in c.layers.iter_mut().enumerate().take(count) {
        let last = i + 1 == count;
        layer.units = if last {
            inp.u32_in(outputs, outputs)
        } else {
            inp.u32_in(1, 8)
        };
        layer.activation = if last && linear_output && !inp.chance(1, 16) {
            RLC_ACTIVATION_LINEAR
        } else {
            inp.u32_in(0, 6)
        };
        layer.init = inp.u32_in(0, 2);
        layer.init_limit = inp.float_in(0.01, 1.0);
        layer.dropout = if inp.chance(1, 8) {
            inp.float_in(0.0, 0.9)
        } else {
            0.0
        };
    }
    c
}

/// A schedule: kind and clock mostly valid, values in `[lo, hi]`.
pub fn schedule(inp: &mut Input<'_>, base: rlc_schedule, lo: f32, hi: f32) -> rlc_schedule {
    if inp.chance(1, 4) {
        return base;
    }
    rlc_schedule {
        kind: inp.u32_in(0, 2),
        clock: inp.u32_in(0, 1),
        start: inp.float_in(lo, hi),
        end: inp.float_in(lo, hi),
        steps: inp.u32_in(0, 50),
        decay: inp.float_in(0.5, 1.0),
    }
}

/// An optimizer: Adam or SGD, mostly the defaults, sometimes any values.
pub fn optimizer(inp: &mut Input<'_>, base: rlc_optimizer) -> rlc_optimizer {
    let mut o = base;
    o.kind = inp.u32_in(0, 1);
    if inp.chance(1, 4) {
        o.beta1 = inp.float_in(0.0, 0.99);
        o.beta2 = inp.float_in(0.0, 0.999);
        o.eps = inp.float_in(1e-8, 1e-2);
        o.weight_decay = inp.float_in(0.0, 0.1);
        o.momentum = inp.float_in(0.0, 0.99);
        o.nesterov = inp.flag();
    }
    o
}

/// A count from a config field, for sizing the model's buffers: exact for
/// the valid configs that live objects have (every size is at most 2¹⁶,
/// and the objects fit in `driver::MAX_MEM`), bounded for the invalid
/// ones that calls on memory without an object use.
pub fn small(value: u32) -> usize {
    (value as usize).min(1 << 20)
}
