//! Recorded draws played back as a [`RandomSource`], for tests.
//!
//! The reference episodes list every number Gymnasium's environment drew
//! from `np_random` (`reset_tape`, `steps[i].tape`). Feeding them back checks
//! an environment's use of randomness (how many draws, in which order, with
//! which bounds) independently of the generator that produced them.

use std::fmt;

use crate::envs::RandomSource;

/// Why a tape did not fit the draws an environment asked for.
#[derive(Clone, Debug, PartialEq)]
pub enum TapeError {
    /// The environment asked for more numbers than were recorded.
    Exhausted {
        /// Index of the draw that had no recorded value.
        index: usize,
        /// The method called (`uniform`, `integers`, `random`).
        method: &'static str,
    },
    /// The recorded number cannot be what the call would have returned.
    Mismatch {
        /// Index of the recorded draw.
        index: usize,
        /// The method called.
        method: &'static str,
        /// The recorded value.
        value: f64,
        /// Lower bound of the call.
        low: f64,
        /// Upper bound of the call (exclusive).
        high: f64,
    },
    /// The environment finished with recorded numbers left over.
    Unused {
        /// Numbers consumed.
        consumed: usize,
        /// Numbers recorded.
        recorded: usize,
    },
}

impl fmt::Display for TapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TapeError::Exhausted { index, method } => write!(
                f,
                "tape exhausted: draw {index} ({method}) was not recorded"
            ),
            TapeError::Mismatch {
                index,
                method,
                value,
                low,
                high,
            } => write!(
                f,
                "tape mismatch: draw {index} is {value}, which {method}({low}, {high}) cannot return"
            ),
            TapeError::Unused { consumed, recorded } => write!(
                f,
                "tape not used up: {consumed} of {recorded} recorded draws consumed"
            ),
        }
    }
}

impl std::error::Error for TapeError {}

/// A [`RandomSource`] that returns recorded draws in order.
///
/// The trait's methods cannot fail, so the first problem (a draw past the end,
/// or a value the call could not have produced) is kept and reported by
/// [`TapeSource::finish`]; later calls return the lower bound.
///
/// ```
/// use rlcore_harness::envs::RandomSource;
/// use rlcore_harness::np_random::TapeSource;
/// let recorded = [0.25, 3.0];
/// let mut tape = TapeSource::new(&recorded);
/// assert_eq!(tape.uniform(0.0, 1.0), 0.25);
/// assert_eq!(tape.integers(0, 10), 3);
/// assert!(tape.finish().is_ok());
/// ```
#[derive(Clone, Debug)]
pub struct TapeSource<'a> {
    draws: &'a [f64],
    next: usize,
    error: Option<TapeError>,
}

impl<'a> TapeSource<'a> {
    /// A tape over `draws` (integers recorded as their exact `f64` value).
    pub fn new(draws: &'a [f64]) -> Self {
        TapeSource {
            draws,
            next: 0,
            error: None,
        }
    }

    /// Number of draws consumed so far.
    pub fn consumed(&self) -> usize {
        self.next
    }

    /// The first problem met, if any, without checking for leftovers.
    pub fn error(&self) -> Option<&TapeError> {
        self.error.as_ref()
    }

    /// `Ok` if every call got a fitting recorded value and every recorded
    /// value was used.
    pub fn finish(&self) -> Result<(), TapeError> {
        if let Some(error) = &self.error {
            return Err(error.clone());
        }
        if self.next != self.draws.len() {
            return Err(TapeError::Unused {
                consumed: self.next,
                recorded: self.draws.len(),
            });
        }
        Ok(())
    }

    fn take(
        &mut self,
        method: &'static str,
        low: f64,
        high: f64,
        fits: impl Fn(f64) -> bool,
    ) -> f64 {
        if self.error.is_some() {
            return low;
        }
        let index = self.next;
        let Some(&value) = self.draws.get(index) else {
            self.error = Some(TapeError::Exhausted { index, method });
            return low;
        };
        self.next += 1;
        if !fits(value) {
            self.error = Some(TapeError::Mismatch {
                index,
                method,
                value,
                low,
                high,
            });
            return low;
        }
        value
    }
}

impl RandomSource for TapeSource<'_> {
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        // numpy's uniform can round up to `high` itself, so both ends count.
        self.take("uniform", low, high, |v| {
            v >= low.min(high) && v <= low.max(high)
        })
    }

    fn integers(&mut self, low: i64, high: i64) -> i64 {
        let fits = |v: f64| v.fract() == 0.0 && v >= low as f64 && v < high as f64;
        self.take("integers", low as f64, high as f64, fits) as i64
    }

    fn random(&mut self) -> f64 {
        self.take("random", 0.0, 1.0, |v| (0.0..1.0).contains(&v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exhaustion_is_reported_with_the_draw_index() {
        let recorded = [0.5];
        let mut tape = TapeSource::new(&recorded);
        assert_eq!(tape.random(), 0.5);
        tape.uniform(-1.0, 1.0);
        assert_eq!(
            tape.finish(),
            Err(TapeError::Exhausted {
                index: 1,
                method: "uniform"
            })
        );
    }

    #[test]
    fn out_of_range_values_are_mismatches() {
        let recorded = [7.0];
        let mut tape = TapeSource::new(&recorded);
        tape.integers(0, 3);
        assert!(matches!(
            tape.finish(),
            Err(TapeError::Mismatch { index: 0, .. })
        ));

        let recorded = [0.5];
        let mut tape = TapeSource::new(&recorded);
        tape.integers(0, 3);
        assert!(matches!(tape.finish(), Err(TapeError::Mismatch { .. })));
    }

    #[test]
    fn leftover_draws_are_reported() {
        let recorded = [0.1, 0.2];
        let mut tape = TapeSource::new(&recorded);
        tape.random();
        assert_eq!(
            tape.finish(),
            Err(TapeError::Unused {
                consumed: 1,
                recorded: 2
            })
        );
    }
}
