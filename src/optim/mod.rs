//! Optimizers over flat parameter and gradient buffers, and gradient
//! clipping.
//!
//! An optimizer's state (momentum, moments) is a slice of
//! [`Optimizer::state_len`] floats next to the parameters, so that agents
//! and the C API keep it in caller memory. [`Sgd`] and [`Adam`] own fixed-size
//! state for Rust users.

mod adam;
mod clip;
mod sgd;

pub use adam::{Adam, AdamConfig};
pub use clip::clip_global_norm;
pub use sgd::{Sgd, SgdConfig};

use crate::error::check_len;
use crate::Error;

/// Either optimizer, chosen at run time (as a configuration does).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Optimizer {
    /// Stochastic gradient descent with optional (Nesterov) momentum.
    Sgd(SgdConfig),
    /// Adam with bias correction and optional decoupled weight decay.
    Adam(AdamConfig),
}

impl Optimizer {
    /// Floats of state per parameter buffer of length `params`.
    pub const fn state_len(&self, params: usize) -> usize {
        match self {
            Optimizer::Sgd(_) => params,
            Optimizer::Adam(_) => params.saturating_mul(2),
        }
    }

    /// Checks the hyperparameters.
    pub fn validate(&self) -> Result<(), Error> {
        match self {
            Optimizer::Sgd(c) => c.validate(),
            Optimizer::Adam(c) => c.validate(),
        }
    }

    /// The learning rate.
    pub fn learning_rate(&self) -> f32 {
        match self {
            Optimizer::Sgd(c) => c.learning_rate,
            Optimizer::Adam(c) => c.learning_rate,
        }
    }

    /// Sets the learning rate (for schedules).
    pub fn set_learning_rate(&mut self, learning_rate: f32) {
        match self {
            Optimizer::Sgd(c) => c.learning_rate = learning_rate,
            Optimizer::Adam(c) => c.learning_rate = learning_rate,
        }
    }

    /// One update of `params` from `grads`; `steps` counts updates made
    /// with this state (Adam's bias correction uses it) and is incremented.
    ///
    /// The update is computed first and applied only if every new parameter
    /// and state value is finite: non-finite gradients, and finite ones
    /// that would overflow a moment (a squared gradient above `f32::MAX`)
    /// or a parameter, are refused with [`Error::Diverged`], leaving the
    /// parameters, the state and `steps` unchanged.
    pub fn step(
        &self,
        params: &mut [f32],
        grads: &[f32],
        state: &mut [f32],
        steps: &mut u32,
    ) -> Result<(), Error> {
        if let Optimizer::Adam(c) = self {
            // The check and the step share the constants (powers of β).
            check_len("grads", params.len(), grads.len())?;
            check_len("optimizer state", self.state_len(params.len()), state.len())?;
            let t = steps.saturating_add(1);
            let k = adam::constants(c, t);
            let (m, v) = state.split_at_mut(params.len());
            if !adam::preview(&k, params, grads, m, v, None) {
                return Err(Error::Diverged);
            }
            adam::step(&k, params, grads, m, v);
            *steps = t;
            return Ok(());
        }
        self.preview(params, grads, state, *steps, None)?;
        self.apply(params, grads, state, steps);
        Ok(())
    }

    /// Checks the step [`Optimizer::step`] would take, changing nothing:
    /// [`Error::Diverged`] if it would be refused. The parameters it would
    /// give are written to `out` if given. [`Optimizer::apply`] then takes
    /// that step.
    pub(crate) fn stage(
        &self,
        params: &[f32],
        grads: &[f32],
        state: &[f32],
        steps: u32,
        out: Option<&mut [f32]>,
    ) -> Result<(), Error> {
        if let Some(out) = &out {
            check_len("staged parameters", params.len(), out.len())?;
        }
        self.preview(params, grads, state, steps, out)
    }

    /// Checks the lengths and computes the update without applying it.
    fn preview(
        &self,
        params: &[f32],
        grads: &[f32],
        state: &[f32],
        steps: u32,
        out: Option<&mut [f32]>,
    ) -> Result<(), Error> {
        check_len("grads", params.len(), grads.len())?;
        check_len("optimizer state", self.state_len(params.len()), state.len())?;
        let finite = match self {
            Optimizer::Sgd(c) => sgd::preview(c, params, grads, state, out),
            Optimizer::Adam(c) => {
                let (m, v) = state.split_at(params.len());
                let k = adam::constants(c, steps.saturating_add(1));
                adam::preview(&k, params, grads, m, v, out)
            }
        };
        if finite {
            Ok(())
        } else {
            Err(Error::Diverged)
        }
    }

    /// The step [`Optimizer::step`] takes, without its check: for an update
    /// that [`Optimizer::stage`] accepted (same arguments), whose new
    /// parameters it writes bit for bit.
    pub(crate) fn apply(
        &self,
        params: &mut [f32],
        grads: &[f32],
        state: &mut [f32],
        steps: &mut u32,
    ) {
        debug_assert_eq!(grads.len(), params.len());
        debug_assert_eq!(state.len(), self.state_len(params.len()));
        match self {
            Optimizer::Sgd(c) => sgd::step(c, params, grads, state),
            Optimizer::Adam(c) => {
                let (m, v) = state.split_at_mut(params.len());
                let k = adam::constants(c, steps.saturating_add(1));
                adam::step(&k, params, grads, m, v);
            }
        }
        *steps = steps.saturating_add(1);
    }
}

/// Checks that a learning rate or decay is finite and nonnegative.
pub(crate) fn check_rate(field: &'static str, value: f32) -> Result<(), Error> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidConfig {
            field,
            reason: "must be finite and >= 0",
        })
    }
}
