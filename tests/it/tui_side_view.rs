//! The side view's small defects (issue 26): the rest shape drawn thin before the first
//! estimate, as the legend says; its labels apart from the drawing; `v` never repeating the
//! top view drawn beside it; gravity drawn down in the automatic plane, never up.

use crate::support::{TempDir, app, demo_streamed, fill, press, render};
use cablescope::model::Profile;
use cablescope::tui::{App, Event};
use crossterm::event::KeyCode;
use ratatui::buffer::Buffer;
use ratatui::style::Color;

/// The sizes operators use.
const SIZES: [(u16, u16); 4] = [(80, 24), (100, 30), (140, 40), (200, 60)];

/// The inner cells of the box whose title starts with `title` (after `┌ `): its rows of
/// (symbol, colour), top to bottom; None when it is not on screen.
pub fn pane(buf: &Buffer, title: &str) -> Option<Vec<Vec<(String, Color)>>> {
    let a = buf.area;
    let sym = |x: u16, y: u16| buf[(x, y)].symbol().to_string();
    for y in 0..a.height {
        let line: String = (0..a.width).map(|x| sym(x, y)).collect();
        let Some(at) = line.find(&format!("┌ {title}")) else {
            continue;
        };
        let x0 = u16::try_from(line[..at].chars().count()).unwrap();
        let x1 = (x0 + 1..a.width).find(|&x| sym(x, y) == "┐")?;
        let y1 = (y + 1..a.height).find(|&yy| sym(x0, yy) == "└")?;
        let rows = (y + 1..y1)
            .map(|yy| {
                (x0 + 1..x1)
                    .map(|x| (sym(x, yy), buf[(x, yy)].fg))
                    .collect()
            })
            .collect();
        return Some(rows);
    }
    None
}

/// A pane's rows as text.
pub fn text_of(rows: &[Vec<(String, Color)>]) -> Vec<String> {
    rows.iter()
        .map(|r| r.iter().map(|(s, _)| s.as_str()).collect())
        .collect()
}

/// The side view's inner rows (the box titled `Side view ...`).
fn side(app: &App, w: u16, h: u16) -> Vec<Vec<(String, Color)>> {
    pane(&render(app, w, h), "Side view").expect("a side view on screen")
}

fn readme(dir: &TempDir) -> App {
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    assert!(app.last().unwrap().estimate.converged());
    app
}

/// Whether a cell holds a braille pattern with dots (the drawing).
fn drawn(s: &str) -> bool {
    s.chars()
        .next()
        .is_some_and(|c| ('\u{2801}'..='\u{28ff}').contains(&c))
}

/// The dots of a braille cell.
fn dots(s: &str) -> u32 {
    s.chars()
        .next()
        .map_or(0, |c| (u32::from(c) - 0x2800).count_ones())
}

#[test]
fn before_the_first_estimate_the_rest_shape_is_thin_as_the_legend_says() {
    let dir = TempDir::new("side-rest");
    let fresh = app("single-3", dir.path());
    let estimated = readme(&dir);
    for (w, h) in SIZES {
        let rows = side(&fresh, w, h);
        let text = text_of(&rows).join("\n");
        // The heavy backbone is three dots thick: cells of 6 dots or more, none before an
        // estimate (a thin line has at most 4 in a cell, the base plate 2 or 4).
        let heavy = |rows: &[Vec<(String, Color)>]| {
            rows.iter()
                .flatten()
                .filter(|(s, c)| drawn(s) && *c == Color::White && dots(s) >= 6)
                .count()
        };
        assert_eq!(
            heavy(&rows),
            0,
            "{w}x{h}: the rest shape drawn heavy:\n{text}"
        );
        assert!(
            text.contains("rest") && !text.contains("now"),
            "{w}x{h}:\n{text}"
        );
        // After an estimate the shape now is heavy, and the legend names it.
        let rows = side(&estimated, w, h);
        let text = text_of(&rows).join("\n");
        assert!(heavy(&rows) > 5, "{w}x{h}:\n{text}");
        assert!(text.contains("⣿ now"), "{w}x{h}:\n{text}");
    }
}

/// Where cable 1 is, as the side view's second row says it: `cable 1 (0 deg) up-left, away
/// from you`; the longest of the places that matches.
fn cable_label(row: &str) -> Option<(usize, usize)> {
    let start = row.find("cable 1 (")?;
    let after = row[start..].find("deg)")? + start + "deg)".len();
    let mut places = vec![String::new()];
    for v in ["", "up", "down"] {
        for h in ["", "right", "left"] {
            for d in ["", "toward you", "away from you"] {
                let words: Vec<&str> = [v, h].into_iter().filter(|w| !w.is_empty()).collect();
                let mut p = words.join("-");
                if !d.is_empty() {
                    if !p.is_empty() {
                        p.push_str(", ");
                    }
                    p.push_str(d);
                }
                places.push(format!(" {p}"));
            }
        }
    }
    let tail = places
        .iter()
        .filter(|p| row[after..].starts_with(p.as_str()))
        .map(String::len)
        .max()?;
    Some((start, after + tail))
}

