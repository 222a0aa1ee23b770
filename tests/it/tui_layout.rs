//! The layout stays put (issue 26): at every width from 80 to 240 and heights from 24 to 60,
//! the panes on screen are in the same places whatever the session's state (no estimate, a
//! converged fit, a poor fit with its long reason, a stream whose device went away), and the
//! side view keeps its orientation for the same reading.

use crate::support::{TempDir, app, fill, press, render, start_streaming, stream_sample};
use cablescope::stream::source::SourceEvent;
use cablescope::tui::{App, Event, LiveSpec};
use crossterm::event::KeyCode;

/// The README reading.
const README: [&str; 3] = ["9.17", "-4.48", "-4.34"];

/// single-3 with the README reading typed and estimated (a converged fit).
fn converged(dir: &TempDir) -> App {
    let mut app = app("single-3", dir.path());
    fill(&mut app, &README);
    press(&mut app, KeyCode::Enter);
    assert!(app.last().unwrap().estimate.converged());
    app
}

/// single-3 after a reading no tensions explain: a poor fit, with its long reason.
fn poor_fit(dir: &TempDir) -> App {
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["5", "5", "5"]);
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.last().unwrap().estimate.quality.label(), "poor fit");
    app
}

/// single-3 streaming the README reading three times, then the device gone.
fn disconnected(dir: &TempDir) -> App {
    let mut app = app("single-3", dir.path());
    start_streaming(&mut app, LiveSpec::Demo { rate_hz: 50.0 });
    let reading: Vec<f64> = README.iter().map(|v| v.parse().unwrap()).collect();
    for k in 0..3 {
        stream_sample(&mut app, k, &reading, None);
    }
    app.process_source(None);
    app.handle(Event::Source(SourceEvent::Disconnected(
        "demo: the device went away".into(),
    )));
    app.process_source(None);
    app
}

/// What a pane's title says it is.
fn pane_name(title: &str) -> Option<&'static str> {
    [
        ("Sensing", "sensing"),
        ("Actuating", "actuating"),
        ("filtered", "actuating"),
        ("Top view", "top"),
        ("Disks", "disks"),
        ("Tensions", "history"),
        ("(v)", "side"),
    ]
    .iter()
    .find(|(word, _)| title.contains(word))
    .map(|(_, name)| *name)
}

/// Where the panes are: each box's name and top-left corner, the tab bar's row and labels,
/// and whether the side view draws the base axis upward (`z↑` at its top left).
#[derive(Debug, PartialEq)]
struct Places {
    panes: Vec<(&'static str, u16, u16)>,
    tabs: Option<(u16, String)>,
    upright: Option<bool>,
}

fn places(app: &App, w: u16, h: u16) -> Places {
    let buf = render(app, w, h);
    let row =
        |y: u16| -> Vec<String> { (0..w).map(|x| buf[(x, y)].symbol().to_string()).collect() };
    let (mut panes, mut tabs, mut upright) = (Vec::new(), None, None);
    for y in 2..h {
        let cells = row(y);
        let line: String = cells.concat();
        if let Some(at) = line.find(" t  [") {
            let labels = line[at..].replace(['[', ']'], " ");
            tabs = Some((y, labels.split_whitespace().collect::<Vec<_>>().join(" ")));
        }
        for x in 0..w {
            if cells[usize::from(x)] != "┌" {
                continue;
            }
            let title: String = cells[usize::from(x)..].concat();
            let title = title.split('┐').next().unwrap_or_default().to_string();
            let Some(name) = pane_name(&title) else {
                continue;
            };
            panes.push((name, x, y));
            if name == "side" && y + 1 < h {
                let inside: String = row(y + 1)[usize::from(x) + 1..].concat();
                upright = Some(inside.starts_with("z↑"));
            }
        }
    }
    Places {
        panes,
        tabs,
        upright,
    }
}

#[test]
fn no_pane_moves_between_states_and_the_side_view_keeps_its_orientation() {
    let dir = TempDir::new("layout-states");
    let states = [
        ("no estimate", app("single-3", dir.path())),
        ("converged", converged(&dir)),
        ("poor fit", poor_fit(&dir)),
        ("disconnected", disconnected(&dir)),
    ];
    for h in (24..=60u16).step_by(3) {
        for w in 80..=240u16 {
            let at: Vec<Places> = states.iter().map(|(_, app)| places(app, w, h)).collect();
            let first = &at[0];
            assert!(
                first.panes.iter().any(|p| p.0 == "history") || first.tabs.is_some(),
                "{w}x{h}: the history has a place: {first:?}"
            );
            for ((name, _), p) in states.iter().zip(&at).skip(1) {
                assert_eq!(
                    (&p.panes, &p.tabs),
                    (&first.panes, &first.tabs),
                    "{w}x{h}: {name} moved a pane"
                );
            }
            // The same reading, typed or streamed: the same orientation.
            assert_eq!(
                at[1].upright, at[3].upright,
                "{w}x{h}: the side view turned"
            );
            assert!(at[1].upright.is_some(), "{w}x{h}: a side view");
        }
    }
}

/// `src/tui/scale.rs`, unit by unit.
mod scale {
    use cablescope::tui::scale::*;

    #[test]
    fn rounding_up_and_down() {
        let up = [
            (0.3, 0.5),
            (1.0, 1.0),
            (4.2, 5.0),
            (5.0, 5.0),
            (7.5, 10.0),
            (12.0, 20.0),
        ];
        for (x, want) in up {
            assert_eq!(round_up(x), want, "{x}");
        }
        let down = [
            (100.0, 100.0),
            (75.0, 50.0),
            (22.5, 20.0),
            (0.75, 0.5),
            (1.5, 1.0),
        ];
        for (x, want) in down {
            assert_eq!(round_down(x), want, "{x}");
        }
        assert_eq!(round_up(f64::NAN), 1.0);
        assert_eq!(round_down(0.0), 1.0);
    }
}

/// `src/tui/layout.rs`, unit by unit.
mod layout {
    use cablescope::tui::layout::*;
    use ratatui::layout::Rect;

    fn contents(sensing: usize, actuating: usize, disks: usize) -> Contents {
        Contents {
            sensing,
            others: 0,
            actuating,
            disks,
            view_tab: Pane::Shape,
        }
    }

    #[test]
    fn the_columns_never_shrink_as_the_window_grows() {
        for w in 80..400u16 {
            assert!(left_width(w + 1) >= left_width(w), "{w}");
            assert!(w + 1 - left_width(w + 1) >= w - left_width(w), "{w}");
        }
        assert_eq!(left_width(80), 38);
        assert_eq!(left_width(120), 48);
        assert_eq!(left_width(140), 56);
        assert_eq!(left_width(220), 56);
    }

    #[test]
    fn the_top_view_is_beside_the_side_view_from_140_columns() {
        let c = contents(3, 3, 8);
        let panes = |w| plan(Rect::new(0, 0, w, 50), &c).panes;
        assert!(panes(139).iter().all(|(p, _)| *p != Pane::Top));
        let wide = panes(140);
        let side = wide.iter().find(|(p, _)| *p == Pane::Shape).unwrap().1;
        let top = wide.iter().find(|(p, _)| *p == Pane::Top).unwrap().1;
        assert_eq!((side.y, side.height), (top.y, top.height));
        assert_eq!(side.right(), top.x);
        assert_eq!(top.right(), 140);
        assert!(side.width.abs_diff(top.width) <= 1);
    }
}
