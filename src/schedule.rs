//! Schedules for exploration rates and learning rates.

use crate::Error;

/// A value that changes with a counter (environment steps, updates or
/// episodes, as the user of the schedule decides).
///
/// The seed project decayed ε and α multiplicatively once per episode
/// (`ε ← 0.993·ε`) with a floor, and linearly for its "1 →ᴸ 0.01" rows.
///
/// ```
/// use rlcore::Schedule;
/// let eps = Schedule::Linear { start: 1.0, end: 0.1, steps: 100 };
/// assert_eq!(eps.value(0), 1.0);
/// assert!((eps.value(50) - 0.55).abs() < 1e-6);
/// assert_eq!(eps.value(1000), 0.1);
/// let eps = Schedule::Exponential { start: 1.0, decay: 0.5, floor: 0.2 };
/// assert_eq!(eps.value(1), 0.5);
/// assert_eq!(eps.value(5), 0.2);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Schedule {
    /// Always `value`.
    Constant(f32),
    /// From `start` to `end` in `steps` counts, then `end`.
    Linear {
        /// Value at count 0.
        start: f32,
        /// Value from count `steps` on.
        end: f32,
        /// Length of the ramp.
        steps: u32,
    },
    /// `max(start · decayᵗ, floor)`.
    Exponential {
        /// Value at count 0.
        start: f32,
        /// Factor per count, in `(0, 1]`.
        decay: f32,
        /// Lower bound.
        floor: f32,
    },
}

impl Schedule {
    /// The value at count `t`.
    pub fn value(&self, t: u32) -> f32 {
        match *self {
            Schedule::Constant(v) => v,
            Schedule::Linear { start, end, steps } => {
                if t >= steps {
                    end
                } else {
                    start + (end - start) * (t as f32 / steps as f32)
                }
            }
            Schedule::Exponential {
                start,
                decay,
                floor,
            } => {
                let v = start * libm::powf(decay, t as f32);
                if v > floor {
                    v
                } else {
                    floor
                }
            }
        }
    }

    /// Checks that every value is finite and within `[lo, hi]`, the decay
    /// in `(0, 1]`.
    pub fn validate(&self, field: &'static str, lo: f32, hi: f32) -> Result<(), Error> {
        let in_range = |v: f32| v.is_finite() && v >= lo && v <= hi;
        let ok = match *self {
            Schedule::Constant(v) => in_range(v),
            Schedule::Linear { start, end, .. } => in_range(start) && in_range(end),
            Schedule::Exponential {
                start,
                decay,
                floor,
            } => in_range(start) && in_range(floor) && decay > 0.0 && decay <= 1.0,
        };
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidConfig {
                field,
                reason: "schedule values must be finite and in range (decay in (0, 1])",
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_episode_decay() {
        // The seed's DDPG: ε ← 0.993 ε per episode from 0.9.
        let s = Schedule::Exponential {
            start: 0.9,
            decay: 0.993,
            floor: 0.01,
        };
        let mut eps = 0.9f32;
        for t in 0..100 {
            assert!((s.value(t) - eps).abs() < 1e-4, "t {t}");
            eps *= 0.993;
        }
        assert_eq!(s.value(100_000), 0.01);
    }

    #[test]
    fn validation() {
        assert!(Schedule::Constant(0.5).validate("eps", 0.0, 1.0).is_ok());
        assert!(Schedule::Constant(1.5).validate("eps", 0.0, 1.0).is_err());
        assert!(Schedule::Constant(f32::NAN)
            .validate("eps", 0.0, 1.0)
            .is_err());
        let bad_decay = Schedule::Exponential {
            start: 1.0,
            decay: 1.5,
            floor: 0.0,
        };
        assert!(bad_decay.validate("eps", 0.0, 1.0).is_err());
        let linear = Schedule::Linear {
            start: 1.0,
            end: 0.0,
            steps: 0,
        };
        assert_eq!(linear.value(0), 0.0);
    }
}