/// The labels of a side view's rows whose neighbour cell is drawn on: (label, row).
fn touching(rows: &[String]) -> Vec<(String, String)> {
    let mut bad = Vec::new();
    for row in rows {
        let cells: Vec<String> = row.chars().map(String::from).collect();
        let text: String = row.clone();
        let mut labels = Vec::new();
        if let Some((a, b)) = cable_label(&text) {
            labels.push((a, b));
        }
        for word in ["tip", "base", "seg 1", "seg 2"] {
            let mut from = 0;
            while let Some(k) = text[from..].find(word) {
                let a = from + k;
                labels.push((a, a + word.len()));
                from = a + word.len();
            }
        }
        for (a, b) in labels {
            // Byte offsets to cells.
            let (ca, cb) = (text[..a].chars().count(), text[..b].chars().count());
            let before = ca.checked_sub(1).map(|i| cells[i].as_str());
            let after = cells.get(cb).map(String::as_str);
            if before.is_some_and(drawn) || after.is_some_and(drawn) {
                bad.push((text[a..b].to_string(), row.clone()));
            }
        }
    }
    bad
}

#[test]
fn the_side_view_s_labels_keep_apart_from_the_drawing() {
    let dir = TempDir::new("side-labels");
    let two_6 = Profile::builtin("two-6").unwrap();
    let states = [
        ("no estimate", app("single-3", dir.path())),
        ("README", readme(&dir)),
        (
            "two-6 demo",
            demo_streamed(app("two-6", dir.path()), &two_6, 3),
        ),
    ];
    for (name, app) in &states {
        for (w, h) in SIZES {
            let rows = text_of(&side(app, w, h));
            let bad = touching(&rows);
            assert!(
                bad.is_empty(),
                "{name} {w}x{h}: {bad:?}\n{}",
                rows.join("\n")
            );
        }
    }
}

#[test]
fn beside_the_top_view_v_never_draws_the_top_view_again() {
    let dir = TempDir::new("side-v");
    let mut app = readme(&dir);
    press(&mut app, KeyCode::Esc);
    let title = |app: &App, w, h| {
        let buf = render(app, w, h);
        let line: String = (0..w).map(|x| buf[(x, 2)].symbol()).collect();
        line
    };
    // Narrower than 140 columns, the fourth view of `v` is the top view, in the side view.
    app.handle(Event::Resize(100, 30));
    for _ in 0..3 {
        press(&mut app, KeyCode::Char('v'));
    }
    assert!(
        title(&app, 100, 30).contains("top (x-y) (v)"),
        "{}",
        title(&app, 100, 30)
    );
    // Widened, the top view is beside it: the side view draws the bend plane instead.
    app.handle(Event::Resize(140, 40));
    let wide = title(&app, 140, 40);
    assert!(
        !wide.contains("top (x-y)") && wide.contains("bend plane"),
        "{wide}"
    );
    // At 140 columns `v` goes auto, x-z, y-z and back, never to the top.
    press(&mut app, KeyCode::Char('v'));
    let mut seen = Vec::new();
    for _ in 0..4 {
        let line = title(&app, 140, 40);
        let name = ["bend plane", "x-z", "y-z", "top (x-y)"]
            .into_iter()
            .find(|n| line.contains(&format!("Side view {n}")))
            .unwrap_or("?");
        seen.push(name);
        press(&mut app, KeyCode::Char('v'));
    }
    assert_eq!(seen, ["bend plane", "x-z", "y-z", "bend plane"]);
}

#[test]
fn in_the_auto_plane_gravity_points_down_never_up() {
    let dir = TempDir::new("side-gravity");
    let two_6 = Profile::builtin("two-6").unwrap();
    let (mut bent_toward_gravity, mut drawn_down) = (0, 0);
    for k in 1..=26 {
        let app = demo_streamed(app("two-6", dir.path()), &two_6, k);
        let tip = app.last().unwrap().tip_mm();
        if tip[0] < -5.0 {
            bent_toward_gravity += 1;
        }
        // 100x40: the base axis across, the bend plane's axis up (`bend↑` at the top left).
        let rows = text_of(&side(&app, 100, 40));
        assert!(rows[0].starts_with("bend↑"), "{}", rows.join("\n"));
        let below: String = rows[1..].join("\n");
        assert!(
            !below.contains('↑'),
            "row {k}: gravity (-x) drawn up with the tip at {tip:?}:\n{}",
            rows.join("\n")
        );
        if below.contains('↓') {
            drawn_down += 1;
        }
    }
    assert!(
        bent_toward_gravity > 3,
        "the demo bends toward -x in some rows"
    );
    assert!(drawn_down > 13, "gravity drawn in {drawn_down} rows");
}
