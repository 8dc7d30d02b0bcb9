//! Progress when stderr is not a terminal (a cluster log): plain lines at a fixed
//! interval, each with the strain done of the expected stop, particle-steps/s, e and γ̇
//! (with their errors once the window has them) and an ETA; `--quiet` (or the profile's
//! `output.progress = false`) writes none; a bad `--progress-every` is refused by name.
//!
//! `bagnold sweep` (all points) writes `sweep: ` lines with the points done of the total,
//! the share, particle-steps/s, an ETA and the running point's strain; `--point K` writes
//! `bagnold run`'s lines under `sweep point K`; `--quiet` silences both, and the result
//! lines stay on stdout.
//!
//! Contract: with `--progress-every 0` a line at every report (every 100 steps and every
//! sample, so at least steps/100 lines); with the default 10 s, a run of under 10 s writes
//! exactly one (the first report); stdout holds only the result line. A 300-particle
//! cell for 0.35 strain per run (under 1 s each; a terminal's bar is not tested, as a
//! test has no terminal).

use std::process::{Command, Output};

const SMALL: [&str; 10] = [
    "--set",
    "cell.particles=300",
    "--set",
    "cell.lx_d=6",
    "--set",
    "cell.ly_d=6",
    "--set",
    "measure.min_strain=0.1",
    "--set",
    "measure.max_strain=0.35",
];

fn bagnold(command: &str, extra: &[&str]) -> (Output, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .arg(command)
        .arg("profiles/seed-dense.toml")
        .args(SMALL)
        .args(extra)
        .arg("--out")
        .arg(dir.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (out, dir)
}

/// The progress lines of stderr that start with `prefix`.
fn lines(o: &Output, prefix: &str) -> Vec<String> {
    String::from_utf8_lossy(&o.stderr)
        .lines()
        .filter(|l| l.starts_with(prefix))
        .map(String::from)
        .collect()
}

fn steps(dir: &tempfile::TempDir) -> u64 {
    let s = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
    serde_json::from_str::<serde_json::Value>(&s).unwrap()["steps"]
        .as_u64()
        .unwrap()
}

#[test]
fn a_log_gets_plain_lines_at_the_interval_and_quiet_gets_none() {
    let (o, dir) = bagnold("run", &["--progress-every", "0"]);
    // Stopped at max_strain: results written, exit 4.
    assert_eq!(
        o.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let every = lines(&o, "seed-dense: strain ");
    assert!(
        every.len() as u64 >= steps(&dir) / 100,
        "{} lines for {} steps",
        every.len(),
        steps(&dir)
    );
    for l in &every {
        for field in [" of max 0.35 (", "particle-steps/s", "e = ", "γ̇ = ", "ETA "] {
            assert!(l.contains(field), "`{field}` missing in: {l}");
        }
    }
    assert!(
        every
            .iter()
            .any(|l| l.contains(" ± ") && l.contains(" /s,")),
        "no line with the window's errors: {every:?}"
    );
    assert!(every.iter().any(|l| l.contains("to max_strain")));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.lines().count(), 1, "stdout: {stdout}");

    let (o, _dir) = bagnold("run", &[]);
    assert_eq!(o.status.code(), Some(4));
    assert_eq!(lines(&o, "seed-dense: strain ").len(), 1, "{:?}", o.stderr);

    for quiet in [
        &["--quiet"][..],
        &["-q"],
        &["--set", "output.progress=false"],
    ] {
        let (o, _dir) = bagnold("run", &[quiet, &["--progress-every", "0"]].concat());
        assert_eq!(o.status.code(), Some(4));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            lines(&o, "seed-dense: strain ").is_empty(),
            "{quiet:?}: {err}"
        );
        assert!(!err.contains("ETA"), "{quiet:?}: {err}");
        // Warnings (the summary's validity, `bagnold: warning: ...`) still print.
        let others: Vec<&str> = err
            .lines()
            .filter(|l| !l.starts_with("bagnold: warning: "))
            .collect();
        assert_eq!(
            others.len(),
            1,
            "{quiet:?}: only the error line besides warnings: {err}"
        );
    }
}

#[test]
fn target_reports_each_trial_and_a_bad_interval_is_refused() {
    let (o, _dir) = bagnold(
        "target",
        &[
            "--void-ratio",
            "0.9",
            "--max-trials",
            "1",
            "--progress-every",
            "0",
        ],
    );
    assert_eq!(
        o.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let l = lines(&o, "seed-dense trial 1/1: strain ");
    assert!(!l.is_empty(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(l
        .iter()
        .all(|l| l.contains("particle-steps/s") && l.contains("ETA")));
    assert!(String::from_utf8_lossy(&o.stdout).contains("trial V = "));

    for bad in ["-1", "nan", "inf"] {
        let (o, dir) = bagnold("run", &["--progress-every", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("--progress-every"), "{bad}: {err}");
        assert!(!dir.path().join("manifest.json").exists());
    }
}

/// A two-point sweep of a 120-particle cell to strain 0.35 (about 0.1 s a point).
const SWEEP: &str = "name = \"tiny\"\n[particles]\nd_m = 0.04\n[cell]\nlx_d = 4.0\nly_d = 4.0\n\
                     height_d = 5.0\nparticles = 120\n[drive]\nsigma_n_pa = 950.0\n\
                     shear_velocity_m_per_s = 2.6\n[measure]\nmin_strain = 0.1\nmax_strain = 0.35\n\
                     [sweep]\n\"drive.sigma_n_pa\" = [950.0, 2000.0]\n";

fn sweep(extra: &[&str]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    let profile = dir.path().join("sweep.toml");
    std::fs::write(&profile, SWEEP).unwrap();
    Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .arg("sweep")
        .arg(&profile)
        .arg("--out")
        .arg(dir.path().join("out"))
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn a_sweep_reports_points_speed_and_eta() {
    let o = sweep(&["--jobs", "1", "--progress-every", "0"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let l = lines(&o, "sweep: ");
    assert!(l.len() >= 10, "{err}");
    for field in ["/2 points done, ", " %, ", "particle-steps/s, ", "ETA "] {
        assert!(
            l.iter().all(|l| l.contains(field)),
            "`{field}` missing: {l:?}"
        );
    }
    assert!(
        l.iter()
            .any(|l| l.contains("1/2 points done") && l.contains("running: point 1 strain ")),
        "{l:?}"
    );
    // A speed while a point runs, and an ETA once the share done says something.
    let speed = |l: &str| -> Option<f64> {
        let head = l.split(" particle-steps/s").next()?;
        head.rsplit(' ').next()?.parse().ok()
    };
    assert!(
        l.iter()
            .any(|l| speed(l).is_some_and(|v| v > 0.0) && l.contains("ETA ~")),
        "{l:?}"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("[1/2] point 0 ") && stdout.contains("[2/2] point 1 "),
        "{stdout}"
    );

    let o = sweep(&["--point", "1", "--progress-every", "0"]);
    assert_eq!(o.status.code(), Some(0));
    let l = lines(&o, "sweep point 1: strain ");
    assert!(
        !l.is_empty()
            && l.iter()
                .all(|l| l.contains("particle-steps/s") && l.contains("ETA")),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );

    for point in [&[][..], &["--point", "0"]] {
        let o = sweep(&[point, &["--quiet", "--progress-every", "0"]].concat());
        assert_eq!(o.status.code(), Some(0));
        assert_eq!(String::from_utf8_lossy(&o.stderr), "", "{point:?}");
        assert!(String::from_utf8_lossy(&o.stdout).contains("point 0 ("));
    }
}
