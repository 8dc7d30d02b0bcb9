//! A run killed anywhere and resumed from its checkpoint ends bit for bit as a run never
//! interrupted; a damaged or foreign checkpoint is refused by name and left in place.
//!
//! Contract, on the smallest cell the profile allows (3d × 3d × 4d, 60 particles, about
//! 46 000 steps to strain 1.5, a second per run):
//! - (a) a run killed as SIGKILL would kill it (`abort`, no destructor) after steps 7 001,
//!   23 456 and 40 000 in turn, each time resumed with `bagnold run --resume`; a run
//!   checkpointed by wall time only; a run killed in the middle of a checkpoint write
//!   (half its temporary file written); and one killed by a real SIGKILL at whatever step
//!   it reached: `summary.json` and
//!   `timeseries.csv` are byte for byte those of a run with checkpoints off, except
//!   `summary.json`'s two wall-clock fields (`wall_s`, `particle_steps_per_s`, which
//!   `scripts/run-hash.sh` strips as well). No tolerance: the engine is deterministic,
//!   and a resume that lost any bit of state (pair order, history, servo, sums) shows
//!   within a few steps of chaotic flow;
//! - (b) a truncated checkpoint, one with one byte flipped, and ones of another format or
//!   crate version are refused with exit 2 and a message naming the file and the fault,
//!   and the file is left as it was;
//! - (c) SIGINT stops the run with a checkpoint and a partial summary marked
//!   `"stop_reason": "interrupted"`, exit 130, no manifest and no temporary file; the
//!   resume completes to the same bytes; with snapshots on, the message counts the
//!   snapshots on disk, which `snapshots.pvd` lists;
//! - (e) with snapshots on, a run killed twice and resumed ends with the same snapshot
//!   files, `snapshots.pvd` and manifest list (names, sizes) as a run never interrupted,
//!   byte for byte;
//! - (d) a paper plan stopped while its points run, then run again on the same
//!   checkpoint folder, skips the points complete and continues the others, to the same
//!   results as a plan never stopped;
//! - (f) a `bagnold target` search of two trials (about 32 000 steps each) killed in its
//!   first trial (after step 20 001) and in its second (after 45 000), each time
//!   continued with `bagnold target --resume`, ends with the `target.json` of a search
//!   never interrupted, byte for byte but for the summary's two wall-clock fields; the
//!   last session is set to die after step 30 000, which a search continued from its
//!   step-40 000 checkpoint never passes (one restarted afresh would).

use std::path::Path;
use std::process::{Command, Output};

const PROFILE: &str = "profiles/seed-dense.toml";

