//! The history shows every cable (issue 26): at every size from 80x24 to 220x60 (the demo in
//! braille; in ASCII and the README's session at every width of every sixth height), every cable whose tension rose above 0.1 N has cells of its own colour in the
//! plot, the axis is labelled at 0 and at the full scale, each value is drawn on the row its
//! labels say (within one row), and nothing but the data is drawn inside the plot.

use crate::support::{TempDir, app, demo_streamed, fill, press, render};
use cablescope::model::Profile;
use cablescope::tui::App;
use cablescope::tui::layout::Pane;
use cablescope::tui::view::Glyphs;
use crossterm::event::KeyCode;
use ratatui::buffer::Buffer;
use ratatui::style::Modifier;

/// `profile` streaming the demo, `samples` of it 2.5 s apart.
fn demo(profile: &str, dir: &TempDir, samples: u64) -> App {
    let p = Profile::builtin(profile).unwrap();
    let mut app = demo_streamed(app(profile, dir.path()), &p, samples);
    press(&mut app, KeyCode::Esc);
    app
}

/// single-3 with the README reading estimated twice (T1 = 4.95 N both times).
fn readme_twice(dir: &TempDir) -> App {
    let mut app = app("single-3", dir.path());
    for _ in 0..2 {
        fill(&mut app, &["9.17", "-4.48", "-4.34"]);
        press(&mut app, KeyCode::Enter);
    }
    press(&mut app, KeyCode::Esc);
    app
}

/// The history's plot on screen: its rows (top to bottom), its columns, and the labelled
/// rows of the tension axis (row, value).
struct Plot {
    rows: Vec<u16>,
    cols: std::ops::Range<u16>,
    labels: Vec<(u16, f64)>,
}

fn symbol(buf: &Buffer, x: u16, y: u16) -> &str {
    buf[(x, y)].symbol()
}

/// Finds the history's box, then the tension axis inside it: the first column whose cell
/// below the top border is an axis line; the rows with the axis line are the plot's.
fn find_plot(buf: &Buffer) -> Option<Plot> {
    find_chart(buf, "Tensions")
}

/// [`find_plot`] for the chart whose heading starts with `heading`.
fn find_chart(buf: &Buffer, heading: &str) -> Option<Plot> {
    let a = buf.area;
    let (bx, by) = (0..a.height).find_map(|y| {
        let line: String = (0..a.width).map(|x| symbol(buf, x, y)).collect();
        let at = line.find(&format!("┌ {heading}"))?;
        Some((line[..at].chars().count() as u16, y))
    })?;
    let right = (bx + 1..a.width).find(|&x| symbol(buf, x, by) == "┐")?;
    let axis_line = |s: &str| matches!(s, "│" | "┤" | "|");
    let axis = (bx + 1..right).find(|&x| axis_line(symbol(buf, x, by + 1)))?;
    let rows: Vec<u16> = (by + 1..a.height)
        .take_while(|&y| symbol(buf, bx, y) == "│")
        .filter(|&y| axis_line(symbol(buf, axis, y)))
        .collect();
    let labels = rows
        .iter()
        .filter_map(|&y| {
            let text: String = (bx + 1..axis).map(|x| symbol(buf, x, y)).collect();
            text.trim().parse::<f64>().ok().map(|v| (y, v))
        })
        .collect();
    Some(Plot {
        rows,
        cols: axis + 1..right,
        labels,
    })
}

fn blank(s: &str) -> bool {
    s == " " || s == "\u{2800}"
}

/// The row a value is drawn on by the labels: between the labelled rows around it.
fn row_of(labels: &[(u16, f64)], value: f64) -> f64 {
    let mut sorted = labels.to_vec();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
    let pair = sorted
        .windows(2)
        .find(|w| value <= w[1].1)
        .unwrap_or(&sorted[sorted.len() - 2..]);
    let ((r0, v0), (r1, v1)) = (pair[0], pair[1]);
    f64::from(r0) + (value - v0) / (v1 - v0) * (f64::from(r1) - f64::from(r0))
}

