//! The side view: backbone and disks projected on a plane (Canvas widget). By default the
//! plane of the tip's bend (through the base axis and the tip), else x-z, y-z or the top view
//! (`v`). The backbone is a heavy line, each disk a tick in its own cells, segment ends and
//! the tip marked, the rest shape thin, with a legend, a scale in mm, the direction of gravity
//! and where cable 1 is; legible in braille and in plain ASCII, with or without colour.

use super::super::app::App;
use super::super::app::commands::Command;
use super::super::keys::{KeyRow, char};
use super::super::layout::SIDE_BY_SIDE_WIDTH;
use super::super::scale::round_down;
use super::super::view::{Glyphs, Projection};
use super::cables::results_dimmed;
use super::widgets::title;
use crate::model::kinematics::Frames;
use nalgebra::Vector3;
use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::Line;
use ratatui::widgets::Block;
use ratatui::widgets::canvas::{Canvas, Circle, Context, Line as Segment};

/// `v`: the plane of the side view (among the command keys).
pub const VIEW_KEY: KeyRow<Command> =
    KeyRow::new("v", "view auto/x-z/y-z/top", &[(char('v'), Command::View)]);

/// `b`: braille or plain ASCII for the drawings (among the command keys).
pub const GLYPHS_KEY: KeyRow<Command> =
    KeyRow::new("b", "braille/ASCII", &[(char('b'), Command::Glyphs)]);

/// A point of the view: (horizontal, vertical), mm.
type P2 = (f64, f64);

/// The plane drawn: unit vectors of the base frame along the view's horizontal and vertical,
/// and toward the viewer (horizontal x vertical).
pub struct Plane {
    h: Vector3<f64>,
    v: Vector3<f64>,
    /// Toward the viewer: horizontal x vertical.
    pub toward: Vector3<f64>,
    /// The title's name of the view: `bend plane 12 deg`, `x-z`, `top (x-y)`.
    pub name: String,
    h_axis: &'static str,
    v_axis: &'static str,
    /// The base axis drawn upward (a side view in a tall pane) instead of to the right.
    upright: bool,
}

impl Plane {
    /// The plane `projection` picks for a robot whose tip is at `tip` \[m\] under `gravity`.
    /// The auto plane's axis across the base axis is turned half a turn where gravity's arrow
    /// would point up along it, so gravity is drawn down (or to the left, upright), never up:
    /// a tip bent toward gravity is drawn below the base axis.
    pub fn new(projection: Projection, tip: &Vector3<f64>, gravity: &Vector3<f64>) -> Plane {
        let side = |v: Vector3<f64>, name: String, v_axis| Plane {
            h: Vector3::z(),
            toward: Vector3::z().cross(&v),
            v,
            name,
            h_axis: "z",
            v_axis,
            upright: false,
        };
        match projection {
            Projection::Auto if tip.x.hypot(tip.y) < STRAIGHT_M => {
                side(Vector3::x(), "straight: x-z".into(), "x")
            }
            Projection::Auto => {
                let mut deg = bend_plane_deg(tip).round() + 0.0;
                let (s, c) = deg.to_radians().sin_cos();
                let across = c * gravity.x + s * gravity.y;
                let in_view = across.hypot(gravity.z);
                let drawn = gravity.norm() > 0.0 && in_view >= GRAVITY_IN_VIEW * gravity.norm();
                if drawn && across >= gravity.z.abs() {
                    deg = if deg > 0.0 { deg - 180.0 } else { deg + 180.0 };
                }
                let (s, c) = deg.to_radians().sin_cos();
                side(
                    Vector3::new(c, s, 0.0),
                    format!("bend plane {deg:.0} deg"),
                    "bend",
                )
            }
            Projection::XZ => side(Vector3::x(), "x-z".into(), "x"),
            Projection::YZ => side(Vector3::y(), "y-z".into(), "y"),
            Projection::Top => Plane {
                h: Vector3::x(),
                v: Vector3::y(),
                toward: Vector3::z(),
                name: "top (x-y)".into(),
                h_axis: "x",
                v_axis: "y",
                upright: false,
            },
        }
    }

