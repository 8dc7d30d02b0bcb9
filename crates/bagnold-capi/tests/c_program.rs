//! A C program (`tests/c/embed.c`) compiled with the system `cc` against the committed
//! header and the built shared library runs the seed cell and prints what it read: the
//! column lengths (912 particles), the bottom platform's speed (−V = −3 m/s, exact: it
//! is prescribed), the summary's JSON keys and σn target after the change, and the error
//! codes and messages of a bad σn, a bad profile key and a null cell.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The folder holding the built `libbagnold_capi` (target/<profile>/), from this test's
/// own executable (target/<profile>/deps/…).
fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().unwrap().parent().unwrap().to_path_buf()
}

#[test]
fn c_program_runs_the_cell() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let libs = lib_dir();
    // `cargo test` builds the crate's lib for the tests only as an rlib: build the shared
    // library itself, with the same profile into the same target folder (with the engine
    // selected too, so that its features are those of `cargo test` at the root and its
    // build is reused, not redone without them).
    let release = libs.file_name().is_some_and(|p| p == "release");
    let mut build = Command::new(env!("CARGO"));
    build.args(["build", "--lib", "-p", "bagnold", "-p", "bagnold-capi"]);
    if release {
        build.arg("--release");
    }
    let target = libs.parent().unwrap();
    let st = build.env("CARGO_TARGET_DIR", target).status().unwrap();
    assert!(st.success(), "cargo build of the shared library");
    let so = libs.join("libbagnold_capi.so");
    assert!(so.exists(), "{} is built", so.display());
    let out_dir = tempfile_dir();
    let exe = out_dir.join("embed");
    let cc = Command::new("cc")
        .arg(dir.join("tests/c/embed.c"))
        .arg("-std=c99")
        .arg("-Wall")
        .arg("-Werror")
        .arg(format!("-I{}", dir.join("include").display()))
        .arg(format!("-L{}", libs.display()))
        .arg("-lbagnold_capi")
        .arg("-lm")
        .arg(format!("-Wl,-rpath,{}", libs.display()))
        .arg("-o")
        .arg(&exe)
        .output()
        .expect("the system C compiler `cc` runs");
    assert!(
        cc.status.success(),
        "cc failed:\n{}",
        String::from_utf8_lossy(&cc.stderr)
    );
    let run = Command::new(&exe).output().unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines[0], "particles 912 912 finite 1", "{stdout}");
    assert_eq!(lines[1], "min vx -3.000", "{stdout}");
    let json = lines[2].strip_prefix("summary ").expect("summary line");
    let v: serde_json::Value = serde_json::from_str(json).expect("the summary is JSON");
    assert_eq!(v["sigma_n_target_pa"], 1900.0);
    assert_eq!(v["particles"], 912);
    assert_eq!(v["steps"], 150);
    assert!(v["void_ratio"].as_f64().unwrap() > 0.0, "{v}");
    assert!(
        lines[3].starts_with("bad sigma 2 invalid drive.sigma_n_pa = -1"),
        "{stdout}"
    );
    assert!(
        lines[4].starts_with("bad profile 2 null 1") && lines[4].contains("speed"),
        "{stdout}"
    );
    assert_eq!(lines[5], "null cell 2", "{stdout}");
}

/// A fresh folder under the target directory for the compiled program.
fn tempfile_dir() -> PathBuf {
    let d = lib_dir()
        .join("capi-test")
        .join(std::process::id().to_string());
    std::fs::create_dir_all(&d).unwrap();
    d
}
