//! Subcommands of the `bagnold` binary.

use clap::{Parser, Subcommand};

mod bench;
mod collide;
mod export;
mod paper;
mod run;
mod target;

#[derive(Parser)]
#[command(
    name = "bagnold",
    version,
    about = "DEM engine for granular shear flows"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one impact (sphere-sphere or sphere-wall) and report the rebound.
    Collide(collide::Args),
    /// Run a shear-cell profile to a steady state; writes summary.json and timeseries.csv.
    Run(run::Args),
    /// Time the standard benchmark scenes (particle-steps per second).
    Bench(bench::Args),
    /// Find the shear velocity that gives a target void ratio at the profile's stress.
    Target(target::Args),
    /// Reproduce the seed paper: Tables 2-3, Figures 3-5 and the cell-size check.
    Paper(paper::Args),
    /// Write a prepared state as a LAMMPS data file (the same particles for both engines).
    Export(export::Args),
}

/// Say so when more threads are asked for than the machine has cores: they only share
/// the cores, and the run is slower than on as many threads as cores.
pub fn warn_threads(threads: Option<usize>) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if let Some(n) = threads.filter(|&n| n > cores) {
        eprintln!("bagnold: warning: --threads {n} on {cores} cores; more threads than cores only share them");
    }
}

pub fn run() -> bagnold::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Collide(a) => collide::run(a),
        Command::Run(a) => run::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Target(a) => target::run(a),
        Command::Paper(a) => paper::run(a),
        Command::Export(a) => export::run(a),
    }
}
