//! `bagnold sweep` and `bagnold collect` end to end on tiny sweeps (a 4d × 4d cell of 120
//! particles run to strain 0.6: about 0.1–0.3 s a point).
//!
//! Contract:
//! - `--list` numbers the points from 0 in the documented order (keys sorted, the last
//!   varying fastest) and ends with their count; `--count` prints only the count;
//! - `--point K` writes `DIR/point-K/` as a complete result set (manifest last) holding
//!   `bagnold run`'s files and `point.json`, with the point's value in its `profile.toml`;
//!   an out-of-range K, a bad swept value or another sweep's folder is refused with exit 2
//!   before anything is written;
//! - running all points skips the finished ones (their files untouched) and reruns one
//!   whose manifest is missing (a killed run), bit for bit the same results; a sweep
//!   stopped by SIGTERM mid-run exits 130 with the running point checkpointed (its
//!   partial `summary.json` says `"stop_reason": "interrupted"`, no manifest, no
//!   temporary file) and, run again, continues it from the checkpoint;
//! - a point killed as SIGKILL would kill it (`abort`: after a step, and in the middle of
//!   a checkpoint write), in a whole sweep and under `--point K`, continues from its last
//!   checkpoint when run again with the same `--out`, and every point ends with the bytes
//!   of a sweep never interrupted: `summary.json` but for its two wall-clock fields
//!   (`wall_s`, `particle_steps_per_s`, which `scripts/run-hash.sh` strips too),
//!   `timeseries.csv`, `profile.toml` and `point.json`. No tolerance: the engine is
//!   deterministic and a resume that lost a bit of state shows within a few steps;
//! - `collect` writes one row per finished point whose numbers are the point's
//!   `summary.json` values exactly, lists missing and failed points (a failed point's
//!   error from its `error.json`), and exits 4 unless every point finished;
//! - the shipped sweeps (`profiles/sweeps/`) validate, and Figure 4's has the paper plan's
//!   Bagnold line V = 118 m/s × √(σn / 25 kPa) on its diagonal (to the 0.1 m/s written).

use std::path::{Path, PathBuf};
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

/// The tiny cell: the smallest the validator allows comfortably, a fraction of a strain.
const BASE: &str = r#"name = "tiny-sweep"
[particles]
d_m = 0.04
[cell]
lx_d = 4.0
ly_d = 4.0
height_d = 5.0
particles = 120
[drive]
sigma_n_pa = 950.0
shear_velocity_m_per_s = 2.6
[measure]
min_strain = 0.2
max_strain = 0.6
[output]
progress = false
"#;

/// A profile `BASE` + `sweep` in a fresh temporary folder; returns (folder, profile path).
fn profile(sweep: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("sweep.toml");
    std::fs::write(&p, format!("{BASE}{sweep}")).unwrap();
    (dir, p)
}

const TWO_BY_TWO: &str = "[sweep]\n\"drive.sigma_n_pa\" = [950.0, 2000.0]\n\
                          \"drive.shear_velocity_m_per_s\" = [2.6, 4]\n";

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A point's result files as bytes, `summary.json` without its two wall-clock lines.
fn point_files(point: &Path) -> Vec<(String, Vec<u8>)> {
    [
        "summary.json",
        "timeseries.csv",
        "profile.toml",
        "point.json",
    ]
    .iter()
    .map(|name| {
        let bytes = std::fs::read(point.join(name))
            .unwrap_or_else(|e| panic!("{}: {e}", point.join(name).display()));
        let bytes = match *name {
            "summary.json" => String::from_utf8(bytes)
                .unwrap()
                .lines()
                .filter(|l| {
                    let l = l.trim_start();
                    !(l.starts_with("\"wall_s\"") || l.starts_with("\"particle_steps_per_s\""))
                })
                .collect::<Vec<_>>()
                .join("\n")
                .into_bytes(),
            _ => bytes,
        };
        (name.to_string(), bytes)
    })
    .collect()
}

/// No temporary file of a killed writer in any of the folder's points.
fn no_temporaries(out: &Path, points: usize) {
    for k in 0..points {
        for e in std::fs::read_dir(out.join(format!("point-{k}"))).unwrap() {
            let name = e.unwrap().file_name().into_string().unwrap();
            assert!(!name.starts_with(".bagnold-"), "point-{k}/{name}");
        }
    }
}

