//! DDPG, TD3 and SAC checkpoints: everything that an actor-critic agent's
//! future depends on, so that an agent loaded from a checkpoint continues
//! bit for bit as the saved one would have.
//!
//! Saved, in this order: the actor (as the policy section, so that the
//! checkpoint also loads as an inference-only policy), its target (DDPG,
//! TD3) and its optimizer state; each critic (its shape and parameters),
//! its target and its optimizer state (one critic for DDPG, two for TD3 and
//! SAC); the counters, pending updates, generator, and the Ornstein–
//! Uhlenbeck noise state (DDPG, TD3) or `ln α` and its optimizer state
//! (SAC); the replay, its actions in the normalised units `[−1, 1]`. Not
//! saved: the hyperparameters (learning rates, noise, γ, τ, the action
//! bounds, …), which come from the configuration of the agent loaded into,
//! the scratch buffers, and the last actor loss (a diagnostic, cleared on
//! load). Resumption is bit-exact when the configuration is the one the
//! checkpoint was trained with.

use super::bytes::{check_f32s, read_f32s, Reader, Writer};
use super::components::{
    copy_prefix, expect_size, optimizer_code, optimizer_payload, read_optimizer, read_replay,
    read_target, replay_payload, target_payload, write_optimizer, write_replay, write_target,
    SavedClock, SavedReplayColumns, CLOCK_LEN,
};
use super::policy::{self, PolicySection};
use super::{
    check_room, container_len, open, section, tag, write_crc, write_header, write_section_header,
    SavedKind, SavedReplay,
};
use crate::agents::actor::MAX_ACTION_DIM;
use crate::agents::ddpg::Ddpg;
use crate::agents::off_policy::{ActorCritic, Trained};
use crate::agents::sac::Sac;
use crate::agents::td3::Td3;
use crate::nn::{CriticShape, MlpRef, MlpShape};
use crate::replay::ReplayShape;
use crate::Error;

/// Critic form codes in the critic section.
const CONCAT: u32 = 0;
const BRANCHED: u32 = 1;

/// Sections of a checkpoint of `kind` (an actor-critic kind).
pub(super) const fn sections(kind: SavedKind) -> u32 {
    match kind {
        // policy, target, optimizer; critic, target, optimizer; state; replay
        SavedKind::DdpgCheckpoint => 8,
        // the same with a second critic, target and optimizer
        SavedKind::Td3Checkpoint => 11,
        // SAC's actor has no target
        SavedKind::SacCheckpoint => 10,
        _ => 0,
    }
}

/// The sizes a checkpoint must match, from the agent's configuration.
#[derive(Clone, Copy)]
struct Shapes {
    kind: SavedKind,
    actor: MlpShape,
    critic: CriticShape,
    optimizer_code: u32,
    capacity: usize,
    action_dim: usize,
}

/// What the agents' saved states differ in: DDPG's and TD3's noise process,
/// SAC's entropy coefficient.
#[derive(Clone, Copy)]
enum Extra {
    /// The Ornstein–Uhlenbeck state (the first `action_dim` values).
    Noise([f32; MAX_ACTION_DIM]),
    /// `ln α`, its optimizer's step count and state.
    Alpha {
        log_alpha: f32,
        steps: u32,
        state: [f32; 2],
    },
}

/// An agent as a checkpoint sees it, for saving: the shared parts and
/// what only it has.
struct Parts<'s, 'a> {
    shapes: Shapes,
    ac: &'s ActorCritic<'a>,
    extra: Extra,
}

/// An agent as a checkpoint sees it, for loading.
struct PartsMut<'s, 'a> {
    shapes: Shapes,
    ac: &'s mut ActorCritic<'a>,
    noise: Option<&'s mut [f32; MAX_ACTION_DIM]>,
    alpha: Option<(&'s mut f32, &'s mut u32, &'s mut [f32; 2])>,
}

/// Bytes of the critic section's payload: form, state_dim, the parts'
/// descriptors, the parameter count, the parameters.
const fn critic_payload(shape: &CriticShape) -> usize {
    let descriptors = match shape {
        CriticShape::Concat { trunk, .. } => policy::shape_len(trunk),
        CriticShape::Branched {
            state,
            action,
            trunk,
        } => policy::shape_len(state) + policy::shape_len(action) + policy::shape_len(trunk),
    };
    8 + descriptors + 4 + 4 * shape.param_count()
}

/// Bytes of the state section's payload: the clock (steps, episodes,
/// updates, pending updates, replay capacity, the generator), then the
/// noise state (its length and values) or SAC's `ln α`, step count and
/// state.
const fn state_payload(extra: &Extra, action_dim: usize) -> usize {
    let tail = match extra {
        Extra::Noise(_) => 4 + 4 * action_dim,
        Extra::Alpha { .. } => 4 + 12,
    };
    CLOCK_LEN + tail
}

const fn too_large() -> Error {
    Error::InvalidConfig {
        field: "replay_capacity",
        reason: "a checkpoint this large exceeds the format's 4 GiB",
    }
}

impl Parts<'_, '_> {
    fn nets(&self) -> impl Iterator<Item = &Trained<'_>> {
        let ac = self.ac;
        [&ac.actor, &ac.critic1]
            .into_iter()
            .chain(ac.critic2.as_ref())
    }

