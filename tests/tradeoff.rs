//! `bagnold tradeoff --quick` end to end (about a minute on one core: 32 short runs of
//! the 912-particle seed cell at both states).
//!
//! Contract:
//! - the quick plan runs every setting of both states: the reference, four resolutions at
//!   the default skin, three skins at the default resolution, and the default with the law
//!   in f32 lanes (`precision` = `mixed`); every run is stable; each setting is two
//!   realisations (packing seeds), its row says so and gives their spread;
//! - the mixed row's impact restitution is the f64 default's within 1e-6 relative (the
//!   same impact with the law rounded to f32: `tests/mixed_precision.rs` measures 6e-9);
//! - the impact's restitution error falls strictly as the resolution grows (the explicit
//!   integrator converges) and its measured order is between 1 and 2 (measured 1.37: the
//!   velocity-Verlet positions are second order, the damping force is evaluated with the
//!   half-step velocity, first order);
//! - the energy closure falls with the resolution in both states, with a measured order
//!   within [1.7, 2.8] in the dense one (second order: the ledger books the dashpots' and
//!   the slider's work as velocity Verlet applies them; measured 2.20 ± 0.02 with one
//!   realisation; booked with the end force alone it was first order, 1.05 ± 0.07);
//! - the Pareto front marked in `tradeoff.csv` is the front recomputed here from its
//!   columns (no front point dominated, every other point dominated);
//! - the recommended setting passes in both states and no passing setting is cheaper in
//!   total;
//! - a re-run on the same folder runs nothing and writes the same `tradeoff.csv`, bytes;
//! - `--only` with an unknown axis is refused with exit 2, naming the flag and the axes.

use std::collections::HashMap;
use std::path::Path;
use std::process::{Command, Output};

fn bagnold(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run bagnold")
}

