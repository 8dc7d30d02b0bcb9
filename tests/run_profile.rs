//! `bagnold run` end to end on a shipped profile.
//!
//! Contract: a short run of `profiles/seed-dense.toml` finishes, writes `summary.json`
//! (which parses and has every key the issue names, with finite physical values) and
//! `timeseries.csv` (a header and one row per sample), atomically into `--out`; a bad
//! `--set` value is refused with the key named and a non-zero exit, writing nothing.

use std::process::Command;

fn bagnold(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run bagnold")
}

#[test]
fn short_run_writes_summary_and_timeseries() {
    let out = std::env::temp_dir().join(format!("bagnold-run-test-{}", std::process::id()));
    let o = bagnold(&[
        "run",
        "profiles/seed-dense.toml",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "measure.min_strain=0.5",
        "--set",
        "measure.max_strain=1.0",
        "--set",
        "output.progress=false",
    ]);
    // A run stopped at measure.max_strain before its rule is met: results written, exit 4.
    assert_eq!(
        o.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("not converged"));
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in [
        "sigma_n_pa",
        "sigma_n_pa_stderr",
        "sigma_n_target_pa",
        "tau_pa",
        "stress_ratio",
        "void_ratio",
        "void_ratio_stderr",
        "solid_fraction",
        "shear_rate_per_s",
        "shear_rate_per_s_stderr",
        "gamma_dot_d_m_per_s",
        "inertial_number",
        "kinetic_stress_fraction",
        "d_m",
        "particles",
        "steps",
        "dt_s",
        "strain",
        "steady",
        "stop_reason",
        "energy_closure_rel",
        "wall_s",
        "particle_steps_per_s",
    ] {
        assert!(v.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(v["particles"].as_u64(), Some(912));
    assert_eq!(v["stop_reason"].as_str(), Some("max_strain"));
    let e = v["void_ratio"].as_f64().unwrap();
    assert!(e.is_finite() && e > 0.0, "{e}");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let rows = csv.lines().count();
    // One sample per 0.02 strain up to strain 1: about 50 rows plus the header.
    assert!((45..=56).contains(&rows), "{rows} rows");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn bad_override_is_refused_by_key() {
    let out = std::env::temp_dir().join(format!("bagnold-run-bad-{}", std::process::id()));
    let o = bagnold(&[
        "run",
        "profiles/seed-dense.toml",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "drive.sigma_n_pa=-5",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("drive.sigma_n_pa") && err.contains("-5"),
        "{err}"
    );
    assert!(!out.exists(), "nothing may be written");
}
