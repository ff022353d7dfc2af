//! numpy's random number generation, bit for bit.
//!
//! Gymnasium seeds every environment with
//! `np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))`
//! (`gymnasium/utils/seeding.py`, the same thing as
//! `np.random.default_rng(seed)`). Reproducing Gymnasium's initial states from
//! a seed therefore means reproducing that whole chain:
//!
//! - [`SeedSequence`] turns the seed into PCG64's 256 bits of state
//!   (`numpy/random/bit_generator.pyx`);
//! - [`Pcg64`] is the bit generator (`numpy/random/src/pcg64/pcg64.h`);
//! - [`NumpyGenerator`] draws the floats and integers that Gymnasium asks
//!   for (`numpy/random/_generator.pyx` and
//!   `numpy/random/src/distributions/distributions.c`), and is the
//!   [`RandomSource`](crate::envs::RandomSource) of an experiment;
//! - [`TapeSource`] replays draws recorded from Gymnasium instead, for tests.

mod generator;
mod pcg64;
mod seed_sequence;
mod tape;

pub use generator::NumpyGenerator;
pub use pcg64::Pcg64;
pub use seed_sequence::SeedSequence;
pub use tape::{TapeError, TapeSource};
