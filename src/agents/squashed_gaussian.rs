//! SAC's policy distribution: a diagonal Gaussian over `u`, squashed by
//! `a = tanh(u)` into `(−1, 1)` (Haarnoja et al. 2018a, Appendix C).
//!
//! A policy network's output row is `[mean (d values), log_std (d values)]`.
//! The log standard deviation is clamped to `[LOG_STD_MIN, LOG_STD_MAX]`,
//! as in Haarnoja et al.'s and SB3's code, with zero gradient outside.
//! Samples are reparameterised, `u = mean + σ·ε` with `ε ~ N(0, I)`, so that
//! the actor's loss is differentiated through the sample (Haarnoja et al.
//! 2018a, eq. 11–13).

/// Lower clamp of the log standard deviation.
pub const LOG_STD_MIN: f32 = -20.0;
/// Upper clamp of the log standard deviation.
pub const LOG_STD_MAX: f32 = 2.0;

/// `½·ln(2π)`.
const HALF_LN_TWO_PI: f32 = 0.918_938_5;

/// `ln(1 + eˣ)` without overflow.
fn softplus(x: f32) -> f32 {
    let tail = libm::log1pf(libm::expf(-x.abs()));
    if x > 0.0 {
        x + tail
    } else {
        tail
    }
}

/// `ln(1 − tanh²(u)) = 2·(ln 2 − u − softplus(−2u))`, exact where
/// `1 − tanh²(u)` would round to 0 in `f32` (|u| above about 9).
fn log_one_minus_tanh_sq(u: f32) -> f32 {
    2.0 * (core::f32::consts::LN_2 - u - softplus(-2.0 * u))
}

/// Draws the squashed action for the network row `row` (`2·d` values) and
/// the standard normal draws `eps` (`d` values): writes `a = tanh(mean +
/// σ·ε)` to `action` and returns `log π(a | s)`, by the change of variables
/// (Haarnoja et al. 2018a, eq. 21)
///
/// `log π(a|s) = Σᵢ [log N(uᵢ; meanᵢ, σᵢ²) − ln(1 − tanh²(uᵢ))]`.
///
/// ```
/// use rlcore::agents::squashed_gaussian::sample;
/// let mut a = [0.0];
/// // mean 0, log σ = 0, ε = 0: a = 0 and log π = −½·ln(2π).
/// let log_prob = sample(&[0.0, 0.0], &[0.0], &mut a);
/// assert_eq!(a, [0.0]);
/// assert!((log_prob + 0.918_938_5).abs() < 1e-6);
/// ```
pub fn sample(row: &[f32], eps: &[f32], action: &mut [f32]) -> f32 {
    let d = eps.len();
    let (mean, log_std) = row.split_at(d);
    let mut log_prob = 0.0;
    for i in 0..d {
        let ls = log_std[i].clamp(LOG_STD_MIN, LOG_STD_MAX);
        let u = mean[i] + libm::expf(ls) * eps[i];
        action[i] = libm::tanhf(u);
        // log N(u; mean, σ²) with (u − mean)/σ = ε.
        log_prob += -0.5 * eps[i] * eps[i] - ls - HALF_LN_TWO_PI - log_one_minus_tanh_sq(u);
    }
    log_prob
}

/// The deterministic action `a = tanh(mean)` of the row (the squashed
/// mode of the Gaussian before squashing, which SB3 and Haarnoja et al.
/// evaluate).
pub fn mode(row: &[f32], action: &mut [f32]) {
    let d = action.len();
    for (a, &m) in action.iter_mut().zip(&row[..d]) {
        *a = libm::tanhf(m);
    }
}

