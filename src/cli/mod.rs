//! The command line: one subcommand per task, each in its own module.

pub mod adapters;
pub mod assess;
pub mod bench;
pub mod run;

use clap::{Parser, Subcommand};

/// railvib: ground-borne vibration from trains over local rail and wheel defects.
#[derive(Debug, Parser)]
#[command(name = "railvib", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario file and write its results to a new run folder.
    Run(run::RunArgs),
    /// Vibration indicators of every receiver in a CSV of velocity time histories.
    Assess(assess::AssessArgs),
    /// List the GPU adapters wgpu finds.
    Adapters(adapters::AdaptersArgs),
    /// Element-steps per second of every available backend at a few mesh sizes.
    Bench(bench::BenchArgs),
}

/// Runs the parsed command line.
pub fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run(args) => run::run(&args),
        Command::Assess(args) => assess::run(&args),
        Command::Adapters(args) => adapters::run(&args),
        Command::Bench(args) => bench::run(&args),
    }
}
