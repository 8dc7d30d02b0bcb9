//! Malformed flag sets at the real binary end in a documented exit code and a clean
//! message, never a panic, a signal, a non-finite number or a stray file.
//!
//! Contract, checked on 650 generated command lines in three properties (fixed seed, no
//! failure files, so every run sees the same cases), about 20 s on 2 busy cores:
//! - `collide` (250 cases): `bagnold collide` with random flags, repeated or not, each
//!   written `--flag value` or `--flag=value`, with hostile values (NaN, ±inf, −1, 0,
//!   1e-300, 1e300, 5e-324, empty, text) and plausible ones, unknown flags, and `--json`
//!   half the time;
//! - `run` (300 cases): `bagnold run` on a tiny profile (`profiles/seed-dense.toml` in a
//!   4d × 4d cell of 120 particles run to strain 0.02: about 0.1 s) with up to three
//!   `--set` overrides (real keys, misspelt ones, malformed specs; hostile values,
//!   `name=../../x`, absolute paths) and up to two extra flags (`--threads`, `--quiet`,
//!   `--progress-every`, unknown ones, a second `--out`, a conflicting `--resume`), its
//!   `--out` absolute, relative, nested or absent (the default `out/<name>`);
//! - `sweep` (100 cases): `bagnold sweep` `--list`, `--count` or `--point K` on the tiny
//!   profile with a generated `[sweep]` table (real and unknown keys, empty, hostile and
//!   non-list values) and extra flags.
//!
//! Every case runs in a fresh temporary folder R, from its subfolder `R/a/b/c` (so that a
//! `../../x` that escapes is seen) with `TMPDIR` set to `R/tmp`, and checks: the exit code
//! is 0, 2, 3, 4 or 5 (`src/error.rs`; clap's usage errors are 2), never a signal or 101;
//! stderr has no "panicked" and no "RUST_BACKTRACE"; on exit 0 the numbers printed are
//! finite (with `--json` the object parses and every number in it is finite); every
//! `.json` file written parses with every number finite and every `timeseries.csv` field is
//! a finite number; on exit 0 `run` has written `summary.json`; afterwards R holds what it
//! held before (files unchanged) plus only `R/a/b/c/out/…`, and no temporary file
//! (`.bagnold-*`, `*.tmp`, `.*.tmp*`) is left there; the crate's own `out/` is untouched.
//!
//! Values that are valid but ask for a long run by design (`measure.max_strain=1e300`,
//! `time.steps_per_contact=9223372036854775807`, a checkpoint every 1e-300 minutes,
//! `--threads 1000`, `collide --steps-per-contact 1e6`) are not generated: they are
//! requests honoured, not malformed input (see `slow`). A case that runs 30 s fails.

mod common;
use common::fixed_proptest as config;
use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::io::Read;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const SEED_DENSE: &str = include_str!("../profiles/seed-dense.toml");

/// The tiny cell appended to seed-dense's `[particles]` and `[drive]`: 120 particles in a
/// 4d × 4d × 5d cell to strain 0.02 with four batches (the validator's smallest count).
const TINY: &str = "
[cell]
lx_d = 4.0
ly_d = 4.0
height_d = 5.0
particles = 120
[measure]
min_strain = 0.0
max_strain = 0.02
sample_every_strain = 0.005
batches = 4
[output]
progress = false
";

/// A case that runs longer than this hangs.
const TIMEOUT: Duration = Duration::from_secs(30);

/// Hostile values for a flag or a key, written as a user would type them.
const HOSTILE: &[&str] = &[
    "NaN",
    "nan",
    "inf",
    "-inf",
    "infinity",
    "-1",
    "0",
    "-0",
    "1e-300",
    "1e300",
    "5e-324",
    "1e309",
    "9223372036854775807",
    "18446744073709551616",
    "",
    " ",
    "text",
    "1,5",
    "0x10",
    "1e",
    "ünïcödé",
];

