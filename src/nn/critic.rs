//! Two-input networks `Q(s, a)` for actor-critic agents.
//!
//! Two forms:
//! - [`CriticShape::Concat`]: one MLP over the concatenated input `[s, a]`
//!   (Fujimoto et al. 2018; Haarnoja et al. 2018);
//! - [`CriticShape::Branched`]: the seed project's critic (report §II.D.2)
//!   and Lillicrap et al. (2015, §7)'s layout: a state branch and an action
//!   branch whose outputs are concatenated and fed to a trunk.
//!
//! Both give `dQ/da`, which the deterministic policy gradient needs
//! (Silver et al. 2014; the seed's eq. 10).

use super::{MlpRef, MlpShape};
use crate::error::{check_len, check_min_len};
use crate::{Error, Rng};

/// The architecture of a critic.
///
/// ```
/// use rlcore::nn::{Activation::*, CriticShape, MlpShape};
/// // The seed's Pendulum critic: state 3 → 16 → 32, action 1 → 32, trunk 64 → 256 → 256 → 1.
/// let critic = CriticShape::Branched {
///     state: MlpShape::new(3).dense(16, Relu).dense(32, Relu),
///     action: MlpShape::new(1).dense(32, Relu),
///     trunk: MlpShape::new(64).dense(256, Relu).dense(256, Relu).dense(1, Linear),
/// };
/// assert!(critic.validate().is_ok());
/// assert_eq!((critic.state_dim(), critic.action_dim()), (3, 1));
/// ```
// The variants differ in size by two `MlpShape`s; a shape is a small value
// built once per agent, so boxing (impossible here anyway) would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CriticShape {
    /// `Q = trunk([s, a])`; the trunk's inputs are `state_dim + action_dim`.
    Concat {
        /// State dimension (the first inputs of the trunk).
        state_dim: usize,
        /// The network over `[s, a]`, with one output.
        trunk: MlpShape,
    },
    /// `Q = trunk([state(s), action(a)])`.
    Branched {
        /// The state branch.
        state: MlpShape,
        /// The action branch.
        action: MlpShape,
        /// The trunk over both branches' outputs, with one output.
        trunk: MlpShape,
    },
}

impl CriticShape {
    /// Checks the parts and that they fit together.
    pub fn validate(&self) -> Result<(), Error> {
        match self {
            CriticShape::Concat { state_dim, trunk } => {
                trunk.validate()?;
                if *state_dim == 0 || *state_dim >= trunk.inputs() {
                    return Err(Error::InvalidShape(
                        "a concatenated critic needs 0 < state_dim < trunk inputs",
                    ));
                }
            }
            CriticShape::Branched {
                state,
                action,
                trunk,
            } => {
                state.validate()?;
                action.validate()?;
                trunk.validate()?;
                if trunk.inputs() != state.outputs() + action.outputs() {
                    return Err(Error::InvalidShape(
                        "trunk inputs must equal state and action branch outputs together",
                    ));
                }
            }
        }
        if self.trunk().outputs() != 1 {
            return Err(Error::InvalidShape("a critic has one output"));
        }
        Ok(())
    }

    fn trunk(&self) -> &MlpShape {
        match self {
            CriticShape::Concat { trunk, .. } | CriticShape::Branched { trunk, .. } => trunk,
        }
    }

    /// State dimension.
    pub const fn state_dim(&self) -> usize {
        match self {
            CriticShape::Concat { state_dim, .. } => *state_dim,
            CriticShape::Branched { state, .. } => state.inputs(),
        }
    }

    /// Action dimension.
    pub const fn action_dim(&self) -> usize {
        match self {
            CriticShape::Concat { state_dim, trunk } => trunk.inputs() - *state_dim,
            CriticShape::Branched { action, .. } => action.inputs(),
        }
    }

    /// Total parameters: state branch, action branch, then trunk.
    pub const fn param_count(&self) -> usize {
        match self {
            CriticShape::Concat { trunk, .. } => trunk.param_count(),
            CriticShape::Branched {
                state,
                action,
                trunk,
            } => state.param_count() + action.param_count() + trunk.param_count(),
        }
    }

    /// Width of the trunk's input rows.
    const fn joint(&self) -> usize {
        match self {
            CriticShape::Concat { trunk, .. } | CriticShape::Branched { trunk, .. } => {
                trunk.inputs()
            }
        }
    }

    /// Length of the scratch for [`CriticShape::predict`] over `batch` rows.
    pub const fn scratch_len(&self, batch: usize) -> usize {
        let joint = batch * self.joint();
        match self {
            CriticShape::Concat { trunk, .. } => joint + trunk.scratch_len(batch),
            CriticShape::Branched {
                state,
                action,
                trunk,
            } => {
                let branches = batch * (state.outputs() + action.outputs());
                let mut inner = state.scratch_len(batch);
                if action.scratch_len(batch) > inner {
                    inner = action.scratch_len(batch);
                }
                if trunk.scratch_len(batch) > inner {
                    inner = trunk.scratch_len(batch);
                }
                joint + branches + inner
            }
        }
    }

