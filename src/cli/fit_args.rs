//! The options every estimating command shares (`estimate`, `stream`, `replay`): the noise
//! and the model error of the readings, the driven cables, and the filter over time.

use super::parse_slack;
use crate::estimate::{EstimatorOptions, SlackChoice};
use crate::model::Profile;
use crate::model::profile::{
    FILTER_ACCEL_RANGE, FilterKeys, MODEL_ERROR_MM_RANGE, NOISE_MM_RANGE, check_range,
};

/// `--noise-mm`, `--model-error-mm`, `--driven`, `--filter`, `--filter-accel`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct FitArgs {
    /// Instrument noise of every displacement reading (mm), 0.0001 to 10 (default: the
    /// profile's `noise_mm`, 0.02 mm when it gives none).
    #[arg(long, allow_hyphen_values = true)]
    pub noise_mm: Option<f64>,
    /// How far the model is from this robot (mm), 0 to 10: each reading's sigma is
    /// sqrt(noise^2 + model_error^2) (default: the profile's `model_error_mm`, else 0).
    #[arg(long, allow_hyphen_values = true)]
    pub model_error_mm: Option<f64>,
    /// The driven cables, 1-based (e.g. 2,6): every other cable is held at zero and only
    /// these are fitted.
    #[arg(long, allow_hyphen_values = true)]
    pub driven: Option<String>,
    /// Filter the tensions of a stream or a file over time: `cv` (constant velocity, logged
    /// as Tf1.., Tf1_sd.., filter_restart beside each row's own) or `off` (default: the
    /// profile's `[filter]`, else off).
    #[arg(long, value_parser = ["cv", "off"])]
    pub filter: Option<String>,
    /// How fast a tension's rate may change [N/s^2], 1e-6 to 1e6 (the filter's one setting;
    /// default: the profile's `[filter] accel_n_per_s2`).
    #[arg(long, allow_hyphen_values = true)]
    pub filter_accel: Option<f64>,
}

impl FitArgs {
    /// The estimator options: the noise and model error given, else the profile's. Refuses a
    /// value outside its range, naming the flag.
    pub fn options(&self) -> Result<EstimatorOptions, String> {
        readings_options(self.noise_mm, self.model_error_mm)
    }

    /// The slack choice: `--driven`, `--slack` (one of them), or automatic.
    pub fn slack(&self, slack: Option<&str>) -> Result<SlackChoice, String> {
        match (&self.driven, slack) {
            (Some(_), Some(_)) => Err("give either --driven or --slack, not both (--driven \
                 holds every cable it does not name at zero)"
                .into()),
            (Some(d), None) => parse_driven(d),
            (None, s) => parse_slack(s),
        }
    }
}

impl FitArgs {
    /// Gives `profile` the filter of `--filter` and `--filter-accel` (over its own `[filter]`),
    /// so that the log's columns, the profile copy beside it and the estimate agree. Refuses a
    /// filter without its setting, a setting out of range, and a setting with `--filter off`.
    pub fn apply_filter(&self, profile: &mut Profile) -> Result<(), String> {
        if let Some(a) = self.filter_accel {
            check_range(a, FILTER_ACCEL_RANGE, " N/s^2")
                .map_err(|m| format!("--filter-accel {m}"))?;
        }
        let own = profile.filter.as_ref().map(|f| f.accel_n_per_s2);
        profile.filter = match (self.filter.as_deref(), self.filter_accel) {
            (Some("off"), Some(_)) => {
                return Err(
                    "--filter-accel is the setting of a filter that --filter off turns off".into(),
                );
            }
            (Some("off"), None) => None,
            (Some(_), accel) => match accel.or(own) {
                Some(a) => Some(FilterKeys { accel_n_per_s2: a }),
                None => {
                    return Err(format!(
                        "--filter cv needs its setting: --filter-accel A (how fast a tension's \
                         rate may change, N/s^2), or [filter] accel_n_per_s2 in the profile {}",
                        profile.name
                    ));
                }
            },
            (None, Some(a)) if own.is_some() => Some(FilterKeys { accel_n_per_s2: a }),
            (None, Some(_)) => {
                return Err(format!(
                    "--filter-accel sets a filter that is off: add --filter cv (the profile {} \
                     has no [filter])",
                    profile.name
                ));
            }
            (None, None) => profile.filter.clone(),
        };
        Ok(())
    }

    /// Whether `--filter` or `--filter-accel` was given.
    pub fn names_filter(&self) -> bool {
        self.filter.is_some() || self.filter_accel.is_some()
    }
}

/// The estimator options of `--noise-mm` and `--model-error-mm` (None: the profile's), each
/// checked against its range with the flag named.
pub fn readings_options(
    noise_mm: Option<f64>,
    model_error_mm: Option<f64>,
) -> Result<EstimatorOptions, String> {
    if let Some(s) = noise_mm {
        check_range(s, NOISE_MM_RANGE, " mm").map_err(|m| format!("--noise-mm {m}"))?;
    }
    if let Some(m) = model_error_mm {
        check_range(m, MODEL_ERROR_MM_RANGE, " mm").map_err(|e| format!("--model-error-mm {e}"))?;
    }
    Ok(EstimatorOptions::with_readings(noise_mm, model_error_mm))
}

/// `--driven 2,6` (1-based cable numbers) into a choice; which cables exist, and that each
/// segment keeps one at zero, the estimator checks against the robot.
pub fn parse_driven(text: &str) -> Result<SlackChoice, String> {
    text.split([',', ';'])
        .map(|f| match f.trim().parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n - 1),
            _ => Err(format!(
                "--driven: '{}' is not a cable number (1, 2, ...)",
                f.trim()
            )),
        })
        .collect::<Result<Vec<_>, _>>()
        .map(SlackChoice::Driven)
}
