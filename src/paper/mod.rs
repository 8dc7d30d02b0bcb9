//! The seed paper's experiments as one plan (`bagnold paper`): Tables 2 and 3, Figures 3,
//! 4 and 5, and the cell-size check, each state point a steady shear-cell run.
//!
//! The plan is a tree of state points. A root starts from a fresh packing (a built-in
//! profile of `profiles/`, with overrides); a child continues from its parent's final
//! state, changed in one of two ways:
//! - a new diameter: the state rescaled in d ([`ShearCell::rescaled`]), which the
//!   dynamics do not see (the paper's collapse, Tables 2 and 3) — the quick plan's 1 cm
//!   and 1 mm rows;
//! - a new target stress with V scaled by √(σ/σ_parent), Bagnold's scaling (σ ∝ ρ d² γ̇²
//!   for rigid grains) — used for dense states only, which settle in a few strain. A
//!   loose state continued at another stress first dilates and then compacts for
//!   ≈ 200 strain, as slowly as a fresh packing (measured: e = 1.45 sixty strain after a
//!   step from 25 to 8.7 kPa), so loose points are roots of their own.
//!
//! A point with a target void ratio is searched for with [`target_void_ratio`]. Children
//! run in parallel on the rayon pool; each point's result depends only on its path from
//! the root, so the report is the same on any number of threads.
//!
//! `quick` trims the plan: the 1 cm and 1 mm rows rescaled from the 4 cm state, shorter
//! windows, five Figure 4 points, one trial per state point (its e is reported against
//! the target, within ±0.02 counted as converged).

pub mod charts;
pub mod figures;
pub mod report;

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scene::shear_cell::ShearCell;
use crate::shear::profile;
use crate::shear::run::{run_to_steady, RunSettings, Summary};
use crate::shear::target::{target_void_ratio, TargetSettings};

/// Which table or figure a point belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Group {
    /// Table 2, rows A–C (950 Pa, e ≈ 1.18).
    Table2Loose,
    /// Table 2, rows E–G (950 Pa, e ≈ 0.826).
    Table2Dense,
    /// Table 3, rows A–C (25 kPa, e ≈ 1.175).
    Table3,
    /// Figure 4: 4 cm particles at e ≈ 1.175 from 1 to 75 kPa.
    Figure4,
    /// Figure 3: 1 mm particles at the paper's four void ratios.
    Figure3,
    /// The same state point in the 912-, 641- and 552-particle cells.
    CellSize,
}

/// How a point's shear velocity is chosen.
#[derive(Clone, Copy, Debug)]
pub enum Velocity {
    /// The starting profile's V (roots) or the parent's (children).
    Inherit,
    /// V_parent √(σ / σ_parent): Bagnold's collisional scaling.
    Bagnold,
}

/// Where a point starts.
#[derive(Clone, Debug)]
pub enum Start {
    /// A fresh packing from a built-in profile, with `key=value` overrides.
    Fresh {
        profile: &'static str,
        overrides: Vec<String>,
    },
    /// The parent's final state, with the changes of the point.
    Continue,
}

/// One state point of the plan.
#[derive(Clone, Debug)]
pub struct Point {
    pub id: String,
    pub group: Group,
    pub start: Start,
    pub d_m: Option<f64>,
    pub sigma_n_pa: Option<f64>,
    pub velocity: Velocity,
    /// Target void ratio and tolerance, with the most trials allowed.
    pub target: Option<(f64, f64, usize)>,
    /// Run rules; strains are counted from the point's start.
    pub run: RunSettings,
    /// Run rules of target trials after the first (strains from each trial's start).
    pub retrial: RunSettings,
    pub children: Vec<Point>,
}

/// A point's measured result.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PointResult {
    pub id: String,
    pub group: Group,
    /// "fresh packing (profile)" or "from <parent>": how the point started.
    pub origin: String,
    pub d_m: f64,
    pub particles: usize,
    pub target_void_ratio: Option<f64>,
    pub trials: usize,
    pub converged: Option<bool>,
    /// (V m/s, e) of each trial of a targeted point.
    #[serde(default)]
    pub trial_path: Vec<(f64, f64)>,
    pub summary: Summary,
    pub wall_s: f64,
}

