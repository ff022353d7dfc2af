//! Benchmarks that print figures. Nothing here asserts a time.

pub mod actor_critic;
pub mod box2d;
pub mod bridge;
pub mod envs;
