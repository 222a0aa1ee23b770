//! Which profile a log is plotted with: the copy beside the log (the exact profile it was
//! made with), else `--profile`; and the declared measurement noise it states.

use super::PlotError;
use crate::model::Profile;
use crate::model::profile::BUILTIN_PROFILES;
use crate::session::profile_beside;
use std::path::Path;

/// The noise assumed when a profile declares none [mm].
pub const DEFAULT_NOISE_MM: f64 = 0.02;

/// A profile and where it came from.
pub struct LogProfile {
    pub profile: Profile,
    /// The declared measurement noise, `[measurement] noise_mm` [mm].
    pub noise_mm: f64,
}

/// `[measurement] noise_mm` of a profile's TOML text, or the default.
pub fn noise_mm(toml_text: &str) -> f64 {
    let value: Option<toml::Value> = toml::from_str(toml_text).ok();
    value
        .as_ref()
        .and_then(|v| v.get("measurement"))
        .and_then(|m| m.get("noise_mm"))
        .and_then(|n| n.as_float().or_else(|| n.as_integer().map(|i| i as f64)))
        .filter(|n| n.is_finite() && *n > 0.0)
        .unwrap_or(DEFAULT_NOISE_MM)
}

/// The profile named in the log's first row (for the message when none is found).
fn named_in_log(log: &Path) -> Option<String> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(log)
        .ok()?;
    let idx = reader
        .headers()
        .ok()?
        .iter()
        .position(|h| h.trim() == "profile")?;
    let record = reader.records().next()?.ok()?;
    Some(record.get(idx)?.trim().to_string()).filter(|s| !s.is_empty())
}

/// The profile to plot `log` with: the copy beside it, else `spec`; neither is refused with the
/// `--profile` to add.
pub fn profile_for(log: &Path, spec: Option<&str>) -> Result<LogProfile, PlotError> {
    let beside = profile_beside(log);
    if beside.is_file() {
        let text = std::fs::read_to_string(&beside)
            .map_err(|e| PlotError::new(format!("{}: {e}", beside.display())))?;
        let profile = Profile::from_toml_str(&text, &beside.display().to_string())
            .map_err(|e| PlotError::new(e.to_string()))?;
        return Ok(LogProfile {
            noise_mm: noise_mm(&text),
            profile,
        });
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
    let (profile, path) = Profile::resolve(spec).map_err(|e| PlotError::new(e.to_string()))?;
    let text = match path {
        Some(p) => std::fs::read_to_string(&p).unwrap_or_default(),
        None => BUILTIN_PROFILES
            .iter()
            .find(|(n, _)| *n == spec)
            .map(|(_, t)| t.to_string())
            .unwrap_or_default(),
    };
    Ok(LogProfile {
        noise_mm: noise_mm(&text),
        profile,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_declared_noise_is_read_when_present() {
        assert_eq!(
            noise_mm("name = 'x'\n[measurement]\nnoise_mm = 0.05\n"),
            0.05
        );
        assert_eq!(noise_mm("name = 'x'\n"), DEFAULT_NOISE_MM);
        assert_eq!(
            noise_mm("[measurement]\nnoise_mm = -1.0\n"),
            DEFAULT_NOISE_MM
        );
        assert_eq!(noise_mm("not toml ["), DEFAULT_NOISE_MM);
    }
}