/// Built-in starting profiles (the files of `profiles/`, compiled in).
fn builtin(name: &str) -> Result<&'static str> {
    Ok(match name {
        "table2-a" => include_str!("../../profiles/table2-a.toml"),
        "table2-b" => include_str!("../../profiles/table2-b.toml"),
        "table2-c" => include_str!("../../profiles/table2-c.toml"),
        "table2-e" => include_str!("../../profiles/table2-e.toml"),
        "table2-f" => include_str!("../../profiles/table2-f.toml"),
        "table2-g" => include_str!("../../profiles/table2-g.toml"),
        "table3-a" => include_str!("../../profiles/table3-a.toml"),
        "table3-b" => include_str!("../../profiles/table3-b.toml"),
        "table3-c" => include_str!("../../profiles/table3-c.toml"),
        other => {
            return Err(Error::invalid(
                "paper profile",
                other,
                "one of table2-a..c, table2-e..g, table3-a..c",
            ))
        }
    })
}

/// Run rules over a fixed window: settle, then average over `window` strain (batch
/// means), never stopping early (the tolerances cannot be met by chance on a short,
/// correlated window; see `profiles/table3-a.toml`).
pub fn window(settle: f64, window: f64, sample_every: f64) -> RunSettings {
    RunSettings {
        sample_every_strain: sample_every,
        min_strain: settle,
        max_strain: settle + window,
        tol_shear_rate_rel: 1e-9,
        tol_void_ratio_rel: 1e-9,
        ..RunSettings::default()
    }
}

/// The Figure 4 stresses: `n` log-spaced values from 1 kPa to 75 kPa.
pub fn figure4_stresses(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| 1000.0 * 75f64.powf(k as f64 / (n - 1) as f64))
        .collect()
}

/// Lateral cell size (in d) holding `particles` in all, at the seed cell's number of
/// flow particles per unit area (750 over 9d × 9d) and a square platform lattice of
/// round(L) × round(L) per side.
pub fn cell_side_d(particles: usize) -> f64 {
    let per_area = 750.0 / 81.0;
    let (mut lo, mut hi) = (1.0f64, 100.0f64);
    for _ in 0..100 {
        let l = 0.5 * (lo + hi);
        let n = per_area * l * l + 2.0 * l.round() * l.round();
        if n < particles as f64 {
            lo = l;
        } else {
            hi = l;
        }
    }
    0.5 * (lo + hi)
}

fn fresh(profile: &'static str, overrides: &[String]) -> Start {
    Start::Fresh {
        profile,
        overrides: overrides.to_vec(),
    }
}

fn point(id: &str, group: Group, start: Start, run: RunSettings) -> Point {
    Point {
        id: id.into(),
        group,
        start,
        d_m: None,
        sigma_n_pa: None,
        velocity: Velocity::Inherit,
        target: None,
        run,
        retrial: run,
        children: vec![],
    }
}

/// Target void ratios of the paper (Tables 2, 3; Figure 3's four states).
pub const E_LOOSE_T2: f64 = 1.18;
pub const E_LOOSE: f64 = 1.175;
pub const E_DENSE: f64 = 0.826;
/// The loose reference state: V = 118 m/s gives e ≈ 1.175 at 25 kPa
/// (`profiles/table3-a.toml`); other stresses start from V scaled by √(σ / 25 kPa).
const V_LOOSE_25K: f64 = 118.0;
/// First V guesses at 950 Pa for Figure 3's intermediate void ratios, from trials of
/// the quick run (fresh 1 mm packings, strain 180–240: e = 0.958 at V = 9, above 1.004
/// at 13.5, 1.058 at 16).
const V_GUESS: [(f64, f64); 2] = [(0.984, 11.0), (1.07, 16.0)];
/// Figure 3's stresses (Pa): around the 950 Pa of Savage & Sayed's tests.
const FIG3_SIGMA: [f64; 3] = [475.0, 950.0, 1900.0];
/// Overlap limit for the loose states above 25 kPa: platform impacts at V ≈ 150–200 m/s
/// overlap past 0.2 of the smaller radius (measured: the 75 kPa point stops at 0.201),
/// where Hertz theory is stretched; the report shows the largest overlap of each point.
const HIGH_STRESS_OVERLAP: f64 = 0.35;

