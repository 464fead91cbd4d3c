use clap::Parser;

/// Ground-borne vibration from trains over local rail and wheel defects.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: railvib::cli::Command,
}

fn main() -> anyhow::Result<()> {
    Cli::parse().command.run()
}
