//! Profiles across the gap (`bagnold::measure::profiles`) against known values.
//!
//! Contracts:
//! - a sphere sliced by two planes: [`slab_volume_m3`] against π ∫ (r² − z²) dz, to 1e-13
//!   of the sphere's volume (a few roundings of terms of that size);
//! - a static packing in the shear cell (bottom platform held still, settled under the
//!   servo as in `tests/shear_cell_static.rs`): every bin has vx = 0 and T = 0 to the
//!   packing's residual motion (kinetic pressure below 1e-5 σ overall, more in the loose
//!   bins next to the platforms: |vx| < 1e-2 √(σ/ρ), Tx + Ty + Tz < 1e-3 σ/ρ, where a
//!   shear flow at I ≈ 0.1 has T ~ 1e-2 σ/ρ). A bin's contact σzz, each contact apportioned by the share
//!   of its branch's height in the bin, is the force per area across the bin's horizontal
//!   planes averaged over them, and the force across a plane is the sum of the contact
//!   forces on everything above it (lid included): that identity holds at any instant, and
//!   is checked to 1e-9 of the lid stress (a sum of ~900 particle forces that cancel down
//!   to σA, each rounded at ~1e-16 of its size). Static, every plane carries the lid's
//!   stress: every bin's σzz is within 2 % of it. The packing the settling rule accepts
//!   still creeps (σzz/lid runs from 1.000 at the lid to 1.010 at the bottom: the flow's
//!   net force is not yet zero), hence 2 %, the sphere's tolerance in that test;
//! - the bin-width weighted mean of the bins' solid fraction equals the solid fraction of
//!   the whole span computed directly (every flow particle sliced by the span's planes),
//!   to 1e-12 relative: each bin's volume is a difference of two cap volumes, so the sum
//!   over bins telescopes to the direct value up to a rounding per term (~1e-16 each, a
//!   few hundred terms);
//! - the paper's report charts a point's profiles and puts its three regions' void ratios
//!   in its tables: the committed `docs/paper/results.json` with Table 3 A's profiles
//!   replaced by those of a short run, replotted, has `profile-table3-a.png`/`.svg`, the
//!   profiles section and the gap's void ratio in `table3.csv`;
//! - a linear velocity profile imposed on that packing (u = −V at the bottom layer's top to
//!   0 at the lid layer's bottom, no fluctuation) reads as no slip, within 0.5 % of V (seen: 0.07 %): the
//!   bins' mass-weighted mean z is not the bin's centre, which the fit uses.

use bagnold::measure::profiles::{slab_volume_m3, solid_between, Series};
use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec, BOTTOM, FLOW};
use bagnold::shear::run::{run_from, Control, RunSettings, RunState};

#[test]
fn slab_volume_is_the_integral_of_the_cross_section() {
    let r = 0.37;
    let vol = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let exact = |z0: f64, z1: f64| {
        let (a, b) = (z0.clamp(-r, r), z1.clamp(-r, r));
        std::f64::consts::PI * (r * r * (b - a) - (b * b * b - a * a * a) / 3.0)
    };
    let zc = 1.25;
    let mut checked = 0;
    for i in 0..=40 {
        for j in i..=40 {
            let (z0, z1) = (-0.5 + i as f64 * 0.025, -0.5 + j as f64 * 0.025);
            let got = slab_volume_m3(r, zc, zc + z0, zc + z1);
            let want = exact(z0, z1);
            assert!(
                (got - want).abs() < 1e-13 * vol,
                "slab [{z0}, {z1}] of r {r}: {got} vs {want}"
            );
            checked += 1;
        }
    }
    assert!(checked > 800);
    assert_eq!(slab_volume_m3(r, zc, zc - 2.0, zc - r), 0.0);
    assert!((slab_volume_m3(r, zc, zc - 1.0, zc) - 0.5 * vol).abs() < 1e-15 * vol);
}