/// The whole plan; `quick` is the reduced one.
///
/// Loose states (e ≈ 1.18) start from fresh packings, one per stress: the packing
/// compacts for ≈ 200 strain whatever the start (a state continued from another stress
/// first dilates and then compacts as slowly, measured), so only the diameter is changed
/// on a running state. Dense states settle in a few strain and are continued.
pub fn plan(quick: bool) -> Vec<Point> {
    let (tol, trials) = if quick { (0.02, 1) } else { (0.005, 3) };
    let loose = |settle: f64, w: f64| window(settle, w, if quick { 0.2 } else { 0.25 });
    let dense = |settle: f64, w: f64| window(settle, w, 0.05);
    // A fresh loose packing: settle, then average; a retrial continues for less.
    let loose_first = if quick {
        loose(180.0, 60.0)
    } else {
        loose(250.0, 150.0)
    };
    let loose_retrial = loose(60.0, 100.0);
    let (c_settle, c_win) = if quick { (10.0, 40.0) } else { (20.0, 100.0) };
    let dense_first = if quick {
        dense(4.0, 8.0)
    } else {
        dense(4.0, 36.0)
    };
    let (d_settle, d_win) = if quick { (2.0, 6.0) } else { (4.0, 20.0) };

    let with = |mut p: Point, f: &dyn Fn(&mut Point)| {
        f(&mut p);
        p
    };
    // A fresh loose packing of diameter d at σ, V from Bagnold scaling of V_LOOSE_25K.
    let loose_root = |id: String, group: Group, d: f64, sigma: f64, v: f64, e: Option<f64>| {
        let mut over = vec![
            format!("particles.d_m={d}"),
            format!("drive.sigma_n_pa={sigma}"),
            format!("drive.shear_velocity_m_per_s={v}"),
        ];
        if sigma > 25_000.0 {
            over.push(format!("time.max_overlap_ratio={HIGH_STRESS_OVERLAP}"));
        }
        with(
            point(&id, group, fresh("table3-a", &over), loose_first),
            &|p| {
                p.target = e.map(|e| (e, tol, trials));
                p.retrial = loose_retrial;
            },
        )
    };
    let bagnold_v = |sigma: f64| V_LOOSE_25K * (sigma / 25_000.0).sqrt();
    let rescale = |id: &str, group: Group, d: f64, rs: RunSettings| {
        with(point(id, group, Start::Continue, rs), &|p| p.d_m = Some(d))
    };
    let dense_point =
        |id: String, group: Group, sigma: Option<f64>, v: Velocity, e: Option<f64>| {
            with(
                point(&id, group, Start::Continue, dense(d_settle, d_win)),
                &|p| {
                    p.sigma_n_pa = sigma;
                    p.velocity = v;
                    p.target = e.map(|e| (e, tol, trials));
                },
            )
        };
    let target = |e: f64| if quick { None } else { Some(e) };

    let mut roots = Vec::new();
    // Table 2 A–C and Table 3 A–C: the 4 cm row fresh; in quick, B and C rescaled from it.
    for (prefix, group, sigma, e) in [
        ("table2", Group::Table2Loose, 950.0, E_LOOSE_T2),
        ("table3", Group::Table3, 25_000.0, E_LOOSE),
    ] {
        let v = if sigma == 950.0 { 23.5 } else { V_LOOSE_25K };
        let rows = [("a", 0.04), ("b", 0.01), ("c", 0.001)];
        if quick {
            let mut a = loose_root(format!("{prefix}-a"), group, 0.04, sigma, v, None);
            a.children = rows[1..]
                .iter()
                .map(|(r, d)| rescale(&format!("{prefix}-{r}"), group, *d, loose(c_settle, c_win)))
                .collect();
            roots.push(a);
        } else {
            for (r, d) in rows {
                roots.push(loose_root(
                    format!("{prefix}-{r}"),
                    group,
                    d,
                    sigma,
                    v,
                    Some(e),
                ));
            }
        }
    }
    // Figure 4: 4 cm at e ≈ 1.175 from 1 to 75 kPa (with Table 3 A at 25 kPa).
    let n4 = if quick { 4 } else { 8 };
    for sigma in figure4_stresses(n4) {
        roots.push(loose_root(
            format!("fig4-{sigma:.0}Pa"),
            Group::Figure4,
            0.04,
            sigma,
            bagnold_v(sigma),
            target(E_LOOSE),
        ));
    }
    // Table 2 E–G: the dense 4 cm row fresh, the others rescaled (quick) or fresh.
    let mut t2e = with(
        point(
            "table2-e",
            Group::Table2Dense,
            fresh("table2-e", &[]),
            dense_first,
        ),
        &|p| p.target = target(E_DENSE).map(|e| (e, tol, trials)),
    );
    let mut t2g = if quick {
        rescale(
            "table2-g",
            Group::Table2Dense,
            0.001,
            dense(d_settle, d_win),
        )
    } else {
        with(
            point(
                "table2-g",
                Group::Table2Dense,
                fresh("table2-g", &[]),
                dense_first,
            ),
            &|p| p.target = Some((E_DENSE, tol, trials)),
        )
    };
    // Figure 3, dense: the 1 mm row at the other stresses, V by Bagnold scaling, targeted.
    t2g.children = FIG3_SIGMA
        .iter()
        .filter(|&&s| s != 950.0 && (!quick || s > 950.0))
        .map(|&s| {
            dense_point(
                format!("fig3-e{E_DENSE}-{s:.0}Pa"),
                Group::Figure3,
                Some(s),
                Velocity::Bagnold,
                Some(E_DENSE),
            )
        })
        .collect();
    if quick {
        t2e.children = vec![
            rescale("table2-f", Group::Table2Dense, 0.01, dense(d_settle, d_win)),
            t2g,
        ];
        roots.push(t2e);
    } else {
        roots.push(t2e);
        roots.push(with(
            point(
                "table2-f",
                Group::Table2Dense,
                fresh("table2-f", &[]),
                dense_first,
            ),
            &|p| p.target = Some((E_DENSE, tol, trials)),
        ));
        roots.push(t2g);
    }
    // Figure 3, loose and intermediate: fresh 1 mm packings (Table 2 C is the e = 1.18,
    // 950 Pa point).
    let fig3_sigma: Vec<f64> = if quick {
        vec![950.0]
    } else {
        FIG3_SIGMA.to_vec()
    };
    for (e, v950) in [(E_LOOSE, 23.5), V_GUESS[0], V_GUESS[1]] {
        for &s in &fig3_sigma {
            if e == E_LOOSE && s == 950.0 {
                continue;
            }
            roots.push(loose_root(
                format!("fig3-e{e}-{s:.0}Pa"),
                Group::Figure3,
                0.001,
                s,
                v950 * (s / 950.0).sqrt(),
                Some(e),
            ));
        }
    }
    // Cell size: the dense state point in the smaller cells (912: Table 2 E).
    for n in [641usize, 552] {
        let l = cell_side_d(n);
        roots.push(point(
            &format!("cell-{n}"),
            Group::CellSize,
            fresh(
                "table2-e",
                &[
                    format!("cell.particles={n}"),
                    format!("cell.lx_d={l}"),
                    format!("cell.ly_d={l}"),
                ],
            ),
            dense_first,
        ));
    }
    roots
}

