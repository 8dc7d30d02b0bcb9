//! Stability where explicit DEM fails (issue 9, part 2): each test names the regime, what
//! a naive code does there, what bagnold does, and the bound it is held to with its reason.
//! `tests/failure_regimes.rs` has the gross failures (2 steps per contact, a 300 m/s
//! impact, an under-resolved gas); this file has the edges of the paper's range. Times
//! are release builds on the 2-core machine, measured under load.
//!
//! - **A time step above the stable limit** (`time.impact_speed_m_per_s = 0.2` m/s at
//!   V = 58 m/s, 5 steps per contact: dt = 2.0× the limit). Naive: positions run to
//!   infinity and NaN is written to every output. bagnold: exit 3, the message names dt
//!   and the limit it computed (2/ω of the stiffest Hertz–Mindlin mode at the Hertz
//!   maximum overlap of an impact at V), and every file the run leaves (snapshots every
//!   10 steps, the collection; checkpoints every 100 steps are removed) holds only finite
//!   numbers. At 1 m/s (1.5× the limit) whether a run stops is a rare event: of six
//!   packings (`particles.seed` 1–6) two stopped within 20 000 steps, with the list's
//!   imposed flow as with the fitted one (other seeds); at 0.2 m/s all twelve stopped, at
//!   steps 175–612 (2026-12-25). ~1 s.
//! - **75 kPa, the top of the paper's range** (`table3-a` at V = 118·√3 = 204.4 m/s, the
//!   paper plan's point, the default 35 steps per contact). Naive: the fastest impacts overlap past
//!   Hertz's range and the ledger drifts. Held to: the run finishes; the largest overlap
//!   over strain 1–20 stays below 0.25 of the smaller radius (measured over 400 strain:
//!   0.159, 0.170 and 0.183 at 50, 100 and 200 steps per contact: a smaller time step does
//!   not lower it, the overlap is the impacts' physics; the plan's limit 0.35 is the Hertz
//!   overlap of a head-on impact at V); the ledger closes to 1e-2 (measured 4.3e-3 over
//!   400 strain; it falls like 1/steps per contact). ~2 s.
//! - **Near jamming** (950 Pa, V cut from 2.6 to 0.02 m/s once compacted, the imposed
//!   I = V/h d/√(σ/ρ) ≈ 2e-3). Naive: the stiff lid servo (drag σA/V grows as 1/V)
//!   overshoots, and a window that has not reached a steady state is reported as one (the
//!   flow keeps its old shear for far longer than the 0.02 strain here: the sphere still
//!   measures I ≈ 0.09). bagnold: the servo's drag per step is checked (below 0.1 here,
//!   refused at 1); the run stays finite; the summary says not meaningful. ~4 s.
//! - **Dilute flight** (88 free particles, 950 Pa, V = 100 m/s: e ≈ 14). Naive: averages
//!   of nothing reported as results. bagnold: finite, and `validity` names the missing
//!   contacts (measured: 1.45 in the cell on average over the window, 0.016 per free
//!   particle, against the rule's 0.05). ~0.4 s.
//! - **A servo gain far too high or too low.** Too high: the lid's drag per step σA dt/(V M)
//!   reaches 1 as V → 0 (M the lid mass, dt from the contact stiffness): the cell is
//!   refused naming `drive.shear_velocity_m_per_s`, its value and the smallest V it
//!   stands, and that bound is the boundary (5 % either side of it: refused, accepted).
//!   Too low: `drive.servo_max_speed_ratio = 1e-4` leaves the lid where it started; the
//!   summary names the key. ~1 s.
//! - **f32 loses the overlap** (1 kPa polystyrene, δ/r = 1.7e-4 from Hertz, particles at
//!   x ≈ 100 d). The law in f32 from f32 positions gets the force wrong by more than 1 %
//!   (measured 13 %) and at 10⁴ d by more than the force itself (measured 41×: the
//!   overlap is a few f32 steps of the coordinates); the same law in f32 from an overlap,
//!   normal and relative velocity computed in f64 keeps it within 1e-5 (measured 1.6e-7):
//!   positions and the overlap's subtraction stay f64, and `time.precision = "mixed"`
//!   evaluates the law (Eq. 1–3) in f32 lanes from exactly such f64 inputs (its scalar
//!   reference, `bagnold::engine::real::F32`, is the f32 arithmetic used here). Instant.

