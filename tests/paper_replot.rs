//! `bagnold paper --replot DIR`: read-only on its input, and refusing what no run writes.
//!
//! Contract: replotting the committed full run (`docs/paper/`) into a new folder writes
//! every file there byte for byte (the report, CSVs, charts, and `results.json` copied);
//! replotting in place leaves `results.json` untouched; a `results.json` with no points,
//! or with a measured value out of its range, exits 2 naming the file and the field, and
//! writes no report.

use std::path::Path;
use std::process::{Command, Output};

fn replot(dir: &Path, out: Option<&Path>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_bagnold"));
    c.args(["paper", "--replot"]).arg(dir);
    if let Some(o) = out {
        c.arg("--out").arg(o);
    }
    c.output().unwrap()
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.file_name().unwrap() != "README.md")
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    v.sort();
    v
}

/// The same files (README.md aside) with the same bytes in both folders.
fn same_files(committed: &Path, written: &Path) {
    let (want, got) = (files(committed), files(written));
    assert_eq!(
        want.iter().map(|f| &f.0).collect::<Vec<_>>(),
        got.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for ((name, a), (_, b)) in want.iter().zip(&got) {
        assert!(a == b, "{name} differs from the committed one");
    }
}

#[test]
fn replot_reproduces_the_committed_run_and_leaves_its_input_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let elsewhere = tmp.path().join("elsewhere");
    let o = replot(Path::new("docs/paper"), Some(&elsewhere));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    same_files(Path::new("docs/paper"), &elsewhere);
    // In place: the input is not rewritten.
    let before = std::fs::read(elsewhere.join("results.json")).unwrap();
    let o = replot(&elsewhere, None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(elsewhere.join("results.json")).unwrap(),
        before
    );
}

#[test]
fn replot_refuses_results_no_run_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    std::fs::write(
        empty.join("results.json"),
        r#"{"quick": false, "wall_s": 1.0, "threads": 1, "points": [], "failures": []}"#,
    )
    .unwrap();
    let o = replot(&empty, None);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains("results.json points"), "{msg}");
    assert!(!empty.join("report.md").exists());

    // One point of the committed run with a negative void ratio.
    let text = std::fs::read_to_string("docs/paper/results.json").unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["points"][0]["summary"]["void_ratio"] = serde_json::json!(-1.0);
    let bad = tmp.path().join("bad");
    std::fs::create_dir(&bad).unwrap();
    std::fs::write(bad.join("results.json"), v.to_string()).unwrap();
    let o = replot(&bad, None);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(
        msg.contains("points[0].summary.void_ratio") && msg.contains("-1"),
        "{msg}"
    );
    assert!(!bad.join("report.md").exists());
}

/// A loose-rows folder (`bagnold paper --only loose-rows`) replots from its
/// `loose-rows.json`: the committed one (`docs/paper/loose-rows/`) byte for byte, the JSON's
/// floats read back to the same bits; a file that is not one is refused by name, nothing
/// written.
#[test]
fn replot_reproduces_the_committed_loose_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let elsewhere = tmp.path().join("loose");
    let o = replot(Path::new("docs/paper/loose-rows"), Some(&elsewhere));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    same_files(Path::new("docs/paper/loose-rows"), &elsewhere);

    let bad = tmp.path().join("bad");
    std::fs::create_dir(&bad).unwrap();
    std::fs::write(
        bad.join("loose-rows.json"),
        r#"{"quick": false, "variants": 3}"#,
    )
    .unwrap();
    let o = replot(&bad, None);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{msg}");
    assert!(msg.contains("loose-rows.json"), "{msg}");
    assert!(!bad.join("report.md").exists());
}