/// The small cell, strain 0.5–`max_strain`, no progress bar; 50 steps per contact (the
/// default until 2026-12-22), which the kill steps below were chosen for (≈ 46 000 steps
/// to strain 1.5; at the default 35, 32 323).
fn small(max_strain: f64) -> Vec<String> {
    [
        "time.steps_per_contact=50",
        "cell.lx_d=3",
        "cell.ly_d=3",
        "cell.height_d=4",
        "cell.particles=60",
        "measure.min_strain=0.5",
        "output.progress=false",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([format!("measure.max_strain={max_strain}")])
    .collect()
}

fn bagnold(args: &[String], env: &[(&str, String)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_bagnold"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run bagnold")
}

fn run_args(out: &Path, max_strain: f64, extra: &[&str]) -> Vec<String> {
    let mut a = vec![
        "run".to_string(),
        PROFILE.to_string(),
        "--out".to_string(),
        out.display().to_string(),
    ];
    for s in small(max_strain)
        .iter()
        .map(String::as_str)
        .chain(extra.iter().copied())
    {
        a.push("--set".to_string());
        a.push(s.to_string());
    }
    a
}

fn resume(dir: &Path, env: &[(&str, String)]) -> Output {
    bagnold(
        &["run".into(), "--resume".into(), dir.display().to_string()],
        env,
    )
}

/// `summary.json` without its two wall-clock lines, `timeseries.csv` and `profiles.csv`.
fn results(dir: &Path) -> (String, Vec<u8>, Vec<u8>) {
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let kept: Vec<&str> = summary
        .lines()
        .filter(|l| {
            !(l.trim_start().starts_with("\"wall_s\"")
                || l.trim_start().starts_with("\"particle_steps_per_s\""))
        })
        .collect();
    assert_eq!(kept.len() + 2, summary.lines().count(), "{summary}");
    (
        kept.join("\n"),
        std::fs::read(dir.join("timeseries.csv")).unwrap(),
        std::fs::read(dir.join("profiles.csv")).unwrap(),
    )
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A run at max_strain ends with exit 4 (results written, not converged).
fn finished(o: &Output) {
    assert_eq!(o.status.code(), Some(4), "{}", stderr(o));
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

fn reference(dir: &Path, max_strain: f64) -> (String, Vec<u8>, Vec<u8>) {
    let o = bagnold(
        &run_args(
            dir,
            max_strain,
            &["checkpoint.every_steps=0", "checkpoint.every_minutes=0"],
        ),
        &[],
    );
    finished(&o);
    results(dir)
}

#[test]
fn killed_runs_resume_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let want = reference(&tmp.path().join("ref"), 1.5);

    // Killed three times, resumed after each.
    let dir = tmp.path().join("killed");
    let at = |n: u64| [("BAGNOLD_TEST_ABORT_AT_STEP", n.to_string())];
    let o = bagnold(
        &run_args(&dir, 1.5, &["checkpoint.every_steps=5000"]),
        &at(7_001),
    );
    assert!(o.status.code().is_none(), "killed: {}", stderr(&o));
    assert_eq!(files(&dir), ["checkpoint.bagnold"]);
    for n in [23_456, 40_000] {
        let o = resume(&dir, &at(n));
        assert!(o.status.code().is_none(), "killed at {n}: {}", stderr(&o));
    }
    finished(&resume(&dir, &[]));
    assert_eq!(
        results(&dir),
        want,
        "resumed after kills at 7001, 23456, 40000"
    );
    // Complete: the checkpoint is gone, the manifest written.
    assert_eq!(
        files(&dir),
        [
            "manifest.json",
            "profile.toml",
            "profiles.csv",
            "summary.json",
            "timeseries.csv"
        ]
    );

    // Checkpoints by wall time only (every 3 ms), killed near the end. It was every 30 ms
    // until the 2-core Zen 5 of 2026-12-24 ran the 44 000 steps before the kill in less
    // (no checkpoint was written, and this failed): the period stays well below the run's
    // wall time so that a fast machine still writes checkpoints by time.
    let dir = tmp.path().join("by-time");
    let o = bagnold(
        &run_args(
            &dir,
            1.5,
            &[
                "checkpoint.every_steps=0",
                "checkpoint.every_minutes=0.00005",
            ],
        ),
        &at(44_000),
    );
    assert!(o.status.code().is_none(), "killed: {}", stderr(&o));
    assert_eq!(files(&dir), ["checkpoint.bagnold"]);
    finished(&resume(&dir, &[]));
    assert_eq!(results(&dir), want, "checkpoints by time");

    // Killed in the middle of the third checkpoint write (step 15 000): the second one
    // (step 10 000) stays whole beside the half-written temporary file.
    let dir = tmp.path().join("torn");
    let o = bagnold(
        &run_args(&dir, 1.5, &["checkpoint.every_steps=5000"]),
        &[("BAGNOLD_TEST_ABORT_IN_CHECKPOINT", "3".into())],
    );
    assert!(o.status.code().is_none(), "killed: {}", stderr(&o));
    let left = files(&dir);
    assert_eq!(left.len(), 2, "{left:?}");
    assert!(left[0].starts_with(".bagnold-") && left[0].ends_with(".tmp"));
    assert_eq!(left[1], "checkpoint.bagnold");
    finished(&resume(&dir, &[]));
    assert_eq!(results(&dir), want, "resumed after a torn checkpoint write");
    assert!(!files(&dir).iter().any(|f| f.ends_with(".tmp")));
}

/// The snapshot files (`snapshots.pvd` and `snapshots/*`) by name, with their bytes, and
/// the manifest's list of files (name and size, sorted; `summary.json`'s size as 0).
/// Files by name with their bytes; a manifest's list of (name, size).
type Files = Vec<(String, Vec<u8>)>;
type Listed = Vec<(String, u64)>;

fn snapshot_files(dir: &Path) -> (Files, Listed) {
    let mut snaps = vec![(
        "snapshots.pvd".to_string(),
        std::fs::read(dir.join("snapshots.pvd")).unwrap(),
    )];
    for f in files(&dir.join("snapshots")) {
        let bytes = std::fs::read(dir.join("snapshots").join(&f)).unwrap();
        snaps.push((format!("snapshots/{f}"), bytes));
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    // summary.json's size varies with its wall-clock fields' digits: its name only.
    let mut listed: Listed = m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let name = f["name"].as_str().unwrap().to_string();
            let bytes = match name.as_str() {
                "summary.json" => 0,
                _ => f["bytes"].as_u64().unwrap(),
            };
            (name, bytes)
        })
        .collect();
    listed.sort();
    (snaps, listed)
}

/// With snapshots on, a killed and resumed run ends with the same snapshot files, the
/// same `snapshots.pvd` and the same manifest list as a run never interrupted: the
/// checkpoint holds the series, and the snapshot written after the last checkpoint
/// (step 6 000, after the one at 5 000) is written again, to the same bytes.
#[test]
fn a_resumed_run_continues_its_snapshot_series() {
    let tmp = tempfile::tempdir().unwrap();
    let snap = "output.snapshots_every_steps=2000";
    let reference = tmp.path().join("ref");
    finished(&bagnold(
        // The same profile (so the same profile.toml), never interrupted.
        &run_args(&reference, 1.5, &[snap, "checkpoint.every_steps=5000"]),
        &[],
    ));
    let (want_snaps, want_listed) = snapshot_files(&reference);
    assert!(want_snaps.len() > 20, "{} snapshot files", want_snaps.len());

    let dir = tmp.path().join("killed");
    let at = |n: u64| [("BAGNOLD_TEST_ABORT_AT_STEP", n.to_string())];
    let o = bagnold(
        &run_args(&dir, 1.5, &[snap, "checkpoint.every_steps=5000"]),
        &at(7_001),
    );
    assert!(o.status.code().is_none(), "killed: {}", stderr(&o));
    // Snapshots at 0, 2000, 4000 and 6000 on disk; the checkpoint (step 5000) lists three.
    assert_eq!(
        files(&dir.join("snapshots")),
        [
            "step-000000000.vtp",
            "step-000002000.vtp",
            "step-000004000.vtp",
            "step-000006000.vtp"
        ]
    );
    let o = resume(&dir, &at(23_456));
    assert!(o.status.code().is_none(), "killed: {}", stderr(&o));
    finished(&resume(&dir, &[]));
    let (snaps, listed) = snapshot_files(&dir);
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&snaps), names(&want_snaps));
    for ((name, got), (_, want)) in snaps.iter().zip(&want_snaps) {
        assert!(got == want, "{name} differs from the uninterrupted run's");
    }
    assert_eq!(
        listed, want_listed,
        "the manifests list other files or sizes"
    );
}

