use super::checks::show;
use super::suggest;
use super::*;
use toml::Table;

const MINIMAL: &str = "[particles]\nd_m = 0.04\n\
                       [drive]\nsigma_n_pa = 950.0\nshear_velocity_m_per_s = 4.0\n";

/// Every key at a value other than its default (but `model.gravity` and
/// `model.platforms`, which allow only theirs in this scene).
const FULL: &str = r#"
name = "table2-a"
description = "4 cm beads at 950 Pa"
material = { young_pa = 3e9, poisson = 0.3, density_kg_m3 = 1000.0, friction = 0.5, restitution = 0.8, damping = "seed-formula-secant" }
particles = { d_m = 0.04, dmin_ratio = 0.8, dmax_ratio = 1.2, distribution = "mass", seed = 7 }
cell = { lx_d = 8.0, ly_d = 8.0, height_d = 9.0, particles = 641, platform_layer = "random", initial_solid_fraction = 0.25, platform_sizes = "mono", platform_lattice = [9, 9], platform_damping = false, platform_frozen_depth_d = 1.5, platform_freeze_strain = 1.0 }
drive = { sigma_n_pa = 25000.0, shear_velocity_m_per_s = 2.0, servo_max_speed_ratio = 0.2, servo_relaxation_strain = 2.0, servo_inertia_strain = 1.0 }
time = { steps_per_contact = 40.0, impact_speed_m_per_s = 2.0, skin_d = 0.2, max_overlap_ratio = 0.05 }
measure = { sphere_center_d = [4.0, 4.0, 4.5], sphere_radius_d = 3.4, sample_every_strain = 0.05, min_strain = 2.0, batches = 8, tol_shear_rate_rel = 0.02, tol_void_ratio_rel = 0.01, max_strain = 30.0 }
output = { timeseries = false, progress = false, snapshots_every_strain = 0.5, snapshots_every_steps = 20000 }
checkpoint = { every_steps = 100000, every_minutes = 0.0 }
model = { rotation = false, friction = false, damping = false, gravity = false, platforms = "particles", kinetic_stress = false, ledger = false, local_damping = 0.5 }
"#;

fn with(overrides: &[&str]) -> Result<Profile, ProfileError> {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    parse(MINIMAL, &o)
}

fn message(r: Result<Profile, ProfileError>) -> String {
    r.expect_err("an error").to_string()
}

#[test]
fn defaults_are_the_paper_values() {
    let p = with(&[]).expect("minimal profile parses");
    assert_eq!(p, Profile::seed(0.04, 950.0, 4.0));
    let m = &p.material;
    assert_eq!(
        (m.young_pa, m.poisson, m.density_kg_m3),
        (3.25e9, 0.34, 1095.0)
    );
    assert_eq!((m.friction, m.restitution), (0.6, 0.75));
    assert_eq!(
        (p.particles.dmin_ratio, p.particles.dmax_ratio),
        (0.81, 1.13)
    );
    assert_eq!(
        (p.cell.lx_d, p.cell.height_d, p.cell.particles),
        (9.0, 10.0, 912)
    );
    assert_eq!(
        (p.drive.servo_max_speed_ratio, p.measure.batches),
        (0.2, 10)
    );
    assert_eq!(p.measure.sphere_center_d, None);
    assert_eq!(p.time.explicit_impact_speed_m_per_s(), None);
}

#[test]
fn full_profile_round_trips_through_toml_and_json() {
    let p = parse(FULL, &[]).expect("full profile parses");
    assert_ne!(p.material, MaterialSpec::default());
    assert_eq!(p.material.damping, DampingMode::SeedFormulaSecant);
    assert_eq!(p.particles.distribution, SizeDistribution::Mass);
    assert_eq!(p.cell.platform_layer, PlatformLayer::Random);
    assert_eq!(p.time.explicit_impact_speed_m_per_s(), Some(2.0));
    assert_eq!(parse(&p.to_toml_string(), &[]).as_ref(), Ok(&p));
    let minimal = Profile::seed(0.04, 950.0, 4.0);
    assert_eq!(parse(&minimal.to_toml_string(), &[]), Ok(minimal));
    let json = serde_json::to_string(&p).expect("profile serialises to JSON");
    assert_eq!(serde_json::from_str::<Profile>(&json).ok(), Some(p));
}

