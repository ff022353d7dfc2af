//! Feature constructors for linear value functions: x(s) from an
//! observation s.
//!
//! - [`Rbf`]: Gaussian radial basis functions on a grid of centres (the seed
//!   project's §II.A.2), dense: every one of the nⁿᵈ features is non-zero;
//! - [`TileCoder`]: tile coding (Sutton & Barto 2018, §9.5.4), sparse: k
//!   tilings, one active tile each, so a feature vector is k indices and an
//!   update touches k weights.
//!
//! Both normalise the observation into the unit box from bounds the caller
//! gives ([`StateBox`]), clipping values outside it to the nearest face, so
//! that unbounded observations (CartPole's velocities) stay usable. Neither
//! keeps any buffer: the values are computed from the configuration alone,
//! into storage the caller provides. [`Features`] holds either kind, as an
//! agent's configuration does.

mod rbf;
mod tile;

pub use rbf::{Rbf, MAX_RBF_PER_DIM};
pub use tile::{TileCoder, MAX_TILINGS};

use crate::Error;

/// Most observation dimensions a feature constructor takes.
pub const MAX_DIMS: usize = 8;

/// Most features one constructor produces (2²⁴): bounds the weight storage
/// of an agent to 64 MiB per action.
pub const MAX_FEATURES: usize = 1 << 24;

/// The box `[low, high]` (per dimension) that observations are normalised
/// from.
///
/// ```
/// use rlcore::features::StateBox;
/// let b = StateBox::new(&[-1.0, 0.0], &[1.0, 10.0]).unwrap();
/// assert_eq!(b.dims(), 2);
/// assert_eq!(b.unit(0, 0.0), 0.5);
/// assert_eq!(b.unit(1, 20.0), 1.0); // clipped to the box
/// assert!(StateBox::new(&[1.0], &[1.0]).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateBox {
    dims: usize,
    low: [f32; MAX_DIMS],
    high: [f32; MAX_DIMS],
}

impl StateBox {
    /// A box from its corners; fails unless `low` and `high` have the same
    /// length in `1..=MAX_DIMS` and every `low[j] < high[j]`, both finite.
    pub const fn new(low: &[f32], high: &[f32]) -> Result<Self, Error> {
        if low.len() != high.len() || low.is_empty() || low.len() > MAX_DIMS {
            return Err(Error::InvalidConfig {
                field: "bounds",
                reason: "low and high must have the same length, 1 to MAX_DIMS",
            });
        }
        let mut out = Self {
            dims: low.len(),
            low: [0.0; MAX_DIMS],
            high: [0.0; MAX_DIMS],
        };
        let mut j = 0;
        while j < low.len() {
            // `high − low` must be finite too: it divides every observation.
            let width = high[j] - low[j];
            if !(low[j].is_finite() && high[j].is_finite() && width > 0.0 && width.is_finite()) {
                return Err(Error::InvalidConfig {
                    field: "bounds",
                    reason: "every low must be finite and below a finite high",
                });
            }
            out.low[j] = low[j];
            out.high[j] = high[j];
            j += 1;
        }
        Ok(out)
    }

    /// MountainCar-v0's observation space (Gymnasium): position in
    /// `[−1.2, 0.6]`, velocity in `[−0.07, 0.07]`. Both are hard limits of
    /// the dynamics.
    pub const MOUNTAIN_CAR: StateBox = unwrap(StateBox::new(&[-1.2, -0.07], &[0.6, 0.07]));

    /// Bounds for CartPole-v1 (Gymnasium), whose velocities are unbounded
    /// in its observation space: cart position `±2.4` and pole angle
    /// `±0.2095` rad (12°) are where an episode terminates; cart velocity
    /// `±3` m/s and pole angular velocity `±3.5` rad/s are named here.
    /// On a port of Gymnasium's dynamics the random agent stayed within |ẋ| < 2.9 and |θ̇| < 3.4 over 5000
    /// episodes; learning agents went up to 4.9 and 3.8 in rare moments,
    /// which are clipped to the box's faces (bounds of ±4 for both gave
    /// the same returns in our tuning of [`SarsaConfig::CARTPOLE_TILES`]).
    ///
    /// [`SarsaConfig::CARTPOLE_TILES`]: crate::agents::sarsa::SarsaConfig::CARTPOLE_TILES
    pub const CARTPOLE: StateBox = unwrap(StateBox::new(
        &[-2.4, -3.0, -0.2095, -3.5],
        &[2.4, 3.0, 0.2095, 3.5],
    ));

    /// Number of dimensions.
    pub const fn dims(&self) -> usize {
        self.dims
    }

    /// Lower corner.
    pub fn low(&self) -> &[f32] {
        &self.low[..self.dims]
    }

    /// Upper corner.
    pub fn high(&self) -> &[f32] {
        &self.high[..self.dims]
    }