#[cfg(unix)]
#[test]
fn a_real_sigkill_anywhere_resumes_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let want = reference(&tmp.path().join("ref"), 3.0);
    let dir = tmp.path().join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(run_args(&dir, 3.0, &["checkpoint.every_steps=1000"]))
        .spawn()
        .unwrap();
    // Killed a little after its first checkpoint, at whatever step it has reached.
    while !dir.join("checkpoint.bagnold").exists() {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    std::thread::sleep(std::time::Duration::from_millis(37));
    let killed = Command::new("kill")
        .args(["-KILL", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert!(status.code().is_none(), "the run ended before the kill");
    finished(&resume(&dir, &[]));
    assert_eq!(results(&dir), want);
}

#[test]
fn damaged_and_foreign_checkpoints_are_refused_and_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let good = tmp.path().join("good");
    let o = bagnold(
        &run_args(&good, 1.5, &["checkpoint.every_steps=5000"]),
        &[("BAGNOLD_TEST_ABORT_AT_STEP", "12000".into())],
    );
    assert!(o.status.code().is_none(), "{}", stderr(&o));
    let bytes = std::fs::read(good.join("checkpoint.bagnold")).unwrap();
    let tag = bytes
        .windows(4)
        .position(|w| w == b"run\0")
        .expect("the header names its kind");
    let version_len = env!("CARGO_PKG_VERSION").len();
    let mut cases: Vec<(&str, Vec<u8>, &str)> = Vec::new();
    cases.push(("truncated", bytes[..bytes.len() / 2].to_vec(), "truncated"));
    let mut flipped = bytes.clone();
    flipped[bytes.len() * 2 / 3] ^= 0x01;
    cases.push(("flipped", flipped, "corrupt: CRC-32"));
    let mut format = bytes.clone();
    format[8..12].copy_from_slice(&99u32.to_le_bytes());
    cases.push(("format", format, "format version 99"));
    let mut version = bytes.clone();
    version[tag + 4..tag + 4 + version_len].fill(b'9');
    cases.push(("version", version, "written by bagnold 9"));
    for (name, content, says) in cases {
        let dir = tmp.path().join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("checkpoint.bagnold");
        std::fs::write(&file, &content).unwrap();
        let o = resume(&dir, &[]);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {msg}");
        assert!(
            msg.contains(&file.display().to_string()) && msg.contains(says),
            "{name}: {msg}"
        );
        assert_eq!(
            std::fs::read(&file).unwrap(),
            content,
            "{name}: file changed"
        );
    }
    // The good one still resumes.
    finished(&resume(&good, &[]));
    // And a fresh run into a folder with an unfinished run's checkpoint is refused.
    let o = bagnold(&run_args(&tmp.path().join("flipped"), 1.5, &[]), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn sigint_writes_a_checkpoint_and_a_partial_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let want = reference(&tmp.path().join("ref"), 3.0);
    let dir = tmp.path().join("interrupted");
    let child = Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(run_args(
            &dir,
            3.0,
            &[
                "checkpoint.every_steps=1000",
                "output.snapshots_every_steps=2000",
            ],
        ))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    while !dir.join("checkpoint.bagnold").exists() {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    std::thread::sleep(std::time::Duration::from_millis(20));
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let o = child.wait_with_output().unwrap();
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{msg}");
    assert!(
        msg.contains("interrupted at seed-dense: strain") && msg.contains("--resume"),
        "{msg}"
    );
    assert_eq!(
        files(&dir),
        [
            "checkpoint.bagnold",
            "profile.toml",
            "profiles.csv",
            "snapshots",
            "snapshots.pvd",
            "summary.json",
            "timeseries.csv"
        ]
    );
    // The message counts the snapshots on disk, which the collection lists.
    let on_disk = files(&dir.join("snapshots")).len();
    let listed = std::fs::read_to_string(dir.join("snapshots.pvd"))
        .unwrap()
        .matches("<DataSet")
        .count();
    assert_eq!(listed, on_disk);
    assert!(
        msg.contains(&format!(
            "{on_disk} snapshot{} (in ",
            if on_disk == 1 { "" } else { "s" }
        )) && msg.contains("no manifest.json (incomplete)"),
        "{on_disk} snapshots on disk: {msg}"
    );
    let partial: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(partial["stop_reason"], "interrupted");
    assert!(partial["strain"].as_f64().unwrap() < 3.0);
    finished(&resume(&dir, &[]));
    assert_eq!(results(&dir), want);
}

mod paper_resume {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;

    use bagnold::paper::{self, Group, Point, Start, Store, Velocity};
    use bagnold::shear::checkpoint::Policy;

    fn small_point(id: &str, start: Start, children: Vec<Point>) -> Point {
        Point {
            id: id.into(),
            group: Group::Table2Dense,
            start,
            d_m: None,
            sigma_n_pa: None,
            velocity: Velocity::Inherit,
            target: None,
            run: paper::window(0.3, 0.5, 0.02),
            retrial: paper::window(0.1, 0.3, 0.02),
            children,
        }
    }

    /// A root on the small cell; a child at twice the stress; a grandchild that searches V
    /// for a void ratio over two trials.
    fn plan() -> Vec<Point> {
        let overrides = [
            "cell.lx_d=3",
            "cell.ly_d=3",
            "cell.height_d=4",
            "cell.particles=60",
        ]
        .map(String::from)
        .to_vec();
        let mut search = small_point("search", Start::Continue, vec![]);
        search.target = Some((0.1, 1e-6, 2));
        let mut child = small_point("child", Start::Continue, vec![search]);
        child.sigma_n_pa = Some(1900.0);
        child.velocity = Velocity::Bagnold;
        vec![small_point(
            "root",
            Start::Fresh {
                profile: "table2-e",
                overrides,
            },
            vec![child],
        )]
    }

    /// Each point's result without its wall-clock fields, by id.
    fn by_id(out: &paper::Outcome) -> Vec<(String, String)> {
        let mut v: Vec<(String, String)> = out
            .results
            .iter()
            .map(|r| {
                let mut j = serde_json::to_value(r).unwrap();
                j.as_object_mut().unwrap().remove("wall_s");
                let s = j["summary"].as_object_mut().unwrap();
                s.remove("wall_s");
                s.remove("particle_steps_per_s");
                (r.id.clone(), j.to_string())
            })
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_stopped_plan_continues_where_it_stopped() {
        let want = paper::execute(&plan(), &|_| {});
        assert!(want.failures.is_empty(), "{:?}", want.failures);
        assert_eq!(want.results.len(), 3);

        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("checkpoints");
        let policy = Policy {
            every_steps: 2000,
            every_minutes: 0.0,
        };
        // Stopped once the search has written its first checkpoint: root and child are
        // complete, the search is under way.
        let stop = Arc::new(AtomicBool::new(false));
        let store = Store::new(dir.clone(), policy).stop_on(stop.clone());
        store.open().unwrap();
        let first = std::thread::scope(|s| {
            s.spawn(|| {
                while !dir.join("search.ckpt").exists() {
                    std::thread::sleep(std::time::Duration::from_millis(2));
                }
                stop.store(true, Ordering::SeqCst);
            });
            paper::execute_with(&plan(), Some(&store), &|_| {}, &|_, _| {})
        });
        let ids: Vec<&str> = first.results.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(ids, ["root", "child"]);
        assert_eq!(first.failures.len(), 1);
        assert!(
            first.failures[0].message.contains("interrupted at search"),
            "{:?}",
            first.failures
        );
        assert_eq!(store.count(), (2, 1));

        // Run again: root and child are taken from the store (not run: `on_done` sees
        // them at once, and their files are unchanged), the search continues.
        let done_before = std::fs::read(dir.join("root.done")).unwrap();
        let store = Store::new(dir.clone(), policy);
        // Progress comes from the one point that runs, the search, from its checkpoint on.
        let reports = std::sync::Mutex::new(Vec::new());
        let second = paper::execute_with(&plan(), Some(&store), &|_| {}, &|id, p| {
            reports.lock().unwrap().push((id.to_string(), p.strain));
        });
        assert!(second.failures.is_empty(), "{:?}", second.failures);
        let reports = reports.into_inner().unwrap();
        assert!(!reports.is_empty(), "no progress from the resumed plan");
        assert!(reports.iter().all(|(id, _)| id == "search"), "{reports:?}");
        assert_eq!(std::fs::read(dir.join("root.done")).unwrap(), done_before);
        assert_eq!(store.count(), (3, 0));
        assert_eq!(by_id(&second), by_id(&want));

        // A file of another plan is not taken for this one: with another window the root
        // runs afresh (and gives another result).
        let mut other = plan();
        other[0].run = paper::window(0.3, 0.6, 0.02);
        other[0].children.clear();
        let third = paper::execute_with(&other, Some(&store), &|_| {}, &|_, _| {});
        assert_eq!(third.results.len(), 1);
        assert_ne!(by_id(&third)[0], by_id(&want)[1], "the root's old result");
    }
}

#[test]
fn a_killed_target_search_resumes_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    let search = |out: &Path, extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = [
            "target",
            PROFILE,
            "--void-ratio",
            "0.5",
            "--max-trials",
            "2",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.push(out.display().to_string());
        for s in small(1.0)
            .iter()
            .map(String::as_str)
            .chain(extra.iter().copied())
        {
            a.push("--set".into());
            a.push(s.into());
        }
        a
    };
    // target.json without the summary's wall-clock lines.
    let result = |dir: &Path| -> String {
        std::fs::read_to_string(dir.join("target.json"))
            .unwrap()
            .lines()
            .filter(|l| {
                let l = l.trim_start();
                !(l.starts_with("\"wall_s\"") || l.starts_with("\"particle_steps_per_s\""))
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let want = tmp.path().join("ref");
    // Not converged in two trials (e = 0.5 is out of reach): exit 4, the result written.
    finished(&bagnold(&search(&want, &[]), &[]));
    let dir = tmp.path().join("killed");
    let at = |n: u64| [("BAGNOLD_TEST_ABORT_AT_STEP", n.to_string())];
    let o = bagnold(&search(&dir, &["checkpoint.every_steps=5000"]), &at(20_001));
    assert!(o.status.code().is_none(), "killed: {}", stderr(&o));
    assert_eq!(files(&dir), ["checkpoint.bagnold"]);
    // A new search into that folder is refused (the checkpoint would be lost), by name.
    let o = bagnold(&search(&dir, &[]), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("target --resume"), "{}", stderr(&o));
    let again = |env: &[(&str, String)]| {
        bagnold(
            &[
                "target".into(),
                "--resume".into(),
                dir.display().to_string(),
            ],
            env,
        )
    };
    let o = again(&at(45_000));
    assert!(o.status.code().is_none(), "killed: {}", stderr(&o));
    finished(&again(&at(30_000)));
    assert_eq!(result(&dir), result(&want));
    // The reported trial's profiles too, byte for byte.
    assert_eq!(
        std::fs::read(dir.join("profiles.csv")).unwrap(),
        std::fs::read(want.join("profiles.csv")).unwrap()
    );
    assert_eq!(
        files(&dir),
        ["manifest.json", "profiles.csv", "target.json"]
    );
}
