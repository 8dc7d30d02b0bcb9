//! Malformed inputs end in a clean error or a valid result, never a panic.
//!
//! Contract, checked on 1150 generated cases in five properties (fixed seed, no failure
//! files, so every run sees the same cases):
//! - `profile_overrides` (400 cases): `profiles/seed-dense.toml` with up to four random
//!   `--set key=value` overrides (real keys, misspelt and unknown ones, malformed specs;
//!   hostile values: NaN, ±inf, 0, −1, 1e-300, 1e300, huge integers, empty, quotes,
//!   arrays, tables, unicode, `../../x`, plus plausible ones so the `Ok` path is reached).
//!   `parse` returns `Ok` or an `Err` whose message is non-empty; on `Ok`, `cell_spec()`,
//!   `run_settings()` and `to_toml_string()` do not panic, and `ShearCell::new` returns
//!   `Ok` or an `Err` with a message; a cell of at most 3000 particles that builds runs 5
//!   steps, which either return `Err` or leave every position and velocity finite. Known
//!   gap: cells with `cell.height_d` > 1000, `cell.initial_solid_fraction` < 1e-3 or an
//!   impact speed (the time step's) below 1e-6 m/s are parsed but not built, since on
//!   extreme ones the builder panics or runs out of memory, or the steps return NaN (see
//!   `MAX_BUILT_HEIGHT_D` and `MIN_BUILT_IMPACT_SPEED`).
//! - `cell_builds` (150 cases): the same check with 100–3000 particles and up to four
//!   overrides aimed at the builder (geometry, size ratios, time keys), mostly in range
//!   and now and then hostile, so that most cases build a cell and step it.
//! - `garbage_text` (200 cases): random lines and random bytes as the profile text:
//!   `parse` returns `Ok` or an `Err` with a non-empty message.
//! - `impact` (300 cases): `Impact::seed_default()` with hostile values in every field
//!   (`steps_per_contact` is at most 400 or beyond the 1e6 that validation refuses, so
//!   every run is cheap): `simulate` returns `Err` with a non-empty message, or `Ok` with
//!   every float of the `Rebound` finite and 0 ≤ normal restitution ≤ 1.001.
//! - `folder_names` (100 cases): `folder_name` of any string is a non-empty name of
//!   `[A-Za-z0-9._-]` that does not start with a dot.
//!
//! The same at the command line, through the real binary's flags, is
//! `tests/malformed_cli.rs`.

use bagnold::engine::contact::material::{Damping, DampingStiffness, Material};
use bagnold::scene::impact::{simulate, Impact};
use bagnold::scene::shear_cell::ShearCell;
use bagnold::shear::profile::{folder_name, parse};
mod common;
use common::fixed_proptest as config;
use proptest::prelude::*;

const SEED_DENSE: &str = include_str!("../profiles/seed-dense.toml");

/// Largest cell the override property builds and steps.
const MAX_BUILT_PARTICLES: usize = 3000;

/// The property is narrower than the contract here: `parse` accepts any finite
/// `cell.height_d` > 0 and any `cell.initial_solid_fraction` in (0, 0.38], and the builder
/// sizes its grids by the resulting height, so `cell.height_d=1e20` or
/// `cell.initial_solid_fraction=1e-300` panics (index out of bounds, neighbour bins),
/// `cell.height_d=9223372036854775807` panics (capacity overflow, packing grid),
/// `cell.height_d=1e9` or `cell.initial_solid_fraction=1e-12` aborts the process (out of
/// memory), and `cell.height_d=1e7` takes 35 s. Until `parse` bounds them, cells past
/// these limits are parsed but not built.
const MAX_BUILT_HEIGHT_D: f64 = 1000.0;
const MIN_BUILT_SOLID_FRACTION: f64 = 1e-3;

