//! The loose rows' hypotheses (`bagnold paper --only loose-rows`, issue 13 §3): why the
//! paper's loose rows (Table 3 A, 25 kPa; Table 2 A, 950 Pa; e ≈ 1.18) need 1.5× less γ̇d
//! in its PFC3D runs than in bagnold's (and LAMMPS's) cell.
//!
//! Each variant is a fresh packing of `profiles/table3-a.toml` or `profiles/table2-a.toml`
//! with overrides, run from strain 0 to a fixed end and averaged over a fixed window, never
//! stopping early. Besides the run's summary (the measurement sphere) every sample in the
//! window is measured in more regions ([`regions`]): spheres of radius 2 d and 3 d and the
//! largest, each with the exact volume-weighted convention and with PFC's centres-inside
//! one; the central third; the gap between the platform layers; and the whole cell between
//! the platforms' centre planes. The whole run's samples give e and γ̇d against strain in
//! blocks of [`BLOCK_STRAIN`] (the transient hypothesis).
//!
//! The variants (see [`plan`]):
//! - today: the paper's model at the V of `profiles/` (e ≈ 1.18) and the dense row E;
//! - transient and regions: the paper's model at the V that gives the paper's γ̇d (58 m/s
//!   at 25 kPa, the lead; 11.3 m/s at 950 Pa, Bagnold-scaled from it);
//! - dissipation: effective restitution 0.784 (Eq. 3c with the secant k), 0.85, 0.90,
//!   0.93, and undamped flow–platform contacts, at 58 m/s; PFC's local damping at its
//!   default 0.7, at 58 m/s and at the dense row's 2.6 m/s;
//! - platforms: monodisperse, denser (10 × 10) and sparser (7 × 7) lattices, at 58 m/s;
//!   rough platforms frozen from the flow ([`ShearCell::refrozen`]) at 58 m/s, 11.3 m/s and
//!   the dense row's 2.6 m/s.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::published::{PAPER_TABLE2, PAPER_TABLE3, RHO_P};
use crate::error::{Error, Result};
use crate::measure::batch_means;
use crate::measure::profiles::{solid_between, Derived};
use crate::measure::velocity_gradient::fit_velocity_gradient;
use crate::measure::{sample_with, MeasurementSphere};
use crate::scene::shear_cell::{ShearCell, FLOW};
use crate::shear::profile;
use crate::shear::run::{run_from, Control, RunState, Summary};

/// Strain per block of the transient series.
pub const BLOCK_STRAIN: f64 = 10.0;

/// V (m/s) at 25 kPa that gives about the paper's γ̇d (Table 3 A: 2.65 m/s): the issue's
/// lead, `bagnold run profiles/table3-a.toml --set drive.shear_velocity_m_per_s=58 --set
/// measure.min_strain=300 --set measure.max_strain=400` gave γ̇d = 2.76 m/s.
pub const V_PAPER_25K: f64 = 58.0;
/// V at 950 Pa: 58 m/s × √(950 / 25 000), Bagnold's scaling (the loose states of the two
/// stresses have the same I at the same e, `docs/paper/report.md`).
pub const V_PAPER_950: f64 = 11.3;

/// Which hypothesis a variant tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Hypothesis {
    /// Today's rows (the paper's model at the V of `profiles/`).
    Today,
    /// The paper's model at the paper's γ̇d: transient and measurement region.
    TransientRegion,
    /// Dissipation: restitution, platform damping.
    Dissipation,
    /// Platforms: sizes, lattice.
    Platforms,
}

/// One variant: a fresh packing of a built-in profile with overrides.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Variant {
    pub id: String,
    pub hypothesis: Hypothesis,
    /// The paper's row it is set beside: "3A", "2A" or "2E".
    pub row: String,
    /// What it changes, in words.
    pub what: String,
    pub profile: String,
    pub overrides: Vec<String>,
    /// The averaging window (strain from the fresh packing).
    pub window: (f64, f64),
}