    /// The same side view with the base axis upward (the top view as it is).
    fn upright(self) -> Plane {
        if self.is_top() {
            return self;
        }
        let (h, v) = (self.v, self.h);
        Plane {
            toward: h.cross(&v),
            h,
            v,
            h_axis: self.v_axis,
            v_axis: self.h_axis,
            upright: true,
            name: self.name,
        }
    }

    /// The view coordinates of a base-frame point \[m\] in mm, to the nearest nanometre.
    pub fn project(&self, p: &Vector3<f64>) -> P2 {
        (to_nm(p.dot(&self.h) * 1e3), to_nm(p.dot(&self.v) * 1e3))
    }

    fn is_top(&self) -> bool {
        self.toward.z.abs() > 0.5
    }
}

/// A length [mm] to the nearest nanometre. A robot bent in the x-z plane has a y (and a tip
/// sd along y) of rounding noise, 1e-17 mm either side of zero, which must not decide the dot
/// row the top view draws it in.
fn to_nm(mm: f64) -> f64 {
    (mm * 1e6).round() / 1e6 + 0.0
}

/// Gravity is drawn as an arrow when this share of it lies in the view's plane (else it is
/// said to point toward or away from the viewer).
const GRAVITY_IN_VIEW: f64 = 0.3;

/// A tip closer to the base axis than this [m] has no bend plane to speak of.
const STRAIGHT_M: f64 = 2e-3;

/// The angle of the plane through the base axis and `tip` about the base axis, from x toward
/// y \[deg\] (0 for a tip on the axis).
pub fn bend_plane_deg(tip: &Vector3<f64>) -> f64 {
    if tip.x.hypot(tip.y) < 1e-4 {
        0.0
    } else {
        tip.y.atan2(tip.x).to_degrees()
    }
}

/// What the view draws, in view coordinates.
struct Scene {
    plane: Plane,
    backbone: Vec<P2>,
    /// Each disk: its centre and its half-width across the view (None: seen face on).
    disks: Vec<(P2, Option<P2>)>,
    /// The disks (1-based) where a segment ends, the tip's last.
    segment_ends: Vec<usize>,
    rest: Vec<P2>,
    /// No estimate has a shape: the backbone is the rest shape, drawn thin as the legend
    /// says the rest shape is.
    resting: bool,
    /// The base plate's ends (a side view) or its radius (the top view) [mm].
    base_half_mm: f64,
    radius_mm: f64,
    gravity: Gravity,
    /// Where cable 1 is, in words.
    cable_1: Option<String>,
    /// The tip's 1-sigma along the view's horizontal and vertical [mm] (axes taken as
    /// independent), when the estimate on screen has one.
    tip_sd: Option<P2>,
    /// Where the tip tracker saw the tip (its reading taken back to the base frame), when
    /// the profile has a tracker and the estimate on screen was fitted to it.
    tracked: Option<P2>,
}

enum Gravity {
    None,
    InView(P2),
    TowardViewer,
    AwayFromViewer,
}