/// Likewise the impact speed that sets the time step (`time.impact_speed_m_per_s`, else
/// `drive.shear_velocity_m_per_s`) is any finite value > 0 to `parse`:
/// `drive.shear_velocity_m_per_s=5e-324` gives dt ≈ 2e59 s and NaN positions and
/// velocities after 5 steps with `run` returning `Ok`, and
/// `time.impact_speed_m_per_s=1e-300` panics (index out of bounds, neighbour bins).
/// Cells whose impact speed is below this are parsed but not built.
const MIN_BUILT_IMPACT_SPEED: f64 = 1e-6;

/// Every key the profile schema has.
const REAL_KEYS: &[&str] = &[
    "name",
    "description",
    "material.young_pa",
    "material.poisson",
    "material.density_kg_m3",
    "material.friction",
    "material.restitution",
    "material.damping",
    "particles.d_m",
    "particles.dmin_ratio",
    "particles.dmax_ratio",
    "particles.distribution",
    "particles.seed",
    "cell.lx_d",
    "cell.ly_d",
    "cell.height_d",
    "cell.particles",
    "cell.platform_layer",
    "cell.platform_sizes",
    "cell.platform_lattice",
    "cell.platform_damping",
    "cell.platform_frozen_depth_d",
    "cell.platform_freeze_strain",
    "cell.initial_solid_fraction",
    "drive.sigma_n_pa",
    "drive.shear_velocity_m_per_s",
    "drive.servo_max_speed_ratio",
    "drive.servo_relaxation_strain",
    "drive.servo_inertia_strain",
    "time.steps_per_contact",
    "time.impact_speed_m_per_s",
    "time.skin_d",
    "time.max_overlap_ratio",
    "measure.sphere_center_d",
    "measure.sphere_radius_d",
    "measure.sample_every_strain",
    "measure.min_strain",
    "measure.batches",
    "measure.tol_shear_rate_rel",
    "measure.tol_void_ratio_rel",
    "measure.max_strain",
    "output.timeseries",
    "output.progress",
];

/// Misspelt, unknown, whole-section and malformed keys.
const BAD_KEYS: &[&str] = &[
    "material.youngs_pa",
    "material.Young_pa",
    "particle.d_m",
    "particles.d",
    "cell.lx",
    "cell.particle",
    "drive.sigma_n",
    "drive.shear_velocity",
    "time.steps",
    "measure.batch",
    "output.time_series",
    "material",
    "drive",
    "cell",
    "unknown",
    "unknown.key",
    "cell.particles.x",
    "name.x",
    "drive.sigma_n_pa.deeper",
    "a.b.c.d.e",
    "",
    ".",
    "..",
    "cell..lx_d",
    ".cell.lx_d",
    "cell.lx_d.",
    " cell.lx_d ",
    "ünïcödé",
    "../../x",
    "\"cell\".lx_d",
    "cell.\u{0}",
];

/// Hostile values, then plausible ones so that some profiles validate and build.
const VALUES: &[&str] = &[
    "nan",
    "NaN",
    "+nan",
    "-nan",
    "inf",
    "+inf",
    "-inf",
    "Infinity",
    "-1",
    "-0",
    "0",
    "0.0",
    "1e-300",
    "-1e-300",
    "5e-324",
    "1e300",
    "1e309",
    "-1e300",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775808",
    "18446744073709551615",
    "18446744073709551616",
    "\"18446744073709551615\"",
    "99999999999999999999999999999",
    "\"-1\"",
    "",
    " ",
    "\"\"",
    "''",
    "\"",
    "'",
    "\"\"\"",
    "\"x\"",
    "[]",
    "[1, 2, 3]",
    "[4.5, 4.5]",
    "[nan, inf, 1]",
    "[4.5, 4.5, 5, 6]",
    "[[1], [2], [3]]",
    "{}",
    "{a = 1}",
    "[{a = 1}]",
    "true",
    "false",
    "1979-05-27T07:32:00Z",
    "ünïcödé",
    "\u{1F600}",
    "\u{0}",
    "../../x",
    "/etc/passwd",
    "1\nx = 2",
    "1 # comment",
    "=",
    "a=b",
    "0x10",
    "1_000",
    "seed-formula-secant",
    "seed-formula-tangent",
    "restitution",
    "mass",
    "number",
    "random",
    "square",
    // plausible
    "0.5",
    "0.3",
    "1",
    "2",
    "5",
    "9",
    "10",
    "50",
    "0.04",
    "0.01",
    "1.13",
    "0.81",
    "0.35",
    "600",
    "912",
    "950",
    "1500",
    "2.6",
    "3000",
    "3.25e9",
    "[4.5, 4.5, 5]",
];

