//! Windows over the main screen: the help, the profile and slack pickers, the export prompt.

use super::super::app::App;
use super::super::commands::{COMMAND_KEYS, REPLAY_KEYS};
use super::super::fields;
use super::super::keys::KeyHint;
use super::super::message::{Level, MESSAGES_KEPT};
use super::super::mode::Mode;
use super::driven::DrivenPrompt;
use super::export::{self, ExportPrompt};
use super::fit_picker::FitPicker;
use super::noise::{Field as NoiseField, NoisePrompt};
use super::picker::{self, Picker};
use super::ports::{PortField, PortPrompt};
use super::widgets::title;
use crate::session::ExportFilter;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Position, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, List, ListItem, ListState, Paragraph};

pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    match app.mode() {
        Mode::Normal => {}
        Mode::Help => help(frame, area, app),
        Mode::Profiles(p) => list(frame, area, p),
        Mode::Slack(p) => list(frame, area, p),
        Mode::Export(prompt) => export_prompt(frame, area, prompt),
        Mode::Ports(prompt) => port_prompt(frame, area, prompt),
        Mode::BadLines => bad_lines(frame, area, app),
        Mode::Messages(up) => messages(frame, area, app, *up),
        Mode::ConfirmQuit => confirm_quit(frame, area, app),
        Mode::Results(k) => results(frame, area, app, *k),
        Mode::Noise(prompt) => noise_prompt(frame, area, prompt),
        Mode::Driven(prompt) => driven_prompt(frame, area, prompt),
        Mode::CalibrateSetup(picker) => fit_picker(frame, area, picker),
        Mode::Calibration => calibration(frame, area, app),
    }
}

/// A cleared window over most of `area`, and its block with `heading` and the closing keys.
fn large_window(
    frame: &mut Frame,
    area: Rect,
    heading: &str,
    keys: &'static str,
) -> (Rect, Block<'static>) {
    let width = area.width.saturating_sub(4).max(60);
    let rect = centered(area, width, area.height.saturating_sub(2));
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title(heading))
        .title_bottom(Line::from(keys).right_aligned());
    (rect, block)
}