fn scene(app: &App, projection: Projection, upright: bool) -> (Scene, bool) {
    let rest = &app.estimator().rest().eval.frames;
    let current = app.last().and_then(|s| s.shape()).map(|eq| &eq.eval.frames);
    let frames: &Frames = current.unwrap_or(rest);
    let robot = app.robot();
    let tip = frames.p.last().copied().unwrap_or_else(Vector3::zeros);
    let plane = Plane::new(projection, &tip, &robot.gravity);
    let plane = if upright { plane.upright() } else { plane };
    let radius_mm = robot
        .actuating
        .iter()
        .chain(&robot.sensing)
        .map(|c| c.h.norm() * 1e3)
        .fold(1.0, f64::max);
    let disks = frames
        .p
        .iter()
        .zip(&frames.r)
        .skip(1)
        .map(|(p, r)| {
            let across = (r * Vector3::z()).cross(&plane.toward);
            let len = across.norm();
            let centre = plane.project(p);
            let half = (len > 0.3).then(|| {
                let (h, v) = plane.project(&(across * (radius_mm * 1e-3 / len)));
                (h, v)
            });
            (centre, half)
        })
        .collect();
    let mut segment_ends: Vec<usize> = robot
        .segments
        .iter()
        .filter_map(|s| s.first().map(|&j| robot.actuating[j].tau))
        .collect();
    segment_ends.sort_unstable();
    segment_ends.dedup();
    let g = robot.gravity;
    let gravity = if g.norm() < 1e-12 {
        Gravity::None
    } else {
        let (h, v) = plane.project(&g);
        let in_view = (h * h + v * v).sqrt() * 1e-3;
        if in_view >= GRAVITY_IN_VIEW * g.norm() {
            Gravity::InView((h / in_view * 1e-3, v / in_view * 1e-3))
        } else if g.dot(&plane.toward) > 0.0 {
            Gravity::TowardViewer
        } else {
            Gravity::AwayFromViewer
        }
    };
    let cable_1 = robot.actuating.first().map(|c| {
        let deg = c.h.y.atan2(c.h.x).to_degrees();
        let u = c.h / c.h.norm().max(1e-12);
        let place = side_words(u.dot(&plane.h), u.dot(&plane.v), u.dot(&plane.toward));
        format!("cable 1 ({deg:.0} deg) {place}")
    });
    let tip_sd = app
        .last()
        .map(|s| s.estimate.tip_sd_mm)
        .filter(|sd| current.is_some() && sd.iter().all(|v| v.is_finite()))
        .map(|sd| {
            let along =
                |u: &Vector3<f64>| (0..3).map(|k| (u[k] * sd[k]).powi(2)).sum::<f64>().sqrt();
            (to_nm(along(&plane.h)), to_nm(along(&plane.v)))
        });
    // The tracker reads `R p + t` in its frame: the base frame's point is `R^T (m - t)`.
    let tracked = robot
        .tracker
        .as_ref()
        .zip(app.last().filter(|_| current.is_some()))
        .and_then(|(t, shown)| {
            let m = &shown.estimate.measured_mm;
            let k = m.len().checked_sub(3)?;
            let read = Vector3::new(m[k], m[k + 1], m[k + 2]);
            let base_mm = t.rotation.transpose() * (read - t.translation_mm);
            base_mm
                .iter()
                .all(|v| v.is_finite())
                .then(|| plane.project(&(base_mm * 1e-3)))
        });
    let scene = Scene {
        tip_sd,
        tracked,
        backbone: frames.p.iter().map(|p| plane.project(p)).collect(),
        disks,
        segment_ends,
        rest: if current.is_some() {
            rest.p.iter().map(|p| plane.project(p)).collect()
        } else {
            Vec::new()
        },
        resting: current.is_none(),
        base_half_mm: 1.6 * radius_mm,
        radius_mm,
        gravity,
        cable_1,
        plane,
    };
    (scene, current.is_some())
}

/// Where a unit direction with components `h` (right), `v` (up) and `n` (toward the viewer)
/// points, in words: `up`, `down-left`, `toward you`, `up, away from you`.
pub fn side_words(h: f64, v: f64, n: f64) -> String {
    const SOME: f64 = 0.38;
    let vertical = [(v > SOME, "up"), (v < -SOME, "down")];
    let horizontal = [(h > SOME, "right"), (h < -SOME, "left")];
    let in_view: Vec<&str> = vertical
        .iter()
        .chain(&horizontal)
        .filter(|(on, _)| *on)
        .map(|(_, w)| *w)
        .collect();
    let depth = if n > SOME {
        Some("toward you")
    } else if n < -SOME {
        Some("away from you")
    } else {
        None
    };
    let mut words = in_view.join("-");
    if let Some(d) = depth {
        if !words.is_empty() {
            words.push_str(", ");
        }
        words.push_str(d);
    }
    words
}

