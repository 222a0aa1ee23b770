//! The five panels, each drawn into a drawing area of any size, and what they share: the
//! axes (labels with units, readable ticks), the legend column and the "no estimates" note.

pub mod applied;
pub mod displacements;
pub mod fit;
pub mod notes;
pub mod tensions;
pub mod tip;

use super::PlotError;
use super::canvas::{Never, SvgCanvas, SvgDoc};
use super::style::{self, INK, LIGHT_GREY};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A drawing area on the SVG canvas.
pub type Area = DrawingArea<SvgCanvas, Shift>;
/// A chart with `f64` axes on the SVG canvas.
pub type Chart<'a> = ChartContext<'a, SvgCanvas, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A drawing error as the user's message (the SVG canvas itself cannot fail).
pub fn drawing(e: DrawingAreaErrorKind<Never>) -> PlotError {
    PlotError::new(format!("drawing the figure: {e}"))
}

/// A tick label: the value with no more digits than it has (no `1.0000001`, no `-0`).
pub fn tick_label(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    match s {
        "-0" | "" => "0".to_string(),
        s => s.to_string(),
    }
}

/// The characters of the longest tick label likely on an axis over `range`.
pub fn label_chars((lo, hi): (f64, f64)) -> usize {
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return 4;
    }
    let raw = span / 6.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let at = |v: f64| tick_label((v / step).round() * step).chars().count();
    at(lo).max(at(hi)).max(at(lo + step)).max(at(hi - step))
}

/// `range` widened by `pad` of its span on both sides; a single value gets a span of its own.
pub fn padded(range: Option<(f64, f64)>, pad: f64) -> (f64, f64) {
    let (lo, hi) = range.unwrap_or((0.0, 1.0));
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        let half = if lo.abs() > 1e-9 { lo.abs() * 0.1 } else { 1.0 };
        return (lo - half, lo + half);
    }
    (lo - pad * span, hi + pad * span)
}

/// How a panel's axes look.
pub struct Axes<'s> {
    /// The x axis's extent.
    pub x: (f64, f64),
    /// The y axis's extent.
    pub y: (f64, f64),
    /// The x axis's title, with its unit.
    pub x_desc: &'s str,
    /// The y axis's title, with its unit.
    pub y_desc: &'s str,
    /// Space under the plot for ticks and the x title \[units\].
    pub x_label_area: u32,
    /// Space left of the plot for ticks and the y title \[units\].
    pub y_label_area: u32,
    /// The panel's caption.
    pub caption: &'s str,
}

impl Axes<'_> {
    /// Axes over `(0, 1)` both ways with the default label areas.
    pub fn new<'s>(caption: &'s str, x_desc: &'s str, y_desc: &'s str) -> Axes<'s> {
        Axes {
            x: (0.0, 1.0),
            y: (0.0, 1.0),
            x_desc,
            y_desc,
            x_label_area: 130,
            y_label_area: 200,
            caption,
        }
    }
}

/// The margins around every chart: top, right, bottom, left \[units\].
pub const MARGIN: (u32, u32, u32, u32) = (20, 30, 10, 10);

/// Builds the chart of `axes` on `area` and draws its frame, ticks and axis titles (inside a
/// group `class="axes"`).
pub fn chart<'a>(area: &'a Area, doc: &SvgDoc, axes: &Axes) -> Result<Chart<'a>, PlotError> {
    doc.open(&[("class", "axes")]);
    let mut chart = builder(area, axes)
        .build_cartesian_2d(axes.x.0..axes.x.1, axes.y.0..axes.y.1)
        .map_err(drawing)?;
    let formatter = |v: &f64| tick_label(*v);
    // As many ticks as leave room between their labels: across, the widest label and a gap;
    // up, two lines' height.
    let (px, py) = chart.plotting_area().get_pixel_range();
    let char_w = style::text_width("0", style::TICK_PT);
    let label_w = label_chars(axes.x) as f64 * char_w + 14.0;
    let x_ticks = (((px.end - px.start) as f64 / label_w) as usize).clamp(2, 10);
    let y_ticks = (((py.end - py.start) / 110).clamp(3, 8)) as usize;
    chart
        .configure_mesh()
        .x_desc(axes.x_desc)
        .y_desc(axes.y_desc)
        .x_labels(x_ticks)
        .y_labels(y_ticks)
        .x_label_formatter(&formatter)
        .y_label_formatter(&formatter)
        .label_style(style::text(style::TICK_PT, INK))
        .axis_desc_style(style::text(style::LABEL_PT, INK))
        .bold_line_style(LIGHT_GREY.stroke_width(style::THIN))
        .light_line_style(TRANSPARENT)
        .axis_style(INK.stroke_width(style::THIN))
        .set_all_tick_mark_size(12)
        .draw()
        .map_err(drawing)?;
    doc.close();
    Ok(chart)
}

