//! `cablescope plot LOG.csv [LOG2.csv ...]`: figures of session logs (the drawing is in
//! `plot`), with a progress bar for logs of more than 100 000 rows.

use crate::plot::{self, Format, PlotOptions, Progress, Target};
use crate::session::console::{note, print_out};
use std::path::{Path, PathBuf};

/// Logs with more rows than this get a progress bar.
const PROGRESS_ROWS: usize = 100_000;

/// `--format`: what the figures are written as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// Vector graphics (the default).
    Svg,
    /// Raster, 150 pixels per inch.
    Png,
}

/// `cablescope plot`: figures of a session log, export, batch or replay output.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotArgs {
    /// Logs to plot (CSV); each gets its own figures.
    #[arg(required = true)]
    pub logs: Vec<PathBuf>,
    /// A folder for all figures (default: the log's folder), or a .svg/.png file for the
    /// one-page summary alone (one log only).
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Vector SVG (default) or PNG at 150 pixels per inch.
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// Only rows from this time on (s) (row number for a log without elapsed_s).
    #[arg(long, allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// Only rows up to this time (s).
    #[arg(long, allow_hyphen_values = true)]
    pub to: Option<f64>,
    /// Actuating cables to draw, 1-based and comma-separated (default: all).
    #[arg(long)]
    pub cables: Option<String>,
    /// The profile, for a log without its profile copy beside it (a file or a built-in name).
    #[arg(long)]
    pub profile: Option<String>,
    /// Replace figures that exist.
    #[arg(long)]
    pub force: bool,
}

fn parse_cables(text: &str) -> Result<Vec<usize>, String> {
    text.split(',')
        .map(|f| match f.trim().parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n),
            _ => Err(format!("--cables: '{}' is not a cable number", f.trim())),
        })
        .collect()
}

fn is_figure_file(p: &Path) -> bool {
    !p.is_dir()
        && p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("svg") || e.eq_ignore_ascii_case("png"))
}

/// Where the figures of `log` go.
fn target(args: &PlotArgs, log: &Path, format: Format) -> Result<Target, String> {
    match &args.output {
        Some(p) if is_figure_file(p) => {
            let ext = if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
                Format::Png
            } else {
                Format::Svg
            };
            if args.format.is_some() && ext != format {
                return Err(format!(
                    "--output {} and --format {} disagree",
                    p.display(),
                    format.extension()
                ));
            }
            if args.logs.len() > 1 {
                return Err(format!(
                    "--output {} is one file: give a folder to plot {} logs",
                    p.display(),
                    args.logs.len()
                ));
            }
            Ok(Target::Summary(p.clone()))
        }
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            Ok(Target::Folder(dir.clone()))
        }
        None => Ok(Target::Folder(match log.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        })),
    }
}

/// The range `--from` and `--to` may take [s, or rows]: a session of 30 years at most (a
/// range beyond the numbers a plot axis can divide sent the drawing into an endless loop).
pub const TIME_RANGE: (f64, f64) = (-1e9, 1e9);

/// `cablescope plot`.
pub fn run(args: &PlotArgs) -> Result<(), String> {
    for (flag, value) in [("--from", args.from), ("--to", args.to)] {
        if let Some(v) = value {
            crate::model::profile::check_range(v, TIME_RANGE, " s")
                .map_err(|m| format!("{flag} {m}"))?;
        }
    }
    if let (Some(f), Some(t)) = (args.from, args.to)
        && f > t
    {
        let short = crate::model::profile::short_number;
        return Err(format!("--from {} is after --to {}", short(f), short(t)));
    }
    let format = match args.format {
        Some(FormatArg::Png) => Format::Png,
        Some(FormatArg::Svg) => Format::Svg,
        None => match &args.output {
            Some(p) if is_figure_file(p) && p.extension().is_some_and(|e| e == "png") => {
                Format::Png
            }
            _ => Format::Svg,
        },
    };
    let options = PlotOptions {
        format,
        from: args.from,
        to: args.to,
        cables: args.cables.as_deref().map(parse_cables).transpose()?,
        profile: args.profile.clone(),
        force: args.force,
    };
    for log in &args.logs {
        let target = target(args, log, format)?;
        let bar = Bar::default();
        let mut progress = |p: Progress| bar.update(p);
        let loaded = plot::load(log, &options, &mut progress).map_err(|e| e.to_string())?;
        if loaded.data.dropped_partial_last_line {
            note(&format!(
                "{}: the last line is cut short (a log still being written?) and was left out",
                log.display()
            ));
        }
        for line in &loaded.data.overlong_lines {
            note(&format!(
                "{}: line {line}: over {} bytes without an end of line: left out",
                log.display(),
                crate::session::input::MAX_LINE_BYTES
            ));
        }
        let written =
            plot::plot(&loaded, &target, &options, &mut progress).map_err(|e| e.to_string())?;
        bar.finish();
        for path in written {
            print_out(&format!("{}\n", path.display()))?;
        }
    }
    Ok(())
}

/// The progress bar, shown once a log passes [`PROGRESS_ROWS`] rows.
#[derive(Default)]
struct Bar(std::cell::RefCell<Option<indicatif::ProgressBar>>);

impl Bar {
    fn update(&self, p: Progress) {
        let mut bar = self.0.borrow_mut();
        match p {
            Progress::Reading { bytes, total, rows } => {
                if bar.is_none() && rows > PROGRESS_ROWS {
                    let b = indicatif::ProgressBar::with_draw_target(
                        Some(total),
                        indicatif::ProgressDrawTarget::stderr_with_hz(10),
                    );
                    b.set_style(
                        indicatif::ProgressStyle::with_template(
                            "{msg:9} {bar:40} {bytes}/{total_bytes} eta {eta}",
                        )
                        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                    );
                    b.set_message("reading");
                    *bar = Some(b);
                }
                if let Some(b) = bar.as_ref() {
                    b.set_position(bytes);
                }
            }
            Progress::Drawing { done, total } => {
                if let Some(b) = bar.as_ref() {
                    if b.message() != "drawing" {
                        b.set_style(
                            indicatif::ProgressStyle::with_template(
                                "{msg:9} {bar:40} {pos}/{len} figures",
                            )
                            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                        );
                        b.set_message("drawing");
                        b.set_length(total as u64);
                    }
                    b.set_position(done as u64);
                }
            }
        }
    }

    fn finish(&self) {
        if let Some(b) = self.0.borrow_mut().take() {
            b.finish_and_clear();
        }
    }
}