/// Cells kept free around the drawing: left (the base's label), right (the gravity arrow,
/// when gravity is in the view's plane), bottom (the scale bar), top (the axis label, the
/// legend and where cable 1 is).
const MARGIN: (f64, f64, f64, f64) = (6.0, 9.0, 2.0, 2.0);
const MARGIN_RIGHT_NO_ARROW: f64 = 2.0;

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
        let b = scene.base_half_mm;
        let base = if scene.plane.is_top() {
            [(-b, -b), (b, b)]
        } else if scene.plane.upright {
            [(-b, 0.0), (b, 0.0)]
        } else {
            [(0.0, -b), (0.0, b)]
        };
        let disk_ends = scene.disks.iter().flat_map(|&(c, half)| {
            let (dh, dv) = half.unwrap_or((0.0, 0.0));
            [(c.0 - dh, c.1 - dv), (c.0 + dh, c.1 + dv)]
        });
        let pts: Vec<P2> = scene
            .backbone
            .iter()
            .chain(&scene.rest)
            .copied()
            .chain(disk_ends)
            .chain(base)
            .collect();
        let (mut h0, mut h1, mut v0, mut v1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(h, v) in pts.iter().filter(|(h, v)| h.is_finite() && v.is_finite()) {
            h0 = h0.min(h);
            h1 = h1.max(h);
            v0 = v0.min(v);
            v1 = v1.max(v);
        }
        if h0 > h1 {
            (h0, h1, v0, v1) = (-1.0, 1.0, -1.0, 1.0);
        }
        let (cols, rows) = (f64::from(cols.max(1)), f64::from(rows.max(1)));
        let (ml, mut mr, mb, mt) = MARGIN;
        if !matches!(scene.gravity, Gravity::InView(_)) {
            mr = MARGIN_RIGHT_NO_ARROW;
        }
        let free_cols = (cols - ml - mr).max(1.0);
        // Half a row more at the top: a point on the free part's top edge, or a heavy stroke's
        // outer dot, would be drawn in the row of `cable 1 ...` and touch its words.
        let free_rows = (rows - mb - mt - 0.5).max(1.0);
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

    /// The cell holding a canvas point: (column from the left, row from the bottom).
    fn cell_of(&self, p: P2) -> (f64, f64) {
        (
            ((p.0 - self.x[0]) / self.per_col).floor(),
            ((p.1 - self.y[0]) / (2.0 * self.per_col)).floor(),
        )
    }
}

/// The characters of a style of drawing.
pub struct Ink {
    /// ASCII characters only (`b`), not Unicode.
    pub ascii: bool,
}

impl Ink {
    /// The tick drawn for a disk whose half-width across the backbone is `half` (view
    /// coordinates), `o` when it has none.
    pub fn disk(&self, half: Option<P2>) -> char {
        let Some((dh, dv)) = half else {
            return 'o';
        };
        // The disk's direction across the view, folded to 0..180 deg.
        let deg = dv.atan2(dh).to_degrees().rem_euclid(180.0);
        let k = ((deg + 22.5) / 45.0).floor() as usize % 4;
        let set = if self.ascii {
            ['-', '/', '|', '\\']
        } else {
            ['─', '╱', '│', '╲']
        };
        set[k]
    }

    fn segment_end(&self) -> char {
        if self.ascii { '+' } else { '┼' }
    }

    fn tip(&self) -> char {
        if self.ascii { '@' } else { '●' }
    }

    /// The tip tracker's point.
    fn tracked(&self) -> char {
        if self.ascii { 'x' } else { '×' }
    }

    /// The legend: the shape now (left out while only the rest shape is drawn), the rest
    /// shape, a disk, a segment's end and the tracked tip when there are some.
    fn legend(&self, now: bool, segments: bool, tracked: bool) -> String {
        let (shape, rest, disk) = if self.ascii {
            ("#", ".", "|")
        } else {
            ("⣿", "⠒", "│")
        };
        let end = if segments {
            format!(" {} seg end", self.segment_end())
        } else {
            String::new()
        };
        let tracked = if tracked {
            format!(" {} tracked", self.tracked())
        } else {
            String::new()
        };
        let now = if now {
            format!("{shape} now ")
        } else {
            String::new()
        };
        format!("{now}{rest} rest {disk} disk{end}{tracked}")
    }
}

/// The side view, in the projection `v` chose.
pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    // From 140 columns the top view is beside it: the side view never repeats it.
    let projection = if frame.area().width >= SIDE_BY_SIDE_WIDTH {
        app.projection.beside_top()
    } else {
        app.projection
    };
    draw_in(frame, area, app, projection, false);
}

/// The top (x-y) view beside the side view: always looking down the base axis.
pub fn draw_top(frame: &mut Frame, area: Rect, app: &App) {
    draw_in(frame, area, app, Projection::Top, true);
}