/// The seed cell (1 cm beads, 2000 Pa) compressed with its bottom platform held still
/// until static, as `tests/shear_cell_static.rs` settles it.
fn static_cell() -> (ShearCell, f64) {
    let sigma = 2000.0;
    let mut spec = ShearCellSpec::seed(0.01, sigma, 1.0);
    spec.servo_max_speed_ratio = 1.0;
    spec.impact_speed_m_per_s = Some(1.0);
    spec.steps_per_contact = 30.0;
    let mut cell = ShearCell::new(&spec).unwrap();
    for i in 0..cell.sim().particles().len() {
        if cell.sim().particles().cold().group[i] == BOTTOM {
            cell.sim_mut().set_velocity(i, [0.0; 3]).unwrap();
        }
    }
    let mut quiet = 0;
    for _ in 0..1000 {
        cell.run(500).unwrap();
        let ke = cell.sim().particles().kinetic_energy();
        let volume = cell.area() * cell.height();
        if 2.0 * ke / (3.0 * volume) < 1e-5 * sigma
            && (cell.lid_stress_pa() / sigma - 1.0).abs() < 0.002
        {
            quiet += 1;
        } else {
            quiet = 0;
        }
        if quiet == 4 {
            return (cell, sigma);
        }
    }
    panic!("packing did not settle: lid {} Pa", cell.lid_stress_pa());
}

#[test]
fn static_packing_profiles() {
    let (mut cell, sigma) = static_cell();
    let bins = Series::bins_for(&cell);
    let row = cell.profile(bins).unwrap();
    let lid = cell.lid_stress_pa();
    let d = cell.spec().d_m;
    // Speeds and temperatures against the scale √(σ/ρ) of the stress.
    let scale = (sigma / cell.spec().material.density_kg_m3).sqrt();
    let (mut worst_szz, mut worst_v, mut worst_t) = (0.0f64, 0.0f64, 0.0f64);
    let szz: Vec<String> = row
        .bins
        .iter()
        .map(|b| format!("{:.4}", b.sigma_zz_contact_pa / lid))
        .collect();
    eprintln!("contact σzz / lid by bin: {}", szz.join(" "));
    for (k, b) in row.bins.iter().enumerate() {
        let rel = (b.sigma_zz_contact_pa / lid - 1.0).abs();
        worst_szz = worst_szz.max(rel);
        assert!(
            rel < 0.02,
            "bin {k} of {bins}: contact σzz {} Pa vs lid {lid} Pa",
            b.sigma_zz_contact_pa
        );
        assert!(b.sigma_zz_kinetic_pa.abs() < 1e-4 * lid, "bin {k}: {b:?}");
        if b.solid_fraction > 0.01 {
            worst_v = worst_v.max(b.vx_m_per_s.abs() / scale);
            worst_t = worst_t.max(b.temp_m2_per_s2.iter().sum::<f64>() / (scale * scale));
            assert!(b.vx_m_per_s.abs() < 1e-2 * scale, "bin {k}: {b:?}");
            assert!(
                b.temp_m2_per_s2.iter().sum::<f64>() < 1e-3 * scale * scale,
                "bin {k}: {b:?}"
            );
            assert!(
                b.coordination_number > 0.0 && b.coordination_number < 13.0,
                "bin {k}: {b:?}"
            );
        }
    }
    // The identity: a bin's σzz A = (1/w) Σ_i F_z,i · |[z_lo, z_hi] ∩ (−∞, z_i)|.
    let sim = cell.sim();
    let mut fz = vec![0.0; sim.particles().len()];
    for rec in &sim.contacts {
        fz[rec.i as usize] += rec.force[2];
        fz[rec.j as usize] -= rec.force[2];
    }
    let z = sim.particles().positions().z();
    let w = cell.height() / bins as f64;
    for k in 0..bins {
        let lo = cell.bottom_z() + k as f64 * w;
        let across: f64 = (0..z.len())
            .map(|i| fz[i] * (z[i] - lo).clamp(0.0, w))
            .sum::<f64>()
            / (w * cell.area());
        let b = &row.bins[k];
        assert!(
            (b.sigma_zz_contact_pa - across).abs() < 1e-9 * lid,
            "bin {k}: contact σzz {} Pa, force across its planes {across} Pa",
            b.sigma_zz_contact_pa
        );
    }
    eprintln!(
        "{bins} bins of {:.3} d: worst |σzz/lid − 1| {worst_szz:.2e}, |vx|/√(σ/ρ) {worst_v:.1e}, \
         T/(σ/ρ) {worst_t:.1e}",
        cell.height() / bins as f64 / d
    );

    // Bin-width weighted φ against the span's φ computed directly.
    let (z0, z1) = (cell.bottom_z(), cell.lid_z());
    let direct = solid_between(&cell, z0, z1) / (cell.area() * (z1 - z0));
    let from_bins = row.bins.iter().map(|b| b.solid_fraction).sum::<f64>() / bins as f64;
    assert!(
        (from_bins / direct - 1.0).abs() < 1e-12,
        "bins {from_bins} vs direct {direct}"
    );
    // Every flow particle lies within the span, so both are the flow's whole volume.
    let c = cell.sim().particles().cold();
    let all: f64 = (0..c.radius.len())
        .filter(|&i| c.group[i] == FLOW)
        .map(|i| 4.0 / 3.0 * std::f64::consts::PI * c.radius[i].powi(3))
        .sum();
    let whole = all / (cell.area() * (z1 - z0));
    assert!((direct / whole - 1.0).abs() < 1e-12, "{direct} vs {whole}");
    // The gap's φ, its own slice.
    let (g0, g1) = (z0 + 0.5 * d, z1 - 0.5 * d);
    let gap = solid_between(&cell, g0, g1) / (cell.area() * (g1 - g0));
    assert_eq!(row.gap_solid_fraction, gap);

    // A linear profile without fluctuation: no slip; the window averages of a series of
    // identical rows are the row's values.
    let v = 2.0;
    let n = cell.sim().particles().len();
    for i in 0..n {
        if cell.sim().particles().cold().group[i] == FLOW {
            let z = cell.sim().particles().positions().z()[i];
            let u = -v * (g1 - z) / (g1 - g0);
            cell.sim_mut().set_velocity(i, [u, 0.0, 0.0]).unwrap();
        }
    }
    let mut series = Series::new(bins);
    for k in 0..8 {
        series.push_row(cell.profile(bins).unwrap(), k);
    }
    let p = series.average(0, 4, d, v).derived;
    eprintln!("linear profile: {p:?}");
    assert!(p.slip_bottom_m_per_s.abs() < 0.005 * v, "{p:?}");
    assert!(p.slip_top_m_per_s.abs() < 0.005 * v, "{p:?}");
    let rate = v / (g1 - g0);
    assert!(
        (p.central_shear_rate_per_s / rate - 1.0).abs() < 0.005,
        "{p:?} vs {rate}"
    );
    assert_eq!(p.void_ratio_gap, (1.0 - gap) / gap);
    assert_eq!(p.void_ratio_gap_stderr, 0.0);
}