/// The variants; `quick` keeps them all but runs each a few strain (for tests).
pub fn plan(quick: bool) -> Vec<Variant> {
    let loose = if quick { (1.0, 3.0) } else { (200.0, 300.0) };
    let dense = if quick { (0.5, 1.0) } else { (4.0, 40.0) };
    let mut out = Vec::new();
    let mut add = |id: &str, h: Hypothesis, row: &str, what: &str, v: f64, extra: &[&str]| {
        let (profile, window) = match row {
            "2E" => ("table2-e", dense),
            "2A" => ("table2-a", loose),
            _ => ("table3-a", loose),
        };
        let mut overrides = vec![
            format!("drive.shear_velocity_m_per_s={v}"),
            format!("measure.min_strain={}", window.0),
            format!("measure.max_strain={}", window.1),
            "measure.tol_void_ratio_rel=1e-9".into(),
            "measure.tol_shear_rate_rel=1e-9".into(),
        ];
        // Samples: 40 or more per window (quick), 0.25 strain apart in the loose runs'
        // 100-strain windows, 0.05 in the dense row's (its profile's).
        let every = match (quick, row) {
            (true, _) => (window.1 - window.0) / 40.0,
            (false, "2E") => 0.05,
            (false, _) => 0.25,
        };
        overrides.push(format!("measure.sample_every_strain={every}"));
        overrides.extend(extra.iter().map(|s| s.to_string()));
        out.push(Variant {
            id: id.into(),
            hypothesis: h,
            row: row.into(),
            what: what.into(),
            profile: profile.into(),
            overrides,
            window,
        });
    };
    use Hypothesis::*;
    add("t3a-today", Today, "3A", "today: V = 118 m/s", 118.0, &[]);
    add(
        "t2e-today",
        Today,
        "2E",
        "today's dense row E: V = 2.6 m/s",
        2.6,
        &[],
    );
    let v3 = V_PAPER_25K;
    add(
        "t3a-v58",
        TransientRegion,
        "3A",
        "V = 58 m/s (the paper's γ̇d)",
        v3,
        &[],
    );
    add(
        "t2a-v11",
        TransientRegion,
        "2A",
        "V = 11.3 m/s (the paper's γ̇d)",
        V_PAPER_950,
        &[],
    );
    add(
        "t3a-eq3c-secant",
        Dissipation,
        "3A",
        "Eq. 3c with the secant k (effective ε 0.784)",
        v3,
        &["material.damping=seed-formula-secant"],
    );
    for eps in ["0.85", "0.9", "0.93"] {
        add(
            &format!("t3a-eps{eps}"),
            Dissipation,
            "3A",
            &format!("restitution {eps}"),
            v3,
            &[&format!("material.restitution={eps}")],
        );
    }
    // PFC3D's local damping at its default 0.7 (if the paper's runs left it on), at the
    // loose row's V and at the dense row's.
    for (id, row, v) in [
        ("t3a-local-damping", "3A", v3),
        ("t2e-local-damping", "2E", 2.6),
    ] {
        add(
            id,
            Dissipation,
            row,
            "PFC's local damping 0.7 (its default) on every free particle",
            v,
            &["model.local_damping=0.7"],
        );
    }
    add(
        "t3a-platform-undamped",
        Dissipation,
        "3A",
        "flow–platform contacts undamped",
        v3,
        &["cell.platform_damping=false"],
    );
    add(
        "t3a-platform-mono",
        Platforms,
        "3A",
        "monodisperse platform particles (d)",
        v3,
        &["cell.platform_sizes=mono"],
    );
    add(
        "t3a-platform-10x10",
        Platforms,
        "3A",
        "denser platforms: 10 × 10 a side (pitch 0.9 d)",
        v3,
        &["cell.platform_lattice=[10, 10]", "cell.particles=950"],
    );
    add(
        "t3a-platform-7x7",
        Platforms,
        "3A",
        "sparser platforms: 7 × 7 a side (pitch 1.29 d)",
        v3,
        &["cell.platform_lattice=[7, 7]", "cell.particles=848"],
    );
    // Rough platforms: the flow's own particles within 1 d of each platform's centre plane
    // frozen into it, after the start-up (loose: 20 strain; dense: 2, before its window),
    // with FROZEN_EXTRA more particles so that about today's flow count stays free.
    let extra = format!("cell.particles={}", 912 + FROZEN_EXTRA);
    for (id, row, v, at) in [
        (
            "t3a-platform-frozen",
            "3A",
            v3,
            if quick { 0.5 } else { 20.0 },
        ),
        (
            "t2a-platform-frozen",
            "2A",
            V_PAPER_950,
            if quick { 0.5 } else { 20.0 },
        ),
        (
            "t2e-platform-frozen",
            "2E",
            2.6,
            if quick { 0.25 } else { 2.0 },
        ),
    ] {
        add(
            id,
            Platforms,
            row,
            &format!("rough platforms: flow particles within 1 d frozen in at strain {at}"),
            v,
            &[
                "cell.platform_frozen_depth_d=1",
                &format!("cell.platform_freeze_strain={at}"),
                &extra,
            ],
        );
    }
    out
}

/// Particles added to the rough-platform variants for those their platforms freeze, so
/// that their flow has about today's count (750): 1 d froze 70 of table3-a's fresh packing
/// at V = 58 m/s after 20 strain, 91 of table2-e's after 2 (in the cells without the extra
/// particles; the report gives each variant's flow count).
pub const FROZEN_EXTRA: usize = 80;

/// The paper's row a variant is set beside: (e, σn, γ̇, γ̇d).
pub fn paper_row(row: &str) -> (f64, f64, f64, f64) {
    let r = match row {
        "2A" => PAPER_TABLE2[0],
        "2E" => PAPER_TABLE2[4],
        _ => PAPER_TABLE3[0],
    };
    (r.1, r.2, r.4, r.5)
}

/// One region's sample: its name, void ratio and shear rate (1/s), as [`regions`] returns.
pub type RegionSample = (String, f64, f64);

/// A region's window average: e and γ̇ with batch-means errors.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RegionValue {
    pub region: String,
    pub void_ratio: f64,
    pub void_ratio_stderr: f64,
    pub shear_rate_per_s: f64,
    pub shear_rate_per_s_stderr: f64,
}

/// A block of the transient series: strain at its middle, mean e and γ̇d in the sphere.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Block {
    pub strain: f64,
    pub void_ratio: f64,
    pub gamma_dot_d_m_per_s: f64,
}

/// A variant's results.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct VariantResult {
    pub variant: Variant,
    /// Free (flow) particles; the rest are the platforms', frozen ones included.
    pub flow_particles: usize,
    pub summary: Summary,
    pub profiles: Derived,
    pub regions: Vec<RegionValue>,
    pub series: Vec<Block>,
    pub wall_s: f64,
}

