//! Gaussian radial basis functions on a grid of centres (the seed project's
//! §II.A.2, after Sutton & Barto 2018, §9.5.5).

use super::{StateBox, MAX_FEATURES};
use crate::error::check_len;
use crate::Error;

/// Most centres per dimension of [`Rbf`].
pub const MAX_RBF_PER_DIM: usize = 32;

/// `n` evenly spaced centres per dimension over the unit box (0, 1/(n−1),
/// …, 1), so `nᵈ` features; feature `i` of a normalised observation `u` is
///
/// `xᵢ(u) = exp(−‖u − cᵢ‖² / (2σ²))`, with σ² = 2/(n−1) by default,
///
/// the variance the seed took from its feature-construction survey. The
/// seed's `1/√(2πσ)` factor is left out: a constant factor of every
/// feature only rescales the step size, which the agents normalise anyway.
/// Nor are the values binarised as the seed's code did (`x > 0.95`): that
/// turns a smooth approximator into a coarse coding with few, unevenly many
/// active features.
///
/// That variance is wide (σ ≈ 0.63 of the box for n = 6, three times the
/// centre spacing), so neighbouring features are nearly collinear. On
/// MountainCar with the seed's ε schedule (a port of Gymnasium's dynamics,
/// 5 seeds, mean return of episodes 901–1000) we measured −195.6 for
/// n = 6, σ² = 0.4 (α = 0.05), −139.5 for n = 6, σ² = 0.02 and −128.3 for
/// n = 10, σ² = 0.01 (α = 0.1): [`Rbf::with_variance`] sets a narrower one.
///
/// Feature `i` has the centre whose grid coordinates `(c₀, …, c_{d−1})`
/// satisfy `i = Σⱼ cⱼ·n^(d−1−j)`: the last dimension varies fastest.
///
/// The Gaussian is separable, `xᵢ = Πⱼ exp(−(uⱼ − cⱼ/(n−1))²/(2σ²))`, so a
/// feature vector costs `d·n` exponentials and `nᵈ` multiplications.
///
/// ```
/// use rlcore::features::{Rbf, StateBox};
/// let rbf = Rbf::new(StateBox::MOUNTAIN_CAR, 6).unwrap();
/// assert_eq!(rbf.feature_count(), 36);
/// assert!((rbf.variance() - 0.4).abs() < 1e-7);
/// let mut x = [0.0f32; 36];
/// rbf.features(&[-1.2, -0.07], &mut x).unwrap(); // the corner (0, 0)
/// assert_eq!(x[0], 1.0); // its own centre
/// assert!((x[1] - (-0.04f32 / 0.8).exp()).abs() < 1e-6); // centre (0, 0.2)
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rbf {
    bounds: StateBox,
    per_dim: usize,
    variance: f32,
    count: usize,
}

impl Rbf {
    /// `per_dim` centres per dimension over `bounds`, variance 2/(n−1).
    /// Fails unless `2 ≤ per_dim ≤ MAX_RBF_PER_DIM` and `per_dimᵈ ≤
    /// MAX_FEATURES`.
    pub const fn new(bounds: StateBox, per_dim: usize) -> Result<Self, Error> {
        if per_dim < 2 || per_dim > MAX_RBF_PER_DIM {
            return Err(Error::InvalidConfig {
                field: "per_dim",
                reason: "must be in 2..=MAX_RBF_PER_DIM",
            });
        }
        let mut count = 1usize;
        let mut j = 0;
        while j < bounds.dims() {
            count = count.saturating_mul(per_dim);
            j += 1;
        }
        if count > MAX_FEATURES {
            return Err(Error::InvalidConfig {
                field: "per_dim",
                reason: "per_dim^dims must not exceed MAX_FEATURES",
            });
        }
        Ok(Self {
            bounds,
            per_dim,
            variance: 2.0 / (per_dim - 1) as f32,
            count,
        })
    }

    /// The same grid with variance σ² = `variance` (finite, > 0).
    pub const fn with_variance(self, variance: f32) -> Result<Self, Error> {
        if !(variance > 0.0 && variance.is_finite()) {
            return Err(Error::InvalidConfig {
                field: "variance",
                reason: "must be finite and > 0",
            });
        }
        Ok(Self { variance, ..self })
    }

    /// The box observations are normalised from.
    pub const fn bounds(&self) -> &StateBox {
        &self.bounds
    }

    /// Centres per dimension, n.
    pub const fn per_dim(&self) -> usize {
        self.per_dim
    }

    /// σ² of every Gaussian, in units of the normalised box.
    pub const fn variance(&self) -> f32 {
        self.variance
    }

