//! Panel 4, the tip path: the x-z, y-z and x-y projections \[mm\] with equal axes (a millimetre
//! is as long across as up), each plot's range and shape fitted to the path it shows, coloured
//! by time, with the rest shape's tip marked where it falls inside (and in numbers in the
//! legend).

use super::{Area, Axes, Entry, Swatch, chart, cross, drawing, legend, no_data, open_plot};
use crate::plot::PlotError;
use crate::plot::canvas::SvgDoc;
use crate::plot::decimate;
use crate::plot::figure::Figure;
use crate::plot::stats::finite_range;
use crate::plot::style::{self, time_color};
use plotters::prelude::*;

/// Width of the legend column \[units\].
pub const LEGEND_W: u32 = 400;

/// Colour steps along the path (each a polyline of its own).
const COLOR_STEPS: usize = 48;

/// Ranges around `a` and `b` widened so that one data unit is as long on both axes of a plot
/// `w` x `h` drawing units.
pub fn equal_ranges(a: (f64, f64), b: (f64, f64), w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
    let per_unit = ((a.1 - a.0) / w).max((b.1 - b.0) / h);
    let around = |r: (f64, f64), len: f64| {
        let c = (r.0 + r.1) / 2.0;
        (c - per_unit * len / 2.0, c + per_unit * len / 2.0)
    };
    (around(a, w), around(b, h))
}

/// The shortest side of a projection's plot \[units\]: a flat path gets a band this tall, not
/// a line.
pub const MIN_SIDE: f64 = 160.0;

/// The plot of ranges `a` across and `b` up in a space `w` x `h` drawing units, fitted to them
/// with one scale both ways: its size \[units\] and its ranges (the shorter widened only to keep
/// the plot at least [`MIN_SIDE`] or to keep the scale).
pub fn fitted_plot(
    a: (f64, f64),
    b: (f64, f64),
    w: f64,
    h: f64,
) -> ((f64, f64), (f64, f64), (f64, f64)) {
    let (da, db) = ((a.1 - a.0).max(1e-9), (b.1 - b.0).max(1e-9));
    let scale = (w / da).min(h / db);
    let pw = (da * scale).max(MIN_SIDE.min(w)).round().max(1.0);
    let ph = (db * scale).max(MIN_SIDE.min(h)).round().max(1.0);
    let (ra, rb) = equal_ranges(a, b, pw, ph);
    ((pw, ph), ra, rb)
}

/// The projections drawn: the indices (x 0, y 1, z 2) across and up.
const PLANES: [(usize, usize); 3] = [(0, 2), (1, 2), (0, 1)];
const NAMES: [&str; 3] = ["x", "y", "z"];

/// The tip's x, y, z \[mm\] of every row, NaN on rows without a fit.
fn tip_mm(fig: &Figure) -> [Vec<f64>; 3] {
    let data = fig.data;
    match &data.tip {
        Some(tip) => std::array::from_fn(|k| {
            tip[k]
                .iter()
                .zip(&data.status)
                .map(|(&v, s)| if s.has_fit() { v } else { f64::NAN })
                .collect()
        }),
        None => std::array::from_fn(|_| vec![f64::NAN; data.rows()]),
    }
}

/// The panel's caption on `area`, its three columns and its legend's area.
fn split(area: &Area, fig: &Figure) -> Result<(Vec<Area>, Area), PlotError> {
    let area = area
        .titled("Tip path", style::text(style::CAPTION_PT, style::INK))
        .map_err(drawing)?;
    let entries = entries(fig, fig.x_range());
    let (plots, legend_area) = super::with_legend(&area, super::legend_width(&entries, LEGEND_W));
    Ok((plots.split_evenly((1, 3)), legend_area))
}

/// The axes of projection `(a, b)` in a column `(cw, ch)` units and the plot's size \[units\]
/// shaped to the path.
fn projection(
    fig: &Figure,
    tip: &[Vec<f64>; 3],
    (a, b): (usize, usize),
    (cw, ch): (u32, u32),
) -> (Axes<'static>, (f64, f64)) {
    let range = |k: usize| {
        // The path's range; the rest shape's tip only when there is no path.
        let rest = fig.rest_tip_mm.map(|r| r[k]);
        let found = finite_range(tip[k].iter().copied()).or_else(|| finite_range(rest));
        super::padded(found, 0.08)
    };
    let mut axes = Axes::new("", X_DESC[a], X_DESC[b]);
    axes.y_label_area = 190;
    let (m_top, m_right, m_bottom, m_left) = super::MARGIN;
    let pw = cw
        .saturating_sub(m_left + m_right + axes.y_label_area)
        .max(1) as f64;
    let ph = ch
        .saturating_sub(m_top + m_bottom + axes.x_label_area)
        .max(1) as f64;
    let (size, ra, rb) = fitted_plot(range(a), range(b), pw, ph);
    (axes.x, axes.y) = (ra, rb);
    (axes, size)
}

/// The axis titles of x, y and z.
const X_DESC: [&str; 3] = ["x [mm]", "y [mm]", "z [mm]"];