fn text(o: &Output) -> String {
    format!(
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

type Row = HashMap<String, String>;

fn rows(dir: &Path) -> Vec<Row> {
    let csv = std::fs::read_to_string(dir.join("tradeoff.csv")).expect("tradeoff.csv");
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

fn f(r: &Row, k: &str) -> f64 {
    r[k].parse()
        .unwrap_or_else(|_| panic!("column {k} = {:?} is not a number", r[k]))
}

#[test]
fn quick_tradeoff_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("t");
    let o = bagnold(&["tradeoff", "--quick", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    for name in [
        "tradeoff.csv",
        "averaging.csv",
        "tradeoff.json",
        "tradeoff.md",
        "tradeoff.png",
        "tradeoff.svg",
        "convergence.png",
        "convergence.svg",
        "manifest.json",
    ] {
        assert!(out.join(name).is_file(), "{name} missing\n{}", text(&o));
    }
    let rows = rows(&out);
    assert_eq!(rows.len(), 16, "8 settings x 2 states");
    for r in &rows {
        assert_eq!(r["status"], "ok", "{r:?}");
        assert_eq!(r["realisations"], "2", "{r:?}");
        let spread = f(r, "spread_ratio");
        assert!(spread.is_finite() && spread >= 0.0, "{r:?}");
    }
    for state in ["dense", "collisional"] {
        let mine: Vec<&Row> = rows.iter().filter(|r| r["state"] == state).collect();
        // The default with the law in f32 lanes, beside the f64 default.
        let default = |precision: &str| {
            let at: Vec<&&Row> = mine
                .iter()
                .filter(|r| {
                    r["steps_per_contact"] == "35"
                        && r["skin_d"] == "0.15"
                        && r["precision"] == precision
                })
                .collect();
            assert_eq!(at.len(), 1, "{state}: one {precision} default row");
            *at[0]
        };
        let (d64, d32) = (default("f64"), default("mixed"));
        let de = (f(d32, "restitution") - f(d64, "restitution")).abs() / f(d64, "restitution");
        assert!(de < 1e-6, "{state}: mixed restitution differs by {de:.3e}");
        // The resolution axis at the default skin in f64, the reference excluded.
        let mut axis: Vec<&&Row> = mine
            .iter()
            .filter(|r| {
                r["skin_d"] == "0.15" && r["reference"] == "false" && r["precision"] == "f64"
            })
            .collect();
        axis.sort_by(|a, b| f(a, "steps_per_contact").total_cmp(&f(b, "steps_per_contact")));
        let spc: Vec<f64> = axis.iter().map(|r| f(r, "steps_per_contact")).collect();
        assert_eq!(spc, [10.0, 20.0, 35.0, 100.0]);
        for w in axis.windows(2) {
            let (a, b) = (
                f(w[0], "restitution_err_rel").abs(),
                f(w[1], "restitution_err_rel").abs(),
            );
            assert!(b < a, "{state}: restitution error {a} -> {b} does not fall");
            let (a, b) = (
                f(w[0], "energy_closure_rel").abs(),
                f(w[1], "energy_closure_rel").abs(),
            );
            assert!(b < a, "{state}: energy closure {a} -> {b} does not fall");
        }
        // The Pareto front, recomputed.
        let pts: Vec<(f64, f64)> = mine
            .iter()
            .map(|r| (f(r, "wall_to_1pct_s"), f(r, "accuracy_rel")))
            .collect();
        for (i, r) in mine.iter().enumerate() {
            let dominated = pts.iter().enumerate().any(|(j, q)| {
                j != i && q.0 <= pts[i].0 && q.1 <= pts[i].1 && (q.0 < pts[i].0 || q.1 < pts[i].1)
            });
            assert_eq!(
                r["pareto"] == "true",
                !dominated,
                "{state}: front marked wrong for {r:?}"
            );
        }
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("tradeoff.json")).unwrap()).unwrap();
    let order = |what: &str, state: &str| {
        json["orders"]
            .as_array()
            .unwrap()
            .iter()
            .find(|o| o["what"] == what && o["state"] == state)
            .and_then(|o| o["order"].as_f64())
            .unwrap_or_else(|| panic!("no order of {what} in {state}"))
    };
    let o_imp = order("restitution error", "impact");
    assert!((1.0..=2.0).contains(&o_imp), "restitution order {o_imp}");
    let o_dense = order("energy closure", "dense");
    assert!(
        (1.7..=2.8).contains(&o_dense),
        "dense closure order {o_dense}"
    );
    // The recommendation: passes everywhere, and the cheapest that does.
    let cost_of = |spc: f64, skin: f64, precision: &str| -> Option<f64> {
        let mine: Vec<&Row> = rows
            .iter()
            .filter(|r| {
                r["reference"] == "false"
                    && f(r, "steps_per_contact") == spc
                    && f(r, "skin_d") == skin
                    && r["precision"] == precision
            })
            .collect();
        (mine.len() == 2 && mine.iter().all(|r| r["passes"] == "true"))
            .then(|| mine.iter().map(|r| f(r, "wall_to_1pct_s")).sum())
    };
    let settings: Vec<(f64, f64, &str)> = rows
        .iter()
        .filter(|r| r["reference"] == "false")
        .map(|r| {
            (
                f(r, "steps_per_contact"),
                f(r, "skin_d"),
                r["precision"].as_str(),
            )
        })
        .collect();
    let best = settings
        .iter()
        .filter_map(|&(n, s, p)| cost_of(n, s, p).map(|c| (n, s, p, c)))
        .min_by(|a, b| a.3.total_cmp(&b.3));
    match (&json["recommended"], best) {
        (serde_json::Value::Null, None) => {}
        (rec, Some((n, s, p, _))) => {
            assert_eq!(rec["steps_per_contact"].as_f64(), Some(n), "{rec}");
            assert_eq!(rec["skin_d"].as_f64(), Some(s), "{rec}");
            assert_eq!(rec["precision"].as_str(), Some(p), "{rec}");
        }
        (rec, None) => panic!("recommended {rec} but no setting passes in both states"),
    }
    // A re-run reads what is there.
    let before = std::fs::read(out.join("tradeoff.csv")).unwrap();
    let o = bagnold(&["tradeoff", "--quick", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("done before").count(), 32, "{}", text(&o));
    assert_eq!(std::fs::read(out.join("tradeoff.csv")).unwrap(), before);
}

#[test]
fn unknown_axis_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("t");
    let o = bagnold(&[
        "tradeoff",
        "--quick",
        "--only",
        "tolerance",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--only")
            && err.contains("tolerance")
            && err.contains("skin")
            && err.contains("precision"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written for a refused plan");
}
