//! Drawing: `draw(frame, &app)` renders the app's state: each pane (`tui::components`) in the
//! place `tui::layout` gives it, then the overlay open. It reads the state only, so any state
//! can be drawn into a test backend.

use super::components::{
    actuating, bad_lines, cables, calibration, disks, header, help, history, messages, monitor,
    quit, results, sensing, shape, status, tabs, tare,
};
use super::mode::Mode;

use super::app::App;
use super::layout::{self, Pane};
use ratatui::Frame;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::Stylize;
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Wrap};

/// The size the app needs for `app`'s profile: 80x24, or taller for robots with many cables.
pub fn min_size(app: &App) -> (u16, u16) {
    layout::min_size(&app.layout_contents())
}

/// The panes that share the right column as tabs on a `width` x `height` terminal (empty when
/// every pane has a place of its own).
pub fn tabs(app: &App, width: u16, height: u16) -> Vec<Pane> {
    layout::tabs(&app.layout_contents(), width, height)
}

/// Draws the whole screen.
pub fn draw(frame: &mut Frame, app: &App) {
    let area = frame.area();
    let (min_w, min_h) = min_size(app);
    if area.width < min_w || area.height < min_h {
        too_small(frame, area, (min_w, min_h));
        return;
    }
    let contents = app.layout_contents();
    let [header_area, body, message_area, help_area] = layout::chrome(area, &contents);
    header::draw(frame, header_area, app);
    let plan = layout::plan(body, &contents);
    sensing::draw(frame, plan.sensing, app);
    sensing::draw_others(frame, plan.others, app);
    actuating::draw(frame, plan.actuating, app);
    cables::draw_note(frame, plan.note, app);
    for &(pane, rect) in &plan.panes {
        match pane {
            Pane::Shape => shape::draw(frame, rect, app),
            Pane::Top => shape::draw_top(frame, rect, app),
            Pane::Disks => disks::draw(frame, rect, app),
            Pane::History => history::draw(frame, rect, app),
        }
    }
    if let Some((bar, tabs)) = &plan.tabs {
        let active = plan
            .panes
            .iter()
            .rev()
            .map(|(p, _)| *p)
            .find(|p| tabs.contains(p));
        tabs::draw(frame, *bar, tabs, active);
    }
    status::draw_message(frame, message_area, app);
    status::draw_help_bar(frame, help_area, app);
    overlay(frame, area, app);
}

/// The overlay open, if one is, over the whole screen.
fn overlay(frame: &mut Frame, area: Rect, app: &App) {
    match app.mode() {
        Mode::Normal => {}
        Mode::Help => help::draw(frame, area, app),
        Mode::Profiles(p) => p.draw(frame, area),
        Mode::Slack(p) => p.draw(frame, area),
        Mode::Export(prompt) => prompt.draw(frame, area),
        Mode::ProfilePath(prompt) => prompt.draw(frame, area),
        Mode::Ports(prompt) => prompt.draw(frame, area),
        Mode::Send(prompt) => {
            let live = app.live();
            prompt.draw(frame, area, |k| {
                live.map_or([None, None], |l| l.modem_lines(k))
            })
        }
        Mode::BadLines => bad_lines::draw(frame, area, app),
        Mode::Messages(up) => messages::draw(frame, area, app, *up),
        Mode::Monitor(up) => monitor::draw(frame, area, app, *up),
        Mode::ConfirmQuit => quit::draw(frame, area, app),
        Mode::ConfirmTare(kind, why) => tare::draw(frame, area, *kind, why),
        Mode::Results(k) => results::draw(frame, area, app, *k),
        Mode::Noise(prompt) => prompt.draw(frame, area),
        Mode::Driven(prompt) => prompt.draw(frame, area),
        Mode::CalibrateSetup(picker) => picker.draw(frame, area),
        Mode::Calibration => calibration::draw(frame, area, app),
    }
}

fn too_small(frame: &mut Frame, area: Rect, (w, h): (u16, u16)) {
    let text = vec![
        Line::from("enlarge the window".bold()),
        Line::from(format!(
            "cablescope needs {w}x{h}; this terminal is {}x{}",
            area.width, area.height
        )),
        Line::from("Ctrl-C quits"),
    ];
    let top = area.height.saturating_sub(3) / 2;
    let [_, middle] = Layout::vertical([Constraint::Length(top), Constraint::Fill(1)]).areas(area);
    frame.render_widget(
        Paragraph::new(text)
            .alignment(Alignment::Center)
            .wrap(Wrap { trim: true }),
        middle,
    );
}