    fn saved_len(&self) -> Result<usize, Error> {
        let s = &self.shapes;
        let mut payloads = [0usize; 11];
        let mut n = 0;
        let mut push = |len: usize| {
            if let Some(slot) = payloads.get_mut(n) {
                *slot = len;
                n += 1;
            }
        };
        push(policy::payload_len(&s.actor));
        for (i, net) in self.nets().enumerate() {
            if i > 0 {
                push(critic_payload(&s.critic));
            }
            if !net.target.is_empty() {
                push(target_payload(net.target.len()));
            }
            push(optimizer_payload(net.state.len()));
        }
        push(state_payload(&self.extra, s.action_dim));
        push(replay_payload(&self.ac.experience.replay).ok_or_else(too_large)?);
        let used = payloads.get(..n).unwrap_or(&[]);
        container_len(used).ok_or_else(too_large)
    }

    fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
        let total = self.saved_len()?;
        check_room(out, total)?;
        let s = &self.shapes;
        for net in self.nets() {
            for values in [&*net.params, &*net.target, &*net.state] {
                crate::error::check_finite("agent state", values)?;
            }
        }
        let mut w = Writer::new(out);
        write_header(&mut w, s.kind, total, sections(s.kind))?;
        let code = s.optimizer_code;
        for (i, net) in self.nets().enumerate() {
            if i == 0 {
                policy::write_section(&mut w, &MlpRef::new(&s.actor, net.params)?)?;
            } else {
                write_critic(&mut w, &s.critic, net.params)?;
            }
            if !net.target.is_empty() {
                write_target(&mut w, net.target)?;
            }
            write_optimizer(&mut w, code, net.steps, net.state)?;
        }

        let e = &self.ac.experience;
        write_section_header(
            &mut w,
            tag::AC_STATE,
            state_payload(&self.extra, s.action_dim),
        )?;
        SavedClock::write(&mut w, &e.counters, e.pending, s.capacity, &self.ac.rng)?;
        match &self.extra {
            Extra::Noise(ou) => {
                w.size(s.action_dim)?;
                w.f32s(ou.get(..s.action_dim).unwrap_or(&[]))?;
            }
            Extra::Alpha {
                log_alpha,
                steps,
                state,
            } => {
                w.u32(*steps)?;
                w.f32(*log_alpha)?;
                w.f32s(state)?;
            }
        }

        write_replay(&mut w, &e.replay)?;
        write_crc(&mut w)
    }
}

/// Writes the critic section: the shape and the parameters.
fn write_critic(w: &mut Writer<'_>, shape: &CriticShape, params: &[f32]) -> Result<(), Error> {
    write_section_header(w, tag::CRITIC, critic_payload(shape))?;
    match shape {
        CriticShape::Concat { state_dim, trunk } => {
            w.u32(CONCAT)?;
            w.size(*state_dim)?;
            policy::write_shape(w, trunk)?;
        }
        CriticShape::Branched {
            state,
            action,
            trunk,
        } => {
            w.u32(BRANCHED)?;
            w.size(state.inputs())?;
            policy::write_shape(w, state)?;
            policy::write_shape(w, action)?;
            policy::write_shape(w, trunk)?;
        }
    }
    w.size(params.len())?;
    w.f32s(params)
}

/// Reads a critic section: the (valid) shape and its parameters as bytes.
fn read_critic<'b>(body: &mut Reader<'b>) -> Result<(CriticShape, &'b [u8]), Error> {
    let mut r = section(body, tag::CRITIC)?;
    let form = r.u32()?;
    let state_dim = r.size()?;
    let shape = match form {
        CONCAT => CriticShape::Concat {
            state_dim,
            trunk: policy::read_shape(&mut r)?,
        },
        BRANCHED => {
            let (state, action, trunk) = (
                policy::read_shape(&mut r)?,
                policy::read_shape(&mut r)?,
                policy::read_shape(&mut r)?,
            );
            if state.inputs() != state_dim {
                return Err(Error::Corrupt("critic state dimension"));
            }
            CriticShape::Branched {
                state,
                action,
                trunk,
            }
        }
        _ => return Err(Error::Corrupt("unknown critic form")),
    };
    shape
        .validate()
        .map_err(|_| Error::Corrupt("invalid critic shape"))?;
    expect_size(&mut r, shape.param_count(), "critic parameter count")?;
    let params = r.f32_bytes(shape.param_count())?;
    r.finish("critic section length")?;
    Ok((shape, params))
}