/// The keys an error lists as allowed are serde's, hence exactly the structs' fields: every
/// key of a profile with all of them set, section by section and at the top level.
#[test]
fn allowed_keys_are_the_structs_fields() {
    let p = parse(FULL, &[]).expect("full profile parses");
    let table = Table::try_from(&p).expect("profile serialises");
    let sorted = |mut keys: Vec<String>| {
        keys.sort_unstable();
        keys
    };
    let allowed = |set: &str| match with(&[set]) {
        Err(ProfileError::UnknownKey { allowed, .. } | ProfileError::NotATable { allowed, .. }) => {
            sorted(allowed)
        }
        other => panic!("{set}: {other:?}"),
    };
    assert_eq!(allowed("nosuch=1"), sorted(table.keys().cloned().collect()));
    let mut sections = 0;
    for (name, value) in &table {
        if let Some(t) = value.as_table() {
            let keys = sorted(t.keys().map(|k| format!("{name}.{k}")).collect());
            assert_eq!(allowed(&format!("{name}.nosuch=1")), keys, "{name}");
            assert_eq!(allowed(&format!("{name}=1")), keys, "{name}");
            sections += 1;
        }
    }
    assert_eq!((sections, table.len()), (9, 11));
}

#[test]
fn unknown_keys_are_named_with_the_allowed_ones() {
    let msg = message(parse(&format!("{MINIMAL}sigma = 1\n"), &[]));
    assert!(msg.contains("`drive.sigma`"), "{msg}");
    assert!(
        msg.contains("drive.sigma_n_pa, drive.shear_velocity_m_per_s"),
        "{msg}"
    );
    let msg = message(with(&["drive.sigmaa=3"]));
    assert!(
        msg.contains("`drive.sigmaa` in override `drive.sigmaa=3`"),
        "{msg}"
    );
    assert!(msg.contains("drive.servo_max_speed_ratio"), "{msg}");
    let msg = message(parse(&format!("{MINIMAL}[drivee]\nx = 1\n"), &[]));
    assert!(
        msg.contains("`drivee`")
            && msg.contains(
                "allowed: name, description, material, particles, cell, drive, time, measure, output, checkpoint, model"
            ),
        "{msg}"
    );
    for bad in ["drivee.x=1", "drive.sigma_n_pa.x=1", "nam=x", "drive=1"] {
        let key = bad.split('=').next().unwrap_or_default();
        assert!(message(with(&[bad])).contains(&format!("`{key}`")), "{bad}");
    }
    assert!(message(with(&["sigma_n_pa"])).contains("key.path=value"));
    let msg = message(parse(&format!("material = 3\n{MINIMAL}"), &[]));
    assert!(msg.contains("`material` must be a table"), "{msg}");
}

#[test]
fn missing_required_keys_are_named() {
    let only_drive = "[drive]\nsigma_n_pa = 1.0\nshear_velocity_m_per_s = 1.0";
    assert!(message(parse(only_drive, &[])).contains("`particles.d_m`"));
    let no_drive = "[particles]\nd_m = 0.04";
    assert!(message(parse(no_drive, &[])).contains("`drive.sigma_n_pa`"));
    let msg = message(parse(&format!("{no_drive}\n[drive]\nsigma_n_pa = 1"), &[]));
    assert!(msg.contains("`drive.shear_velocity_m_per_s`"), "{msg}");
    let set = [
        "drive.sigma_n_pa=950".into(),
        "drive.shear_velocity_m_per_s=4".into(),
    ];
    assert_eq!(parse(no_drive, &set), Ok(Profile::seed(0.04, 950.0, 4.0)));
}

