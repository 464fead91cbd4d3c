//! `railvib adapters`: what wgpu finds on this machine.

use crate::solver::gpu::{GpuError, list_adapters};

/// Options of `railvib adapters`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct AdaptersArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Lists the adapters, hardware first; an error (with the install hint) when there is none.
pub fn run(args: &AdaptersArgs) -> anyhow::Result<()> {
    let adapters = list_adapters();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&adapters)?);
    }
    if adapters.is_empty() {
        return Err(GpuError::NoAdapter.into());
    }
    if !args.json {
        println!(
            "{:<40} {:<8} {:<14} {:>14}  driver",
            "adapter", "api", "type", "max binding"
        );
        for a in &adapters {
            let kind = if a.software {
                "Cpu (software)"
            } else {
                a.device_type.as_str()
            };
            let mib = a.max_storage_binding_bytes as f64 / (1024.0 * 1024.0);
            println!(
                "{:<40} {:<8} {:<14} {:>10.0} MiB  {}",
                a.name, a.api, kind, mib, a.driver
            );
        }
        println!(
            "--backend auto uses the first hardware adapter, --adapter <substring> picks one; \
             software adapters are for tests (20-35x slower than --backend cpu)"
        );
    }
    Ok(())
}
