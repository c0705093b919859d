//! Command-line interface. Each subcommand lives in its own file; errors from bad input exit with code 2
//! (nothing written), other failures with code 1.

pub mod alloc;
mod bench_capillary;
mod bench_cmd;
mod bridge_cmd;
mod campaign_cmd;
mod capillary_cmd;
mod pm_cmd;
mod progress;
mod report_cmd;
mod run_cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// A bad input, refused before any work starts (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Refused(pub String);

/// Wrap an input error so that the program exits with code 2.
pub fn refuse(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::Error::new(Refused(e.to_string()))
}

/// What `unsatdem --version` prints after the name: the version and the commit it was built from.
const VERSION_LINE: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (",
    env!("UNSATDEM_COMMIT"),
    ")"
);

#[derive(Parser)]
#[command(
    name = "unsatdem",
    version = VERSION_LINE,
    about = "DEM of unsaturated granular soil with capillary forces"
)]
struct Cli {
    /// Worker threads (default: all cores).
    #[arg(long, global = true)]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the embedded default scenario (a small sample, a few minutes on two cores).
    Demo(run_cmd::DemoArgs),
    /// Run a scenario file.
    Run(run_cmd::RunArgs),
    /// Continue an interrupted run from its last checkpoint.
    Resume(run_cmd::ResumeArgs),
    /// Validate a scenario file and print it fully resolved.
    Check(run_cmd::CheckArgs),
    /// Time the reference DEM workload (model.md §9) on 1 and 2 threads.
    Bench(bench_cmd::Args),
    /// Capillary forces of a packing at one suction (model.md §3).
    Capillary(capillary_cmd::Args),
    /// Force–gap curves of one pair of spheres from the capillary model (model.md §3).
    Bridge(bridge_cmd::Args),
    /// Pore-morphology drainage curve (water retention) of a packing (model.md §4).
    Pm(pm_cmd::Args),
    /// Run a campaign: a matrix of tests over shared preparations, parallel and resumable (model.md §5.6).
    Campaign(campaign_cmd::Args),
    /// Write DIR/report.html (figures, tables, scenario) from a run or campaign folder (model.md §7).
    Report(report_cmd::Args),
}

pub fn main() -> ExitCode {
    alloc::keep_freed_memory();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .init();
    if let Some(n) = cli.threads {
        if n == 0 {
            eprintln!("error: --threads 0: must be at least 1");
            return ExitCode::from(2);
        }
        // More threads than 4 per CPU only slow a run down, and a huge count never starts (each thread
        // reserves its stack): refused before the pool is built.
        let cpus = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
        if n > cpus * 4 {
            eprintln!(
                "error: --threads {n}: more than 4 × the {cpus} CPUs of this machine ({}); use at most {cpus}",
                cpus * 4
            );
            return ExitCode::from(2);
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .expect("thread pool is built once");
    }
    let result = match cli.command {
        Command::Demo(a) => run_cmd::demo(a),
        Command::Run(a) => run_cmd::run(a),
        Command::Resume(a) => run_cmd::resume(a),
        Command::Check(a) => run_cmd::check(a),
        Command::Bench(a) => bench_cmd::run(a, cli.threads),
        Command::Capillary(a) => capillary_cmd::run(a),
        Command::Bridge(a) => bridge_cmd::run(a),
        Command::Pm(a) => pm_cmd::run(a),
        Command::Report(a) => report_cmd::run(a),
        Command::Campaign(a) => campaign_cmd::run(a, cli.threads),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.chain().any(|c| c.downcast_ref::<Refused>().is_some()) {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