#[test]
fn overrides_take_toml_values_and_bare_strings() {
    let p = with(&[
        "drive.sigma_n_pa=25000",
        "particles.d_m=0.01",
        "measure.sphere_center_d=[4.5,4.5,5]",
        "measure.sphere_radius_d = 3",
        "name=\"x\"",
        "description=plain words",
        "material.damping=seed-formula-tangent",
        "cell.particles=641",
        "output.progress=false",
        "time.skin_d=2e-1",
    ])
    .expect("overrides apply");
    assert_eq!((p.drive.sigma_n_pa, p.particles.d_m), (25000.0, 0.01));
    assert_eq!(p.measure.sphere_center_d, Some([4.5, 4.5, 5.0]));
    assert_eq!(p.measure.sphere_radius_d, Some(3.0));
    assert_eq!(p.name.as_deref(), Some("x"));
    assert_eq!(p.description.as_deref(), Some("plain words"));
    assert_eq!(p.material.damping, DampingMode::SeedFormulaTangent);
    assert_eq!(
        (p.cell.particles, p.output.progress, p.time.skin_d),
        (641, false, 0.2)
    );
    // Integer literals for floats in the file too; a later override wins (the documented
    // rule of `parse`, tested in `a_later_override_of_the_same_key_wins`).
    let ints = "[particles]\nd_m = 1\n[drive]\nsigma_n_pa = 950\nshear_velocity_m_per_s = 4";
    let p = parse(
        ints,
        &["drive.sigma_n_pa=1".into(), "drive.sigma_n_pa=2".into()],
    );
    let p = p.expect("integer floats parse");
    assert_eq!((p.particles.d_m, p.drive.sigma_n_pa), (1.0, 2.0));
}

#[test]
fn errors_carry_key_value_and_allowed_as_fields() {
    let strings = |names: &[&str]| names.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(
        with(&["drive.nosuch=1"]),
        Err(ProfileError::UnknownKey {
            key: "drive.nosuch".into(),
            allowed: strings(&[
                "drive.sigma_n_pa",
                "drive.shear_velocity_m_per_s",
                "drive.servo_max_speed_ratio",
                "drive.servo_relaxation_strain",
                "drive.servo_inertia_strain"
            ]),
            suggestion: None,
            set_by: Some("drive.nosuch=1".into()),
        })
    );
    assert_eq!(
        parse("[particles]\nd_m = 0.04", &[]),
        Err(ProfileError::MissingKey {
            key: "drive.sigma_n_pa".into()
        })
    );
    let high = MINIMAL.replace("950.0", "\"high\"");
    let err = parse(&high, &[]).expect_err("a string for a float");
    assert_eq!(
        err,
        ProfileError::WrongValue {
            key: "drive.sigma_n_pa".into(),
            found: "invalid type: string \"high\"".into(),
            expected: "f64".into(),
            set_by: None,
        }
    );
    assert_eq!(
        err.to_string(),
        "profile error: drive.sigma_n_pa: invalid type: string \"high\", expected f64"
    );
    // An override replaces the file's value, wrong or not.
    let fixed = parse(&high, &["drive.sigma_n_pa=950".into()]);
    assert_eq!(fixed, Ok(Profile::seed(0.04, 950.0, 4.0)));
    assert_eq!(
        message(with(&["measure.sphere_center_d=[1, \"a\", 3]"])),
        "profile error: measure.sphere_center_d[1]: invalid type: string \"a\", expected f64 \
         (in override `measure.sphere_center_d=[1, \"a\", 3]`)"
    );
    assert_eq!(
        with(&["material.damping=viscous"]),
        Err(ProfileError::UnknownValue {
            key: "material.damping".into(),
            value: "viscous".into(),
            allowed: strings(&["restitution", "seed-formula-tangent", "seed-formula-secant"]),
            set_by: Some("material.damping=viscous".into()),
        })
    );
}

#[test]
fn overrides_that_cannot_be_applied_are_refused() {
    for (set, problem) in [
        ("sigma_n_pa", "has no `=`"),
        ("drive..sigma_n_pa=1", "has an empty key"),
        ("=1", "has an empty key"),
        (
            "drive={ sigma_n_pa = 1 }",
            "sets a whole table, not one value",
        ),
    ] {
        let err = with(&[set]).expect_err(set);
        assert_eq!(
            err,
            ProfileError::BadOverride {
                spec: set.into(),
                problem: problem.into()
            }
        );
    }
    let three = format!("material = 3\n{MINIMAL}");
    let err = parse(&three, &["material.friction=0.5".into()]).expect_err("not a table");
    assert_eq!(
        err.to_string(),
        "profile error: cannot set `material.friction` in override `material.friction=0.5`: \
         `material` holds integer `3`, not a table"
    );
}

