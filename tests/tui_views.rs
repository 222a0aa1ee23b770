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

/// The numbers of a screen line: (text, whether the character after it ends it cleanly).
fn numbers(line: &str) -> Vec<(String, bool)> {
    let chars: Vec<char> = line.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let starts_signed = chars[i] == '-'
            && chars.get(i + 1).is_some_and(|c| c.is_ascii_digit())
            && (i == 0 || !chars[i - 1].is_alphanumeric());
        let starts = chars[i].is_ascii_digit() && (i == 0 || !chars[i - 1].is_alphabetic());
        if !(starts || starts_signed) {
            i += 1;
            continue;
        }
        let start = i;
        i += 1;
        while i < chars.len()
            && (chars[i].is_ascii_digit()
                || (chars[i] == '.' && chars.get(i + 1).is_some_and(|c| c.is_ascii_digit())))
        {
            i += 1;
        }
        let text: String = chars[start..i].iter().collect();
        let next = chars.get(i).copied();
        let after = chars.get(i + 1).copied();
        // A number that ends in its dot, or runs into a letter, was cut (a dot and letters
        // after it are a file name's ending). One cut at a border is caught by its value.
        let ends_in_dot = next == Some('.') && !after.is_some_and(char::is_alphabetic);
        let clean = !ends_in_dot && !next.is_some_and(char::is_alphanumeric);
        out.push((text, clean));
    }
    out
}

/// Every value the estimate on screen can show.
fn known_values(app: &App) -> Vec<f64> {
    let e = &app.last().unwrap().estimate;
    let mut v: Vec<f64> = Vec::new();
    v.extend(&e.measured_mm);
    v.extend(&e.model_mm);
    v.extend(&e.residual_mm);
    v.extend(e.residual_mm.iter().map(|r| -r));
    v.extend(&e.tensions_n);
    v.extend(e.tensions_sd_n.iter().flatten());
    v.extend(e.tip_sd_mm);
    v.push(e.chi2);
    v.push(e.dof as f64);
    v.extend(e.tip_mm);
    v.push(e.rms_mm);
    // Scale bars and chart ticks: 1, 2 or 5 times a power of ten.
    for k in -2..4 {
        v.extend([1.0, 2.0, 2.5, 5.0].map(|m| m * 10f64.powi(k)));
    }
    let tip = e.tip_mm;
    v.push(tip[1].atan2(tip[0]).to_degrees());
    if let Some(eq) = &e.equilibrium {
        let r = eq.eval.frames.r.last().unwrap();
        v.push((r * nalgebra::Vector3::z()).z.acos().to_degrees());
    }
    for d in &e.disks {
        v.extend([d.bend_deg, d.plane_deg, d.twist_deg]);
        v.extend(d.origin_mm);
    }
    v
}

fn decimals(text: &str) -> i32 {
    text.split_once('.').map_or(0, |(_, d)| d.len() as i32)
}

/// Every number on the screen of `app` at `w` x `h` is whole: a chrome number of the widest
/// screen, or a value of the estimate rounded to the decimals shown (never truncated).
fn assert_no_cut_numbers(app: &App, w: u16, h: u16, chrome: &[String]) {
    let lines = plain(&render(app, w, h));
    let known = known_values(app);
    for (y, line) in lines.iter().enumerate() {
        for (text, clean) in numbers(line) {
            let screen = lines.join("\n");
            assert!(clean, "{w}x{h} row {y}: '{text}' is cut\n{screen}");
            if chrome.contains(&text) {
                continue;
            }
            let value: f64 = text.parse().unwrap_or(f64::NAN);
            let half = 0.5 * 10f64.powi(-decimals(&text)) + 1e-9;
            assert!(
                known.iter().any(|k| (k - value).abs() <= half),
                "{w}x{h} row {y}: '{text}' is no value on screen rounded\n{screen}"
            );
        }
    }
    for word in ["measured", "estimate", "applied", "plane", "twist", "bend"] {
        for cut in 3..word.len() {
            let part = &word[..cut];
            let cut_off = lines.iter().any(|l| {
                l.match_indices(part).any(|(x, _)| {
                    let after = l[x + part.len()..].chars().next();
                    let before = l[..x].chars().next_back();
                    !before.is_some_and(char::is_alphabetic)
                        && !l[x..].starts_with(word)
                        && !after.is_some_and(char::is_alphabetic)
                })
            });
            assert!(
                !cut_off,
                "{w}x{h}: '{part}' is '{word}' cut\n{}",
                lines.join("\n")
            );
        }
    }
}

