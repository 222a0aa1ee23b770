//! Panel 5, the sensing displacements over time \[mm\], raw as logged (every row, fitted or not).

use super::{Area, Axes, Entry, Swatch, chart, columns, drawing, legend, no_data, open_plot};
use crate::plot::PlotError;
use crate::plot::canvas::SvgDoc;
use crate::plot::decimate;
use crate::plot::figure::Figure;
use crate::plot::stats::finite_range;
use crate::plot::style::{self, sensing_color};
use plotters::prelude::*;

/// Width of the legend column \[units\].
pub const LEGEND_W: u32 = 400;

/// Draws panel 5, the sensing displacements over time, into `area`.
pub fn draw(area: &Area, doc: &SvgDoc, fig: &Figure) -> Result<(), PlotError> {
    let data = fig.data;
    let (plot_area, legend_area) = super::with_legend(area, LEGEND_W);
    let all = data.d.iter().flat_map(|c| c.iter().copied());
    let found = finite_range(all);
    let mut axes = Axes::new(
        "Sensing displacements",
        fig.time_label(),
        "displacement [mm]",
    );
    axes.x = fig.x_range();
    axes.y = super::padded(found, 0.06);
    let chart = chart(&plot_area, doc, &axes)?;
    open_plot(doc, &chart, "displacements");
    let mut entries = Vec::new();
    if found.is_none() {
        no_data(&chart, doc, "no displacements in this range")?;
    }
    let cols = columns(&chart);
    for (j, d) in data.d.iter().enumerate() {
        let c = sensing_color(j);
        let name = format!("d{}", j + 1);
        let segs = decimate::line(&data.t, d, axes.x, cols);
        if segs.is_empty() {
            continue;
        }
        doc.open(&[("class", "series"), ("data-name", &name)]);
        for seg in segs {
            chart
                .plotting_area()
                .draw(&PathElement::new(seg, c.stroke_width(style::LINE - 1)))
                .map_err(drawing)?;
        }
        doc.close();
        entries.push(Entry::new(Swatch::Line(c), name));
    }
    doc.close();
    legend(&legend_area, doc, &entries)
}
