//! The deterministic actor of DDPG and TD3: a network with a tanh output
//! in `[−1, 1]` per action dimension, mapped affinely onto the action
//! bounds, and its policy gradient through a critic.
//!
//! Networks and the replay work in the normalised space `[−1, 1]`, as
//! Stable-Baselines3 and RLtools do: the critic sees normalised actions, so
//! its inputs have the same scale whatever the bounds, and exploration noise
//! is a fraction of each dimension's half-range. Only `act` and `observe`
//! see environment units.

use crate::error::{check_len, check_min_len};
use crate::linalg::simd::clamp;
use crate::nn::{Activation, CriticShape, MlpRef, MlpShape};
use crate::Error;

/// Most action dimensions an agent can have (Humanoid has 17).
pub const MAX_ACTION_DIM: usize = 32;

/// Per-dimension bounds `low[i] ≤ a[i] ≤ high[i]` of a box action space.
///
/// ```
/// use rlcore::agents::actor::ActionBounds;
/// // Pendulum-v1: one torque in [−2, 2].
/// let bounds = ActionBounds::symmetric(1, 2.0);
/// let mut torque = [0.0];
/// bounds.to_env(&[0.5], &mut torque);
/// assert_eq!(torque, [1.0]);
/// let mut unit = [0.0];
/// bounds.to_unit(&torque, &mut unit);
/// assert_eq!(unit, [0.5]);
/// let skewed = ActionBounds::new(&[0.0, -1.0], &[1.0, 3.0]).unwrap();
/// assert!(skewed.contains(&[1.0, -1.0]) && !skewed.contains(&[1.1, 0.0]));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActionBounds {
    dim: usize,
    low: [f32; MAX_ACTION_DIM],
    high: [f32; MAX_ACTION_DIM],
}

impl ActionBounds {
    /// `dim` dimensions, each in `[−limit, limit]` (const, for configs).
    pub const fn symmetric(dim: usize, limit: f32) -> Self {
        let mut low = [0.0; MAX_ACTION_DIM];
        let mut high = [0.0; MAX_ACTION_DIM];
        let mut i = 0;
        while i < dim && i < MAX_ACTION_DIM {
            low[i] = -limit;
            high[i] = limit;
            i += 1;
        }
        Self { dim, low, high }
    }

    /// Bounds from two slices of equal length; checked by
    /// [`ActionBounds::validate`].
    pub fn new(low: &[f32], high: &[f32]) -> Result<Self, Error> {
        check_len("high", low.len(), high.len())?;
        if low.is_empty() || low.len() > MAX_ACTION_DIM {
            return Err(invalid(
                "action_bounds",
                "need 1 to MAX_ACTION_DIM dimensions",
            ));
        }
        let mut bounds = Self::symmetric(low.len(), 0.0);
        bounds.low[..low.len()].copy_from_slice(low);
        bounds.high[..high.len()].copy_from_slice(high);
        bounds.validate()?;
        Ok(bounds)
    }

