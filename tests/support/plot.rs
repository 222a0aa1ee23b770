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