/// `r`: the session's rows, newest first, the highlighted one kept in view.
fn results(frame: &mut Frame, area: Rect, app: &App, selected: usize) {
    let rows = app.rows();
    let heading = format!("Results ({} rows, newest first)", rows.len());
    let (rect, block) = large_window(frame, area, &heading, " Enter shows it  r or Esc closes ");
    let items: Vec<ListItem> = rows
        .iter()
        .rev()
        .enumerate()
        .map(|(k, r)| {
            let number = app.row_number(k).unwrap_or(0);
            let time = r
                .meta
                .timestamp
                .to_offset(time::UtcOffset::UTC)
                .format(time::macros::format_description!(
                    "[hour]:[minute]:[second]"
                ))
                .unwrap_or_default();
            let tensions = r.values.as_ref().map_or_else(
                || "-".to_string(),
                |v| {
                    v.tensions_n
                        .iter()
                        .map(|t| format!("{t:.3}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                },
            );
            let style = match r.status.as_str() {
                "converged" => Style::new(),
                "poor fit" => Style::new().fg(Color::Yellow),
                _ => Style::new().fg(Color::Red),
            };
            let mut spans = vec![
                Span::raw(format!("{number:>6}  {time}  ")),
                Span::styled(format!("{:<10} ", r.status), style),
                Span::raw(format!("T {tensions}")),
            ];
            if !r.meta.note.is_empty() {
                spans.push(Span::styled(
                    format!("  {}", r.meta.note),
                    Style::new().fg(Color::Cyan),
                ));
            }
            ListItem::new(Line::from(spans))
        })
        .collect();
    if items.is_empty() {
        let text = Paragraph::new("no rows in this session yet").fg(Color::DarkGray);
        frame.render_widget(text.block(block), rect);
        return;
    }
    let widget = List::new(items)
        .block(block)
        .highlight_style(Style::new().bold().reversed());
    let mut state = ListState::default().with_selected(Some(selected));
    frame.render_stateful_widget(widget, rect, &mut state);
}

/// `m`: the last messages with their times, the newest at the bottom, wrapped.
fn messages(frame: &mut Frame, area: Rect, app: &App, up: usize) {
    let log = app.messages();
    let heading = format!("Messages ({} of the last {MESSAGES_KEPT})", log.len());
    let (rect, block) = large_window(frame, area, &heading, " ↑/↓ scroll  m or Esc closes ");
    let inner = block.inner(rect);
    let width = usize::from(inner.width).max(1);
    // The newest `up` messages are scrolled off the bottom; the others fill from the bottom.
    let mut lines: Vec<Line> = Vec::new();
    for (at, m) in log.iter().rev().skip(up) {
        let time = at
            .to_offset(time::UtcOffset::UTC)
            .format(time::macros::format_description!(
                "[hour]:[minute]:[second]"
            ))
            .unwrap_or_default();
        let style = match m.level {
            Level::Info => Style::new(),
            Level::Warning => Style::new().fg(Color::Yellow),
            Level::Error => Style::new().fg(Color::Red).bold(),
        };
        let text = format!("{time}  {}", m.text);
        let mut rows: Vec<Line> = wrap(&text, width)
            .into_iter()
            .map(|r| Line::from(Span::styled(r, style)))
            .collect();
        rows.reverse();
        lines.extend(rows);
        if lines.len() >= usize::from(inner.height) {
            break;
        }
    }
    lines.truncate(usize::from(inner.height));
    lines.reverse();
    if lines.is_empty() {
        lines.push(Line::from("no messages yet").fg(Color::DarkGray));
    }
    frame.render_widget(Paragraph::new(lines).block(block), rect);
}

/// `text` in lines of at most `width` characters, broken at spaces where one is near.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let needed = line.chars().count() + usize::from(!line.is_empty()) + word.chars().count();
        if needed > width && !line.is_empty() {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
        while line.chars().count() > width {
            let head: String = line.chars().take(width).collect();
            line = line.chars().skip(width).collect();
            lines.push(head);
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

/// `q` with rows that reached no file.
fn confirm_quit(frame: &mut Frame, area: Rect, app: &App) {
    let rect = centered(area, 64, 7);
    frame.render_widget(Clear, rect);
    let block = Block::bordered().title(title("Quit?"));
    let lines = vec![
        Line::from(format!(
            "{} rows of this session are in memory only: the log was not written.",
            app.rows().len()
        ))
        .fg(Color::Yellow),
        Line::from(""),
        Line::from("y quits and loses them · e exports them first · Esc stays"),
    ];
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: true })
            .block(block),
        rect,
    );
}

/// A `width` x `height` rectangle in the middle of `area`, never larger than it.
fn centered(area: Rect, width: u16, height: u16) -> Rect {
    let w = width.min(area.width);
    let h = height.min(area.height);
    Rect::new(
        area.x + (area.width - w) / 2,
        area.y + (area.height - h) / 2,
        w,
        h,
    )
}

fn key_lines(heading: &'static str, keys: &'static [KeyHint]) -> Vec<Line<'static>> {
    let mut lines = vec![Line::from(heading).bold().yellow()];
    lines.extend(keys.iter().map(|k| {
        Line::from(vec![
            Span::styled(format!("{:>8} ", k.key), Style::new().fg(Color::Cyan)),
            Span::raw(k.action),
        ])
    }));
    lines
}

fn help(frame: &mut Frame, area: Rect, app: &App) {
    // The notes below the keys show where they fit whole (not at 80x24).
    let rect = centered(area, 78, area.height.saturating_sub(2).min(29));
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title("Help"))
        .title_bottom(Line::from(" ? or Esc closes ").right_aligned());
    let inner = block.inner(rect);
    frame.render_widget(block, rect);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Fill(1)]).areas(inner);

    // Every key outside the fields is listed: those the right column has no room for go on
    // in the left one, below the fields' keys; the pickers' and the export prompt's keys
    // (in their help bars too) follow where they fit.
    let rows = usize::from(right.height);
    // While a replay runs, its keys come first (the replay helper's hook).
    let mut r = if app.replaying() {
        key_lines("Replay", REPLAY_KEYS)
    } else {
        Vec::new()
    };
    r.extend(key_lines("Outside the fields", COMMAND_KEYS));
    let rest = if r.len() > rows {
        let mut rest = vec![Line::from("Outside the fields (more)").bold().yellow()];
        rest.extend(r.split_off(rows));
        rest
    } else {
        Vec::new()
    };
    let mut l = key_lines("In the fields", fields::KEYS);
    l.extend(rest);
    for more in [
        key_lines("Pickers (p, a)", picker::KEYS),
        key_lines("Export prompt (e)", export::KEYS),
    ] {
        if l.len() + more.len() <= rows {
            l.extend(more);
        }
    }
    // The notes go below the keys, each whole in the first column with room for it (none at
    // 80x24): how the readings are entered first.
    for notes in [ENTRY_NOTES, LOG_NOTES] {
        let column = if l.len() + 1 + notes.len() <= rows {
            &mut l
        } else if r.len() + 1 + notes.len() <= rows {
            &mut r
        } else {
            continue;
        };
        column.push(Line::from(""));
        column.extend(notes.iter().map(|t| Line::from(*t).fg(Color::Gray)));
    }
    frame.render_widget(Paragraph::new(l), left);
    frame.render_widget(Paragraph::new(r), right);
}

