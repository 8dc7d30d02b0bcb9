//! SIGINT and SIGTERM end a run with a word on where it stopped (exit 130), and leave no
//! result that looks complete.
//!
//! Contract (Unix): a long run interrupted after about a second exits 130, its message
//! names the profile and the strain reached, and its output folder holds its checkpoint
//! and the partial results (`summary.json` with `"stop_reason": "interrupted"`,
//! `timeseries.csv`, `profiles.csv`, `profile.toml`), but no `manifest.json` (no complete result set) and
//! no temporary file. That the run then resumes to the bytes of an uninterrupted one is
//! `tests/checkpoint.rs`'s.

#[cfg(unix)]
#[test]
fn an_interrupted_run_says_where_it_stopped() {
    use std::process::{Command, Stdio};
    use std::time::Duration;
    for signal in ["-INT", "-TERM"] {
        let dir = tempfile::tempdir().unwrap();
        let child = Command::new(env!("CARGO_BIN_EXE_bagnold"))
            .args([
                "run",
                "profiles/table2-a.toml",
                "--set",
                "output.progress=false",
            ])
            .arg("--out")
            .arg(dir.path())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(1200));
        let killed = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let out = child.wait_with_output().unwrap();
        let msg = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(130), "{signal}: {msg}");
        assert!(
            msg.contains("interrupted at table2-a: strain"),
            "{signal}: {msg}"
        );
        let mut left: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        left.sort();
        assert_eq!(
            left,
            [
                "checkpoint.bagnold",
                "profile.toml",
                "profiles.csv",
                "summary.json",
                "timeseries.csv"
            ],
            "{signal}"
        );
        let summary = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
        assert!(
            summary.contains("\"stop_reason\": \"interrupted\""),
            "{signal}: {summary}"
        );
    }
}
