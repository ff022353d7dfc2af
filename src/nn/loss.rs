//! Loss functions returning their value and their gradient.
//!
//! Each function writes `dL/dpred` into `grad` and returns `L`, the mean over
//! elements (regression losses) or over rows (classification losses), as
//! PyTorch's `reduction="mean"` does, so that gradients do not grow with the
//! batch size.

use super::activation::sigmoid;
use crate::error::check_len;
use crate::Error;

/// Probabilities are clamped to `[EPS, 1 − EPS]` inside logarithms.
pub const EPS: f32 = 1e-7;

/// A regression loss for one prediction, as used by value-based agents.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Regression {
    /// Squared error `(p − t)²`.
    Mse,
    /// Huber loss (smooth L1, Huber 1964): `½d²` for `|d| ≤ δ`, else
    /// `δ(|d| − ½δ)`, with `d = p − t`.
    Huber {
        /// The threshold `δ` between the quadratic and linear parts.
        delta: f32,
    },
}

impl Regression {
    /// The loss of one prediction and its derivative with respect to `pred`.
    #[inline]
    pub fn eval(self, pred: f32, target: f32) -> (f32, f32) {
        let d = pred - target;
        match self {
            Regression::Mse => (d * d, 2.0 * d),
            Regression::Huber { delta } => {
                if d.abs() <= delta {
                    (0.5 * d * d, d)
                } else {
                    (delta * (d.abs() - 0.5 * delta), delta * d.signum())
                }
            }
        }
    }

    /// Mean loss over `pred`, gradient into `grad`.
    pub fn mean(self, pred: &[f32], target: &[f32], grad: &mut [f32]) -> Result<f32, Error> {
        check_len("target", pred.len(), target.len())?;
        check_len("grad", pred.len(), grad.len())?;
        if pred.is_empty() {
            return Ok(0.0);
        }
        let scale = 1.0 / pred.len() as f32;
        let mut total = 0.0;
        for ((g, &p), &t) in grad.iter_mut().zip(pred).zip(target) {
            let (value, slope) = self.eval(p, t);
            total += value;
            *g = slope * scale;
        }
        Ok(total * scale)
    }
}

/// Mean squared error over all elements.
pub fn mse(pred: &[f32], target: &[f32], grad: &mut [f32]) -> Result<f32, Error> {
    Regression::Mse.mean(pred, target, grad)
}

/// Mean Huber loss over all elements.
pub fn huber(pred: &[f32], target: &[f32], delta: f32, grad: &mut [f32]) -> Result<f32, Error> {
    Regression::Huber { delta }.mean(pred, target, grad)
}

/// Cross-entropy of softmax(`logits`) against target distributions, rows of
/// `classes`, mean over rows; the gradient is with respect to the logits
/// (`softmax(z)·Σt − t`), which is why the network's last layer stays linear.
pub fn softmax_cross_entropy(
    logits: &[f32],
    targets: &[f32],
    classes: usize,
    grad: &mut [f32],
) -> Result<f32, Error> {
    check_len("targets", logits.len(), targets.len())?;
    check_len("grad", logits.len(), grad.len())?;
    if classes == 0 || !logits.len().is_multiple_of(classes) {
        return Err(Error::InvalidShape(
            "logits are not whole rows of `classes`",
        ));
    }
    let rows = logits.len() / classes;
    if rows == 0 {
        return Ok(0.0);
    }
    let scale = 1.0 / rows as f32;
    let mut total = 0.0;
    for ((z, t), g) in logits
        .chunks_exact(classes)
        .zip(targets.chunks_exact(classes))
        .zip(grad.chunks_exact_mut(classes))
    {
        let mut max = f32::NEG_INFINITY;
        for &v in z {
            max = if v > max { v } else { max };
        }
        let mut sum_exp = 0.0;
        for &v in z {
            sum_exp += libm::expf(v - max);
        }
        let log_sum = max + libm::logf(sum_exp);
        let mut mass = 0.0;
        for (&v, &t) in z.iter().zip(t) {
            total -= t * (v - log_sum);
            mass += t;
        }
        for ((g, &v), &t) in g.iter_mut().zip(z).zip(t) {
            *g = (libm::expf(v - log_sum) * mass - t) * scale;
        }
    }
    Ok(total * scale)
}

/// Binary cross-entropy of probabilities `prob` (sigmoid outputs) against
/// targets in `[0, 1]`, mean over elements; probabilities are clamped to
/// `[EPS, 1 − EPS]`.
pub fn binary_cross_entropy(prob: &[f32], target: &[f32], grad: &mut [f32]) -> Result<f32, Error> {
    check_len("target", prob.len(), target.len())?;
    check_len("grad", prob.len(), grad.len())?;
    if prob.is_empty() {
        return Ok(0.0);
    }
    let scale = 1.0 / prob.len() as f32;
    let mut total = 0.0;
    for ((g, &p), &t) in grad.iter_mut().zip(prob).zip(target) {
        let p = p.clamp(EPS, 1.0 - EPS);
        total -= t * libm::logf(p) + (1.0 - t) * libm::logf(1.0 - p);
        *g = (p - t) / (p * (1.0 - p)) * scale;
    }
    Ok(total * scale)
}

