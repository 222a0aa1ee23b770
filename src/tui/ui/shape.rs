//! The side view: backbone and disks projected on the x-z or y-z plane (Canvas widget), with
//! the base, the tip, a scale in mm and the direction of gravity; braille or plain ASCII.

use super::super::app::App;
use super::super::scale::round_down;
use super::super::view::{Glyphs, Projection};
use super::widgets::title;
use nalgebra::Vector3;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::Line;
use ratatui::widgets::Block;
use ratatui::widgets::canvas::{Canvas, Context, Line as Segment};

/// A point of the view: (horizontal = z, vertical = x or y), mm.
type P2 = (f64, f64);

/// What the view draws, in view coordinates.
struct Scene {
    backbone: Vec<P2>,
    disks: Vec<(P2, P2)>,
    rest: Vec<P2>,
    /// The base plate's ends.
    base: (P2, P2),
    radius_mm: f64,
    /// Gravity in the view plane (unit, or None when it points mostly out of the view) and
    /// the sign of its component toward the viewer.
    gravity: Gravity,
}

enum Gravity {
    None,
    InView(P2),
    TowardViewer,
    AwayFromViewer,
}

impl Projection {
    /// The view coordinates of a base-frame point [m] in mm.
    fn project(self, p: &Vector3<f64>) -> P2 {
        match self {
            Projection::XZ => (p.z * 1e3, p.x * 1e3),
            Projection::YZ => (p.z * 1e3, p.y * 1e3),
        }
    }

    /// The unit vector toward the viewer: horizontal x vertical.
    fn toward_viewer(self) -> Vector3<f64> {
        match self {
            Projection::XZ => Vector3::y(),
            Projection::YZ => -Vector3::x(),
        }
    }

    fn vertical_axis(self) -> &'static str {
        match self {
            Projection::XZ => "x",
            Projection::YZ => "y",
        }
    }
}

fn scene(app: &App) -> (Scene, bool) {
    let rest = &app.estimator().rest().eval.frames;
    let current = app
        .last()
        .and_then(|s| s.estimate.equilibrium.as_ref())
        .map(|eq| &eq.eval.frames);
    let frames = current.unwrap_or(rest);
    let proj = app.projection;
    let robot = app.robot();
    let radius_mm = robot
        .actuating
        .iter()
        .chain(&robot.sensing)
        .map(|c| c.h.norm() * 1e3)
        .fold(1.0, f64::max);
    let toward = proj.toward_viewer();
    let disks = frames
        .p
        .iter()
        .zip(&frames.r)
        .skip(1)
        .filter_map(|(p, r)| {
            let normal = r * Vector3::z();
            let across = normal.cross(&toward);
            let len = across.norm();
            (len > 1e-6).then(|| {
                let half = across * (radius_mm * 1e-3 / len);
                (proj.project(&(p - half)), proj.project(&(p + half)))
            })
        })
        .collect();
    let g = robot.gravity;
    let gravity = if g.norm() < 1e-12 {
        Gravity::None
    } else {
        let (h, v) = proj.project(&g);
        let in_view = (h * h + v * v).sqrt() * 1e-3;
        if in_view >= 0.3 * g.norm() {
            Gravity::InView((h / in_view * 1e-3, v / in_view * 1e-3))
        } else if g.dot(&toward) > 0.0 {
            Gravity::TowardViewer
        } else {
            Gravity::AwayFromViewer
        }
    };
    let base_half = 1.6 * radius_mm;
    let scene = Scene {
        backbone: frames.p.iter().map(|p| proj.project(p)).collect(),
        disks,
        rest: if current.is_some() {
            rest.p.iter().map(|p| proj.project(p)).collect()
        } else {
            Vec::new()
        },
        base: ((0.0, -base_half), (0.0, base_half)),
        radius_mm,
        gravity,
    };
    (scene, current.is_some())
}

/// Cells kept free around the drawing: left (the base's label), right (gravity), bottom
/// (the scale bar), top (the axis label).
const MARGIN: (f64, f64, f64, f64) = (6.0, 9.0, 2.0, 1.0);

/// The view's scale: canvas bounds that hold every point inside the margins, at one scale in
/// both directions (a cell is about twice as tall as it is wide).
struct View {
    x: [f64; 2],
    y: [f64; 2],
    /// mm per column (a row is two).
    per_col: f64,
    cols: f64,
    rows: f64,
}

