//! The paper's tables and figures from a plan's results: `report.md` (every row beside
//! the paper's number with the relative difference), one CSV per table and figure, and the
//! numbers the charts draw.

use std::fmt::Write as _;

use serde::Serialize;

use super::{Group, PointResult, E_LOOSE};
use crate::error::Result;
use crate::paper::figures::{self, SlopeFit};

/// A row of the paper's Tables 2 and 3: (id, e, σn Pa, d m, γ̇ 1/s, γ̇d m/s).
type PaperRow = (&'static str, f64, f64, f64, f64, f64);

/// Table 2 of the paper (D and H are Savage & Sayed's experiments).
pub const PAPER_TABLE2: [PaperRow; 8] = [
    ("A", 1.181, 937.0, 0.04, 12.47, 0.499),
    ("B", 1.188, 921.0, 0.01, 49.6, 0.496),
    ("C", 1.198, 905.0, 0.001, 494.8, 0.495),
    ("D", 1.169, 966.0, 0.001, 570.0, 0.57),
    ("E", 0.823, 970.0, 0.04, 6.19, 0.248),
    ("F", 0.824, 924.0, 0.01, 24.87, 0.249),
    ("G", 0.828, 900.0, 0.001, 245.0, 0.245),
    ("H", 0.908, 967.0, 0.001, 237.0, 0.237),
];

/// Table 3 of the paper (25 kPa).
pub const PAPER_TABLE3: [PaperRow; 3] = [
    ("A", 1.174, 24665.0, 0.04, 66.29, 2.65),
    ("B", 1.177, 24389.0, 0.01, 263.4, 2.64),
    ("C", 1.168, 24856.0, 0.001, 2649.0, 2.65),
];

/// Material constants of Figure 5 (Table 1 density, Earth's gravity).
pub const RHO_P: f64 = 1095.0;
pub const G: f64 = 9.81;

/// The paper's worked examples of Figure 5: (what, d m, Ū m/s, thickness it reads, m).
pub const WORKED: [(&str, f64, f64, f64); 2] = [
    ("5 cm rock avalanche at 40 m/s", 0.05, 40.0, 3.0),
    ("1 mm snow avalanche at 40 m/s", 0.001, 40.0, 0.20),
];

/// Figure 5's reference velocities (m/s): debris 40, snow 50, rock 100.
pub const REFERENCE_U: [f64; 3] = [40.0, 50.0, 100.0];

/// One Figure 4 point as charted.
#[derive(Clone, Debug, Serialize)]
pub struct Fig4Point {
    pub id: String,
    /// σn of the chart and the fits: the measurement sphere's, as the paper.
    pub sigma_n_pa: f64,
    /// The lid's exact time average over the same window. Without gravity it equals the
    /// flow's mean σzz only up to the lid's and the flow's momentum change over the
    /// window, which in fast collisional flow is large: the lid (≈ 1/10 of the flow's
    /// mass) is kicked by impacts at up to V, and over a 60-strain window its average
    /// strayed from the target by up to 15 % while the sphere stayed within 2–5 %
    /// (`bagnold paper --quick`, Figure 4 table).
    pub sigma_lid_pa: f64,
    pub sigma_sphere_pa: f64,
    pub sigma_sphere_pa_stderr: f64,
    pub shear_rate_per_s: f64,
    pub shear_rate_per_s_stderr: f64,
    pub gamma_dot_d_m_per_s: f64,
    pub void_ratio: f64,
    pub void_ratio_stderr: f64,
    pub kinetic_stress_fraction: f64,
    pub inertial_number: f64,
    pub shear_velocity_m_per_s: f64,
    pub max_overlap_ratio: f64,
    /// Paper Eq. 4 and 5c.
    pub thickness_m: f64,
    pub u_bar_d_m2_per_s: f64,
}

/// Everything the report shows, computed once.
#[derive(Clone, Debug, Serialize)]
pub struct Analysis {
    pub figure4: Vec<Fig4Point>,
    /// ln σn = a + b ln γ̇ over the Figure 4 points (σn: the measurement sphere's).
    pub figure4_fit: Option<SlopeFit>,
    /// The same against γ̇d, the law Figure 5 uses.
    pub figure5_fit: Option<SlopeFit>,
    /// (what, d, Ū, bagnold H, H from the paper's own law through Table 3 A, paper's reading).
    pub worked: Vec<(String, f64, f64, f64, f64, f64)>,
}

/// The Figure 4 set: its own points and the 4 cm, 25 kPa Table 3 row.
pub fn figure4_points(results: &[PointResult]) -> Vec<&PointResult> {
    let mut v: Vec<&PointResult> = results
        .iter()
        .filter(|r| {
            r.group == Group::Figure4 || (r.group == Group::Table3 && (r.d_m - 0.04).abs() < 1e-9)
        })
        .collect();
    v.sort_by(|a, b| {
        a.summary
            .sigma_n_target_pa
            .total_cmp(&b.summary.sigma_n_target_pa)
    });
    v
}

pub fn analyse(results: &[PointResult]) -> Analysis {
    let pts = figure4_points(results);
    let mean_solid_e = E_LOOSE;
    let figure4: Vec<Fig4Point> = pts
        .iter()
        .map(|r| {
            let s = &r.summary;
            let sigma = s.sigma_n_pa;
            let h = figures::flow_thickness_m(sigma, RHO_P, mean_solid_e, G);
            Fig4Point {
                id: r.id.clone(),
                sigma_n_pa: sigma,
                sigma_lid_pa: s.lid_stress_time_avg_pa,
                sigma_sphere_pa: s.sigma_n_pa,
                sigma_sphere_pa_stderr: s.sigma_n_pa_stderr,
                shear_rate_per_s: s.shear_rate_per_s,
                shear_rate_per_s_stderr: s.shear_rate_per_s_stderr,
                gamma_dot_d_m_per_s: s.gamma_dot_d_m_per_s,
                void_ratio: s.void_ratio,
                void_ratio_stderr: s.void_ratio_stderr,
                kinetic_stress_fraction: s.kinetic_stress_fraction,
                inertial_number: s.inertial_number,
                shear_velocity_m_per_s: s.shear_velocity_m_per_s,
                max_overlap_ratio: s.max_overlap_ratio,
                thickness_m: h,
                u_bar_d_m2_per_s: figures::u_bar_d(s.gamma_dot_d_m_per_s, h),
            }
        })
        .collect();
    let sig: Vec<f64> = figure4.iter().map(|p| p.sigma_n_pa).collect();
    let rate: Vec<f64> = figure4.iter().map(|p| p.shear_rate_per_s).collect();
    let gd: Vec<f64> = figure4.iter().map(|p| p.gamma_dot_d_m_per_s).collect();
    let figure4_fit = figures::loglog_slope(&rate, &sig).ok();
    let figure5_fit = figures::loglog_slope(&gd, &sig).ok();
    let paper_law = SlopeFit {
        slope: 2.0,
        intercept: (PAPER_TABLE3[0].2 / PAPER_TABLE3[0].5.powi(2)).ln(),
        slope_ci95: 0.0,
        points: 1,
    };
    let worked = WORKED
        .iter()
        .map(|&(what, d, u, read)| {
            let ours = figure5_fit.map_or(f64::NAN, |f| {
                figures::thickness_for_velocity(&f, u, d, RHO_P, E_LOOSE, G)
            });
            let theirs = figures::thickness_for_velocity(&paper_law, u, d, RHO_P, E_LOOSE, G);
            (what.to_string(), d, u, ours, theirs, read)
        })
        .collect();
    Analysis {
        figure4,
        figure4_fit,
        figure5_fit,
        worked,
    }
}

fn rel(ours: f64, paper: f64) -> String {
    format!("{:+.1} %", 100.0 * (ours / paper - 1.0))
}

fn find<'a>(results: &'a [PointResult], id: &str) -> Option<&'a PointResult> {
    results.iter().find(|r| r.id == id)
}