/// How the readings are entered, by hand or by a caliper in keyboard mode (lines of at most
/// 38 columns, the width of a help column).
const ENTRY_NOTES: &[&str] = &[
    "Enter/Tab on a reading (a caliper's;",
    "CR LF counts once) goes on to the",
    "next empty d, and estimates after the",
    "last. The row's readings then stay,",
    "selected: each new one replaces one,",
    "so no old reading joins a new row.",
];

/// What Enter writes, and the stream's rows.
const LOG_NOTES: &[&str] = &[
    "Enter logs one row, on disk before",
    "it is shown; ! marks a bad field.",
    "error = estimate - applied (N).",
    "A stream logs every sample it gets;",
    "a note typed while streaming marks",
    "the next streamed row.",
];

fn list<T>(frame: &mut Frame, area: Rect, picker: &Picker<T>) {
    let height = u16::try_from(picker.items.len())
        .unwrap_or(u16::MAX)
        .saturating_add(2);
    let rect = centered(area, 64, height.min(area.height.saturating_sub(4)));
    frame.render_widget(Clear, rect);
    let items: Vec<ListItem> = picker
        .labels()
        .map(|l| ListItem::new(l.to_string()))
        .collect();
    let block = Block::bordered()
        .title(title(&picker.title))
        .title_bottom(Line::from(" ↑/↓ choose  Enter select  Esc cancel ").right_aligned());
    let widget = List::new(items)
        .block(block)
        .highlight_symbol("> ")
        .highlight_style(Style::new().fg(Color::Black).bg(Color::Yellow));
    let mut state = ListState::default().with_selected(Some(picker.selected));
    frame.render_stateful_widget(widget, rect, &mut state);
}

/// `k`: the fitted parameters before and after with their sd, the fit before and after, the
/// warnings, and where Enter writes the profile.
fn calibration(frame: &mut Frame, area: Rect, app: &App) {
    let Some(c) = app.calibrated() else {
        calibration_progress(frame, area, app);
        return;
    };
    let cal = &c.calibration;
    let (rect, block) = large_window(
        frame,
        area,
        &format!("Calibration from {} rows", cal.rows),
        if c.confirm {
            " y/Enter use it anyway  Esc closes "
        } else {
            " Enter writes the profile and uses it  Esc closes "
        },
    );
    let mut lines = vec![
        Line::from(format!(
            "{:<22} {:>12} {:>12} {:>10}",
            "parameter", "before", "after", "sd"
        ))
        .fg(Color::DarkGray),
    ];
    for p in &cal.parameters {
        let line = Line::from(format!(
            "{:<22} {:>12.5} {:>12.5} {:>10.5}{}",
            p.key,
            p.before,
            p.after,
            p.sd,
            if p.determined { "" } else { "  not determined" }
        ));
        lines.push(if p.determined {
            line
        } else {
            line.fg(Color::Yellow)
        });
    }
    lines.push(Line::from(""));
    for (label, q) in [("before", &cal.before), ("after", &cal.after)] {
        lines.push(Line::from(format!(
            "{label:<7} chi2 {:.1} / {} dof ({:.2} per dof)",
            q.chi2, q.dof, q.chi2_per_dof
        )));
    }
    let m = &cal.model_error;
    let mm = crate::estimate::short_mm;
    lines.push(Line::from(if m.model_error_mm > 0.0 {
        format!(
            "model error {} mm (95 %: {}-{} mm), written as model_error_mm",
            mm(m.model_error_mm),
            mm(m.low_mm),
            mm(m.high_mm)
        )
    } else {
        format!(
            "model error 0: the noise explains what is left (at most {} mm)",
            mm(m.high_mm)
        )
    }));
    if let Some(cv) = &cal.cross_validation {
        let cover = |e: &crate::estimate::calibrate::TensionErrors| {
            if e.driven == 0 {
                "-".to_string()
            } else {
                format!("{} of {}", e.covered, e.driven)
            }
        };
        lines.push(Line::from(format!(
            "{} folds: p95 error {:.3} -> {:.3} N; inside the 95 % interval {} -> {}",
            cv.folds,
            cv.uncalibrated.p95_n,
            cv.calibrated.p95_n,
            cover(&cv.uncalibrated),
            cover(&cv.calibrated)
        )));
    }
    for w in &cal.warnings {
        lines.push(Line::from(format!("! {}", w.message)).fg(Color::Yellow));
    }
    lines.push(Line::from(""));
    if c.confirm {
        lines.push(
            Line::from(format!(
                "{} not determined: y or Enter writes {} and uses it anyway",
                c.undetermined().join(", "),
                c.path.display()
            ))
            .fg(Color::Yellow)
            .bold(),
        );
    } else {
        lines.push(Line::from(format!("Enter writes {}", c.path.display())).fg(Color::Cyan));
    }
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: false })
            .block(block),
        rect,
    );
}

