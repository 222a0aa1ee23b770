//! The side view and the layout at every size: the automatic bend-plane view shows the bend,
//! snapshots of the README reading (single-3) and the two-6 demo at the sizes operators use,
//! with colour and stripped of it, and a walk over every width that finds no number cut.

mod common;

use cablescope::model::{Profile, Robot};
use cablescope::stream::demo::{DemoGenerator, SWEEP_PERIOD_S};
use cablescope::tui::{App, draw};
use common::{TempDir, app, fill, press};
use crossterm::event::KeyCode;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;

fn render(app: &App, w: u16, h: u16) -> Buffer {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| draw(f, app)).unwrap();
    t.backend().buffer().clone()
}

/// The screen's text, one line a row (colour stripped).
fn plain(buf: &Buffer) -> Vec<String> {
    let a = buf.area;
    (0..a.height)
        .map(|y| (0..a.width).map(|x| buf[(x, y)].symbol()).collect())
        .collect()
}

/// single-3 after the README's reading (9.17, -4.48, -4.34) mm.
fn readme_reading(dir: &TempDir) -> App {
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    assert!(app.last().is_some(), "{:?}", app.message());
    app
}

/// two-6 after the demo's reading a quarter of the sweep in: bending toward +y, out of x-z.
fn two_6_demo(dir: &TempDir) -> App {
    let profile = Profile::builtin("two-6").unwrap();
    let mut demo = DemoGenerator::new(Robot::from_profile(&profile), 1);
    let reading = demo.reading(SWEEP_PERIOD_S / 4.0);
    let values: Vec<String> = reading
        .measured_mm
        .iter()
        .map(|d| format!("{d:.3}"))
        .collect();
    let values: Vec<&str> = values.iter().map(String::as_str).collect();
    let mut app = app("two-6", dir.path());
    fill(&mut app, &values);
    press(&mut app, KeyCode::Enter);
    assert!(app.last().is_some(), "{:?}", app.message());
    app
}

/// The side view's rows on screen: (first inner row, last inner row, column range).
fn side_view(lines: &[String]) -> (usize, usize, usize, usize) {
    let starts = |l: &String| {
        ["┌ Side view", "┌ bend plane"]
            .iter()
            .find_map(|t| l.find(t).map(|x| l[..x].chars().count()))
    };
    let top = lines
        .iter()
        .position(|l| starts(l).is_some())
        .expect("a side view");
    let line: Vec<char> = lines[top].chars().collect();
    let left = starts(&lines[top]).unwrap();
    let right = left + line[left..].iter().position(|&c| c == '┐').unwrap();
    let bottom = (top + 1..lines.len())
        .find(|&y| lines[y].chars().nth(left) == Some('└'))
        .unwrap();
    (top + 1, bottom - 1, left + 1, right - 1)
}

fn find_in(
    lines: &[String],
    rows: (usize, usize),
    cols: (usize, usize),
    what: &str,
) -> Option<(usize, usize)> {
    (rows.0..=rows.1).find_map(|y| {
        let line: String = lines[y]
            .chars()
            .skip(cols.0)
            .take(cols.1 - cols.0 + 1)
            .collect();
        line.find(what).map(|x| (line[..x].chars().count(), y))
    })
}

#[test]
fn the_two_6_demo_in_the_automatic_view_shows_the_bend() {
    let dir = TempDir::new("views-bend");
    let app = two_6_demo(&dir);
    let tip = app.last().unwrap().estimate.tip_mm;
    assert!(
        tip[1] > 60.0,
        "the demo bends out of x-z, toward +y: {tip:?}"
    );
    for (w, h) in [(80, 24), (120, 40), (160, 48)] {
        let lines = plain(&render(&app, w, h));
        let text = lines.join("\n");
        let (top, bottom, left, right) = side_view(&lines);
        let plane = tip[1].atan2(tip[0]).to_degrees();
        assert!(
            text.contains(&format!("bend plane {plane:.0} deg")),
            "{text}"
        );
        let (_, base_row) = find_in(&lines, (top, bottom), (left, right), "base").expect(&text);
        let (_, tip_row) = find_in(&lines, (top, bottom), (left, right), "●").expect(&text);
        let height = bottom - top + 1;
        let away = base_row.abs_diff(tip_row);
        assert!(
            away * 10 >= height * 3,
            "{w}x{h}: tip {away} rows from the base of {height}\n{text}"
        );
        // Where cable 1 is, and the legend.
        assert!(
            text.contains("cable 1 (0 deg) toward you")
                || text.contains("cable 1 (0 deg) away from you"),
            "{text}"
        );
        assert!(
            text.contains("now") && text.contains("rest") && text.contains("disk"),
            "{text}"
        );
    }
}