/// CSV text (header, then rows), values as given.
fn csv(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        s.push_str(&r.join(","));
        s.push('\n');
    }
    s
}

fn g(x: f64) -> String {
    format!("{x:.6e}")
}

/// (file name, contents) of every CSV.
pub fn csv_files(results: &[PointResult], a: &Analysis) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let table = |paper: &[PaperRow], prefix: &str| -> String {
        let header = [
            "row",
            "d_m",
            "void_ratio",
            "void_ratio_stderr",
            "paper_void_ratio",
            "sigma_n_lid_pa",
            "sigma_n_sphere_pa",
            "sigma_n_sphere_pa_stderr",
            "paper_sigma_n_pa",
            "shear_rate_per_s",
            "shear_rate_per_s_stderr",
            "paper_shear_rate_per_s",
            "gamma_dot_d_m_per_s",
            "paper_gamma_dot_d_m_per_s",
            "gamma_dot_d_rel_diff",
            "shear_velocity_m_per_s",
            "trials",
            "origin",
        ];
        let rows: Vec<Vec<String>> = paper
            .iter()
            .map(|&(id, e, sig, d, rate, gd)| {
                let r = find(results, &format!("{prefix}-{}", id.to_lowercase()));
                let m = |f: &dyn Fn(&PointResult) -> f64| r.map_or(String::new(), |r| g(f(r)));
                vec![
                    id.to_string(),
                    g(d),
                    m(&|r| r.summary.void_ratio),
                    m(&|r| r.summary.void_ratio_stderr),
                    g(e),
                    m(&|r| r.summary.lid_stress_time_avg_pa),
                    m(&|r| r.summary.sigma_n_pa),
                    m(&|r| r.summary.sigma_n_pa_stderr),
                    g(sig),
                    m(&|r| r.summary.shear_rate_per_s),
                    m(&|r| r.summary.shear_rate_per_s_stderr),
                    g(rate),
                    m(&|r| r.summary.gamma_dot_d_m_per_s),
                    g(gd),
                    m(&|r| r.summary.gamma_dot_d_m_per_s / gd - 1.0),
                    m(&|r| r.summary.shear_velocity_m_per_s),
                    r.map_or(String::new(), |r| r.trials.to_string()),
                    r.map_or("experiment (Savage & Sayed 1984)".into(), |r| {
                        format!("\"{}\"", r.origin)
                    }),
                ]
            })
            .collect();
        csv(&header, &rows)
    };
    out.push(("table2.csv".into(), table(&PAPER_TABLE2, "table2")));
    out.push(("table3.csv".into(), table(&PAPER_TABLE3, "table3")));
    let f4: Vec<Vec<String>> = a
        .figure4
        .iter()
        .map(|p| {
            vec![
                p.id.clone(),
                g(p.sigma_lid_pa),
                g(p.sigma_sphere_pa),
                g(p.sigma_sphere_pa_stderr),
                g(p.shear_rate_per_s),
                g(p.shear_rate_per_s_stderr),
                g(p.gamma_dot_d_m_per_s),
                g(p.void_ratio),
                g(p.void_ratio_stderr),
                g(p.kinetic_stress_fraction),
                g(p.inertial_number),
                g(p.shear_velocity_m_per_s),
            ]
        })
        .collect();
    out.push((
        "figure4.csv".into(),
        csv(
            &[
                "point",
                "sigma_n_lid_pa",
                "sigma_n_sphere_pa",
                "sigma_n_sphere_pa_stderr",
                "shear_rate_per_s",
                "shear_rate_per_s_stderr",
                "gamma_dot_d_m_per_s",
                "void_ratio",
                "void_ratio_stderr",
                "kinetic_stress_fraction",
                "inertial_number",
                "shear_velocity_m_per_s",
            ],
            &f4,
        ),
    ));
    let f5: Vec<Vec<String>> = a
        .figure4
        .iter()
        .map(|p| {
            vec![
                p.id.clone(),
                g(p.sigma_n_pa),
                g(p.gamma_dot_d_m_per_s),
                g(p.thickness_m),
                g(p.u_bar_d_m2_per_s),
            ]
        })
        .collect();
    out.push((
        "figure5.csv".into(),
        csv(
            &[
                "point",
                "sigma_n_pa",
                "gamma_dot_d_m_per_s",
                "thickness_m",
                "u_bar_d_m2_per_s",
            ],
            &f5,
        ),
    ));
    let f3: Vec<Vec<String>> = figure3_points(results)
        .iter()
        .map(|r| {
            let s = &r.summary;
            vec![
                r.id.clone(),
                r.target_void_ratio.map_or(String::new(), g),
                g(s.void_ratio),
                g(s.void_ratio_stderr),
                g(s.lid_stress_time_avg_pa),
                g(s.sigma_n_pa),
                g(s.sigma_n_pa_stderr),
                g(s.tau_pa),
                g(s.tau_pa_stderr),
                g(s.shear_rate_per_s),
                g(s.shear_rate_per_s_stderr),
            ]
        })
        .collect();
    out.push((
        "figure3.csv".into(),
        csv(
            &[
                "point",
                "target_void_ratio",
                "void_ratio",
                "void_ratio_stderr",
                "sigma_n_lid_pa",
                "sigma_n_sphere_pa",
                "sigma_n_sphere_pa_stderr",
                "tau_pa",
                "tau_pa_stderr",
                "shear_rate_per_s",
                "shear_rate_per_s_stderr",
            ],
            &f3,
        ),
    ));
    let sz: Vec<Vec<String>> = cell_size_points(results)
        .iter()
        .map(|r| {
            let s = &r.summary;
            vec![
                r.particles.to_string(),
                g(s.void_ratio),
                g(s.void_ratio_stderr),
                g(s.gamma_dot_d_m_per_s),
                g(s.shear_rate_per_s_stderr * r.d_m),
                g(s.lid_stress_time_avg_pa),
                g(s.sigma_n_pa),
            ]
        })
        .collect();
    out.push((
        "cell_size.csv".into(),
        csv(
            &[
                "particles",
                "void_ratio",
                "void_ratio_stderr",
                "gamma_dot_d_m_per_s",
                "gamma_dot_d_m_per_s_stderr",
                "sigma_n_lid_pa",
                "sigma_n_sphere_pa",
            ],
            &sz,
        ),
    ));
    out
}