/// Every cable's tensions on the history, oldest first.
fn tensions(app: &App) -> Vec<Vec<f64>> {
    let n = app.profile().actuating.len();
    (0..n)
        .map(|j| {
            app.rows()
                .iter()
                .filter_map(|r| r.values.as_ref().map(|v| v.tensions_n[j]))
                .collect()
        })
        .collect()
}

fn check(app: &App, w: u16, h: u16, what: &str) {
    let buf = render(app, w, h);
    let screen = || {
        (0..h)
            .map(|y| (0..w).map(|x| symbol(&buf, x, y)).collect::<String>() + "\n")
            .collect::<String>()
    };
    let plot =
        find_plot(&buf).unwrap_or_else(|| panic!("{what} {w}x{h}: no history\n{}", screen()));
    let scale = app.tension_scale_n();
    let labelled = |v: f64| plot.labels.iter().any(|&(_, l)| l == v);
    assert!(
        labelled(0.0) && labelled(scale),
        "{what} {w}x{h}: labels {:?} lack 0 or {scale}\n{}",
        plot.labels,
        screen()
    );
    let cells = || {
        plot.rows
            .iter()
            .flat_map(|&y| plot.cols.clone().map(move |x| (x, y)))
    };
    // Nothing but data inside the plot: no key, no letters.
    for (x, y) in cells() {
        let s = symbol(&buf, x, y);
        assert!(
            !s.chars().any(char::is_alphabetic),
            "{what} {w}x{h}: '{s}' at {x},{y} inside the plot\n{}",
            screen()
        );
    }
    let colour = |j: usize| cablescope::tui::components::cables::cable_color(j);
    for (j, t) in tensions(app).iter().enumerate() {
        if t.iter().any(|&v| v > 0.1) {
            let own = cells()
                .filter(|&(x, y)| {
                    let cell = &buf[(x, y)];
                    // The sd band is drawn dim in the cable's colour: not its line.
                    !blank(cell.symbol())
                        && cell.fg == colour(j)
                        && !cell.modifier.contains(Modifier::DIM)
                })
                .count();
            assert!(
                own > 0,
                "{what} {w}x{h}: T{} ({:.2} N) has no cell of its colour\n{}",
                j + 1,
                t.last().unwrap(),
                screen()
            );
        }
        // The oldest value in the first column, the newest in the last: on their rows.
        let ends = [
            (plot.cols.start, t[0]),
            (plot.cols.end - 1, *t.last().unwrap()),
        ];
        for (x, v) in ends {
            let want = row_of(&plot.labels, v.clamp(0.0, scale));
            let near = plot
                .rows
                .iter()
                .any(|&y| (f64::from(y) - want).abs() <= 1.0 && !blank(symbol(&buf, x, y)));
            assert!(
                near,
                "{what} {w}x{h}: T{} = {v:.2} N is not drawn near row {want:.1} in column {x}\n{}",
                j + 1,
                screen()
            );
        }
    }
}

#[test]
fn the_history_shows_every_cable_on_its_labelled_row_at_every_size() {
    let dir = TempDir::new("history-every-size");
    let mut apps = [
        ("single-3 demo", demo("single-3", &dir, 24)),
        ("README twice", readme_twice(&dir)),
    ];
    for (k, (name, app)) in apps.iter_mut().enumerate() {
        // Where the panes share the right column, the history's tab is shown.
        app.view_tab = Pane::History;
        for glyphs in [Glyphs::Braille, Glyphs::Ascii] {
            app.glyphs = glyphs;
            // The demo in braille at every size; the README's session and ASCII, which draw
            // the same layout with other glyphs, at every width of every sixth height.
            let every = if k == 0 && glyphs == Glyphs::Braille {
                1
            } else {
                6
            };
            for h in (24..=60u16).step_by(every) {
                for w in 80..=220u16 {
                    check(app, w, h, &format!("{name} {glyphs:?}"));
                }
            }
        }
    }
}