    /// Number of features, nᵈ.
    pub const fn feature_count(&self) -> usize {
        self.count
    }

    /// Writes x(`obs`) into `out`; `obs` must have `dims` finite values and
    /// `out` [`Rbf::feature_count`] elements.
    pub fn features(&self, obs: &[f32], out: &mut [f32]) -> Result<(), Error> {
        self.bounds.check_obs("observation", obs)?;
        check_len("features", self.count, out.len())?;
        self.write(obs, out);
        Ok(())
    }

    /// [`Rbf::features`] without the checks (callers have made them).
    pub(crate) fn write(&self, obs: &[f32], out: &mut [f32]) {
        let n = self.per_dim;
        let spacing = 1.0 / (n - 1) as f32;
        let inv_two_var = 1.0 / (2.0 * self.variance);
        let mut factor = [0.0f32; MAX_RBF_PER_DIM];
        out[0] = 1.0;
        let mut len = 1;
        for (dim, &value) in obs.iter().enumerate() {
            let u = self.bounds.unit(dim, value);
            for (c, f) in factor[..n].iter_mut().enumerate() {
                let d = u - c as f32 * spacing;
                *f = libm::expf(-d * d * inv_two_var);
            }
            // Expand in place, back to front, so that `out[i]` is read
            // before any write reaches it (writes go to `i·n ≥ i`).
            for i in (0..len).rev() {
                let prefix = out[i];
                for c in (0..n).rev() {
                    out[i * n + c] = prefix * factor[c];
                }
            }
            len *= n;
        }
    }