use std::path::Path;
use std::process::{Command, Output};

use bagnold::engine::contact::hertz_mindlin::{law, ContactInput, Law, LawCoeffs, ShearState};
use bagnold::engine::contact::material::{Material, PairCoeffs};
use bagnold::engine::real::{Real, F32};
use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec, SERVO_MAX_DRAG_PER_STEP};
use bagnold::shear::profile;
use bagnold::shear::run::{run_to_steady, RunSettings};
use bagnold::Error;
use base64::Engine;

fn bagnold(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(args)
        .output()
        .unwrap()
}

/// Every number in every file under `dir` is finite: CSV fields, JSON numbers (a NaN
/// would be written as `null`: only `energy_closure_rel` may be, with its warning), the
/// Float64 arrays of VTK snapshots (base64 after a UInt64 byte count). Returns the files
/// checked.
fn assert_all_finite(dir: &Path) -> Vec<String> {
    let mut seen = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = path.display().to_string();
            let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
            match ext.as_deref() {
                Some("csv") => {
                    let text = std::fs::read_to_string(&path).unwrap();
                    for line in text.lines().skip(1) {
                        for f in line.split(',') {
                            let x: f64 = f.parse().unwrap_or(f64::NAN);
                            assert!(x.is_finite(), "{name}: {f:?} in {line}");
                        }
                    }
                }
                Some("json") => {
                    let v: serde_json::Value =
                        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
                    finite_json(&v, "", &name);
                }
                Some("vtp") => {
                    let text = std::fs::read_to_string(&path).unwrap();
                    let doc = roxmltree::Document::parse(&text).unwrap();
                    for a in doc.descendants().filter(|n| n.has_tag_name("DataArray")) {
                        if a.attribute("type") != Some("Float64") {
                            continue;
                        }
                        let b64 = a.text().unwrap_or("").trim();
                        let bytes = base64::engine::general_purpose::STANDARD
                            .decode(b64)
                            .unwrap();
                        for c in bytes[8..].chunks_exact(8) {
                            let x = f64::from_le_bytes(c.try_into().unwrap());
                            assert!(x.is_finite(), "{name}: {:?} holds {x}", a.attribute("Name"));
                        }
                    }
                }
                Some("pvd") | Some("toml") => {
                    let text = std::fs::read_to_string(&path).unwrap().to_lowercase();
                    for bad in ["nan", "inf"] {
                        assert!(
                            !text.split(|c: char| !c.is_alphanumeric()).any(|w| w == bad),
                            "{name} holds {bad}"
                        );
                    }
                }
                other => panic!("{name}: a file of kind {other:?} this check cannot read"),
            }
            seen.push(name);
        }
    }
    seen
}

fn finite_json(v: &serde_json::Value, key: &str, file: &str) {
    match v {
        serde_json::Value::Null => assert_eq!(key, "energy_closure_rel", "{file}: {key} is null"),
        serde_json::Value::Number(n) => {
            assert!(
                n.as_f64().is_some_and(f64::is_finite),
                "{file}: {key} = {n}"
            )
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| finite_json(x, key, file)),
        serde_json::Value::Object(o) => o.iter().for_each(|(k, x)| finite_json(x, k, file)),
        _ => {}
    }
}

fn state_is_finite(cell: &ShearCell) -> bool {
    let h = cell.sim().particles().hot();
    h.pos
        .x()
        .iter()
        .chain(h.pos.z())
        .chain(h.vel.x())
        .chain(h.vel.z())
        .all(|x| x.is_finite())
}

