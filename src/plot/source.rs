//! Which profile a log is plotted with: the copy beside the log (the exact profile it was
//! made with), else `--profile`; and the declared measurement noise it states.

use super::PlotError;
use crate::model::Profile;
use crate::session::profile_beside;
use std::path::Path;

pub use crate::model::profile::DEFAULT_NOISE_MM;

/// A profile and the noise its fit-quality reference line shows.
pub struct LogProfile {
    /// The profile.
    pub profile: Profile,
    /// The declared measurement noise, `[measurement] noise_mm` \[mm\] (0.02 when absent).
    pub noise_mm: f64,
}

impl LogProfile {
    /// `profile` with the noise of its `[measurement] noise_mm`.
    pub fn new(profile: Profile) -> LogProfile {
        LogProfile {
            noise_mm: profile.measurement.noise_mm,
            profile,
        }
    }
}

/// The profile named in the log's rows (for the message when none is found), read with the
/// batch's bounded line reader.
fn named_in_log(log: &Path) -> Option<String> {
    crate::session::batch::profile_named_in(log)
}

/// The profile to plot `log` with: the copy beside it, else `spec`; neither is refused with the
/// `--profile` to add.
pub fn profile_for(log: &Path, spec: Option<&str>) -> Result<LogProfile, PlotError> {
    let beside = profile_beside(log);
    if beside.is_file() {
        let profile = Profile::from_file(&beside).map_err(|e| PlotError::new(e.to_string()))?;
        return Ok(LogProfile::new(profile));
    }
    let Some(spec) = spec else {
        let hint = match named_in_log(log) {
            Some(name) => format!("--profile {name}, or the profile file it was made with"),
            None => "--profile FILE (or a built-in name: single-3, single-4, two-6)".to_string(),
        };
        return Err(PlotError::new(format!(
            "{}: no profile copy beside the log ({}): add {hint}",
            log.display(),
            beside.display()
        )));
    };
    let (profile, _) = Profile::resolve(spec).map_err(|e| PlotError::new(e.to_string()))?;
    Ok(LogProfile::new(profile))
}