/// A trained network's saved arrays, as (finite) bytes.
#[derive(Clone, Copy)]
struct NetBytes<'b> {
    params: &'b [u8],
    target: &'b [u8],
    steps: u32,
    state: &'b [u8],
}

/// Reads a network's target (if `has_target`) and optimizer sections;
/// every network's optimizer must have the first one's code.
fn read_training<'b>(
    body: &mut Reader<'b>,
    params: &'b [u8],
    has_target: bool,
    optimizer: &mut Option<u32>,
) -> Result<NetBytes<'b>, Error> {
    let count = params.len() / 4;
    check_f32s(params)?;
    let target = if has_target {
        read_target(body, count)?
    } else {
        &[]
    };
    let saved = read_optimizer(body, Some(count))?;
    if optimizer.is_some_and(|c| c != saved.code) {
        return Err(Error::Corrupt("optimizer codes differ"));
    }
    *optimizer = Some(saved.code);
    Ok(NetBytes {
        params,
        target,
        steps: saved.steps,
        state: saved.state,
    })
}

/// A checkpoint's sections after the policy, checked for internal
/// consistency; the arrays still as (finite) bytes.
pub(super) struct Checkpoint<'b> {
    critic: CriticShape,
    optimizer_code: u32,
    actor: NetBytes<'b>,
    critics: [Option<NetBytes<'b>>; 2],
    clock: SavedClock,
    /// The noise state or `ln α` and its optimizer state, as bytes.
    extra_floats: &'b [u8],
    alpha_steps: u32,
    replay: SavedReplayColumns<'b>,
}

impl<'b> Checkpoint<'b> {
    /// The replay memory it holds.
    pub(super) fn replay(&self) -> SavedReplay {
        SavedReplay {
            capacity: self.clock.capacity,
            len: self.replay.len,
            prioritized: false,
        }
    }

    /// Parses the sections of a `kind` checkpoint after its policy section
    /// (the actor).
    // Not inlined: `rlc_saved_inspect` calls every kind's parse from one
    // function, whose stack frame would otherwise hold all of them at once
    // (2.6 KB instead of 1.3 on a Cortex-M4).
    #[inline(never)]
    pub(super) fn parse(
        body: &mut Reader<'b>,
        kind: SavedKind,
        actor: &PolicySection<'b>,
    ) -> Result<Self, Error> {
        let is_sac = kind == SavedKind::SacCheckpoint;
        let outputs = actor.shape.outputs();
        let action_dim = if is_sac { outputs / 2 } else { outputs };
        if action_dim == 0 || action_dim > MAX_ACTION_DIM || (is_sac && !outputs.is_multiple_of(2))
        {
            return Err(Error::Corrupt("actor outputs"));
        }
        let mut optimizer = None;
        let actor_bytes = read_training(body, actor.params, !is_sac, &mut optimizer)?;
        let (critic, params) = read_critic(body)?;
        let first = read_training(body, params, true, &mut optimizer)?;
        let second = if kind == SavedKind::DdpgCheckpoint {
            None
        } else {
            let (shape, params) = read_critic(body)?;
            if shape != critic {
                return Err(Error::Corrupt("critic shapes differ"));
            }
            Some(read_training(body, params, true, &mut optimizer)?)
        };
        if critic.state_dim() != actor.shape.inputs() || critic.action_dim() != action_dim {
            return Err(Error::Corrupt("critic and actor sizes differ"));
        }

        let mut r = section(body, tag::AC_STATE)?;
        let clock = SavedClock::read(&mut r)?;
        let (alpha_steps, extra_floats) = if is_sac {
            let steps = r.u32()?;
            (steps, r.f32_bytes(3)?)
        } else {
            expect_size(&mut r, action_dim, "noise dimensions")?;
            (0, r.f32_bytes(action_dim)?)
        };
        r.finish("state section length")?;
        check_f32s(extra_floats)?;

        let replay_shape = ReplayShape {
            capacity: clock.capacity,
            obs_dim: actor.shape.inputs(),
            action_dim,
        };
        // Stored normalised.
        let replay = read_replay(body, replay_shape, |a| (-1.0..=1.0).contains(&a))?;
        Ok(Self {
            critic,
            optimizer_code: optimizer.unwrap_or(0),
            actor: actor_bytes,
            critics: [Some(first), second],
            clock,
            extra_floats,
            alpha_steps,
            replay,
        })
    }
}

