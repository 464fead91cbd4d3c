use clap::Parser;

fn main() -> std::process::ExitCode {
    railvib::report::run_folder::install_panic_hook();
    // SAFETY: no other thread has started yet.
    unsafe { railvib::solver::gpu::quiet_mesa_device_select() };
    let cli = railvib::cli::Cli::parse();
    match railvib::cli::dispatch(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