#[test]
fn a_time_step_above_the_stable_limit_stops_naming_both_and_writes_no_nan() {
    let over = [
        "time.impact_speed_m_per_s=0.2",
        "time.steps_per_contact=5",
        "output.snapshots_every_steps=10",
        "checkpoint.every_steps=100",
        "measure.sample_every_strain=0.001",
        "output.progress=false",
    ];
    // The limit the run will compute, from the same profile.
    let p = profile::load(
        Path::new("profiles/seed-collisional.toml"),
        &over.map(String::from),
    )
    .unwrap();
    let cell = ShearCell::from_profile(&p).unwrap();
    let (dt, limit) = (cell.sim().config().dt, cell.stable_dt_s());
    assert!(
        dt > 1.8 * limit,
        "dt {dt:e} vs limit {limit:e}: not above it"
    );

    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let mut args = vec![
        "run",
        "profiles/seed-collisional.toml",
        "--out",
        out.to_str().unwrap(),
    ];
    for o in &over {
        args.extend(["--set", o]);
    }
    let o = bagnold(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains(&format!("dt = {dt:.3e} s")), "{err}");
    assert!(
        err.contains(&format!("the stable limit {limit:.3e} s")),
        "{err}"
    );
    let files = assert_all_finite(&out);
    // It stopped early, after some snapshots: the check had something to read.
    assert!(
        files.iter().filter(|f| f.ends_with(".vtp")).count() >= 10,
        "{files:?}"
    );
    assert!(
        !out.join("checkpoint.bagnold").exists(),
        "an unstable run's checkpoint stays"
    );
}

/// The paper plan's 75 kPa loose point, fresh, at the default time-step rule.
#[test]
fn seventy_five_kpa_stays_stable_with_bounded_overlap_and_a_closed_ledger() {
    let over = [
        "drive.sigma_n_pa=75000",
        "drive.shear_velocity_m_per_s=204.4",
        "time.max_overlap_ratio=0.35",
    ];
    let p = profile::load(Path::new("profiles/table3-a.toml"), &over.map(String::from)).unwrap();
    assert_eq!(
        p.time.steps_per_contact,
        bagnold::scene::shear_cell::DEFAULT_STEPS_PER_CONTACT,
        "the default rule"
    );
    let mut cell = ShearCell::from_profile(&p).unwrap();
    let settings = RunSettings {
        min_strain: 1.0,
        max_strain: 20.0,
        sample_every_strain: 0.05,
        ..p.run_settings()
    };
    let (s, _) = run_to_steady(&mut cell, &settings, |_, _| {}).unwrap();
    assert!(state_is_finite(&cell));
    assert!(
        s.max_overlap_ratio < 0.25,
        "overlap {}",
        s.max_overlap_ratio
    );
    let closure = s.energy_closure_rel.expect("work went in");
    assert!(closure.abs() < 1e-2, "closure {closure:e}");
    eprintln!(
        "75 kPa: max overlap {:.3}, closure {closure:.2e}, e {:.3}, contacts per free particle \
         at the end {:.3}",
        s.max_overlap_ratio,
        s.void_ratio,
        cell.sim().stats().contacts as f64 / (s.particles - cell.sim().kinematic().len()) as f64
    );
}

#[test]
fn near_jamming_stays_finite_and_says_the_window_is_not_a_measurement() {
    let mut cell = ShearCell::new(&ShearCellSpec::seed(0.04, 950.0, 2.6)).unwrap();
    cell.run_strain(2.0).unwrap();
    cell.set_shear_velocity(0.02).unwrap();
    let drag = cell.lid_damping() * cell.sim().config().dt / cell.lid_mass();
    assert!(
        drag < 0.1 * SERVO_MAX_DRAG_PER_STEP,
        "servo drag {drag} per step"
    );
    let start = cell.strain();
    let settings = RunSettings {
        min_strain: start + 0.004,
        max_strain: start + 0.02,
        sample_every_strain: 0.001,
        ..RunSettings::default()
    };
    let (s, _) = run_to_steady(&mut cell, &settings, |_, _| {}).unwrap();
    assert!(state_is_finite(&cell));
    let v = &s.validity;
    assert!(!v.meaningful, "{v:?}");
    assert!(
        v.warnings
            .iter()
            .any(|w| w.contains("samples in the window")),
        "{v:?}"
    );
}