    /// Length of the tape for [`CriticShape::forward_train`] and
    /// [`CriticShape::backward`] over `batch` rows.
    pub const fn tape_len(&self, batch: usize) -> usize {
        let joint = batch * self.joint();
        match self {
            // The joint input, its gradient, the trunk's tape.
            CriticShape::Concat { trunk, .. } => 2 * joint + trunk.tape_len(batch),
            // Plus each branch's tape and output gradient.
            CriticShape::Branched {
                state,
                action,
                trunk,
            } => {
                2 * joint
                    + trunk.tape_len(batch)
                    + state.tape_len(batch)
                    + action.tape_len(batch)
                    + batch * (state.outputs() + action.outputs())
            }
        }
    }

    /// Draws every part's parameters.
    pub fn init_params(&self, params: &mut [f32], rng: &mut Rng) -> Result<(), Error> {
        self.validate()?;
        check_len("params", self.param_count(), params.len())?;
        match self {
            CriticShape::Concat { trunk, .. } => trunk.init_params(params, rng),
            CriticShape::Branched {
                state,
                action,
                trunk,
            } => {
                let (ps, rest) = params.split_at_mut(state.param_count());
                let (pa, pt) = rest.split_at_mut(action.param_count());
                state.init_params(ps, rng)?;
                action.init_params(pa, rng)?;
                trunk.init_params(pt, rng)
            }
        }
    }

    fn check_io(
        &self,
        params: &[f32],
        states: &[f32],
        actions: &[f32],
        batch: usize,
    ) -> Result<(), Error> {
        self.validate()?;
        check_len("params", self.param_count(), params.len())?;
        check_len("states", batch * self.state_dim(), states.len())?;
        check_len("actions", batch * self.action_dim(), actions.len())
    }

    /// `Q(s, a)` for `batch` rows, into `q` (`batch` values).
    pub fn predict(
        &self,
        params: &[f32],
        states: &[f32],
        actions: &[f32],
        batch: usize,
        q: &mut [f32],
        scratch: &mut [f32],
    ) -> Result<(), Error> {
        self.check_io(params, states, actions, batch)?;
        check_len("q", batch, q.len())?;
        check_min_len("scratch", self.scratch_len(batch), scratch.len())?;
        let (joint, rest) = scratch.split_at_mut(batch * self.joint());
        match self {
            CriticShape::Concat { trunk, .. } => {
                interleave(states, actions, self.state_dim(), self.action_dim(), joint);
                MlpRef::new(trunk, params)?.predict(joint, batch, q, rest)
            }
            CriticShape::Branched {
                state,
                action,
                trunk,
            } => {
                let (ps, pa, pt) = split3(params, state, action);
                let (hs, rest) = rest.split_at_mut(batch * state.outputs());
                let (ha, rest) = rest.split_at_mut(batch * action.outputs());
                MlpRef::new(state, ps)?.predict(states, batch, hs, rest)?;
                MlpRef::new(action, pa)?.predict(actions, batch, ha, rest)?;
                interleave(hs, ha, state.outputs(), action.outputs(), joint);
                MlpRef::new(trunk, pt)?.predict(joint, batch, q, rest)
            }
        }
    }