impl PartsMut<'_, '_> {
    /// Restores a checkpoint; every check runs before anything is written.
    fn load(self, bytes: &[u8]) -> Result<(), Error> {
        let s = self.shapes;
        let mut saved = open(bytes)?;
        if saved.kind != s.kind {
            return Err(Error::WrongKind);
        }
        let policy = policy::read_section(&mut saved.body)?;
        let c = Checkpoint::parse(&mut saved.body, s.kind, &policy)?;
        saved.body.finish("bytes after the last section")?;
        if policy.shape != s.actor
            || c.critic != s.critic
            || c.optimizer_code != s.optimizer_code
            || c.clock.capacity != s.capacity
        {
            return Err(Error::ShapeMismatch);
        }

        // Every size matches the agent's buffers now (the shapes, the
        // optimizer kind and the capacity fix them), so none of the copies
        // below can fail halfway.
        let ac = self.ac;
        let nets = [
            (&mut ac.actor, Some(c.actor)),
            (&mut ac.critic1, c.critics[0]),
        ]
        .into_iter()
        .chain(ac.critic2.as_mut().zip(Some(c.critics[1])));
        for (net, saved_net) in nets {
            let b = saved_net.ok_or(Error::ShapeMismatch)?;
            read_f32s(b.params, net.params)?;
            read_f32s(b.target, net.target)?;
            read_f32s(b.state, net.state)?;
            net.steps = b.steps;
        }
        let ad = s.action_dim;
        let e = &mut ac.experience;
        c.replay.restore(&mut e.replay)?;
        e.counters = c.clock.counters;
        e.pending = c.clock.pending;
        ac.rng = c.clock.rng;
        if let Some(ou) = self.noise {
            *ou = [0.0; MAX_ACTION_DIM];
            copy_prefix(c.extra_floats, ou, ad)?;
        }
        if let Some((log_alpha, steps, state)) = self.alpha {
            let mut floats = [0.0; 3];
            read_f32s(c.extra_floats, &mut floats)?;
            let [ln, s0, s1] = floats;
            *log_alpha = ln;
            *state = [s0, s1];
            *steps = c.alpha_steps;
        }
        ac.actor_loss = None;
        Ok(())
    }
}

/// The agents' checkpoint methods, each over [`Parts`] and [`PartsMut`].
macro_rules! checkpoint_methods {
    ($agent:ident, $example:literal) => {
        impl<'a> $agent<'a> {
            /// Bytes of this agent's checkpoint now (it grows with the
            /// replay until the replay is full). Refused if it would exceed
            /// the format's 4 GiB.
            pub fn saved_len(&self) -> Result<usize, Error> {
                self.parts().saved_len()
            }

            /// Saves a checkpoint (see the [module
            /// documentation](crate::persist)) to the front of `out`, which
            /// needs `saved_len` bytes; returns the bytes written. `out` is
            /// untouched on failure.
            ///
            #[doc = $example]
            pub fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
                self.parts().save(out)
            }

            /// Restores a checkpoint made by `save`. The agent's
            /// configuration must have the checkpoint's actor and critic
            /// shapes, optimizer kind and replay capacity, else
            /// [`Error::ShapeMismatch`]; any other kind of saved object is
            /// refused with [`Error::WrongKind`]. Every check runs before
            /// anything is written: on failure the agent is unchanged.
            pub fn load(&mut self, bytes: &[u8]) -> Result<(), Error> {
                self.parts_mut().load(bytes)
            }
        }
    };
}

fn shapes_of(
    kind: SavedKind,
    actor: MlpShape,
    critic: CriticShape,
    optimizer: &crate::optim::Optimizer,
    capacity: usize,
    action_dim: usize,
) -> Shapes {
    Shapes {
        kind,
        actor,
        critic,
        optimizer_code: optimizer_code(optimizer),
        capacity,
        action_dim,
    }
}

impl<'a> Ddpg<'a> {
    // DDPG is the TD3 update with one critic: its parts are TD3's, under
    // its own kind.
    fn parts(&self) -> Parts<'_, 'a> {
        let mut parts = self.td3.parts();
        parts.shapes.kind = SavedKind::DdpgCheckpoint;
        parts
    }

    fn parts_mut(&mut self) -> PartsMut<'_, 'a> {
        let mut parts = self.td3.parts_mut();
        parts.shapes.kind = SavedKind::DdpgCheckpoint;
        parts
    }
}

