//! The side view and the layout at every size: the automatic bend-plane view shows the bend,
//! snapshots of the README reading (single-3) and the two-6 demo at the sizes operators use,
//! with colour and stripped of it, and a walk over every width that finds no number cut.
//! The layout rule (panes keep their column and order as the window widens, and fill it),
//! the top view beside the side view from 140 columns, the session's fixed bar full scale,
//! the history's sd band and ASCII value table, and clearing a tare.

use crate::support;
use crate::support::{TempDir, app, colours, demo_streamed, fill, press, render, stream_sample};
use cablescope::model::{Profile, Robot};
use cablescope::stream::demo::{DemoGenerator, SWEEP_PERIOD_S};
use cablescope::tui::App;
use cablescope::tui::layout::{self, Pane};
use crossterm::event::KeyCode;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;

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
        // The plane through the tip, named by its axis that points away from gravity (-x):
        // the tip's angle, or the same plane's other half for a tip bent toward -x.
        let at_tip = tip[1].atan2(tip[0]).to_degrees();
        let plane = if at_tip.to_radians().cos() <= -0.3 {
            at_tip - 180.0 * at_tip.signum()
        } else {
            at_tip
        };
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
    // The top view: how far the tip is off the base axis.
    v.push(e.tip_mm[0].hypot(e.tip_mm[1]));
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

const SIZES: [(u16, u16); 8] = [
    (80, 24),
    (93, 30),
    (100, 30),
    (107, 30),
    (120, 40),
    (140, 40),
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
            // From 140 columns the top view is beside the side view, on the same rows.
            let lines = plain(&buf);
            let beside = lines
                .iter()
                .any(|l| l.contains("┌ Top view") && l.contains("┌ Side view"));
            assert_eq!(beside, w >= 140, "{name} {w}x{h}\n{}", lines.join("\n"));
            support::snapshots().bind(|| {
                insta::assert_snapshot!(
                    format!("tui_views__{name}_{w}x{h}"),
                    plain(&buf).join("\n")
                );
                insta::assert_snapshot!(
                    format!("tui_views__{name}_{w}x{h}_colour"),
                    colours(&buf, 'k')
                );
            });
        }
    }
}

/// single-3 after 24 demo samples 2.5 s apart (a quarter of the sweep), streamed.
fn demo_session(dir: &TempDir) -> App {
    streamed_session("single-3", dir, 24)
}

/// `profile` streaming the demo: `samples` of it 2.5 s apart.
fn streamed_session(profile: &str, dir: &TempDir, samples: u64) -> App {
    let p = Profile::builtin(profile).unwrap();
    demo_streamed(app(profile, dir.path()), &p, samples)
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
        support::snapshots().bind(|| {
            insta::assert_snapshot!(format!("tui_views__history_{w}x{h}"), lines[2..].join("\n"))
        });
    }
}

/// The panes of `app` on a `w` x `h` screen: each with its rectangle.
fn panes_at(app: &App, w: u16, h: u16) -> Vec<(Pane, Rect)> {
    plan_at(app, w, h).panes
}

fn plan_at(app: &App, w: u16, h: u16) -> layout::Plan {
    let contents = app.layout_contents();
    let [_, body, _, _] = layout::chrome(Rect::new(0, 0, w, h), &contents);
    layout::plan(body, &contents)
}

/// Which column a pane is in: 0 the left one (at the screen's edge), 1 the right one, 2 the
/// top view's beside the side view.
fn column(pane: Pane, rect: Rect) -> u8 {
    match (pane, rect.x) {
        (Pane::Top, _) => 2,
        (_, 0) => 0,
        _ => 1,
    }
}

/// The widest strip of blank columns at the right of `rect`'s inside on screen.
fn blank_right(lines: &[String], rect: Rect) -> usize {
    let inner = Rect::new(rect.x + 1, rect.y + 1, rect.width - 2, rect.height - 2);
    let last_ink = (inner.y..inner.bottom())
        .filter_map(|y| {
            let row: Vec<char> = lines[usize::from(y)].chars().collect();
            (inner.x..inner.right())
                .rev()
                .find(|&x| !matches!(row[usize::from(x)], ' ' | '\u{2800}'))
        })
        .max()
        .unwrap_or(inner.x);
    usize::from(inner.right() - 1 - last_ink)
}

