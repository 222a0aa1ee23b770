//! The plot tests' session logs written as CSV text, and the figure read back with an XML
//! parser.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One row of a synthetic single-3 log (3 sensing, 3 actuating cables, 8 disks).
#[derive(Clone)]
pub struct Row {
    pub t: f64,
    pub note: String,
    pub d: [f64; 3],
    pub tension: Option<[f64; 3]>,
    pub sd: [f64; 3],
    pub applied: Option<[f64; 3]>,
    pub rms_mm: f64,
    pub chi2: f64,
    pub dof: f64,
    pub status: String,
    pub tip: [f64; 3],
}

impl Row {
    pub fn at(t: f64) -> Row {
        Row {
            t,
            note: String::new(),
            d: [5.0 - t * 0.1, -2.5 + t * 0.05, -2.5 + t * 0.05],
            tension: Some([3.0 - 0.1 * t, 0.1 * t, 0.0]),
            sd: [0.05, 0.04, 0.03],
            applied: Some([3.0 - 0.1 * t, 0.1 * t, 0.0]),
            rms_mm: 0.01 + 0.001 * t,
            chi2: 0.9,
            dof: 1.0,
            status: "converged".into(),
            tip: [60.0 - t, t * 2.0, 226.0 + 0.1 * t],
        }
    }

    pub fn failed(t: f64) -> Row {
        Row {
            tension: None,
            status: "failed: no slack choice gave a fit".into(),
            ..Row::at(t)
        }
    }
}

/// Which optional columns a log has.
#[derive(Clone, Copy)]
pub struct Columns {
    pub sd: bool,
    pub applied: bool,
    pub chi2: bool,
}

pub const ALL: Columns = Columns {
    sd: true,
    applied: true,
    chi2: true,
};

/// Today's log without the newer optional columns (as old logs are).
pub const OLD: Columns = Columns {
    sd: false,
    applied: true,
    chi2: false,
};

fn cell(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.6}")
    } else {
        String::new()
    }
}

/// The CSV text of a log with `rows`, in the session log's column order.
pub fn log_text(rows: &[Row], cols: Columns) -> String {
    let mut h: Vec<String> = [
        "timestamp",
        "elapsed_s",
        "device_t_s",
        "source",
        "profile",
        "note",
    ]
    .map(String::from)
    .to_vec();
    h.extend((1..=3).map(|j| format!("d{j}")));
    h.extend((1..=3).map(|j| format!("T{j}")));
    if cols.sd {
        h.extend((1..=3).map(|j| format!("T{j}_sd")));
    }
    if cols.applied {
        h.extend((1..=3).map(|j| format!("applied_T{j}")));
    }
    h.extend(["slack", "slack_mode", "rms_mm"].map(String::from));
    if cols.chi2 {
        h.extend(["chi2", "dof", "p_value"].map(String::from));
    }
    h.extend(["status", "reason", "tip_x_mm", "tip_y_mm", "tip_z_mm"].map(String::from));
    for p in ["bend_deg_", "plane_deg_", "twist_deg_"] {
        h.extend((1..=8).map(|i| format!("{p}{i}")));
    }
    h.push("solve_us".into());
    let mut out = String::new();
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&h).unwrap();
    for r in rows {
        let fit = r.tension.is_some();
        let mut c: Vec<String> = vec![
            "2025-03-01T14:05:09.000Z".into(),
            format!("{:.3}", r.t),
            String::new(),
            "test".into(),
            "single-3".into(),
            r.note.clone(),
        ];
        c.extend(r.d.iter().map(|&d| cell(d)));
        match r.tension {
            Some(t) => c.extend(t.iter().map(|&v| cell(v))),
            None => c.extend(std::iter::repeat_n(String::new(), 3)),
        }
        if cols.sd {
            c.extend(
                r.sd.iter()
                    .map(|&v| if fit { cell(v) } else { String::new() }),
            );
        }
        if cols.applied {
            match r.applied {
                Some(a) => c.extend(a.iter().map(|&v| cell(v))),
                None => c.extend(std::iter::repeat_n(String::new(), 3)),
            }
        }
        let v = |x: f64| if fit { cell(x) } else { String::new() };
        c.extend(["3".into(), "auto".into(), v(r.rms_mm)]);
        if cols.chi2 {
            c.extend([v(r.chi2), v(r.dof), v(0.5)]);
        }
        c.push(r.status.clone());
        c.push(String::new());
        c.extend(r.tip.iter().map(|&x| v(x)));
        c.extend(std::iter::repeat_n(
            if fit {
                "1.0".to_string()
            } else {
                String::new()
            },
            24,
        ));
        c.push("500".into());
        w.write_record(&c).unwrap();
    }
    let _ = write!(
        out,
        "{}",
        String::from_utf8(w.into_inner().unwrap()).unwrap()
    );
    out
}