    /// The largest ‖x(s)‖² over the box, which the agents divide their step
    /// size by (Sutton & Barto 2018, eq. 9.19, with the expectation of xᵀx
    /// replaced by its maximum so that no update overshoots its target).
    ///
    /// ‖x‖² factors over dimensions into `Πⱼ h(uⱼ)` with `h(u) = Σ_c
    /// exp(−(u − c/(n−1))²/σ²)`, so it is `(max h)ᵈ`; the maximum of `h` is
    /// taken over 1025 evenly spaced points of `[0, 1]` and the centres
    /// (where it lies for narrow Gaussians).
    pub fn max_sq_norm(&self) -> f32 {
        const POINTS: usize = 1025;
        let n = self.per_dim;
        let spacing = 1.0 / (n - 1) as f32;
        let mut best = 0.0f32;
        for p in 0..POINTS + n {
            let u = if p < POINTS {
                p as f32 / (POINTS - 1) as f32
            } else {
                (p - POINTS) as f32 * spacing
            };
            let mut h = 0.0f32;
            for c in 0..n {
                let d = u - c as f32 * spacing;
                h += libm::expf(-d * d / self.variance);
            }
            best = best.max(h);
        }
        libm::powf(best, self.bounds.dims() as f32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec;
    use std::vec::Vec;

    /// A 3 × 3 grid (centres 0, ½, 1; σ² = 2/(3−1) = 1, so xᵢ =
    /// exp(−d²/2)) over the box [0, 2] × [−1, 1]. The observation (0.2, 0.4)
    /// normalises to u = (0.1, 0.7); the squared distances to the centres,
    /// worked out by hand, and their exp(−d²/2):
    #[test]
    fn values_by_hand() {
        let bounds = StateBox::new(&[0.0, -1.0], &[2.0, 1.0]).unwrap();
        let rbf = Rbf::new(bounds, 3).unwrap();
        assert_eq!(rbf.variance(), 1.0);
        let expected = [
            // centre (0, 0):   0.1² + 0.7² = 0.50
            0.778_800_8,
            // centre (0, ½):   0.1² + 0.2² = 0.05
            0.975_309_9,
            // centre (0, 1):   0.1² + 0.3² = 0.10
            0.951_229_4,
            // centre (½, 0):   0.4² + 0.7² = 0.65
            0.722_527_4,
            // centre (½, ½):   0.4² + 0.2² = 0.20
            0.904_837_4,
            // centre (½, 1):   0.4² + 0.3² = 0.25
            0.882_496_9,
            // centre (1, 0):   0.9² + 0.7² = 1.30
            0.522_045_8,
            // centre (1, ½):   0.9² + 0.2² = 0.85
            0.653_769_8,
            // centre (1, 1):   0.9² + 0.3² = 0.90
            0.637_628_2,
        ];
        let mut x = [0.0f32; 9];
        rbf.features(&[0.2, 0.4], &mut x).unwrap();
        for (i, (&got, &want)) in x.iter().zip(&expected).enumerate() {
            assert!((got - want).abs() < 2e-7, "feature {i}: {got} vs {want}");
        }
    }

    /// The separable product against the direct formula, in f64, on a
    /// 4-dimensional grid with a narrower variance.
    #[test]
    fn matches_direct_formula() {
        let bounds = StateBox::CARTPOLE;
        let rbf = Rbf::new(bounds, 5).unwrap().with_variance(0.05).unwrap();
        let obs = [0.3f32, -1.7, 0.05, 2.9];
        let mut x = vec![0.0f32; rbf.feature_count()];
        rbf.features(&obs, &mut x).unwrap();
        let u: Vec<f64> = (0..4)
            .map(|j| {
                (f64::from(obs[j]) - f64::from(bounds.low()[j]))
                    / (f64::from(bounds.high()[j]) - f64::from(bounds.low()[j]))
            })
            .collect();
        for (i, &got) in x.iter().enumerate() {
            let mut rest = i;
            let mut d2 = 0.0f64;
            for j in (0..4).rev() {
                let c = (rest % 5) as f64 / 4.0;
                rest /= 5;
                d2 += (u[j] - c) * (u[j] - c);
            }
            let want = (-d2 / (2.0 * 0.05)).exp();
            assert!(
                (f64::from(got) - want).abs() <= 1e-6 * want.max(1e-30) + 1e-12,
                "feature {i}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn clipped_outside_the_box() {
        let rbf = Rbf::new(StateBox::CARTPOLE, 4).unwrap();
        let mut inside = vec![0.0; rbf.feature_count()];
        let mut outside = vec![0.0; rbf.feature_count()];
        rbf.features(&[2.4, -3.0, 0.0, 3.5], &mut inside).unwrap();
        rbf.features(&[50.0, -1e30, 0.0, 7.0], &mut outside)
            .unwrap();
        assert_eq!(inside, outside);
    }

    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn max_sq_norm_bounds_every_state() {
        for (per_dim, variance) in [(6, None), (3, None), (4, Some(0.01))] {
            let mut rbf = Rbf::new(StateBox::MOUNTAIN_CAR, per_dim).unwrap();
            if let Some(v) = variance {
                rbf = rbf.with_variance(v).unwrap();
            }
            let bound = rbf.max_sq_norm();
            let mut x = vec![0.0; rbf.feature_count()];
            let mut largest = 0.0f32;
            for a in 0..=60 {
                for b in 0..=60 {
                    let obs = [-1.2 + 1.8 * a as f32 / 60.0, -0.07 + 0.14 * b as f32 / 60.0];
                    rbf.features(&obs, &mut x).unwrap();
                    largest = largest.max(x.iter().map(|v| v * v).sum());
                }
            }
            // The grid of states above includes the maximiser (the centre
            // of the box for wide Gaussians, a centre for narrow ones) up to
            // grid spacing: the bound is tight and never below.
            assert!(largest <= bound * (1.0 + 1e-5), "{largest} > {bound}");
            assert!(largest >= bound * 0.99, "{largest} ≪ {bound}");
        }
        // n = 6, σ² = 0.4, d = 2: h(½) = 2·(e^−0.625 + e^−0.225 + e^−0.025)
        // = 4.61817 at the centre, where h is largest.
        let rbf = Rbf::new(StateBox::MOUNTAIN_CAR, 6).unwrap();
        assert!((rbf.max_sq_norm() - 4.61817f32 * 4.61817).abs() < 1e-3);
    }

    #[test]
    fn refuses_bad_inputs_and_sizes() {
        let rbf = Rbf::new(StateBox::MOUNTAIN_CAR, 6).unwrap();
        let mut x = [7.0f32; 36];
        assert_eq!(
            rbf.features(&[0.0, f32::NAN], &mut x),
            Err(Error::NonFinite("observation"))
        );
        assert!(matches!(
            rbf.features(&[0.0], &mut x),
            Err(Error::BufferSize { .. })
        ));
        assert!(matches!(
            rbf.features(&[0.0, 0.0], &mut x[..35]),
            Err(Error::BufferSize { .. })
        ));
        assert!(x.iter().all(|&v| v == 7.0), "refused calls wrote features");

        assert!(Rbf::new(StateBox::MOUNTAIN_CAR, 1).is_err());
        assert!(Rbf::new(StateBox::MOUNTAIN_CAR, MAX_RBF_PER_DIM + 1).is_err());
        let eight = StateBox::new(&[0.0; 8], &[1.0; 8]).unwrap();
        // 8⁸ = 2²⁴ is the limit; 9⁸ exceeds it.
        assert_eq!(Rbf::new(eight, 8).unwrap().feature_count(), MAX_FEATURES);
        assert!(Rbf::new(eight, 9).is_err());
        for v in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert!(rbf.with_variance(v).is_err());
        }
    }
}
