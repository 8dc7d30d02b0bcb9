//! `bagnold collide` end to end: JSON keys, and refusal of out-of-range input.
//!
//! Contract: `--json` prints one object with every key the issue names; each
//! out-of-range value is refused with a non-zero exit and a message naming the flag and
//! the allowed range, without a panic.

use std::process::Command;

fn bagnold(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(args)
        .output()
        .expect("run bagnold")
}

#[test]
fn json_has_every_key() {
    let out = bagnold(&["collide", "--wall", "--angle-deg", "30", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    for key in [
        "normal_restitution",
        "tangential_restitution",
        "rebound_spin_rad_per_s",
        "contact_duration_s",
        "max_overlap_m",
        "max_normal_force_n",
        "rebound_angle_deg",
        "dt_s",
        "steps",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let e = v["normal_restitution"].as_f64().unwrap();
    assert!((e - 0.75).abs() < 2e-3, "{e}");
}

#[test]
fn bad_values_are_refused_by_name() {
    for (flag, value, allowed) in [
        ("--diameter", "-0.01", "> 0"),
        ("--young", "0", "> 0"),
        ("--restitution", "1.2", "(0, 1]"),
        ("--restitution", "0", "(0, 1]"),
        ("--poisson", "0.5", "(-1, 0.5)"),
        ("--friction", "-0.1", ">= 0"),
        ("--speed", "0", "> 0"),
        ("--angle-deg", "95", "[0, 90)"),
        ("--steps-per-contact", "2", ">= 5"),
    ] {
        let out = bagnold(&["collide", flag, value]);
        assert!(!out.status.success(), "{flag} {value} accepted");
        assert_eq!(out.status.code(), Some(2), "{flag} {value}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(flag) && err.contains(allowed) && !err.contains("panicked"),
            "{flag} {value}: {err}"
        );
    }
}