    /// Forward pass for training; returns `Q` (`batch` values, in the tape).
    pub fn forward_train<'t>(
        &self,
        params: &[f32],
        states: &[f32],
        actions: &[f32],
        batch: usize,
        tape: &'t mut [f32],
    ) -> Result<&'t [f32], Error> {
        self.check_io(params, states, actions, batch)?;
        check_min_len("tape", self.tape_len(batch), tape.len())?;
        let joint_len = batch * self.joint();
        let (joint, rest) = tape.split_at_mut(joint_len);
        let (_grad_joint, rest) = rest.split_at_mut(joint_len);
        match self {
            CriticShape::Concat { trunk, .. } => {
                interleave(states, actions, self.state_dim(), self.action_dim(), joint);
                MlpRef::new(trunk, params)?.forward_train(joint, batch, rest, None)
            }
            CriticShape::Branched {
                state,
                action,
                trunk,
            } => {
                let (ps, pa, pt) = split3(params, state, action);
                let (trunk_tape, rest) = rest.split_at_mut(trunk.tape_len(batch));
                let (state_tape, rest) = rest.split_at_mut(state.tape_len(batch));
                let (action_tape, _) = rest.split_at_mut(action.tape_len(batch));
                let hs = MlpRef::new(state, ps)?.forward_train(states, batch, state_tape, None)?;
                let ha =
                    MlpRef::new(action, pa)?.forward_train(actions, batch, action_tape, None)?;
                interleave(hs, ha, state.outputs(), action.outputs(), joint);
                MlpRef::new(trunk, pt)?.forward_train(joint, batch, trunk_tape, None)
            }
        }
    }

    /// Backward pass after [`CriticShape::forward_train`] on the same
    /// inputs, with `grad_q = dL/dQ` (`batch` values): adds `dL/dθ` to
    /// `grads` if given, writes `dL/da` to `grad_actions` if given.
    #[allow(clippy::too_many_arguments)]
    pub fn backward(
        &self,
        params: &[f32],
        states: &[f32],
        actions: &[f32],
        batch: usize,
        tape: &mut [f32],
        grad_q: &[f32],
        grads: Option<&mut [f32]>,
        grad_actions: Option<&mut [f32]>,
    ) -> Result<(), Error> {
        self.check_io(params, states, actions, batch)?;
        check_min_len("tape", self.tape_len(batch), tape.len())?;
        check_len("grad_q", batch, grad_q.len())?;
        if let Some(g) = grads.as_deref() {
            check_len("grads", self.param_count(), g.len())?;
        }
        if let Some(g) = grad_actions.as_deref() {
            check_len("grad_actions", batch * self.action_dim(), g.len())?;
        }
        let joint_len = batch * self.joint();
        let (joint, rest) = tape.split_at_mut(joint_len);
        let (grad_joint, rest) = rest.split_at_mut(joint_len);
        let need_joint_grad =
            grad_actions.is_some() || matches!(self, CriticShape::Branched { .. });
        match self {
            CriticShape::Concat { trunk, .. } => {
                let net = MlpRef::new(trunk, params)?;
                net.backward(
                    joint,
                    batch,
                    rest,
                    grad_q,
                    grads,
                    need_joint_grad.then_some(&mut *grad_joint),
                )?;
                if let Some(ga) = grad_actions {
                    let (s, a) = (self.state_dim(), self.action_dim());
                    for (row, out) in grad_joint.chunks_exact(s + a).zip(ga.chunks_exact_mut(a)) {
                        out.copy_from_slice(&row[s..]);
                    }
                }
                Ok(())
            }
            CriticShape::Branched {
                state,
                action,
                trunk,
            } => {
                let (ps, pa, pt) = split3(params, state, action);
                let (trunk_tape, rest) = rest.split_at_mut(trunk.tape_len(batch));
                let (state_tape, rest) = rest.split_at_mut(state.tape_len(batch));
                let (action_tape, rest) = rest.split_at_mut(action.tape_len(batch));
                let (so, ao) = (state.outputs(), action.outputs());
                let (g_hs, rest) = rest.split_at_mut(batch * so);
                let g_ha = &mut rest[..batch * ao];
                let (gs, ga, gt) = match grads {
                    Some(g) => {
                        let (gs, rest) = g.split_at_mut(state.param_count());
                        let (ga, gt) = rest.split_at_mut(action.param_count());
                        (Some(gs), Some(ga), Some(gt))
                    }
                    None => (None, None, None),
                };
                MlpRef::new(trunk, pt)?.backward(
                    joint,
                    batch,
                    trunk_tape,
                    grad_q,
                    gt,
                    Some(grad_joint),
                )?;
                for ((row, s_out), a_out) in grad_joint
                    .chunks_exact(so + ao)
                    .zip(g_hs.chunks_exact_mut(so))
                    .zip(g_ha.chunks_exact_mut(ao))
                {
                    s_out.copy_from_slice(&row[..so]);
                    a_out.copy_from_slice(&row[so..]);
                }
                if gs.is_some() {
                    MlpRef::new(state, ps)?.backward(states, batch, state_tape, g_hs, gs, None)?;
                }
                MlpRef::new(action, pa)?.backward(
                    actions,
                    batch,
                    action_tape,
                    g_ha,
                    ga,
                    grad_actions,
                )
            }
        }
    }
}

/// The parameter slices of a branched critic.
fn split3<'p>(
    params: &'p [f32],
    state: &MlpShape,
    action: &MlpShape,
) -> (&'p [f32], &'p [f32], &'p [f32]) {
    let (ps, rest) = params.split_at(state.param_count());
    let (pa, pt) = rest.split_at(action.param_count());
    (ps, pa, pt)
}

/// Rows `[x_i, y_i]` from rows of `x` (`xw` wide) and `y` (`yw` wide).
fn interleave(x: &[f32], y: &[f32], xw: usize, yw: usize, out: &mut [f32]) {
    for ((o, x), y) in out
        .chunks_exact_mut(xw + yw)
        .zip(x.chunks_exact(xw))
        .zip(y.chunks_exact(yw))
    {
        o[..xw].copy_from_slice(x);
        o[xw..].copy_from_slice(y);
    }
}