/// The chart of `axes` on `area` before its ranges: margins, label areas, caption.
fn builder<'a, 'b>(area: &'a Area, axes: &Axes) -> ChartBuilder<'a, 'b, SvgCanvas> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(MARGIN.0)
        .margin_right(MARGIN.1)
        .margin_bottom(MARGIN.2)
        .margin_left(MARGIN.3)
        .x_label_area_size(axes.x_label_area)
        .y_label_area_size(axes.y_label_area);
    if !axes.caption.is_empty() {
        builder.caption(axes.caption, style::text(style::CAPTION_PT, INK));
    }
    builder
}

/// A drawing area of `size` units on a canvas of its own, thrown away: to measure a layout
/// before drawing it.
pub fn scratch(size: (u32, u32)) -> Area {
    SvgCanvas::new(size, 1.0, 1.0, style::LINE_PER_EM)
        .0
        .into_drawing_area()
}

/// The size \[units\] of the plot `chart` would draw on `area` with `axes` (their ranges aside),
/// measured on a scratch canvas, so that a range can be made to fit what the plot shows.
pub fn plot_size(area: &Area, axes: &Axes) -> Result<(f64, f64), PlotError> {
    let scratch = scratch(area.dim_in_pixel());
    let chart = builder(&scratch, axes)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(drawing)?;
    let (px, py) = chart.plotting_area().get_pixel_range();
    Ok(((px.end - px.start) as f64, (py.end - py.start) as f64))
}

/// Opens the group of a plot with its data-to-drawing mapping: `data-x="x0 x1"` are the data
/// values at the pixels `data-px="p0 p1"` (and the same for y).
pub fn open_plot(doc: &SvgDoc, chart: &Chart, name: &str) {
    let (x0, x1) = (chart.x_range().start, chart.x_range().end);
    let (y0, y1) = (chart.y_range().start, chart.y_range().end);
    let (px0, py0) = chart.backend_coord(&(x0, y0));
    let (px1, py1) = chart.backend_coord(&(x1, y1));
    doc.open(&[
        ("class", "plot"),
        ("data-name", name),
        ("data-x", &format!("{x0} {x1}")),
        ("data-px", &format!("{px0} {px1}")),
        ("data-y", &format!("{y0} {y1}")),
        ("data-py", &format!("{py0} {py1}")),
    ]);
}