fn draw_in(frame: &mut Frame, area: Rect, app: &App, projection: Projection, beside: bool) {
    let room = Block::bordered().inner(area);
    let (scene, estimated) = scene(app, projection, upright(room.width, room.height));
    let glyphs_label = match app.glyphs {
        Glyphs::Braille => "braille",
        Glyphs::Ascii => "ASCII",
    };
    let room = usize::from(area.width).saturating_sub(4);
    let headings = if beside {
        [
            "Top view x-y, looking down the base axis".to_string(),
            "Top view x-y".to_string(),
        ]
        .to_vec()
    } else {
        [
            format!("Side view {} (v) · {glyphs_label} (b)", scene.plane.name),
            format!("Side view {} (v)", scene.plane.name),
            format!("{} (v)", scene.plane.name),
        ]
        .to_vec()
    };
    let heading = headings
        .iter()
        .find(|h| h.chars().count() <= room)
        .or(headings.last())
        .cloned()
        .unwrap_or_default();
    let mut block = Block::bordered().title(title(&heading));
    if app.inputs_changed() && room >= heading.chars().count() + 18 {
        block = block.title(Line::from(" fields changed ").fg(Color::Yellow));
    }
    block = match app.last().filter(|_| estimated) {
        Some(shown) => {
            let tip_mm = shown.tip_mm();
            let one = |x: f64| format!("{:.1}", (x * 10.0).round() / 10.0 + 0.0);
            let tip = format!(
                " tip x {} y {} z {} mm ",
                one(tip_mm[0]),
                one(tip_mm[1]),
                one(tip_mm[2])
            );
            let bend = total_bend_deg(app)
                .map(|b| format!("· bend {b:.0} deg "))
                .unwrap_or_default();
            let text = if beside {
                top_title(tip_mm, room)
            } else if tip.chars().count() + bend.chars().count() <= room {
                tip + &bend
            } else {
                tip
            };
            block.title_bottom(Line::from(text))
        }
        None => {
            let text = match app.last() {
                Some(_) => " rest shape: the last estimate failed ",
                None => " rest shape: no estimate yet ",
            };
            block.title_bottom(Line::from(text).fg(Color::DarkGray))
        }
    };
    let inner = block.inner(area);
    let view = View::fit(&scene, inner.width, inner.height);
    let ink = Ink {
        ascii: app.glyphs == Glyphs::Ascii,
    };
    let canvas = Canvas::default()
        .block(block)
        .marker(if ink.ascii {
            Marker::Custom('.')
        } else {
            Marker::Braille
        })
        .x_bounds(view.x)
        .y_bounds(view.y)
        .paint(|ctx| paint(ctx, &scene, ink.ascii, &view, results_dimmed(app)));
    frame.render_widget(canvas, area);
    if inner.width > 0 && inner.height > 0 {
        mark(frame.buffer_mut(), inner, &scene, &view, &ink);
    }
}

/// Whether a side view in `cols` x `rows` cells draws the base axis upward rather than across:
/// along the longer side of the part the margins leave free (a row is two columns tall), where
/// the robot at rest, straight along its axis, is drawn the larger. It depends on the pane
/// alone, never on the reading, so the view keeps its orientation while the robot moves and
/// from one state of the app to the next.
fn upright(cols: u16, rows: u16) -> bool {
    let (ml, mr, mb, mt) = MARGIN;
    let free_cols = f64::from(cols) - ml - mr;
    let free_rows = f64::from(rows) - mb - mt;
    2.0 * free_rows > free_cols
}

/// The top view's bottom line: how far the tip is off the base axis and toward which angle,
/// ` tip 114.0 mm off the axis at -1 deg ` (the angle left out when `room` is short).
pub fn top_title(tip_mm: [f64; 3], room: usize) -> String {
    let off = (tip_mm[0].hypot(tip_mm[1]) * 10.0).round() / 10.0 + 0.0;
    let deg = bend_plane_deg(&Vector3::new(tip_mm[0], tip_mm[1], tip_mm[2])).round() + 0.0;
    let long = format!(" tip {off:.1} mm off the axis at {deg:.0} deg ");
    if long.chars().count() <= room {
        long
    } else {
        format!(" tip {off:.1} mm off the axis ")
    }
}