#[cfg(test)]
mod tests {
    use super::super::Activation::*;
    use super::*;
    use std::vec;
    use std::vec::Vec;

    fn shapes() -> [CriticShape; 2] {
        [
            CriticShape::Concat {
                state_dim: 3,
                trunk: MlpShape::new(5)
                    .dense(8, Tanh)
                    .dense(6, Silu)
                    .dense(1, Linear),
            },
            CriticShape::Branched {
                state: MlpShape::new(3).dense(4, Tanh).dense(5, Tanh),
                action: MlpShape::new(2).dense(3, Sigmoid),
                trunk: MlpShape::new(8).dense(6, Silu).dense(1, Linear),
            },
        ]
    }

    /// Finite differences of `L = Σ c_i Q(s_i, a_i)` against the analytic
    /// parameter gradient and `dL/da`, for both forms.
    #[test]
    fn gradients_match_finite_differences() {
        for (seed, critic) in shapes().into_iter().enumerate() {
            let batch = 3;
            let mut rng = Rng::new(seed as u64 + 20);
            let mut params = vec![0.0; critic.param_count()];
            critic.init_params(&mut params, &mut rng).unwrap();
            let s: Vec<f32> = (0..batch * 3).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
            let a: Vec<f32> = (0..batch * 2).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
            let c: Vec<f32> = (0..batch).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
            let loss = |p: &[f32], a: &[f32]| -> f64 {
                let mut q = vec![0.0; batch];
                let mut scratch = vec![0.0; critic.scratch_len(batch)];
                critic
                    .predict(p, &s, a, batch, &mut q, &mut scratch)
                    .unwrap();
                q.iter()
                    .zip(&c)
                    .map(|(&q, &c)| f64::from(q) * f64::from(c))
                    .sum()
            };
            let mut tape = vec![0.0; critic.tape_len(batch)];
            let q = critic
                .forward_train(&params, &s, &a, batch, &mut tape)
                .unwrap()
                .to_vec();
            let mut q_pred = vec![0.0; batch];
            let mut scratch = vec![0.0; critic.scratch_len(batch)];
            critic
                .predict(&params, &s, &a, batch, &mut q_pred, &mut scratch)
                .unwrap();
            assert_eq!(q, q_pred, "training and inference forward agree");
            let mut grads = vec![0.0; critic.param_count()];
            let mut grad_a = vec![0.0; a.len()];
            critic
                .backward(
                    &params,
                    &s,
                    &a,
                    batch,
                    &mut tape,
                    &c,
                    Some(&mut grads),
                    Some(&mut grad_a),
                )
                .unwrap();
            let h = 1e-3;
            let close = |x: f32, y: f64| (f64::from(x) - y).abs() < 1e-3 + 1e-2 * y.abs();
            for i in 0..params.len() {
                let (mut p, mut m) = (params.clone(), params.clone());
                p[i] += h;
                m[i] -= h;
                let numeric = (loss(&p, &a) - loss(&m, &a)) / f64::from(2.0 * h);
                assert!(
                    close(grads[i], numeric),
                    "form {seed} param {i}: {} vs {numeric}",
                    grads[i]
                );
            }
            for i in 0..a.len() {
                let (mut p, mut m) = (a.clone(), a.clone());
                p[i] += h;
                m[i] -= h;
                let numeric = (loss(&params, &p) - loss(&params, &m)) / f64::from(2.0 * h);
                assert!(
                    close(grad_a[i], numeric),
                    "form {seed} action {i}: {} vs {numeric}",
                    grad_a[i]
                );
            }
            // dQ/da alone (no parameter gradients) gives the same values.
            let mut grad_a2 = vec![0.0; a.len()];
            critic
                .backward(
                    &params,
                    &s,
                    &a,
                    batch,
                    &mut tape,
                    &c,
                    None,
                    Some(&mut grad_a2),
                )
                .unwrap();
            assert_eq!(grad_a, grad_a2);
        }
    }

    #[test]
    fn invalid_shapes_are_refused() {
        let bad_trunk = CriticShape::Branched {
            state: MlpShape::new(3).dense(4, Relu),
            action: MlpShape::new(1).dense(4, Relu),
            trunk: MlpShape::new(7).dense(1, Linear),
        };
        assert!(bad_trunk.validate().is_err());
        let two_outputs = CriticShape::Concat {
            state_dim: 3,
            trunk: MlpShape::new(4).dense(2, Linear),
        };
        assert!(two_outputs.validate().is_err());
        let no_action = CriticShape::Concat {
            state_dim: 4,
            trunk: MlpShape::new(4).dense(1, Linear),
        };
        assert!(no_action.validate().is_err());
    }
}
