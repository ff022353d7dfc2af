//! Stochastic gradient descent with momentum.

use super::check_rate;
use crate::error::check_len;
use crate::Error;

/// Hyperparameters of SGD.
///
/// Momentum follows PyTorch's formulation (Sutskever et al. 2013):
/// `v ← μv + g`, then `θ ← θ − α·v`, or with Nesterov `θ ← θ − α(g + μv)`.
/// (The seed's `v ← αg + μv; θ ← θ − v` is the same update while α is
/// constant.) Weight decay, if set, is decoupled: `θ ← θ − αλθ` first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SgdConfig {
    /// Learning rate α.
    pub learning_rate: f32,
    /// Momentum μ in `[0, 1)`; 0 is plain SGD.
    pub momentum: f32,
    /// Use Nesterov's look-ahead form.
    pub nesterov: bool,
    /// Decoupled weight decay λ.
    pub weight_decay: f32,
}

impl Default for SgdConfig {
    fn default() -> Self {
        Self {
            learning_rate: 0.01,
            momentum: 0.9,
            nesterov: false,
            weight_decay: 0.0,
        }
    }
}

impl SgdConfig {
    /// Checks the hyperparameters.
    pub fn validate(&self) -> Result<(), Error> {
        check_rate("learning_rate", self.learning_rate)?;
        check_rate("weight_decay", self.weight_decay)?;
        if !(0.0..1.0).contains(&self.momentum) {
            return Err(Error::InvalidConfig {
                field: "momentum",
                reason: "must be in [0, 1)",
            });
        }
        Ok(())
    }
}

/// One parameter's update: the new parameter and velocity. Both passes
/// call this, so they agree bit for bit.
#[inline(always)]
fn update(c: &SgdConfig, decay: f32, p: f32, g: f32, v: f32) -> (f32, f32) {
    let p = if c.weight_decay != 0.0 { p * decay } else { p };
    let v = c.momentum * v + g;
    let direction = if c.nesterov { g + c.momentum * v } else { v };
    (p - c.learning_rate * direction, v)
}

/// One update in place.
pub(super) fn step(c: &SgdConfig, params: &mut [f32], grads: &[f32], velocity: &mut [f32]) {
    let decay = 1.0 - c.learning_rate * c.weight_decay;
    for ((p, &g), v) in params.iter_mut().zip(grads).zip(velocity.iter_mut()) {
        (*p, *v) = update(c, decay, *p, g, *v);
    }
}

/// Computes the update without applying it: `true` if every new parameter
/// and velocity would be finite; the new parameters go to `out` if given.
pub(super) fn preview(
    c: &SgdConfig,
    params: &[f32],
    grads: &[f32],
    velocity: &[f32],
    mut out: Option<&mut [f32]>,
) -> bool {
    let decay = 1.0 - c.learning_rate * c.weight_decay;
    // A non-finite value times zero is NaN, a finite one ±0.
    let mut acc = 0.0f32;
    for (i, ((&p, &g), &v)) in params.iter().zip(grads).zip(velocity).enumerate() {
        let (p, v) = update(c, decay, p, g, v);
        acc += p * 0.0 + v * 0.0;
        if let Some(out) = out.as_deref_mut() {
            out[i] = p;
        }
    }
    acc == 0.0
}

/// SGD with fixed-size momentum state for a buffer of `PARAMS` parameters.
///
/// ```
/// use rlcore::optim::{Sgd, SgdConfig};
/// let mut opt = Sgd::<2>::new(SgdConfig { learning_rate: 0.1, momentum: 0.0, ..Default::default() }).unwrap();
/// let mut params = [1.0, -1.0];
/// opt.step(&mut params, &[1.0, 2.0]).unwrap();
/// assert_eq!(params, [0.9, -1.2]);
/// ```
#[derive(Clone, Debug)]
pub struct Sgd<const PARAMS: usize> {
    config: SgdConfig,
    velocity: [f32; PARAMS],
}

