//! Panel 2, estimated against applied tensions: a scatter per cable with the identity line,
//! and each cable's mean / 95th percentile / largest error in the legend (over every row in
//! range; only the drawn points are thinned).

use super::{Area, Axes, Entry, Swatch, chart, drawing, legend, no_data, open_plot};
use crate::plot::PlotError;
use crate::plot::canvas::SvgDoc;
use crate::plot::decimate;
use crate::plot::figure::Figure;
use crate::plot::stats::{cable_errors, finite_range};
use crate::plot::style::{self, GREY, cable_color};
use plotters::prelude::*;

/// Width of the legend column \[units\].
pub const LEGEND_W: u32 = 460;

/// Draws panel 2, estimated against applied tensions, into `area`.
pub fn draw(area: &Area, doc: &SvgDoc, fig: &Figure) -> Result<(), PlotError> {
    let data = fig.data;
    let pairs: Vec<(usize, Vec<f64>, &Vec<f64>)> = match &data.applied {
        Some(applied) => fig
            .cables
            .iter()
            .map(|&j| (j, fig.estimates(j), &applied[j]))
            .collect(),
        None => Vec::new(),
    };
    let mut values = vec![0.0];
    for (_, est, applied) in &pairs {
        let both = est
            .iter()
            .zip(applied.iter())
            .filter(|(e, a)| e.is_finite() && a.is_finite());
        for (e, a) in both {
            values.push(*e);
            values.push(*a);
        }
    }
    let any = data.has_applied() && values.len() > 1;
    let entries = if any {
        entries(fig, &pairs)
    } else {
        Vec::new()
    };
    let legend_w = super::legend_width(&entries, LEGEND_W);
    let (plot_area, legend_area) = super::with_legend(area, legend_w);
    let range = super::padded(finite_range(values.iter().copied()), 0.05);
    let mut axes = Axes::new(
        "Estimated against applied",
        "applied tension [N]",
        "estimated tension [N]",
    );
    axes.x = range;
    axes.y = range;
    let chart = chart(&plot_area, doc, &axes)?;
    open_plot(doc, &chart, "applied");
    if !data.has_applied() {
        no_data(&chart, doc, "no applied tensions in this log")?;
    } else if values.len() == 1 {
        no_data(&chart, doc, "no estimates in this range")?;
    } else {
        doc.open(&[("class", "identity"), ("stroke-dasharray", "14 10")]);
        chart
            .plotting_area()
            .draw(&PathElement::new(
                vec![(range.0, range.0), (range.1, range.1)],
                GREY.stroke_width(style::THIN),
            ))
            .map_err(drawing)?;
        doc.close();
        let (px, _) = chart.plotting_area().get_pixel_range();
        let cells = ((px.end - px.start) / 6).max(10) as usize;
        for (j, est, applied) in &pairs {
            let c = cable_color(*j);
            let name = format!("T{}", j + 1);
            let points = decimate::scatter(applied, est, range, range, cells);
            if points.is_empty() {
                continue;
            }
            doc.open(&[("class", "series"), ("data-name", &name)]);
            for p in points {
                chart
                    .plotting_area()
                    .draw(&Circle::new(p, 6, c.mix(0.7).filled()))
                    .map_err(drawing)?;
            }
            doc.close();
        }
    }
    doc.close();
    legend(&legend_area, doc, &entries)
}

/// The legend: each cable's errors, the identity line and what the errors are.
fn entries(fig: &Figure, pairs: &[(usize, Vec<f64>, &Vec<f64>)]) -> Vec<Entry> {
    let mut entries: Vec<Entry> = pairs
        .iter()
        .filter_map(|(j, _, _)| {
            let e = cable_errors(fig.data, *j)?;
            Some(Entry {
                swatch: Swatch::Dot(cable_color(*j)),
                lines: vec![
                    format!("T{} mean {:.3} N", j + 1, e.mean_abs),
                    format!("p95 {:.3} max {:.3}", e.p95_abs, e.max_abs),
                ],
            })
        })
        .collect();
    entries.push(Entry::new(Swatch::Dashed(GREY), "identity"));
    entries.push(Entry {
        swatch: Swatch::None,
        lines: vec!["errors [N]:".into(), "|est. − applied|".into()],
    });
    entries
}