/// The regions measured at each sample (names as the report shows them). Spheres are
/// centred in the cell at mid-height; "vol" is the exact volume-weighted convention of the
/// run's sphere (each particle counts with the part of its volume inside, the velocity fit
/// weighted alike), "ctr" PFC's (a particle counts whole when its centre is inside, the fit
/// over those). The slabs count flow particles by exact slicing; their γ̇ is the slope of
/// vx against z over the flow particles whose centres lie in them.
pub fn regions(cell: &ShearCell) -> Result<Vec<RegionSample>> {
    let d = cell.spec.d_m;
    let largest = crate::measure::SpherePlacement::default().resolve(cell);
    let mut out = Vec::new();
    let mut radii = vec![(2.0 * d, "2d".to_string()), (3.0 * d, "3d".to_string())];
    radii.retain(|(r, _)| *r < largest.radius);
    radii.push((largest.radius, "largest".into()));
    for (r, name) in radii {
        let sphere = MeasurementSphere {
            center: largest.center,
            radius: r,
        };
        let s = sample_with(cell, &sphere, false)?;
        out.push((
            format!("sphere {name}, vol"),
            s.void_ratio,
            s.shear_rate_per_s,
        ));
        let (e, g) = centres_inside(cell, &sphere)?;
        out.push((format!("sphere {name}, ctr"), e, g));
    }
    let top = 0.5 * d + cell.frozen_reach;
    let (z0, z1) = (cell.bottom_z + top, cell.lid_z - top);
    let third = (z1 - z0) / 3.0;
    for (name, a, b) in [
        ("central third", z0 + third, z1 - third),
        ("gap (platform tops)", z0, z1),
        ("cell (platform centres)", cell.bottom_z, cell.lid_z),
    ] {
        let solid = solid_between(cell, a, b);
        let e = cell.area() * (b - a) / solid - 1.0;
        out.push((name.into(), e, slab_rate(cell, a, b)));
    }
    Ok(out)
}

/// PFC's sphere convention: particles whose centres lie inside count whole (e from their
/// volume over the sphere's), the velocity gradient fitted over them unweighted.
fn centres_inside(cell: &ShearCell, s: &MeasurementSphere) -> Result<(f64, f64)> {
    let (h, c) = (&cell.sim.particles.hot, &cell.sim.particles.cold);
    let dom = &cell.sim.domain;
    let (mut pos, mut vel, mut solid) = (Vec::new(), Vec::new(), 0.0);
    for i in 0..cell.sim.particles.len() {
        let p = h.pos.get(i);
        let r = dom.min_image([p[0] - s.center[0], p[1] - s.center[1], p[2] - s.center[2]]);
        if r[0] * r[0] + r[1] * r[1] + r[2] * r[2] < s.radius * s.radius {
            pos.push([s.center[0] + r[0], s.center[1] + r[1], s.center[2] + r[2]]);
            vel.push(h.vel.get(i));
            solid += crate::measure::geometry::sphere_volume_m3(c.radius[i]);
        }
    }
    let fit = fit_velocity_gradient(&pos, &vel, None, s.center)
        .map_err(|e| Error::caused("centres-inside sphere velocity fit", e))?;
    let e = crate::measure::geometry::sphere_volume_m3(s.radius) / solid - 1.0;
    Ok((e, fit.shear_rate_xz()))
}

/// |∂vx/∂z| by least squares over the flow particles with centres in [a, b].
fn slab_rate(cell: &ShearCell, a: f64, b: f64) -> f64 {
    let (h, c) = (&cell.sim.particles.hot, &cell.sim.particles.cold);
    let (mut n, mut sz, mut su, mut szz, mut szu) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..cell.sim.particles.len() {
        let z = h.pos.z[i];
        if c.group[i] == FLOW && z >= a && z <= b {
            let u = h.vel.x[i];
            n += 1.0;
            sz += z;
            su += u;
            szz += z * z;
            szu += z * u;
        }
    }
    ((n * szu - sz * su) / (n * szz - sz * sz)).abs()
}

/// The resolved profile of a variant.
pub fn resolve(v: &Variant) -> Result<profile::Profile> {
    Ok(profile::parse(
        super::execute::builtin(&v.profile)?,
        &v.overrides,
    )?)
}

