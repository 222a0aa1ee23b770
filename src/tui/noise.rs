//! The noise prompt (`n`): the standard deviation of every sensing reading [mm] the fit
//! weighs with, or empty for the profile's own.

use super::keys::KeyHint;
use crate::model::profile::{NOISE_MM_RANGE, check_range};

#[derive(Debug, Clone, PartialEq)]
pub struct NoisePrompt {
    pub text: String,
    /// Why the last Enter changed nothing, shown inside the dialog.
    pub error: Option<String>,
}

impl NoisePrompt {
    /// The prompt holding the noise in use (empty: the profile's).
    pub fn new(noise_mm: Option<f64>) -> NoisePrompt {
        NoisePrompt {
            text: noise_mm.map_or_else(String::new, |n| n.to_string()),
            error: None,
        }
    }
}

/// The noise typed: None for an empty text (the profile's), else a number of mm within
/// `NOISE_MM_RANGE` (what `--noise-mm` takes: a tiny noise overflows the fit's weights);
/// anything else is refused with the reason.
pub fn parse_noise(text: &str) -> Result<Option<f64>, String> {
    let text = text.trim();
    if text.is_empty() {
        return Ok(None);
    }
    match text.parse::<f64>() {
        Ok(v) => check_range(v, NOISE_MM_RANGE)
            .map(|()| Some(v))
            .map_err(|m| format!("the noise {m} mm")),
        Err(_) => Err(format!(
            "'{}' is not a number of mm",
            text.chars().take(20).collect::<String>()
        )),
    }
}

pub const KEYS: &[KeyHint] = &[
    KeyHint::new("type", "noise mm (empty: profile's)"),
    KeyHint::new("Enter", "apply"),
    KeyHint::new("Esc", "cancel"),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_positive_finite_noise_is_taken() {
        assert_eq!(parse_noise(" 0.05 "), Ok(Some(0.05)));
        assert_eq!(parse_noise(""), Ok(None));
        for bad in [
            "0", "-0.02", "inf", "NaN", "abc", "1e400", "1e-320", "1e-5", "11",
        ] {
            assert!(parse_noise(bad).is_err(), "{bad}");
        }
    }
}
