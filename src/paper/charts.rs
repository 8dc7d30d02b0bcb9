//! Figures 3, 4 and 5 as PNG and SVG charts (plotters). One drawing function per figure,
//! generic over the backend, so the PNG and the SVG show the same thing. Text is set in
//! DejaVu Sans, compiled in (`font/`, Bitstream Vera licence), so no system font is needed.

use plotters::coord::Shift;
use plotters::prelude::*;

use plotters::coord::combinators::{BindKeyPoints, WithKeyPoints};
use plotters::element::DashedPathElement;

use super::analysis::{figure3_points, figure3_series, Analysis};
use super::figures::{flow_thickness_m, mean_solid_fraction, u_bar_d, SlopeFit};
use super::peers::LAMMPS_25K;
use super::published::{E_LOOSE, G, PAPER_TABLE2, PAPER_TABLE3, REFERENCE_U, RHO_P, WORKED};
use super::PointResult;
use crate::error::{Error, Result};
use crate::io::ResultSet;
use crate::measure::profiles::{ProfileBin, Profiles};

const FONT: &[u8] = include_bytes!("font/DejaVuSans.ttf");
const SIZE: (u32, u32) = (900, 640);

pub(crate) fn register_font() -> Result<()> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| Error::Io("the compiled-in chart font did not load".into()))
}

pub(crate) fn chart_err<E: std::fmt::Debug>(e: E) -> Error {
    Error::Io(format!("chart drawing failed: {e:?}"))
}

