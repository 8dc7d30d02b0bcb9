//! A sweep farmed out by GNU parallel, as the README shows it, then collected.
//!
//! Contract: the README's line (`seq 0 $((N-1)) | parallel --sshloginfile FILE --workdir
//! DIR bagnold sweep P --point {} --out OUT`) runs every point of a 4-point sweep, with the
//! login file holding `:` (GNU parallel's name for this machine, no ssh); parallel exits 0
//! (it exits with the number of failed jobs), and `bagnold collect` finds all 4 points
//! finished (exit 0, 4 rows). The tiny cell of `tests/sweep.rs`: about 2 s in all.
//!
//! Setup: Debian's `parallel` is installed if it is missing (`apt-get install -y parallel`,
//! non-interactive, after `apt-get update` if the first attempt fails), as `.ci/run` does;
//! a machine where it cannot be installed fails this test, saying so.

use std::process::Command;

/// A 4-point sweep of a tiny cell, shared with `scripts/ci-slurm.sh`.
const PROFILE: &str = include_str!("data/tiny-sweep.toml");

fn gnu_parallel() -> bool {
    Command::new("parallel")
        .arg("--version")
        .output()
        .is_ok_and(|o| {
            o.status.success() && String::from_utf8_lossy(&o.stdout).contains("GNU parallel")
        })
}

fn apt(args: &[&str]) -> bool {
    Command::new("apt-get")
        .args(args)
        .env("DEBIAN_FRONTEND", "noninteractive")
        .status()
        .is_ok_and(|s| s.success())
}

/// GNU parallel on the PATH, installed from Debian's packages if missing.
fn ensure_parallel() {
    if gnu_parallel() {
        return;
    }
    let install = ["install", "-y", "-q", "parallel"];
    if !apt(&install) {
        assert!(apt(&["update", "-q"]), "apt-get update failed");
        assert!(apt(&install), "apt-get install -y parallel failed");
    }
    assert!(
        gnu_parallel(),
        "`parallel --version` is not GNU parallel after installing it"
    );
}

#[test]
fn gnu_parallel_runs_every_point_and_collect_finds_them() {
    ensure_parallel();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("p.toml"), PROFILE).unwrap();
    std::fs::write(d.join("nodes.txt"), ":\n").unwrap();
    let line = r#"seq 0 $(( $("$B" sweep p.toml --count) - 1 )) | parallel --will-cite --sshloginfile nodes.txt --workdir "$PWD" "$B" sweep p.toml --point {} --out out"#;
    let o = Command::new("bash")
        .args(["-c", line])
        .env("B", env!("CARGO_BIN_EXE_bagnold"))
        .current_dir(d)
        .output()
        .expect("run bash");
    let said = format!(
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(o.status.code(), Some(0), "{said}");
    assert_eq!(said.matches("point ").count(), 4, "{said}");
    let o = Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(["collect", "out"])
        .current_dir(d)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = std::fs::read_to_string(d.join("out/sweep.csv")).unwrap();
    let points: Vec<&str> = csv.lines().skip(1).map(|l| &l[..1]).collect();
    assert_eq!(points, ["0", "1", "2", "3"], "{csv}");
}
