//! Figures 3, 4 and 5 as PNG and SVG charts (plotters). One drawing function per figure,
//! generic over the backend, so the PNG and the SVG show the same thing. Text is set in
//! DejaVu Sans, compiled in (`font/`, Bitstream Vera licence), so no system font is needed.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::analysis::{figure3_points, figure3_series, Analysis};
use super::published::{E_LOOSE, G, REFERENCE_U, RHO_P, WORKED};
use super::PointResult;
use crate::error::{Error, Result};
use crate::io::ResultSet;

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

pub(crate) type Drawn<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

type LogChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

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
        .build_cartesian_2d(x.log_scale(), y.log_scale())?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 16))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    Ok(chart)
}

/// The legend, top left, on a translucent white box.
fn legend<'a, DB: DrawingBackend + 'a>(chart: &mut LogChart<'a, DB>) -> Drawn<DB> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font(("sans-serif", 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
}

fn figure4<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, a: &Analysis) -> Drawn<DB> {
    root.fill(&WHITE)?;
    let pts: Vec<(f64, f64, f64)> = a
        .figure4
        .iter()
        .map(|p| (p.shear_rate_per_s, p.sigma_n_pa, p.shear_rate_per_s_stderr))
        .collect();
    let xr = log_range(pts.iter().map(|p| p.0), 1.4);
    let yr = log_range(pts.iter().map(|p| p.1), 1.6);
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
        yr,
        "shear rate (1/s)",
        "vertical normal stress (Pa)",
    )?;
    chart.draw_series(pts.iter().map(|&(x, y, e)| {
        ErrorBar::new_horizontal(y, (x - e).max(x * 0.5), x, x + e, BLACK.stroke_width(1), 6)
    }))?;
    chart
        .draw_series(
            pts.iter()
                .map(|&(x, y, _)| Circle::new((x, y), 5, BLUE.filled())),
        )?
        .label("bagnold (σn in the measurement sphere)")
        .legend(|(x, y)| Circle::new((x, y), 5, BLUE.filled()));
    if let Some(f) = a.figure4_fit {
        let line = [xr.start, xr.end].map(|x| (x, (f.intercept + f.slope * x.ln()).exp()));
        chart
            .draw_series(LineSeries::new(line, RED.stroke_width(2)))?
            .label(format!("fit: slope {:.3}", f.slope))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RED.stroke_width(2)));
        // Slope 2 through the points' geometric mean: the paper's line.
        let n = pts.len() as f64;
        let (mx, my) = pts
            .iter()
            .fold((0.0, 0.0), |(a, b), p| (a + p.0.ln() / n, b + p.1.ln() / n));
        let line2 = [xr.start, xr.end].map(|x| (x, (my + 2.0 * (x.ln() - mx)).exp()));
        chart
            .draw_series(LineSeries::new(line2, BLACK.stroke_width(1)))?
            .label("slope 2 (pure collisional, the paper)")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(1)));
    }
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
    if let Some(f) = a.figure5_fit {
        // The fitted law traced in (Ūd, H): H from σn, γ̇d from the law, Ūd = γ̇d H / 2.
        let c = RHO_P * crate::paper::figures::mean_solid_fraction(E_LOOSE) * G;
        let curve: Vec<(f64, f64)> = (0..=60)
            .map(|k| {
                let h = (yr.start.ln() + (yr.end.ln() - yr.start.ln()) * k as f64 / 60.0).exp();
                let gd = ((c * h).ln() - f.intercept) / f.slope;
                (crate::paper::figures::u_bar_d(gd.exp(), h), h)
            })
            .filter(|p| p.0 >= xr.start && p.0 <= xr.end)
            .collect();
        chart
            .draw_series(LineSeries::new(curve, RED.stroke_width(2)))?
            .label("fitted law")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RED.stroke_width(2)));
    }
    chart
        .draw_series(pts.iter().map(|&p| Circle::new(p, 5, BLUE.filled())))?
        .label("Figure 4 points")
        .legend(|(x, y)| Circle::new((x, y), 5, BLUE.filled()));
    for (k, w) in WORKED.iter().enumerate() {
        let colour = if k == 0 {
            GREEN.mix(0.9)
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
        .label("worked examples (bagnold's law)")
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
    let xr = log_range(
        pts.iter()
            .map(|r| r.summary.shear_rate_per_s)
            .chain([237.0, 570.0]),
        1.4,
    );
    let yr = log_range(
        pts.iter()
            .flat_map(|r| [r.summary.sigma_n_pa, r.summary.tau_pa])
            .chain([966.0]),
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
    let palette = [BLUE, RED, GREEN, MAGENTA, CYAN];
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
        chart.draw_series(sig.iter().map(|&p| Circle::new(p, 5, c.filled())))?;
        chart.draw_series(LineSeries::new(tau.clone(), c.stroke_width(1)))?;
        chart.draw_series(tau.iter().map(|&p| Circle::new(p, 5, c.stroke_width(2))))?;
    }
    chart
        .draw_series(
            [(570.0, 966.0), (237.0, 967.0)].map(|p| TriangleMarker::new(p, 8, BLACK.filled())),
        )?
        .label("experiments (E): Table 2 D (e 1.169), H (e 0.908)")
        .legend(|(x, y)| TriangleMarker::new((x, y), 6, BLACK.filled()));
    legend(&mut chart)?;
    root.present()
}

/// One of the charts, with what it draws.
enum Figure<'a> {
    Three(&'a [PointResult]),
    Four(&'a Analysis),
    Five(&'a Analysis),
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &Figure) -> Drawn<DB> {
    match f {
        Figure::Three(r) => figure3(root, r),
        Figure::Four(a) => figure4(root, a),
        Figure::Five(a) => figure5(root, a),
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

/// Draw Figures 3, 4 and 5 into the result set.
pub fn draw_all(set: &mut ResultSet, results: &[PointResult], a: &Analysis) -> Result<()> {
    register_font()?;
    both(set, "figure4", SIZE, &Figure::Four(a))?;
    both(set, "figure5", SIZE, &Figure::Five(a))?;
    both(set, "figure3", SIZE, &Figure::Three(results))?;
    Ok(())
}