/// Run one variant (on the calling thread).
pub fn run_variant(v: &Variant) -> Result<VariantResult> {
    let wall = std::time::Instant::now();
    let prof = resolve(v)?;
    let settings = prof.run_settings();
    let mut cell = ShearCell::new(&super::plan::point_spec(&prof))?;
    let mut state = RunState::new(&cell, &settings);
    // (strain, regions) at every sample of the window.
    let mut seen = 0usize;
    let mut rows: Vec<(f64, Vec<RegionSample>)> = Vec::new();
    let mut err: Option<Error> = None;
    let summary = run_from(
        &mut cell,
        &settings,
        &mut state,
        |c, st| {
            if st.samples.len() > seen {
                seen = st.samples.len();
                if c.strain >= v.window.0 {
                    match regions(c) {
                        Ok(r) => rows.push((c.strain, r)),
                        Err(e) => {
                            err = Some(e);
                            return Ok(Control::Stop);
                        }
                    }
                }
            }
            Ok(Control::Continue)
        },
        &mut (),
    )?;
    if let Some(e) = err {
        return Err(e);
    }
    let profiles = state.profiles(&cell, &settings).derived;
    // Region averages over the summary's window (the trend test may have moved its start).
    let from = summary.steady_from_strain;
    let kept: Vec<&Vec<(String, f64, f64)>> = rows
        .iter()
        .filter(|(s, _)| *s >= from - 1e-9)
        .map(|(_, r)| r)
        .collect();
    let nreg = kept.first().map_or(0, |r| r.len());
    let me = |xs: Vec<f64>| {
        batch_means::batch_means(&xs, settings.batches)
            .map_or((f64::NAN, f64::NAN), |m| (m.mean, m.stderr))
    };
    let regions = (0..nreg)
        .map(|k| {
            let e = me(kept.iter().map(|r| r[k].1).collect());
            let g = me(kept.iter().map(|r| r[k].2).collect());
            RegionValue {
                region: kept[0][k].0.clone(),
                void_ratio: e.0,
                void_ratio_stderr: e.1,
                shear_rate_per_s: g.0,
                shear_rate_per_s_stderr: g.1,
            }
        })
        .collect();
    let d = cell.spec.d_m;
    let block = if v.row == "2E" { 2.0 } else { BLOCK_STRAIN };
    let mut series = Vec::new();
    let end = state.samples.last().map_or(0.0, |s| s.strain);
    let mut b0 = 0.0;
    while b0 < end - 1e-9 {
        let in_block: Vec<_> = state
            .samples
            .iter()
            .filter(|s| s.strain > b0 && s.strain <= b0 + block)
            .collect();
        if !in_block.is_empty() {
            let n = in_block.len() as f64;
            series.push(Block {
                strain: b0 + 0.5 * block,
                void_ratio: in_block.iter().map(|s| s.void_ratio).sum::<f64>() / n,
                gamma_dot_d_m_per_s: in_block.iter().map(|s| s.shear_rate_per_s).sum::<f64>() * d
                    / n,
            });
        }
        b0 += block;
    }
    let flow_particles = cell.sim().particles().len() - cell.sim().kinematic().len();
    Ok(VariantResult {
        variant: v.clone(),
        flow_particles,
        summary,
        profiles,
        regions,
        series,
        wall_s: wall.elapsed().as_secs_f64(),
    })
}

/// Run every variant on the current rayon pool; a failed one is reported by id.
pub fn execute(variants: &[Variant]) -> (Vec<VariantResult>, Vec<(String, String)>) {
    let runs: Vec<std::result::Result<VariantResult, (String, String)>> = variants
        .par_iter()
        .map(|v| run_variant(v).map_err(|e| (v.id.clone(), e.to_string())))
        .collect();
    let mut ok = Vec::new();
    let mut failed = Vec::new();
    for r in runs {
        match r {
            Ok(x) => ok.push(x),
            Err(f) => failed.push(f),
        }
    }
    (ok, failed)
}

/// I = γ̇d / √(σn/ρp) of a paper row (ρp of Table 1).
pub fn paper_inertial_number(row: &str) -> f64 {
    let (_, s, _, gd) = paper_row(row);
    gd / (s / RHO_P).sqrt()
}

/// (x − paper) / se, the distance in standard errors (∞ when se is 0 or undefined).
fn z(x: f64, paper: f64, se: f64) -> f64 {
    if se > 0.0 && se.is_finite() {
        (x - paper) / se
    } else {
        f64::INFINITY
    }
}

/// Consistent with the paper's row: both e and γ̇d within this many standard errors.
pub const CONSISTENT_SE: f64 = 3.0;

/// Tolerances of "passes through the paper's (e, γ̇d)" in the transient series: e within
/// 0.02 (the spread of the paper's loose rows, 1.168–1.198) and γ̇d within 5 %.
pub const PASS_E: f64 = 0.02;
pub const PASS_GD_REL: f64 = 0.05;

fn find<'a>(rs: &'a [VariantResult], id: &str) -> Option<&'a VariantResult> {
    rs.iter().find(|r| r.variant.id == id)
}

/// The sphere's (e, γ̇d) of a result against its paper row: (Δe in se, Δγ̇d in se).
fn zs(r: &VariantResult) -> (f64, f64) {
    let (e, _, _, gd) = paper_row(&r.variant.row);
    let s = &r.summary;
    (
        z(s.void_ratio, e, s.void_ratio_stderr),
        z(s.gamma_dot_d_m_per_s, gd, s.shear_rate_per_s_stderr * s.d_m),
    )
}

fn verdict(r: &VariantResult) -> String {
    let (ze, zg) = zs(r);
    let ok = ze.abs() <= CONSISTENT_SE && zg.abs() <= CONSISTENT_SE;
    format!(
        "{} with row {} (e {:+.1} se, γ̇d {:+.1} se)",
        if ok { "consistent" } else { "not consistent" },
        r.variant.row,
        ze,
        zg
    )
}

