//! `bagnold collide` over extreme values of every numeric flag: each run ends, within a
//! deadline, either with exit 0 and finite JSON values (0 <= normal restitution <= 1 +
//! 1e-3) or with a non-zero exit and a message naming the flag, never a panic.
//!
//! Tolerance on the restitution: the integrator's error at the coarsest allowed
//! resolution (5 steps per contact) is of order 1e-4 (the elastic default rebounds at
//! 0.99999990 with 200 steps); 1e-3 is well above that and far below a blown-up rebound.

use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const DEADLINE: Duration = Duration::from_secs(30);

/// Run `bagnold collide ARGS --json`, killing it past the deadline (a failure).
fn collide(args: &[&str]) -> (Option<i32>, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .arg("collide")
        .args(args)
        .arg("--json")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run bagnold");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if start.elapsed() > DEADLINE {
            child.kill().ok();
            child.wait().ok();
            panic!("collide {args:?} ran past {DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let (mut out, mut err) = (String::new(), String::new());
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut out)
        .unwrap();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    (status.code(), out, err)
}

fn check(args: &[&str], flag: &str) {
    let (code, out, err) = collide(args);
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    if code == Some(0) {
        let v: serde_json::Value = serde_json::from_str(&out).expect("json");
        for (k, x) in v.as_object().expect("object") {
            let x = x.as_f64().unwrap_or(f64::NAN);
            assert!(x.is_finite(), "{args:?}: {k} = {x}");
        }
        let e = v["normal_restitution"].as_f64().unwrap();
        assert!((0.0..=1.0 + 1e-3).contains(&e), "{args:?}: restitution {e}");
    } else {
        assert!(code.is_some(), "{args:?}: killed by a signal");
        assert!(
            err.contains(flag),
            "{args:?}: message does not name {flag}: {err}"
        );
        assert!(
            !err.contains("NaN") || args.iter().any(|a| a.ends_with("nan")),
            "{args:?}: {err}"
        );
    }
}

const VALUES: [&str; 12] = [
    "nan", "inf", "-inf", "-1", "0", "1e-300", "1e-30", "1e-6", "1e6", "1e30", "1e300", "5e-324",
];

#[test]
fn every_numeric_flag_over_extreme_values() {
    for flag in [
        "--diameter",
        "--diameter2",
        "--speed",
        "--angle-deg",
        "--spin",
        "--young",
        "--poisson",
        "--density",
        "--friction",
        "--restitution",
        "--steps-per-contact",
    ] {
        for v in VALUES {
            // `--flag=value`: clap takes "-inf" after `=` as a value, not a flag.
            let arg = format!("{flag}={v}");
            check(&[&arg], flag);
            if flag != "--diameter2" {
                check(&["--wall", &arg], flag);
            }
        }
    }
}

#[test]
fn tunnelling_speeds_are_refused_by_name() {
    for s in ["100", "3e5", "1e6", "3e6", "1e7", "1e12"] {
        for wall in [false, true] {
            let mut args = vec!["--speed", s];
            if wall {
                args.push("--wall");
            }
            let (code, _, err) = collide(&args);
            assert_eq!(code, Some(2), "{args:?}");
            assert!(
                err.contains("invalid --speed") && err.contains("stays resolved"),
                "{args:?}: {err}"
            );
        }
    }
}

#[test]
fn grazing_and_overdamped_impacts_end_named() {
    for (args, flag) in [
        (&["--angle-deg", "89.99999999"][..], "--angle-deg"),
        (&["--angle-deg", "89.9", "--wall"][..], "--angle-deg"),
        (&["--restitution", "1e-6"][..], "--restitution"),
        (&["--young", "1e-20"][..], "--young"),
        (&["--density", "1e20"][..], "--density"),
        (&["--steps-per-contact", "1e7"][..], "--steps-per-contact"),
    ] {
        check(args, flag);
    }
}