/// Keep only the points `keep` selects and the ancestors they need.
pub fn prune(points: Vec<Point>, keep: &dyn Fn(&Point) -> bool) -> Vec<Point> {
    points
        .into_iter()
        .filter_map(|mut p| {
            p.children = prune(std::mem::take(&mut p.children), keep);
            (keep(&p) || !p.children.is_empty()).then_some(p)
        })
        .collect()
}

/// The points behind Figure 4 (and so Figure 5): its own and the 4 cm Table 3 row.
pub fn is_figure4(p: &Point) -> bool {
    p.group == Group::Figure4 || p.id == "table3-a"
}

/// Count the points of a plan (for progress).
pub fn count(points: &[Point]) -> usize {
    points.iter().map(|p| 1 + count(&p.children)).sum()
}

/// A point that could not be run (and the points that continue from it, skipped).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Failure {
    pub id: String,
    pub message: String,
    pub skipped: Vec<String>,
}

/// What a plan produced.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Outcome {
    pub results: Vec<PointResult>,
    pub failures: Vec<Failure>,
}

fn ids(points: &[Point], out: &mut Vec<String>) {
    for p in points {
        out.push(p.id.clone());
        ids(&p.children, out);
    }
}

/// Run the plan. `on_done` sees each point as it finishes (from any worker thread). A
/// point that fails (an unstable run, say) is reported with its error, its children are
/// skipped, and the rest of the plan goes on.
pub fn execute(points: &[Point], on_done: &(dyn Fn(&PointResult) + Sync)) -> Outcome {
    let parts: Vec<Outcome> = points
        .par_iter()
        .map(|p| execute_point(p, None, on_done))
        .collect();
    let mut out = Outcome::default();
    for o in parts {
        out.results.extend(o.results);
        out.failures.extend(o.failures);
    }
    out
}

