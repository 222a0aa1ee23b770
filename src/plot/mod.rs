//! Figures of a session for the lab notebook and the paper (`cablescope plot`): tensions over
//! time, estimated against applied, fit quality, tip path and sensing displacements, one SVG
//! (or PNG) per panel and a one-page A4 summary.
//!
//! Reading (`data`, `source`) is apart from drawing (`panels`, `layout`); the numbers a figure
//! states come from `stats` over every row in range, the drawn lines from `decimate`. Uses
//! `model` and `session`; knows nothing of the terminal or the command line.

pub mod canvas;
pub mod data;
pub mod decimate;
pub mod figure;
pub mod layout;
pub mod panels;
pub mod raster;
pub mod source;
pub mod stats;
pub mod style;

pub use data::{SessionData, Status, read_log};
pub use layout::Panel;
pub use source::{DEFAULT_NOISE_MM, LogProfile, profile_for};

use crate::model::Profile;
use figure::Figure;
use std::path::{Path, PathBuf};

/// Why a figure could not be made: one line for the user, naming the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PlotError(String);

impl PlotError {
    /// An error with this message.
    pub fn new(message: impl Into<String>) -> PlotError {
        PlotError(message.into())
    }
}

/// SVG (vector, the default) or PNG (150 pixels per inch).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Format {
    /// Vector graphics.
    #[default]
    Svg,
    /// Raster, 150 pixels per inch.
    Png,
}

impl Format {
    /// `svg` or `png`, the figure files' extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }
}

/// What to plot of a log.
#[derive(Debug, Clone, Default)]
pub struct PlotOptions {
    /// SVG or PNG.
    pub format: Format,
    /// Only rows with `from <= t <= to` (seconds, or row numbers for a log without times).
    pub from: Option<f64>,
    /// The end of that range (see `from`).
    pub to: Option<f64>,
    /// Actuating cables to draw, 1-based (all when None).
    pub cables: Option<Vec<usize>>,
    /// The profile when the log has no copy beside it (a file or a built-in name).
    pub profile: Option<String>,
    /// Replace existing figures.
    pub force: bool,
}

/// Where the figures of a log go.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// Every figure into this folder: `STEM.session.svg`, `STEM.tensions.svg`, ...
    Folder(PathBuf),
    /// Only the summary, to this file.
    Summary(PathBuf),
}

/// Where the pieces of work are, for a progress bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// Bytes read of the file's size, rows so far.
    Reading {
        /// Bytes read so far.
        bytes: u64,
        /// The file's size \[bytes\] (0 when unknown).
        total: u64,
        /// Rows read so far.
        rows: usize,
    },
    /// Figures written of all.
    Drawing {
        /// Figures written so far.
        done: usize,
        /// Figures in all.
        total: usize,
    },
}

/// A log read and checked, ready to draw.
pub struct LoadedLog {
    /// The log's path.
    pub path: PathBuf,
    /// The profile it is plotted with.
    pub profile: LogProfile,
    /// Its rows.
    pub data: SessionData,
}

