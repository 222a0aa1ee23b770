//! Panel 3, fit quality over time: the RMS residual \[mm\] against the declared measurement
//! noise and, where the log has `chi2` and `dof`, chi2 per degree of freedom against 1 in a
//! second plot below on the same time axis.

use super::{Area, Axes, Entry, Swatch, chart, columns, drawing, legend, no_data, open_plot};
use crate::plot::PlotError;
use crate::plot::canvas::SvgDoc;
use crate::plot::decimate;
use crate::plot::figure::Figure;
use crate::plot::stats::finite_range;
use crate::plot::style::{self, NOISE};
use plotters::prelude::*;

/// Width of the legend column \[units\].
pub const LEGEND_W: u32 = 340;

const RMS: RGBColor = RGBColor(0x1f, 0x3a, 0x93);
const CHI2: RGBColor = RGBColor(0xa0, 0x40, 0x00);

/// Draws panel 3, fit quality over time, into `area`.
pub fn draw(area: &Area, doc: &SvgDoc, fig: &Figure) -> Result<(), PlotError> {
    let data = fig.data;
    let fitted = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .zip(&data.status)
            .map(|(&x, s)| if s.has_fit() { x } else { f64::NAN })
            .collect()
    };
    let rms = fitted(&data.rms_mm);
    let chi2 = data.chi2_dof.as_deref().map(fitted);
    let chi2 = chi2.filter(|c| c.iter().any(|v| v.is_finite()));
    let mut entries = Vec::new();
    if data.has_estimates() {
        entries.push(Entry::new(Swatch::Line(RMS), "RMS"));
    }
    entries.push(Entry::new(
        Swatch::Dashed(NOISE),
        format!("noise {} mm", fig.noise_mm),
    ));
    if chi2.is_some() {
        entries.push(Entry::new(Swatch::Line(CHI2), "χ²/dof"));
        entries.push(Entry::new(Swatch::Dashed(NOISE), "χ²/dof = 1"));
    }
    let legend_w = super::legend_width(&entries, LEGEND_W);
    let (plot_area, legend_area) = super::with_legend(area, legend_w);
    let (rms_area, chi2_area) = match &chi2 {
        Some(_) => {
            let (_, h) = plot_area.dim_in_pixel();
            let (a, b) = plot_area.split_vertically(h * 55 / 100);
            (a, Some(b))
        }
        None => (plot_area, None),
    };

    let upper = finite_range(rms.iter().copied().chain([fig.noise_mm])).map_or(1.0, |r| r.1);
    // With chi2/dof below, the time axis is titled once, under it.
    let x_desc = if chi2.is_some() { "" } else { fig.time_label() };
    let mut axes = Axes::new("Fit quality", x_desc, "RMS residual [mm]");
    axes.x = fig.x_range();
    axes.y = (0.0, upper * 1.08);
    let rms_chart = chart(&rms_area, doc, &axes)?;
    open_plot(doc, &rms_chart, "rms");
    if !data.has_estimates() {
        no_data(&rms_chart, doc, "no estimates in this range")?;
    }
    if data.has_estimates() {
        series(&rms_chart, doc, "rms_mm", &data.t, &rms, axes.x, RMS)?;
    }
    doc.open(&[
        ("class", "reference noise"),
        ("data-value", &fig.noise_mm.to_string()),
        ("stroke-dasharray", "18 11"),
    ]);
    rms_chart
        .plotting_area()
        .draw(&PathElement::new(
            vec![(axes.x.0, fig.noise_mm), (axes.x.1, fig.noise_mm)],
            NOISE.stroke_width(style::THIN + 1),
        ))
        .map_err(drawing)?;
    doc.close();
    doc.close();

    if let (Some(chi2), Some(chi2_area)) = (chi2, chi2_area) {
        let upper = finite_range(chi2.iter().copied().chain([1.0])).map_or(2.0, |r| r.1);
        let mut axes = Axes::new("", fig.time_label(), "χ²/dof");
        axes.x = fig.x_range();
        axes.y = (0.0, upper * 1.08);
        let c = chart(&chi2_area, doc, &axes)?;
        open_plot(doc, &c, "chi2_dof");
        series(&c, doc, "chi2_dof", &data.t, &chi2, axes.x, CHI2)?;
        doc.open(&[("class", "reference chi2"), ("stroke-dasharray", "18 11")]);
        c.plotting_area()
            .draw(&PathElement::new(
                vec![(axes.x.0, 1.0), (axes.x.1, 1.0)],
                NOISE.stroke_width(style::THIN + 1),
            ))
            .map_err(drawing)?;
        doc.close();
        doc.close();
    }
    legend(&legend_area, doc, &entries)
}

fn series(
    chart: &super::Chart,
    doc: &SvgDoc,
    name: &str,
    t: &[f64],
    y: &[f64],
    range: (f64, f64),
    color: RGBColor,
) -> Result<(), PlotError> {
    doc.open(&[("class", "series"), ("data-name", name)]);
    for seg in decimate::line(t, y, range, columns(chart)) {
        chart
            .plotting_area()
            .draw(&PathElement::new(seg, color.stroke_width(style::LINE - 1)))
            .map_err(drawing)?;
    }
    doc.close();
    Ok(())
}