#[test]
fn dilute_flight_stays_finite_and_names_the_missing_contacts() {
    let mut spec = ShearCellSpec::seed(0.04, 950.0, 100.0);
    spec.particles = 250;
    // Head-on impacts at up to V = 100 m/s: Hertz overlap 0.19 (0.25 against a platform).
    spec.max_overlap_ratio = 0.4;
    let mut cell = ShearCell::new(&spec).unwrap();
    let settings = RunSettings {
        min_strain: 2.0,
        max_strain: 10.0,
        ..RunSettings::default()
    };
    let (s, _) = run_to_steady(&mut cell, &settings, |_, _| {}).unwrap();
    assert!(state_is_finite(&cell));
    assert!(s.void_ratio > 5.0, "e = {}: not dilute", s.void_ratio);
    let v = &s.validity;
    assert!(!v.meaningful, "{v:?}");
    assert!(
        v.warnings.iter().any(|w| w.contains("contacts among")),
        "{v:?}"
    );
}

#[test]
fn a_servo_gain_far_too_high_is_refused_with_its_range_and_far_too_low_is_reported() {
    // Too high: V → 0 at 75 kPa makes the lid's drag per step σA dt/(V M) ≫ 1.
    let spec = |v: f64| ShearCellSpec::seed(0.04, 75_000.0, v);
    let err = match ShearCell::new(&spec(1e-5)) {
        Err(e @ Error::Invalid { .. }) => e.to_string(),
        other => panic!("V = 1e-5 m/s accepted: {:?}", other.map(|_| ())),
    };
    assert!(
        err.contains("drive.shear_velocity_m_per_s = 0.00001"),
        "{err}"
    );
    assert!(err.contains("lid mass"), "{err}");
    let v_min: f64 = err
        .split("at least ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no smallest V in {err}"));
    // The stated bound is the boundary: refused just below it, accepted just above.
    assert!(ShearCell::new(&spec(0.95 * v_min)).is_err(), "{v_min}");
    assert!(ShearCell::new(&spec(1.05 * v_min)).is_ok(), "{v_min}");
    // The command line refuses it as bad input (exit 2) before it simulates.
    let o = bagnold(&[
        "run",
        "profiles/seed-dense.toml",
        "--set",
        "drive.sigma_n_pa=75000",
        "--set",
        "drive.shear_velocity_m_per_s=1e-5",
        "--set",
        "output.progress=false",
        "--out",
        tempfile::tempdir()
            .unwrap()
            .path()
            .join("x")
            .to_str()
            .unwrap(),
    ]);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains("drive.shear_velocity_m_per_s"), "{msg}");

    // Too low: a lid speed limit of 1e-4 V cannot close the loose start's gap.
    let mut low = ShearCellSpec::seed(0.04, 25_000.0, 58.0);
    low.servo_max_speed_ratio = 1e-4;
    let mut cell = ShearCell::new(&low).unwrap();
    let settings = RunSettings {
        min_strain: 0.5,
        max_strain: 1.5,
        ..RunSettings::default()
    };
    let (s, _) = run_to_steady(&mut cell, &settings, |_, _| {}).unwrap();
    let v = &s.validity;
    assert!(
        v.warnings
            .iter()
            .any(|w| w.contains("drive.servo_max_speed_ratio")),
        "{v:?}"
    );
}