/// A log axis range covering `v` with a margin (factor `pad` each side).
pub(crate) fn log_range(v: impl Iterator<Item = f64>, pad: f64) -> std::ops::Range<f64> {
    let (lo, hi) = v
        .filter(|x| x.is_finite() && *x > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    if !(lo.is_finite() && hi > 0.0) {
        return 0.1..10.0;
    }
    lo / pad..hi * pad
}

/// A tick label without spurious decimals: 100000, 0.1, 2.5.
pub(crate) fn tick(v: f64) -> String {
    if v >= 10.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Tick values for a log axis over `r`: the labelled ones (decades; 1-2-5 in each decade
/// when the range spans less than 3.5; 1, 1.5, 2, 3, 5, 7 when it spans less than 1.5) and
/// the light ones (1 to 9 in each decade).
fn log_ticks(r: &std::ops::Range<f64>) -> (Vec<f64>, Vec<f64>) {
    let decades = (r.end / r.start).log10();
    let mantissas: &[f64] = if decades < 1.5 {
        &[1.0, 1.5, 2.0, 3.0, 5.0, 7.0]
    } else if decades < 3.5 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let (k0, k1) = (r.start.log10().floor() as i32, r.end.log10().ceil() as i32);
    let within = |v: &f64| *v >= r.start && *v <= r.end;
    let at = |ms: &[f64]| -> Vec<f64> {
        (k0..=k1)
            .flat_map(|k| ms.iter().map(move |m| m * 10f64.powi(k)))
            .filter(within)
            .collect()
    };
    let bold = at(mantissas);
    let light = at(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    (bold, light)
}

/// A log axis with [`log_ticks`]' labelled and light ticks.
pub(crate) fn log_axis(r: std::ops::Range<f64>) -> WithKeyPoints<LogCoord<f64>> {
    let (bold, light) = log_ticks(&r);
    r.log_scale().with_key_points(bold).with_light_points(light)
}

pub(crate) type Drawn<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

type LogAxis = WithKeyPoints<LogCoord<f64>>;
type LogChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<LogAxis, LogAxis>>;

/// A log–log chart with the house style: caption, axis titles, plain tick labels.
fn log_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    caption: impl AsRef<str>,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> std::result::Result<LogChart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(log_axis(x), log_axis(y))?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 16))
        .light_line_style(BLACK.mix(0.08))
        .bold_line_style(BLACK.mix(0.25))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    Ok(chart)
}

/// The legend, top left, on a translucent white box.
fn legend<'a, DB: DrawingBackend + 'a>(chart: &mut LogChart<'a, DB>) -> Drawn<DB> {
    legend_at(chart, SeriesLabelPosition::UpperLeft)
}

/// The legend at `pos`, on a translucent white box.
fn legend_at<'a, DB: DrawingBackend + 'a, X: Ranged, Y: Ranged>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    pos: SeriesLabelPosition,
) -> Drawn<DB> {
    chart
        .configure_series_labels()
        .position(pos)
        .label_font(("sans-serif", 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
}

/// The paper's colour, for its own points and law in every chart.
const PAPER: RGBColor = RGBColor(0, 120, 0);
/// LAMMPS's colour.
const PEER: RGBColor = RGBColor(230, 120, 0);

/// An open square of 12 pixels at `$at`, in colour `$c`.
macro_rules! square {
    ($at:expr, $c:expr) => {
        EmptyElement::at($at) + Rectangle::new([(-6, -6), (6, 6)], $c.stroke_width(2))
    };
}

/// The paper's law through Table 3 A: σn ∝ (γ̇d)² (pure collisional, its Figure 4), as a
/// fit of ln σn on ln γ̇d.
fn paper_law() -> SlopeFit {
    let (_, _, sig, _, _, gd) = PAPER_TABLE3[0];
    SlopeFit {
        slope: 2.0,
        intercept: (sig / (gd * gd)).ln(),
        slope_ci95: 0.0,
        points: 1,
    }
}

fn figure4<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, a: &Analysis) -> Drawn<DB> {
    root.fill(&WHITE)?;
    let pts: Vec<(f64, f64, f64, f64)> = a
        .figure4
        .iter()
        .map(|p| {
            (
                p.shear_rate_per_s,
                p.sigma_n_pa,
                p.shear_rate_per_s_stderr,
                p.sigma_sphere_pa_stderr,
            )
        })
        .collect();
    let (_, _, paper_sig, _, paper_rate, _) = PAPER_TABLE3[0];
    let xs = pts
        .iter()
        .map(|p| p.0)
        .chain([paper_rate])
        .chain(LAMMPS_25K.iter().map(|p| p.2));
    let xr = log_range(xs, 1.4);
    let yr = log_range(pts.iter().map(|p| p.1).chain([paper_sig]), 1.6);
    let caption = match a.figure4_fit {
        Some(f) => format!(
            "Figure 4: d = 4 cm, e ≈ 1.175; slope {:.3} ± {:.3} (95 %)",
            f.slope, f.slope_ci95
        ),
        None => "Figure 4: d = 4 cm, e ≈ 1.175".into(),
    };
    let mut chart = log_chart(
        root,
        caption,
        xr.clone(),
        yr.clone(),
        "shear rate (1/s)",
        "vertical normal stress (Pa)",
    )?;
    // Lines first, points over them.
    if let Some(f) = a.figure4_fit {
        let line = [xr.start, xr.end].map(|x| (x, (f.intercept + f.slope * x.ln()).exp()));
        chart
            .draw_series(LineSeries::new(line, BLUE.mix(0.6).stroke_width(2)))?
            .label(format!("bagnold fit: slope {:.3}", f.slope))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        // Slope 2 through bagnold's points' geometric mean, dashed and drawn at half the
        // stress: through the points it would lie on the fit, whose slope is close to 2.
        let n = pts.len() as f64;
        let (mx, my) = pts
            .iter()
            .fold((0.0, 0.0), |(a, b), p| (a + p.0.ln() / n, b + p.1.ln() / n));
        let line2 = [xr.start, xr.end].map(|x| (x, 0.5 * (my + 2.0 * (x.ln() - mx)).exp()));
        chart
            .draw_series(DashedLineSeries::new(line2, 8, 6, BLACK.stroke_width(1)))?
            .label("slope 2 through bagnold's points, drawn at ½ σn")
            .legend(|(x, y)| {
                DashedPathElement::new([(x, y), (x + 20, y)], 5, 3, BLACK.stroke_width(1))
            });
    }
    // The paper's law in γ̇ at d = 4 cm: σn = σA (γ̇/γ̇A)².
    let law = [xr.start, xr.end].map(|x| (x, paper_sig * (x / paper_rate).powi(2)));
    chart
        .draw_series(DashedLineSeries::new(law, 3, 4, PAPER.stroke_width(2)))?
        .label("the paper's law: slope 2 through Table 3 A")
        .legend(|(x, y)| {
            DashedPathElement::new([(x, y), (x + 20, y)], 3, 3, PAPER.stroke_width(2))
        });
    chart.draw_series(pts.iter().map(|&(x, y, e, _)| {
        ErrorBar::new_horizontal(y, (x - e).max(x * 0.5), x, x + e, BLUE.stroke_width(1), 6)
    }))?;
    chart.draw_series(pts.iter().map(|&(x, y, _, e)| {
        ErrorBar::new_vertical(x, (y - e).max(y * 0.5), y, y + e, BLUE.stroke_width(1), 6)
    }))?;
    chart
        .draw_series(
            pts.iter()
                .map(|&(x, y, _, _)| Circle::new((x, y), 5, BLUE.filled())),
        )?
        .label("bagnold (σn in the measurement sphere)")
        .legend(|(x, y)| Circle::new((x, y), 5, BLUE.filled()));
    chart
        .draw_series([TriangleMarker::new(
            (paper_rate, paper_sig),
            9,
            PAPER.filled(),
        )])?
        .label("the paper: Table 3 A (e 1.174)")
        .legend(|(x, y)| TriangleMarker::new((x, y), 7, PAPER.filled()));
    chart.draw_series(LAMMPS_25K.iter().map(|p| {
        ErrorBar::new_horizontal(p.1, p.2 - p.3, p.2, p.2 + p.3, PEER.stroke_width(1), 6)
    }))?;
    chart
        .draw_series(LAMMPS_25K.iter().map(|p| square!((p.2, p.1), PEER)))?
        .label(format!(
            "LAMMPS, same cell, V of Table 3 A (e {:.3}, {:.3})",
            LAMMPS_25K[0].4, LAMMPS_25K[1].4
        ))
        .legend(|(x, y)| Rectangle::new([(x - 5, y - 5), (x + 5, y + 5)], PEER.stroke_width(2)));
    legend(&mut chart)?;
    root.present()
}

fn figure5<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, a: &Analysis) -> Drawn<DB> {
    root.fill(&WHITE)?;
    let pts: Vec<(f64, f64)> = a
        .figure4
        .iter()
        .map(|p| (p.u_bar_d_m2_per_s, p.thickness_m))
        .collect();
    let refs: Vec<f64> = WORKED
        .iter()
        .flat_map(|w| REFERENCE_U.iter().map(move |u| u * w.1))
        .collect();
    let xr = log_range(pts.iter().map(|p| p.0).chain(refs.iter().copied()), 1.5);
    let heights = a.worked.iter().flat_map(|w| [w.3, w.4]);
    let yr = log_range(pts.iter().map(|p| p.1).chain(heights), 1.8);
    let mut chart = log_chart(
        root,
        "Figure 5: flow thickness against mean velocity × d (Eq. 4–5)",
        xr.clone(),
        yr.clone(),
        "mean velocity × d (m²/s)",
        "flow thickness H (m)",
    )?;
    // A law σn = k (γ̇d)^s traced in (Ūd, H): H from σn (Eq. 4), γ̇d from the law,
    // Ūd = γ̇d H / 2 (Eq. 5c).
    let trace = |f: &SlopeFit| -> Vec<(f64, f64)> {
        let c = RHO_P * mean_solid_fraction(E_LOOSE) * G;
        (0..=60)
            .map(|k| {
                let h = (yr.start.ln() + (yr.end.ln() - yr.start.ln()) * k as f64 / 60.0).exp();
                let gd = ((c * h).ln() - f.intercept) / f.slope;
                (u_bar_d(gd.exp(), h), h)
            })
            .filter(|p| p.0 >= xr.start && p.0 <= xr.end)
            .collect()
    };
    if let Some(f) = a.figure5_fit {
        chart
            .draw_series(LineSeries::new(trace(&f), BLUE.mix(0.6).stroke_width(2)))?
            .label("bagnold's fitted law")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    }
    chart
        .draw_series(DashedLineSeries::new(
            trace(&paper_law()),
            3,
            4,
            PAPER.stroke_width(2),
        ))?
        .label("the paper's law: slope 2 through Table 3 A")
        .legend(|(x, y)| {
            DashedPathElement::new([(x, y), (x + 20, y)], 3, 3, PAPER.stroke_width(2))
        });
    // Batch-means errors, drawn as Figure 4 draws them: Ūd's from γ̇'s (at fixed H), H's
    // from the sphere's σn (Eq. 4: H ∝ σn); none where an error is not a number.
    let finite = |e: f64| if e.is_finite() { e } else { 0.0 };
    let bars: Vec<(f64, f64, f64, f64)> = a
        .figure4
        .iter()
        .map(|p| {
            let (x, y) = (p.u_bar_d_m2_per_s, p.thickness_m);
            let ex = finite(x * p.shear_rate_per_s_stderr / p.shear_rate_per_s);
            let ey = finite(y * p.sigma_sphere_pa_stderr / p.sigma_sphere_pa);
            (x, y, ex, ey)
        })
        .collect();
    chart.draw_series(bars.iter().map(|&(x, y, e, _)| {
        ErrorBar::new_horizontal(y, (x - e).max(x * 0.5), x, x + e, BLUE.stroke_width(1), 6)
    }))?;
    chart.draw_series(bars.iter().map(|&(x, y, _, e)| {
        ErrorBar::new_vertical(x, (y - e).max(y * 0.5), y, y + e, BLUE.stroke_width(1), 6)
    }))?;
    chart
        .draw_series(pts.iter().map(|&p| Circle::new(p, 5, BLUE.filled())))?
        .label("bagnold's Figure 4 points (± batch-means errors)")
        .legend(|(x, y)| Circle::new((x, y), 5, BLUE.filled()));
    let transform = |sigma: f64, gd: f64| {
        let h = flow_thickness_m(sigma, RHO_P, E_LOOSE, G);
        (u_bar_d(gd, h), h)
    };
    let (_, _, sig_a, _, _, gd_a) = PAPER_TABLE3[0];
    chart
        .draw_series([TriangleMarker::new(
            transform(sig_a, gd_a),
            9,
            PAPER.filled(),
        )])?
        .label("the paper: Table 3 A")
        .legend(|(x, y)| TriangleMarker::new((x, y), 7, PAPER.filled()));
    chart
        .draw_series(
            WORKED
                .iter()
                .map(|w| Cross::new((w.2 * w.1, w.3), 8, PAPER.stroke_width(3))),
        )?
        .label("the paper's readings of its worked examples")
        .legend(|(x, y)| Cross::new((x, y), 6, PAPER.stroke_width(3)));
    chart
        .draw_series(
            LAMMPS_25K
                .iter()
                .map(|p| square!(transform(p.1, p.2 * p.5), PEER)),
        )?
        .label("LAMMPS, same cell, V of Table 3 A")
        .legend(|(x, y)| Rectangle::new([(x - 5, y - 5), (x + 5, y + 5)], PEER.stroke_width(2)));
    for (k, w) in WORKED.iter().enumerate() {
        // Not the paper's green: these are reference speeds, not its values.
        let colour = if k == 0 {
            RGBColor(90, 90, 200).mix(0.9)
        } else {
            MAGENTA.mix(0.9)
        };
        for &u in &REFERENCE_U {
            let x = u * w.1;
            chart.draw_series(LineSeries::new(
                [(x, yr.start), (x, yr.end)],
                colour.stroke_width(1),
            ))?;
            chart.draw_series([Text::new(
                format!("{u:.0} m/s, d = {} mm", w.1 * 1e3),
                (x * 1.03, yr.start * 1.15),
                ("sans-serif", 13)
                    .into_font()
                    .transform(FontTransform::Rotate270),
            )])?;
        }
    }
    let ex: Vec<(f64, f64)> = a.worked.iter().map(|w| (w.2 * w.1, w.3)).collect();
    chart
        .draw_series(ex.iter().map(|&p| Cross::new(p, 8, BLACK.stroke_width(2))))?
        .label("worked examples, bagnold's law")
        .legend(|(x, y)| Cross::new((x, y), 6, BLACK.stroke_width(2)));
    legend(&mut chart)?;
    root.present()
}