#[test]
fn the_two_6_history_shows_every_cable() {
    let dir = TempDir::new("history-two-6");
    let mut app = demo("two-6", &dir, 12);
    app.view_tab = Pane::History;
    for h in (24..=60u16).step_by(6) {
        for w in (80..=220u16).step_by(7) {
            check(&app, w, h, "two-6 demo");
        }
    }
}

/// Every sensing cable's readings on the history, oldest first.
fn displacements(app: &App) -> Vec<Vec<f64>> {
    let n = app.profile().sensing.len();
    (0..n)
        .map(|j| app.rows().iter().map(|r| r.meta.measured_mm[j]).collect())
        .collect()
}

#[test]
fn h_charts_the_displacements_about_0_then_the_residual_then_the_tensions_again() {
    // Issue 26: the live sensing displacements (and residuals) as a second chart, in the
    // history's own place: `h` goes tensions -> displacements -> RMS residual -> tensions.
    let dir = TempDir::new("history-chart");
    let mut app = demo("single-3", &dir, 24);
    app.view_tab = Pane::History;
    press(&mut app, KeyCode::Char('h'));
    let d = displacements(&app);
    let largest = d.iter().flatten().fold(0.0, |m: f64, v| m.max(v.abs()));
    let colour = |j: usize| cablescope::tui::components::cables::cable_color(j);
    for (w, h) in [(80, 24), (100, 30), (140, 40), (220, 60)] {
        let buf = render(&app, w, h);
        let screen: String = (0..h)
            .map(|y| (0..w).map(|x| symbol(&buf, x, y)).collect::<String>() + "\n")
            .collect();
        let plot = find_chart(&buf, "Displacements")
            .unwrap_or_else(|| panic!("{w}x{h}: no displacement chart\n{screen}"));
        // The axis from -S to +S, S the round number above the largest reading.
        let low = plot.labels.iter().map(|l| l.1).fold(f64::MAX, f64::min);
        let high = plot.labels.iter().map(|l| l.1).fold(f64::MIN, f64::max);
        assert!(
            low == -high && high >= largest && high <= 5.0 * largest,
            "{w}x{h}: labels {:?} for readings up to {largest} mm\n{screen}",
            plot.labels
        );
        for (j, v) in d.iter().enumerate() {
            let own = plot
                .rows
                .iter()
                .flat_map(|&y| plot.cols.clone().map(move |x| (x, y)))
                .filter(|&(x, y)| !blank(buf[(x, y)].symbol()) && buf[(x, y)].fg == colour(j))
                .count();
            assert!(
                own > 0,
                "{w}x{h}: d{} has no cell of its colour\n{screen}",
                j + 1
            );
            // The newest reading in the last column, on the row its labels say.
            let want = row_of(&plot.labels, *v.last().unwrap());
            let x = plot.cols.end - 1;
            assert!(
                plot.rows
                    .iter()
                    .any(|&y| (f64::from(y) - want).abs() <= 1.0 && !blank(symbol(&buf, x, y))),
                "{w}x{h}: d{} = {:.2} mm not near row {want:.1}\n{screen}",
                j + 1,
                v.last().unwrap()
            );
        }
        assert!(
            screen.contains("h chart") || w < 100,
            "{w}x{h}: the key\n{screen}"
        );
    }
    press(&mut app, KeyCode::Char('h'));
    let buf = render(&app, 100, 30);
    let plot = find_chart(&buf, "RMS residual").expect("the residual chart");
    assert!(plot.labels.iter().any(|l| l.1 == 0.0), "{:?}", plot.labels);
    press(&mut app, KeyCode::Char('h'));
    check(&app, 100, 30, "tensions again");
}