/// `k` while the calibration runs (the replay helper's hook): its rows, the fit's iteration
/// and chi2, the folds done.
fn calibration_progress(frame: &mut Frame, area: Rect, app: &App) {
    let Some(run) = app.calibrating() else {
        return;
    };
    let rect = centered(area, 60, 8);
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title(&format!("Calibrating from {} rows", run.rows)))
        .title_bottom(Line::from(" Esc cancels ").right_aligned());
    let step = match run.step {
        Some((0, chi2)) => format!("fit: chi2 {chi2:.4e} at the start"),
        Some((iteration, chi2)) => format!("fit: iteration {iteration}, chi2 {chi2:.4e}"),
        None => "fit: solving the rows at the start values".to_string(),
    };
    let fits = match run.fits {
        Some((done, total)) if done < total => {
            format!("fits done {done} of {total} (then cross-validation folds)")
        }
        Some((done, total)) => format!("fits done {done} of {total}"),
        None => "the full fit first, then the cross-validation folds".to_string(),
    };
    let lines = vec![
        Line::from(step),
        Line::from(fits).fg(Color::DarkGray),
        Line::from(""),
        Line::from("streamed rows go on being logged meanwhile").fg(Color::DarkGray),
    ];
    frame.render_widget(Paragraph::new(lines).block(block), rect);
}

/// `n`: the noise and the model error of the readings, each with the value in use; the field
/// with the keys underlined, marked red with the reason when Enter refused it.
fn noise_prompt(frame: &mut Frame, area: Rect, prompt: &NoisePrompt) {
    let rect = centered(area, 64, 10);
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title("Readings: noise and model error (mm)"))
        .title_bottom(Line::from(" Tab field  Enter apply  Esc cancel ").right_aligned());
    let inner = block.inner(rect);
    // "model error " is the longer label: both fields start after it.
    let label_width = 12;
    let room = usize::from(inner.width).saturating_sub(label_width + 2);
    let shown = |text: &str| -> String {
        let chars: Vec<char> = text.chars().collect();
        chars[chars.len().saturating_sub(room)..].iter().collect()
    };
    let field = |text: &str, focused: bool| {
        let visible = shown(text);
        let padded = format!("{visible:<10}");
        match (focused, prompt.error.is_some()) {
            (true, true) => Span::styled(padded, Style::new().fg(Color::White).bg(Color::Red)),
            (true, false) => Span::raw(padded).underlined(),
            (false, _) => Span::raw(padded).fg(Color::Gray),
        }
    };
    let row = |label: &str, text: &str, focused: bool, in_use: &str| {
        Line::from(vec![
            Span::raw(format!("{label:<label_width$}")),
            field(text, focused),
            Span::raw(" in use ").fg(Color::DarkGray),
            Span::raw(in_use.to_string()).fg(Color::DarkGray),
        ])
    };
    let on_noise = prompt.focus == NoiseField::Noise;
    let mut lines = vec![
        Line::from("sigma^2 = noise^2 + model error^2; empty: the profile's.").fg(Color::Gray),
        Line::from(""),
        row("noise", &prompt.text, on_noise, &prompt.noise_in_use),
        row(
            "model error",
            &prompt.model_error,
            !on_noise,
            &prompt.model_error_in_use,
        ),
    ];
    if let Some(e) = &prompt.error {
        lines.push(Line::from(""));
        lines.push(Line::from(format!("! {e}")).fg(Color::Red).bold());
    }
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: false })
            .block(block),
        rect,
    );
    let (text, line) = if on_noise {
        (&prompt.text, 2)
    } else {
        (&prompt.model_error, 3)
    };
    let x = inner.x + u16::try_from(label_width + shown(text).chars().count()).unwrap_or(0);
    let pos = Position::new(x, inner.y + line);
    if inner.contains(pos) {
        frame.set_cursor_position(pos);
    }
}

