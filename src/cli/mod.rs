//! Subcommands of the `bagnold` binary.

use clap::{Parser, Subcommand};

mod bench;
mod collect;
mod collide;
mod export;
mod paper;
mod progress;
mod run;
mod sweep;
mod target;
mod tradeoff;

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
    /// List, run one point of, or run all points of a profile's [sweep] (Slurm arrays, GNU parallel).
    Sweep(sweep::Args),
    /// Merge a sweep folder's finished points into sweep.csv and sweep.json.
    Collect(collect::Args),
    /// Speed against accuracy: sweep the resolution and the skin on the seed cell, chart
    /// each setting's error against its cost, name the recommended setting.
    Tradeoff(tradeoff::Args),
}

/// Say so when more threads are asked for than the machine has cores: they only share
/// the cores, and the run is slower than on as many threads as cores.
pub fn warn_threads(threads: Option<usize>) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if let Some(n) = threads.filter(|&n| n > cores) {
        eprintln!("bagnold: warning: --threads {n} on {cores} cores; more threads than cores only share them");
    }
}

/// Where the command is, for the message on SIGINT or SIGTERM.
static WHERE: std::sync::Mutex<String> = std::sync::Mutex::new(String::new());

/// Record where the command is (a run's strain, a trial), for an interruption to report.
pub fn at(place: String) {
    *WHERE.lock().unwrap_or_else(|e| e.into_inner()) = place;
}

/// The checkpoint `--resume DIR` continues from, or the error saying there is none (and
/// whether the `what` there — "run", "search" — is complete already).
pub fn resume_checkpoint(dir: &std::path::Path, what: &str) -> bagnold::Result<std::path::PathBuf> {
    let path = dir.join(bagnold::shear::checkpoint::FILE);
    if path.exists() {
        return Ok(path);
    }
    let done = dir.join(bagnold::io::MANIFEST).exists();
    Err(bagnold::Error::Io(format!(
        "--resume {}: no checkpoint {} to continue from{}",
        dir.display(),
        path.display(),
        if done {
            format!(" (the {what} there is complete: its manifest.json is written)")
        } else {
            String::new()
        }
    )))
}

/// Where the command is now (see [`at`]).
pub fn place() -> String {
    WHERE.lock().map(|w| w.clone()).unwrap_or_default()
}

/// On SIGINT or SIGTERM: a command that checkpoints (`run`, `paper`) is asked to stop
/// after its current step, to write its checkpoint and say where it stopped (exit 130);
/// any other, or on a second signal, say where the command stopped and exit 130. Result
/// files are written atomically and a run's set is complete only with its manifest.json,
/// so nothing half-written is left to be mistaken for a result.
fn on_interrupt() {
    if bagnold::shear::checkpoint::request_stop() {
        return;
    }
    let place = place();
    eprintln!(
        "bagnold: interrupted{}; the results of the interrupted run were not written (a \
         result folder is complete only with its manifest.json)",
        if place.is_empty() {
            String::new()
        } else {
            format!(" at {place}")
        }
    );
    std::process::exit(130);
}

pub fn run() -> bagnold::Result<()> {
    // Without a handler the signal's default ends the process as well; the handler only
    // adds the message.
    let _ = ctrlc::set_handler(on_interrupt);
    let cli = Cli::parse();
    match cli.command {
        Command::Collide(a) => collide::run(a),
        Command::Run(a) => run::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Target(a) => target::run(a),
        Command::Paper(a) => paper::run(a),
        Command::Export(a) => export::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Collect(a) => collect::run(a),
        Command::Tradeoff(a) => tradeoff::run(a),
    }
}

/// `--threads N`: a count >= 1, refused when the flags are read (before a profile is
/// loaded or a cell built).
pub fn thread_count(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("a thread count >= 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("a thread count >= 1 ({e})")),
    }
}

/// `--jobs N`: a count >= 1, refused when the flags are read.
pub fn job_count(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("a count of points at once >= 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("a count of points at once >= 1 ({e})")),
    }
}
