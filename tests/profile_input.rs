//! The profile validator and the shear-cell builder agree on both sides of every limit.
//!
//! Contract: each geometric limit is refused by `profile::parse` under the user's dotted
//! key, with the value and the allowed range, before any cell is built; the boundary value
//! the message allows builds a cell (`ShearCell::new`) without error (and, for the
//! measurement sphere, measures). A profile's `name` only labels the default output folder
//! `out/<name>`: `--set name=../../x` writes under `out/` and nowhere else.

use bagnold::measure::sample;
use bagnold::scene::shear_cell::ShearCell;
use bagnold::shear::profile::{folder_name, parse, Profile, ProfileError};
use std::path::Path;
use std::process::Command;

const SEED_DENSE: &str = include_str!("../profiles/seed-dense.toml");

fn with(overrides: &[String]) -> Result<Profile, ProfileError> {
    parse(SEED_DENSE, overrides)
}

/// `set` is refused under `key`, showing `value`, with `allowed` in the allowed range.
fn refused(set: &str, key: &str, value: &str, allowed: &str) {
    let err = with(&[set.to_string()]).expect_err(set);
    assert!(
        matches!(&err, ProfileError::Invalid { key: k, .. } if k == key),
        "{set}: {err}"
    );
    let msg = err.to_string();
    assert!(
        msg.starts_with(&format!("invalid {key} = {value}: allowed ")) && msg.contains(allowed),
        "{set}: {msg}"
    );
}

/// The overrides validate and the cell builds.
fn builds(sets: &[String]) -> (Profile, ShearCell) {
    let p = with(sets).unwrap_or_else(|e| panic!("{sets:?}: {e}"));
    let cell = ShearCell::new(&p.cell_spec()).unwrap_or_else(|e| panic!("{sets:?}: {e}"));
    (p, cell)
}

#[test]
fn sphere_radius_fits_half_a_period_with_the_largest_particle() {
    refused(
        "measure.sphere_radius_d=4.0",
        "measure.sphere_radius_d",
        "4",
        "<= min(min(cell.lx_d, cell.ly_d)/2 - particles.dmax_ratio/2, cell.height_d/2) = 3.935",
    );
    let r_max = 9.0 / 2.0 - 1.13 / 2.0;
    let (p, cell) = builds(&[format!("measure.sphere_radius_d={r_max}")]);
    let sphere = p.run_settings().sphere.resolve(&cell);
    sample(&cell, &sphere).expect("the largest allowed sphere measures");
    let next = format!("measure.sphere_radius_d={}", r_max + 1e-9);
    assert!(with(&[next]).is_err());
}

#[test]
fn particles_exceed_both_platforms() {
    // 9 × 9 lattice each side: 162 platform particles.
    for n in ["50", "162"] {
        refused(
            &format!("cell.particles={n}"),
            "cell.particles",
            n,
            "a count in [163, ",
        );
    }
    refused(
        "cell.particles=50",
        "cell.particles",
        "50",
        "2 × 9 × 9 platform",
    );
    let (_, cell) = builds(&["cell.particles=163".into()]);
    assert_eq!(cell.sim().particles().len(), 163);
    // round(10.5) = 11 (half away from zero, as the builder rounds): 2 × 11 × 9 = 198.
    let wide = |n: usize| vec!["cell.lx_d=10.5".to_string(), format!("cell.particles={n}")];
    let err = with(&wide(198))
        .expect_err("198 = the platforms")
        .to_string();
    assert!(err.contains("a count in [199, "), "{err}");
    let (_, cell) = builds(&wide(199));
    assert_eq!(cell.sim().particles().len(), 199);
}

#[test]
fn periodic_lengths_hold_twice_the_interaction_range() {
    // 2 × (dmax_ratio + skin_d) = 2 × (1.13 + 0.15).
    let l_min = 2.0 * (1.13 + 0.15);
    for key in ["cell.lx_d", "cell.ly_d"] {
        refused(
            &format!("{key}=0.5"),
            key,
            "0.5",
            &format!("a length >= 2 × (particles.dmax_ratio + time.skin_d) = {l_min}"),
        );
        builds(&[format!("{key}={l_min}")]);
    }
    refused(
        "particles.dmax_ratio=100",
        "particles.dmax_ratio",
        "100",
        "min(cell.lx_d, cell.ly_d)/2 - time.skin_d] = (0.81, 4.35]",
    );
    let dmax = 9.0 / 2.0 - 0.15;
    // Few, loosely packed particles, so that random sequential addition places 4.35 d ones.
    builds(&[
        format!("particles.dmax_ratio={dmax}"),
        "cell.particles=200".into(),
        "cell.initial_solid_fraction=0.1".into(),
    ]);
    assert!(with(&[format!("particles.dmax_ratio={}", dmax + 1e-9)]).is_err());
}

#[test]
fn height_is_a_lower_bound_above_the_platform_clearance() {
    refused(
        "cell.height_d=0.5",
        "cell.height_d",
        "0.5",
        "a height > 2 × particles.dmax_ratio = 2.26 (in d)",
    );
    refused("cell.height_d=2.26", "cell.height_d", "2.26", "> 2 ×");
    // Just above the clearance the cell builds, its lid at the packing's height.
    let (p, cell) = builds(&["cell.height_d=2.2600001".into()]);
    assert!(cell.lid_z() > p.cell.height_d * p.particles.d_m);
    // Above the packing's height, height_d is where the lid starts.
    let (p, cell) = builds(&["cell.height_d=40".into()]);
    assert_eq!(cell.lid_z(), p.cell.height_d * p.particles.d_m);
}