/// `d`: the driven cables, marked red with the reason when Enter refused them.
fn driven_prompt(frame: &mut Frame, area: Rect, prompt: &DrivenPrompt) {
    let rect = centered(area, 64, 9);
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title("Driven cables"))
        .title_bottom(Line::from(" Enter apply  Esc cancel ").right_aligned());
    let inner = block.inner(rect);
    let room = usize::from(inner.width).saturating_sub(8);
    let chars: Vec<char> = prompt.text.chars().collect();
    let visible: String = chars[chars.len().saturating_sub(room)..].iter().collect();
    let field = if prompt.error.is_some() {
        Span::styled(
            visible.clone(),
            Style::new().fg(Color::White).bg(Color::Red),
        )
    } else {
        Span::raw(visible.clone()).underlined()
    };
    let lines = vec![
        Line::from("Only these pull, the others held at zero; empty: automatic.").fg(Color::Gray),
        Line::from(""),
        Line::from(vec![Span::raw("cable "), field]),
    ];
    let error = prompt.error.as_ref().map(|e| format!("! {e}"));
    typed_prompt(frame, rect, block, lines, error, &visible);
}

/// `k` first: which parameters to fit, checked off.
fn fit_picker(frame: &mut Frame, area: Rect, picker: &FitPicker) {
    let rect = centered(area, 68, 14);
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title(&format!(
            "Calibrate from {} rows ({} readings)",
            picker.rows, picker.readings
        )))
        .title_bottom(Line::from(" space fit  Enter calibrate  Esc cancel ").right_aligned());
    let mut lines: Vec<Line> = picker
        .lines()
        .into_iter()
        .enumerate()
        .map(|(i, l)| {
            if i == picker.selected {
                Line::from(format!("> {l}"))
                    .fg(Color::Black)
                    .bg(Color::Yellow)
            } else {
                Line::from(format!("  {l}"))
            }
        })
        .collect();
    lines.push(Line::from(""));
    lines.push(
        Line::from(if picker.chosen.is_empty() {
            "nothing checked: the model error alone"
        } else {
            "and the model error the parameters leave"
        })
        .fg(Color::Gray),
    );
    frame.render_widget(Paragraph::new(lines).block(block), rect);
}

/// A one-field prompt's body in `block` at `rect`: `lines`, the error (red) under them, and
/// the cursor after `visible`, the shown part of the field typed on the third line.
fn typed_prompt(
    frame: &mut Frame,
    rect: Rect,
    block: Block,
    mut lines: Vec<Line>,
    error: Option<String>,
    visible: &str,
) {
    let inner = block.inner(rect);
    if let Some(e) = error {
        lines.push(Line::from(""));
        lines.push(Line::from(e).fg(Color::Red).bold());
    }
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: false })
            .block(block),
        rect,
    );
    let x = inner.x + 6 + u16::try_from(visible.chars().count()).unwrap_or(0);
    let pos = Position::new(x, inner.y + 2);
    if inner.contains(pos) {
        frame.set_cursor_position(pos);
    }
}

fn export_prompt(frame: &mut Frame, area: Rect, prompt: &ExportPrompt) {
    let rect = centered(area, 76, 9);
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title("Export the session to CSV"))
        .title_bottom(Line::from(" Tab rows  Enter write  Esc cancel ").right_aligned());
    let inner = block.inner(rect);
    let choice = |f: ExportFilter| {
        let mark = if prompt.filter == f { "(*)" } else { "( )" };
        format!("{mark} {}", f.label())
    };
    let room = usize::from(inner.width).saturating_sub(8);
    let chars: Vec<char> = prompt.path.chars().collect();
    let visible: String = chars[chars.len().saturating_sub(room)..].iter().collect();
    let lines = vec![
        Line::from("The file must not exist yet; the session log itself is untouched.")
            .fg(Color::Gray),
        Line::from(""),
        Line::from(vec![
            Span::raw("path  "),
            Span::raw(visible.clone()).underlined(),
        ]),
        Line::from(format!(
            "rows  {}   {}",
            choice(ExportFilter::All),
            choice(ExportFilter::WithNote)
        )),
    ];
    typed_prompt(frame, rect, block, lines, prompt.error.clone(), &visible);
}