#[test]
fn the_paper_report_charts_a_points_profiles() {
    // A short run of the seed cell: 1.5 strain, the window from 0.5.
    let mut cell = ShearCell::new(&ShearCellSpec::seed(0.04, 950.0, 3.0)).unwrap();
    let settings = RunSettings {
        min_strain: 0.5,
        max_strain: 1.5,
        ..RunSettings::default()
    };
    let mut state = RunState::new(&cell, &settings);
    let summary = run_from(
        &mut cell,
        &settings,
        &mut state,
        |_, _| Ok(Control::Continue),
        &mut (),
    )
    .unwrap();
    let profiles = state.profiles(&cell, &settings);
    assert_eq!(summary.profiles, Some(profiles.derived));
    assert!(profiles.samples >= 40, "{} rows", profiles.samples);

    let text = std::fs::read_to_string("docs/paper/results.json").unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let points = v["points"].as_array_mut().unwrap();
    let a = points
        .iter_mut()
        .find(|p| p["id"] == "table3-a")
        .expect("the committed run has Table 3 A");
    a["profiles"] = serde_json::to_value(&profiles).unwrap();
    a["summary"]["profiles"] = serde_json::to_value(profiles.derived).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("paper");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("results.json"), v.to_string()).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_bagnold"))
        .args(["paper", "--replot"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["profile-table3-a.png", "profile-table3-a.svg"] {
        let len = std::fs::metadata(dir.join(f)).map_or(0, |m| m.len());
        assert!(len > 1000, "{f}: {len} bytes");
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("## Profiles across the gap"), "{report}");
    assert!(report.contains("[chart](profile-table3-a.png)"), "{report}");
    let table3 = std::fs::read_to_string(dir.join("table3.csv")).unwrap();
    // The four region columns come last (the quoted origin before them may hold commas).
    let header: Vec<&str> = table3.lines().next().unwrap().rsplit(',').collect();
    assert_eq!(header[3], "void_ratio_gap", "{table3}");
    let row_a = table3.lines().find(|l| l.starts_with("A,")).unwrap();
    let e_gap: f64 = row_a.rsplit(',').nth(3).unwrap().parse().unwrap();
    assert!(
        (e_gap / profiles.derived.void_ratio_gap - 1.0).abs() < 1e-6,
        "{e_gap} vs {:?}",
        profiles.derived
    );
}