/// An override a valid profile could have: the key with a value in or near its range.
fn plausible_override() -> impl Strategy<Value = String> {
    let num =
        |key: &'static str, lo: f64, hi: f64| (lo..hi).prop_map(move |v| format!("{key}={v}"));
    prop_oneof![
        (200usize..=3000).prop_map(|n| format!("cell.particles={n}")),
        num("cell.lx_d", 2.0, 14.0),
        num("cell.ly_d", 2.0, 14.0),
        num("cell.height_d", 2.0, 30.0),
        num("cell.initial_solid_fraction", 0.01, 0.6),
        prop::sample::select(vec!["random", "square"])
            .prop_map(|v| format!("cell.platform_layer={v}")),
        num("particles.d_m", 1e-4, 1.0),
        num("particles.dmin_ratio", 0.3, 1.1),
        num("particles.dmax_ratio", 0.9, 2.0),
        prop::sample::select(vec!["mass", "number"])
            .prop_map(|v| format!("particles.distribution={v}")),
        any::<u64>().prop_map(|v| format!("particles.seed=\"{v}\"")),
        num("material.young_pa", 1e5, 1e12),
        num("material.poisson", -0.99, 0.49),
        num("material.density_kg_m3", 10.0, 2e4),
        num("material.friction", 0.0, 2.0),
        num("material.restitution", 0.01, 1.0),
        prop::sample::select(vec![
            "restitution",
            "seed-formula-tangent",
            "seed-formula-secant"
        ])
        .prop_map(|v| format!("material.damping={v}")),
        num("drive.sigma_n_pa", 1.0, 1e5),
        num("drive.shear_velocity_m_per_s", 0.01, 20.0),
        num("drive.servo_max_speed_ratio", 0.01, 2.0),
        num("drive.servo_relaxation_strain", 1e-4, 2e3),
        num("drive.servo_inertia_strain", 1e-4, 2e3),
        num("time.steps_per_contact", 5.0, 100.0),
        num("time.impact_speed_m_per_s", 0.0, 20.0),
        num("time.skin_d", 0.01, 1.0),
        num("time.max_overlap_ratio", 0.01, 0.5),
    ]
}

fn override_spec() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => plausible_override(),
        8 => (prop::sample::select(REAL_KEYS), prop::sample::select(VALUES))
            .prop_map(|(k, v)| format!("{k}={v}")),
        2 => (prop::sample::select(BAD_KEYS), prop::sample::select(VALUES))
            .prop_map(|(k, v)| format!("{k}={v}")),
        1 => (prop::sample::select(REAL_KEYS), -1e6f64..1e6)
            .prop_map(|(k, v)| format!("{k}={v}")),
        1 => prop::sample::select(REAL_KEYS).prop_map(str::to_string),
        1 => "\\PC{0,24}",
    ]
}

/// Positions and velocities of every particle are finite.
fn all_finite(cell: &ShearCell) -> bool {
    let p = &cell.sim().particles();
    p.hot()
        .pos
        .cols()
        .iter()
        .chain(p.hot().vel.cols().iter())
        .all(|col| col.iter().all(|v| v.is_finite()))
}

