//! The plan: every experiment's state points, one builder per experiment, and the
//! selections on a plan (pruning, counting).
//!
//! [`plan`] lists the roots in a fixed order (the order of the report's "every point"
//! table): Table 2 A–C, Table 3 A–C, Figure 4, Table 2 E–G (with Figure 3's dense points
//! continued from its 1 mm row), Figure 3's loose and intermediate points, the cell-size
//! check.

use super::published::{E_DENSE, E_LOOSE, E_LOOSE_T2};
use super::{Group, Point, Start, Velocity};
use crate::scene::shear_cell::ShearCellSpec;
use crate::shear::profile::Profile;
use crate::shear::run::RunSettings;

/// The servo law of every fresh packing in the plan and the loose rows' variants (unless a
/// point's profile sets its own): the lid's momentum relaxes within one strain unit under
/// the drag σn·A/V, by a lighter law mass min(M, c·h0/V) (`drive.servo_inertia_strain`,
/// [`crate::scene::shear_cell::servo`]). With the platform's mass M the lid relaxes over
/// ≈ 32 strain units in the loose states, a third of a window, and 6 of the plan's 20 loose
/// windows missed the target by more than 1 % (docs/validation.md, "The lid servo over the
/// plan's windows"). The dense states (M/c ≈ 0.5 strain units) keep M, bit for bit.
pub const SERVO_INERTIA_STRAIN: f64 = 1.0;

/// A fresh point's cell: its profile's, with the plan's servo law
/// ([`SERVO_INERTIA_STRAIN`]) where the profile leaves `drive.servo_inertia_strain` unset.
pub fn point_spec(prof: &Profile) -> ShearCellSpec {
    let mut s = prof.cell_spec();
    s.servo_inertia_strain.get_or_insert(SERVO_INERTIA_STRAIN);
    s
}

/// The loose reference state: V = 118 m/s gives e ≈ 1.175 at 25 kPa
/// (`profiles/table3-a.toml`); other stresses start from V scaled by √(σ / 25 kPa).
const V_LOOSE_25K: f64 = 118.0;
/// The loose state at 950 Pa: V = 23.5 m/s gives e ≈ 1.18 (`profiles/table2-a.toml`).
const V_LOOSE_950: f64 = 23.5;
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

/// What the builders share: the quick or full plan's targeting and run rules.
struct Rules {
    quick: bool,
    /// Target tolerance on e and the most trials of a targeted point.
    tol: f64,
    trials: usize,
    /// A fresh loose packing: settle, then average.
    loose_first: RunSettings,
    /// A loose target retrial: continues for less.
    loose_retrial: RunSettings,
    /// A loose state rescaled in d.
    loose_continued: RunSettings,
    /// A fresh dense packing.
    dense_first: RunSettings,
    /// A dense state rescaled in d or continued at another stress.
    dense_continued: RunSettings,
}

impl Rules {
    fn new(quick: bool) -> Rules {
        let (tol, trials) = if quick { (0.02, 1) } else { (0.005, 3) };
        let loose = |settle: f64, w: f64| window(settle, w, if quick { 0.2 } else { 0.25 });
        let dense = |settle: f64, w: f64| window(settle, w, 0.05);
        let (c_settle, c_win) = if quick { (10.0, 40.0) } else { (20.0, 100.0) };
        let (d_settle, d_win) = if quick { (2.0, 6.0) } else { (4.0, 20.0) };
        Rules {
            quick,
            tol,
            trials,
            loose_first: if quick {
                loose(180.0, 60.0)
            } else {
                loose(250.0, 150.0)
            },
            loose_retrial: loose(60.0, 100.0),
            loose_continued: loose(c_settle, c_win),
            dense_first: if quick {
                dense(4.0, 8.0)
            } else {
                dense(4.0, 36.0)
            },
            dense_continued: dense(d_settle, d_win),
        }
    }

