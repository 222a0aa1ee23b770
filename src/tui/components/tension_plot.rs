//! The history's plot, drawn cell by cell: the tension axis labelled at 0 and the full scale
//! (halves and quarters where they have rows of their own), each label on the row its value
//! is drawn on, the time axis below, and one line per cable. A cell two cables cross goes to
//! the one with the fewest cells of its own so far, so no cable is hidden by another; in
//! braille a cell shows the dots of every cable in it.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};

/// A line of the plot: (elapsed s, N) points, oldest first, within 0..full scale.
pub type Series = [(f64, f64)];

/// One cable's line: its points, colour and, in ASCII, its mark.
pub struct Trace<'a> {
    /// The points.
    pub points: &'a Series,
    /// The cable's colour.
    pub colour: Color,
    /// The character of its cells in ASCII.
    pub mark: char,
}

/// What the plot shows: the lines, the selected cable's band edges (drawn dim where no line
/// is), the time span \[s\] and the value range (tensions: 0 to the full scale \[N\]).
pub struct Plot<'a> {
    /// One line per cable.
    pub traces: Vec<Trace<'a>>,
    /// The band's upper and lower edges, and their colour.
    pub band: (&'a Series, &'a Series, Color),
    /// The first and last times \[s\].
    pub time: (f64, f64),
    /// The value at the bottom (0 for tensions; a displacement's negative full scale).
    pub floor: f64,
    /// The full scale, the value at the top \[N, or mm\].
    pub scale: f64,
    /// Plain ASCII instead of braille.
    pub ascii: bool,
    /// The inspection cursor's time \[s\]: a line down the plot where no cable is drawn.
    pub cursor: Option<f64>,
    /// The times of the rows with a note \[s\]: a mark on the plot's top row each.
    pub notes: &'a [f64],
}

/// The values a plot of `rows` rows labels, with the row each is on (from the bottom): the
/// floor and the full scale always, the middle and then the quarters while each has a row of
/// its own.
pub fn ticks((floor, scale): (f64, f64), rows: usize, per_row: usize) -> Vec<(f64, usize)> {
    let row = |v: f64| value_dot(v, (floor, scale), rows * per_row) / per_row;
    let mut ticks = vec![(floor, row(floor)), (scale, row(scale))];
    let part = |f: f64| floor + f * (scale - floor);
    let free = |ticks: &[(f64, usize)], vs: &[f64]| {
        let rows: Vec<usize> = vs.iter().map(|&v| row(v)).collect();
        let distinct = rows.windows(2).all(|w| w[0] != w[1]);
        distinct && rows.iter().all(|r| ticks.iter().all(|t| t.1 != *r))
    };
    if free(&ticks, &[part(0.5)]) {
        ticks.push((part(0.5), row(part(0.5))));
        let quarters = [part(0.25), part(0.75)];
        if free(&ticks, &quarters) {
            ticks.extend(quarters.iter().map(|&v| (v, row(v))));
        }
    }
    ticks.sort_by(|a, b| a.0.total_cmp(&b.0));
    ticks
}

/// The dot (from the bottom, of `dots`) a value within `floor..scale` is drawn on.
pub fn value_dot(v: f64, (floor, scale): (f64, f64), dots: usize) -> usize {
    let top = dots.saturating_sub(1) as f64;
    (((v - floor) / (scale - floor)).clamp(0.0, 1.0) * top).round() as usize
}

/// The dot column (of `dots`) a time is drawn in; the newest at the right.
fn time_dot(t: f64, (t0, t1): (f64, f64), dots: usize) -> usize {
    let right = dots.saturating_sub(1) as f64;
    if t1 > t0 {
        (((t - t0) / (t1 - t0)).clamp(0.0, 1.0) * right).round() as usize
    } else {
        dots.saturating_sub(1)
    }
}

