//! The calibration overlay (`k`): the calibration's progress while it runs (Esc cancels it),
//! then the parameters before and after, the fit and where Enter writes the profile (asking
//! first when a parameter is not determined).

use super::super::app::App;
use super::super::keys::{ENTER, ESC, KeyRow, KeyTable, char};
use super::widgets::title;
use super::window::{centered, large_window};
use crate::tui::message::count;
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Stylize};
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, Paragraph};

/// What a key of the overlay does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CalibrationAction {
    /// Nothing: the overlay stays as it is.
    Stay,
    /// Stop the running calibration (its result is discarded).
    Cancel,
    /// Write the calibrated profile and use it (or first ask, when a parameter is not
    /// determined).
    Write,
    /// Close the result, nothing written.
    Close,
}

/// The keys while the calibration runs.
pub const RUNNING_KEYS: KeyTable<CalibrationAction> = KeyTable {
    shown: &[KeyRow::new(
        "Esc",
        "cancel (result discarded)",
        &[(ESC, CalibrationAction::Cancel)],
    )],
    unlisted: &[
        (char('k'), CalibrationAction::Cancel),
        (char('q'), CalibrationAction::Cancel),
    ],
};

/// The keys of the result.
pub const RESULT_KEYS: KeyTable<CalibrationAction> = KeyTable {
    shown: &[
        KeyRow::new(
            "Enter",
            "write the profile and use it",
            &[(ENTER, CalibrationAction::Write)],
        ),
        KeyRow::new("Esc", "close", &[(ESC, CalibrationAction::Close)]),
    ],
    unlisted: &[
        (char('y'), CalibrationAction::Write),
        (char('k'), CalibrationAction::Close),
        (char('q'), CalibrationAction::Close),
    ],
};

/// The keys of the result when a parameter is not determined and Enter asked first.
pub const CONFIRM_KEYS: KeyTable<CalibrationAction> = KeyTable {
    shown: &[
        KeyRow::new(
            "y/Enter",
            "write and use it anyway",
            &[
                (char('y'), CalibrationAction::Write),
                (ENTER, CalibrationAction::Write),
            ],
        ),
        KeyRow::new(
            "Esc",
            "close, nothing written",
            &[(ESC, CalibrationAction::Close)],
        ),
    ],
    unlisted: &[
        (char('k'), CalibrationAction::Close),
        (char('q'), CalibrationAction::Close),
    ],
};

/// The keys the overlay takes now: while running, of the result, or of its question.
pub fn keys(app: &App) -> &'static KeyTable<CalibrationAction> {
    if app.calibrating().is_some() {
        &RUNNING_KEYS
    } else if app.calibrated().is_some_and(|c| c.confirm) {
        &CONFIRM_KEYS
    } else {
        &RESULT_KEYS
    }
}

/// The overlay's answer to `key`.
pub fn key(app: &App, key: KeyEvent) -> CalibrationAction {
    keys(app).command(key).unwrap_or(CalibrationAction::Stay)
}

/// `k`: the fitted parameters before and after with their sd, the fit before and after, the
/// warnings, and where Enter writes the profile.
pub fn draw(frame: &mut Frame, area: Rect, app: &App) {
    let Some(c) = app.calibrated() else {
        progress(frame, area, app);
        return;
    };
    let cal = &c.calibration;
    let (rect, block) = large_window(
        frame,
        area,
        &format!("Calibration from {}", count(cal.rows, "row")),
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
fn progress(frame: &mut Frame, area: Rect, app: &App) {
    let Some(run) = app.calibrating() else {
        return;
    };
    let rect = centered(area, 60, 8);
    frame.render_widget(Clear, rect);
    let block = Block::bordered()
        .title(title(&format!(
            "Calibrating from {}",
            count(run.rows, "row")
        )))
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