    /// A target void ratio with the plan's tolerance and trials.
    fn targeted(&self, e: Option<f64>) -> Option<(f64, f64, usize)> {
        e.map(|e| (e, self.tol, self.trials))
    }

    /// A target searched for in the full plan only (the quick one runs at the first V).
    fn full_only(&self, e: f64) -> Option<f64> {
        if self.quick {
            None
        } else {
            Some(e)
        }
    }

    /// A fresh loose packing of diameter d at σ and V, targeted at `e` if given.
    fn loose_root(
        &self,
        id: String,
        group: Group,
        d: f64,
        sigma: f64,
        v: f64,
        e: Option<f64>,
    ) -> Point {
        let mut over = vec![
            format!("particles.d_m={d}"),
            format!("drive.sigma_n_pa={sigma}"),
            format!("drive.shear_velocity_m_per_s={v}"),
        ];
        if sigma > 25_000.0 {
            over.push(format!("time.max_overlap_ratio={HIGH_STRESS_OVERLAP}"));
        }
        Point {
            target: self.targeted(e),
            retrial: self.loose_retrial,
            ..point(&id, group, fresh("table3-a", &over), self.loose_first)
        }
    }

    /// A fresh dense packing from the built-in profile of the same name, targeted at `e`
    /// if given.
    fn dense_root(&self, profile: &'static str, group: Group, e: Option<f64>) -> Point {
        Point {
            target: self.targeted(e),
            ..point(profile, group, fresh(profile, &[]), self.dense_first)
        }
    }
}

/// The parent's state rescaled to diameter `d`.
fn rescale(id: &str, group: Group, d: f64, run: RunSettings) -> Point {
    Point {
        d_m: Some(d),
        ..point(id, group, Start::Continue, run)
    }
}

/// V from Bagnold scaling of the 25 kPa loose state.
fn bagnold_v(sigma: f64) -> f64 {
    V_LOOSE_25K * (sigma / 25_000.0).sqrt()
}

/// The whole plan; `quick` is the reduced one.
///
/// Loose states (e ≈ 1.18) start from fresh packings, one per stress: the packing
/// compacts for ≈ 200 strain whatever the start (a state continued from another stress
/// first dilates and then compacts as slowly, measured), so only the diameter is changed
/// on a running state. Dense states settle in a few strain and are continued.
pub fn plan(quick: bool) -> Vec<Point> {
    let r = Rules::new(quick);
    let mut roots = Vec::new();
    roots.extend(table2_loose(&r));
    roots.extend(table3(&r));
    roots.extend(figure4(&r));
    roots.extend(table2_dense(&r, figure3_dense(&r)));
    roots.extend(figure3_fresh(&r));
    roots.extend(cell_size(&r));
    roots
}

/// Table 2 A–C: 950 Pa, e ≈ 1.18.
fn table2_loose(r: &Rules) -> Vec<Point> {
    loose_rows(
        r,
        "table2",
        Group::Table2Loose,
        950.0,
        V_LOOSE_950,
        E_LOOSE_T2,
    )
}

/// Table 3 A–C: 25 kPa, e ≈ 1.175.
fn table3(r: &Rules) -> Vec<Point> {
    loose_rows(r, "table3", Group::Table3, 25_000.0, V_LOOSE_25K, E_LOOSE)
}

/// A loose table's rows A–C (4 cm, 1 cm, 1 mm): each fresh and targeted; in quick, the
/// 4 cm row fresh and untargeted, B and C rescaled from it.
fn loose_rows(r: &Rules, prefix: &str, group: Group, sigma: f64, v: f64, e: f64) -> Vec<Point> {
    let rows = [("a", 0.04), ("b", 0.01), ("c", 0.001)];
    if r.quick {
        let mut a = r.loose_root(format!("{prefix}-a"), group, 0.04, sigma, v, None);
        a.children = rows[1..]
            .iter()
            .map(|(row, d)| rescale(&format!("{prefix}-{row}"), group, *d, r.loose_continued))
            .collect();
        vec![a]
    } else {
        rows.iter()
            .map(|(row, d)| r.loose_root(format!("{prefix}-{row}"), group, *d, sigma, v, Some(e)))
            .collect()
    }
}