/// The angle between the base axis and the tip disk's axis [deg].
fn total_bend_deg(app: &App) -> Option<f64> {
    let eq = app.last()?.shape()?;
    let r = eq.eval.frames.r.last()?;
    let axis = r * Vector3::z();
    Some(axis.z.clamp(-1.0, 1.0).acos().to_degrees())
}

/// The lines: the rest shape thin, the base, the backbone heavy, the scale bar, gravity.
fn paint(ctx: &mut Context, s: &Scene, ascii: bool, view: &View, stale: bool) {
    let pick = |ctx: &mut Context, c: char| {
        if ascii {
            ctx.marker(Marker::Custom(c));
        }
    };
    let line = |ctx: &mut Context, a: P2, b: P2, color: Color| {
        ctx.draw(&Segment::new(a.0, a.1, b.0, b.1, color));
    };

    pick(ctx, '.');
    for pair in s.rest.windows(2) {
        line(ctx, pair[0], pair[1], Color::DarkGray);
    }
    ctx.layer();
    // The base plate and the wall behind it (a side view), or the base disc (the top view).
    let b = s.base_half_mm;
    if s.plane.is_top() {
        pick(ctx, '*');
        ctx.draw(&Circle {
            x: 0.0,
            y: 0.0,
            radius: b,
            color: Color::Gray,
        });
    } else {
        // Along the base plate, in view coordinates (horizontal when upright).
        let along = |u: f64, behind: f64| -> P2 {
            if s.plane.upright {
                (u - behind, -behind)
            } else {
                (-behind, u - behind)
            }
        };
        pick(ctx, '/');
        let steps = 5;
        let hatch = 0.5 * s.radius_mm;
        for k in 0..=steps {
            let u = -b + 2.0 * b * f64::from(k) / f64::from(steps);
            line(ctx, along(u, 0.0), along(u, hatch), Color::Gray);
        }
        pick(ctx, if s.plane.upright { '-' } else { '|' });
        line(ctx, along(-b, 0.0), along(b, 0.0), Color::White);
    }
    ctx.layer();
    // The backbone: in braille, five strokes a dot apart make it three dots thick; the rest
    // shape alone (no estimate yet) thin, as the legend has it.
    pick(ctx, if s.resting { '.' } else { '#' });
    let dot = view.per_col / 2.0;
    let offsets: &[P2] = if ascii || s.resting {
        &[(0.0, 0.0)]
    } else {
        &[(0.0, 0.0), (dot, 0.0), (-dot, 0.0), (0.0, dot), (0.0, -dot)]
    };
    // Dimmed, like the tables, once the fields no longer hold the estimate's values.
    let shape_color = if stale || s.resting {
        Color::DarkGray
    } else {
        Color::White
    };
    for &(dh, dv) in offsets {
        for pair in s.backbone.windows(2) {
            let a = (pair[0].0 + dh, pair[0].1 + dv);
            let b = (pair[1].0 + dh, pair[1].1 + dv);
            line(ctx, a, b, shape_color);
        }
    }
    ctx.layer();
    // The tip's 1-sigma: a cross through the tip, to scale.
    if let (Some((sh, sv)), Some(&tip)) = (s.tip_sd, s.backbone.last()) {
        pick(ctx, '+');
        line(ctx, (tip.0 - sh, tip.1), (tip.0 + sh, tip.1), Color::Yellow);
        line(ctx, (tip.0, tip.1 - sv), (tip.0, tip.1 + sv), Color::Yellow);
        ctx.layer();
    }

    // The scale bar along the bottom row.
    let len = scale_length(view.cols * view.per_col);
    let start = view.cell(1.0, 0.0);
    pick(ctx, '=');
    line(ctx, start, (start.0 + len, start.1), Color::White);

    // Gravity in the right margin, near the top.
    if let Gravity::InView((dh, dv)) = s.gravity {
        let half = 2.0 * view.per_col;
        let centre = view.cell(view.cols - 4.0, (view.rows - 5.0).max(1.0));
        pick(ctx, if dh.abs() > dv.abs() { '-' } else { '|' });
        line(
            ctx,
            (centre.0 - dh * half, centre.1 - dv * half),
            (centre.0 + dh * half, centre.1 + dv * half),
            Color::LightRed,
        );
    }
}

