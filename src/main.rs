use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = railvib::cli::Cli::parse();
    match railvib::cli::dispatch(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