/// The CSV `text` with the cell of `column` (by its header) on line `line` (0: the header)
/// set to `value`.
pub fn set_cell(text: &str, line: usize, column: &str, value: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let k = header.iter().position(|h| *h == column).unwrap();
    let mut cells: Vec<String> = lines[line].split(',').map(String::from).collect();
    cells[k] = value.into();
    lines[line] = cells.join(",");
    lines.join("\n") + "\n"
}

/// Writes `text` as `dir/name` with the single-3 profile copy beside it; returns the log path.
pub fn write_log(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let profile = cablescope::model::Profile::builtin("single-3").unwrap();
    std::fs::write(
        cablescope::session::profile_beside(&path),
        profile.to_toml_string(),
    )
    .unwrap();
    path
}

/// The groups `<g class="... class ...">` under `node`.
pub fn groups<'a, 'i>(node: roxmltree::Node<'a, 'i>, class: &str) -> Vec<roxmltree::Node<'a, 'i>> {
    node.descendants()
        .filter(|n| {
            n.has_tag_name("g")
                && n.attribute("class")
                    .is_some_and(|c| c.split_whitespace().any(|w| w == class))
        })
        .collect()
}

/// The panel group `data-name=name` of a figure.
pub fn panel<'a, 'i>(doc: &'a roxmltree::Document<'i>, name: &str) -> roxmltree::Node<'a, 'i> {
    groups(doc.root(), "panel")
        .into_iter()
        .find(|g| g.attribute("data-name") == Some(name))
        .unwrap_or_else(|| panic!("no panel {name}"))
}