/// `collide`'s float flags, each with plausible values.
const COLLIDE_FLOATS: &[(&str, &[&str])] = &[
    ("--diameter", &["0.04", "0.001", "1"]),
    ("--diameter2", &["0.04", "0.02", "0.08"]),
    ("--speed", &["1", "0.1", "10", "43", "1e4", "1e6", "1e7"]),
    (
        "--angle-deg",
        &["0", "30", "60", "89", "89.9999", "90", "180", "-30"],
    ),
    ("--spin", &["0", "10", "-100", "1e6"]),
    ("--young", &["3.25e9", "1e6", "2e11"]),
    (
        "--poisson",
        &["0.34", "0", "0.49999", "-0.9999", "0.5", "-1"],
    ),
    ("--density", &["1095", "2500", "1"]),
    ("--friction", &["0.6", "0", "1e6"]),
    ("--restitution", &["0.75", "1", "0.01", "1.01"]),
    // At most 200 contact durations are stepped: 1000 steps a contact is 2e5 steps
    // (about 0.15 s); up to the allowed 1e6 a run takes 2e8, by request.
    ("--steps-per-contact", &["5", "20", "200", "1000", "4.99"]),
];

const COLLIDE_ENUMS: &[(&str, &[&str])] = &[
    (
        "--damping",
        &["restitution", "seed-formula", "Restitution", "bogus", ""],
    ),
    ("--damping-stiffness", &["tangent", "secant", "Secant", ""]),
];

const COLLIDE_UNKNOWN: &[&str] = &[
    "--speeed",
    "--Speed",
    "-s",
    "--",
    "-",
    "extra",
    "--diameter-2",
    "--json=1",
    "--wall=false",
    "--set",
];

/// Every key the profile schema has, with plausible values that keep the tiny run cheap.
const KEYS: &[(&str, &[&str])] = &[
    ("name", &["\"tiny\"", "tiny", "\"a b\""]),
    ("description", &["\"a run\"", "x"]),
    ("material.young_pa", &["3.25e9", "1e8"]),
    ("material.poisson", &["0.3", "0.49"]),
    ("material.density_kg_m3", &["1095", "2500"]),
    ("material.friction", &["0", "0.3"]),
    ("material.restitution", &["0.5", "1"]),
    (
        "material.damping",
        &["seed-formula-tangent", "seed-formula-secant", "restitution"],
    ),
    ("particles.d_m", &["0.01", "0.1", "1e-9", "1e3"]),
    ("particles.dmin_ratio", &["0.9", "0.6"]),
    ("particles.dmax_ratio", &["1.2", "1.05"]),
    ("particles.distribution", &["mass", "number"]),
    ("particles.seed", &["7", "\"18446744073709551615\""]),
    ("cell.lx_d", &["5", "4.5", "3"]),
    ("cell.ly_d", &["4.5", "3.6"]),
    ("cell.height_d", &["6", "3"]),
    ("cell.particles", &["100", "150", "33", "200"]),
    ("cell.platform_layer", &["random", "square"]),
    ("cell.platform_sizes", &["flow", "mono"]),
    ("cell.platform_lattice", &["[3, 3]", "[4, 2]", "[0, 3]"]),
    ("cell.platform_damping", &["true", "false"]),
    ("cell.platform_frozen_depth_d", &["1", "0.5", "4"]),
    ("cell.platform_freeze_strain", &["0.001", "0", "0.5"]),
    ("model.local_damping", &["0.7", "0", "1"]),
    ("cell.initial_solid_fraction", &["0.3", "0.38"]),
    ("drive.sigma_n_pa", &["500", "2000"]),
    ("drive.shear_velocity_m_per_s", &["2", "4"]),
    ("drive.servo_max_speed_ratio", &["0.5", "1"]),
    ("drive.servo_relaxation_strain", &["0.5", "4"]),
    ("drive.servo_inertia_strain", &["0.5", "4"]),
    ("time.steps_per_contact", &["20", "60", "5"]),
    ("time.impact_speed_m_per_s", &["0", "3"]),
    ("time.skin_d", &["0.3", "1"]),
    ("time.max_overlap_ratio", &["0.2", "0.5"]),
    (
        "measure.sphere_center_d",
        &["[2, 2, 2.5]", "[2, 2]", "[9, 9, 9]"],
    ),
    ("measure.sphere_radius_d", &["1.2", "4"]),
    ("measure.sample_every_strain", &["0.004", "0.001"]),
    ("measure.min_strain", &["0.004", "0.02"]),
    ("measure.batches", &["4", "5", "3"]),
    ("measure.tol_shear_rate_rel", &["0.5", "1e9"]),
    ("measure.tol_void_ratio_rel", &["0.5", "1e9"]),
    ("measure.max_strain", &["0.01", "0.03"]),
    ("output.timeseries", &["false", "true"]),
    ("output.progress", &["true", "false"]),
    ("output.snapshots_every_strain", &["0.01", "0.005"]),
    ("output.snapshots_every_steps", &["400", "200"]),
    ("checkpoint.every_steps", &["300", "0"]),
    ("checkpoint.every_minutes", &["1", "0"]),
];