    /// `value` of dimension `dim` mapped into `[0, 1]` (`low` to 0, `high`
    /// to 1), clipped to the box. `dim` must be below [`StateBox::dims`].
    #[inline]
    pub fn unit(&self, dim: usize, value: f32) -> f32 {
        let u = (value - self.low[dim]) / (self.high[dim] - self.low[dim]);
        // Callers refuse NaN before this point; infinities clip.
        u.clamp(0.0, 1.0)
    }

    /// Checks that `obs` has [`StateBox::dims`] finite values.
    pub(crate) fn check_obs(&self, what: &'static str, obs: &[f32]) -> Result<(), Error> {
        crate::error::check_len(what, self.dims, obs.len())?;
        crate::error::check_finite(what, obs)
    }
}

/// A constant's value, or a compile-time error: for the presets.
const fn unwrap<T: Copy>(r: Result<T, Error>) -> T {
    match r {
        Ok(v) => v,
        Err(_) => panic!("invalid feature preset"),
    }
}

/// Either feature constructor, as an agent's configuration holds it.
///
/// ```
/// use rlcore::features::{Features, Rbf, StateBox, TileCoder};
/// let rbf = Features::Rbf(Rbf::new(StateBox::MOUNTAIN_CAR, 6).unwrap());
/// assert_eq!(rbf.feature_count(), 36);
/// assert_eq!(rbf.active_count(), 36);
/// let tiles = Features::Tiles(TileCoder::new(StateBox::MOUNTAIN_CAR, 8, 8).unwrap());
/// assert_eq!(tiles.feature_count(), 8 * 9 * 9);
/// assert_eq!(tiles.active_count(), 8);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Features {
    /// Dense Gaussian radial basis functions.
    Rbf(Rbf),
    /// Sparse tile coding.
    Tiles(TileCoder),
}

impl Features {
    /// Observation dimensions.
    pub const fn dims(&self) -> usize {
        match self {
            Features::Rbf(r) => r.bounds().dims(),
            Features::Tiles(t) => t.bounds().dims(),
        }
    }

    /// Length of the feature vector x(s) (weights per action).
    pub const fn feature_count(&self) -> usize {
        match self {
            Features::Rbf(r) => r.feature_count(),
            Features::Tiles(t) => t.feature_count(),
        }
    }

    /// Non-zero features per observation: all of them for RBF, one per
    /// tiling for tile coding.
    pub const fn active_count(&self) -> usize {
        match self {
            Features::Rbf(r) => r.feature_count(),
            Features::Tiles(t) => t.tilings(),
        }
    }

    /// The box observations are normalised from.
    pub const fn bounds(&self) -> &StateBox {
        match self {
            Features::Rbf(r) => r.bounds(),
            Features::Tiles(t) => t.bounds(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_box_validation_and_clipping() {
        let b = StateBox::new(&[-2.0, 1.0], &[2.0, 3.0]).unwrap();
        assert_eq!(b.unit(0, -2.0), 0.0);
        assert_eq!(b.unit(0, 2.0), 1.0);
        assert_eq!(b.unit(0, 1.0), 0.75);
        assert_eq!(b.unit(1, 2.5), 0.75);
        assert_eq!(b.unit(1, -100.0), 0.0);
        assert_eq!(b.unit(1, f32::MAX), 1.0);
        assert_eq!(b.low(), &[-2.0, 1.0]);
        assert_eq!(b.high(), &[2.0, 3.0]);

        for (low, high) in [
            (&[][..], &[][..]),
            (&[0.0][..], &[1.0, 2.0][..]),
            (&[0.0; MAX_DIMS + 1][..], &[1.0; MAX_DIMS + 1][..]),
            (&[1.0][..], &[0.0][..]),
            (&[0.0][..], &[f32::INFINITY][..]),
            (&[f32::NAN][..], &[1.0][..]),
            (&[-f32::MAX][..], &[f32::MAX][..]),
        ] {
            assert!(
                matches!(
                    StateBox::new(low, high),
                    Err(Error::InvalidConfig {
                        field: "bounds",
                        ..
                    })
                ),
                "{low:?} {high:?}"
            );
        }
        assert!(StateBox::new(&[0.0; MAX_DIMS], &[1.0; MAX_DIMS]).is_ok());
    }

    #[test]
    fn check_obs_refuses_bad_observations() {
        let b = StateBox::CARTPOLE;
        assert!(b.check_obs("obs", &[0.0; 4]).is_ok());
        assert!(matches!(
            b.check_obs("obs", &[0.0; 3]),
            Err(Error::BufferSize {
                expected: 4,
                got: 3,
                ..
            })
        ));
        assert_eq!(
            b.check_obs("obs", &[0.0, f32::NAN, 0.0, 0.0]),
            Err(Error::NonFinite("obs"))
        );
        assert_eq!(
            b.check_obs("obs", &[0.0, 0.0, f32::NEG_INFINITY, 0.0]),
            Err(Error::NonFinite("obs"))
        );
    }
}