/// Figure 3's points: 1 mm runs at its four void ratios (the 950 Pa Table 2 rows C and G
/// included), sorted by target e then stress.
pub fn figure3_points(results: &[PointResult]) -> Vec<&PointResult> {
    let mut v: Vec<&PointResult> = results
        .iter()
        .filter(|r| r.group == Group::Figure3 || ((r.id == "table2-c") || (r.id == "table2-g")))
        .collect();
    let key = figure3_series;
    v.sort_by(|a, b| {
        key(a).total_cmp(&key(b)).then(
            a.summary
                .sigma_n_target_pa
                .total_cmp(&b.summary.sigma_n_target_pa),
        )
    });
    v
}

/// The void ratio series of Figure 3 a point belongs to: its target, or for the Table 2
/// rows C and G (targeted at 1.18 and 0.826) the paper's Figure 3 states 1.175 and 0.826.
pub fn figure3_series(r: &PointResult) -> f64 {
    match r.id.as_str() {
        "table2-c" => E_LOOSE,
        "table2-g" => super::E_DENSE,
        _ => r.target_void_ratio.unwrap_or(r.summary.void_ratio),
    }
}

/// The cell-size check: the 912-particle Table 2 row E and the smaller cells.
pub fn cell_size_points(results: &[PointResult]) -> Vec<&PointResult> {
    let mut v: Vec<&PointResult> = results
        .iter()
        .filter(|r| r.group == Group::CellSize || r.id == "table2-e")
        .collect();
    v.sort_by_key(|r| std::cmp::Reverse(r.particles));
    v
}

