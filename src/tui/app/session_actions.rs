//! The session's actions: writing rows to the log (opening it when the first comes), the
//! rows kept in memory, a new session, the export and switching profiles.

use super::super::components::export::ExportPrompt;
use super::super::effect::Effects;
use super::super::fields::fields_for;
use super::super::message::Level;
use super::super::mode::Mode;
use super::super::profiles::ProfileSource;
use super::{App, ROWS_KEPT, new_estimator};
use crate::estimate::SlackChoice;
use crate::session::{
    Columns, LogError, LogRow, SessionLog, export_log_file, export_rows, session_stem,
};
use crate::tui::error::{ExportError, Refused};
use std::path::{Path, PathBuf};
use time::OffsetDateTime;

impl App {
    /// Keeps `row` in memory, dropping the oldest tenth once [`ROWS_KEPT`] are held, so that
    /// hours of a fast stream keep memory flat (the log file holds every row).
    pub(super) fn keep_row(&mut self, row: LogRow) {
        if self.rows.len() >= ROWS_KEPT {
            let drop = ROWS_KEPT / 10;
            self.rows.drain(..drop);
            self.rows_dropped += drop;
        }
        let tensions = row.values.as_ref().map(|v| v.tensions_n.as_slice());
        let changes = self
            .alerts
            .on_row(&row.status, tensions, self.profile.max_tension_n);
        self.log_alerts(changes);
        self.rows.push(row);
    }

    /// Closes the log and forgets the session's rows; the next estimate opens a new file.
    pub(super) fn new_session(&mut self) {
        self.log = None;
        self.log_error = None;
        if let Some(live) = &mut self.live {
            live.new_session();
        }
        self.rows.clear();
        self.rows_dropped = 0;
        self.alerts.reset();
        self.history_inspect = Default::default();
        self.exported = (0, None);
        self.session_start = self.clock.monotonic();
    }

    /// Appends `row` to the log, opening one first when none is open.
    pub(super) fn write_row(&mut self, row: &LogRow, at: OffsetDateTime) -> Result<(), LogError> {
        let streamed = self.live.is_some();
        let result = self.open_log(at).and_then(|log| {
            if streamed {
                log.append_streamed(row)
            } else {
                log.append(row)
            }
        });
        self.log_error = result.as_ref().err().map(|e| e.to_string());
        result
    }

    /// Sends `row` (with its `estimate`) to the live feed, when there is one.
    pub(super) fn emit(&mut self, row: &LogRow, estimate: Option<&crate::estimate::Estimate>) {
        if let Some(feed) = &mut self.feed {
            let estimator = match &self.live {
                Some(live) => live.pipeline.estimator(),
                None => &self.estimator,
            };
            feed.send(row, estimate.map(|e| (estimator, e)));
        }
    }

    /// Every row logged from now on goes to `feed` too (`--emit`).
    pub fn set_feed(&mut self, feed: crate::session::Feed) {
        self.feed = Some(feed);
    }

    /// The live feed, when there is one.
    pub fn feed(&self) -> Option<&crate::session::Feed> {
        self.feed.as_ref()
    }

    /// The open log, created (named after `at`) when none is open.
    pub(super) fn open_log(&mut self, at: OffsetDateTime) -> Result<&mut SessionLog, LogError> {
        let log = match self.log.take() {
            Some(log) => log,
            None => SessionLog::create(&self.options.log_dir, at, &self.profile)?,
        };
        Ok(self.log.insert(log))
    }

    /// The open log's file name.
    pub fn log_file_name(&self) -> Option<String> {
        self.log_path()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
    }

    /// The export path offered: beside the log, named after the session; in the working
    /// folder when the log could not be written (its folder is the likely reason).
    pub(super) fn export_path(&self) -> String {
        let stem = match self.log_path().and_then(|p| p.file_stem()) {
            Some(s) => s.to_string_lossy().into_owned(),
            None => session_stem(self.clock.now_utc()),
        };
        let dir = if self.log_error.is_some() {
            std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."))
        } else {
            self.options.log_dir.clone()
        };
        free_export_path(&dir, &stem).display().to_string()
    }

