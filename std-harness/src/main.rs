//! `rlcore-harness`: train, evaluate, reproduce and benchmark.

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "rlcore-harness",
    version,
    about = "Experiments and benchmarks for rlcore"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the library version.
    Version,
    /// Re-run recorded Gymnasium episodes on the ports and compare.
    Replay(rlcore_harness::commands::replay::ReplayArgs),
    /// Print environment steps per second (single thread).
    BenchEnvs(rlcore_harness::bench::envs::BenchEnvsArgs),
    /// Time DDPG, TD3 or SAC training runs and evaluate the policies.
    BenchAc(rlcore_harness::bench::actor_critic::BenchAcArgs),
}

fn main() {
    let cli = Cli::parse();
    match cli.command {
        Command::Version => println!("rlcore {}", rlcore::VERSION),
        Command::Replay(args) => std::process::exit(rlcore_harness::commands::replay::run(&args)),
        Command::BenchEnvs(args) => std::process::exit(rlcore_harness::bench::envs::run(&args)),
        Command::BenchAc(args) => {
            std::process::exit(rlcore_harness::bench::actor_critic::run(&args))
        }
    }
}