#[test]
fn wrong_types_name_the_key() {
    for bad in [
        "drive.sigma_n_pa=abc",
        "cell.particles=912.5",
        "material.damping=viscous",
        "measure.sphere_center_d=[1, 2]",
        "particles.seed=-1",
        "checkpoint.every_steps=-5",
        "checkpoint.every_steps=2.5",
    ] {
        let key = bad.split('=').next().unwrap_or_default();
        let msg = message(with(&[bad]));
        assert!(
            msg.starts_with(&format!("profile error: {key}: ")),
            "{bad}: {msg}"
        );
    }
    assert!(message(parse("[drive\nsigma_n_pa = 1", &[])).contains("line 1"));
}

#[test]
fn each_range_check_names_key_and_value() {
    // (override, key reported, value shown); cross-field checks report the partner key.
    #[rustfmt::skip]
    let cases = [
        ("material.young_pa=0", "material.young_pa", "0"),
        ("material.young_pa=inf", "material.young_pa", "inf"),
        ("material.poisson=0.5", "material.poisson", "0.5"),
        ("material.poisson=-1", "material.poisson", "-1"),
        ("material.density_kg_m3=-3", "material.density_kg_m3", "-3"),
        ("material.friction=-0.1", "material.friction", "-0.1"),
        ("material.restitution=0", "material.restitution", "0"),
        ("material.restitution=1.01", "material.restitution", "1.01"),
        ("particles.d_m=nan", "particles.d_m", "NaN"),
        ("particles.d_m=-1e-12", "particles.d_m", "-1e-12"),
        ("particles.d_m=5e-324", "particles.d_m", "5e-324"),
        ("particles.d_m=1e-10", "particles.d_m", "1e-10"),
        ("particles.d_m=1e300", "particles.d_m", "1e300"),
        ("particles.dmin_ratio=0", "particles.dmin_ratio", "0"),
        ("particles.dmin_ratio=1.2", "particles.dmin_ratio", "1.2"),
        ("particles.dmax_ratio=-1", "particles.dmax_ratio", "-1"),
        ("particles.dmax_ratio=0.5", "particles.dmin_ratio", "0.81"),
        ("cell.lx_d=0", "cell.lx_d", "0"),
        ("cell.ly_d=-9", "cell.ly_d", "-9"),
        ("cell.height_d=0", "cell.height_d", "0"),
        ("cell.particles=49", "cell.particles", "49"),
        ("model.local_damping=1", "model.local_damping", "1"),
        ("model.local_damping=-0.1", "model.local_damping", "-0.1"),
        ("cell.platform_frozen_depth_d=0", "cell.platform_frozen_depth_d", "0"),
        ("cell.platform_frozen_depth_d=3.5", "cell.platform_frozen_depth_d", "3.5"),
        ("cell.platform_frozen_depth_d=nan", "cell.platform_frozen_depth_d", "NaN"),
        // A freeze strain without a depth would do nothing.
        ("cell.platform_freeze_strain=1", "cell.platform_freeze_strain", "1"),
        // With a depth, the default freeze strain (20) comes after the default window's
        // start (measure.min_strain 3): the window would average two cells.
        ("cell.platform_frozen_depth_d=1", "cell.platform_freeze_strain", "20"),
        ("cell.particles=162", "cell.particles", "162"),
        ("cell.lx_d=1.5", "cell.lx_d", "1.5"),
        ("cell.lx_d=2.5", "particles.dmax_ratio", "1.13"),
        ("cell.ly_d=0.5", "cell.ly_d", "0.5"),
        ("particles.dmax_ratio=4.5", "particles.dmax_ratio", "4.5"),
        ("cell.height_d=2.26", "cell.height_d", "2.26"),
        ("cell.initial_solid_fraction=0.39", "cell.initial_solid_fraction", "0.39"),
        ("cell.initial_solid_fraction=0", "cell.initial_solid_fraction", "0"),
        ("drive.sigma_n_pa=-5", "drive.sigma_n_pa", "-5"),
        ("drive.shear_velocity_m_per_s=0", "drive.shear_velocity_m_per_s", "0"),
        // Above 0.252 √(E*/ρ) = 326.8 m/s for polystyrene (checks.rs).
        ("drive.shear_velocity_m_per_s=9.2e18", "drive.shear_velocity_m_per_s", "9.2e18"),
        ("drive.shear_velocity_m_per_s=327", "drive.shear_velocity_m_per_s", "327"),
        ("time.impact_speed_m_per_s=327", "time.impact_speed_m_per_s", "327"),
        ("drive.servo_max_speed_ratio=1.5", "drive.servo_max_speed_ratio", "1.5"),
        ("drive.servo_max_speed_ratio=0", "drive.servo_max_speed_ratio", "0"),
        ("drive.servo_relaxation_strain=0", "drive.servo_relaxation_strain", "0"),
        ("drive.servo_relaxation_strain=nan", "drive.servo_relaxation_strain", "NaN"),
        ("drive.servo_relaxation_strain=2e3", "drive.servo_relaxation_strain", "2000"),
        ("drive.servo_inertia_strain=0", "drive.servo_inertia_strain", "0"),
        ("drive.servo_inertia_strain=-1", "drive.servo_inertia_strain", "-1"),
        ("drive.servo_inertia_strain=2e3", "drive.servo_inertia_strain", "2000"),
        ("time.steps_per_contact=4.9", "time.steps_per_contact", "4.9"),
        ("time.impact_speed_m_per_s=-1", "time.impact_speed_m_per_s", "-1"),
        ("time.skin_d=0", "time.skin_d", "0"),
        ("time.max_overlap_ratio=0.6", "time.max_overlap_ratio", "0.6"),
        ("measure.sphere_center_d=[4.5, 4.5, 11]", "measure.sphere_center_d", "[4.5, 4.5, 11]"),
        ("measure.sphere_center_d=[-1, 4.5, 5]", "measure.sphere_center_d", "[-1, 4.5, 5]"),
        ("measure.sphere_radius_d=0", "measure.sphere_radius_d", "0"),
        ("measure.sphere_radius_d=4.6", "measure.sphere_radius_d", "4.6"),
        ("measure.sphere_radius_d=3.94", "measure.sphere_radius_d", "3.94"),
        ("measure.sample_every_strain=0", "measure.sample_every_strain", "0"),
        ("measure.sample_every_strain=4", "measure.sample_every_strain", "4"),
        ("measure.min_strain=-1", "measure.min_strain", "-1"),
        ("measure.min_strain=40", "measure.max_strain", "40"),
        ("measure.batches=3", "measure.batches", "3"),
        ("measure.tol_shear_rate_rel=0", "measure.tol_shear_rate_rel", "0"),
        ("measure.tol_void_ratio_rel=-0.1", "measure.tol_void_ratio_rel", "-0.1"),
        ("measure.max_strain=2", "measure.max_strain", "2"),
        ("checkpoint.every_minutes=-1", "checkpoint.every_minutes", "-1"),
        ("checkpoint.every_minutes=nan", "checkpoint.every_minutes", "NaN"),
        ("checkpoint.every_minutes=1e9", "checkpoint.every_minutes", "1000000000"),
    ];
    for (set, key, value) in cases {
        let err = with(&[set]).expect_err(set);
        assert!(
            matches!(&err, ProfileError::Invalid { key: k, .. } if k == key),
            "{set}: {err}"
        );
        let msg = err.to_string();
        assert!(
            msg.starts_with(&format!("invalid {key} = {value}: allowed ")),
            "{set}: {msg}"
        );
    }
    // The speed bound lets the paper's fastest cell through (204 m/s at 75 kPa) and stops
    // just above 0.252 √(E*/ρ) = 326.84 m/s for polystyrene.
    for v in ["204", "326.8"] {
        with(&[&format!("drive.shear_velocity_m_per_s={v}")]).expect(v);
    }
    let msg = message(with(&["drive.sigma_n_pa=-5"]));
    assert_eq!(
        msg,
        "invalid drive.sigma_n_pa = -5: allowed a finite stress > 0 Pa"
    );
    // Off-centre, the sphere must still clear the bottom platform.
    let msg = message(with(&[
        "measure.sphere_center_d=[4.5,4.5,2]",
        "measure.sphere_radius_d=3",
    ]));
    assert!(
        msg.starts_with("invalid measure.sphere_radius_d = 3: allowed"),
        "{msg}"
    );
    // With the largest particle (dmax_ratio / 2) it must fit in half the 9 d period.
    assert!(with(&["measure.sphere_radius_d=3.935"]).is_ok());
    // Every u64 seed is valid; one beyond i64 is written out as a string of digits.
    let mut p = Profile::seed(0.04, 950.0, 4.0);
    p.particles.seed = u64::MAX;
    assert_eq!(p.validate(), Ok(()));
}