/// The pair's force on i from the law at precision `R`, given the overlap, normal and
/// relative velocity already formed.
fn force<R: Real>(
    c: &PairCoeffs,
    n: [f64; 3],
    overlap: f64,
    r: f64,
    m: f64,
    v: [f64; 3],
) -> [f64; 3] {
    let s = R::splat;
    let inp = ContactInput {
        n: n.map(s),
        overlap: s(overlap),
        r_eff: s(0.5 * r),
        m_eff: s(0.5 * m),
        vrel: v.map(s),
        dt: s(1e-6),
    };
    let old = ShearState::<R>::default();
    law::<R, Law<true, true>>(&LawCoeffs::splat(c), &inp, old)
        .force
        .map(|x| x.lane(0))
}

fn rel_err(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    d / (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt()
}

#[test]
fn f32_positions_lose_the_small_overlaps_of_low_stress_and_f32_law_keeps_them() {
    let mat = Material::seed_polystyrene();
    let c = PairCoeffs::mix(&mat, &mat).unwrap();
    let (d, sigma): (f64, f64) = (0.001, 1000.0);
    let r = 0.5 * d;
    let m = mat.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    // Hertz: a contact carrying F ≈ σ d² overlaps by δ = (F / ((4/3) E* √R*))^(2/3).
    let f = sigma * d * d;
    let delta = (f / (4.0 / 3.0 * c.e_star * (0.5 * r).sqrt())).powf(2.0 / 3.0);
    assert!(
        (delta / r - 1.75e-4).abs() < 0.01e-4,
        "δ/r = {:e}",
        delta / r
    );
    let worst = |far_d: f64| {
        let (mut f32_pos, mut f32_law) = (0.0f64, 0.0f64);
        let mut rng = bagnold::engine::rng::Rng::new(7);
        for _ in 0..200 {
            let xi = [
                far_d * d * rng.range(0.9, 1.0),
                far_d * d * rng.range(0.9, 1.0),
                5.0 * d * rng.range(0.9, 1.0),
            ];
            let u = [rng.normal(), rng.normal(), rng.normal()];
            let un = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
            let n = u.map(|x| x / un);
            let xj = [0, 1, 2].map(|k| xi[k] - (2.0 * r - delta) * n[k]);
            let v = [rng.normal(), rng.normal(), rng.normal()].map(|x| 0.01 * x);
            // f64: the reference, and the input a mixed kernel would hand to f32 lanes.
            let dx = [0, 1, 2].map(|k| xi[k] - xj[k]);
            let dist = (dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]).sqrt();
            let (ov, nn) = (2.0 * r - dist, dx.map(|x| x / dist));
            let reference = force::<f64>(&c, nn, ov, r, m, v);
            f32_law = f32_law.max(rel_err(force::<F32>(&c, nn, ov, r, m, v), reference));
            // All f32: positions stored in f32, the overlap formed from them.
            let dx32 = [0, 1, 2].map(|k| xi[k] as f32 - xj[k] as f32);
            let dist32 = (dx32[0] * dx32[0] + dx32[1] * dx32[1] + dx32[2] * dx32[2]).sqrt();
            let ov32 = (2.0 * r) as f32 - dist32;
            let n32 = dx32.map(|x| (x / dist32) as f64);
            let lost = if ov32 > 0.0 {
                rel_err(force::<F32>(&c, n32, ov32 as f64, r, m, v), reference)
            } else {
                1.0
            };
            f32_pos = f32_pos.max(lost);
        }
        (f32_pos, f32_law)
    };
    let (pos100, law100) = worst(100.0);
    let (pos1e4, law1e4) = worst(1e4);
    eprintln!(
        "δ/r = {:.3e}; force error, f32 positions: {pos100:.3e} at 100 d, {pos1e4:.3e} at 1e4 d; \
         f32 law from f64 overlap: {law100:.3e}, {law1e4:.3e}",
        delta / r
    );
    assert!(
        pos100 > 1e-2,
        "f32 positions kept the force to {pos100:e} at 100 d"
    );
    assert!(
        pos1e4 >= 1.0,
        "f32 positions kept the force to {pos1e4:e} at 1e4 d"
    );
    assert!(
        law100 < 1e-5 && law1e4 < 1e-5,
        "f32 law: {law100:e}, {law1e4:e}"
    );
}