#[test]
fn particles_beyond_memory_are_refused_with_the_memory_they_take() {
    let err = with(&["cell.particles=1000000000".into()])
        .expect_err("a billion particles")
        .to_string();
    assert!(
        err.starts_with("invalid cell.particles = 1000000000: allowed a count in [163, ")
            && err.contains(" B a particle; 1000000000 particles would take ")
            && err.contains("GiB"),
        "{err}"
    );
    // The largest count allowed passes the validator (too large to build in a test).
    let hi: usize = err
        .split("a count in [163, ")
        .nth(1)
        .and_then(|s| s.split(']').next())
        .and_then(|s| s.parse().ok())
        .expect("the upper bound in the message");
    assert!(with(&[format!("cell.particles={hi}")]).is_ok());
    assert!(with(&[format!("cell.particles={}", hi + 1)]).is_err());
    // A cell whose platforms alone cannot fit is refused by its size.
    refused(
        "cell.ly_d=1e30",
        "cell.ly_d",
        "1e30",
        "a length whose platforms fit in memory",
    );
}

#[test]
fn folder_names_are_labels() {
    for (name, folder) in [
        ("seed-dense", "seed-dense"),
        ("../../x", "_.._x"),
        ("/tmp/abs", "_tmp_abs"),
        ("..", "run"),
        ("", "run"),
        (".hidden", "hidden"),
        ("a b/c\\d:é", "a_b_c_d__"),
    ] {
        assert_eq!(folder_name(name), folder, "{name:?}");
    }
}

fn files_under(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        if path.is_dir() {
            files_under(&path, out);
        } else {
            out.push(path);
        }
    }
}

#[test]
fn a_name_never_leaves_out() {
    let root = std::env::temp_dir().join(format!("bagnold-name-{}", std::process::id()));
    let cwd = root.join("a").join("b");
    std::fs::create_dir_all(&cwd).unwrap();
    let profile = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/seed-dense.toml");
    let abs = root.join("abs");
    for name in ["../../x", abs.to_str().unwrap()] {
        let o = Command::new(env!("CARGO_BIN_EXE_bagnold"))
            .arg("run")
            .arg(&profile)
            .args(["--set", &format!("name={name}")])
            .args(["--set", "measure.min_strain=0"])
            .args(["--set", "measure.max_strain=0.05"])
            .args(["--set", "measure.sample_every_strain=0.005"])
            .args(["--set", "output.progress=false"])
            .current_dir(&cwd)
            .output()
            .expect("run bagnold");
        // Stopped at max_strain before its rule is met: results written, exit 4.
        assert_eq!(
            o.status.code(),
            Some(4),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let summary = cwd.join("out").join(folder_name(name)).join("summary.json");
        assert!(summary.is_file(), "{name}: no {}", summary.display());
    }
    let mut files = Vec::new();
    files_under(&root, &mut files);
    assert!(!files.is_empty());
    for f in &files {
        assert!(
            f.starts_with(cwd.join("out")),
            "written outside out/: {}",
            f.display()
        );
    }
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn shipped_profiles_and_the_paper_cells_still_validate() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "toml") {
            bagnold::shear::profile::load(&path, &[])
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }
    // The paper's cell-size points (src/paper/plan.rs) and docs/commands.md's 2 500 cell.
    let e = dir.join("table2-e.toml");
    for sets in [
        &["cell.particles=641", "cell.lx_d=7.5", "cell.ly_d=7.5"][..],
        &[
            "cell.particles=552",
            "cell.lx_d=7.002285341229674",
            "cell.ly_d=7.002285341229674",
        ],
        &[
            "cell.lx_d=12",
            "cell.ly_d=12",
            "cell.height_d=15",
            "cell.particles=2500",
        ],
    ] {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        bagnold::shear::profile::load(&e, &sets).unwrap_or_else(|err| panic!("{sets:?}: {err}"));
    }
}

/// Inputs the property test (`tests/malformed_inputs.rs`) found the builder panicking,
/// aborting or stepping to NaN on are refused by the validator under their keys; the
/// bounds themselves still build.
#[test]
fn heights_packings_and_speeds_the_builder_cannot_use_are_refused() {
    refused("cell.height_d=1e20", "cell.height_d", "1e20", "(0, 10000]");
    refused(
        "cell.height_d=1e9",
        "cell.height_d",
        "1000000000",
        "(0, 10000]",
    );
    refused(
        "cell.initial_solid_fraction=1e-12",
        "cell.initial_solid_fraction",
        "1e-12",
        "[0.01, 0.38]",
    );
    refused(
        "drive.shear_velocity_m_per_s=5e-324",
        "drive.shear_velocity_m_per_s",
        "5e-324",
        ">= 1e-6",
    );
    refused(
        "time.impact_speed_m_per_s=1e-300",
        "time.impact_speed_m_per_s",
        "1e-300",
        ">= 1e-6",
    );
    // The validator's floor, 1e-6 m/s, lies below what the servo stands at 950 Pa (its drag
    // per step reaches 1 below 1.125e-3 m/s at the default 35 steps per contact, 8.4e-4 at
    // 50; tests/stability.rs): the builder refuses it by name, not with a panic; just above
    // the servo's limit the cell builds.
    let slow = with(&["drive.shear_velocity_m_per_s=1e-6".to_string()]).unwrap();
    let err = ShearCell::new(&slow.cell_spec()).unwrap_err().to_string();
    assert!(err.contains("drive.shear_velocity_m_per_s"), "{err}");
    let (_, cell) = builds(&["drive.shear_velocity_m_per_s=1.2e-3".to_string()]);
    assert!(cell.sim().config().dt.is_finite() && cell.sim().config().dt > 0.0);
}