/// The section of the paper report (Markdown).
pub fn markdown(
    rs: &[VariantResult],
    failed: &[(String, String)],
    quick: bool,
    wall_s: f64,
    threads: usize,
) -> String {
    let mut m = String::new();
    let push = |m: &mut String, s: String| {
        m.push_str(&s);
        m.push('\n');
    };
    push(
        &mut m,
        "# bagnold paper: the loose rows, hypothesis by hypothesis\n".into(),
    );
    push(
        &mut m,
        format!(
            "`bagnold paper --only loose-rows{}`: {} variants, {:.0} s wall time on {threads} \
             threads. Each is a fresh packing run from strain 0 and averaged over a fixed \
             window (batch means, ± one standard error); e, γ̇d, I and μ = τ/σn are the \
             measurement sphere's, as in the paper's tables. \"Consistent\" means e and γ̇d \
             both within {CONSISTENT_SE} standard errors of the paper's row (the paper gives \
             no errors).{}\n",
            if quick { " --quick" } else { "" },
            rs.len(),
            wall_s,
            if quick {
                " **Quick form: a few strain per variant, not a measurement.**"
            } else {
                ""
            }
        ),
    );
    for (id, msg) in failed {
        push(&mut m, format!("- **{id} failed**: {msg}"));
    }
    push(&mut m, "![e against I](loose-rows.png)\n".into());
    push(&mut m, "## Every variant\n".into());
    push(
        &mut m,
        "| Variant | what | V (m/s) | window | steady | e | γ̇d (m/s) | I | μ | paper row: e, γ̇d, I | Δe (se) | Δγ̇d (se) |".into(),
    );
    push(
        &mut m,
        "|---|---|---|---|---|---|---|---|---|---|---|---|".into(),
    );
    for r in rs {
        let s = &r.summary;
        let (pe, _, _, pgd) = paper_row(&r.variant.row);
        let (ze, zg) = zs(r);
        push(
            &mut m,
            format!(
                "| {} | {} | {:.1} | {:.0}–{:.0} | {} | {:.3} ± {:.3} | {:.3} ± {:.3} | {:.3} | {:.3} | {}: {pe}, {pgd}, {:.3} | {ze:+.1} | {zg:+.1} |",
                r.variant.id,
                r.variant.what,
                s.shear_velocity_m_per_s,
                s.steady_from_strain,
                s.strain,
                s.steady,
                s.void_ratio,
                s.void_ratio_stderr,
                s.gamma_dot_d_m_per_s,
                s.shear_rate_per_s_stderr * s.d_m,
                s.inertial_number,
                s.stress_ratio,
                r.variant.row,
                paper_inertial_number(&r.variant.row),
            ),
        );
    }
    push(
        &mut m,
        "\nToday's 950 Pa loose row is not re-run here: it is Table 2 A of the full \
         `bagnold paper` run (its `report.md`; `docs/paper/report.md` in the repository).\n"
            .into(),
    );

    push(&mut m, "## Measurement region\n".into());
    push(
        &mut m,
        "The same samples measured in each region (\"vol\": each particle counts with the \
         part of its volume inside, as bagnold's sphere; \"ctr\": PFC's convention, whole \
         particles whose centres are inside; slabs by exact slicing, their γ̇ the slope of vx \
         on z over the flow particles whose centres are inside). The bulk γ̇ is the profile's \
         fit over the central half of the gap.\n"
            .into(),
    );
    for r in rs.iter().filter(|r| {
        matches!(
            r.variant.hypothesis,
            Hypothesis::TransientRegion | Hypothesis::Today
        )
    }) {
        let d = r.summary.d_m;
        let (pe, _, _, pgd) = paper_row(&r.variant.row);
        push(
            &mut m,
            format!(
                "**{}** ({}; bulk γ̇d {:.3} ± {:.3} m/s; paper row {}: e {pe}, γ̇d {pgd})\n",
                r.variant.id,
                r.variant.what,
                r.profiles.central_shear_rate_per_s * d,
                r.profiles.central_shear_rate_per_s_stderr * d,
                r.variant.row
            ),
        );
        push(
            &mut m,
            "| region | e | γ̇d (m/s) | Δe (se) | Δγ̇d (se) |".into(),
        );
        push(&mut m, "|---|---|---|---|---|".into());
        for g in &r.regions {
            push(
                &mut m,
                format!(
                    "| {} | {:.3} ± {:.3} | {:.3} ± {:.3} | {:+.1} | {:+.1} |",
                    g.region,
                    g.void_ratio,
                    g.void_ratio_stderr,
                    g.shear_rate_per_s * d,
                    g.shear_rate_per_s_stderr * d,
                    z(g.void_ratio, pe, g.void_ratio_stderr),
                    z(g.shear_rate_per_s * d, pgd, g.shear_rate_per_s_stderr * d),
                ),
            );
        }
        push(&mut m, String::new());
    }

    push(&mut m, "## Transient: e and γ̇d against strain\n".into());
    push(
        &mut m,
        format!(
            "Block means of the sphere's samples, {BLOCK_STRAIN} strain a block (2 for the \
             dense row). \"Passes\" marks a block within {PASS_E} of the paper's e and \
             {:.0} % of its γ̇d.\n",
            100.0 * PASS_GD_REL
        ),
    );
    let series: Vec<&VariantResult> = rs
        .iter()
        .filter(|r| {
            matches!(
                r.variant.hypothesis,
                Hypothesis::TransientRegion | Hypothesis::Today
            ) && r.variant.row != "2E"
        })
        .collect();
    if !series.is_empty() {
        let mut head = "| strain |".to_string();
        let mut rule = "|---|".to_string();
        for r in &series {
            head.push_str(&format!(" {} e | γ̇d |", r.variant.id));
            rule.push_str("---|---|");
        }
        push(&mut m, head);
        push(&mut m, rule);
        let n = series.iter().map(|r| r.series.len()).max().unwrap_or(0);
        for k in 0..n {
            let strain = series
                .iter()
                .find_map(|r| r.series.get(k).map(|b| b.strain))
                .unwrap_or(f64::NAN);
            let mut row = format!("| {strain:.0} |");
            for r in &series {
                match r.series.get(k) {
                    Some(b) => {
                        let (pe, _, _, pgd) = paper_row(&r.variant.row);
                        let pass = (b.void_ratio - pe).abs() <= PASS_E
                            && (b.gamma_dot_d_m_per_s / pgd - 1.0).abs() <= PASS_GD_REL;
                        row.push_str(&format!(
                            " {:.3}{} | {:.3} |",
                            b.void_ratio,
                            if pass { " (passes)" } else { "" },
                            b.gamma_dot_d_m_per_s
                        ));
                    }
                    None => row.push_str(" | |"),
                }
            }
            push(&mut m, row);
        }
        push(&mut m, String::new());
    }

    push(&mut m, "## Findings, one sentence per hypothesis\n".into());
    for line in findings(rs) {
        push(&mut m, format!("- {line}"));
    }
    m
}