/// Every text of `node`'s `<text>` elements.
pub fn texts(node: roxmltree::Node) -> Vec<String> {
    node.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

/// The `data-name`s of the series groups under `node` (applied ones included).
pub fn series_names(node: roxmltree::Node) -> Vec<String> {
    groups(node, "series")
        .iter()
        .filter_map(|g| g.attribute("data-name").map(String::from))
        .collect()
}

/// The points of every polyline under `node`, in order.
pub fn polyline_points(node: roxmltree::Node) -> Vec<(f64, f64)> {
    node.descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .flat_map(|n| {
            n.attribute("points")
                .unwrap_or("")
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse::<f64>().unwrap(), y.parse::<f64>().unwrap())
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Width of a character in a wide font \[em\]: a box this wide holds the text in DejaVu Sans
/// (what rsvg-convert falls back on) as well as in the embedded Noto Sans.
pub const CHAR_EM: f64 = 0.6;

/// Where a `<text>` is on the page \[drawing units\], estimated from its position, font size,
/// anchor, baseline shift and rotation, `CHAR_EM` per character.
#[derive(Debug, Clone)]
pub struct TextBox {
    pub text: String,
    /// The class of the nearest group around it that has one (`legend`, `note-label`, ...).
    pub class: String,
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl TextBox {
    /// Whether the two boxes share more than a hair (0.5 units) both ways.
    pub fn overlaps(&self, o: &TextBox) -> bool {
        let across = self.x1.min(o.x1) - self.x0.max(o.x0);
        let up = self.y1.min(o.y1) - self.y0.max(o.y0);
        across > 0.5 && up > 0.5
    }

    /// Whether the point is inside the box.
    pub fn contains(&self, (x, y): (f64, f64)) -> bool {
        x > self.x0 && x < self.x1 && y > self.y0 && y < self.y1
    }
}

fn number(node: roxmltree::Node, name: &str) -> f64 {
    node.attribute(name)
        .and_then(|v| v.trim_end_matches("em").parse().ok())
        .unwrap_or(0.0)
}

/// The boxes of every `<text>` under `node`.
pub fn text_boxes(node: roxmltree::Node) -> Vec<TextBox> {
    node.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            let text = n.text().unwrap_or("").to_string();
            let (x, y, size) = (number(n, "x"), number(n, "y"), number(n, "font-size"));
            let w = text.chars().count() as f64 * CHAR_EM * size;
            let left = match n.attribute("text-anchor") {
                Some("middle") => x - w / 2.0,
                Some("end") => x - w,
                _ => x,
            };
            // Ascenders to descenders of a sans-serif face, around the baseline.
            let baseline = y + number(n, "dy") * size;
            let (top, bottom) = (baseline - 0.76 * size, baseline + 0.24 * size);
            let angle = n
                .attribute("transform")
                .and_then(|t| t.strip_prefix("rotate("))
                .and_then(|t| t.split_whitespace().next())
                .and_then(|a| a.parse::<f64>().ok())
                .unwrap_or(0.0);
            let (s, c) = angle.to_radians().sin_cos();
            let turn = |(px, py): (f64, f64)| {
                let (dx, dy) = (px - x, py - y);
                (x + dx * c - dy * s, y + dx * s + dy * c)
            };
            let corners = [
                (left, top),
                (left + w, top),
                (left, bottom),
                (left + w, bottom),
            ]
            .map(turn);
            let class = n
                .ancestors()
                .find_map(|a| a.attribute("class"))
                .unwrap_or("")
                .to_string();
            TextBox {
                text,
                class,
                x0: corners.iter().map(|p| p.0).fold(f64::MAX, f64::min),
                y0: corners.iter().map(|p| p.1).fold(f64::MAX, f64::min),
                x1: corners.iter().map(|p| p.0).fold(f64::MIN, f64::max),
                y1: corners.iter().map(|p| p.1).fold(f64::MIN, f64::max),
            }
        })
        .collect()
}

/// Every pair of text boxes under `node` that overlap, as a readable line each.
pub fn overlapping_texts(node: roxmltree::Node) -> Vec<String> {
    let boxes = text_boxes(node);
    let mut out = Vec::new();
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            if a.overlaps(b) {
                out.push(format!(
                    "{:?} ({}) at {:.0},{:.0}-{:.0},{:.0} and {:?} ({}) at {:.0},{:.0}-{:.0},{:.0}",
                    a.text,
                    a.class,
                    a.x0,
                    a.y0,
                    a.x1,
                    a.y1,
                    b.text,
                    b.class,
                    b.x0,
                    b.y0,
                    b.x1,
                    b.y1
                ));
            }
        }
    }
    out
}

/// The points of every polyline, polygon and circle centre under `node`.
pub fn drawn_points(node: roxmltree::Node) -> Vec<(f64, f64)> {
    let mut out = polyline_points(node);
    for n in node.descendants() {
        if n.has_tag_name("polygon") {
            for p in n.attribute("points").unwrap_or("").split_whitespace() {
                if let Some((x, y)) = p.split_once(',') {
                    out.push((x.parse().unwrap(), y.parse().unwrap()));
                }
            }
        } else if n.has_tag_name("circle") {
            out.push((number(n, "cx"), number(n, "cy")));
        }
    }
    out
}

/// The two numbers of a plot group's attribute `name` (`data-x`, `data-px`, ...).
pub fn pair(plot: roxmltree::Node, name: &str) -> (f64, f64) {
    let v: Vec<f64> = plot
        .attribute(name)
        .unwrap()
        .split(' ')
        .map(|s| s.parse().unwrap())
        .collect();
    (v[0], v[1])
}

/// The drawing units of a plot group's `data-px` and `data-py`: (left, right), (bottom, top).
pub fn plot_pixels(plot: roxmltree::Node) -> ((f64, f64), (f64, f64)) {
    (pair(plot, "data-px"), pair(plot, "data-py"))
}

/// Runs `cablescope plot LOG --output OUT` (a folder, or the summary as SVG or PNG) and checks
/// it succeeded; returns its stdout.
pub fn plot_to(log: &Path, out: &Path) -> String {
    let (code, stdout, err) = crate::support::run_cli(&[
        "plot",
        log.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    stdout
}