/// The dots of a line through `points` on a `w` x `h` grid of dots, each (column, row from
/// the bottom).
fn raster(points: &Series, plot: &Plot, w: usize, h: usize) -> Vec<(usize, usize)> {
    let dots: Vec<(i64, i64)> = points
        .iter()
        .filter(|(t, v)| t.is_finite() && v.is_finite())
        .map(|&(t, v)| {
            (
                time_dot(t, plot.time, w) as i64,
                value_dot(v, (plot.floor, plot.scale), h) as i64,
            )
        })
        .collect();
    let mut out: Vec<(usize, usize)> = dots
        .iter()
        .map(|&(x, y)| (x as usize, y as usize))
        .collect();
    for pair in dots.windows(2) {
        let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
        let steps = (x1 - x0).abs().max((y1 - y0).abs());
        for i in 1..steps {
            let f = i as f64 / steps as f64;
            let x = (x0 as f64 + f * (x1 - x0) as f64).round() as usize;
            let y = (y0 as f64 + f * (y1 - y0) as f64).round() as usize;
            out.push((x, y));
        }
    }
    out
}

/// The braille bit of the dot at (`dx`, `dy` from the top) of a cell.
fn braille_bit(dx: usize, dy: usize) -> u8 {
    const BITS: [[u8; 4]; 2] = [[0x01, 0x02, 0x04, 0x40], [0x08, 0x10, 0x20, 0x80]];
    BITS[dx & 1][dy & 3]
}

/// Draws `plot` into `area` (the inside of the history's box).
pub fn draw(buf: &mut Buffer, area: Rect, plot: &Plot) {
    let (per_col, per_row) = if plot.ascii { (1, 1) } else { (2, 4) };
    let rows = usize::from(area.height.saturating_sub(1));
    let ticks = ticks((plot.floor, plot.scale), rows, per_row);
    let labels: Vec<(String, usize)> = ticks.iter().map(|&(v, r)| (format!("{v}"), r)).collect();
    let label_w = labels.iter().map(|(l, _)| l.len()).max().unwrap_or(1) as u16;
    let axis_x = area.x + label_w;
    let plot_x = axis_x + 1;
    let cols = usize::from(area.right().saturating_sub(plot_x));
    if rows < 2 || cols < 4 {
        return;
    }
    let grey = Style::new().fg(Color::DarkGray);
    // The row on screen of a row counted from the bottom.
    let screen_y = |r: usize| area.y + (rows - 1 - r.min(rows - 1)) as u16;
    for r in 0..rows {
        let labelled = labels.iter().find(|(_, lr)| *lr == r);
        let axis = if labelled.is_some() { "┤" } else { "│" };
        buf[(axis_x, screen_y(r))].set_symbol(axis).set_style(grey);
        if let Some((text, _)) = labelled {
            buf.set_string(area.x, screen_y(r), text, grey);
        }
    }
    draw_times(buf, area, plot_x, plot.time, grey);

    // Each cable's cells: the dots it has in each.
    let (w, h) = (cols * per_col, rows * per_row);
    let cell_of = |(x, y): (usize, usize)| (x / per_col, y / per_row);
    let bits_of = |(x, y): (usize, usize)| braille_bit(x % per_col, per_row - 1 - y % per_row);
    let mut cells: std::collections::BTreeMap<(usize, usize), Vec<(usize, u8)>> =
        Default::default();
    for (j, trace) in plot.traces.iter().enumerate() {
        for dot in raster(trace.points, plot, w, h) {
            let entry = cells.entry(cell_of(dot)).or_default();
            match entry.iter_mut().find(|(k, _)| *k == j) {
                Some((_, bits)) => *bits |= bits_of(dot),
                None => entry.push((j, bits_of(dot))),
            }
        }
    }
    let mut band: std::collections::BTreeMap<(usize, usize), u8> = Default::default();
    for edge in [plot.band.0, plot.band.1] {
        for dot in raster(edge, plot, w, h) {
            *band.entry(cell_of(dot)).or_default() |= bits_of(dot);
        }
    }
    let at = |(c, r): (usize, usize)| (plot_x + c as u16, screen_y(r));
    for (&cell, &bits) in band.iter().filter(|(c, _)| !cells.contains_key(c)) {
        let symbol = if plot.ascii {
            ':'
        } else {
            char::from_u32(0x2800 + u32::from(bits)).unwrap_or(':')
        };
        let style = Style::new().fg(plot.band.2).add_modifier(Modifier::DIM);
        buf[at(cell)].set_char(symbol).set_style(style);
    }
    for (cell, owner, bits) in owners(&cells, plot.traces.len()) {
        let trace = &plot.traces[owner];
        let symbol = if plot.ascii {
            trace.mark
        } else {
            char::from_u32(0x2800 + u32::from(bits)).unwrap_or(trace.mark)
        };
        buf[at(cell)]
            .set_char(symbol)
            .set_style(Style::new().fg(trace.colour));
    }
    // The notes on the top row, the cursor down every row, in the cells no cable has.
    let column = |t: f64| time_dot(t, plot.time, w) / per_col;
    let blank = |buf: &Buffer, cell: (usize, usize)| {
        let s = buf[at(cell)].symbol();
        s == " " || s == "\u{2800}"
    };
    let note_mark = if plot.ascii { 'v' } else { '▾' };
    for &t in plot.notes {
        let cell = (column(t), rows - 1);
        if blank(buf, cell) {
            let style = Style::new().fg(Color::Magenta);
            buf[at(cell)].set_char(note_mark).set_style(style);
        }
    }
    if let Some(t) = plot.cursor {
        let c = column(t);
        for r in 0..rows {
            if blank(buf, (c, r)) {
                let style = Style::new().fg(Color::Yellow);
                buf[at((c, r))].set_char('│').set_style(style);
            }
        }
    }
}