fn execute_point(
    p: &Point,
    parent: Option<(&ShearCell, &PointResult)>,
    on_done: &(dyn Fn(&PointResult) + Sync),
) -> Outcome {
    match run_point(p, parent) {
        Ok((cell, result)) => {
            on_done(&result);
            let kids: Vec<Outcome> = p
                .children
                .par_iter()
                .map(|c| execute_point(c, Some((&cell, &result)), on_done))
                .collect();
            let mut out = Outcome {
                results: vec![result],
                failures: vec![],
            };
            for k in kids {
                out.results.extend(k.results);
                out.failures.extend(k.failures);
            }
            out
        }
        Err(e) => {
            let mut skipped = Vec::new();
            ids(&p.children, &mut skipped);
            Outcome {
                results: vec![],
                failures: vec![Failure {
                    id: p.id.clone(),
                    message: e.to_string(),
                    skipped,
                }],
            }
        }
    }
}

fn run_point(
    p: &Point,
    parent: Option<(&ShearCell, &PointResult)>,
) -> Result<(ShearCell, PointResult)> {
    let wall = Instant::now();
    let (mut cell, origin) = match (&p.start, parent) {
        (Start::Fresh { profile, overrides }, _) => {
            let prof = profile::parse(builtin(profile)?, overrides)?;
            let over = if overrides.is_empty() {
                String::new()
            } else {
                format!(" with {}", overrides.join(", "))
            };
            (
                ShearCell::new(&prof.cell_spec())?,
                format!("fresh packing (profiles/{profile}.toml{over})"),
            )
        }
        (Start::Continue, Some((c, r))) => {
            let mut c = match p.d_m {
                Some(d) if d != c.spec.d_m => c.rescaled(d)?,
                _ => c.clone(),
            };
            let sigma_old = c.target_sigma_pa;
            if let Some(sigma) = p.sigma_n_pa {
                c.set_target_stress(sigma)?;
            }
            let v_old = c.spec.shear_velocity_m_per_s;
            let v = match p.velocity {
                Velocity::Inherit => v_old,
                Velocity::Bagnold => v_old * (c.target_sigma_pa / sigma_old).sqrt(),
            };
            c.set_shear_velocity(v)?;
            let how = match (p.d_m, p.sigma_n_pa) {
                (Some(d), _) => format!("{} rescaled to d = {d} m", r.id),
                (None, Some(s)) => format!("{} at {s:.0} Pa", r.id),
                _ => r.id.clone(),
            };
            (c, format!("from {how}"))
        }
        (Start::Continue, None) => {
            return Err(Error::Config(format!(
                "paper point {} continues from a parent but is a root",
                p.id
            )))
        }
    };
    let mut run = p.run;
    run.min_strain += cell.strain;
    run.max_strain += cell.strain;
    let (summary, trials, converged, trial_path) = match p.target {
        Some((e, tol, max_trials)) => {
            let t = TargetSettings {
                void_ratio: e,
                tolerance: tol,
                max_trials,
                retrial: Some(p.retrial),
            };
            let r = target_void_ratio(&mut cell, &run, &t, |_| {})?;
            let path = r
                .trials
                .iter()
                .map(|t| (t.shear_velocity_m_per_s, t.void_ratio))
                .collect();
            (r.summary, r.trials.len(), Some(r.converged), path)
        }
        None => (
            run_to_steady(&mut cell, &run, |_, _| {})?.0,
            1,
            None,
            vec![],
        ),
    };
    let result = PointResult {
        id: p.id.clone(),
        group: p.group,
        origin,
        d_m: cell.spec.d_m,
        particles: cell.sim.particles.len(),
        target_void_ratio: p.target.map(|t| t.0),
        trials,
        converged,
        trial_path,
        summary,
        wall_s: wall.elapsed().as_secs_f64(),
    };
    Ok((cell, result))
}