/// Misspelt, unknown, whole-section and malformed keys.
const BAD_KEYS: &[&str] = &[
    "material.youngs_pa",
    "cell.partciles",
    "measure.max_strian",
    "drive.sigma_n",
    "particle.d_m",
    "cell",
    "drive",
    "sweep.x",
    "name.x",
    "cell.particles.x",
    "",
    ".",
    "cell..lx_d",
    " cell.lx_d ",
    "ünïcödé",
    "../../x",
];

/// Override values beyond `HOSTILE`: TOML shapes, paths (`@ABS`: an absolute path in the
/// case's folder) and escapes.
const SET_VALUES: &[&str] = &[
    "\"\"",
    "true",
    "[1, 2]",
    "[]",
    "{a = 1}",
    "\"../../x\"",
    "../../x",
    "../x",
    "\"@ABS\"",
    "@ABS/y",
    "'single'",
    "\"unterminated",
    "1 # comment",
    "1\nx = 2",
];

/// Names as paths: each must stay a label (the folder comes from `--out`).
const NAMES: &[&str] = &[
    "../../x",
    "../x",
    "@ABS",
    "@ABS/y",
    ".",
    "..",
    "",
    "out",
    "a/b",
    "~",
    "C:\\x",
    ".hidden",
    ".bagnold-x.tmp",
];

