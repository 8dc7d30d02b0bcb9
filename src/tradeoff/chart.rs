//! The tradeoff's charts (plotters, the paper's house style):
//! - `tradeoff.png`/`.svg`: accuracy (the largest |error|) against cost (wall time to a
//!   1 % standard error in γ̇d), one panel per state, the Pareto front joined, the settings
//!   that pass filled, the recommended one ringed, the 0.5 % tolerance dashed;
//! - `convergence.png`/`.svg`: |error| against steps per contact: the impact's
//!   restitution error and each state's energy closure, with the measured orders.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::analysis::{on_axis, Analysis, Row, TOLERANCE};
use crate::error::Result;
use crate::io::ResultSet;
use crate::paper::charts::{both, log_range, register_font, tick, Chart, Drawn};

const SIZE: (u32, u32) = (1400, 640);

struct Tradeoff<'a>(&'a Analysis);
/// A labelled line of (x, y) points and its colour.
type Series = (String, Vec<(f64, f64)>, RGBColor);
struct Convergence<'a>(&'a Analysis);

fn states(a: &Analysis) -> Vec<String> {
    let mut s: Vec<String> = Vec::new();
    for r in &a.rows {
        if !s.contains(&r.state) {
            s.push(r.state.clone());
        }
    }
    s
}

fn cost_acc(r: &Row) -> Option<(f64, f64)> {
    let n = r.run.as_ref()?;
    let (c, a) = (n.wall_to_1pct_s, 100.0 * r.accuracy);
    (c.is_finite() && c > 0.0 && a.is_finite() && a > 0.0).then_some((c, a))
}

impl Chart for Tradeoff<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn<DB> {
        let a = self.0;
        root.fill(&WHITE)?;
        let names = states(a);
        let panels = root.split_evenly((1, names.len().max(1)));
        for (name, area) in names.iter().zip(&panels) {
            let rows: Vec<&Row> = a.rows.iter().filter(|r| &r.state == name).collect();
            let pts: Vec<(&Row, (f64, f64))> = rows
                .iter()
                .filter_map(|r| cost_acc(r).map(|p| (*r, p)))
                .collect();
            let xr = log_range(pts.iter().map(|p| p.1 .0), 1.5);
            let yr = log_range(pts.iter().map(|p| p.1 .1).chain([100.0 * TOLERANCE]), 2.0);
            let caption = if a.quick {
                format!("{name} (quick plan: errors are noise)")
            } else {
                name.clone()
            };
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 24))
                .margin(16)
                .x_label_area_size(50)
                .y_label_area_size(80)
                .build_cartesian_2d(xr.clone().log_scale(), yr.log_scale())?;
            chart
                .configure_mesh()
                .x_desc("wall time to a 1 % standard error in γ̇d (s)")
                .y_desc("largest resolved |error| against the reference (%)")
                .label_style(("sans-serif", 16))
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()?;
            // The resolution the skins were swept at, from the rows (the plan's default
            // when they ran).
            let skin_spc = pts
                .iter()
                .find(|(r, _)| r.setting.skin_d != super::DEFAULT_SKIN_D)
                .map_or(super::DEFAULT_STEPS_PER_CONTACT, |(r, _)| {
                    r.setting.steps_per_contact
                });
            let tol = 100.0 * TOLERANCE;
            chart
                .draw_series(DashedLineSeries::new(
                    [(xr.start, tol), (xr.end, tol)],
                    8,
                    6,
                    RED.stroke_width(1),
                ))?
                .label("tolerance 0.5 %")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RED.stroke_width(1)));
            let mut front: Vec<(f64, f64)> = pts
                .iter()
                .filter(|(r, _)| r.pareto)
                .map(|(_, p)| *p)
                .collect();
            front.sort_by(|p, q| p.0.total_cmp(&q.0));
            chart
                .draw_series(LineSeries::new(front, BLACK.stroke_width(2)))?
                .label("Pareto front")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(2)));
            for (r, (x, y)) in &pts {
                let mixed = r.setting.precision != crate::engine::sim::Precision::F64;
                let color = if mixed {
                    MAGENTA
                } else if r.setting.skin_d == super::DEFAULT_SKIN_D {
                    BLUE
                } else {
                    GREEN
                };
                let style = if r.passes {
                    color.filled()
                } else {
                    color.stroke_width(2)
                };
                chart.draw_series([Circle::new((*x, *y), 6, style)])?;
                if a.recommended.is_some_and(|s| s == r.setting) {
                    chart.draw_series([Circle::new((*x, *y), 11, RED.stroke_width(2))])?;
                }
                let label = if r.setting.reference {
                    format!("{} ref", r.setting.steps_per_contact)
                } else if mixed {
                    format!(
                        "{} {}",
                        r.setting.steps_per_contact,
                        r.setting.precision.name()
                    )
                } else if r.setting.skin_d == super::DEFAULT_SKIN_D {
                    format!("{}", r.setting.steps_per_contact)
                } else {
                    format!("skin {}", r.setting.skin_d)
                };
                chart.draw_series([Text::new(
                    label,
                    (*x * 1.06, *y),
                    ("sans-serif", 14).into_font(),
                )])?;
            }
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
                .label("steps per contact (skin 0.15 d); filled: passes")
                .legend(|(x, y)| Circle::new((x, y), 6, BLUE.filled()));
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
                .label(format!("skin ({skin_spc} steps per contact)"))
                .legend(|(x, y)| Circle::new((x, y), 6, GREEN.filled()));
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 15))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()?;
        }
        root.present()
    }
}