    /// Rows of this session in memory only: not in the log (it could not be written) and not
    /// in the last export of every row.
    pub fn unsaved_rows(&self) -> usize {
        if self.log_error.is_none() {
            0
        } else {
            self.rows.len().saturating_sub(self.exported.0)
        }
    }

    /// The rows the last export of every row wrote, and where.
    pub fn exported(&self) -> (usize, Option<&Path>) {
        (self.exported.0, self.exported.1.as_deref())
    }

    /// `e`: the export prompt at a free default name, with the filter used last.
    pub(super) fn open_export(&mut self) {
        self.mode = Mode::Export(ExportPrompt::new(self.export_path(), self.export_filter));
    }

    /// `q`: quits, or first asks when rows of the session reached no file.
    pub(super) fn ask_to_quit(&mut self) -> Effects {
        if self.unsaved_rows() > 0 {
            self.mode = Mode::ConfirmQuit;
            Effects::none()
        } else {
            self.quit()
        }
    }

    /// Writes the export; why not, for the dialog to show.
    pub(super) fn export(&mut self, prompt: &ExportPrompt) -> Result<(), ExportError> {
        self.export_filter = prompt.filter;
        let typed = prompt.path.trim();
        if typed.is_empty() {
            return Err(Refused::NoExportPath.into());
        }
        let path = expand_home(typed);
        let columns = Columns::for_profile(&self.profile);
        // A session longer than memory is exported from its log file, which has every row.
        let result = match (&self.log, self.rows_dropped) {
            (Some(log), dropped) if dropped > 0 => {
                export_log_file(log.path(), &path, prompt.filter)
            }
            _ => export_rows(&path, &columns, &self.rows, prompt.filter, &self.profile),
        };
        match result {
            Ok(n) => {
                if prompt.filter == crate::session::ExportFilter::All {
                    self.exported = (self.rows.len(), Some(path.clone()));
                }
                let rows = if n == 1 { "row" } else { "rows" };
                self.say(
                    Level::Info,
                    format!(
                        "exported {n} {rows} ({}) to {}",
                        prompt.filter.label(),
                        path.display()
                    ),
                );
                Ok(())
            }
            Err(e) => {
                self.say(Level::Error, e.to_string());
                Err(e.into())
            }
        }
    }

    /// Loads another profile; a broken one leaves the current one in use. A stream goes on
    /// on the new profile (its source started again).
    /// The profile file at `typed` (`~/` for the home folder), when it is one that can be
    /// used; else why not, in one line.
    pub(super) fn profile_at(&self, typed: &str) -> Result<ProfileSource, Refused> {
        let typed = typed.trim();
        if typed.is_empty() {
            return Err(Refused::NoProfilePath);
        }
        let path = expand_home(typed);
        if !path.is_file() {
            return Err(Refused::NoProfileFile(path.display().to_string()));
        }
        let source = ProfileSource::File(path);
        let refused = |e: &dyn std::fmt::Display| Refused::Profile(one_line(&e.to_string()));
        let profile = source.load().map_err(|e| refused(&e))?;
        new_estimator(&profile, self.noise_mm, self.model_error_mm).map_err(|e| refused(&e))?;
        Ok(source)
    }