#[test]
fn panes_keep_their_column_and_order_and_fill_their_width_from_80_to_240() {
    let dir = TempDir::new("views-layout");
    let apps = [
        ("single-3 demo", demo_session(&dir)),
        ("two-6 demo", streamed_session("two-6", &dir, 12)),
        ("README reading", readme_reading(&dir)),
    ];
    for (name, app) in &apps {
        for h in [24u16, 30, 40, 48, 60] {
            let h = h.max(cablescope::tui::ui::min_size(app).1);
            let mut before: Option<Vec<(Pane, Rect)>> = None;
            for w in 80..=240u16 {
                let panes = panes_at(app, w, h);
                if let Some(prev) = &before {
                    // Every pane stays in its column, in the same order; a pane may only
                    // be added (the top view, at 140 columns).
                    let kept: Vec<(Pane, u8)> = panes
                        .iter()
                        .filter(|(p, _)| prev.iter().any(|(q, _)| q == p))
                        .map(|&(p, r)| (p, column(p, r)))
                        .collect();
                    let was: Vec<(Pane, u8)> =
                        prev.iter().map(|&(p, r)| (p, column(p, r))).collect();
                    assert_eq!(kept, was, "{name}: {}x{h} -> {w}x{h}", w - 1);
                    for (p, r) in &panes {
                        let old = prev.iter().find(|(q, _)| q == p).map(|(_, r)| r);
                        if let Some(old) = old.filter(|_| *p != Pane::Shape || w != 140) {
                            assert!(r.width >= old.width, "{name}: {p:?} shrank at {w}x{h}");
                        }
                    }
                }
                // Every pane uses its width: no blank strip of more than 4 columns at its
                // right (the history's placeholder before a second estimate aside).
                let lines = plain(&render(app, w, h));
                let with_history = app.history_points() >= 2;
                let plan = plan_at(app, w, h);
                let tables = [
                    ("sensing table", plan.sensing),
                    ("actuating table", plan.actuating),
                ];
                let named = panes.iter().map(|(p, r)| (p.label(), *r));
                for (pane, rect) in tables.into_iter().chain(named) {
                    if pane == Pane::History.label() && !with_history {
                        continue;
                    }
                    let blank = blank_right(&lines, rect);
                    assert!(
                        blank <= 4,
                        "{name} {w}x{h}: {pane} leaves {blank} columns blank\n{}",
                        lines.join("\n")
                    );
                }
                before = Some(panes);
            }
        }
    }
    // The history and the disk table grow with the window up to the left column's 56
    // columns (wider, the tables' numbers would sit far apart); the side view beyond.
    let app = &apps[0].1;
    let width_of = |w, pane| {
        panes_at(app, w, 60)
            .iter()
            .find(|(p, _)| *p == pane)
            .map(|(_, r)| r.width)
            .unwrap()
    };
    for pane in [Pane::History, Pane::Disks] {
        assert_eq!(width_of(80, pane), 38, "{pane:?}");
        assert_eq!(width_of(140, pane), 56, "{pane:?}");
        assert_eq!(width_of(220, pane), 56, "{pane:?}");
    }
    assert!(width_of(220, Pane::Shape) >= width_of(160, Pane::Shape) + 25);
}

#[test]
fn the_bar_full_scale_is_fixed_for_the_session_and_a_larger_tension_overflows() {
    let dir = TempDir::new("views-scale");
    // The profile's max_tension_n (10 N): the same from the first row to the last.
    let mut app = streamed_session("single-3", &dir, 2);
    assert_eq!(app.tension_scale_n(), 10.0);
    let profile = Profile::builtin("single-3").unwrap();
    let mut demo = DemoGenerator::new(Robot::from_profile(&profile), 3);
    for k in 2..30u64 {
        let r = demo.reading(2.5 * k as f64);
        stream_sample(&mut app, k, &r.measured_mm, Some(&r.tensions_n));
        app.process_source(None);
        assert_eq!(app.tension_scale_n(), 10.0);
        assert!(
            plain(&render(&app, 120, 40))
                .join("")
                .contains("bar 0-10 N")
        );
    }

    // The operator's --max-tension-n, rounded up to 1, 2 or 5 x 10^k.
    let scaled = |max: f64| {
        let options = cablescope::tui::AppOptions {
            log_dir: dir.path().to_path_buf(),
            profiles_dir: dir.path().join("none"),
            max_tension_n: Some(max),
            ..Default::default()
        };
        let mut app = support::app_with("single-3", options);
        fill(&mut app, &["9.17", "-4.48", "-4.34"]);
        press(&mut app, KeyCode::Enter);
        app
    };
    assert_eq!(scaled(3.2).tension_scale_n(), 5.0);
    assert_eq!(scaled(20.0).tension_scale_n(), 20.0);
    // T1 = 4.952 N above a 2 N scale: a full bar with the overflow mark, beside its number.
    let app = scaled(1.5);
    assert_eq!(app.tension_scale_n(), 2.0);
    let lines = plain(&render(&app, 120, 40));
    let t1 = lines.iter().find(|l| l.contains("│ T1")).unwrap();
    assert!(t1.contains("4.952") && t1.contains("█▶"), "{t1}");
    let t3 = lines.iter().find(|l| l.contains("│ T3")).unwrap();
    assert!(!t3.contains('▶'), "{t3}");
}