/// Binary cross-entropy computed from logits (`σ(z)` implied), which is
/// stable for large `|z|`; the gradient `σ(z) − t` is with respect to `z`.
pub fn binary_cross_entropy_with_logits(
    logits: &[f32],
    target: &[f32],
    grad: &mut [f32],
) -> Result<f32, Error> {
    check_len("target", logits.len(), target.len())?;
    check_len("grad", logits.len(), grad.len())?;
    if logits.is_empty() {
        return Ok(0.0);
    }
    let scale = 1.0 / logits.len() as f32;
    let mut total = 0.0;
    for ((g, &z), &t) in grad.iter_mut().zip(logits).zip(target) {
        // max(z, 0) − z·t + log(1 + e^(−|z|)): no overflow for any z.
        total += z.max(0.0) - z * t + libm::log1pf(libm::expf(-z.abs()));
        *g = (sigmoid(z) - t) * scale;
    }
    Ok(total * scale)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec::Vec;

    /// Central differences in f64 around `x` against the analytic gradient.
    fn check(name: &str, x: &[f32], f: &dyn Fn(&[f32], &mut [f32]) -> f32) {
        let mut grad = std::vec![0.0; x.len()];
        f(x, &mut grad);
        let mut scratch = std::vec![0.0; x.len()];
        for i in 0..x.len() {
            let h = 1e-3f32;
            let mut p: Vec<f32> = x.to_vec();
            let mut m: Vec<f32> = x.to_vec();
            p[i] += h;
            m[i] -= h;
            let numeric = (f64::from(f(&p, &mut scratch)) - f64::from(f(&m, &mut scratch)))
                / f64::from(2.0 * h);
            assert!(
                (numeric - f64::from(grad[i])).abs() < 1e-3 * (1.0 + numeric.abs()),
                "{name} element {i}: analytic {} numeric {numeric}",
                grad[i]
            );
        }
    }

    #[test]
    fn gradients_match_finite_differences() {
        let pred = [0.3f32, -1.2, 2.5, 0.05, -0.4, 1.9];
        let target = [0.1f32, -0.2, 0.5, 0.05, 1.0, -1.0];
        check("mse", &pred, &|p, g| mse(p, &target, g).unwrap());
        check("huber", &pred, &|p, g| huber(p, &target, 1.0, g).unwrap());
        let onehot = [0.0f32, 1.0, 0.0, 0.2, 0.3, 0.5];
        check("softmax_ce", &pred, &|p, g| {
            softmax_cross_entropy(p, &onehot, 3, g).unwrap()
        });
        let prob = [0.3f32, 0.9, 0.05, 0.6, 0.45, 0.7];
        let labels = [0.0f32, 1.0, 0.0, 1.0, 0.3, 1.0];
        check("bce", &prob, &|p, g| {
            binary_cross_entropy(p, &labels, g).unwrap()
        });
        check("bce_logits", &pred, &|p, g| {
            binary_cross_entropy_with_logits(p, &labels, g).unwrap()
        });
    }

    #[test]
    fn values_by_hand() {
        let mut g = [0.0; 2];
        assert_eq!(mse(&[1.0, 3.0], &[0.0, 1.0], &mut g).unwrap(), 2.5);
        assert_eq!(g, [1.0, 2.0]);
        // Quadratic inside δ, linear outside: ½·0.25 and 1·(3 − ½).
        assert_eq!(
            huber(&[0.5, 3.0], &[0.0, 0.0], 1.0, &mut g).unwrap(),
            (0.125 + 2.5) / 2.0
        );
        assert_eq!(g, [0.25, 0.5]);
        // Uniform logits: loss ln 3 whatever the class.
        let mut g3 = [0.0; 3];
        let l = softmax_cross_entropy(&[2.0, 2.0, 2.0], &[0.0, 0.0, 1.0], 3, &mut g3).unwrap();
        assert!((l - libm::logf(3.0)).abs() < 1e-6);
        // Huge logits do not overflow.
        let l = softmax_cross_entropy(&[1e4, 0.0, -1e4], &[1.0, 0.0, 0.0], 3, &mut g3).unwrap();
        assert!(l.is_finite() && l.abs() < 1e-3);
        let l = binary_cross_entropy_with_logits(&[100.0, -100.0], &[0.0, 1.0], &mut g).unwrap();
        assert!((l - 100.0).abs() < 1e-3);
        assert!(binary_cross_entropy(&[0.0, 1.0], &[0.0, 1.0], &mut g).unwrap() < 1e-6);
    }

    #[test]
    fn shapes_are_checked() {
        let mut g = [0.0; 2];
        assert!(mse(&[1.0, 2.0], &[1.0], &mut g).is_err());
        assert!(softmax_cross_entropy(&[1.0, 2.0], &[1.0, 0.0], 3, &mut g).is_err());
        assert!(softmax_cross_entropy(&[1.0, 2.0], &[1.0, 0.0], 0, &mut g).is_err());
    }
}
