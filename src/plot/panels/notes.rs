//! The notes of the tensions panel: a vertical marker per note and its label in a band of rows
//! above the data, so that no label is written over a line. A label goes into the first row
//! where it touches no other; one that finds no free row is left out (its marker and tooltip
//! stay).

use super::{Chart, drawing};
use crate::plot::PlotError;
use crate::plot::canvas::SvgDoc;
use crate::plot::figure::Figure;
use crate::plot::style::{self, NOTE};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Rows of labels the band holds at most.
pub const MAX_ROWS: usize = 3;

/// Characters of a label at most: a longer note ends in `…` (its tooltip has it whole).
pub const MAX_CHARS: usize = 28;

/// From a marker to its label, and between two labels in a row \[units\].
const GAP: f64 = 10.0;

/// Height of a row of labels \[units\].
pub fn row_height() -> f64 {
    style::LABEL_PT * style::UNITS_PER_INCH / 72.0 * 1.3
}

/// The band's height \[units\] for `rows` rows of labels (none without labels).
pub fn band_height(rows: usize) -> f64 {
    if rows == 0 {
        0.0
    } else {
        rows as f64 * row_height() + 2.0 * GAP
    }
}

/// One label placed in the band.
#[derive(Debug, Clone, PartialEq)]
pub struct Placed {
    /// Which of the markers it labels (an index into the list laid out).
    pub index: usize,
    /// The text drawn (cut to [`MAX_CHARS`]).
    pub text: String,
    /// Its left edge \[units from the plot's left\].
    pub left: f64,
    /// Its row, 0 at the top.
    pub row: usize,
}

/// `text` cut to [`MAX_CHARS`] characters, the last one `…` when cut.
pub fn cut(text: &str) -> String {
    if text.chars().count() > MAX_CHARS {
        let head: String = text.chars().take(MAX_CHARS - 1).collect();
        format!("{head}…")
    } else {
        text.to_string()
    }
}

/// Places the labels of markers at `x` \[units from the plot's left\] in a plot `width` wide:
/// right of its marker, or left of it where it would run past the plot, in the first row
/// where it keeps `GAP` from every other label.
pub fn layout(markers: &[(f64, &str)], width: f64) -> Vec<Placed> {
    let mut rows: Vec<Vec<(f64, f64)>> = vec![Vec::new(); MAX_ROWS];
    let mut placed = Vec::new();
    for (index, &(x, text)) in markers.iter().enumerate() {
        let text = cut(text);
        let w = style::text_width(&text, style::LABEL_PT);
        let mut left = x + GAP;
        if left + w > width {
            left = (x - GAP - w).max(0.0);
        }
        let free = |row: &Vec<(f64, f64)>| {
            row.iter()
                .all(|&(a, b)| left + w + GAP <= a || left >= b + GAP)
        };
        if let Some(row) = rows.iter().position(free) {
            rows[row].push((left, left + w));
            placed.push(Placed {
                index,
                text,
                left,
                row,
            });
        }
    }
    placed
}

/// The markers' x \[units from the plot's left\] and texts: the notes at finite times, of a
/// plot `width` units wide over the times `x`.
pub fn markers<'f>(fig: &'f Figure, x: (f64, f64), width: f64) -> Vec<(usize, f64, &'f str)> {
    fig.data
        .notes
        .iter()
        .filter_map(|(row, text)| {
            let t = fig.data.t[*row];
            t.is_finite()
                .then(|| (*row, (t - x.0) / (x.1 - x.0) * width, text.as_str()))
        })
        .collect()
}

/// Draws each note's marker across `chart` (groups `class="note"` with the note as tooltip),
/// then the labels `placed` in the band at its top (`class="note-label"`).
pub fn draw(chart: &Chart, doc: &SvgDoc, fig: &Figure, placed: &[Placed]) -> Result<(), PlotError> {
    let (x, y) = (chart.x_range(), chart.y_range());
    let (px, _) = chart.plotting_area().get_pixel_range();
    let width = (px.end - px.start).max(1) as f64;
    let pixels = chart.plotting_area().strip_coord_spec();
    let label_style = style::text(style::LABEL_PT, NOTE).pos(Pos::new(HPos::Left, VPos::Top));
    for (row, t, text) in markers(fig, (x.start, x.end), width) {
        doc.open(&[
            ("class", "note"),
            ("data-row", &(row + 1).to_string()),
            ("data-t", &t.to_string()),
        ]);
        doc.title(text);
        let time = fig.data.t[row];
        chart
            .plotting_area()
            .draw(&PathElement::new(
                vec![(time, y.start), (time, y.end)],
                NOTE.stroke_width(style::THIN),
            ))
            .map_err(drawing)?;
        doc.close();
    }
    // The labels over every marker, each with a white halo where another note's marker crosses.
    doc.open(&[
        ("class", "note-labels"),
        ("paint-order", "stroke"),
        ("stroke", "#ffffff"),
        ("stroke-width", "10"),
    ]);
    for p in placed {
        doc.open(&[("class", "note-label")]);
        let top = GAP + p.row as f64 * row_height();
        pixels
            .draw(&Text::new(
                p.text.clone(),
                (p.left.round() as i32, top.round() as i32),
                label_style.clone(),
            ))
            .map_err(drawing)?;
        doc.close();
    }
    doc.close();
    Ok(())
}