/// Who draws each cell, and the dots of every cable in it: a cable alone in a cell has it;
/// a cell several cross goes, column by column, to the one of them with the fewest cells so
/// far (the lower number on a tie).
pub fn owners(
    cells: &std::collections::BTreeMap<(usize, usize), Vec<(usize, u8)>>,
    traces: usize,
) -> Vec<((usize, usize), usize, u8)> {
    let mut owned = vec![0usize; traces];
    for present in cells.values().filter(|p| p.len() == 1) {
        owned[present[0].0] += 1;
    }
    cells
        .iter()
        .map(|(&cell, present)| {
            let bits = present.iter().fold(0u8, |b, (_, p)| b | p);
            let owner = if present.len() == 1 {
                present[0].0
            } else {
                let j = present
                    .iter()
                    .map(|(j, _)| *j)
                    .min_by_key(|j| (owned[*j], *j))
                    .unwrap_or(0);
                owned[j] += 1;
                j
            };
            (cell, owner, bits)
        })
        .collect()
}

/// The time axis on the bottom row: the first time at the left, the middle one, the last
/// with its unit at the right, each where it fits whole, to the decimals the span needs
/// (whole seconds from 10 s).
fn draw_times(buf: &mut Buffer, area: Rect, plot_x: u16, (t0, t1): (f64, f64), style: Style) {
    let span = t1 - t0;
    let decimals = if span >= 10.0 {
        0
    } else if span >= 1.0 {
        1
    } else {
        3
    };
    // Rounded first, so that a time a hair below 0 reads `0`, not `-0`.
    let p = 10f64.powi(decimals as i32);
    let text = |t: f64| format!("{:.decimals$}", (t * p).round() / p + 0.0);
    let y = area.bottom().saturating_sub(1);
    let first = text(t0);
    let last = format!("{} s", text(t1));
    let right = area.right();
    let last_x = right.saturating_sub(last.len() as u16);
    if plot_x + first.len() as u16 + 1 > last_x {
        buf.set_string(last_x, y, &last, style);
        return;
    }
    buf.set_string(plot_x, y, &first, style);
    buf.set_string(last_x, y, &last, style);
    let mid = text((t0 + t1) / 2.0);
    let mid_x = (plot_x + right) / 2 - mid.len() as u16 / 2;
    let apart = mid != first && format!("{mid} s") != last;
    if apart && mid_x > plot_x + first.len() as u16 + 1 && mid_x + mid.len() as u16 + 1 < last_x {
        buf.set_string(mid_x, y, &mid, style);
    }
}
