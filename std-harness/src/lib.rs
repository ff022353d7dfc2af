//! The std side of rlcore: ports of Gymnasium's environments, the seed
//! project's experiments, benchmarks and the `rlcore-harness` command-line tool.

#![deny(missing_docs)]

pub mod bench;
pub mod box2d;
pub mod commands;
pub mod envs;
pub mod experiments;
pub mod learners;
pub mod np_random;
pub mod plots;
pub mod reference;
pub mod render;
