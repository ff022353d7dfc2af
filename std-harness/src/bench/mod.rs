//! Benchmarks that print figures. Nothing here asserts a time.

pub mod envs;