    /// Checks `1 ≤ dim ≤ MAX_ACTION_DIM` and finite `low < high` for every
    /// dimension.
    pub fn validate(&self) -> Result<(), Error> {
        if self.dim == 0 || self.dim > MAX_ACTION_DIM {
            return Err(invalid(
                "action_bounds",
                "need 1 to MAX_ACTION_DIM dimensions",
            ));
        }
        for (&lo, &hi) in self.low().iter().zip(self.high()) {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(invalid("action_bounds", "need finite low < high"));
            }
        }
        Ok(())
    }

    /// Number of action dimensions.
    pub const fn dim(&self) -> usize {
        self.dim
    }

    /// Lower bounds.
    pub fn low(&self) -> &[f32] {
        &self.low[..self.dim.min(MAX_ACTION_DIM)]
    }

    /// Upper bounds.
    pub fn high(&self) -> &[f32] {
        &self.high[..self.dim.min(MAX_ACTION_DIM)]
    }

    /// `true` if every value is within its bounds (NaN is not).
    pub fn contains(&self, action: &[f32]) -> bool {
        action.len() == self.dim
            && action
                .iter()
                .zip(self.low().iter().zip(self.high()))
                .all(|(&a, (&lo, &hi))| a >= lo && a <= hi)
    }

    /// `a = low + (u + 1)·(high − low)/2` for `u` in `[−1, 1]`, clamped to
    /// the bounds so that rounding never leaves them (SB3's
    /// `unscale_action`).
    pub fn to_env(&self, unit: &[f32], action: &mut [f32]) {
        for ((a, &u), (&lo, &hi)) in action
            .iter_mut()
            .zip(unit)
            .zip(self.low().iter().zip(self.high()))
        {
            *a = clamp(lo + (u + 1.0) * (0.5 * (hi - lo)), lo, hi);
        }
    }

    /// The inverse map `u = 2(a − low)/(high − low) − 1`, clamped to
    /// `[−1, 1]` (SB3's `scale_action`).
    pub fn to_unit(&self, action: &[f32], unit: &mut [f32]) {
        for ((u, &a), (&lo, &hi)) in unit
            .iter_mut()
            .zip(action)
            .zip(self.low().iter().zip(self.high()))
        {
            *u = (2.0 * (a - lo) / (hi - lo) - 1.0).clamp(-1.0, 1.0);
        }
    }
}

pub(crate) fn invalid(field: &'static str, reason: &'static str) -> Error {
    Error::InvalidConfig { field, reason }
}

/// Checks that `actor` maps `obs_dim` inputs to `action_dim` tanh outputs.
pub(crate) fn check_deterministic_actor(
    actor: &MlpShape,
    obs_dim: usize,
    action_dim: usize,
) -> Result<(), Error> {
    actor.validate()?;
    if actor.inputs() != obs_dim {
        return Err(invalid("actor", "inputs must equal the critic's state_dim"));
    }
    if actor.outputs() != action_dim {
        return Err(invalid("actor", "needs one output per action dimension"));
    }
    if actor.layers()[actor.depth() - 1].activation != Activation::Tanh {
        return Err(invalid("actor", "the output layer must be tanh"));
    }
    Ok(())
}

/// Scratch of [`deterministic_policy_gradient`] for `batch` rows (its
/// example builds one).
#[derive(Debug)]
pub struct DpgScratch<'s> {
    /// The actor's training tape ([`MlpShape::tape_len`]`(batch)`).
    pub actor_tape: &'s mut [f32],
    /// The critic's training tape ([`CriticShape::tape_len`]`(batch)`).
    pub critic_tape: &'s mut [f32],
    /// `dL/dQ` (`batch`).
    pub grad_q: &'s mut [f32],
    /// `dL/da` (`batch × action_dim`).
    pub grad_actions: &'s mut [f32],
}