/// The marks and labels, written over the drawn lines cell by cell: disk ticks, segment ends,
/// the tip, then the labels in cells the drawing leaves free.
fn mark(buf: &mut Buffer, inner: Rect, s: &Scene, view: &View, ink: &Ink) {
    let cols = i32::from(inner.width);
    let rows = i32::from(inner.height);
    // A cell (column from the left, row from the bottom) on the screen, if inside.
    let at = |(c, r): (f64, f64)| -> Option<(u16, u16)> {
        let (c, r) = (c as i32, r as i32);
        ((0..cols).contains(&c) && (0..rows).contains(&r))
            .then(|| (inner.x + c as u16, inner.y + inner.height - 1 - r as u16))
    };
    let put = |buf: &mut Buffer, cell: Option<(u16, u16)>, ch: char, style: Style| {
        if let Some((x, y)) = cell {
            buf[(x, y)].set_char(ch).set_style(style);
        }
    };

    // Disks: a tick along each disk, in every cell it crosses beside the backbone.
    let mut backbone = std::collections::HashSet::new();
    for pair in s.backbone.windows(2) {
        for i in 0..=16 {
            let f = f64::from(i) / 16.0;
            let p = (
                pair[0].0 + f * (pair[1].0 - pair[0].0),
                pair[0].1 + f * (pair[1].1 - pair[0].1),
            );
            let (c, r) = view.cell_of(p);
            backbone.insert((c as i32, r as i32));
        }
    }
    let n = s.disks.len();
    for (k, &(centre, half)) in s.disks.iter().enumerate() {
        let disk = k + 1;
        let is_end = s.segment_ends.contains(&disk);
        let centre_mark = if disk == n {
            Some(ink.tip())
        } else if is_end {
            Some(ink.segment_end())
        } else {
            None
        };
        let tick = ink.disk(half);
        if let Some((dh, dv)) = half {
            let steps = 8;
            for i in -steps..=steps {
                let f = f64::from(i) / f64::from(steps);
                let (c, r) = view.cell_of((centre.0 + f * dh, centre.1 + f * dv));
                if !backbone.contains(&(c as i32, r as i32)) {
                    put(buf, at((c, r)), tick, Style::new().fg(Color::Cyan));
                }
            }
        }
        if let Some(ch) = centre_mark {
            let style = Style::new().fg(Color::Yellow).bold();
            put(buf, at(view.cell_of(centre)), ch, style);
        }
    }

    let free = |buf: &Buffer, c: i32, r: i32, len: i32| -> bool {
        (c - 1..=c + len).all(|cc| match at((f64::from(cc), f64::from(r))) {
            Some((x, y)) => {
                let sym = buf[(x, y)].symbol();
                sym == " " || sym == "\u{2800}"
            }
            None => cc == c - 1 || cc == c + len,
        }) && (0..len).all(|i| at((f64::from(c + i), f64::from(r))).is_some())
    };
    let write = |buf: &mut Buffer, c: i32, r: i32, text: &str, style: Style| {
        for (i, ch) in text.chars().enumerate() {
            put(buf, at((f64::from(c) + i as f64, f64::from(r))), ch, style);
        }
    };
    // A label near cell (c, r), in the first place around it that is free.
    let near = |buf: &mut Buffer, (c, r): (i32, i32), text: &str, style: Style| {
        let len = text.chars().count() as i32;
        let places = [
            (c + 2, r),
            (c + 2, r + 1),
            (c + 2, r - 1),
            (c - 1 - len, r),
            (c - len / 2, r + 1),
            (c - len / 2, r - 1),
            (c + 3, r + 2),
            (c - 1 - len, r + 1),
            (c - 1 - len, r - 1),
            (c - len / 2, r + 2),
            (c - len / 2, r - 2),
        ];
        if let Some(&(x, y)) = places.iter().find(|&&(x, y)| free(buf, x, y, len)) {
            write(buf, x, y, text, style);
        }
    };
    let cell = |p: P2| {
        let (c, r) = view.cell_of(p);
        (c as i32, r as i32)
    };

    // The top rows: the axis, the legend, where cable 1 is.
    let (right_arrow, up_arrow) = if ink.ascii {
        ("->", "^")
    } else {
        ("→", "↑")
    };
    let dim = Style::new().fg(Color::DarkGray);
    let v_label = format!("{}{up_arrow}", s.plane.v_axis);
    write(buf, 0, rows - 1, &v_label, dim);
    let legend = ink.legend(!s.resting, s.segment_ends.len() > 1, s.tracked.is_some());
    let legend_at = (cols - legend.chars().count() as i32).max(v_label.chars().count() as i32 + 1);
    if legend_at + legend.chars().count() as i32 <= cols {
        write(
            buf,
            legend_at,
            rows - 1,
            &legend,
            Style::new().fg(Color::Gray),
        );
    }
    if let Some(text) = &s.cable_1
        && rows > 3
    {
        write(buf, 0, rows - 2, text, Style::new().fg(Color::Gray));
    }

    // The bottom row: the scale's length and the horizontal axis.
    let len = scale_length(view.cols * view.per_col);
    let after = 1 + (len / view.per_col).ceil() as i32 + 2;
    write(buf, after, 0, &format!("{len} mm"), Style::new());
    let h_label = format!("{}{right_arrow}", s.plane.h_axis);
    write(
        buf,
        cols - 1 - h_label.chars().count() as i32,
        0,
        &h_label,
        dim,
    );

    // Gravity.
    let g_row = (rows - 5).max(1);
    match s.gravity {
        Gravity::InView((dh, dv)) => {
            let half = 2.0 * view.per_col;
            let centre = view.cell(view.cols - 4.0, f64::from(g_row));
            let head = cell((centre.0 + dh * half, centre.1 + dv * half));
            let mark = arrow(dh, dv, ink.ascii);
            write(
                buf,
                head.0,
                head.1,
                mark,
                Style::new().fg(Color::Red).bold(),
            );
            write(
                buf,
                cols - 7,
                g_row,
                "g",
                Style::new().fg(Color::Red).bold(),
            );
        }
        Gravity::TowardViewer | Gravity::AwayFromViewer => {
            let text = match (&s.gravity, ink.ascii) {
                (Gravity::TowardViewer, true) => "g: toward you",
                (Gravity::TowardViewer, false) => "g ⊙ toward you",
                (_, true) => "g: away from you",
                (_, false) => "g ⊗ away from you",
            };
            // On the bottom row, before the horizontal axis's label.
            let x = cols - 2 - h_label.chars().count() as i32 - text.chars().count() as i32;
            write(buf, x, 0, text, Style::new().fg(Color::Red));
        }
        Gravity::None => {}
    }

    // The base, the segment ends and the tip.
    let b = s.base_half_mm;
    let base = if s.plane.is_top() || s.plane.upright {
        cell((-b, 0.0))
    } else {
        cell((0.0, 0.0))
    };
    let base_label = (base.0 - 6).max(0);
    write(
        buf,
        base_label,
        base.1,
        "base",
        Style::new().fg(Color::Gray),
    );
    if s.disks.len() > 1 {
        for (k, &end) in s.segment_ends.iter().enumerate() {
            if end == s.disks.len() {
                continue;
            }
            if let Some(&(centre, _)) = s.disks.get(end - 1) {
                let style = Style::new().fg(Color::Yellow);
                near(buf, cell(centre), &format!("seg {}", k + 1), style);
            }
        }
    }
    if let Some(&tip) = s.backbone.last().filter(|_| s.backbone.len() > 1) {
        near(buf, cell(tip), "tip", Style::new().fg(Color::Yellow).bold());
    }
    // The tracker's point over everything: beside the estimated tip, how far the two agree.
    if let Some(p) = s.tracked {
        let style = Style::new().fg(Color::Magenta).bold();
        put(buf, at(view.cell_of(p)), ink.tracked(), style);
    }
}

/// A round length for the scale bar: at most a quarter of the view's width.
pub fn scale_length(width_mm: f64) -> f64 {
    round_down(width_mm / 4.0)
}

/// The arrow character closest to the direction (`dh`, `dv`).
pub fn arrow(dh: f64, dv: f64, ascii: bool) -> &'static str {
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