/// Figure 4: 4 cm at e ≈ 1.175 from 1 to 75 kPa (with Table 3 A at 25 kPa), V by
/// Bagnold scaling, targeted in the full plan only.
fn figure4(r: &Rules) -> Vec<Point> {
    let n = if r.quick { 4 } else { 8 };
    figure4_stresses(n)
        .into_iter()
        .map(|sigma| {
            r.loose_root(
                format!("fig4-{sigma:.0}Pa"),
                Group::Figure4,
                0.04,
                sigma,
                bagnold_v(sigma),
                r.full_only(E_LOOSE),
            )
        })
        .collect()
}

/// Table 2 E–G: 950 Pa, e ≈ 0.826. The 4 cm row fresh (targeted in the full plan); the
/// others fresh and targeted, or in quick rescaled from it. `fig3` continues from the
/// 1 mm row G.
fn table2_dense(r: &Rules, fig3: Vec<Point>) -> Vec<Point> {
    let group = Group::Table2Dense;
    let mut e = r.dense_root("table2-e", group, r.full_only(E_DENSE));
    let mut g = if r.quick {
        rescale("table2-g", group, 0.001, r.dense_continued)
    } else {
        r.dense_root("table2-g", group, Some(E_DENSE))
    };
    g.children = fig3;
    if r.quick {
        e.children = vec![rescale("table2-f", group, 0.01, r.dense_continued), g];
        vec![e]
    } else {
        let f = r.dense_root("table2-f", group, Some(E_DENSE));
        vec![e, f, g]
    }
}

/// Figure 3, dense: the 1 mm row at the other stresses (in quick the higher only),
/// continued from Table 2 G with V by Bagnold scaling, targeted.
fn figure3_dense(r: &Rules) -> Vec<Point> {
    FIG3_SIGMA
        .iter()
        .filter(|&&s| s != 950.0 && (!r.quick || s > 950.0))
        .map(|&s| Point {
            sigma_n_pa: Some(s),
            velocity: Velocity::Bagnold,
            target: r.targeted(Some(E_DENSE)),
            ..point(
                &format!("fig3-e{E_DENSE}-{s:.0}Pa"),
                Group::Figure3,
                Start::Continue,
                r.dense_continued,
            )
        })
        .collect()
}

/// Figure 3, loose and intermediate: fresh 1 mm packings at each stress (in quick
/// 950 Pa only), V from the 950 Pa guess scaled by √(σ / 950 Pa), targeted. Table 2 C
/// is the e = 1.18, 950 Pa point.
fn figure3_fresh(r: &Rules) -> Vec<Point> {
    let sigmas: Vec<f64> = if r.quick {
        vec![950.0]
    } else {
        FIG3_SIGMA.to_vec()
    };
    let mut out = Vec::new();
    for (e, v950) in [(E_LOOSE, V_LOOSE_950), V_GUESS[0], V_GUESS[1]] {
        for &s in &sigmas {
            if e == E_LOOSE && s == 950.0 {
                continue;
            }
            out.push(r.loose_root(
                format!("fig3-e{e}-{s:.0}Pa"),
                Group::Figure3,
                0.001,
                s,
                v950 * (s / 950.0).sqrt(),
                Some(e),
            ));
        }
    }
    out
}

/// Cell size: the dense state point in the smaller cells (912: Table 2 E), untargeted.
fn cell_size(r: &Rules) -> Vec<Point> {
    [641usize, 552]
        .into_iter()
        .map(|n| {
            let l = cell_side_d(n);
            point(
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
                r.dense_first,
            )
        })
        .collect()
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