/// A TOML number in `raw`, read as `--set` reads it.
fn number(raw: &str) -> Option<f64> {
    let doc: toml::Table = toml::from_str(&format!("v = {raw}")).ok()?;
    match doc.get("v")? {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// A valid value that asks the tiny run for much more work (a longer strain, smaller
/// steps, more particles, a snapshot or checkpoint at nearly every step): honoured by
/// design, so not generated. The ranges include every such value the pools hold
/// (`measure.max_strain=1e300` runs without end, `material.young_pa=9223372036854775807`,
/// `material.density_kg_m3=1e-6` or `checkpoint.every_minutes=1e-300` over 5 s).
fn slow(key: &str, raw: &str) -> bool {
    let Some(v) = number(raw) else { return false };
    let within = |lo: f64, hi: f64| v > lo && v < hi;
    match key.trim() {
        "material.young_pa" => within(1e13, 1e25),
        "material.density_kg_m3" => within(1e-20, 1.0),
        "particles.dmin_ratio" => within(1e-20, 0.5),
        "drive.shear_velocity_m_per_s" | "time.impact_speed_m_per_s" => {
            within(1e-8, 0.5) || within(100.0, 1e25)
        }
        "time.steps_per_contact" => within(200.0, f64::INFINITY),
        "measure.max_strain" => within(0.05, f64::INFINITY),
        // The cell runs this strain while it is built.
        "cell.platform_freeze_strain" => within(0.05, f64::INFINITY),
        "measure.sample_every_strain" => within(0.0, 1e-4),
        "cell.particles" => v > 300.0,
        "output.snapshots_every_strain" => within(0.0, 0.002),
        "output.snapshots_every_steps" | "checkpoint.every_steps" => within(0.5, 100.0),
        "checkpoint.every_minutes" => within(0.0, 1e-3),
        _ => false,
    }
}

fn pick(v: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop::sample::select(v).prop_map(str::to_string)
}

/// `flag value` as two words or as `flag=value`.
fn flag_value(
    flag: &'static str,
    value: impl Strategy<Value = String> + 'static,
) -> BoxedStrategy<Vec<String>> {
    (value, any::<bool>())
        .prop_map(move |(v, joined)| match joined {
            true => vec![format!("{flag}={v}")],
            false => vec![flag.to_string(), v],
        })
        .boxed()
}

/// One `collide` flag (one or two words).
fn collide_flag() -> impl Strategy<Value = Vec<String>> {
    let float = prop::sample::select(COLLIDE_FLOATS)
        .prop_flat_map(|(flag, good)| flag_value(flag, prop_oneof![pick(good), pick(HOSTILE)]));
    let enums = prop::sample::select(COLLIDE_ENUMS)
        .prop_flat_map(|(flag, vals)| flag_value(flag, pick(vals)));
    prop_oneof![
        6 => float,
        1 => enums,
        1 => Just(vec!["--wall".to_string()]),
        1 => pick(COLLIDE_UNKNOWN).prop_map(|f| vec![f]),
    ]
}

fn collide_case() -> impl Strategy<Value = Vec<String>> {
    (
        prop::collection::vec(collide_flag(), 0..=6),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(flags, json, json_first)| {
            let mut args = vec!["collide".to_string()];
            let flags = flags.into_iter().flatten();
            if json && json_first {
                args.push("--json".into());
            }
            args.extend(flags);
            if json && !json_first {
                args.push("--json".into());
            }
            args
        })
}

/// One `--set` spec.
fn override_spec() -> impl Strategy<Value = String> {
    let real = prop::sample::select(KEYS).prop_flat_map(|(key, good)| {
        prop_oneof![3 => pick(good), 2 => pick(HOSTILE), 1 => pick(SET_VALUES)]
            .prop_filter("valid but slow by design", move |v| !slow(key, v))
            .prop_map(move |v| format!("{key}={v}"))
    });
    let bad = (
        pick(BAD_KEYS),
        prop_oneof![pick(HOSTILE), Just("1".to_string())],
    )
        .prop_map(|(k, v)| format!("{k}={v}"));
    let name = pick(NAMES).prop_map(|n| format!("name={n}"));
    let malformed = pick(&[
        "noequals",
        "=5",
        "cell.lx_d",
        "cell.lx_d==4",
        "cell = 5",
        "cell.lx_d = 4",
        "=",
    ]);
    prop_oneof![6 => real, 2 => bad, 2 => name, 1 => malformed]
}

/// An extra `run` flag (one or two words).
fn run_extra() -> impl Strategy<Value = Vec<String>> {
    prop_oneof![
        flag_value(
            "--threads",
            pick(&["1", "2", "0", "-1", "64", "x", "", "18446744073709551616"])
        ),
        flag_value(
            "--progress-every",
            pick(&["0", "10", "nan", "-1", "1e300", "x"])
        ),
        Just(vec!["--quiet".to_string()]),
        Just(vec!["-q".to_string()]),
        pick(&["--bogus", "-x", "--out", "--set", "second.toml", "--"]).prop_map(|f| vec![f]),
        Just(vec!["--out".to_string(), "@OUT".to_string()]),
        Just(vec!["--resume".to_string(), "@OUT".to_string()]),
    ]
}

/// Where `run` writes: `@OUT` (absolute), `out`, `out/sub/dir`, or the default.
fn out_flag() -> impl Strategy<Value = Vec<String>> {
    prop_oneof![
        4 => Just(vec!["--out".to_string(), "@OUT".to_string()]),
        1 => Just(vec!["--out".to_string(), "out".to_string()]),
        1 => Just(vec!["--out=out/sub/dir".to_string()]),
        2 => Just(vec![]),
    ]
}

fn run_case() -> impl Strategy<Value = Vec<String>> {
    (
        prop::collection::vec(override_spec(), 0..=3),
        prop::collection::vec(prop::option::weighted(0.3, run_extra()), 2),
        out_flag(),
        any::<bool>(),
    )
        .prop_map(|(sets, extras, out, joined)| {
            let mut args = vec!["run".to_string(), "profile.toml".to_string()];
            args.extend(out);
            for s in sets {
                match joined {
                    true => args.push(format!("--set={s}")),
                    false => args.extend(["--set".to_string(), s]),
                }
            }
            args.extend(extras.into_iter().flatten().flatten());
            args
        })
}

/// A sweep list: values from the pools, empty, or not a list at all.
fn sweep_value(key: &'static str) -> impl Strategy<Value = String> {
    let value = prop_oneof![
        pick(HOSTILE),
        pick(SET_VALUES),
        pick(&["950.0", "2.6", "4", "\"x\""])
    ]
    .prop_filter("valid but slow by design", move |v| !slow(key, v));
    prop_oneof![
        6 => prop::collection::vec(value, 1..=3).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => Just("[]".to_string()),
        1 => pick(&["5", "\"x\"", "{a = 1}", "[[1], [2]]", "[{a = 1}]"]),
    ]
}

/// A sweep table line: a key, real (with its plausible values as well) or not.
fn sweep_entry() -> impl Strategy<Value = String> {
    let real = prop::sample::select(KEYS).prop_flat_map(|(key, good)| {
        prop_oneof![
            1 => sweep_value(key),
            2 => prop::collection::vec(pick(good), 1..=3)
                .prop_map(|v| format!("[{}]", v.join(", "))),
        ]
        .prop_map(move |v| format!("\"{key}\" = {v}"))
    });
    let bad = (pick(BAD_KEYS), sweep_value("")).prop_map(|(k, v)| format!("\"{k}\" = {v}"));
    prop_oneof![3 => real, 1 => bad]
}

fn sweep_case() -> impl Strategy<Value = (String, Vec<String>)> {
    let mode = prop_oneof![
        3 => Just(vec!["--list".to_string()]),
        1 => Just(vec!["--count".to_string()]),
        3 => flag_value("--point", pick(&["0", "1", "2"])),
        1 => flag_value(
            "--point",
            pick(&["99", "-1", "x", "", "18446744073709551616"])
        ),
        1 => Just(vec!["--list".to_string(), "--point".to_string(), "0".to_string()]),
    ];
    let extra = prop_oneof![
        flag_value("--jobs", pick(&["0", "1", "x"])),
        flag_value("--threads", pick(&["0", "1", "x"])),
        pick(&["--bogus", "--list", "-q"]).prop_map(|f| vec![f]),
    ];
    (
        prop_oneof![
            1 => Just(Vec::new()),
            5 => prop::collection::vec(sweep_entry(), 1..=2),
        ],
        mode,
        prop::option::weighted(0.2, extra),
        any::<bool>(),
    )
        .prop_map(|(entries, mode, extras, out)| {
            let table = format!("\n[sweep]\n{}\n", entries.join("\n"));
            let mut args = vec!["sweep".to_string(), "profile.toml".to_string()];
            args.extend(mode);
            if out {
                args.extend(["--out".to_string(), "@OUT".to_string()]);
            }
            args.extend(extras.into_iter().flatten());
            (table, args)
        })
}

/// Every path under `root` (relative), with a file's bytes.
fn listing(root: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    let mut all = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().to_path_buf();
            if p.is_dir() && !p.is_symlink() {
                stack.push(p);
                all.insert(rel, None);
            } else {
                all.insert(rel, std::fs::read(&p).ok());
            }
        }
    }
    all
}