#[test]
fn list_numbers_the_points_in_sorted_key_order_last_fastest() {
    let (_d, p) = profile(TWO_BY_TWO);
    let o = bagnold(&["sweep", s(&p), "--list"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "0 drive.shear_velocity_m_per_s=2.6 drive.sigma_n_pa=950.0\n\
         1 drive.shear_velocity_m_per_s=2.6 drive.sigma_n_pa=2000.0\n\
         2 drive.shear_velocity_m_per_s=4 drive.sigma_n_pa=950.0\n\
         3 drive.shear_velocity_m_per_s=4 drive.sigma_n_pa=2000.0\n\
         4 points\n"
    );
    let o = bagnold(&["sweep", s(&p), "--count"]);
    assert_eq!(String::from_utf8_lossy(&o.stdout), "4\n", "{}", text(&o));
}

#[test]
fn points_run_alone_then_together_skip_finished_and_collect_their_summaries() {
    let (d, p) = profile(TWO_BY_TWO);
    let out = d.path().join("out");
    for k in ["0", "2"] {
        let o = bagnold(&["sweep", s(&p), "--point", k, "--out", s(&out)]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    }
    let p2 = out.join("point-2");
    for f in [
        "summary.json",
        "timeseries.csv",
        "profile.toml",
        "point.json",
        "manifest.json",
    ] {
        assert!(p2.join(f).is_file(), "point-2 lacks {f}");
    }
    let point = json(&p2.join("point.json"));
    assert_eq!(point["point"], 2);
    assert_eq!(point["values"]["drive.shear_velocity_m_per_s"], 4);
    assert_eq!(point["values"]["drive.sigma_n_pa"], 950.0);
    let toml = std::fs::read_to_string(p2.join("profile.toml")).unwrap();
    assert!(toml.contains("shear_velocity_m_per_s = 4.0"), "{toml}");
    assert!(!toml.contains("[sweep]"), "{toml}");
    // Two of four: collect writes what is there and exits 4, naming the missing ones.
    let o = bagnold(&["collect", s(&out)]);
    assert_eq!(o.status.code(), Some(4), "{}", text(&o));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("2 of 4 points finished"), "{}", text(&o));
    assert!(
        said.contains("missing: point 1 (drive.shear_velocity_m_per_s=2.6 drive.sigma_n_pa=2000.0): not started"),
        "{}",
        text(&o)
    );
    // All points: 0 and 2 are finished and not run again (their summaries untouched).
    let before = std::fs::read(p2.join("summary.json")).unwrap();
    let stamp = std::fs::metadata(p2.join("summary.json"))
        .unwrap()
        .modified()
        .unwrap();
    let o = bagnold(&["sweep", s(&p), "--out", s(&out), "--jobs", "2"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains("point 0 (") && said.contains("already finished"),
        "{said}"
    );
    assert!(
        said.contains("4 of 4 points finished (2 run now, 2 before)"),
        "{said}"
    );
    assert_eq!(std::fs::read(p2.join("summary.json")).unwrap(), before);
    assert_eq!(
        std::fs::metadata(p2.join("summary.json"))
            .unwrap()
            .modified()
            .unwrap(),
        stamp
    );
    let o = bagnold(&["collect", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    // One row per point, in point order; each number is the point's summary value.
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..5],
        [
            "point",
            "drive.shear_velocity_m_per_s",
            "drive.sigma_n_pa",
            "void_ratio",
            "void_ratio_stderr"
        ]
    );
    assert_eq!(header.last(), Some(&"stop_reason"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4, "{csv}");
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0], k.to_string());
        let summary = json(&out.join(format!("point-{k}/summary.json")));
        for col in [
            "void_ratio",
            "void_ratio_stderr",
            "gamma_dot_d_m_per_s",
            "inertial_number",
            "stress_ratio",
            "sigma_n_pa",
            "sigma_n_pa_stderr",
        ] {
            let i = header.iter().position(|h| *h == col).unwrap();
            let got: f64 = row[i].parse().unwrap();
            assert_eq!(got, summary[col].as_f64().unwrap(), "point {k} {col}");
        }
        // γ̇d's error is γ̇'s times d, exactly.
        let i = header
            .iter()
            .position(|h| *h == "gamma_dot_d_m_per_s_stderr")
            .unwrap();
        let want =
            summary["shear_rate_per_s_stderr"].as_f64().unwrap() * summary["d_m"].as_f64().unwrap();
        assert_eq!(row[i].parse::<f64>().unwrap(), want, "point {k}");
        assert_eq!(row.last(), Some(&summary["stop_reason"].as_str().unwrap()));
    }
    assert_eq!(rows[3][1..3], ["4", "2000.0"]);
    let merged = json(&out.join("sweep.json"));
    assert_eq!(merged["points"], 4);
    assert_eq!(merged["finished"].as_array().unwrap().len(), 4);
    assert!(merged["missing"].as_array().unwrap().is_empty());
    assert!(merged["failed"].as_array().unwrap().is_empty());
}