impl View {
    fn fit(scene: &Scene, cols: u16, rows: u16) -> View {
        let pts = scene
            .backbone
            .iter()
            .chain(&scene.rest)
            .chain(scene.disks.iter().flat_map(|(a, b)| [a, b]))
            .chain([&scene.base.0, &scene.base.1]);
        let (mut h0, mut h1, mut v0, mut v1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(h, v) in pts.filter(|(h, v)| h.is_finite() && v.is_finite()) {
            h0 = h0.min(h);
            h1 = h1.max(h);
            v0 = v0.min(v);
            v1 = v1.max(v);
        }
        if h0 > h1 {
            (h0, h1, v0, v1) = (-1.0, 1.0, -1.0, 1.0);
        }
        let (cols, rows) = (f64::from(cols.max(1)), f64::from(rows.max(1)));
        let (ml, mr, mb, mt) = MARGIN;
        let free_cols = (cols - ml - mr).max(1.0);
        let free_rows = (rows - mb - mt).max(1.0);
        let per_col = ((h1 - h0) / free_cols)
            .max((v1 - v0) / (2.0 * free_rows))
            .max(1e-3);
        let extra_cols = free_cols - (h1 - h0) / per_col;
        let extra_rows = free_rows - (v1 - v0) / (2.0 * per_col);
        let left = h0 - (ml + extra_cols / 2.0) * per_col;
        let bottom = v0 - (mb + extra_rows / 2.0) * 2.0 * per_col;
        View {
            x: [left, left + cols * per_col],
            y: [bottom, bottom + rows * 2.0 * per_col],
            per_col,
            cols,
            rows,
        }
    }

    /// The canvas point in the middle of cell (`col` from the left, `row` from the bottom).
    fn cell(&self, col: f64, row: f64) -> P2 {
        (
            self.x[0] + (col + 0.5) * self.per_col,
            self.y[0] + (row + 0.5) * 2.0 * self.per_col,
        )
    }

    /// Where to print a label so that it starts in cell (`col`, `row` from the bottom): the
    /// canvas places labels on a grid of `cols - 1` by `rows - 1` steps, and drops those
    /// outside its bounds.
    fn label(&self, col: f64, row: f64) -> P2 {
        let step_x = (self.x[1] - self.x[0]) / (self.cols - 1.0).max(1.0);
        let step_y = (self.y[1] - self.y[0]) / (self.rows - 1.0).max(1.0);
        let col = col.clamp(0.0, self.cols - 1.0);
        let from_top = (self.rows - 1.0 - row).clamp(0.0, self.rows - 1.0);
        (
            (self.x[0] + (col + 0.5) * step_x).min(self.x[1]),
            (self.y[1] - (from_top + 0.5) * step_y).max(self.y[0]),
        )
    }

    /// The cell holding a canvas point.
    fn cell_of(&self, p: P2) -> (f64, f64) {
        (
            ((p.0 - self.x[0]) / self.per_col).floor(),
            ((p.1 - self.y[0]) / (2.0 * self.per_col)).floor(),
        )
    }
}

pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    let (scene, estimated) = scene(app);
    let glyphs_label = match app.glyphs {
        Glyphs::Braille => "braille",
        Glyphs::Ascii => "ASCII",
    };
    let mut block = Block::bordered().title(title(&format!(
        "Side view {} (v) · {glyphs_label} (b)",
        app.projection.label()
    )));
    block = match app.last().map(|s| &s.estimate).filter(|_| estimated) {
        Some(e) => block.title_bottom(Line::from(format!(
            " tip x {:.1} y {:.1} z {:.1} mm ",
            e.tip_mm[0], e.tip_mm[1], e.tip_mm[2]
        ))),
        None => block.title_bottom(Line::from(" rest shape: no estimate yet ").fg(Color::DarkGray)),
    };
    let inner = block.inner(area);
    let view = View::fit(&scene, inner.width, inner.height);
    let ascii = app.glyphs == Glyphs::Ascii;
    let axis = app.projection.vertical_axis();
    let canvas = Canvas::default()
        .block(block)
        .marker(if ascii {
            Marker::Custom('.')
        } else {
            Marker::Braille
        })
        .x_bounds(view.x)
        .y_bounds(view.y)
        .paint(|ctx| paint(ctx, &scene, ascii, axis, &view));
    frame.render_widget(canvas, area);
}