/// A case's folders: R, its working folder R/a/b/c with the profile, R/tmp as TMPDIR.
struct Case {
    root: tempfile::TempDir,
    cwd: PathBuf,
}

impl Case {
    fn new(profile: &str) -> Case {
        let root = tempfile::tempdir().unwrap();
        let cwd = root.path().join("a/b/c");
        std::fs::create_dir_all(&cwd).unwrap();
        std::fs::create_dir_all(root.path().join("tmp")).unwrap();
        std::fs::write(cwd.join("profile.toml"), profile).unwrap();
        Case { root, cwd }
    }

    /// `@OUT` and `@ABS` made paths of this case.
    fn resolve(&self, s: &str) -> String {
        s.replace("@OUT", self.cwd.join("out").to_str().unwrap())
            .replace("@ABS", self.root.path().join("abs").to_str().unwrap())
    }
}

struct Outcome {
    args: Vec<String>,
    code: Option<i32>,
    signal: Option<i32>,
    stdout: String,
    stderr: String,
    wall: Duration,
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "bagnold {:?}\nexit {:?} signal {:?} in {:.2?}\nstdout:\n{}\nstderr:\n{}",
            self.args, self.code, self.signal, self.wall, self.stdout, self.stderr
        )
    }
}

/// Run the binary on `args` in `case`, killed after `TIMEOUT`.
fn bagnold(case: &Case, args: &[String]) -> Result<Outcome, TestCaseError> {
    let args: Vec<String> = args.iter().map(|a| case.resolve(a)).collect();
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(&args)
        .current_dir(&case.cwd)
        .env_remove("RUST_BACKTRACE")
        .env("TMPDIR", case.root.path().join("tmp"))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| TestCaseError::fail(format!("spawn {args:?}: {e}")))?;
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            let _ = r.read_to_end(&mut v);
            String::from_utf8_lossy(&v).into_owned()
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(TestCaseError::fail(format!(
                "bagnold {args:?} still running after {TIMEOUT:?}"
            )));
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    Ok(Outcome {
        args,
        code: status.code(),
        signal: status.signal(),
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
        wall: start.elapsed(),
    })
}