impl<'a> Td3<'a> {
    fn shapes(&self) -> Shapes {
        let c = self.config();
        let (kind, dim) = (SavedKind::Td3Checkpoint, c.action_dim());
        shapes_of(
            kind,
            c.actor,
            c.critic,
            &c.optimizer,
            c.replay_capacity,
            dim,
        )
    }

    fn parts(&self) -> Parts<'_, 'a> {
        Parts {
            shapes: self.shapes(),
            ac: &self.ac,
            extra: Extra::Noise(self.noise.ou),
        }
    }

    fn parts_mut(&mut self) -> PartsMut<'_, 'a> {
        PartsMut {
            shapes: self.shapes(),
            ac: &mut self.ac,
            noise: Some(&mut self.noise.ou),
            alpha: None,
        }
    }
}

impl<'a> Sac<'a> {
    fn shapes(&self) -> Shapes {
        let c = self.config();
        let (kind, dim) = (SavedKind::SacCheckpoint, c.action_dim());
        shapes_of(
            kind,
            c.actor,
            c.critic,
            &c.optimizer,
            c.replay_capacity,
            dim,
        )
    }

    fn parts(&self) -> Parts<'_, 'a> {
        Parts {
            shapes: self.shapes(),
            ac: &self.ac,
            extra: Extra::Alpha {
                log_alpha: self.log_alpha,
                steps: self.alpha_steps,
                state: self.alpha_state,
            },
        }
    }

    fn parts_mut(&mut self) -> PartsMut<'_, 'a> {
        PartsMut {
            shapes: self.shapes(),
            ac: &mut self.ac,
            noise: None,
            alpha: Some((
                &mut self.log_alpha,
                &mut self.alpha_steps,
                &mut self.alpha_state,
            )),
        }
    }
}