fn paint(ctx: &mut Context, s: &Scene, ascii: bool, axis: &str, view: &View) {
    let pick = |ctx: &mut Context, c: char| {
        if ascii {
            ctx.marker(Marker::Custom(c));
        }
    };
    let line = |ctx: &mut Context, a: P2, b: P2, color: Color| {
        ctx.draw(&Segment::new(a.0, a.1, b.0, b.1, color));
    };

    if !ascii {
        for pair in s.rest.windows(2) {
            line(ctx, pair[0], pair[1], Color::DarkGray);
        }
    }
    // The base plate and the wall behind it.
    pick(ctx, '/');
    let (b0, b1) = s.base;
    let steps = 5;
    let hatch = 0.5 * s.radius_mm;
    for k in 0..=steps {
        let v = b0.1 + (b1.1 - b0.1) * f64::from(k) / f64::from(steps);
        line(ctx, (0.0, v), (-hatch, v - hatch), Color::Gray);
    }
    pick(ctx, '#');
    line(ctx, b0, b1, Color::White);
    // The backbone, then the disks on top.
    pick(ctx, '.');
    for pair in s.backbone.windows(2) {
        line(ctx, pair[0], pair[1], Color::White);
    }
    pick(ctx, 'o');
    for (k, &(a, b)) in s.disks.iter().enumerate() {
        let color = if k + 1 == s.disks.len() {
            Color::Yellow
        } else {
            Color::Cyan
        };
        line(ctx, a, b, color);
    }

    // The scale bar along the bottom row, its length after it.
    let len = scale_length(view.cols * view.per_col);
    let start = view.cell(1.0, 0.0);
    pick(ctx, '=');
    line(ctx, start, (start.0 + len, start.1), Color::White);
    let after = 1.0 + (len / view.per_col).ceil() + 2.0;
    let (x, y) = view.label(after, 0.0);
    ctx.print(x, y, format!("{len} mm"));

    // Gravity in the right margin, near the top.
    let (cols, rows) = (view.cols, view.rows);
    match s.gravity {
        Gravity::InView((dh, dv)) => {
            let half = 2.0 * view.per_col;
            let centre = view.cell(cols - 4.0, (rows - 4.0).max(1.0));
            let tail = (centre.0 - dh * half, centre.1 - dv * half);
            let head = (centre.0 + dh * half, centre.1 + dv * half);
            pick(ctx, '|');
            line(ctx, tail, head, Color::LightRed);
            let mark = arrow(dh, dv, ascii);
            let (c, r) = view.cell_of(head);
            let (x, y) = view.label(c, r);
            ctx.print(x, y, mark.red().bold());
            let (x, y) = view.label(cols - 7.0, (rows - 4.0).max(1.0));
            ctx.print(x, y, "g".red().bold());
        }
        Gravity::TowardViewer | Gravity::AwayFromViewer => {
            let text = match (&s.gravity, ascii) {
                (Gravity::TowardViewer, true) => "g: toward you",
                (Gravity::TowardViewer, false) => "g ⊙ toward you",
                (_, true) => "g: away from you",
                (_, false) => "g ⊗ away from you",
            };
            let (x, y) = view.label(cols - 1.0 - text.chars().count() as f64, rows - 1.0);
            ctx.print(x, y, text.red());
        }
        Gravity::None => {}
    }

    // Labels: base, tip, axes.
    let (base_col, base_row) = view.cell_of(((b0.0 + b1.0) / 2.0, (b0.1 + b1.1) / 2.0));
    let (x, y) = view.label((base_col - 6.0).max(0.0), base_row);
    ctx.print(x, y, "base".gray());
    if let Some(&tip) = s.backbone.last().filter(|_| s.backbone.len() > 1) {
        let (c, r) = view.cell_of(tip);
        let (x, y) = view.label(c + 2.0, r);
        ctx.print(x, y, "tip".yellow());
    }
    let (right_arrow, up_arrow) = if ascii { ("->", "^") } else { ("→", "↑") };
    let (x, y) = view.label(cols - 4.0, 0.0);
    ctx.print(x, y, format!("z{right_arrow}").dark_gray());
    let (x, y) = view.label(0.0, rows - 1.0);
    ctx.print(x, y, format!("{axis}{up_arrow}").dark_gray());
}

/// A round length for the scale bar: at most a quarter of the view's width.
fn scale_length(width_mm: f64) -> f64 {
    round_down(width_mm / 4.0)
}

/// The arrow character closest to the direction (`dh`, `dv`).
fn arrow(dh: f64, dv: f64, ascii: bool) -> &'static str {
    let [down, up, left, right] = if ascii {
        ["v", "^", "<", ">"]
    } else {
        ["↓", "↑", "←", "→"]
    };
    match (dv.abs() >= dh.abs(), dv < 0.0, dh < 0.0) {
        (true, true, _) => down,
        (true, false, _) => up,
        (false, _, true) => left,
        (false, _, false) => right,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrows_point_the_way() {
        assert_eq!(arrow(0.0, -1.0, false), "↓");
        assert_eq!(arrow(0.2, 0.9, true), "^");
        assert_eq!(arrow(-1.0, 0.1, true), "<");
        assert_eq!(arrow(1.0, -0.5, false), "→");
    }

    #[test]
    fn scale_bars_are_round() {
        assert_eq!(scale_length(400.0), 100.0);
        assert_eq!(scale_length(300.0), 50.0);
        assert_eq!(scale_length(90.0), 20.0);
        assert_eq!(scale_length(3.0), 0.5);
    }
}
