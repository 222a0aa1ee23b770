//! Panel 1, tensions over time: one line per cable in the app's colour, the 1-sigma band where
//! the log has `T*_sd`, the applied tensions as dashed steps, notes as vertical markers
//! labelled in a band above the data (`notes`) and poor-fit and failed rows as ticks along the
//! bottom.

use super::{
    Area, Axes, Entry, Swatch, chart, columns, drawing, legend, no_data, notes, open_plot,
};
use crate::plot::PlotError;
use crate::plot::canvas::SvgDoc;
use crate::plot::data::Status;
use crate::plot::decimate;
use crate::plot::figure::Figure;
use crate::plot::stats::finite_range;
use crate::plot::style::{self, FAILED, NOTE, POOR, cable_color};
use plotters::prelude::*;

/// Width of the legend column \[units\].
pub const LEGEND_W: u32 = 400;

/// The applied tensions of one cable as the corners of steps: each change is a vertical jump
/// at the row where the new value first appears.
pub fn steps(t: &[f64], applied: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut xs = Vec::with_capacity(t.len());
    let mut ys = Vec::with_capacity(t.len());
    let mut prev = f64::NAN;
    for (&x, &a) in t.iter().zip(applied) {
        if a.is_finite() && prev.is_finite() && a != prev {
            xs.push(x);
            ys.push(prev);
        }
        xs.push(x);
        ys.push(a);
        prev = a;
    }
    (xs, ys)
}

/// Draws panel 1, tensions over time, into `area`.
pub fn draw(area: &Area, doc: &SvgDoc, fig: &Figure) -> Result<(), PlotError> {
    let data = fig.data;
    let (plot_area, legend_area) = super::with_legend(area, LEGEND_W);
    let estimates: Vec<(usize, Vec<f64>)> =
        fig.cables.iter().map(|&j| (j, fig.estimates(j))).collect();
    let sd = |j: usize| data.tension_sd.as_ref().map(|s| &s[j]);
    let applied = |j: usize| data.applied.as_ref().map(|a| &a[j]);
    let mut values: Vec<f64> = vec![0.0];
    for (j, est) in &estimates {
        if let Some((lo, hi)) = finite_range(est.iter().copied()) {
            values.extend([lo, hi]);
        }
        if let Some(s) = sd(*j) {
            let band = est.iter().zip(s.iter());
            if let Some((lo, hi)) = finite_range(band.clone().map(|(t, s)| t - s)) {
                values.push(lo);
                values.push(finite_range(band.map(|(t, s)| t + s)).map_or(hi, |r| r.1));
            }
        }
        if let Some(r) = applied(*j).and_then(|a| finite_range(a.iter().copied())) {
            values.extend([r.0, r.1]);
        }
    }
    let mut axes = Axes::new("Tensions", fig.time_label(), "tension [N]");
    axes.x = fig.x_range();
    let (lo, hi) = super::padded(finite_range(values), 0.06);
    // The note labels' band above the data: the range grows upwards by its height.
    let (width, height) = super::plot_size(&plot_area, &axes)?;
    let markers = notes::markers(fig, axes.x, width);
    let texts: Vec<(f64, &str)> = markers.iter().map(|m| (m.1, m.2)).collect();
    let placed = notes::layout(&texts, width);
    let rows = placed.iter().map(|p| p.row + 1).max().unwrap_or(0);
    let band = (notes::band_height(rows) / height.max(1.0)).min(0.45);
    axes.y = (lo, (hi - band * lo) / (1.0 - band));
    let chart = chart(&plot_area, doc, &axes)?;
    open_plot(doc, &chart, "tensions");
    let cols = columns(&chart);
    let mut entries: Vec<Entry> = Vec::new();
    let mut any_sd = false;
    // The estimates first, then the applied tensions dashed on top (they often coincide).
    if !data.has_estimates() {
        no_data(&chart, doc, "no estimates in this range")?;
    }
    for (j, est) in &estimates {
        let (j, c) = (*j, cable_color(*j));
        let name = format!("T{}", j + 1);
        if let Some(s) = sd(j).filter(|_| data.has_estimates()) {
            let lo: Vec<f64> = est.iter().zip(s).map(|(t, s)| t - s).collect();
            let hi: Vec<f64> = est.iter().zip(s).map(|(t, s)| t + s).collect();
            let outlines = decimate::band(&data.t, &lo, &hi, axes.x, cols / 2);
            if !outlines.is_empty() {
                any_sd = true;
                doc.open(&[("class", "band"), ("data-name", &name)]);
                for outline in outlines {
                    chart
                        .plotting_area()
                        .draw(&Polygon::new(outline, c.mix(0.18).filled()))
                        .map_err(drawing)?;
                }
                doc.close();
            }
        }
        if data.has_estimates() {
            doc.open(&[("class", "series"), ("data-name", &name)]);
            for seg in decimate::line(&data.t, est, axes.x, cols) {
                chart
                    .plotting_area()
                    .draw(&PathElement::new(seg, c.stroke_width(style::LINE)))
                    .map_err(drawing)?;
            }
            doc.close();
        }
        entries.push(Entry::new(Swatch::Line(c), format!("T{} estimated", j + 1)));
        if let Some(a) = applied(j).filter(|a| a.iter().any(|v| v.is_finite())) {
            // Each cable's applied line in the legend, dashed in its own (darker) colour.
            entries.push(Entry::new(
                Swatch::Dashed(style::darker(c)),
                format!("T{} applied", j + 1),
            ));
            let (xs, ys) = steps(&data.t, a);
            let name = format!("applied_T{}", j + 1);
            doc.open(&[
                ("class", "series applied"),
                ("data-name", &name),
                ("stroke-dasharray", "18 11"),
            ]);
            for seg in decimate::line(&xs, &ys, axes.x, cols) {
                chart
                    .plotting_area()
                    .draw(&PathElement::new(
                        seg,
                        style::darker(c).stroke_width(style::LINE - 1),
                    ))
                    .map_err(drawing)?;
            }
            doc.close();
        }
    }
    if any_sd {
        entries.push(Entry::new(Swatch::Band(style::INK), "±1σ"));
    }
    for (status, color, class, label) in [
        (Status::Poor, POOR, "poor-fit", "poor fit"),
        (Status::Failed, FAILED, "failed", "failed"),
    ] {
        let xs = decimate::marks(&data.t, |i| data.status[i] == status, axes.x, cols / 3);
        if xs.is_empty() {
            continue;
        }
        let (y0, y1) = axes.y;
        let top = y0 + (y1 - y0) * 0.035;
        doc.open(&[("class", class)]);
        for x in xs {
            chart
                .plotting_area()
                .draw(&PathElement::new(
                    vec![(x, y0), (x, top)],
                    color.stroke_width(style::LINE),
                ))
                .map_err(drawing)?;
        }
        doc.close();
        entries.push(Entry::new(Swatch::Tick(color), label));
    }
    if !data.notes.is_empty() {
        notes::draw(&chart, doc, fig, &placed)?;
        entries.push(Entry::new(Swatch::Line(NOTE), "note"));
    }
    doc.close();
    legend(&legend_area, doc, &entries)
}