/// Every number in `v` finite (serde_json reads no NaN or inf, so a file with one does
/// not parse at all).
fn finite_json(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        serde_json::Value::Array(a) => a.iter().all(finite_json),
        serde_json::Value::Object(o) => o.values().all(finite_json),
        _ => true,
    }
}

/// No word of `text` that reads as a float is NaN or infinite.
fn finite_text(text: &str) -> bool {
    text.split(|c: char| c.is_whitespace() || "(),:".contains(c))
        .filter_map(|w| w.parse::<f64>().ok())
        .all(f64::is_finite)
}

/// The checks every case shares; `before` is the case folder's listing before the run.
fn check(
    case: &Case,
    before: &BTreeMap<PathBuf, Option<Vec<u8>>>,
    o: &Outcome,
) -> Result<(), TestCaseError> {
    prop_assert!(
        matches!(o.code, Some(0 | 2 | 3 | 4 | 5)),
        "undocumented exit:\n{o}"
    );
    prop_assert!(
        !o.stderr.contains("panicked") && !o.stderr.contains("RUST_BACKTRACE"),
        "panic:\n{o}"
    );
    if o.code == Some(0) {
        prop_assert!(finite_text(&o.stdout), "non-finite number printed:\n{o}");
    }
    let after = listing(case.root.path());
    let out = Path::new("a/b/c/out");
    for (p, bytes) in before {
        prop_assert!(
            after.get(p) == Some(bytes),
            "{} changed or removed:\n{o}",
            p.display()
        );
    }
    for (p, bytes) in &after {
        if before.contains_key(p) {
            continue;
        }
        prop_assert!(
            p.starts_with(out),
            "{} written outside out/:\n{o}",
            p.display()
        );
        let name = p.file_name().unwrap().to_string_lossy();
        // The atomic writers' temporaries are hidden `.bagnold-*.tmp` files (`io::TMP_PREFIX`);
        // a run named `.bagnold-x.tmp` legitimately writes its results to `out/bagnold-x.tmp/`
        // (the name's leading dot dropped), which a bare `*.tmp` test took for one.
        let temporary =
            name.starts_with(".bagnold-") || (name.starts_with('.') && name.contains(".tmp"));
        prop_assert!(!temporary, "temporary file {} left:\n{o}", p.display());
        let Some(bytes) = bytes else { continue };
        let text = String::from_utf8_lossy(bytes);
        if name.ends_with(".json") {
            let v: Result<serde_json::Value, _> = serde_json::from_str(&text);
            prop_assert!(
                v.as_ref().is_ok_and(finite_json),
                "{} does not parse or holds a non-finite number ({:?}):\n{text}\n{o}",
                p.display(),
                v.err()
            );
        }
        if name == "timeseries.csv" {
            for line in text.lines().skip(1) {
                prop_assert!(
                    line.split(',')
                        .all(|f| f.parse::<f64>().is_ok_and(f64::is_finite)),
                    "{}: a field is not a finite number: {line}\n{o}",
                    p.display()
                );
            }
        }
    }
    Ok(())
}