/// The height \[units\] the panel needs of an area `size` units: no taller than its tallest
/// plot, shaped to the path, with its labels and caption.
pub fn height(fig: &Figure, size: (u32, u32)) -> Result<u32, PlotError> {
    let (columns, _) = split(&super::scratch(size), fig)?;
    let tip = tip_mm(fig);
    let mut need = 0;
    for (col, plane) in columns.iter().zip(PLANES) {
        let (cw, ch) = col.dim_in_pixel();
        let (axes, (_, ph)) = projection(fig, &tip, plane, (cw, ch));
        let (m_top, _, m_bottom, _) = super::MARGIN;
        let used = ph as u32 + m_top + m_bottom + axes.x_label_area;
        need = need.max(size.1.saturating_sub(ch) + used);
    }
    Ok(need.min(size.1))
}

/// Draws panel 4, the tip path, into `area`.
pub fn draw(area: &Area, doc: &SvgDoc, fig: &Figure) -> Result<(), PlotError> {
    let data = fig.data;
    let (t0, t1) = fig.x_range();
    let entries = entries(fig, (t0, t1));
    let (columns, legend_area) = split(area, fig)?;
    let tip = tip_mm(fig);
    let any = tip[0].iter().any(|v| v.is_finite());
    for (col, (a, b)) in columns.iter().zip(PLANES) {
        let (cw, ch) = col.dim_in_pixel();
        let (axes, (pw, ph)) = projection(fig, &tip, (a, b), (cw, ch));
        let (m_top, m_right, m_bottom, m_left) = super::MARGIN;
        // The plot shrunk to the path's shape, centred in its column.
        let spare_w = cw.saturating_sub(m_left + m_right + axes.y_label_area + pw as u32);
        let spare_h = ch.saturating_sub(m_top + m_bottom + axes.x_label_area + ph as u32);
        let (top, left) = (spare_h / 2, spare_w / 2);
        let col = &col.margin(top, spare_h - top, left, spare_w - left);
        let chart = chart(col, doc, &axes)?;
        let name = format!("{}-{}", NAMES[a], NAMES[b]);
        open_plot(doc, &chart, &name);
        if !any {
            no_data(&chart, doc, "no estimates in this range")?;
        } else {
            let step = (axes.x.1 - axes.x.0) / pw * 3.0;
            let kept = decimate::path(&tip[a], &tip[b], step);
            doc.open(&[
                ("class", "series path"),
                ("data-name", &format!("tip {name}")),
            ]);
            let bin = |i: usize| {
                let f = if t1 > t0 {
                    (data.t[i] - t0) / (t1 - t0)
                } else {
                    0.0
                };
                ((f * COLOR_STEPS as f64) as usize).min(COLOR_STEPS - 1)
            };
            let mut k = 0;
            while k + 1 < kept.len() {
                let b0 = bin(kept[k]);
                let mut end = k + 1;
                while end + 1 < kept.len() && bin(kept[end]) == b0 {
                    end += 1;
                }
                let pts: Vec<(f64, f64)> = kept[k..=end]
                    .iter()
                    .map(|&i| (tip[a][i], tip[b][i]))
                    .collect();
                let c = time_color((b0 as f64 + 0.5) / COLOR_STEPS as f64);
                chart
                    .plotting_area()
                    .draw(&PathElement::new(pts, c.stroke_width(style::LINE)))
                    .map_err(drawing)?;
                k = end;
            }
            if kept.len() == 1 {
                let i = kept[0];
                chart
                    .plotting_area()
                    .draw(&Circle::new(
                        (tip[a][i], tip[b][i]),
                        8,
                        time_color(0.0).filled(),
                    ))
                    .map_err(drawing)?;
            }
            doc.close();
        }
        if let Some(rest) = fig.rest_tip_mm {
            // Marked where it is inside the path's range (the legend gives it in numbers).
            let inside = (axes.x.0..=axes.x.1).contains(&rest[a])
                && (axes.y.0..=axes.y.1).contains(&rest[b]);
            doc.open(&[("class", "rest-tip"), ("data-shown", &inside.to_string())]);
            if inside {
                let c = chart.backend_coord(&(rest[a], rest[b]));
                let base = col.get_base_pixel();
                cross(col, (c.0 - base.0, c.1 - base.1), 18)?;
            }
            doc.close();
        }
        doc.close();
    }
    legend(&legend_area, doc, &entries)
}

/// The legend: the time ramp from `t0` to `t1` and the rest shape's tip.
fn entries(fig: &Figure, (t0, t1): (f64, f64)) -> Vec<Entry> {
    let unit = fig.data.time_axis().unit();
    let mut entries = vec![Entry {
        swatch: Swatch::Ramp,
        lines: vec![
            "time".to_string(),
            format!(
                "{} → {}{unit}",
                super::tick_label((t0 * 100.0).round() / 100.0),
                super::tick_label((t1 * 100.0).round() / 100.0)
            ),
        ],
    }];
    if let Some([x, y, z]) = fig.rest_tip_mm {
        let mm = |v: f64| super::tick_label(v.round());
        entries.push(Entry {
            swatch: Swatch::Cross,
            lines: vec![
                "rest shape's tip".to_string(),
                format!("({}, {}, {}) mm", mm(x), mm(y), mm(z)),
            ],
        });
    }
    entries
}
