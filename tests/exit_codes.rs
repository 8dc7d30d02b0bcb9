//! The command line's exit codes tell the classes of failure apart (README, "Exit codes").
//!
//! Contract, one case each, run as a user would: bad input exits 2 naming the option;
//! an unstable simulation exits 3 with the reason; a run stopped at its largest strain
//! before its rule is met, and a target search out of trials, exit 4 after writing their
//! results; an output path that cannot be written exits 5 (for `run`, before it
//! simulates).

use std::process::{Command, Output};

fn bagnold(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn each_class_of_failure_has_its_code() {
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| dir.path().join(name).to_string_lossy().into_owned();
    let quiet = ["--set", "output.progress=false"];

    let o = bagnold(&["bench", "--steps", "0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--steps"), "{}", stderr(&o));

    // An overlap limit the first contacts exceed: the run stops as unstable.
    let unstable = out("unstable");
    let mut args = vec!["run", "profiles/seed-collisional.toml", "--out", &unstable];
    args.extend(["--set", "time.max_overlap_ratio=0.002"]);
    args.extend(quiet);
    let o = bagnold(&args);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("overlap"), "{}", stderr(&o));

    let target = out("target");
    let mut args = vec!["target", "profiles/seed-dense.toml", "--out", &target];
    args.extend([
        "--void-ratio",
        "0.9",
        "--max-trials",
        "1",
        "--tolerance",
        "1e-6",
    ]);
    args.extend([
        "--set",
        "measure.max_strain=0.6",
        "--set",
        "measure.min_strain=0.3",
    ]);
    args.extend(quiet);
    let o = bagnold(&args);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert!(dir.path().join("target/target.json").is_file());

    // The output folder is a file: nothing can be written there.
    let file = out("a-file");
    std::fs::write(&file, "x").unwrap();
    let mut args = vec!["export", "profiles/seed-dense.toml", "--lammps-data"];
    let inside = format!("{file}/x.data");
    args.push(&inside);
    let o = bagnold(&args);
    assert_eq!(o.status.code(), Some(5), "{}", stderr(&o));
    // A run checks its output folder before it simulates: it fails at once.
    let t0 = std::time::Instant::now();
    let o = bagnold(&["run", "profiles/table2-a.toml", "--out", &inside]);
    assert_eq!(o.status.code(), Some(5), "{}", stderr(&o));
    assert!(stderr(&o).contains("output folder"), "{}", stderr(&o));
    assert!(t0.elapsed().as_secs_f64() < 5.0, "it simulated first");
}