#[test]
fn no_number_is_cut_at_any_width_from_80_to_240() {
    let dir = TempDir::new("views-walk");
    for app in [readme_reading(&dir), two_6_demo(&dir)] {
        for h in [24u16, 30, 40] {
            let h = h.max(cablescope::tui::ui::min_size(&app).1);
            // Chrome numbers (times, file names, scales) as the widest screen shows them.
            let chrome: Vec<String> = plain(&render(&app, 240, h))
                .iter()
                .flat_map(|l| numbers(l).into_iter().map(|(t, _)| t))
                .collect();
            for w in 80..=240 {
                assert_no_cut_numbers(&app, w, h, &chrome);
            }
        }
    }
}

/// The colours of a screen, one letter a cell (`.` the terminal's own): what a snapshot of
/// the text alone cannot show.
fn colours(buf: &Buffer) -> String {
    use ratatui::style::{Color, Modifier};
    let a = buf.area;
    let mut out = String::new();
    for y in 0..a.height {
        for x in 0..a.width {
            let cell = &buf[(x, y)];
            let c = match cell.fg {
                Color::Reset => '.',
                Color::Black => 'k',
                Color::Red | Color::LightRed => 'r',
                Color::Green | Color::LightGreen => 'g',
                Color::Yellow | Color::LightYellow => 'y',
                Color::Blue | Color::LightBlue => 'b',
                Color::Magenta | Color::LightMagenta => 'm',
                Color::Cyan | Color::LightCyan => 'c',
                Color::Gray => 'a',
                Color::DarkGray => 'd',
                Color::White => 'w',
                _ => '?',
            };
            let bold = cell.modifier.contains(Modifier::BOLD);
            out.push(if bold { c.to_ascii_uppercase() } else { c });
        }
        out.push('\n');
    }
    out
}

const SIZES: [(u16, u16); 7] = [
    (80, 24),
    (93, 30),
    (100, 30),
    (107, 30),
    (120, 40),
    (160, 48),
    (220, 60),
];

#[test]
fn snapshots_of_the_readme_reading_and_the_two_6_demo_at_every_size() {
    let dir = TempDir::new("views-snap");
    for (name, app) in [
        ("single_3", readme_reading(&dir)),
        ("two_6", two_6_demo(&dir)),
    ] {
        for (w, h) in SIZES {
            let buf = render(&app, w, h);
            insta::assert_snapshot!(format!("{name}_{w}x{h}"), plain(&buf).join("\n"));
            insta::assert_snapshot!(format!("{name}_{w}x{h}_colour"), colours(&buf));
        }
    }
}

/// single-3 after 24 demo samples 2.5 s apart (a quarter of the sweep), streamed.
fn demo_session(dir: &TempDir) -> App {
    use cablescope::stream::protocol::Sample;
    use cablescope::stream::source::SourceEvent;
    use cablescope::tui::{Event, LiveSpec};
    let mut app = app("single-3", dir.path());
    app.start_source(LiveSpec::Demo { rate_hz: 50.0 });
    assert!(app.take_source_request().is_some());
    app.handle(Event::Source(SourceEvent::Connected("demo".into())));
    let profile = Profile::builtin("single-3").unwrap();
    let mut demo = DemoGenerator::new(Robot::from_profile(&profile), 3);
    for k in 0..24u64 {
        let r = demo.reading(2.5 * k as f64);
        let received = time::OffsetDateTime::from_unix_timestamp(common::START_UNIX_S).unwrap()
            + time::Duration::milliseconds(2500 * k as i64);
        app.handle(Event::Source(SourceEvent::Sample {
            received,
            line_no: k + 1,
            sample: Sample {
                device_time: None,
                values: r.measured_mm.clone(),
            },
            applied_n: Some(r.tensions_n.clone()),
        }));
    }
    app.process_source(None);
    app
}

#[test]
fn the_history_chart_has_ticks_and_its_key_inside_the_plot() {
    let dir = TempDir::new("views-history");
    let app = demo_session(&dir);
    for (w, h) in [(120u16, 40u16), (160, 48)] {
        let lines = plain(&render(&app, w, h));
        let text = lines.join("\n");
        let title = lines
            .iter()
            .find(|l| l.contains("Tensions over the session (N)"))
            .expect(&text);
        assert!(
            !title.contains("T1"),
            "the key is not in the title: {title}"
        );
        assert!(
            text.contains(" s│") || text.contains(" s "),
            "the unit in the last tick:\n{text}"
        );
        // The y axis is marked at 0, a quarter, half, three quarters and full scale.
        let scale = app.tension_scale_n();
        for tick in [scale / 4.0, scale / 2.0, 3.0 * scale / 4.0] {
            assert!(text.contains(&format!("{tick}")), "tick {tick}:\n{text}");
        }
        // The header's solve time is the wall time of a streamed estimate: left out.
        insta::assert_snapshot!(format!("history_{w}x{h}"), lines[2..].join("\n"));
    }
}