impl<const PARAMS: usize> Sgd<PARAMS> {
    /// An optimizer with zero momentum state.
    pub fn new(config: SgdConfig) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self {
            config,
            velocity: [0.0; PARAMS],
        })
    }

    /// The hyperparameters (mutable, for schedules).
    pub fn config_mut(&mut self) -> &mut SgdConfig {
        &mut self.config
    }

    /// One update; an update that would leave a non-finite parameter or
    /// velocity is refused with [`Error::Diverged`] and changes nothing.
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) -> Result<(), Error> {
        check_len("params", PARAMS, params.len())?;
        let mut steps = 0;
        super::Optimizer::Sgd(self.config).step(params, grads, &mut self.velocity, &mut steps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two steps worked out by hand: μ = 0.5, α = 0.1, g = 1 then 2.
    /// v₁ = 1, θ₁ = 1 − 0.1 = 0.9; v₂ = 0.5 + 2 = 2.5, θ₂ = 0.9 − 0.25 = 0.65.
    /// Nesterov: θ₁ = 1 − 0.1(1 + 0.5) = 0.85; θ₂ = 0.85 − 0.1(2 + 1.25) = 0.525.
    #[test]
    fn momentum_and_nesterov_by_hand() {
        for (nesterov, want) in [(false, [0.9f32, 0.65]), (true, [0.85, 0.525])] {
            let c = SgdConfig {
                learning_rate: 0.1,
                momentum: 0.5,
                nesterov,
                weight_decay: 0.0,
            };
            let mut opt = Sgd::<1>::new(c).unwrap();
            let mut p = [1.0f32];
            opt.step(&mut p, &[1.0]).unwrap();
            assert!((p[0] - want[0]).abs() < 1e-6, "{nesterov}: {}", p[0]);
            opt.step(&mut p, &[2.0]).unwrap();
            assert!((p[0] - want[1]).abs() < 1e-6, "{nesterov}: {}", p[0]);
        }
    }

    #[test]
    fn weight_decay_and_validation() {
        let c = SgdConfig {
            learning_rate: 0.1,
            momentum: 0.0,
            nesterov: false,
            weight_decay: 0.5,
        };
        let mut opt = Sgd::<1>::new(c).unwrap();
        let mut p = [2.0f32];
        opt.step(&mut p, &[0.0]).unwrap();
        assert!((p[0] - 1.9).abs() < 1e-6); // 2·(1 − 0.1·0.5)
        assert!(Sgd::<1>::new(SgdConfig { momentum: 1.0, ..c }).is_err());
        assert!(Sgd::<1>::new(SgdConfig {
            learning_rate: f32::NAN,
            ..c
        })
        .is_err());
        assert!(Sgd::<1>::new(SgdConfig {
            learning_rate: -1.0,
            ..c
        })
        .is_err());
        assert_eq!(opt.step(&mut p, &[f32::INFINITY]), Err(Error::Diverged));
        assert!((p[0] - 1.9).abs() < 1e-6);
    }

    /// A step that would carry a parameter or a velocity past f32::MAX is
    /// refused, changing nothing; a staged step is the step, bit for bit.
    #[test]
    fn overflowing_steps_are_refused_and_staging_matches() {
        let opt = crate::optim::Optimizer::Sgd(SgdConfig {
            learning_rate: 1.0,
            momentum: 0.9,
            nesterov: true,
            weight_decay: 0.01,
        });
        let mut p = [f32::MAX, 1.0];
        let mut v = [0.0f32, 0.0];
        let mut steps = 0;
        assert_eq!(
            opt.step(&mut p, &[-f32::MAX, 0.0], &mut v, &mut steps),
            Err(Error::Diverged)
        );
        assert_eq!((p, v, steps), ([f32::MAX, 1.0], [0.0, 0.0], 0));
        let mut v = [f32::MAX, 0.0];
        let mut p = [0.0f32, 1.0];
        assert_eq!(
            opt.step(&mut p, &[f32::MAX, 0.0], &mut v, &mut steps),
            Err(Error::Diverged)
        );
        assert_eq!((p, v), ([0.0, 1.0], [f32::MAX, 0.0]));
        let mut p = [0.3f32, -0.7, 2.0];
        let mut v = [0.1f32, 0.0, -0.2];
        let g = [0.5f32, -1.5, 0.25];
        let mut staged = [0.0f32; 3];
        opt.stage(&p, &g, &v, 0, Some(&mut staged)).unwrap();
        opt.step(&mut p, &g, &mut v, &mut steps).unwrap();
        assert_eq!(staged.map(f32::to_bits), p.map(f32::to_bits));
    }
}