fn figure3<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    results: &[PointResult],
) -> Drawn<DB> {
    root.fill(&WHITE)?;
    let pts = figure3_points(results);
    // Savage & Sayed's experiments as the paper quotes them: Table 2 rows D and H.
    let experiments: Vec<_> = PAPER_TABLE2
        .iter()
        .filter(|r| r.0 == "D" || r.0 == "H")
        .collect();
    let xr = log_range(
        pts.iter()
            .map(|r| r.summary.shear_rate_per_s)
            .chain(experiments.iter().map(|r| r.4)),
        1.4,
    );
    let yr = log_range(
        pts.iter()
            .flat_map(|r| [r.summary.sigma_n_pa, r.summary.tau_pa])
            .chain(experiments.iter().map(|r| r.2)),
        1.6,
    );
    let mut chart = log_chart(
        root,
        "Figure 3: d = 1 mm, normal (filled) and shear (open) stress",
        xr,
        yr,
        "shear rate (1/s)",
        "stress (Pa)",
    )?;
    // No green: green is the paper's own values in every chart.
    let palette = [
        BLUE,
        RED,
        RGBColor(0, 160, 170),
        MAGENTA,
        RGBColor(130, 80, 0),
    ];
    let mut targets: Vec<f64> = pts.iter().map(|r| figure3_series(r)).collect();
    targets.sort_by(f64::total_cmp);
    targets.dedup();
    for (k, &e) in targets.iter().enumerate() {
        let c = palette[k % palette.len()];
        let set: Vec<&&PointResult> = pts.iter().filter(|r| figure3_series(r) == e).collect();
        let sig: Vec<(f64, f64)> = set
            .iter()
            .map(|r| (r.summary.shear_rate_per_s, r.summary.sigma_n_pa))
            .collect();
        let tau: Vec<(f64, f64)> = set
            .iter()
            .map(|r| (r.summary.shear_rate_per_s, r.summary.tau_pa))
            .collect();
        chart
            .draw_series(LineSeries::new(sig.clone(), c.stroke_width(1)))?
            .label(format!("bagnold e = {e} (S)"))
            .legend(move |(x, y)| Circle::new((x, y), 5, c.filled()));
        for r in &set {
            let m = &r.summary;
            let x = m.shear_rate_per_s;
            for (y, e) in [
                (m.sigma_n_pa, m.sigma_n_pa_stderr),
                (m.tau_pa, m.tau_pa_stderr),
            ] {
                let ex = m.shear_rate_per_s_stderr;
                chart.draw_series([ErrorBar::new_vertical(
                    x,
                    (y - e).max(y * 0.5),
                    y,
                    y + e,
                    c.stroke_width(1),
                    5,
                )])?;
                chart.draw_series([ErrorBar::new_horizontal(
                    y,
                    (x - ex).max(x * 0.5),
                    x,
                    x + ex,
                    c.stroke_width(1),
                    5,
                )])?;
            }
        }
        chart.draw_series(sig.iter().map(|&p| Circle::new(p, 5, c.filled())))?;
        chart.draw_series(LineSeries::new(tau.clone(), c.stroke_width(1)))?;
        chart.draw_series(tau.iter().map(|&p| Circle::new(p, 5, c.stroke_width(2))))?;
    }
    let label = experiments
        .iter()
        .map(|r| format!("{} (e {})", r.0, r.1))
        .collect::<Vec<_>>()
        .join(", ");
    chart
        .draw_series(
            experiments
                .iter()
                .map(|r| TriangleMarker::new((r.4, r.2), 9, PAPER.filled())),
        )?
        .label(format!(
            "experiments, as the paper quotes them: Table 2 {label}"
        ))
        .legend(|(x, y)| TriangleMarker::new((x, y), 7, PAPER.filled()));
    legend(&mut chart)?;
    root.present()
}

