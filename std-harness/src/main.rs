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
    /// Train one agent on one environment (writes a run directory).
    Train(rlcore_harness::commands::train::TrainArgs),
    /// A saved agent's greedy returns on an environment.
    Eval(rlcore_harness::commands::eval::EvalArgs),
    /// The random agent's returns on an environment.
    Random(rlcore_harness::commands::random::RandomArgs),
    /// Run the seed project's experiments over several seeds; write a report.
    Reproduce(rlcore_harness::commands::reproduce::ReproduceArgs),
    /// List the named presets, each with the bytes of memory its agent is
    /// built in.
    Presets,
    /// Re-run recorded Gymnasium episodes on the ports and compare.
    Replay(rlcore_harness::commands::replay::ReplayArgs),
    /// Every benchmark below at a short default (about 30 seconds).
    Bench,
    /// Print environment steps per second (single thread).
    BenchEnvs(rlcore_harness::bench::envs::BenchEnvsArgs),
    /// Steps per second through the Gymnasium bridge against Gymnasium alone.
    BenchBridge(rlcore_harness::bench::bridge::BenchBridgeArgs),
    /// Steps per second of the Box2D environments (build with --release).
    BenchBox2d {
        /// Steps per environment.
        #[arg(long, default_value_t = 200_000)]
        steps: usize,
    },
    /// Time DDPG, TD3 or SAC training runs and evaluate the policies.
    BenchAc(rlcore_harness::bench::actor_critic::BenchAcArgs),
}

fn main() {
    let cli = Cli::parse();
    if let Err(message) = rlcore_harness::kernels_from_env() {
        eprintln!("rlcore-harness: {message}");
        std::process::exit(2);
    }
    match cli.command {
        Command::Version => {
            println!("rlcore {}", rlcore::VERSION);
            println!("kernel path: {}", rlcore::linalg::kernel_path().name());
            println!("cpu: {}", rlcore_harness::cpu_model());
        }
        Command::Train(args) => std::process::exit(rlcore_harness::commands::train::main(&args)),
        Command::Eval(args) => std::process::exit(rlcore_harness::commands::eval::main(&args)),
        Command::Random(args) => std::process::exit(rlcore_harness::commands::random::main(&args)),
        Command::Reproduce(args) => {
            std::process::exit(rlcore_harness::commands::reproduce::main(&args))
        }
        Command::Presets => {
            println!(
                "{:<30} {:<28} {:>13}  description",
                "preset", "env", "agent bytes"
            );
            for p in rlcore_harness::experiments::presets::all() {
                let bytes = p.agent.mem_bytes().map_or("-".into(), |b| b.to_string());
                println!(
                    "{:<30} {:<28} {:>13}  {}",
                    p.name, p.env, bytes, p.description
                );
            }
        }
        Command::Replay(args) => std::process::exit(rlcore_harness::commands::replay::run(&args)),
        Command::Bench => std::process::exit(rlcore_harness::bench::all()),
        Command::BenchEnvs(args) => std::process::exit(rlcore_harness::bench::envs::run(&args)),
        Command::BenchBridge(args) => std::process::exit(rlcore_harness::bench::bridge::run(&args)),
        Command::BenchBox2d { steps } => {
            rlcore_harness::bench::box2d::print(&rlcore_harness::bench::box2d::run(steps))
        }
        Command::BenchAc(args) => {
            std::process::exit(rlcore_harness::bench::actor_critic::run(&args))
        }
    }
}