/// "no estimates in this range" (or another reason) in the middle of the plot.
pub fn no_data(chart: &Chart, doc: &SvgDoc, message: &str) -> Result<(), PlotError> {
    doc.open(&[("class", "no-data")]);
    let (x, y) = (chart.x_range(), chart.y_range());
    let centre = ((x.start + x.end) / 2.0, (y.start + y.end) / 2.0);
    chart
        .plotting_area()
        .draw(&Text::new(
            message.to_string(),
            centre,
            style::text(style::CAPTION_PT, style::GREY).pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(drawing)?;
    doc.close();
    Ok(())
}

/// What a legend entry shows before its text.
#[derive(Debug, Clone, Copy)]
pub enum Swatch {
    /// A solid line.
    Line(RGBColor),
    /// A dashed line.
    Dashed(RGBColor),
    /// A filled band (a 1-sigma band).
    Band(RGBColor),
    /// A dot (a scatter's point).
    Dot(RGBColor),
    /// A short tick (rows marked along the bottom).
    Tick(RGBColor),
    /// A colour ramp from start to end of the session.
    Ramp,
    /// The rest shape's tip marker.
    Cross,
    /// Nothing: the text alone.
    None,
}

/// One legend entry: a swatch and one or more lines of text.
pub struct Entry {
    /// What shows before the text.
    pub swatch: Swatch,
    /// The text, one line each.
    pub lines: Vec<String>,
}

impl Entry {
    /// An entry of one line of text.
    pub fn new(swatch: Swatch, text: impl Into<String>) -> Entry {
        Entry {
            swatch,
            lines: vec![text.into()],
        }
    }
}

/// A legend swatch's width \[units\].
const SWATCH_W: i32 = 70;
/// From a swatch to its text \[units\].
const SWATCH_GAP: i32 = 20;

/// The width \[units\] a legend of `entries` takes, in a wide font, and never less than
/// `least` (a panel's usual legend column, so that panels stay aligned).
pub fn legend_width(entries: &[Entry], least: u32) -> u32 {
    let text = entries
        .iter()
        .flat_map(|e| &e.lines)
        .map(|l| style::text_width(l, style::LABEL_PT))
        .fold(0.0, f64::max);
    let needed = (SWATCH_W + SWATCH_GAP) as f64 + text + 20.0;
    (needed.ceil() as u32).max(least)
}

/// Where a legend's first entry starts below its area's top \[units\].
const LEGEND_TOP: i32 = 90;

/// A legend's line height and the gap between its entries \[units\] in `room` units of
/// height: a line of 1.35 em and a third of one between entries when they fit, less gap, then
/// lines down to 1.1 em when they do not (a legend of six cables).
pub fn spacing(entries: &[Entry], room: i32) -> (i32, i32) {
    let em = style::LABEL_PT * style::UNITS_PER_INCH / 72.0;
    let line_h = (em * 1.35) as i32;
    let lines: i32 = entries.iter().map(|e| e.lines.len() as i32).sum();
    let gaps = (entries.len() as i32 - 1).max(1);
    if line_h * lines + gaps * (line_h / 3) <= room {
        (line_h, line_h / 3)
    } else if line_h * lines <= room {
        (line_h, (room - line_h * lines) / gaps)
    } else {
        ((room / lines.max(1)).max((em * 1.1).ceil() as i32), 0)
    }
}

/// Draws a legend as a column of entries from the top of `area` (group `class="legend"`).
pub fn legend(area: &Area, doc: &SvgDoc, entries: &[Entry]) -> Result<(), PlotError> {
    doc.open(&[("class", "legend")]);
    let (line_h, gap) = spacing(entries, area.dim_in_pixel().1 as i32 - LEGEND_TOP - 30);
    let swatch_w = SWATCH_W;
    let mut y = LEGEND_TOP;
    let text_style = style::text(style::LABEL_PT, INK).pos(Pos::new(HPos::Left, VPos::Center));
    for e in entries {
        let cy = y + line_h / 2;
        match e.swatch {
            Swatch::Line(c) => area
                .draw(&PathElement::new(
                    vec![(0, cy), (swatch_w, cy)],
                    c.stroke_width(style::LINE + 2),
                ))
                .map_err(drawing)?,
            Swatch::Dashed(c) => {
                doc.open(&[("stroke-dasharray", "14 9")]);
                area.draw(&PathElement::new(
                    vec![(0, cy), (swatch_w, cy)],
                    c.stroke_width(style::LINE),
                ))
                .map_err(drawing)?;
                doc.close();
            }
            Swatch::Band(c) => area
                .draw(&Rectangle::new(
                    [(0, cy - 14), (swatch_w, cy + 14)],
                    c.mix(0.25).filled(),
                ))
                .map_err(drawing)?,
            Swatch::Dot(c) => area
                .draw(&Circle::new((swatch_w / 2, cy), 9, c.filled()))
                .map_err(drawing)?,
            Swatch::Tick(c) => area
                .draw(&PathElement::new(
                    vec![(swatch_w / 2, cy - 16), (swatch_w / 2, cy + 16)],
                    c.stroke_width(style::LINE),
                ))
                .map_err(drawing)?,
            Swatch::Ramp => {
                let steps = 14;
                for k in 0..steps {
                    let x0 = swatch_w * k / steps;
                    let x1 = swatch_w * (k + 1) / steps;
                    area.draw(&Rectangle::new(
                        [(x0, cy - 14), (x1, cy + 14)],
                        style::time_color(k as f64 / (steps - 1) as f64).filled(),
                    ))
                    .map_err(drawing)?;
                }
            }
            Swatch::Cross => cross(area, (swatch_w / 2, cy), 16)?,
            Swatch::None => {}
        }
        for (k, line) in e.lines.iter().enumerate() {
            area.draw(&Text::new(
                line.clone(),
                (swatch_w + SWATCH_GAP, cy + k as i32 * line_h),
                text_style.clone(),
            ))
            .map_err(drawing)?;
        }
        y += line_h * e.lines.len() as i32 + gap;
    }
    doc.close();
    Ok(())
}

/// A black `+` of half-width `r` at `c` (drawing units of `area`).
pub fn cross(area: &Area, c: (i32, i32), r: i32) -> Result<(), PlotError> {
    let s = BLACK.stroke_width(style::LINE);
    area.draw(&PathElement::new(vec![(c.0 - r, c.1), (c.0 + r, c.1)], s))
        .map_err(drawing)?;
    area.draw(&PathElement::new(vec![(c.0, c.1 - r), (c.0, c.1 + r)], s))
        .map_err(drawing)
}

/// The panel and its legend column: the legend takes `legend_w` units at the right.
pub fn with_legend(area: &Area, legend_w: u32) -> (Area, Area) {
    let (w, _) = area.dim_in_pixel();
    let legend_w = legend_w.min(w / 2);
    area.split_horizontally(w - legend_w)
}

/// Columns to decimate a line to: two per drawing unit of the plot's width is more than any
/// print shows.
pub fn columns(chart: &Chart) -> usize {
    let (xr, _) = chart.plotting_area().get_pixel_range();
    ((xr.end - xr.start).max(1) as usize).min(4000)
}
