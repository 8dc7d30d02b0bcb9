//! `report.md`: every table row beside the paper's number with the relative difference,
//! the figures with their fits and tables, the failures and every point's run.

use std::fmt::Write as _;

use super::analysis::{cell_size_points, figure3_points, figure3_series, find, Analysis};
use super::published::{PaperRow, E_LOOSE, G, PAPER_TABLE2, PAPER_TABLE3, RHO_P};
use super::{Outcome, PointResult};
use crate::error::Result;

fn rel(ours: f64, paper: f64) -> String {
    format!("{:+.1} %", 100.0 * (ours / paper - 1.0))
}

/// `report.md`.
/// The gap's and the central third's void ratios (the profiles'), or a dash for results
/// from before the profiles.
fn regions(p: Option<&crate::measure::profiles::Derived>) -> String {
    match p {
        Some(p) => format!(
            "{:.3} ± {:.3} / {:.3} ± {:.3}",
            p.void_ratio_gap,
            p.void_ratio_gap_stderr,
            p.void_ratio_central_third,
            p.void_ratio_central_third_stderr
        ),
        None => "—".into(),
    }
}

pub fn markdown(
    outcome: &Outcome,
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
            "| Row | d (m) | e | paper e | e gap / central third | σn lid / sphere (Pa) | paper σn | \
             γ̇ (1/s) | paper γ̇ | γ̇d (m/s) | paper γ̇d | Δγ̇d | V (m/s) | trials | start |"
        );
        let _ = writeln!(
            w,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for &(id, e, sig, d, rate, gd) in paper {
            match find(results, &format!("{prefix}-{}", id.to_lowercase())) {
                Some(r) => {
                    let m = &r.summary;
                    let _ = writeln!(
                        w,
                        "| {id} | {d} | {:.3} ± {:.3} | {e} | {} | {:.0} / {:.0} ± {:.0} | {sig:.0} | \
                         {:.2} ± {:.2} | {rate} | {:.3} ± {:.3} | {gd} | {} | {:.2} | {}{} | {} |",
                        m.void_ratio,
                        m.void_ratio_stderr,
                        regions(m.profiles.as_ref()),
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
                        "| {id} | {d} | — | {e} | — | — | {sig:.0} | — | {rate} | — | {gd} | — | — | — | \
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
    let quoted = PAPER_TABLE2
        .iter()
        .filter(|r| r.0 == "D" || r.0 == "H")
        .map(|r| format!("{}: e = {}, {} Pa, {} /s", r.0, r.1, r.2, r.4))
        .collect::<Vec<_>>()
        .join("; ");
    let _ = writeln!(
        w,
        "The paper's experimental points come from Savage & Sayed (1984) Figures 8a–b; the \
         paper quotes only two in numbers (Table 2 {quoted}), which the chart shows.\n"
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

    let profiled: Vec<&PointResult> = results
        .iter()
        .filter(|r| r.profiles.is_some() && r.summary.profiles.is_some())
        .collect();
    if !profiled.is_empty() {
        let _ = writeln!(w, "## Profiles across the gap\n");
        let _ = writeln!(
            w,
            "Per point, over its steady window (`src/measure/profiles.rs`, docs/outputs.md): the \
             void ratio in the measurement sphere, in the whole gap between the platform layers \
             and in its central third; the slip at each platform (the platform's speed against \
             the flow's, a linear fit of the central half extrapolated to the platform layer's \
             top), over V; the loose layers (bins below {:.0} % of the central third's solid \
             fraction, from each platform inwards), in d. Each chart `profile-ID.png` shows φ and \
             vx against height.\n",
            100.0 * crate::measure::profiles::LOOSE_FRACTION
        );
        let _ = writeln!(
            w,
            "| Point | e sphere | e gap | e central third | slip bottom / V | slip top / V | \
             γ̇ central (1/s) | loose layer bottom / top (d) | chart |"
        );
        let _ = writeln!(w, "|---|---|---|---|---|---|---|---|---|");
        for r in profiled {
            let (m, p) = (&r.summary, r.summary.profiles.as_ref().expect("filtered"));
            let v = m.shear_velocity_m_per_s;
            let _ = writeln!(
                w,
                "| {} | {:.3} ± {:.3} | {:.3} ± {:.3} | {:.3} ± {:.3} | {:.3} ± {:.3} | \
                 {:.3} ± {:.3} | {:.2} ± {:.2} | {:.2} / {:.2} | [chart]({}.png) |",
                r.id,
                m.void_ratio,
                m.void_ratio_stderr,
                p.void_ratio_gap,
                p.void_ratio_gap_stderr,
                p.void_ratio_central_third,
                p.void_ratio_central_third_stderr,
                p.slip_bottom_m_per_s / v,
                p.slip_bottom_m_per_s_stderr / v,
                p.slip_top_m_per_s / v,
                p.slip_top_m_per_s_stderr / v,
                p.central_shear_rate_per_s,
                p.central_shear_rate_per_s_stderr,
                p.loose_layer_bottom_d,
                p.loose_layer_top_d,
                format_args!("profile-{}", r.id)
            );
        }
        let _ = writeln!(w);
    }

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
            "| {} | {} | {:.3} | {:.1} | {:.1} | {} | {} | {:.3} | {} | {:.1} |",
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
            m.energy_closure_rel
                .map_or("undefined".into(), |c| format!("{c:.1e}")),
            r.wall_s
        );
    }
    Ok(s)
}