#[test]
fn load_reads_files_and_names_missing_ones() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.toml");
    std::fs::write(&path, FULL).expect("write profile");
    let p = load(&path, &["drive.sigma_n_pa=950".into()]).expect("profile loads");
    assert_eq!(p.drive.sigma_n_pa, 950.0);
    let err = load(&dir.path().join("absent.toml"), &[]).expect_err("no such file");
    assert!(matches!(err, ProfileError::Io { .. }));
    assert!(err.to_string().contains("absent.toml"), "{err}");
    assert_eq!(
        (show(3.25e9), show(1e-12), show(0.04)),
        ("3250000000".into(), "1e-12".into(), "0.04".into())
    );
}

#[test]
fn syntax_errors_name_the_file_and_keep_line_and_column() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("broken.toml");
    std::fs::write(&path, "[particles]\nd_m = 0.04\n[drive\nsigma_n_pa = 1\n").expect("write");
    let err = load(&path, &[]).expect_err("not TOML");
    assert!(
        matches!(&err, ProfileError::Syntax { path: Some(p), .. } if *p == path),
        "{err:?}"
    );
    let msg = err.to_string();
    let head = format!("profile error: {} is not valid TOML: ", path.display());
    assert!(msg.starts_with(&head), "{msg}");
    assert!(msg.contains("line 3, column 7"), "{msg}");
    // From text there is no file to name.
    let msg = message(parse("[drive\n", &[]));
    assert!(
        msg.starts_with("profile error: TOML parse error at line 1"),
        "{msg}"
    );
}