/// What `results.json` holds: the run's settings and its outcome.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Saved {
    pub quick: bool,
    pub wall_s: f64,
    pub threads: usize,
    pub points: Vec<PointResult>,
    pub failures: Vec<Failure>,
}

/// Read a `results.json` written by [`write_outputs`].
pub fn load_results(path: &std::path::Path) -> Result<Saved> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::Io(format!("cannot read {}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| {
        Error::Config(format!(
            "{} is not a bagnold paper results.json: {e}",
            path.display()
        ))
    })
}

/// Write `report.md`, the CSVs, `results.json` and the charts into `dir` (each file
/// atomically); returns the analysis behind them.
pub fn write_outputs(
    dir: &std::path::Path,
    outcome: &Outcome,
    quick: bool,
    wall_s: f64,
    threads: usize,
) -> Result<report::Analysis> {
    use crate::io::write_atomic;
    std::fs::create_dir_all(dir).map_err(|e| Error::Io(format!("{}: {e}", dir.display())))?;
    let results = &outcome.results;
    let a = report::analyse(results);
    for (name, text) in report::csv_files(results, &a) {
        write_atomic(&dir.join(name), text.as_bytes())?;
    }
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "quick": quick,
        "wall_s": wall_s,
        "threads": threads,
        "analysis": &a,
        "points": results,
        "failures": &outcome.failures,
    }))
    .map_err(|e| Error::Io(e.to_string()))?;
    write_atomic(&dir.join("results.json"), json.as_bytes())?;
    charts::draw_all(dir, results, &a)?;
    let md = report::markdown(outcome, &a, quick, wall_s, threads)?;
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figure4_stresses_span_1_to_75_kpa_log_spaced() {
        let s = figure4_stresses(8);
        assert!((s[0] - 1000.0).abs() < 1e-9 && (s[7] - 75_000.0).abs() < 1e-6);
        let r = s[1] / s[0];
        assert!(s.windows(2).all(|w| (w[1] / w[0] / r - 1.0).abs() < 1e-12));
    }

    #[test]
    fn cell_side_reproduces_the_seed_cell() {
        // 9d × 9d holds 750 flow + 2 × 81 platform particles = 912.
        assert!(
            (cell_side_d(912) - 9.0).abs() < 0.01,
            "{}",
            cell_side_d(912)
        );
        assert!(
            (cell_side_d(552) - 7.0).abs() < 0.05,
            "{}",
            cell_side_d(552)
        );
    }

    #[test]
    fn plans_have_every_group_and_quick_is_smaller() {
        for quick in [true, false] {
            let p = plan(quick);
            let mut groups = vec![];
            fn walk(p: &[Point], g: &mut Vec<Group>) {
                for x in p {
                    g.push(x.group);
                    walk(&x.children, g);
                }
            }
            walk(&p, &mut groups);
            for g in [
                Group::Table2Loose,
                Group::Table2Dense,
                Group::Table3,
                Group::Figure4,
                Group::Figure3,
                Group::CellSize,
            ] {
                assert!(groups.contains(&g), "quick={quick}: no {g:?}");
            }
            let f4 = groups.iter().filter(|g| **g == Group::Figure4).count();
            assert!(f4 >= if quick { 4 } else { 8 }, "{f4} Figure 4 points");
        }
        assert!(count(&plan(true)) < count(&plan(false)));
    }
}