/// The block of a series closest to the paper's (e, γ̇d), in units of the pass tolerances.
fn closest(r: &VariantResult) -> Option<(Block, f64)> {
    let (pe, _, _, pgd) = paper_row(&r.variant.row);
    r.series
        .iter()
        .map(|b| {
            let de = (b.void_ratio - pe) / PASS_E;
            let dg = (b.gamma_dot_d_m_per_s / pgd - 1.0) / PASS_GD_REL;
            (*b, (de * de + dg * dg).sqrt())
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// One sentence per hypothesis, from the numbers.
pub fn findings(rs: &[VariantResult]) -> Vec<String> {
    let mut out = Vec::new();
    // Transient.
    let mut t = Vec::new();
    for id in ["t3a-v58", "t2a-v11"] {
        if let Some(r) = find(rs, id) {
            if let Some((b, dist)) = closest(r) {
                t.push(format!(
                    "{id} comes closest to the paper's (e, γ̇d) at strain {:.0} (e {:.3}, γ̇d \
                     {:.3}: {}) and ends at e {:.3} ± {:.3}, γ̇d {:.3}, {}",
                    b.strain,
                    b.void_ratio,
                    b.gamma_dot_d_m_per_s,
                    if dist <= 1.0 {
                        "it passes through it"
                    } else {
                        "outside the tolerances"
                    },
                    r.summary.void_ratio,
                    r.summary.void_ratio_stderr,
                    r.summary.gamma_dot_d_m_per_s,
                    verdict(r)
                ));
            }
        }
    }
    if !t.is_empty() {
        out.push(format!("**Transient, not steady**: {}.", t.join("; ")));
    }
    // Regions.
    let mut g = Vec::new();
    for id in ["t3a-v58", "t2a-v11", "t3a-today"] {
        if let Some(r) = find(rs, id) {
            let (pe, _, _, pgd) = paper_row(&r.variant.row);
            let d = r.summary.d_m;
            let bulk = r.profiles.central_shear_rate_per_s * d;
            let bulk_se = r.profiles.central_shear_rate_per_s_stderr * d;
            if let Some(best) = r.regions.iter().min_by(|a, b| {
                (a.void_ratio - pe)
                    .abs()
                    .total_cmp(&(b.void_ratio - pe).abs())
            }) {
                g.push(format!(
                    "{id}: the region whose e is nearest the paper's {pe} is \"{}\" (e {:.3}, \
                     {:+.1} se; its own γ̇d {:.3}, {:+.1} se; with the bulk γ̇d {:.3}, {:+.1} se \
                     from {pgd})",
                    best.region,
                    best.void_ratio,
                    z(best.void_ratio, pe, best.void_ratio_stderr),
                    best.shear_rate_per_s * d,
                    z(
                        best.shear_rate_per_s * d,
                        pgd,
                        best.shear_rate_per_s_stderr * d
                    ),
                    bulk,
                    z(bulk, pgd, bulk_se),
                ));
            }
        }
    }
    if !g.is_empty() {
        out.push(format!("**Measurement region**: {}.", g.join("; ")));
    }
    for (h, name) in [
        (Hypothesis::Dissipation, "Dissipation"),
        (Hypothesis::Platforms, "Platforms"),
    ] {
        let v: Vec<String> = rs
            .iter()
            .filter(|r| r.variant.hypothesis == h)
            .map(|r| {
                format!(
                    "{} (row {}, V = {} m/s, {} flow particles) gives e {:.3} ± {:.3} at γ̇d \
                     {:.3}: {}",
                    r.variant.what,
                    r.variant.row,
                    r.summary.shear_velocity_m_per_s,
                    r.flow_particles,
                    r.summary.void_ratio,
                    r.summary.void_ratio_stderr,
                    r.summary.gamma_dot_d_m_per_s,
                    verdict(r)
                )
            })
            .collect();
        if !v.is_empty() {
            out.push(format!("**{name}**: {}.", v.join("; ")));
        }
    }
    out.push(
        "**Other PFC3D v4 conventions**: Eq. 1–3 as printed are bagnold's law (Eq. 2c's \
         R̃ = 2R*, no viscous shear force while sliding, Dn ≥ −Fn), and Eq. 3c's only open \
         reading (secant against tangent k) is the 0.784 variant above; the servo \"relative \
         to the green particles\" is not varied here (the lid servo's own tests are in \
         docs/validation.md, \"The lid servo over the plan's windows\")."
            .into(),
    );
    out
}

/// A loose-rows folder's saved results (`loose-rows.json`), for `bagnold paper --replot`.
#[derive(Debug, Deserialize)]
pub struct Saved {
    pub quick: bool,
    pub wall_s: f64,
    pub threads: usize,
    pub variants: Vec<VariantResult>,
    pub failures: Vec<(String, String)>,
}

/// Read a loose-rows folder's `loose-rows.json`.
pub fn load_results(path: &std::path::Path) -> Result<Saved> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::Io(format!("cannot read {}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| {
        Error::Io(format!(
            "{} is not a loose-rows results file: {e}",
            path.display()
        ))
    })
}

/// The results file and the report section, with the chart (feature `charts`).
pub fn write_outputs(
    set: crate::io::ResultSet,
    rs: &[VariantResult],
    failed: &[(String, String)],
    quick: bool,
    wall_s: f64,
    threads: usize,
) -> Result<()> {
    let mut set = set;
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "quick": quick,
        "wall_s": wall_s,
        "threads": threads,
        "variants": rs,
        "failures": failed,
    }))
    .map_err(|e| Error::Io(e.to_string()))?;
    set.write("loose-rows.json", json.as_bytes())?;
    #[cfg(feature = "charts")]
    {
        super::charts::register_font()?;
        super::charts::both(&mut set, "loose-rows", (900, 640), &Chart(rs))?;
    }
    set.write(
        "report.md",
        markdown(rs, failed, quick, wall_s, threads).as_bytes(),
    )?;
    set.finish()
}

