//! The `rlcore-harness` subcommands that are more than a line of `main.rs`.

pub mod replay;
