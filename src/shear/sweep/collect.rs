//! Merging a sweep folder's finished points into one table: `sweep.csv` and
//! `sweep.json`, one row per finished point: the point, its swept values, then the main
//! results of its `summary.json` with their batch-means standard errors, and its stop
//! reason. Missing and failed points are listed in `sweep.json` (failed ones with their
//! errors) and left out of the CSV.
//!
//! Errors of derived quantities: γ̇d's is γ̇'s times d (d is fixed); the inertial number
//! I = γ̇d/√(σn/ρ) and the stress ratio μ = τ/σn have first-order errors, taking the
//! errors of γ̇, σn and τ as independent: δI/I = √((δγ̇/γ̇)² + (δσn/2σn)²),
//! δμ/μ = √((δτ/τ)² + (δσn/σn)²).

use std::path::Path;

use serde::Serialize;

use super::folder::{state, ErrorRecord, Plan, PlanPoint, PointState};
use crate::error::Result;
use crate::io::write_atomic;

/// The merged table's file names, in the sweep folder.
pub const CSV_FILE: &str = "sweep.csv";
pub const JSON_FILE: &str = "sweep.json";

/// The result columns after the swept keys, in order.
pub const RESULT_COLUMNS: [&str; 13] = [
    "void_ratio",
    "void_ratio_stderr",
    "gamma_dot_d_m_per_s",
    "gamma_dot_d_m_per_s_stderr",
    "inertial_number",
    "inertial_number_stderr",
    "stress_ratio",
    "stress_ratio_stderr",
    "sigma_n_pa",
    "sigma_n_pa_stderr",
    "shear_rate_per_s",
    "strain",
    "stop_reason",
];

/// One finished point's row.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub point: usize,
    pub values: serde_json::Map<String, serde_json::Value>,
    pub void_ratio: Option<f64>,
    pub void_ratio_stderr: Option<f64>,
    pub gamma_dot_d_m_per_s: Option<f64>,
    pub gamma_dot_d_m_per_s_stderr: Option<f64>,
    pub inertial_number: Option<f64>,
    pub inertial_number_stderr: Option<f64>,
    pub stress_ratio: Option<f64>,
    pub stress_ratio_stderr: Option<f64>,
    pub sigma_n_pa: Option<f64>,
    pub sigma_n_pa_stderr: Option<f64>,
    pub shear_rate_per_s: Option<f64>,
    pub strain: Option<f64>,
    pub stop_reason: String,
}

/// A point without a result.
#[derive(Clone, Debug, Serialize)]
pub struct Missing {
    pub point: usize,
    pub overrides: Vec<String>,
    /// Its folder exists (running, or killed while running).
    pub started: bool,
}

/// What `collect` found (`sweep.json`).
#[derive(Clone, Debug, Serialize)]
pub struct Collected {
    pub profile: String,
    pub keys: Vec<String>,
    pub points: usize,
    pub finished: Vec<Row>,
    pub missing: Vec<Missing>,
    pub failed: Vec<ErrorRecord>,
}

impl Collected {
    /// Every point finished.
    pub fn complete(&self) -> bool {
        self.missing.is_empty() && self.failed.is_empty()
    }
}

/// A summary's number by key; null (a NaN or infinity written by serde_json) is `None`.
fn num(s: &serde_json::Value, key: &str) -> Option<f64> {
    s.get(key).and_then(serde_json::Value::as_f64)
}

/// `x · √(Σ (δᵢ/xᵢ)²)` over (error, value) terms, `None` if any is absent.
fn relative(x: Option<f64>, terms: &[(Option<f64>, Option<f64>)]) -> Option<f64> {
    let sum = terms.iter().try_fold(0.0, |acc, &(dv, v)| {
        let r = dv? / v?;
        Some(acc + r * r)
    })?;
    Some(x?.abs() * sum.sqrt()).filter(|v| v.is_finite())
}