/// Backward pass of [`sample`] for one row: given `dL/da` (`grad_action`,
/// `d` values) and `dL/d log π` (`grad_log_prob`), writes `dL/d row`
/// (`2·d` values) along the reparameterised path, using
/// `∂a/∂u = 1 − a²`, `∂ log π/∂u = 2a` (from `−ln(1 − tanh²u)`),
/// `∂u/∂mean = 1`, `∂u/∂ log σ = σ·ε` and `∂ log π/∂ log σ = −1` through the
/// Gaussian's normaliser.
pub fn backward(
    row: &[f32],
    eps: &[f32],
    action: &[f32],
    grad_action: &[f32],
    grad_log_prob: f32,
    grad_row: &mut [f32],
) {
    let d = eps.len();
    let log_std = &row[d..2 * d];
    let (grad_mean, grad_log_std) = grad_row.split_at_mut(d);
    for i in 0..d {
        let a = action[i];
        let grad_u = grad_action[i] * (1.0 - a * a) + grad_log_prob * 2.0 * a;
        grad_mean[i] = grad_u;
        let raw = log_std[i];
        grad_log_std[i] = if (LOG_STD_MIN..=LOG_STD_MAX).contains(&raw) {
            grad_u * libm::expf(raw) * eps[i] - grad_log_prob
        } else {
            0.0
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rng;

    /// The density of `a` integrates to 1 over `(−1, 1)`: the change of
    /// variables is right (a missing or wrong-signed `ln(1 − tanh²)` term
    /// would give an integral far from 1). One dimension, midpoint rule on
    /// 200,000 cells, for several means and deviations, including one
    /// whose mass sits near the edge ±1.
    #[test]
    #[cfg_attr(
        miri,
        ignore = "statistics over many draws or points of safe code: hours under Miri"
    )]
    fn squashed_density_integrates_to_one() {
        for (mean, log_std) in [(0.0f32, 0.0f32), (0.7, -0.5), (-1.2, 0.3), (2.0, -1.0)] {
            let cells = 200_000;
            let width = 2.0 / cells as f64;
            let mut total = 0.0f64;
            for k in 0..cells {
                let a = -1.0 + (k as f64 + 0.5) * width;
                let u = a.atanh();
                let eps = ((u - f64::from(mean)) / f64::from(log_std).exp()) as f32;
                let mut got = [0.0];
                let log_prob = sample(&[mean, log_std], &[eps], &mut got);
                assert!((f64::from(got[0]) - a).abs() < 1e-5);
                total += f64::from(log_prob).exp() * width;
            }
            assert!(
                (total - 1.0).abs() < 2e-3,
                "mean {mean} log_std {log_std}: integral {total}"
            );
        }
    }

    /// The log-probability against the change of variables computed
    /// numerically, in `f64`: `log N(u) − ln |da/du|` with `da/du` by a
    /// central difference of `tanh`, over two dimensions (the terms add).
    #[test]
    fn log_prob_matches_numeric_change_of_variables() {
        let mut rng = Rng::new(4);
        for _ in 0..200 {
            let row = [
                rng.uniform_in(-2.0, 2.0),
                rng.uniform_in(-2.0, 2.0),
                rng.uniform_in(-3.0, 1.5),
                rng.uniform_in(-3.0, 1.5),
            ];
            let eps = [rng.normal(), rng.normal()];
            let mut a = [0.0; 2];
            let log_prob = sample(&row, &eps, &mut a);
            let mut want = 0.0f64;
            for i in 0..2 {
                let sigma = f64::from(row[2 + i]).exp();
                let u = f64::from(row[i]) + sigma * f64::from(eps[i]);
                let z = (u - f64::from(row[i])) / sigma;
                let log_normal =
                    -0.5 * z * z - sigma.ln() - 0.5 * (2.0 * core::f64::consts::PI).ln();
                let h = 1e-5;
                let slope = ((u + h).tanh() - (u - h).tanh()) / (2.0 * h);
                want += log_normal - slope.ln();
            }
            assert!(
                (f64::from(log_prob) - want).abs() < 1e-3 * (1.0 + want.abs()),
                "row {row:?} eps {eps:?}: {log_prob} vs {want}"
            );
        }
        // Far in the tail, where 1 − tanh²(u) is 0 in f32, the value stays
        // finite and equals the asymptote 2|u| − 2 ln 2 of −ln(1 − tanh²u).
        let mut a = [0.0];
        let log_prob = sample(&[20.0, 0.0], &[0.0], &mut a);
        assert_eq!(a, [1.0]);
        let want = -HALF_LN_TWO_PI + 40.0 - 2.0 * core::f32::consts::LN_2;
        assert!((log_prob - want).abs() < 1e-4, "{log_prob} vs {want}");
    }

    /// `backward` against central differences of `L = Σ cᵢ aᵢ + k·log π`
    /// in the row, with ε fixed (the reparameterised path), including a
    /// clamped log σ whose gradient must be 0.
    #[test]
    fn backward_matches_finite_differences() {
        let mut rng = Rng::new(8);
        for trial in 0..50 {
            let mut row = [
                rng.uniform_in(-1.5, 1.5),
                rng.uniform_in(-1.5, 1.5),
                rng.uniform_in(-2.0, 1.0),
                rng.uniform_in(-2.0, 1.0),
            ];
            if trial == 0 {
                row[3] = 3.0; // above LOG_STD_MAX
            }
            let eps = [rng.normal(), rng.normal()];
            let c = [rng.uniform_in(-1.0, 1.0), rng.uniform_in(-1.0, 1.0)];
            let k = rng.uniform_in(-1.0, 1.0);
            let loss = |row: &[f32; 4]| -> f64 {
                let mut a = [0.0; 2];
                let lp = sample(row, &eps, &mut a);
                f64::from(c[0] * a[0] + c[1] * a[1]) + f64::from(k) * f64::from(lp)
            };
            let mut a = [0.0; 2];
            sample(&row, &eps, &mut a);
            let mut grad = [0.0; 4];
            backward(&row, &eps, &a, &c, k, &mut grad);
            for i in 0..4 {
                let h = 1e-3;
                let (mut p, mut m) = (row, row);
                p[i] += h;
                m[i] -= h;
                let numeric = (loss(&p) - loss(&m)) / f64::from(2.0 * h);
                assert!(
                    (f64::from(grad[i]) - numeric).abs() < 2e-3 * (1.0 + numeric.abs()),
                    "trial {trial} entry {i}: {} vs {numeric}",
                    grad[i]
                );
            }
            if trial == 0 {
                assert_eq!(grad[3], 0.0);
            }
        }
    }

    #[test]
    fn mode_is_tanh_of_the_mean() {
        let mut a = [0.0; 2];
        mode(&[0.5, -3.0, 1.0, 1.0], &mut a);
        assert_eq!(a, [libm::tanhf(0.5), libm::tanhf(-3.0)]);
    }
}