#[test]
fn misspelt_keys_and_sections_suggest_the_nearest() {
    let suggested = |r: Result<Profile, ProfileError>| match r {
        Err(ProfileError::UnknownKey { suggestion, .. }) => suggestion,
        other => panic!("{other:?}"),
    };
    // A key in the file, by override, a swap of two letters, a section, a top-level key.
    let file = parse(&MINIMAL.replace("sigma_n_pa", "sigma_n_ap"), &[]);
    assert_eq!(suggested(file), Some("drive.sigma_n_pa".into()));
    for (set, near) in [
        ("drive.sigma_npa=1", "drive.sigma_n_pa"),
        ("material.frcition=0.5", "material.friction"),
        ("cell.partciles=641", "cell.particles"),
        ("measure.max_strian=9", "measure.max_strain"),
        ("drivee.sigma_n_pa=1", "drive"),
        ("particle.seed=3", "particles"),
        ("nam=x", "name"),
    ] {
        assert_eq!(suggested(with(&[set])), Some(near.into()), "{set}");
    }
    // Nothing near: no guess.
    for set in ["drive.nosuch=1", "x=1", "drive.sigma=1", "outptu_dir.x=1"] {
        assert_eq!(suggested(with(&[set])), None, "{set}");
    }
    let msg = message(with(&["drive.sigma_npa=1"]));
    assert_eq!(
        msg,
        "profile error: unknown key `drive.sigma_npa` in override `drive.sigma_npa=1` \
         (did you mean `drive.sigma_n_pa`?); allowed: drive.sigma_n_pa, \
         drive.shear_velocity_m_per_s, drive.servo_max_speed_ratio, \
         drive.servo_relaxation_strain, drive.servo_inertia_strain"
    );
    let msg = message(parse(
        &format!("{MINIMAL}[outptu]\ntimeseries = false\n"),
        &[],
    ));
    assert!(
        msg.starts_with(
            "profile error: unknown key `outptu` (did you mean `output`?); allowed: name,"
        ),
        "{msg}"
    );
    assert_eq!(suggest::distance("sigma_n_pa", "sigma_n_ap"), 1);
    assert_eq!(suggest::distance("", "abc"), 3);
    assert_eq!(suggest::distance("kitten", "sitting"), 3);
}