#[test]
fn the_history_draws_the_sd_band_and_in_ascii_a_table_of_the_selected_cable() {
    use cablescope::tui::view::Glyphs;
    let dir = TempDir::new("views-table");
    let mut app = demo_session(&dir);
    let newest = app.rows().last().unwrap().clone();
    let values = newest.values.as_ref().unwrap();
    app.glyphs = Glyphs::Ascii;
    press(&mut app, KeyCode::Esc);
    for j in 0..3 {
        let lines = plain(&render(&app, 120, 40));
        let text = lines.join("\n");
        assert!(text.contains(&format!("┌ T{} ", j + 1)), "{text}");
        assert!(text.contains(&format!("band T{} +- sd", j + 1)), "{text}");
        // The newest row first: time, tension, sd as the tables round them.
        let row = lines
            .iter()
            .position(|l| l.contains("t s") && l.contains("T N"))
            .expect(&text);
        let first = &lines[row + 1];
        assert!(
            first.contains(&format!("{:.3}", newest.meta.elapsed_s)),
            "{first}"
        );
        assert!(
            first.contains(&format!("{:.3}", values.tensions_n[j])),
            "{first}"
        );
        if let Some(sd) = values.tensions_sd_n[j] {
            assert!(first.contains(&format!("{sd:.3}")), "{first}");
        }
        press(&mut app, KeyCode::Char('c'));
    }
    // Back at T1, which has an sd on every row: the band is drawn (':' in ASCII).
    assert_eq!(app.history_cable(), 0);
    let chart_rows: Vec<String> = plain(&render(&app, 120, 40))
        .into_iter()
        .filter(|l| l.contains('│'))
        .collect();
    assert!(chart_rows.iter().any(|l| l.contains(':')), "{chart_rows:?}");
}

#[test]
fn t_clears_the_tare_and_the_next_rows_are_untared() {
    let dir = TempDir::new("views-tare");
    let mut app = streamed_session("single-3", &dir, 1);
    press(&mut app, KeyCode::Esc);
    let a = [1.0, -0.5, -0.5];
    let b = [3.0, -1.0, -2.0];
    support::tare_anyway(&mut app, 'z');
    stream_sample(&mut app, 1, &a, None);
    app.process_source(None);
    let header = |app: &App| plain(&render(app, 120, 40))[..2].join("\n");
    assert!(header(&app).contains("tared"), "{}", header(&app));

    press(&mut app, KeyCode::Char('T'));
    assert_eq!(
        app.message().unwrap().text,
        "tare unloaded cleared: the next rows are untared (the log notes it)"
    );
    assert!(!header(&app).contains("tared"), "{}", header(&app));
    let logged = app
        .messages()
        .iter()
        .any(|(_, m)| m.text.contains("cleared"));
    assert!(logged, "the message log keeps it");
    stream_sample(&mut app, 2, &b, None);
    stream_sample(&mut app, 3, &a, None);
    app.process_source(None);
    let rows = app.rows();
    let n = rows.len();
    assert_eq!(rows[n - 2].meta.note, "tare cleared");
    assert_eq!(rows[n - 2].meta.measured_mm, b, "as read: untared");
    assert_eq!(rows[n - 1].meta.note, "");
    assert_eq!(rows[n - 1].meta.measured_mm, a);

    press(&mut app, KeyCode::Char('T'));
    assert_eq!(
        app.message().unwrap().text,
        "no tare in force: the readings are untared"
    );
}