impl Chart for Convergence<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn<DB> {
        let a = self.0;
        root.fill(&WHITE)?;
        let mut series: Vec<Series> = Vec::new();
        let order = |what: &str, state: &str| {
            a.orders
                .iter()
                .find(|o| o.what == what && o.state == state)
                .map_or(String::new(), |o| {
                    format!(", order {:.2} ± {:.2}", o.order, o.ci95)
                })
        };
        let palette = [BLUE, GREEN, MAGENTA, CYAN];
        let names = states(a);
        if let Some(first) = names.first() {
            let pts: Vec<(f64, f64)> = on_axis(&a.rows, first)
                .map(|r| (r.setting.steps_per_contact, r.restitution_err_rel.abs()))
                .collect();
            series.push((
                format!(
                    "restitution error, head-on impact{}",
                    order("restitution error", "impact")
                ),
                pts,
                BLACK,
            ));
        }
        for (k, name) in names.iter().enumerate() {
            let pts: Vec<(f64, f64)> = on_axis(&a.rows, name)
                .filter_map(|r| {
                    r.run
                        .as_ref()
                        .map(|n| (r.setting.steps_per_contact, n.energy_closure_rel.abs()))
                })
                .collect();
            series.push((
                format!("energy closure, {name}{}", order("energy closure", name)),
                pts,
                palette[k % palette.len()],
            ));
        }
        let ok = |p: &(f64, f64)| p.0 > 0.0 && p.1.is_finite() && p.1 > 0.0;
        let xr = log_range(series.iter().flat_map(|s| s.1.iter().map(|p| p.0)), 1.3);
        let yr = log_range(
            series
                .iter()
                .flat_map(|s| s.1.iter().filter(|p| ok(p)).map(|p| p.1)),
            3.0,
        );
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Convergence with resolution (default skin)",
                ("sans-serif", 24),
            )
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(xr.log_scale(), yr.log_scale())?;
        chart
            .configure_mesh()
            .x_desc("time steps per contact duration")
            .y_desc("|relative error|")
            .label_style(("sans-serif", 16))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        for (label, pts, color) in series {
            let pts: Vec<(f64, f64)> = pts.into_iter().filter(ok).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, color.filled())))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        root.present()
    }
}

/// Draw both charts into the result set.
pub fn draw(set: &mut ResultSet, a: &Analysis) -> Result<()> {
    register_font()?;
    both(set, "tradeoff", SIZE, &Tradeoff(a))?;
    both(set, "convergence", (900, 640), &Convergence(a))
}