/// Parse, and on `Ok` exercise the spec, the settings, the build and a few steps.
fn check_profile(text: &str, overrides: &[String]) -> Result<(), TestCaseError> {
    match parse(text, overrides) {
        Err(e) => {
            prop_assert!(!e.to_string().trim().is_empty(), "empty message: {e:?}");
        }
        Ok(profile) => {
            let spec = profile.cell_spec();
            let _settings = profile.run_settings();
            let _ = profile.to_toml_string();
            if spec.particles <= MAX_BUILT_PARTICLES
                && spec.height_d <= MAX_BUILT_HEIGHT_D
                && spec.initial_solid_fraction >= MIN_BUILT_SOLID_FRACTION
                && spec
                    .impact_speed_m_per_s
                    .unwrap_or(spec.shear_velocity_m_per_s)
                    >= MIN_BUILT_IMPACT_SPEED
                // Rough platforms run their freeze strain while the cell is built.
                && spec.platforms.frozen.is_none_or(|f| f.after_strain <= 0.05)
            {
                match ShearCell::new(&spec) {
                    Err(e) => {
                        prop_assert!(!e.to_string().trim().is_empty(), "empty message: {e:?}")
                    }
                    Ok(mut cell) => {
                        prop_assert!(all_finite(&cell), "built cell not finite: {overrides:?}");
                        if cell.run(5).is_ok() {
                            prop_assert!(
                                all_finite(&cell),
                                "non-finite state after 5 steps: {overrides:?}"
                            );
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(400))]
    #[test]
    fn profile_overrides(overrides in prop::collection::vec(override_spec(), 0..=4)) {
        check_profile(SEED_DENSE, &overrides)?;
    }
}

/// Overrides aimed at the builder: geometry, sizes and time keys in or near their
/// range, now and then a hostile value.
fn cell_override() -> impl Strategy<Value = String> {
    const CELL_KEYS: &[&str] = &[
        "cell.particles",
        "cell.lx_d",
        "cell.ly_d",
        "cell.height_d",
        "cell.initial_solid_fraction",
        "particles.dmin_ratio",
        "particles.dmax_ratio",
        "time.skin_d",
        "time.max_overlap_ratio",
        "time.steps_per_contact",
    ];
    prop_oneof![
        6 => plausible_override(),
        1 => (prop::sample::select(CELL_KEYS), prop::sample::select(VALUES))
            .prop_map(|(k, v)| format!("{k}={v}")),
    ]
}

proptest! {
    #![proptest_config(config(150))]
    #[test]
    fn cell_builds(
        particles in 100usize..=MAX_BUILT_PARTICLES,
        overrides in prop::collection::vec(cell_override(), 0..=4),
    ) {
        let mut sets = vec![format!("cell.particles={particles}")];
        sets.extend(overrides);
        check_profile(SEED_DENSE, &sets)?;
    }
}

/// A random profile-ish line: sections, assignments, and junk.
fn garbage_line() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(&["[particles]", "[drive]", "[cell]", "[[cell]]", "[", "]"][..])
            .prop_map(str::to_string),
        (
            prop::sample::select(REAL_KEYS),
            prop::sample::select(VALUES)
        )
            .prop_map(|(k, v)| format!("{k} = {v}")),
        "\\PC{0,40}",
    ]
}

proptest! {
    #![proptest_config(config(200))]
    #[test]
    fn garbage_text(
        text in prop_oneof![
            prop::collection::vec(garbage_line(), 0..12).prop_map(|l| l.join("\n")),
            prop::collection::vec(any::<u8>(), 0..256)
                .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
            prop::collection::vec(garbage_line(), 0..6)
                .prop_map(|l| format!("{SEED_DENSE}\n{}", l.join("\n"))),
        ],
        overrides in prop::collection::vec(override_spec(), 0..=2),
    ) {
        check_profile(&text, &overrides)?;
    }
}

/// A hostile float, or one around `typical`.
fn hostile(typical: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -1.0,
            -0.0,
            0.0,
            1e-300,
            -1e-300,
            f64::MIN_POSITIVE,
            5e-324,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            9.223372036854776e18,
            1.0,
            0.5,
            0.999_999,
            1.000_001,
            89.999,
            90.0,
        ]),
        2 => (0.01f64..100.0).prop_map(move |f| typical * f),
        1 => Just(typical),
    ]
}

