//! What the report shows, computed from a plan's results: the Figure 4 points and their
//! Eq. 4–5 transform, the Figure 4 and 5 fits, the worked examples, and the points of
//! each table and figure.

use serde::Serialize;

use super::figures::{self, SlopeFit};
use super::published::{E_DENSE, E_LOOSE, G, PAPER_TABLE3, RHO_P, WORKED};
use super::{Group, PointResult};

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

/// The Figure 4 points with their Eq. 4–5 transform, the Figure 4 and 5 fits and the
/// worked examples, from a plan's results.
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

/// The result of point `id`, if it ran.
pub(super) fn find<'a>(results: &'a [PointResult], id: &str) -> Option<&'a PointResult> {
    results.iter().find(|r| r.id == id)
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
        "table2-g" => E_DENSE,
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
