//! The std side of rlcore: ports of Gymnasium's environments, the seed
//! project's experiments, benchmarks and the `rlcore-harness` command-line tool.

pub mod bench;
pub mod box2d;
pub mod envs;
pub mod render;
