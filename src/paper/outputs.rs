//! `results.json` read back, and every output of a plan written from its outcome.

use serde::{Deserialize, Serialize};

#[cfg(feature = "charts")]
use super::charts;
use super::{analysis, csv, markdown, Failure, Outcome, PointResult};
use crate::error::{Error, Result};
use crate::io::ResultSet;

/// What `results.json` holds: the run's settings and its outcome.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Saved {
    pub quick: bool,
    pub wall_s: f64,
    pub threads: usize,
    pub points: Vec<PointResult>,
    pub failures: Vec<Failure>,
}

impl Saved {
    /// Refuse what no run writes: nothing in it, a repeated id, or a measured value that
    /// is not a finite number in its range (the report would show `NaN m`).
    fn validate(&self, path: &std::path::Path) -> Result<()> {
        let bad = |field: String, value: f64, allowed: &str| {
            Err(Error::invalid(
                format!("{} {field}", path.display()),
                value,
                allowed,
            ))
        };
        if self.points.is_empty() && self.failures.is_empty() {
            return Err(Error::invalid(
                format!("{} points", path.display()),
                "[]",
                "at least one point or failure (a run writes one per state point)",
            ));
        }
        let mut ids = std::collections::BTreeSet::new();
        for (k, p) in self.points.iter().enumerate() {
            if !ids.insert(p.id.as_str()) {
                return Err(Error::invalid(
                    format!("{} points[{k}].id", path.display()),
                    &p.id,
                    "an id no other point has",
                ));
            }
            let s = &p.summary;
            let positive = [
                ("d_m", p.d_m),
                ("summary.void_ratio", s.void_ratio),
                ("summary.sigma_n_pa", s.sigma_n_pa),
                ("summary.sigma_n_target_pa", s.sigma_n_target_pa),
                ("summary.shear_velocity_m_per_s", s.shear_velocity_m_per_s),
                ("summary.gamma_dot_d_m_per_s", s.gamma_dot_d_m_per_s),
                ("summary.shear_rate_per_s", s.shear_rate_per_s),
            ];
            for (name, v) in positive {
                if !(v.is_finite() && v > 0.0) {
                    return bad(format!("points[{k}].{name}"), v, "a finite value > 0");
                }
            }
            let errors = [
                ("summary.void_ratio_stderr", s.void_ratio_stderr),
                ("summary.shear_rate_per_s_stderr", s.shear_rate_per_s_stderr),
                ("summary.sigma_n_pa_stderr", s.sigma_n_pa_stderr),
                ("summary.tau_pa_stderr", s.tau_pa_stderr),
            ];
            for (name, v) in errors {
                if !(v.is_finite() && v >= 0.0) {
                    return bad(format!("points[{k}].{name}"), v, "a finite error >= 0");
                }
            }
            if !s.tau_pa.is_finite() {
                return bad(format!("points[{k}].summary.tau_pa"), s.tau_pa, "finite");
            }
        }
        Ok(())
    }
}

/// Read and check a `results.json` written by [`write_outputs`].
pub fn load_results(path: &std::path::Path) -> Result<Saved> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::Io(format!("cannot read {}: {e}", path.display())))?;
    let saved: Saved = serde_json::from_str(&text).map_err(|e| {
        Error::Config(format!(
            "{} is not a bagnold paper results.json: {e}",
            path.display()
        ))
    })?;
    saved.validate(path)?;
    Ok(saved)
}

/// Write `report.md`, the CSVs, `results.json` and (with the `charts` feature) the charts
/// as one result set (each file atomically, `manifest.json` last); returns the analysis
/// behind them. `results_json: false` leaves `results.json` alone and lists it as it is (a
/// replot reads it and must not rewrite it).
pub fn write_outputs(
    set: ResultSet,
    outcome: &Outcome,
    quick: bool,
    wall_s: f64,
    threads: usize,
    results_json: bool,
) -> Result<analysis::Analysis> {
    let mut set = set;
    let results = &outcome.results;
    let a = analysis::analyse(results);
    for (name, text) in csv::csv_files(results, &a) {
        set.write(&name, text.as_bytes())?;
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
    if results_json {
        set.write("results.json", json.as_bytes())?;
    } else {
        set.record("results.json")?;
    }
    #[cfg(feature = "charts")]
    charts::draw_all(&mut set, results, &a)?;
    let md = markdown::markdown(outcome, &a, quick, wall_s, threads)?;
    set.write("report.md", md.as_bytes())?;
    set.finish()?;
    Ok(a)
}