/// A state point's profiles across the gap: solid fraction (left) and mean velocity vx
/// (right) against height above the bottom platform's centre plane, in d, with their
/// standard errors; dashed lines at the gap's edges (the platform layers' tops, d/2 from
/// the centre planes), the platforms' speeds as black squares.
fn profile_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    r: &PointResult,
    p: &Profiles,
) -> Drawn<DB> {
    root.fill(&WHITE)?;
    let d = r.d_m;
    let bins: Vec<&ProfileBin> = p.bins.iter().collect();
    let top = bins.last().map_or(1.0, |b| (b.z_hi_m - bins[0].z_lo_m) / d);
    let v = r.summary.shear_velocity_m_per_s;
    let g = &p.derived;
    let title = root.titled(
        &format!(
            "{}: e sphere {:.3}, gap {:.3}, central third {:.3}; slip {:.2} / {:.2} of V",
            r.id,
            r.summary.void_ratio,
            g.void_ratio_gap,
            g.void_ratio_central_third,
            g.slip_bottom_m_per_s / v,
            g.slip_top_m_per_s / v
        ),
        ("sans-serif", 20),
    )?;
    let (left, right) = title.split_horizontally(SIZE.0 / 2);
    let phi_max = bins
        .iter()
        .map(|b| b.solid_fraction.mean + b.solid_fraction.stderr)
        .filter(|x| x.is_finite())
        .fold(0.0f64, f64::max)
        .max(0.1)
        * 1.1;
    let edges = [0.5, top - 0.5];
    {
        let mut c = ChartBuilder::on(&left)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..phi_max, 0.0..top)?;
        c.configure_mesh()
            .x_desc("solid fraction")
            .y_desc("height above the bottom platform (d)")
            .label_style(("sans-serif", 15))
            .light_line_style(BLACK.mix(0.06))
            .draw()?;
        for z in edges {
            c.draw_series(DashedLineSeries::new(
                [(0.0, z), (phi_max, z)],
                6,
                4,
                BLACK.mix(0.5).stroke_width(1),
            ))?;
        }
        let pts: Vec<(f64, f64, f64)> = bins
            .iter()
            .filter(|b| b.solid_fraction.mean.is_finite())
            .map(|b| (b.solid_fraction.mean, b.z_mid_d, b.solid_fraction.stderr))
            .collect();
        c.draw_series(pts.iter().filter(|p| p.2.is_finite()).map(|&(x, y, e)| {
            ErrorBar::new_horizontal(y, x - e, x, x + e, BLUE.mix(0.5).stroke_width(1), 4)
        }))?;
        c.draw_series(LineSeries::new(
            pts.iter().map(|&(x, y, _)| (x, y)),
            BLUE.stroke_width(2),
        ))?;
    }
    {
        let vs = bins
            .iter()
            .flat_map(|b| {
                [
                    b.vx_m_per_s.mean - b.vx_m_per_s.stderr,
                    b.vx_m_per_s.mean + b.vx_m_per_s.stderr,
                ]
            })
            .filter(|x| x.is_finite())
            .chain([-v, 0.0]);
        let (lo, hi) = vs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        let pad = 0.05 * (hi - lo).max(1e-9);
        let mut c = ChartBuilder::on(&right)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(lo - pad..hi + pad, 0.0..top)?;
        c.configure_mesh()
            .x_desc("mean velocity vx (m/s)")
            .y_desc("height above the bottom platform (d)")
            .label_style(("sans-serif", 15))
            .light_line_style(BLACK.mix(0.06))
            .draw()?;
        for z in edges {
            c.draw_series(DashedLineSeries::new(
                [(lo - pad, z), (hi + pad, z)],
                6,
                4,
                BLACK.mix(0.5).stroke_width(1),
            ))?;
        }
        let pts: Vec<(f64, f64, f64)> = bins
            .iter()
            .filter(|b| b.vx_m_per_s.mean.is_finite())
            .map(|b| (b.vx_m_per_s.mean, b.z_mid_d, b.vx_m_per_s.stderr))
            .collect();
        c.draw_series(pts.iter().filter(|p| p.2.is_finite()).map(|&(x, y, e)| {
            ErrorBar::new_horizontal(y, x - e, x, x + e, RED.mix(0.5).stroke_width(1), 4)
        }))?;
        c.draw_series(LineSeries::new(
            pts.iter().map(|&(x, y, _)| (x, y)),
            RED.stroke_width(2),
        ))?;
        // The platforms at their centre planes: −V at the bottom, the lid at rest.
        c.draw_series(
            [(-v, 0.0), (0.0, top)]
                .map(|p| EmptyElement::at(p) + Rectangle::new([(-5, -5), (5, 5)], BLACK.filled())),
        )?;
    }
    root.present()
}

