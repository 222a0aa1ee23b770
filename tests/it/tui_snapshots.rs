//! Snapshots of the bench app's screens (ratatui TestBackend + insta), deterministic through a
//! test clock: the main screen after the single-3 estimate for (9.17, -4.48, -4.34) mm at
//! 80x24 and 120x40, the help overlay, and the small-terminal message.

use crate::support::{self, TempDir, app, fill, press};
use cablescope::tui::{App, draw};
use crossterm::event::KeyCode;
use ratatui::Terminal;
use ratatui::backend::TestBackend;

fn screen(app: &App, width: u16, height: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
    terminal.draw(|f| draw(f, app)).unwrap();
    terminal.backend().to_string()
}

/// single-3 after one estimate of (9.17, -4.48, -4.34) mm.
fn estimated(dir: &TempDir) -> App {
    let mut app = app("single-3", dir.path());
    fill(&mut app, &["9.17", "-4.48", "-4.34"]);
    press(&mut app, KeyCode::Enter);
    assert!(app.last().is_some(), "{:?}", app.message());
    app
}

#[test]
fn main_screen_80x24_after_the_single_3_estimate() {
    let dir = TempDir::new("snap80");
    let text = screen(&estimated(&dir), 80, 24);
    support::snapshots().bind(|| {
        insta::assert_snapshot!(
            "tui_snapshots__main_screen_80x24_after_the_single_3_estimate",
            text
        )
    });
}

#[test]
fn main_screen_120x40_after_the_single_3_estimate() {
    let dir = TempDir::new("snap120");
    let text = screen(&estimated(&dir), 120, 40);
    support::snapshots().bind(|| {
        insta::assert_snapshot!(
            "tui_snapshots__main_screen_120x40_after_the_single_3_estimate",
            text
        )
    });
}

#[test]
fn help_overlay_80x24() {
    let dir = TempDir::new("snaphelp");
    let mut app = estimated(&dir);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('?'));
    let text = screen(&app, 80, 24);
    // Every key outside the fields is listed, even at 80x24.
    for k in cablescope::tui::commands::COMMAND_KEYS {
        assert!(
            text.contains(&format!("{} {}", k.key, k.action)),
            "{} {}\n{text}",
            k.key,
            k.action
        );
    }
    support::snapshots()
        .bind(|| insta::assert_snapshot!("tui_snapshots__help_overlay_80x24", text));
}

#[test]
fn help_overlay_120x40_says_how_the_fields_take_a_caliper_s_readings() {
    let dir = TempDir::new("snaphelp120");
    let mut app = estimated(&dir);
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('?'));
    let text = screen(&app, 120, 40);
    for line in [
        "Enter/Tab next empty d, or estimate",
        "Enter/Tab on a reading (a caliper's;",
        "CR LF counts once) goes on to the",
        "next empty d, and estimates after the",
        "last. The row's readings then stay,",
        "selected: each new one replaces one,",
        "so no old reading joins a new row.",
    ] {
        assert!(text.contains(line), "{line}\n{text}");
    }
}