    pub(super) fn switch_profile(&mut self, source: ProfileSource) -> Effects {
        let loaded = source.load().map_err(|e| e.to_string()).and_then(|p| {
            new_estimator(&p, self.noise_mm, self.model_error_mm)
                .map(|e| (p, e))
                .map_err(|e| e.to_string())
        });
        match loaded {
            Ok((profile, estimator)) => {
                // What the stream queued belongs to the old profile's log.
                self.process_source(None);
                self.fields = fields_for(&profile);
                self.profile = profile;
                self.estimator = estimator;
                self.origin = source;
                self.slack = SlackChoice::Auto;
                self.history_cable = 0;
                self.last = None;
                self.last_focus = 0;
                self.focus = Some(0);
                self.new_session();
                self.say(
                    Level::Info,
                    format!(
                        "profile {} loaded from {}; the next estimate starts a new log file",
                        self.profile.name,
                        self.origin.label()
                    ),
                );
                if let Some(spec) = self.live.as_ref().map(|l| l.spec().clone()) {
                    return self.start_source(spec);
                }
            }
            Err(e) => self.say(
                Level::Error,
                format!("{} (still using {})", one_line(&e), self.profile.name),
            ),
        }
        Effects::none()
    }
}

/// A message on one line: its lines joined by `; `.
fn one_line(text: &str) -> String {
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    lines.join("; ")
}

/// `~/x` as `$HOME/x`.
fn expand_home(path: &str) -> PathBuf {
    match (path.strip_prefix("~/"), std::env::var_os("HOME")) {
        (Some(rest), Some(home)) => PathBuf::from(home).join(rest),
        _ => PathBuf::from(path),
    }
}

/// `dir/stem-export.csv`, or the first of `-export-2.csv`, `-export-3.csv`, ... that does not
/// exist yet.
fn free_export_path(dir: &Path, stem: &str) -> PathBuf {
    let first = dir.join(format!("{stem}-export.csv"));
    if !first.exists() {
        return first;
    }
    (2..)
        .map(|k| dir.join(format!("{stem}-export-{k}.csv")))
        .find(|p| !p.exists())
        .unwrap_or(first)
}

impl App {
    /// `n`: the noise and the model error of every reading for the next estimates, manual
    /// and streamed (None: the profile's).
    pub(super) fn set_noise(&mut self, noise_mm: Option<f64>, model_error_mm: Option<f64>) {
        match new_estimator(&self.profile, noise_mm, model_error_mm) {
            Ok(estimator) => {
                if let Some(live) = &mut self.live {
                    live.pipeline.set_estimator(estimator.clone());
                }
                let said = format!(
                    "readings weighed with {}{}",
                    crate::estimate::readings_label(
                        estimator.noise_mm(),
                        estimator.model_error_mm()
                    ),
                    match (noise_mm, model_error_mm) {
                        (None, None) => " (the profile's)",
                        _ => "",
                    }
                );
                self.estimator = estimator;
                self.noise_mm = noise_mm;
                self.model_error_mm = model_error_mm;
                self.say(Level::Info, format!("{said}: the next estimates use it"));
            }
            Err(e) => self.say(Level::Error, e.to_string()),
        }
    }
}

impl App {
    /// `P`: the session's one-page summary figure, written next to its log (replacing an
    /// older one of the same session); the message says where, or why not.
    pub(super) fn write_summary(&mut self) {
        // What the stream queued belongs in the log before it is drawn.
        self.process_source(None);
        let Some(log) = self.log_path().map(Path::to_path_buf) else {
            self.say(
                Level::Warning,
                "no session log yet: the first estimate starts one, then P draws its summary",
            );
            return;
        };
        match crate::plot::write_summary(&log, Some(&self.profile), true) {
            Ok(path) => self.say(Level::Info, format!("summary written: {}", path.display())),
            Err(e) => self.say(Level::Error, format!("summary not written: {e}")),
        }
    }
}

impl App {
    /// `T`: clears the stream's tare (or one asked for and not yet taken); the next rows are
    /// untared and the first of them says `tare cleared` in its note.
    pub(super) fn clear_tare(&mut self) {
        let Some(live) = &mut self.live else {
            self.say(Level::Warning, "no tare to clear: taring needs a stream");
            return;
        };
        match live.pipeline.clear_tare() {
            Some(tare) => self.say(
                Level::Info,
                format!(
                    "{} cleared: the next rows are untared (the log notes it)",
                    tare.kind.label()
                ),
            ),
            None => self.say(Level::Info, "no tare in force: the readings are untared"),
        }
    }
}
