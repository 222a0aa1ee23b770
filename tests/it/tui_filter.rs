//! Issue 24, item 5 in the app: `f` turns the filter over time on and off during a stream; the
//! actuating table then shows the filter's tension and sd and says `filtered`, the shape is
//! the equilibrium at the filtered tensions, and the log keeps `Tf1..` beside each sample's
//! own. A profile without `[filter]` says what to add. Snapshots at two sizes and every
//! width; the real binary in tmux is in `tests/e2e/tui_tmux_filter.rs`.

use crate::support::{
    self, START_UNIX_S, TempDir, app_of, filtered_profile, logs_in, press, read_csv, screen,
    start_streaming,
};
use cablescope::model::{Profile, Robot};
use cablescope::stream::demo::DemoGenerator;
use cablescope::stream::protocol::Sample;
use cablescope::stream::source::SourceEvent;
use cablescope::tui::{App, Event, LiveSpec, ProfileSource};
use crossterm::event::KeyCode;
use time::OffsetDateTime;

fn started_app(dir: &TempDir, profile: Profile) -> App {
    let name = profile.name.clone();
    let mut app = app_of(profile, ProfileSource::BuiltIn(name), dir.path());
    start_streaming(&mut app, LiveSpec::Demo { rate_hz: 50.0 });
    app
}

/// `samples` demo readings 1 ms apart (device time), from sample `from` on.
fn feed(app: &mut App, demo: &mut DemoGenerator, from: u64, samples: u64) {
    for k in from..from + samples {
        let t = k as f64 / 1000.0;
        let r = demo.reading(t);
        let received = OffsetDateTime::from_unix_timestamp(START_UNIX_S).unwrap()
            + time::Duration::milliseconds(k as i64);
        app.handle(Event::Source(SourceEvent::Sample {
            received,
            line_no: k + 1,
            sample: Sample {
                device_time: Some(t),
                values: r.measured_mm.clone(),
                received_each: Vec::new(),
            },
            applied_n: Some(r.tensions_n.clone()),
        }));
        app.process_source(None);
    }
}

fn demo() -> DemoGenerator {
    DemoGenerator::new(Robot::from_profile(&filtered_profile()), 7)
}

#[test]
fn f_turns_the_filter_off_and_on_and_the_table_the_shape_and_the_log_follow() {
    let dir = TempDir::new("filter-app");
    let mut app = started_app(&dir, filtered_profile());
    let mut demo = demo();
    feed(&mut app, &mut demo, 0, 200);
    let shown = app.last().unwrap();
    let f = shown
        .filtered
        .clone()
        .expect("the profile's filter is on from the start");
    let shape = shown
        .filtered_shape
        .as_ref()
        .expect("the filtered shape is solved");
    // The shape is the equilibrium at the filtered tensions, not at the sample's own.
    assert_eq!(shape.eval.tensions, f.tensions_n);
    assert_ne!(shown.tip_mm(), shown.estimate.tip_mm);
    for (w, h) in [(100u16, 30u16), (140, 40)] {
        let text = screen(&app, w, h);
        assert!(
            text.contains("Actuating cables (N) · filtered"),
            "{w}x{h}\n{text}"
        );
        // The table shows the filter's T1 and sd, not the sample's own.
        let t1 = format!("{:.3}", f.tensions_n[0]);
        let line = text.lines().find(|l| l.contains(" T1 ")).unwrap();
        assert!(line.contains(&t1), "{t1} in {line}");
        let sd1 = format!("+- {:.3}", f.sd_n[0].unwrap());
        assert!(line.contains(&sd1), "{sd1} in {line}");
        // The shape's title gives the filtered shape's tip, at one decimal.
        let one = |x: f64| format!("{:.1}", (x * 10.0).round() / 10.0 + 0.0);
        let tip = shown.tip_mm();
        let said = format!(
            "tip x {} y {} z {} mm",
            one(tip[0]),
            one(tip[1]),
            one(tip[2])
        );
        assert!(text.contains(&said), "{said}: {w}x{h}\n{text}");
    }
    // At every width the actuating table says `filtered` whole in its title, never cut.
    for w in 60..=200u16 {
        let text = screen(&app, w, 40);
        let Some(top) = text
            .lines()
            .find(|l| l.contains("┌ Actuating") || l.contains("┌ filtered"))
        else {
            continue;
        };
        assert!(
            top.contains("· filtered ") || top.contains("┌ filtered (N) "),
            "{w}\n{text}"
        );
    }

    press(&mut app, KeyCode::Char('f'));
    assert!(app.message().unwrap().text.starts_with("filter off"));
    feed(&mut app, &mut demo, 200, 20);
    assert!(app.last().unwrap().filtered.is_none());
    let text = screen(&app, 100, 30);
    assert!(!text.contains("filtered"), "{text}");
    press(&mut app, KeyCode::Char('f'));
    assert!(
        app.message()
            .unwrap()
            .text
            .starts_with("filter on (a = 10 N/s^2)")
    );
    feed(&mut app, &mut demo, 220, 20);
    assert!(app.last().unwrap().filtered.is_some());

    // The log: Tf1.. on the rows filtered, empty on the 20 rows with the filter off, and the
    // filter started afresh when it came back on.
    app.finish_source("test over");
    let rows = read_csv(&logs_in(dir.path())[0]);
    assert_eq!(rows.len(), 240);
    let has = |r: &std::collections::HashMap<String, String>| !r["Tf1"].is_empty();
    assert!(rows[..200].iter().all(has));
    assert!(rows[200..220].iter().all(|r| !has(r)));
    assert!(rows[220..].iter().all(has));
    assert!(!rows[220]["filter_restart"].is_empty());
    assert_ne!(rows[199]["Tf1"], rows[199]["T1"]);
}

#[test]
fn a_profile_without_a_filter_says_what_to_add_and_keeps_its_columns() {
    let dir = TempDir::new("filter-none");
    let mut app = started_app(&dir, Profile::builtin("single-3").unwrap());
    let mut demo = demo();
    feed(&mut app, &mut demo, 0, 5);
    press(&mut app, KeyCode::Char('f'));
    let m = app.message().unwrap().text.clone();
    assert!(
        m.contains("has no [filter]: add accel_n_per_s2 = A under [filter]"),
        "{m}"
    );
    feed(&mut app, &mut demo, 5, 5);
    assert!(app.last().unwrap().filtered.is_none());
    app.finish_source("test over");
    let rows = read_csv(&logs_in(dir.path())[0]);
    assert_eq!(rows.len(), 10);
    assert!(!rows[0].contains_key("Tf1"));
}

#[test]
fn the_filtered_table_at_two_sizes() {
    let dir = TempDir::new("filter-snap");
    let mut app = started_app(&dir, filtered_profile());
    let mut demo = demo();
    feed(&mut app, &mut demo, 0, 100);
    for (w, h) in [(100u16, 30u16), (140, 40)] {
        let text = screen(&app, w, h);
        // The header's second line holds a measured solve time; the body is under test.
        let body: Vec<&str> = text.lines().skip(2).collect();
        support::snapshots().bind(|| {
            insta::assert_snapshot!(format!("tui_filter__filtered_{w}x{h}"), body.join("\n"))
        });
    }
}