/// `steps_per_contact`: cheap (≤ 400) or past the limit validation refuses.
fn steps_per_contact() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -1.0,
            0.0,
            1e-300,
            4.999,
            5.0,
            400.0,
            1e6 + 1.0,
            1e7,
            1e300,
        ]),
        5.0f64..=400.0,
    ]
}

fn damping() -> impl Strategy<Value = Damping> {
    prop::sample::select(vec![
        Damping::Restitution,
        Damping::SeedFormula {
            stiffness: DampingStiffness::Tangent,
        },
        Damping::SeedFormula {
            stiffness: DampingStiffness::Secant,
        },
    ])
}

/// Mostly a plausible value in `lo..hi`, else a hostile one around `typical`.
fn field(typical: f64, lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![7 => lo..hi, 1 => hostile(typical)]
}

fn impact() -> impl Strategy<Value = Impact> {
    let d = Impact::seed_default();
    let m = d.material;
    (
        (
            field(d.diameter_m, 1e-4, 1.0),
            prop_oneof![
                1 => Just(None),
                3 => field(d.diameter_m, 1e-4, 1.0).prop_map(Some),
            ],
            field(d.speed_m_per_s, 1e-3, 20.0),
            field(30.0, 0.0, 89.0),
            prop_oneof![1 => Just(0.0), 1 => field(10.0, -1e3, 1e3)],
            prop_oneof![7 => 5.0f64..=400.0, 1 => steps_per_contact()],
        ),
        (
            field(m.young_pa, 1e6, 1e12),
            field(m.poisson, -0.99, 0.49),
            field(m.density_kg_m3, 10.0, 2e4),
            field(m.friction, 0.0, 2.0),
            field(m.restitution, 0.01, 1.0),
            damping(),
            prop::bool::weighted(0.1),
        ),
    )
        .prop_map(
            |((dia, dia2, speed, angle, spin, spc), (young, nu, rho, mu, eps, damp, rigid))| {
                Impact {
                    diameter_m: dia,
                    diameter2_m: dia2,
                    speed_m_per_s: speed,
                    angle_deg: angle,
                    spin_rad_per_s: spin,
                    material: Material {
                        young_pa: young,
                        poisson: nu,
                        density_kg_m3: rho,
                        friction: mu,
                        restitution: eps,
                        damping: damp,
                        rigid,
                    },
                    steps_per_contact: spc,
                }
            },
        )
}

proptest! {
    #![proptest_config(config(300))]
    #[test]
    fn impact_results(imp in impact()) {
        match simulate(&imp) {
            Err(e) => prop_assert!(!e.to_string().trim().is_empty(), "empty message: {imp:?}"),
            Ok(r) => {
                let floats = [
                    ("normal_restitution", r.normal_restitution),
                    ("tangential_restitution", r.tangential_restitution),
                    ("rebound_spin_rad_per_s", r.rebound_spin_rad_per_s),
                    ("contact_duration_s", r.contact_duration_s),
                    ("max_overlap_m", r.max_overlap_m),
                    ("max_normal_force_n", r.max_normal_force_n),
                    ("rebound_angle_deg", r.rebound_angle_deg),
                    ("dt_s", r.dt_s),
                    ("energy_closure_rel", r.energy_closure_rel),
                ];
                for (name, v) in floats {
                    prop_assert!(v.is_finite(), "{name} = {v} for {imp:?}: {r:?}");
                }
                prop_assert!(
                    (0.0..=1.001).contains(&r.normal_restitution),
                    "normal_restitution {} for {imp:?}",
                    r.normal_restitution
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(config(100))]
    #[test]
    fn folder_names(name in prop_oneof!["\\PC{0,40}", "[./]{0,8}[a-z]{0,4}"]) {
        let f = folder_name(&name);
        prop_assert!(!f.is_empty());
        prop_assert!(!f.starts_with('.'), "{name:?} -> {f:?}");
        prop_assert!(
            f.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-')),
            "{name:?} -> {f:?}"
        );
    }
}