/// `s`: the listed ports, the path and the baud rate.
fn port_prompt(frame: &mut Frame, area: Rect, prompt: &PortPrompt) {
    let listed = u16::try_from(prompt.ports.len().clamp(1, 8)).unwrap_or(8);
    let rect = centered(area, 64, listed + 8);
    frame.render_widget(Clear, rect);
    let block = Block::bordered().title(title("Serial port")).title_bottom(
        Line::from(" ↑/↓ port  Tab path/baud  Enter connect  Esc cancel ").right_aligned(),
    );
    let inner = block.inner(rect);
    let mut lines: Vec<Line> = Vec::new();
    if prompt.ports.is_empty() {
        let why = prompt
            .list_error
            .as_deref()
            .map_or_else(String::new, |e| format!(" ({e})"));
        lines.push(Line::from(format!("no serial ports found{why}: type a path")).fg(Color::Gray));
    }
    let first = prompt
        .selected
        .unwrap_or(0)
        .saturating_sub(usize::from(listed) - 1);
    for (k, port) in prompt
        .ports
        .iter()
        .enumerate()
        .skip(first)
        .take(usize::from(listed))
    {
        lines.push(if prompt.selected == Some(k) {
            Line::from(format!("> {port}"))
                .fg(Color::Black)
                .bg(Color::Yellow)
        } else {
            Line::from(format!("  {port}"))
        });
    }
    lines.push(Line::from(""));
    let field = |label: &'static str, text: &str, on: bool| {
        let style = if on {
            Style::new().underlined().bold()
        } else {
            Style::new()
        };
        Line::from(vec![
            Span::raw(label),
            Span::styled(text.to_string(), style),
        ])
    };
    lines.push(field(
        "path  ",
        &prompt.path,
        prompt.field == PortField::Path,
    ));
    lines.push(field(
        "baud  ",
        &prompt.baud,
        prompt.field == PortField::Baud,
    ));
    if let Some(e) = &prompt.error {
        lines.push(Line::from(e.clone()).fg(Color::Red));
    }
    let cursor_row = lines.len() - if prompt.error.is_some() { 3 } else { 2 };
    let (text, row) = match prompt.field {
        PortField::Path => (&prompt.path, cursor_row),
        PortField::Baud => (&prompt.baud, cursor_row + 1),
    };
    frame.render_widget(Paragraph::new(lines).block(block), rect);
    let x = inner.x + 6 + u16::try_from(text.chars().count()).unwrap_or(0);
    let pos = Position::new(x, inner.y + u16::try_from(row).unwrap_or(0));
    if inner.contains(pos) {
        frame.set_cursor_position(pos);
    }
}

/// `w`: the last bad lines of the stream and where all of them are written.
fn bad_lines(frame: &mut Frame, area: Rect, app: &App) {
    let rect = centered(area, 76, 10);
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title("Bad lines"))
        .title_bottom(Line::from(" w or Esc closes ").right_aligned());
    let mut lines: Vec<Line> = Vec::new();
    match app.live() {
        None => lines.push(Line::from(
            "no stream: start with --demo or --port, or press s",
        )),
        Some(live) => {
            let file = live
                .errors_log_path()
                .map_or_else(|| "none yet".to_string(), |p| p.display().to_string());
            lines.push(
                Line::from(format!("{} bad lines; every one is in", live.bad_lines()))
                    .fg(Color::Gray),
            );
            lines.push(Line::from(file).fg(Color::Gray));
            if let Some(e) = live.errors_log_error() {
                lines.push(Line::from(format!("NOT WRITTEN: {e}")).fg(Color::Red));
            }
            lines.extend(
                live.recent_bad()
                    .map(|b| Line::from(format!("line {}: {}", b.line_no, b.error))),
            );
        }
    }
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(ratatui::widgets::Wrap { trim: false })
            .block(block),
        rect,
    );
}