#[test]
fn a_killed_point_is_run_again_to_the_same_results() {
    let (d, p) = profile("[sweep]\n\"drive.sigma_n_pa\" = [950.0, 2000.0]\n");
    let out = d.path().join("out");
    let o = bagnold(&["sweep", s(&p), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let first = json(&out.join("point-1/summary.json"));
    // As a kill during the final writes leaves it: files, and no manifest.
    std::fs::remove_file(out.join("point-1/manifest.json")).unwrap();
    let o = bagnold(&["collect", s(&out)]);
    assert_eq!(o.status.code(), Some(4), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("started, not finished"),
        "{}",
        text(&o)
    );
    let o = bagnold(&["sweep", s(&p), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("(1 run now, 1 before)"), "{said}");
    let again = json(&out.join("point-1/summary.json"));
    // The same run, bit for bit (the determinism tests' promise); only the clock differs.
    for (key, v) in first.as_object().unwrap() {
        if key != "wall_s" && key != "particle_steps_per_s" {
            assert_eq!(&again[key], v, "{key}");
        }
    }
    assert!(out.join("point-1/manifest.json").is_file());
}

#[test]
fn a_point_killed_mid_run_continues_from_its_checkpoint_to_the_same_bytes() {
    // Two points of 23 000-odd steps each, a checkpoint every 3000 steps.
    let (d, p) = profile(
        "[checkpoint]\nevery_steps = 3000\n[sweep]\n\"drive.sigma_n_pa\" = [950.0, 2000.0]\n",
    );
    let reference = d.path().join("ref");
    let o = bagnold(&["sweep", s(&p), "--out", s(&reference), "--jobs", "1"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let out = d.path().join("out");
    let killed = |args: &[&str], hook: &str, at: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_bagnold"))
            .args(args)
            .env(hook, at)
            .output()
            .unwrap();
        assert!(o.status.code().is_none(), "not killed: {}", text(&o));
    };
    // The whole sweep, killed in point 0 halfway through its third checkpoint write
    // (step 9000's): step 6000's is the last good one.
    let all = ["sweep", s(&p), "--out", s(&out), "--jobs", "1"];
    killed(&all, "BAGNOLD_TEST_ABORT_IN_CHECKPOINT", "3");
    let mut left: Vec<String> = std::fs::read_dir(out.join("point-0"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    left.sort();
    assert_eq!(left.len(), 2, "{left:?}");
    assert!(
        left[0].starts_with(".bagnold-") && left[0].ends_with(".tmp"),
        "{left:?}"
    );
    assert_eq!(left[1], "checkpoint.bagnold");
    // The point alone, set to die after step 5000: it continues from step 6000, so it
    // never passes there and finishes (afresh it would die).
    let o = Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(["sweep", s(&p), "--out", s(&out), "--point", "0"])
        .env("BAGNOLD_TEST_ABORT_AT_STEP", "5000")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    // Point 1 killed after step 7001, then the whole sweep again.
    killed(&all, "BAGNOLD_TEST_ABORT_AT_STEP", "7001");
    let o = bagnold(&all);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains("2 of 2 points finished (1 run now, 1 before)"),
        "{said}"
    );
    for k in 0..2 {
        let (ours, theirs) = (
            out.join(format!("point-{k}")),
            reference.join(format!("point-{k}")),
        );
        for ((name, a), (_, b)) in point_files(&ours).iter().zip(point_files(&theirs)) {
            assert!(
                a == &b,
                "point-{k}/{name} differs from the uninterrupted sweep's"
            );
        }
        assert!(ours.join("manifest.json").is_file());
        assert!(
            !ours.join("checkpoint.bagnold").exists(),
            "point-{k}: checkpoint left"
        );
    }
    no_temporaries(&out, 2);
}

#[test]
fn bad_points_and_folders_are_refused_before_anything_is_written() {
    let (d, p) = profile(TWO_BY_TWO);
    let out = d.path().join("out");
    let o = bagnold(&["sweep", s(&p), "--point", "4", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("invalid --point = 4: allowed a point of this sweep: 0 to 3"),
        "{err}"
    );
    assert!(!out.exists());
    // A bad value is refused naming the point, its values, the key and the range.
    let (d2, bad) = profile("[sweep]\n\"drive.sigma_n_pa\" = [950.0, -5.0]\n");
    let o = bagnold(&["sweep", s(&bad), "--out", s(&d2.path().join("out"))]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(
            "sweep point 1 of 2 (drive.sigma_n_pa=-5.0): invalid drive.sigma_n_pa = -5: \
             allowed a finite stress > 0 Pa"
        ),
        "{err}"
    );
    assert!(!d2.path().join("out").exists());
    // A folder holding another sweep's points is not mixed into.
    let o = bagnold(&["sweep", s(&p), "--point", "0", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let (_d3, other) = profile("[sweep]\n\"drive.sigma_n_pa\" = [950.0, 3000.0]\n");
    let o = bagnold(&["sweep", s(&other), "--point", "0", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("holds another sweep's points"),
        "{}",
        text(&o)
    );
    // A folder that is no sweep's.
    let o = bagnold(&["collect", s(d.path())]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is not a sweep folder"));
}

#[test]
fn a_failed_point_leaves_its_error_and_collect_reports_it() {
    // An overlap limit of 1e-9 of the radius: the first real contact stops the run.
    let (d, p) = profile("[sweep]\n\"time.max_overlap_ratio\" = [0.1, 1e-9]\n");
    let out = d.path().join("out");
    let o = bagnold(&["sweep", s(&p), "--point", "1", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    let record = json(&out.join("point-1/error.json"));
    assert_eq!(record["exit_code"], 3);
    assert_eq!(record["overrides"][0], "time.max_overlap_ratio=1e-9");
    assert!(
        record["error"]
            .as_str()
            .unwrap()
            .starts_with("simulation unstable"),
        "{record}"
    );
    assert!(!out.join("point-1/manifest.json").exists());
    let o = bagnold(&["sweep", s(&p), "--point", "0", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = bagnold(&["collect", s(&out)]);
    assert_eq!(o.status.code(), Some(4), "{}", text(&o));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains("failed: point 1 (time.max_overlap_ratio=1e-9): simulation unstable"),
        "{said}"
    );
    assert!(said.contains("(exit 3)"), "{said}");
    let merged = json(&out.join("sweep.json"));
    assert_eq!(merged["failed"][0]["point"], 1);
    assert_eq!(merged["finished"].as_array().unwrap().len(), 1);
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "{csv}");
}

#[test]
fn shipped_sweeps_validate_and_figure4s_diagonal_is_the_papers_bagnold_line() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/sweeps");
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "toml") {
            bagnold::shear::sweep::load(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }
    let fig4 = bagnold::shear::sweep::load(&dir.join("figure4.toml")).unwrap();
    assert_eq!(fig4.points.len(), 16);
    // The paper plan's V = 118 m/s × √(σn / 25 kPa) (src/paper/plan.rs), written to 0.1 m/s.
    for k in [0, 5, 10, 15] {
        let d = &fig4.points[k].profile.drive;
        let v = 118.0 * (d.sigma_n_pa / 25_000.0).sqrt();
        assert!(
            (d.shear_velocity_m_per_s - v).abs() <= 0.05,
            "point {k}: V {} against {v}",
            d.shear_velocity_m_per_s
        );
    }
    let stresses: Vec<f64> = fig4.points[..4]
        .iter()
        .map(|p| p.profile.drive.sigma_n_pa)
        .collect();
    assert_eq!(stresses, [1000.0, 5000.0, 25000.0, 75000.0]);
}

#[test]
fn a_sweep_killed_mid_run_continues_where_it_stopped() {
    // Three points of about 0.7 s of CPU each (strain 8), one at a time.
    let (d, p) = profile(
        "[sweep]\n\"drive.sigma_n_pa\" = [950.0, 1500.0, 2000.0]\n\"measure.max_strain\" = [8.0]\n",
    );
    let out = d.path().join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(["sweep", s(&p), "--out", s(&out), "--jobs", "1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Point 1 has started once its folder is there (point 0 has finished then).
    let first = out.join("point-1");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while !first.exists() {
        assert!(
            std::time::Instant::now() < deadline,
            "point 0 never finished"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    assert!(
        !out.join("point-2/manifest.json").exists(),
        "the sweep ended before it was killed"
    );
    // Point 1 was running: checkpointed, with its partial results and no manifest.
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("1 checkpointed (point 1)"), "{}", text(&o));
    let stopped = out.join("point-1");
    assert!(stopped.join("checkpoint.bagnold").is_file(), "{}", text(&o));
    assert!(!stopped.join("manifest.json").exists());
    let partial = json(&stopped.join("summary.json"));
    assert_eq!(partial["stop_reason"], "interrupted");
    assert!(!out.join("point-2").join("summary.json").exists());
    no_temporaries(&out, 2);
    let kept = std::fs::read(out.join("point-0/summary.json")).unwrap();
    let o = bagnold(&["sweep", s(&p), "--out", s(&out), "--jobs", "1"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains("3 of 3 points finished (2 run now, 1 before)"),
        "{said}"
    );
    // Point 1 continued from its checkpoint to the bytes of a run never stopped.
    let reference = d.path().join("ref");
    let o = bagnold(&["sweep", s(&p), "--out", s(&reference), "--point", "1"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(point_files(&stopped) == point_files(&reference.join("point-1")));
    assert!(
        said.contains("point 0 (drive.sigma_n_pa=950.0 measure.max_strain=8.0): already finished"),
        "{said}"
    );
    assert_eq!(
        std::fs::read(out.join("point-0/summary.json")).unwrap(),
        kept
    );
    // No temporary file of the killed writer is left in any point.
    no_temporaries(&out, 3);
    let o = bagnold(&["collect", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}
