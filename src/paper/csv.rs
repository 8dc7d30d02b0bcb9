//! The CSV files: one per table and figure, and the cell-size check; the paper's values
//! beside bagnold's in the tables.

use super::analysis::{cell_size_points, figure3_points, find, Analysis};
use super::published::{PaperRow, PAPER_TABLE2, PAPER_TABLE3};
use super::PointResult;
use crate::measure::profiles::Derived;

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

/// A profile-derived value of a point, empty if the point has none.
fn p(r: Option<&PointResult>, f: fn(&Derived) -> f64) -> String {
    r.and_then(|r| r.summary.profiles.as_ref())
        .map_or(String::new(), |d| g(f(d)))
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
            "void_ratio_gap",
            "void_ratio_gap_stderr",
            "void_ratio_central_third",
            "void_ratio_central_third_stderr",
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
                    // The profiles' regions: empty for results from before the profiles.
                    p(r, |d| d.void_ratio_gap),
                    p(r, |d| d.void_ratio_gap_stderr),
                    p(r, |d| d.void_ratio_central_third),
                    p(r, |d| d.void_ratio_central_third_stderr),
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
