//! `results.json` read back, and every output of a plan written from its outcome.

use serde::{Deserialize, Serialize};

use super::{analysis, charts, csv, markdown, Failure, Outcome, PointResult};
use crate::error::{Error, Result};

/// What `results.json` holds: the run's settings and its outcome.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Saved {
    pub quick: bool,
    pub wall_s: f64,
    pub threads: usize,
    pub points: Vec<PointResult>,
    pub failures: Vec<Failure>,
}

/// Read a `results.json` written by [`write_outputs`].
pub fn load_results(path: &std::path::Path) -> Result<Saved> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::Io(format!("cannot read {}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| {
        Error::Config(format!(
            "{} is not a bagnold paper results.json: {e}",
            path.display()
        ))
    })
}

/// Write `report.md`, the CSVs, `results.json` and the charts into `dir` (each file
/// atomically); returns the analysis behind them.
pub fn write_outputs(
    dir: &std::path::Path,
    outcome: &Outcome,
    quick: bool,
    wall_s: f64,
    threads: usize,
) -> Result<analysis::Analysis> {
    use crate::io::write_atomic;
    std::fs::create_dir_all(dir).map_err(|e| Error::Io(format!("{}: {e}", dir.display())))?;
    let results = &outcome.results;
    let a = analysis::analyse(results);
    for (name, text) in csv::csv_files(results, &a) {
        write_atomic(&dir.join(name), text.as_bytes())?;
    }
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "quick": quick,
        "wall_s": wall_s,
        "threads": threads,
        "analysis": &a,
        "points": results,
        "failures": &outcome.failures,
    }))
    .map_err(|e| Error::Io(e.to_string()))?;
    write_atomic(&dir.join("results.json"), json.as_bytes())?;
    charts::draw_all(dir, results, &a)?;
    let md = markdown::markdown(outcome, &a, quick, wall_s, threads)?;
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(a)
}