#[test]
fn a_later_override_of_the_same_key_wins() {
    let p = with(&["drive.sigma_n_pa=1", "drive.sigma_n_pa=2"]).expect("both apply");
    assert_eq!(p.drive.sigma_n_pa, 2.0);
    // A bad value overridden later is never read; an error names the override that stands.
    assert!(with(&["drive.sigma_n_pa=abc", "drive.sigma_n_pa=3"]).is_ok());
    let msg = message(with(&["drive.sigma_n_pa=3", "drive.sigma_n_pa=abc"]));
    assert!(
        msg.ends_with("(in override `drive.sigma_n_pa=abc`)"),
        "{msg}"
    );
}

#[test]
fn seeds_beyond_i64_are_written_as_digit_strings() {
    let top = u64::MAX.to_string();
    // By override: too large for a TOML integer, so read as a bare string of digits.
    let p = with(&[&format!("particles.seed={top}")]).expect("u64::MAX by override");
    assert_eq!(p.particles.seed, u64::MAX);
    let p = with(&[&format!("particles.seed=\"{top}\"")]).expect("quoted");
    assert_eq!(p.particles.seed, u64::MAX);
    // In the file, and back out through TOML and JSON.
    let text = MINIMAL.replace("d_m = 0.04", &format!("d_m = 0.04\nseed = \"{top}\""));
    let p = parse(&text, &[]).expect("u64::MAX in the file");
    assert_eq!(p.particles.seed, u64::MAX);
    assert!(p.to_toml_string().contains(&format!("seed = \"{top}\"")));
    assert_eq!(parse(&p.to_toml_string(), &[]).as_ref(), Ok(&p));
    let json = serde_json::to_string(&p).expect("profile serialises to JSON");
    assert_eq!(serde_json::from_str::<Profile>(&json).ok(), Some(p));
    // Integers read and write as before, the default included; digits as a string work too.
    assert_eq!(with(&[]).map(|p| p.particles.seed), Ok(1));
    assert_eq!(with(&["particles.seed=7"]).map(|p| p.particles.seed), Ok(7));
    assert_eq!(
        with(&["particles.seed=\"7\""]).map(|p| p.particles.seed),
        Ok(7)
    );
    let p = with(&[&format!("particles.seed={}", i64::MAX)]).expect("i64::MAX");
    assert!(p
        .to_toml_string()
        .contains(&format!("seed = {}\n", i64::MAX)));
    assert!(Profile::seed(0.04, 950.0, 4.0)
        .to_toml_string()
        .contains("seed = 1\n"));
    // Anything else names the key and says how to write a large seed.
    for bad in [
        "-1",
        "1.5",
        "\"12a\"",
        "\"\"",
        "\"+5\"",
        "18446744073709551616",
    ] {
        let err = with(&[&format!("particles.seed={bad}")]).expect_err(bad);
        let msg = err.to_string();
        assert!(
            msg.starts_with("profile error: particles.seed: "),
            "{bad}: {msg}"
        );
        assert!(
            msg.contains(&format!("expected an integer seed in 0..={top}"))
                && msg.contains(&format!("as a string of digits: seed = \"{top}\"")),
            "{bad}: {msg}"
        );
    }
}