/// Why a summary cannot be a row: a key every summary has is absent.
fn row(p: &PlanPoint, s: &serde_json::Value) -> std::result::Result<Row, String> {
    for key in [
        "void_ratio",
        "shear_rate_per_s",
        "sigma_n_pa",
        "d_m",
        "stop_reason",
    ] {
        if s.get(key).is_none() {
            return Err(format!("summary.json lacks `{key}`"));
        }
    }
    let g = num(s, "shear_rate_per_s");
    let g_e = num(s, "shear_rate_per_s_stderr");
    let sig = num(s, "sigma_n_pa");
    let sig_e = num(s, "sigma_n_pa_stderr");
    let tau = num(s, "tau_pa");
    let tau_e = num(s, "tau_pa_stderr");
    let d = num(s, "d_m");
    let inertial = num(s, "inertial_number");
    let mu = num(s, "stress_ratio");
    let half = |v: Option<f64>| v.map(|v| 2.0 * v);
    Ok(Row {
        point: p.point,
        values: p.values.clone(),
        void_ratio: num(s, "void_ratio"),
        void_ratio_stderr: num(s, "void_ratio_stderr"),
        gamma_dot_d_m_per_s: num(s, "gamma_dot_d_m_per_s"),
        gamma_dot_d_m_per_s_stderr: g_e.zip(d).map(|(e, d)| e * d),
        inertial_number: inertial,
        inertial_number_stderr: relative(inertial, &[(g_e, g), (sig_e, half(sig))]),
        stress_ratio: mu,
        stress_ratio_stderr: relative(mu, &[(tau_e, tau), (sig_e, sig)]),
        sigma_n_pa: sig,
        sigma_n_pa_stderr: sig_e,
        shear_rate_per_s: g,
        strain: num(s, "strain"),
        stop_reason: s["stop_reason"].as_str().unwrap_or("").to_string(),
    })
}

/// Read every point's state in the sweep folder `dir`.
pub fn collect(dir: &Path) -> Result<Collected> {
    let plan = Plan::read(dir)?;
    let mut out = Collected {
        profile: plan.profile.clone(),
        keys: plan.keys.clone(),
        points: plan.points.len(),
        finished: Vec::new(),
        missing: Vec::new(),
        failed: Vec::new(),
    };
    for p in &plan.points {
        match state(dir, p) {
            PointState::Finished(s) => match row(p, &s) {
                Ok(r) => out.finished.push(r),
                Err(error) => out.failed.push(ErrorRecord {
                    point: p.point,
                    overrides: p.overrides.clone(),
                    error,
                    exit_code: crate::error::exit::IO,
                }),
            },
            PointState::Failed(record) => out.failed.push(record),
            PointState::Missing { started } => out.missing.push(Missing {
                point: p.point,
                overrides: p.overrides.clone(),
                started,
            }),
        }
    }
    Ok(out)
}

/// A CSV field: quoted when it holds a comma, a quote or a line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A swept value as a CSV field: numbers and booleans as written, strings as themselves.
fn value_field(v: Option<&serde_json::Value>) -> String {
    match v {
        None | Some(serde_json::Value::Null) => String::new(),
        Some(serde_json::Value::String(s)) => field(s),
        Some(other) => field(&other.to_string()),
    }
}

/// The finished points as CSV: `point`, the swept keys, then [`RESULT_COLUMNS`]; an absent
/// (non-finite) number is an empty field. Numbers in the shortest form that reads back to
/// the same f64.
pub fn csv(c: &Collected) -> String {
    let mut s = String::from("point");
    for k in c.keys.iter().map(String::as_str).chain(RESULT_COLUMNS) {
        s.push(',');
        s.push_str(&field(k));
    }
    s.push('\n');
    let n = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for r in &c.finished {
        let mut cells = vec![r.point.to_string()];
        cells.extend(c.keys.iter().map(|k| value_field(r.values.get(k))));
        cells.extend([
            n(r.void_ratio),
            n(r.void_ratio_stderr),
            n(r.gamma_dot_d_m_per_s),
            n(r.gamma_dot_d_m_per_s_stderr),
            n(r.inertial_number),
            n(r.inertial_number_stderr),
            n(r.stress_ratio),
            n(r.stress_ratio_stderr),
            n(r.sigma_n_pa),
            n(r.sigma_n_pa_stderr),
            n(r.shear_rate_per_s),
            n(r.strain),
            field(&r.stop_reason),
        ]);
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// Write `sweep.csv` and `sweep.json` into `dir` (each atomically).
pub fn write(dir: &Path, c: &Collected) -> Result<()> {
    let json = serde_json::to_string_pretty(c)
        .map_err(|e| crate::error::Error::Io(format!("{JSON_FILE}: {e}")))?;
    write_atomic(&dir.join(CSV_FILE), csv(c).as_bytes())?;
    write_atomic(&dir.join(JSON_FILE), json.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_errors_are_first_order_and_csv_fields_are_quoted() {
        // I = 0.5 with δγ̇/γ̇ = 0.03 and δσ/σ = 0.08 (so δσ/2σ = 0.04): δI = 0.5 · 0.05.
        let i = relative(
            Some(0.5),
            &[(Some(0.3), Some(10.0)), (Some(8.0), Some(200.0))],
        );
        assert!((i.unwrap() - 0.025).abs() < 1e-15, "{i:?}");
        assert_eq!(relative(Some(0.5), &[(None, Some(1.0))]), None);
        assert_eq!(field("a,b"), "\"a,b\"");
        assert_eq!(field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(value_field(Some(&serde_json::json!(950.0))), "950.0");
        assert_eq!(value_field(Some(&serde_json::json!("mass"))), "mass");
    }
}