/// The crate's own `out/`, which no case may touch.
fn crate_out() -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    listing(&Path::new(env!("CARGO_MANIFEST_DIR")).join("out"))
}

/// Run `cases` cases of `strategy` through `one`, then report their count and times.
fn property<S: Strategy>(
    label: &str,
    cases: u32,
    strategy: S,
    one: impl Fn(S::Value) -> Result<Outcome, TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let crate_before = crate_out();
    let walls = RefCell::new(Vec::new());
    let codes = RefCell::new(BTreeMap::<i32, u32>::new());
    let mut runner = TestRunner::new(config(cases));
    let result = runner.run(&strategy, |v| {
        let o = one(v)?;
        if std::env::var_os("MALFORMED_CLI_VERBOSE").is_some() {
            let first = o.stderr.lines().next().unwrap_or("");
            eprintln!("{label} {:?} -> {:?}: {first}", o.args, o.code);
        }
        walls.borrow_mut().push(o.wall.as_secs_f64());
        *codes.borrow_mut().entry(o.code.unwrap_or(-1)).or_default() += 1;
        Ok(())
    });
    if let Err(e) = result {
        panic!("{label}: {e}");
    }
    assert!(
        crate_out() == crate_before,
        "{label}: the crate's out/ changed"
    );
    let walls = walls.into_inner();
    let total: f64 = walls.iter().sum();
    let max = walls.iter().cloned().fold(0.0, f64::max);
    eprintln!(
        "{label}: {} cases, exit codes {:?}, {total:.1} s in the binary, longest {max:.2} s",
        walls.len(),
        codes.into_inner()
    );
}

#[test]
fn collide() {
    property("collide", 250, collide_case(), |args| {
        let case = Case::new("");
        let before = listing(case.root.path());
        let o = bagnold(&case, &args)?;
        check(&case, &before, &o)?;
        if o.code == Some(0) && args.iter().any(|a| a == "--json") {
            let v: Result<serde_json::Value, _> = serde_json::from_str(o.stdout.trim());
            prop_assert!(
                v.as_ref().is_ok_and(finite_json),
                "--json output does not parse or is not finite ({:?}):\n{o}",
                v.err()
            );
        }
        Ok(o)
    });
}

#[test]
fn run() {
    let profile = format!("{SEED_DENSE}{TINY}");
    property("run", 300, run_case(), |args| {
        let case = Case::new(&profile);
        let before = listing(case.root.path());
        let o = bagnold(&case, &args)?;
        check(&case, &before, &o)?;
        if o.code == Some(0) {
            let written = listing(&case.cwd.join("out"));
            prop_assert!(
                written.keys().any(|p| p.ends_with("summary.json")),
                "exit 0 without a summary.json:\n{o}"
            );
        }
        Ok(o)
    });
}