/// One of the charts, with what it draws.
enum Figure<'a> {
    Three(&'a [PointResult]),
    Four(&'a Analysis),
    Five(&'a Analysis),
    Profile(&'a PointResult, &'a Profiles),
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &Figure) -> Drawn<DB> {
    match f {
        Figure::Three(r) => figure3(root, r),
        Figure::Four(a) => figure4(root, a),
        Figure::Five(a) => figure5(root, a),
        Figure::Profile(r, p) => profile_chart(root, r, p),
    }
}

/// A chart that draws on any backend, so its PNG and SVG show the same thing.
pub(crate) trait Chart {
    /// Draw on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn<DB>;
}

impl Chart for Figure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn<DB> {
        draw(root, self)
    }
}

/// Write `<name>.png` and `<name>.svg` of `size` pixels into the set's folder, each
/// atomically.
pub(crate) fn both(
    set: &mut ResultSet,
    name: &str,
    size: (u32, u32),
    f: &impl Chart,
) -> Result<()> {
    set.start()?;
    let dir = set.dir().to_path_buf();
    // A temporary name the next result set clears if the drawing is killed.
    // (The encoder takes the format from the extension, so it ends in .png.)
    let tmp = dir.join(format!(".bagnold-{name}.tmp.png"));
    {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        f.draw(&root).map_err(chart_err)?;
    }
    std::fs::rename(&tmp, dir.join(format!("{name}.png")))
        .map_err(|e| Error::Io(format!("{}: {e}", dir.join(name).display())))?;
    set.record(&format!("{name}.png"))?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        f.draw(&root).map_err(chart_err)?;
    }
    set.write(&format!("{name}.svg"), svg.as_bytes())
}

/// The file name (without extension) of a point's profile chart.
pub fn profile_chart_name(id: &str) -> String {
    format!("profile-{id}")
}

/// Draw Figures 3, 4 and 5, and a profile chart per point that has profiles, into the
/// result set.
pub fn draw_all(set: &mut ResultSet, results: &[PointResult], a: &Analysis) -> Result<()> {
    register_font()?;
    both(set, "figure4", SIZE, &Figure::Four(a))?;
    both(set, "figure5", SIZE, &Figure::Five(a))?;
    both(set, "figure3", SIZE, &Figure::Three(results))?;
    for r in results {
        if let Some(p) = &r.profiles {
            both(
                set,
                &profile_chart_name(&r.id),
                SIZE,
                &Figure::Profile(r, p),
            )?;
        }
    }
    Ok(())
}
