//! The `rlcore-harness` subcommands that are more than a line of `main.rs`.

pub mod eval;
pub mod random;
pub mod replay;
pub mod reproduce;
pub mod train;