#[test]
fn sweep() {
    property("sweep", 100, sweep_case(), |(table, args)| {
        let case = Case::new(&format!("{SEED_DENSE}{TINY}{table}"));
        let before = listing(case.root.path());
        let o = bagnold(&case, &args)?;
        check(&case, &before, &o)?;
        Ok(o)
    });
}

/// Command lines that failed before: `particles.d_m=5e-324` panicked in the packing
/// (exit 101) and `particles.d_m=1e-300` was refused as "invalid dt = 0", naming no key
/// (found by the same checks over every key and value of the pools, before this test's
/// seed was fixed). Each is checked like a generated case, and its error names the key.
#[test]
fn regressions() {
    let profile = format!("{SEED_DENSE}{TINY}");
    for set in [
        "particles.d_m=5e-324",
        "particles.d_m=1e-300",
        "particles.d_m=1e300",
    ] {
        let case = Case::new(&profile);
        let before = listing(case.root.path());
        let args: Vec<String> = ["run", "profile.toml", "--out", "@OUT", "--set", set]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let o = bagnold(&case, &args).unwrap();
        check(&case, &before, &o).unwrap();
        assert_eq!(o.code, Some(2), "{o}");
        assert!(o.stderr.contains("invalid particles.d_m = "), "{o}");
    }
}

/// Holes found by hand: `drive.shear_velocity_m_per_s=9.2e18` ran on (to a measurement
/// sphere with no particle in it), and `--threads 0`, `--jobs 0` and a `--progress-every`
/// of NaN, −1 or inf were refused only after the profile was loaded, the cell built and the
/// output folder made. Each is refused with exit 2, its message naming the key or flag,
/// the value and what is allowed, and no output folder is made.
#[test]
fn refused_before_the_run_by_name() {
    let profile = format!("{SEED_DENSE}{TINY}");
    let swept = format!("{profile}\n[sweep]\n\"drive.sigma_n_pa\" = [950.0]\n");
    let run = |extra: &[&str]| -> Vec<String> {
        ["run", "profile.toml", "--out", "@OUT"]
            .iter()
            .chain(extra)
            .map(|s| s.to_string())
            .collect()
    };
    let sweep = |extra: &[&str]| -> Vec<String> {
        ["sweep", "profile.toml", "--out", "@OUT"]
            .iter()
            .chain(extra)
            .map(|s| s.to_string())
            .collect()
    };
    // (arguments, what the message must hold)
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (
            run(&["--set", "drive.shear_velocity_m_per_s=9.2e18"]),
            vec![
                "drive.shear_velocity_m_per_s = 9.2e18",
                "a speed <= ",
                "Hertz",
            ],
        ),
        (
            run(&["--set", "time.impact_speed_m_per_s=1e4"]),
            vec!["time.impact_speed_m_per_s = 10000", "a speed <= "],
        ),
        (run(&["--threads", "0"]), vec!["'0'", "--threads", ">= 1"]),
        (
            sweep(&["--point", "0", "--threads", "0"]),
            vec!["'0'", "--threads", ">= 1"],
        ),
        (sweep(&["--jobs", "0"]), vec!["'0'", "--jobs", ">= 1"]),
        (
            run(&["--progress-every", "nan"]),
            vec!["'nan'", "--progress-every", "finite", ">= 0"],
        ),
        (
            run(&["--progress-every", "-1"]),
            vec!["'-1'", "--progress-every", ">= 0"],
        ),
        (
            sweep(&["--progress-every", "inf"]),
            vec!["'inf'", "--progress-every", "finite"],
        ),
    ];
    for (args, words) in cases {
        let case = Case::new(if args[0] == "sweep" { &swept } else { &profile });
        let before = listing(case.root.path());
        let o = bagnold(&case, &args).unwrap();
        check(&case, &before, &o).unwrap();
        assert_eq!(o.code, Some(2), "{o}");
        for w in words {
            assert!(o.stderr.contains(w), "`{w}` missing: {o}");
        }
        assert!(
            !case.cwd.join("out").exists(),
            "an output folder was made: {o}"
        );
    }
}