/// The chart of e against I.
#[cfg(feature = "charts")]
struct Chart<'a>(&'a [VariantResult]);

#[cfg(feature = "charts")]
impl super::charts::Chart for Chart<'_> {
    fn draw<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> super::charts::Drawn<DB> {
        use plotters::prelude::*;
        root.fill(&WHITE)?;
        // Every point in view: the paper's rows (I 0.26–0.56, e 0.82–1.20) and each
        // variant's sphere and whole-gap values.
        let (mut x_range, mut y_range) = (0.1f64..1.0, 0.75f64..1.35);
        for r in self.0 {
            let i = r.summary.inertial_number;
            if i.is_finite() {
                x_range.end = x_range.end.max(1.05 * i);
            }
            for e in std::iter::once(r.summary.void_ratio)
                .chain(r.regions.iter().map(|g| g.void_ratio))
                .filter(|e| e.is_finite())
            {
                y_range.start = y_range.start.min(e - 0.03);
                y_range.end = y_range.end.max(e + 0.03);
            }
        }
        let mut c = ChartBuilder::on(root)
            .caption("Loose rows: e against I, every variant", ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(x_range, y_range)?;
        c.configure_mesh()
            .x_desc("I = γ̇d / √(σn/ρp)")
            .y_desc("e")
            .label_style(("sans-serif", 16))
            .light_line_style(BLACK.mix(0.08))
            .draw()?;
        let paper = RGBColor(0, 120, 0);
        let rows: Vec<(f64, f64)> = PAPER_TABLE2
            .iter()
            .filter(|r| !matches!(r.0, "D" | "H"))
            .chain(PAPER_TABLE3.iter())
            .map(|r| (r.5 / (r.2 / RHO_P).sqrt(), r.1))
            .collect();
        c.draw_series(rows.iter().map(|&p| {
            EmptyElement::at(p) + Rectangle::new([(-6, -6), (6, 6)], paper.stroke_width(2))
        }))?
        .label("paper, Tables 2–3 (A–C, E–G)")
        .legend(move |(x, y)| {
            Rectangle::new([(x - 5, y - 5), (x + 5, y + 5)], paper.stroke_width(2))
        });
        let style = |h: Hypothesis| match h {
            Hypothesis::Today => (BLACK, "today (paper's model, profiles' V)"),
            Hypothesis::TransientRegion => {
                (RGBColor(0, 90, 200), "paper's model at the paper's γ̇d")
            }
            Hypothesis::Dissipation => (RGBColor(200, 30, 30), "dissipation variants"),
            Hypothesis::Platforms => (RGBColor(150, 60, 170), "platform variants"),
        };
        for h in [
            Hypothesis::Today,
            Hypothesis::TransientRegion,
            Hypothesis::Dissipation,
            Hypothesis::Platforms,
        ] {
            let (col, label) = style(h);
            let pts: Vec<&VariantResult> = self
                .0
                .iter()
                .filter(|r| r.variant.hypothesis == h)
                .collect();
            if pts.is_empty() {
                continue;
            }
            c.draw_series(pts.iter().map(|r| {
                let s = &r.summary;
                let (x, y) = (s.inertial_number, s.void_ratio);
                let ey = s.void_ratio_stderr;
                PathElement::new(vec![(x, y - ey), (x, y + ey)], col.stroke_width(2))
            }))?;
            c.draw_series(pts.iter().map(|r| {
                Circle::new(
                    (r.summary.inertial_number, r.summary.void_ratio),
                    5,
                    col.filled(),
                )
            }))?
            .label(label)
            .legend(move |(x, y)| Circle::new((x, y), 5, col.filled()));
        }
        // The whole-gap e with the sphere's I, for the runs measured in every region.
        let gap: Vec<(f64, f64)> = self
            .0
            .iter()
            .filter(|r| {
                r.variant.hypothesis != Hypothesis::Dissipation
                    && r.variant.hypothesis != Hypothesis::Platforms
            })
            .filter_map(|r| {
                r.regions
                    .iter()
                    .find(|g| g.region.starts_with("gap"))
                    .map(|g| (r.summary.inertial_number, g.void_ratio))
            })
            .collect();
        let col = RGBColor(0, 90, 200);
        c.draw_series(gap.iter().map(|&p| Circle::new(p, 6, col.stroke_width(2))))?
            .label("same runs, whole-gap e")
            .legend(move |(x, y)| Circle::new((x, y), 6, col.stroke_width(2)));
        c.configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        root.present()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each variant's cell and run differ from its baseline's (same row, the paper's
    /// model) in what the variant says and nothing else it does not name.
    #[test]
    fn variants_differ_as_configured() {
        for quick in [true, false] {
            let p = plan(quick);
            let base = |row: &str| {
                let id = match row {
                    "2A" => "t2a-v11",
                    "2E" => "t2e-today",
                    _ => "t3a-v58",
                };
                resolve(p.iter().find(|v| v.id == id).unwrap())
                    .unwrap()
                    .cell_spec()
            };
            for v in &p {
                let s = resolve(v).unwrap().cell_spec();
                let b = base(&v.row);
                let (m, bm) = (&s.material, &b.material);
                match v.id.as_str() {
                    "t3a-eq3c-secant" => assert_ne!(m.damping, bm.damping),
                    "t3a-eps0.85" => assert_eq!(m.restitution, 0.85),
                    "t3a-eps0.9" => assert_eq!(m.restitution, 0.9),
                    "t3a-eps0.93" => assert_eq!(m.restitution, 0.93),
                    "t3a-platform-undamped" => assert!(s.platforms.undamped),
                    "t3a-platform-mono" => assert!(s.platforms.monodisperse),
                    "t3a-platform-10x10" => {
                        assert_eq!(s.platforms.lattice, Some([10, 10]));
                        assert_eq!(s.particles - 200, b.particles - 162, "flow count kept");
                    }
                    "t3a-platform-7x7" => {
                        assert_eq!(s.platforms.lattice, Some([7, 7]));
                        assert_eq!(s.particles - 98, b.particles - 162, "flow count kept");
                    }
                    "t3a-platform-frozen" | "t2a-platform-frozen" | "t2e-platform-frozen" => {
                        let f = s.platforms.frozen.expect("frozen platforms");
                        assert_eq!(f.depth_d, 1.0);
                        assert!(f.after_strain < v.window.0, "frozen before the window");
                        assert_eq!(s.particles, b.particles + FROZEN_EXTRA);
                    }
                    "t3a-local-damping" | "t2e-local-damping" => {
                        assert_eq!(s.model.local_damping, 0.7)
                    }
                    "t3a-today" => assert_eq!(s.shear_velocity_m_per_s, 118.0),
                    _ => {}
                }
                // Everything else as the baseline: blank out the variant's own fields.
                let mut s2 = s.clone();
                s2.material = b.material;
                s2.platforms = b.platforms;
                s2.particles = b.particles;
                s2.shear_velocity_m_per_s = b.shear_velocity_m_per_s;
                s2.model = b.model;
                assert_eq!(s2, b, "{}: differs beyond its own change", v.id);
                if v.hypothesis != Hypothesis::Today {
                    assert_eq!(
                        s.shear_velocity_m_per_s, b.shear_velocity_m_per_s,
                        "{}",
                        v.id
                    );
                }
            }
            let ids: std::collections::HashSet<_> = p.iter().map(|v| &v.id).collect();
            assert_eq!(ids.len(), p.len(), "ids unique");
        }
    }

    /// On the fresh packing (no contacts needed for e and γ̇), the regions agree where they
    /// must: the largest volume-weighted sphere is the run's sphere, and the cell's e is
    /// A h / V_flow − 1 exactly.
    #[test]
    fn regions_of_a_fresh_cell() {
        let v = plan(true).into_iter().find(|v| v.id == "t3a-v58").unwrap();
        let prof = resolve(&v).unwrap();
        let mut cell = ShearCell::new(&prof.cell_spec()).unwrap();
        cell.sim.ensure_contacts().unwrap();
        let r = regions(&cell).unwrap();
        let get = |n: &str| r.iter().find(|x| x.0 == n).unwrap();
        let s = sample_with(
            &cell,
            &crate::measure::SpherePlacement::default().resolve(&cell),
            false,
        )
        .unwrap();
        // Same function, same inputs: equal to round-off.
        assert_eq!(get("sphere largest, vol").1, s.void_ratio);
        let (h, c) = (&cell.sim.particles.hot, &cell.sim.particles.cold);
        let v_flow: f64 = (0..cell.sim.particles.len())
            .filter(|&i| c.group[i] == FLOW)
            .map(|i| crate::measure::geometry::sphere_volume_m3(c.radius[i]))
            .sum();
        let _ = h;
        let e_cell = cell.area() * cell.height() / v_flow - 1.0;
        // The slicing sums caps: equal to 1e-12 relative (every flow particle lies between
        // the platforms' centre planes).
        let got = get("cell (platform centres)").1;
        assert!((got / e_cell - 1.0).abs() < 1e-12, "{got} vs {e_cell}");
        // The initial packing has a linear profile from −V to 0: the slabs' γ̇ is V/h
        // within the 1 % noise of the start (tolerance 10 %, a few hundred particles).
        let vh = cell.spec.shear_velocity_m_per_s / cell.height();
        let g = get("gap (platform tops)").2;
        assert!((g / vh - 1.0).abs() < 0.1, "{g} vs {vh}");
    }
}