checkpoint_methods!(
    Ddpg,
    r#"```
use rlcore::agents::ddpg::{Ddpg, DdpgConfig};
use rlcore::agents::Transition;
let cfg = DdpgConfig { replay_capacity: 200, batch_size: 8, learning_starts: 8, ..DdpgConfig::default() };
let (mut mem_a, mut mem_b) = (vec![0.0; Ddpg::mem_len(&cfg)], vec![0.0; Ddpg::mem_len(&cfg)]);
let mut a = Ddpg::new(cfg, &mut mem_a, 1)?;
let mut torque = [0.0];
for i in 0..10 {
    let obs = [1.0, 0.0, i as f32 * 0.1];
    a.act(&obs, &mut torque)?;
    a.observe(&Transition { obs: &obs, action: &torque[..], reward: -1.0, next_obs: &obs, terminated: false, truncated: false })?;
    a.train_when_due()?;
}
let mut bytes = vec![0u8; a.saved_len()?];
a.save(&mut bytes)?;
let mut b = Ddpg::new(cfg, &mut mem_b, 99)?; // another seed: everything is replaced
b.load(&bytes)?;
assert_eq!(a.actor_params(), b.actor_params());
let (mut ta, mut tb) = ([0.0], [0.0]);
a.act(&[0.5, 0.5, 0.0], &mut ta)?;
b.act(&[0.5, 0.5, 0.0], &mut tb)?;
assert_eq!(ta, tb); // the same noise draw: the generator was restored
# Ok::<(), rlcore::Error>(())
```"#
);
checkpoint_methods!(
    Td3,
    r#"```
use rlcore::agents::td3::{Td3, Td3Config};
use rlcore::persist::{inspect, SavedKind};
let cfg = Td3Config { replay_capacity: 100, batch_size: 10, ..Td3Config::default() };
let mut mem = vec![0.0; Td3::mem_len(&cfg)];
let agent = Td3::new(cfg, &mut mem, 1)?;
let mut bytes = vec![0u8; agent.saved_len()?];
agent.save(&mut bytes)?;
assert_eq!(inspect(&bytes)?.kind, SavedKind::Td3Checkpoint);
# Ok::<(), rlcore::Error>(())
```"#
);
checkpoint_methods!(
    Sac,
    r#"```
use rlcore::agents::sac::{Sac, SacConfig};
use rlcore::persist::load_policy;
let cfg = SacConfig { replay_capacity: 100, batch_size: 10, ..SacConfig::default() };
let mut mem = vec![0.0; Sac::mem_len(&cfg)];
let agent = Sac::new(cfg, &mut mem, 1)?;
let mut bytes = vec![0u8; agent.saved_len()?];
agent.save(&mut bytes)?;
// The policy network alone loads from the checkpoint, as from a policy.
let mut actor = vec![0.0; cfg.actor.param_count()];
load_policy(&bytes, &cfg.actor, &mut actor)?;
assert_eq!(actor, agent.actor_params());
# Ok::<(), rlcore::Error>(())
```"#
);

#[cfg(test)]
mod tests {
    use super::super::{inspect, load_policy, policy_saved_len, save_policy};
    use super::*;
    use crate::agents::actor::ActionBounds;
    use crate::agents::ddpg::DdpgConfig;
    use crate::agents::noise::{Exploration, NoiseProcess};
    use crate::agents::sac::SacConfig;
    use crate::agents::td3::Td3Config;
    use crate::agents::{Checkpoint, ContinuousAgent, Transition};
    use crate::nn::Activation::{Linear, Relu, Tanh};
    use crate::{Clock, Schedule};
    use std::vec;
    use std::vec::Vec;

    const OBS: usize = 3;

    fn bounds() -> ActionBounds {
        ActionBounds::new(&[-2.0, 0.0], &[2.0, 1.0]).unwrap()
    }

    fn critic() -> CriticShape {
        CriticShape::Concat {
            state_dim: OBS,
            trunk: MlpShape::new(OBS + 2).dense(8, Relu).dense(1, Linear),
        }
    }

    fn branched() -> CriticShape {
        CriticShape::Branched {
            state: MlpShape::new(OBS).dense(4, Relu),
            action: MlpShape::new(2).dense(4, Relu),
            trunk: MlpShape::new(8).dense(6, Relu).dense(1, Linear),
        }
    }

    /// DDPG with Ornstein–Uhlenbeck noise, whose state must survive.
    fn ddpg_config() -> DdpgConfig {
        DdpgConfig {
            actor: MlpShape::new(OBS).dense(8, Relu).dense(2, Tanh),
            critic: branched(),
            action_bounds: bounds(),
            replay_capacity: 50,
            batch_size: 8,
            learning_starts: 8,
            random_steps: 5,
            actor_learning_rate: Schedule::Constant(1e-3),
            critic_learning_rate: Schedule::Constant(1e-3),
            learning_rate_clock: Clock::Steps,
            exploration: Exploration {
                noise: NoiseProcess::OrnsteinUhlenbeck {
                    theta: 0.15,
                    std_dev: 0.3,
                    dt: 0.1,
                },
                ..Exploration::gaussian(0.0)
            },
            ..DdpgConfig::default()
        }
    }

    fn td3_config() -> Td3Config {
        Td3Config {
            actor: MlpShape::new(OBS).dense(8, Relu).dense(2, Tanh),
            critic: critic(),
            action_bounds: bounds(),
            replay_capacity: 50,
            batch_size: 8,
            learning_starts: 8,
            random_steps: 5,
            policy_delay: 3,
            ..Td3Config::default()
        }
    }

    fn sac_config() -> SacConfig {
        SacConfig {
            actor: MlpShape::new(OBS).dense(8, Relu).dense(4, Linear),
            critic: critic(),
            action_bounds: bounds(),
            replay_capacity: 50,
            batch_size: 8,
            learning_starts: 8,
            random_steps: 5,
            target_update_every: 2,
            ..SacConfig::default()
        }
    }

    /// The tests' object-safe view of the contract, so that one closure
    /// takes each of the three agents.
    trait Agent {
        fn act(&mut self, obs: &[f32], action: &mut [f32]);
        fn observe(&mut self, t: &Transition<'_, &[f32]>);
        fn train(&mut self) -> Option<f32>;
        fn saved_len(&self) -> usize;
        fn save(&self, out: &mut [u8]) -> usize;
        fn load(&mut self, bytes: &[u8]) -> Result<(), Error>;
        fn actor(&self) -> (&MlpShape, &[f32]);
    }

    impl<'m, A: ContinuousAgent<'m> + Checkpoint> Agent for A {
        fn act(&mut self, obs: &[f32], action: &mut [f32]) {
            ContinuousAgent::act(self, obs, action).unwrap()
        }
        fn observe(&mut self, t: &Transition<'_, &[f32]>) {
            ContinuousAgent::observe(self, t).unwrap()
        }
        fn train(&mut self) -> Option<f32> {
            crate::agents::Agent::train_when_due(self).unwrap()
        }
        fn saved_len(&self) -> usize {
            Checkpoint::saved_len(self).unwrap()
        }
        fn save(&self, out: &mut [u8]) -> usize {
            Checkpoint::save(self, out).unwrap()
        }
        fn load(&mut self, bytes: &[u8]) -> Result<(), Error> {
            Checkpoint::load(self, bytes)
        }
        fn actor(&self) -> (&MlpShape, &[f32]) {
            self.policy()
                .expect("an actor-critic's policy is its actor")
        }
    }

    /// `steps` transitions of a deterministic toy environment, in episodes
    /// ended by termination or truncation; returns the bits of the actions
    /// and losses.
    fn run(agent: &mut dyn Agent, start: u32, steps: u32) -> Vec<u32> {
        let mut trace = Vec::new();
        for i in start..start + steps {
            let obs = [(i % 7) as f32 * 0.1, (i % 3) as f32, -0.5];
            let next = [((i + 1) % 7) as f32 * 0.1, ((i + 1) % 3) as f32, -0.5];
            let mut action = [0.0; 2];
            agent.act(&obs, &mut action);
            agent.observe(&Transition {
                obs: &obs,
                action: &action[..],
                reward: -action[0].abs() + action[1] - obs[0],
                next_obs: &next,
                terminated: i % 11 == 10,
                truncated: i % 13 == 12,
            });
            trace.extend(action.iter().map(|a| a.to_bits()));
            if let Some(loss) = agent.train() {
                trace.push(loss.to_bits());
            }
        }
        trace
    }

    fn checkpoint(agent: &dyn Agent) -> Vec<u8> {
        let mut bytes = vec![0u8; agent.saved_len()];
        assert_eq!(agent.save(&mut bytes), bytes.len());
        bytes
    }

    /// Makes two agents of each kind over fresh memory (seeds `seed` and
    /// 99) and hands them to `f` with the checkpoint kind.
    fn with_pairs(seed: u64, mut f: impl FnMut(SavedKind, &mut dyn Agent, &mut dyn Agent)) {
        let (d, t, s) = (ddpg_config(), td3_config(), sac_config());
        let (mut m1, mut m2) = (vec![0.0; Ddpg::mem_len(&d)], vec![0.0; Ddpg::mem_len(&d)]);
        let (mut a, mut b) = (
            Ddpg::new(d, &mut m1, seed).unwrap(),
            Ddpg::new(d, &mut m2, 99).unwrap(),
        );
        f(SavedKind::DdpgCheckpoint, &mut a, &mut b);
        let (mut m1, mut m2) = (vec![0.0; Td3::mem_len(&t)], vec![0.0; Td3::mem_len(&t)]);
        let (mut a, mut b) = (
            Td3::new(t, &mut m1, seed).unwrap(),
            Td3::new(t, &mut m2, 99).unwrap(),
        );
        f(SavedKind::Td3Checkpoint, &mut a, &mut b);
        let (mut m1, mut m2) = (vec![0.0; Sac::mem_len(&s)], vec![0.0; Sac::mem_len(&s)]);
        let (mut a, mut b) = (
            Sac::new(s, &mut m1, seed).unwrap(),
            Sac::new(s, &mut m2, 99).unwrap(),
        );
        f(SavedKind::SacCheckpoint, &mut a, &mut b);
    }

    /// Saved during the random phase, before and after the replay wraps:
    /// the loaded agent continues with the same actions and losses, bit for
    /// bit, as the original, and saves the same bytes.
    #[test]
    fn resumption_is_bit_exact() {
        for before in [3, 20, 80] {
            with_pairs(3, |kind, a, b| {
                run(a, 0, before);
                let bytes = checkpoint(a);
                let info = inspect(&bytes).unwrap();
                assert_eq!((info.kind, info.len), (kind, bytes.len()));
                assert_eq!(info.shape, *a.actor().0);
                // Every step observes one transition into 50 slots.
                let replay = SavedReplay {
                    capacity: 50,
                    len: (before as usize).min(50),
                    prioritized: false,
                };
                assert_eq!(info.replay, Some(replay), "{kind:?} {before}");
                b.load(&bytes).unwrap();
                assert_eq!(checkpoint(b), bytes, "{kind:?}");
                assert_eq!(run(a, before, 60), run(b, before, 60), "{kind:?} {before}");
                assert_eq!(checkpoint(a), checkpoint(b));
            });
        }
    }

    #[test]
    fn checkpoints_load_as_policies_and_nothing_else_loads_as_them() {
        let mut saved: Vec<(SavedKind, Vec<u8>)> = Vec::new();
        with_pairs(5, |kind, a, b| {
            run(a, 0, 30);
            let bytes = checkpoint(a);
            let (shape, params) = a.actor();
            let mut loaded = vec![0.0; shape.param_count()];
            load_policy(&bytes, shape, &mut loaded).unwrap();
            assert_eq!(loaded, params);
            // The actor alone is a policy, not a checkpoint.
            let mut policy = vec![0u8; policy_saved_len(shape)];
            save_policy(MlpRef::new(shape, params).unwrap(), &mut policy).unwrap();
            assert_eq!(b.load(&policy), Err(Error::WrongKind));
            // Nor is another agent's checkpoint.
            for (other, bytes) in &saved {
                assert_ne!(*other, kind);
                assert_eq!(b.load(bytes), Err(Error::WrongKind));
            }
            saved.push((kind, bytes));
        });
        assert_eq!(saved.len(), 3);
    }

    /// Rewrites the CRC after a deliberate edit.
    fn reseal(bytes: &mut [u8]) {
        let n = bytes.len();
        let crc = super::super::crc32(&bytes[..n - 4]);
        bytes[n - 4..].copy_from_slice(&crc.to_le_bytes());
    }

    #[test]
    fn faults_are_refused_and_the_agent_unchanged() {
        with_pairs(6, |kind, a, b| {
            run(a, 0, 30);
            run(b, 0, 10);
            let bytes = checkpoint(a);
            let before = checkpoint(b);
            let mut refused = |bytes: &[u8]| {
                let r = b.load(bytes);
                assert_eq!(checkpoint(b), before, "{kind:?}");
                r
            };
            assert_eq!(
                refused(&bytes[..bytes.len() - 1]),
                Err(Error::Corrupt("truncated"))
            );
            for at in (0..bytes.len()).step_by(29) {
                let mut damaged = bytes.clone();
                damaged[at] ^= 0x10;
                assert!(refused(&damaged).is_err(), "{kind:?} byte {at}");
            }
            // A stored action outside [−1, 1], resealed: corrupt, not loaded.
            let mut damaged = bytes.clone();
            let n = damaged.len();
            let last_action = n - 4 - 4 * 30 * 2 - 4 * 2;
            damaged[last_action..last_action + 4].copy_from_slice(&1.5f32.to_le_bytes());
            reseal(&mut damaged);
            assert_eq!(refused(&damaged), Err(Error::Corrupt("replay action")));
            // Another format version, resealed.
            let mut damaged = bytes.clone();
            damaged[8] = 2;
            reseal(&mut damaged);
            assert_eq!(refused(&damaged), Err(Error::Version));
        });
    }

    /// Another capacity, another critic, another optimizer kind: shape
    /// mismatches, the agent unchanged.
    #[test]
    fn other_sizes_are_shape_mismatches() {
        let cfg = td3_config();
        let mut mem = vec![0.0; Td3::mem_len(&cfg)];
        let mut a = Td3::new(cfg, &mut mem, 1).unwrap();
        run(&mut a, 0, 20);
        let bytes = checkpoint(&a);
        let others = [
            Td3Config {
                replay_capacity: 51,
                ..cfg
            },
            Td3Config {
                critic: CriticShape::Concat {
                    state_dim: OBS,
                    trunk: MlpShape::new(OBS + 2).dense(9, Relu).dense(1, Linear),
                },
                ..cfg
            },
            Td3Config {
                optimizer: crate::optim::Optimizer::Sgd(crate::optim::SgdConfig::default()),
                ..cfg
            },
        ];
        for other in others {
            let mut mem_b = vec![0.0; Td3::mem_len(&other)];
            let mut b = Td3::new(other, &mut mem_b, 2).unwrap();
            let before = checkpoint(&b);
            assert_eq!(b.load(&bytes), Err(Error::ShapeMismatch));
            assert_eq!(checkpoint(&b), before);
        }
    }

    /// A fixed α of 0 (valid: no entropy bonus) saves, inspects and loads
    /// like any other, and the loaded agent continues bit for bit (found by
    /// the `ffi_actor_critic` fuzz target: ln 0 = −∞ went into the
    /// checkpoint, which `inspect` and `load` then refused).
    #[test]
    fn a_fixed_alpha_of_zero_saves_and_loads() {
        use crate::agents::sac::EntropyCoefficient;
        let cfg = SacConfig {
            entropy: EntropyCoefficient::Fixed(0.0),
            ..sac_config()
        };
        let (mut m1, mut m2) = (vec![0.0; Sac::mem_len(&cfg)], vec![0.0; Sac::mem_len(&cfg)]);
        let mut a = Sac::new(cfg, &mut m1, 4).unwrap();
        let mut b = Sac::new(cfg, &mut m2, 5).unwrap();
        for steps in [0, 20] {
            run(&mut a, 0, steps);
            let bytes = checkpoint(&a);
            let info = inspect(&bytes).unwrap();
            assert_eq!(info.kind, SavedKind::SacCheckpoint);
            b.load(&bytes).unwrap();
            assert_eq!(checkpoint(&b), bytes);
            assert_eq!(run(&mut a, 20, 30), run(&mut b, 20, 30));
            assert_eq!((a.alpha(), b.alpha()), (0.0, 0.0));
        }
    }
}