/// Reads `log` with its profile (beside it, else `options.profile`). `progress` hears of the
/// reading every 16384 rows.
pub fn load(
    log: &Path,
    options: &PlotOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<LoadedLog, PlotError> {
    let profile = profile_for(log, options.profile.as_deref())?;
    let total = std::fs::metadata(log).map(|m| m.len()).unwrap_or(0);
    let data = read_log(log, &profile.profile, &mut |bytes, rows| {
        progress(Progress::Reading { bytes, total, rows })
    })?;
    Ok(LoadedLog {
        path: log.to_path_buf(),
        profile,
        data,
    })
}

/// The 0-based cables of `--cables` (1-based), checked against the profile.
fn cables(
    chosen: Option<&[usize]>,
    profile: &Profile,
    log: &Path,
) -> Result<Vec<usize>, PlotError> {
    let r = profile.actuating.len();
    match chosen {
        None => Ok((0..r).collect()),
        Some(list) => list
            .iter()
            .map(|&c| {
                if (1..=r).contains(&c) {
                    Ok(c - 1)
                } else {
                    Err(PlotError::new(format!(
                        "{}: --cables {c}: the profile '{}' has actuating cables 1..{r}",
                        log.display(),
                        profile.name
                    )))
                }
            })
            .collect(),
    }
}

/// The file `panel` (None: the summary) of `log` gets in `folder`.
pub fn figure_path(folder: &Path, log: &Path, panel: Option<Panel>, format: Format) -> PathBuf {
    let stem = log
        .file_stem()
        .map_or_else(|| "log".to_string(), |s| s.to_string_lossy().into_owned());
    let what = panel.map_or("session", Panel::name);
    folder.join(format!("{stem}.{what}.{}", format.extension()))
}

/// Draws the figures of a loaded log to `target`. Every figure is drawn before the first is
/// written, and no file is written when one of them exists (without `force`). Returns the
/// files written.
pub fn plot(
    log: &LoadedLog,
    target: &Target,
    options: &PlotOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Vec<PathBuf>, PlotError> {
    let profile = &log.profile.profile;
    let data = log.data.select(options.from, options.to);
    let fig = Figure {
        data: &data,
        profile,
        cables: cables(options.cables.as_deref(), profile, &log.path)?,
        noise_mm: log.profile.noise_mm,
        rest_tip_mm: figure::rest_tip_mm(profile),
        log_name: log
            .path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        total_rows: log.data.rows(),
        range: (options.from, options.to),
    };
    let jobs: Vec<(Option<Panel>, PathBuf)> = match target {
        Target::Summary(path) => vec![(None, path.clone())],
        Target::Folder(dir) => std::iter::once(None)
            .chain(Panel::ALL.map(Some))
            .map(|p| (p, figure_path(dir, &log.path, p, options.format)))
            .collect(),
    };
    if !options.force
        && let Some((_, p)) = jobs.iter().find(|(_, p)| p.exists())
    {
        return Err(PlotError::new(format!(
            "{}: exists already; add --force to replace it",
            p.display()
        )));
    }
    let format = match target {
        Target::Summary(p) if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) => {
            Format::Png
        }
        Target::Summary(_) => Format::Svg,
        Target::Folder(_) => options.format,
    };
    let total = jobs.len();
    let mut drawn = Vec::with_capacity(total);
    for (k, (panel, path)) in jobs.into_iter().enumerate() {
        let (svg, size) = match panel {
            None => (layout::summary_svg(&fig)?, layout::A4_SIZE),
            Some(p) => (layout::panel_svg(&fig, p)?, layout::PANEL_SIZE),
        };
        let bytes = match format {
            Format::Svg => svg.into_bytes(),
            Format::Png => raster::png(&svg, size)?,
        };
        drawn.push((path, bytes));
        progress(Progress::Drawing { done: k + 1, total });
    }
    for (path, bytes) in &drawn {
        crate::session::write_file_atomically(path, bytes, &[], options.force)
            .map_err(|e| PlotError::new(e.to_string()))?;
    }
    Ok(drawn.into_iter().map(|(p, _)| p).collect())
}

/// Writes the one-page summary of the session log `log` next to it (`STEM.session.svg`) and
/// returns its path: the app's "write the summary" action. The profile is the copy beside the
/// log, else `profile`; an existing summary is replaced when `overwrite`.
pub fn write_summary(
    log: &Path,
    profile: Option<&Profile>,
    overwrite: bool,
) -> Result<PathBuf, PlotError> {
    let options = PlotOptions {
        force: overwrite,
        ..PlotOptions::default()
    };
    let loaded = match profile_for(log, None) {
        Ok(p) => LoadedLog {
            data: read_log(log, &p.profile, &mut |_, _| {})?,
            profile: p,
            path: log.to_path_buf(),
        },
        Err(e) => {
            let Some(profile) = profile else {
                return Err(e);
            };
            LoadedLog {
                data: read_log(log, profile, &mut |_, _| {})?,
                profile: LogProfile::new(profile.clone()),
                path: log.to_path_buf(),
            }
        }
    };
    let folder = log
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let target = Target::Summary(figure_path(&folder, log, None, Format::Svg));
    let mut written = plot(&loaded, &target, &options, &mut |_| {})?;
    written
        .pop()
        .ok_or_else(|| PlotError::new("no summary was written"))
}