/// The deterministic policy gradient (Silver et al. 2014, Theorem 1;
/// Lillicrap et al. 2015, Algorithm 1, "update the actor"; the seed's
/// eq. 10): adds to `actor_grads` the gradient with respect to the actor's
/// parameters of the loss
///
/// `L(θ^μ) = −(1/N) Σ_i Q(s_i, μ(s_i | θ^μ))`,
///
/// computed by the chain rule `∂Q/∂a · ∂μ/∂θ^μ`: the critic's backward pass
/// gives `∂Q/∂a` at `a = μ(s_i)`, and the actor's backward pass carries it
/// to the actor's parameters. Returns the mean `Q`. The critic's parameters
/// are not changed and no critic gradient is formed.
///
/// ```
/// use rlcore::agents::actor::{deterministic_policy_gradient, DpgScratch};
/// use rlcore::nn::{Activation::*, CriticShape, MlpRef, MlpShape};
/// use rlcore::Rng;
/// let actor = MlpShape::new(3).dense(8, Relu).dense(1, Tanh);
/// let critic = CriticShape::Concat { state_dim: 3, trunk: MlpShape::new(4).dense(8, Relu).dense(1, Linear) };
/// let mut rng = Rng::new(1);
/// let mut pa = vec![0.0; actor.param_count()];
/// let mut pc = vec![0.0; critic.param_count()];
/// actor.init_params(&mut pa, &mut rng).unwrap();
/// critic.init_params(&mut pc, &mut rng).unwrap();
/// let (obs, batch) = ([0.1, 0.2, 0.3, -0.1, 0.0, 0.5], 2);
/// let (mut at, mut ct) = (vec![0.0; actor.tape_len(batch)], vec![0.0; critic.tape_len(batch)]);
/// let (mut gq, mut ga) = (vec![0.0; batch], vec![0.0; batch]);
/// let mut grads = vec![0.0; actor.param_count()];
/// let scratch = DpgScratch { actor_tape: &mut at, critic_tape: &mut ct, grad_q: &mut gq, grad_actions: &mut ga };
/// let q = deterministic_policy_gradient(MlpRef::new(&actor, &pa).unwrap(), &critic, &pc, &obs, batch, scratch, &mut grads).unwrap();
/// assert!(q.is_finite() && grads.iter().any(|&g| g != 0.0));
/// ```
pub fn deterministic_policy_gradient(
    actor: MlpRef<'_>,
    critic: &CriticShape,
    critic_params: &[f32],
    obs: &[f32],
    batch: usize,
    scratch: DpgScratch<'_>,
    actor_grads: &mut [f32],
) -> Result<f32, Error> {
    let action_dim = critic.action_dim();
    check_len("actor outputs", action_dim, actor.shape().outputs())?;
    check_min_len("grad_q", batch, scratch.grad_q.len())?;
    check_min_len(
        "grad_actions",
        batch * action_dim,
        scratch.grad_actions.len(),
    )?;
    let grad_q = &mut scratch.grad_q[..batch];
    let grad_actions = &mut scratch.grad_actions[..batch * action_dim];
    let actions = actor.forward_train(obs, batch, scratch.actor_tape, None)?;
    let q = critic.forward_train(critic_params, obs, actions, batch, scratch.critic_tape)?;
    let mut total = 0.0;
    for &v in q {
        total += v;
    }
    let mean_q = total / batch as f32;
    grad_q.fill(-1.0 / batch as f32);
    critic.backward(
        critic_params,
        obs,
        actions,
        batch,
        scratch.critic_tape,
        grad_q,
        None,
        Some(grad_actions),
    )?;
    actor.backward(
        obs,
        batch,
        scratch.actor_tape,
        grad_actions,
        Some(actor_grads),
        None,
    )?;
    Ok(mean_q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::Activation::*;
    use crate::Rng;
    use std::vec;
    use std::vec::Vec;

    /// The actor gradient through the critic (the seed's eq. 10) against
    /// central differences of `L(θ^μ) = −mean_i Q(s_i, μ(s_i))` in every
    /// actor parameter, for both critic forms. Smooth activations keep the
    /// finite differences away from kinks.
    #[test]
    fn actor_gradient_through_the_critic_matches_finite_differences() {
        let actor = MlpShape::new(3).dense(6, Tanh).dense(2, Tanh);
        let critics = [
            CriticShape::Concat {
                state_dim: 3,
                trunk: MlpShape::new(5).dense(7, Tanh).dense(1, Linear),
            },
            CriticShape::Branched {
                state: MlpShape::new(3).dense(4, Tanh),
                action: MlpShape::new(2).dense(3, Silu),
                trunk: MlpShape::new(7).dense(5, Tanh).dense(1, Linear),
            },
        ];
        for (form, critic) in critics.iter().enumerate() {
            let batch = 4;
            let mut rng = Rng::new(30 + form as u64);
            let mut pa = vec![0.0; actor.param_count()];
            let mut pc = vec![0.0; critic.param_count()];
            actor.init_params(&mut pa, &mut rng).unwrap();
            critic.init_params(&mut pc, &mut rng).unwrap();
            let obs: Vec<f32> = (0..batch * 3).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
            let loss = |pa: &[f32]| -> f64 {
                let mut actions = vec![0.0; batch * 2];
                let mut scratch = vec![0.0; actor.scratch_len(batch)];
                MlpRef::new(&actor, pa)
                    .unwrap()
                    .predict(&obs, batch, &mut actions, &mut scratch)
                    .unwrap();
                let mut q = vec![0.0; batch];
                let mut scratch = vec![0.0; critic.scratch_len(batch)];
                critic
                    .predict(&pc, &obs, &actions, batch, &mut q, &mut scratch)
                    .unwrap();
                -q.iter().map(|&q| f64::from(q)).sum::<f64>() / batch as f64
            };
            let (mut at, mut ct) = (
                vec![0.0; actor.tape_len(batch)],
                vec![0.0; critic.tape_len(batch)],
            );
            let (mut gq, mut ga) = (vec![0.0; batch], vec![0.0; batch * 2]);
            let mut grads = vec![0.0; actor.param_count()];
            let critic_before = pc.clone();
            let mean_q = deterministic_policy_gradient(
                MlpRef::new(&actor, &pa).unwrap(),
                critic,
                &pc,
                &obs,
                batch,
                DpgScratch {
                    actor_tape: &mut at,
                    critic_tape: &mut ct,
                    grad_q: &mut gq,
                    grad_actions: &mut ga,
                },
                &mut grads,
            )
            .unwrap();
            assert!((f64::from(mean_q) + loss(&pa)).abs() < 1e-6);
            assert_eq!(pc, critic_before);
            let h = 1e-3;
            let mut checked_nonzero = 0;
            for i in 0..pa.len() {
                let (mut p, mut m) = (pa.clone(), pa.clone());
                p[i] += h;
                m[i] -= h;
                let numeric = (loss(&p) - loss(&m)) / f64::from(2.0 * h);
                let err = (f64::from(grads[i]) - numeric).abs();
                assert!(
                    err < 1e-3 + 1e-2 * numeric.abs(),
                    "form {form}, param {i}: analytic {} numeric {numeric}",
                    grads[i]
                );
                if numeric.abs() > 1e-3 {
                    checked_nonzero += 1;
                }
            }
            // The check is not vacuous: most parameters move the loss.
            assert!(checked_nonzero > pa.len() / 2, "form {form}");
        }
    }

    #[test]
    fn bounds_map_both_ways_and_stay_inside() {
        let b = ActionBounds::new(&[-2.0, 0.0, -0.5], &[2.0, 1.0, 1.5]).unwrap();
        let mut a = [0.0; 3];
        b.to_env(&[-1.0, 1.0, 0.0], &mut a);
        assert_eq!(a, [-2.0, 1.0, 0.5]);
        b.to_env(&[1.0, -1.0, 1.0], &mut a);
        assert_eq!(a, [2.0, 0.0, 1.5]);
        let mut u = [0.0; 3];
        b.to_unit(&[1.0, 0.25, -0.5], &mut u);
        assert_eq!(u, [0.5, -0.5, -1.0]);
        assert!(b.contains(&[2.0, 0.0, 1.5]));
        assert!(!b.contains(&[f32::NAN, 0.0, 0.0]));
        assert!(!b.contains(&[0.0, 0.0]));
        assert!(ActionBounds::new(&[1.0], &[1.0]).is_err());
        assert!(ActionBounds::new(&[0.0], &[f32::INFINITY]).is_err());
        assert!(ActionBounds::new(&[], &[]).is_err());
        assert!(ActionBounds::symmetric(0, 1.0).validate().is_err());
        assert!(ActionBounds::symmetric(MAX_ACTION_DIM + 1, 1.0)
            .validate()
            .is_err());
    }
}