/// `report.md`.
pub fn markdown(
    outcome: &super::Outcome,
    a: &Analysis,
    quick: bool,
    wall_s: f64,
    threads: usize,
) -> Result<String> {
    let results = &outcome.results;
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "# bagnold paper{}: the seed paper's experiments\n",
        if quick { " --quick" } else { "" }
    );
    let _ = writeln!(
        w,
        "{} state points, {:.0} s wall time on {threads} threads. Every value is a batch-means \
         average over the point's steady window, ± one standard error. σn (lid) is the lid's \
         exact time-averaged stress (no gravity: the mean vertical stress is the same at every \
         height); σn (sphere), γ̇ and e are measured in the measurement sphere, as the paper.{}\n",
        results.len(),
        wall_s,
        if quick {
            " **Quick run**: one fresh packing per regime, the 1 cm and 1 mm rows rescaled \
             from the 4 cm state (`ShearCell::rescaled`), short windows, Figure 4 points at V \
             from Bagnold scaling without targeting, at most two trials per target. Its \
             error bars are wider and the loose states have had less strain to settle."
        } else {
            ""
        }
    );

    let table = |w: &mut String, title: &str, paper: &[PaperRow], prefix: &str| {
        let _ = writeln!(w, "## {title}\n");
        let _ = writeln!(
            w,
            "| Row | d (m) | e | paper e | σn lid / sphere (Pa) | paper σn | γ̇ (1/s) | paper γ̇ | \
             γ̇d (m/s) | paper γ̇d | Δγ̇d | V (m/s) | trials | start |"
        );
        let _ = writeln!(
            w,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for &(id, e, sig, d, rate, gd) in paper {
            match find(results, &format!("{prefix}-{}", id.to_lowercase())) {
                Some(r) => {
                    let m = &r.summary;
                    let _ = writeln!(
                        w,
                        "| {id} | {d} | {:.3} ± {:.3} | {e} | {:.0} / {:.0} ± {:.0} | {sig:.0} | \
                         {:.2} ± {:.2} | {rate} | {:.3} ± {:.3} | {gd} | {} | {:.2} | {}{} | {} |",
                        m.void_ratio,
                        m.void_ratio_stderr,
                        m.lid_stress_time_avg_pa,
                        m.sigma_n_pa,
                        m.sigma_n_pa_stderr,
                        m.shear_rate_per_s,
                        m.shear_rate_per_s_stderr,
                        m.gamma_dot_d_m_per_s,
                        m.shear_rate_per_s_stderr * r.d_m,
                        rel(m.gamma_dot_d_m_per_s, gd),
                        m.shear_velocity_m_per_s,
                        r.trials,
                        match r.converged {
                            Some(false) => " (not converged)",
                            _ => "",
                        },
                        r.origin
                    );
                }
                None => {
                    let _ = writeln!(
                        w,
                        "| {id} | {d} | — | {e} | — | {sig:.0} | — | {rate} | — | {gd} | — | — | — | \
                         experiment (Savage & Sayed 1984), quoted |"
                    );
                }
            }
        }
        let _ = writeln!(w);
    };
    table(w, "Table 2 (σn ≈ 950 Pa)", &PAPER_TABLE2, "table2");
    table(w, "Table 3 (σn ≈ 25 kPa)", &PAPER_TABLE3, "table3");

    let _ = writeln!(w, "## Figure 4: σn against γ̇, d = 4 cm, e ≈ {E_LOOSE}\n");
    let _ = writeln!(w, "![Figure 4](figure4.png)\n");
    if let Some(f) = a.figure4_fit {
        let _ = writeln!(
            w,
            "Fitted log–log slope of σn (sphere) against γ̇: **{:.3} ± {:.3}** (95 % interval, {} \
             points); the paper reports slope 2 (pure collisional flow).\n",
            f.slope, f.slope_ci95, f.points
        );
    }
    let _ = writeln!(
        w,
        "| Point | σn lid (Pa) | σn sphere (Pa) | γ̇ (1/s) | γ̇d (m/s) | e | kinetic share of σzz | I | V (m/s) | max overlap / r |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|---|---|---|---|---|");
    for p in &a.figure4 {
        let _ = writeln!(
            w,
            "| {} | {:.0} | {:.0} ± {:.0} | {:.2} ± {:.2} | {:.3} | {:.3} ± {:.3} | {:.3} | {:.3} | {:.1} | {:.3} |",
            p.id,
            p.sigma_lid_pa,
            p.sigma_sphere_pa,
            p.sigma_sphere_pa_stderr,
            p.shear_rate_per_s,
            p.shear_rate_per_s_stderr,
            p.gamma_dot_d_m_per_s,
            p.void_ratio,
            p.void_ratio_stderr,
            p.kinetic_stress_fraction,
            p.inertial_number,
            p.shear_velocity_m_per_s,
            p.max_overlap_ratio
        );
    }
    if let Some(top) = a.figure4.last() {
        let _ = writeln!(
            w,
            "\nAt the highest stress ({:.0} Pa) γ̇ = {:.1} /s; the paper: \"less than 120 s⁻¹\" up to 75 kPa.\n",
            top.sigma_n_pa, top.shear_rate_per_s
        );
    }

    let _ = writeln!(w, "## Figure 5: flow thickness against Ūd (Eq. 4–5)\n");
    let _ = writeln!(w, "![Figure 5](figure5.png)\n");
    let _ = writeln!(
        w,
        "H = σn / (ρp υs g) with υs = 0.75/(1 + {E_LOOSE}) (Eq. 4, 5a), Ūd = γ̇d H/2 (Eq. 5c), \
         ρp = {RHO_P} kg/m³, g = {G} m/s². Worked examples, solved for H on the power law \
         fitted to the Figure 4 points (σn against γ̇d){}:\n",
        a.figure5_fit
            .map(|f| format!(", σn = {:.1} (γ̇d)^{:.3}", f.intercept.exp(), f.slope))
            .unwrap_or_default()
    );
    let _ = writeln!(
        w,
        "| Example | Ūd (m²/s) | H, bagnold's law | H, the paper's law (slope 2 through Table 3 A) | paper reads |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|");
    for (what, d, u, ours, theirs, read) in &a.worked {
        let _ = writeln!(
            w,
            "| {what} | {:.3} | {ours:.3} m | {theirs:.3} m | about {read} m |",
            u * d
        );
    }
    let _ = writeln!(w);

    let _ = writeln!(w, "## Figure 3: 1 mm particles, σn and τ against γ̇\n");
    let _ = writeln!(w, "![Figure 3](figure3.png)\n");
    let _ = writeln!(
        w,
        "The paper's experimental points come from Savage & Sayed (1984) Figures 8a–b; the \
         paper quotes only two in numbers (Table 2 D: e = 1.169, 966 Pa, 570 /s; H: e = \
         0.908, 967 Pa, 237 /s), which the chart shows.\n"
    );
    let _ = writeln!(
        w,
        "| Point | series e | e | σn sphere (Pa) | σn lid (Pa) | τ (Pa) | τ/σn | γ̇ (1/s) | trials |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|---|---|---|---|");
    for r in figure3_points(results) {
        let m = &r.summary;
        let _ = writeln!(
            w,
            "| {} | {} | {:.3} ± {:.3} | {:.0} ± {:.0} | {:.0} | {:.0} ± {:.0} | {:.3} | {:.1} ± {:.1} | {}{} |",
            r.id,
            figure3_series(r),
            m.void_ratio,
            m.void_ratio_stderr,
            m.sigma_n_pa,
            m.sigma_n_pa_stderr,
            m.lid_stress_time_avg_pa,
            m.tau_pa,
            m.tau_pa_stderr,
            m.stress_ratio,
            m.shear_rate_per_s,
            m.shear_rate_per_s_stderr,
            r.trials,
            match r.converged {
                Some(false) => " (not converged)",
                _ => "",
            }
        );
    }
    let _ = writeln!(w);

    let _ = writeln!(w, "## Cell size (950 Pa, V = 2.6 m/s, d = 4 cm)\n");
    let _ = writeln!(w, "| Particles | e | γ̇d (m/s) | σn lid (Pa) | Δγ̇d vs 912 |");
    let _ = writeln!(w, "|---|---|---|---|---|");
    let size = cell_size_points(results);
    let base = size
        .iter()
        .find(|r| r.particles == 912)
        .map(|r| r.summary.gamma_dot_d_m_per_s);
    for r in &size {
        let m = &r.summary;
        let _ = writeln!(
            w,
            "| {} | {:.3} ± {:.3} | {:.4} ± {:.4} | {:.0} | {} |",
            r.particles,
            m.void_ratio,
            m.void_ratio_stderr,
            m.gamma_dot_d_m_per_s,
            m.shear_rate_per_s_stderr * r.d_m,
            m.lid_stress_time_avg_pa,
            base.map_or("—".into(), |b| rel(m.gamma_dot_d_m_per_s, b))
        );
    }
    let _ = writeln!(w);

    if !outcome.failures.is_empty() {
        let _ = writeln!(w, "## Points that failed\n");
        for f in &outcome.failures {
            let _ = writeln!(
                w,
                "- **{}**: {}{}",
                f.id,
                f.message,
                if f.skipped.is_empty() {
                    String::new()
                } else {
                    format!(" (skipped: {})", f.skipped.join(", "))
                }
            );
        }
        let _ = writeln!(w);
    }
    let _ = writeln!(w, "## Every point\n");
    let _ = writeln!(
        w,
        "| Point | start | V (m/s) | strain | window from | steady | trials (V → e) | max overlap / r | energy closure | wall (s) |"
    );
    let _ = writeln!(w, "|---|---|---|---|---|---|---|---|---|---|");
    for r in results {
        let m = &r.summary;
        let _ = writeln!(
            w,
            "| {} | {} | {:.3} | {:.1} | {:.1} | {} | {} | {:.3} | {:.1e} | {:.1} |",
            r.id,
            r.origin,
            m.shear_velocity_m_per_s,
            m.strain,
            m.steady_from_strain,
            m.steady,
            if r.trial_path.is_empty() {
                r.trials.to_string()
            } else {
                r.trial_path
                    .iter()
                    .map(|(v, e)| format!("{v:.2} → {e:.3}"))
                    .collect::<Vec<_>>()
                    .join("; ")
            },
            m.max_overlap_ratio,
            m.energy_closure_rel,
            r.wall_s
        );
    }
    Ok(s)
}
