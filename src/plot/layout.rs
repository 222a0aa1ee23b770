//! The pages: one panel on its own (`X.tensions.svg`, ...) or the one-page A4 summary
//! (`X.session.svg`) with a title and all five panels.

use super::PlotError;
use super::canvas::SvgCanvas;
use super::figure::Figure;
use super::panels::{self, Area, drawing};
use super::style::{self, INK, MM_PER_UNIT};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// One of the five panels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Panel {
    /// Tensions over time.
    Tensions,
    /// Estimated against applied tensions.
    Applied,
    /// Fit quality over time: RMS residual and chi2 per degree of freedom.
    Fit,
    /// The tip path in three projections.
    Tip,
    /// The sensing displacements over time.
    Displacements,
}

impl Panel {
    /// The five panels in the summary's order.
    pub const ALL: [Panel; 5] = [
        Panel::Tensions,
        Panel::Applied,
        Panel::Fit,
        Panel::Tip,
        Panel::Displacements,
    ];

    /// The name in file names and in the SVG (`X.tensions.svg`, `class="panel"
    /// data-name="tensions"`).
    pub fn name(self) -> &'static str {
        match self {
            Panel::Tensions => "tensions",
            Panel::Applied => "applied",
            Panel::Fit => "fit",
            Panel::Tip => "tip",
            Panel::Displacements => "displacements",
        }
    }

    fn draw(self, area: &Area, doc: &super::canvas::SvgDoc, fig: &Figure) -> Result<(), PlotError> {
        doc.open(&[("class", "panel"), ("data-name", self.name())]);
        match self {
            Panel::Tensions => panels::tensions::draw(area, doc, fig),
            Panel::Applied => panels::applied::draw(area, doc, fig),
            Panel::Fit => panels::fit::draw(area, doc, fig),
            Panel::Tip => panels::tip::draw(area, doc, fig),
            Panel::Displacements => panels::displacements::draw(area, doc, fig),
        }?;
        doc.close();
        Ok(())
    }
}

/// A panel page's size \[units\] (178 x 102 mm at 300 per inch).
pub const PANEL_SIZE: (u32, u32) = (2100, 1200);

/// The summary's size \[units\]: A4 portrait at 300 per inch.
pub const A4_SIZE: (u32, u32) = (2480, 3508);

/// A canvas of `size` units shown `mm` wide and high (the units' own size when None).
fn canvas(size: (u32, u32), mm: Option<(f64, f64)>) -> (SvgCanvas, super::canvas::SvgDoc) {
    style::register_font();
    let (w, h) = mm.unwrap_or((size.0 as f64 * MM_PER_UNIT, size.1 as f64 * MM_PER_UNIT));
    SvgCanvas::new(size, w, h, style::LINE_PER_EM)
}

/// One panel on a page of its own, as SVG.
pub fn panel_svg(fig: &Figure, panel: Panel) -> Result<String, PlotError> {
    let (canvas, doc) = canvas(PANEL_SIZE, None);
    {
        let root = canvas.into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        let area = root.margin(30, 30, 30, 30);
        panel.draw(&area, &doc, fig)?;
    }
    Ok(doc.finish())
}

/// The title lines of the summary.
pub fn title_lines(fig: &Figure) -> (String, String) {
    let rows = fig.data.rows();
    let unit = fig.data.time_axis().unit();
    let span = match super::stats::finite_range(fig.data.t.iter().copied()) {
        Some((a, b)) => format!(
            "{}–{}{unit} ({}{unit})",
            panels::tick_label((a * 100.0).round() / 100.0),
            panels::tick_label((b * 100.0).round() / 100.0),
            panels::tick_label(((b - a) * 100.0).round() / 100.0)
        ),
        None => "no times".to_string(),
    };
    let of_total = if rows == fig.total_rows {
        String::new()
    } else {
        format!(" of {}", fig.total_rows)
    };
    (
        format!("{} · profile {}", fig.log_name, fig.profile.name),
        format!("{rows} rows{of_total} · {span} · {}", fig.counts().text()),
    )
}

/// The one-page summary: title, then the tensions, the estimated-against-applied and fit
/// quality side by side, the tip path (as tall as its plots need) and the displacements, laid
/// out for A4 portrait.
pub fn summary_svg(fig: &Figure) -> Result<String, PlotError> {
    let (canvas, doc) = canvas(A4_SIZE, Some((210.0, 297.0)));
    {
        let root = canvas.into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        // 12 mm margins all round.
        let page = root.margin(140, 140, 140, 140);
        let (title, rest) = page.split_vertically(200);
        doc.open(&[("class", "title")]);
        let (line1, line2) = title_lines(fig);
        title
            .draw(&Text::new(
                line1,
                (0, 10),
                style::text(style::TITLE_PT, INK).pos(Pos::new(HPos::Left, VPos::Top)),
            ))
            .map_err(drawing)?;
        title
            .draw(&Text::new(
                line2,
                (0, 100),
                style::text(style::LABEL_PT + 0.5, INK).pos(Pos::new(HPos::Left, VPos::Top)),
            ))
            .map_err(drawing)?;
        doc.close();
        // The tip path's row as tall as its plots, shaped to the path, need (at most 24 %);
        // what it leaves goes to the other rows in thirds.
        let (w, h) = rest.dim_in_pixel();
        let tip_h = panels::tip::height(fig, (w, h * 24 / 100))?;
        let spare = (h * 24 / 100).saturating_sub(tip_h) / 3;
        let rows = rest.split_by_breakpoints::<u32, u32, _, _>(
            [] as [u32; 0],
            [
                h * 26 / 100 + spare,
                h * 52 / 100 + 2 * spare,
                h * 52 / 100 + 2 * spare + tip_h,
            ],
        );
        Panel::Tensions.draw(&rows[0], &doc, fig)?;
        let (w, _) = rows[1].dim_in_pixel();
        let (left, right) = rows[1].split_horizontally(w * 56 / 100);
        Panel::Applied.draw(&left, &doc, fig)?;
        Panel::Fit.draw(&right, &doc, fig)?;
        Panel::Tip.draw(&rows[2], &doc, fig)?;
        Panel::Displacements.draw(&rows[3], &doc, fig)?;
    }
    Ok(doc.finish())
}
