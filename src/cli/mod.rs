//! The command line: one subcommand per task.

pub mod assess;

/// railvib subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Vibration indicators of every receiver in a CSV of velocity time histories.
    Assess(assess::AssessArgs),
}

impl Command {
    /// Runs the subcommand.
    pub fn run(&self) -> anyhow::Result<()> {
        match self {
            Command::Assess(args) => assess::run(args),
        }
    }
}
