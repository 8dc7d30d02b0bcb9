//! `bagnold collect DIR`: merge a sweep folder's finished points into `sweep.csv` and
//! `sweep.json`, and list the missing and failed ones.

use std::path::PathBuf;

use bagnold::error::exit;
use bagnold::shear::sweep::collect::{collect, write, CSV_FILE, JSON_FILE};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A sweep folder (the --out of `bagnold sweep`).
    dir: PathBuf,
}

/// Exit 0 when every point finished; 4 (results written, the sweep not complete) when
/// any is missing or failed, after writing the finished ones.
pub fn run(a: Args) -> bagnold::Result<()> {
    let c = collect(&a.dir)?;
    write(&a.dir, &c)?;
    println!(
        "{}: {} of {} points finished -> {}, {}",
        a.dir.display(),
        c.finished.len(),
        c.points,
        a.dir.join(CSV_FILE).display(),
        a.dir.join(JSON_FILE).display()
    );
    let open: Vec<String> = c
        .finished
        .iter()
        .filter(|r| r.stop_reason != "converged")
        .map(|r| r.point.to_string())
        .collect();
    if !open.is_empty() {
        println!(
            "not converged (stopped at measure.max_strain; the row holds its stop_reason): \
             point {}",
            open.join(", ")
        );
    }
    for m in &c.missing {
        println!(
            "missing: point {} ({}){}",
            m.point,
            m.overrides.join(" "),
            if m.started {
                ": started, not finished (running, or killed)"
            } else {
                ": not started"
            }
        );
    }
    for f in &c.failed {
        println!(
            "failed: point {} ({}): {} (exit {})",
            f.point,
            f.overrides.join(" "),
            f.error,
            f.exit_code
        );
    }
    if !c.complete() {
        eprintln!(
            "bagnold: collect: of {} points, {} missing and {} failed; {} holds the {} finished",
            c.points,
            c.missing.len(),
            c.failed.len(),
            CSV_FILE,
            c.finished.len()
        );
        std::process::exit(exit::NOT_CONVERGED);
    }
    Ok(())
}
