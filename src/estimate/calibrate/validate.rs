//! k-fold cross-validation: every fold is fitted on the other rows (its parameters and its
//! model error), and the estimator, with the fold's calibrated profile and with the
//! uncalibrated one, estimates the tensions of the rows left out. The errors against the
//! applied tensions, and how often the estimate's 95 % interval holds the applied tension
//! (its coverage), are what a calibration is judged by.

use super::lm::{LmOutcome, RunRow};
use super::{Fitting, with_model_error};
use crate::estimate::{Estimator, EstimatorOptions, ModelError, Noise, SlackChoice};
use crate::model::{Profile, Robot};
use serde::Serialize;

/// The half-width of a 95 % interval in sd (the normal distribution's 0.975 quantile).
pub const Z95: f64 = 1.959964;

/// The folds for `rows` rows: `folds`, or 5, or leave-one-out under 10 rows; `None` when
/// fewer than 2.
pub fn fold_count(rows: usize, folds: Option<usize>) -> Option<usize> {
    let k = folds.unwrap_or(if rows < 10 { rows } else { 5 }).min(rows);
    (k >= 2).then_some(k)
}

/// Tension errors of one cable \[N\].
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CableErrors {
    /// Mean of |error| \[N\].
    pub mean_n: f64,
    /// 95th percentile (nearest rank) of |error| \[N\].
    pub p95_n: f64,
    /// Largest |error| \[N\].
    pub max_n: f64,
}

/// The estimator's tension errors (estimate minus applied) over a set of rows.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TensionErrors {
    /// Rows estimated (a row the estimator could not fit is counted in `failed`).
    pub rows: usize,
    /// Rows the estimator could not fit.
    pub failed: usize,
    /// Over every cable of every row: mean, 95th percentile and largest of |error| \[N\].
    pub mean_n: f64,
    /// 95th percentile (nearest rank) of |error| \[N\].
    pub p95_n: f64,
    /// Largest |error| \[N\].
    pub max_n: f64,
    /// The same errors per actuating cable, in cable order.
    pub per_cable: Vec<CableErrors>,
    /// The paper's measure (its Tables II and III): over the cables applied or estimated above
    /// 1 mN, |error| relative to the applied tension (to the row's largest applied tension for
    /// a cable not applied); mean and largest [%].
    pub relative_mean_pct: f64,
    /// Largest relative |error| [%].
    pub relative_max_pct: f64,
    /// The applied tensions of driven cables (above 0) estimated with an sd, and how many of
    /// them lie inside the estimate's 95 % interval (`|T - applied| <= 1.96 sd`; a driven
    /// cable held at zero counts as outside).
    pub driven: usize,
    /// How many of `driven` lie inside the estimate's 95 % interval.
    pub covered: usize,
    /// `covered / driven` [%] (NaN with no driven cable).
    pub coverage_pct: f64,
}

/// What the estimator gave for one row: tensions and their sd (None: slack or pinned).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RowEstimate {
    /// Tensions \[N\], one per actuating cable.
    pub tensions_n: Vec<f64>,
    /// The 1-sigma of each tension \[N\]: None for a slack or pinned cable.
    pub sd_n: Vec<Option<f64>>,
}

/// Mean, 95th percentile (nearest rank) and largest of `v` (NaN when empty).
fn summary(v: &[f64]) -> (f64, f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let rank = ((0.95 * s.len() as f64).ceil() as usize).clamp(1, s.len());
    (
        s.iter().sum::<f64>() / s.len() as f64,
        s[rank - 1],
        s[s.len() - 1],
    )
}

impl TensionErrors {
    /// The errors of `estimates` (None: the estimator failed) against `applied`.
    pub fn new(applied: &[Vec<f64>], estimates: &[Option<Vec<f64>>]) -> TensionErrors {
        let with_sd: Vec<Option<RowEstimate>> = estimates
            .iter()
            .map(|e| {
                e.as_ref().map(|t| RowEstimate {
                    tensions_n: t.clone(),
                    sd_n: vec![None; t.len()],
                })
            })
            .collect();
        TensionErrors::with_sd(applied, &with_sd)
    }

    /// [`TensionErrors::new`] of estimates with their sd, counting the coverage.
    pub fn with_sd(applied: &[Vec<f64>], estimates: &[Option<RowEstimate>]) -> TensionErrors {
        let cables = applied.first().map_or(0, Vec::len);
        let mut all = Vec::new();
        let mut per: Vec<Vec<f64>> = vec![Vec::new(); cables];
        let mut relative = Vec::new();
        let mut failed = 0;
        let (mut driven, mut covered) = (0, 0);
        for (a, e) in applied.iter().zip(estimates) {
            let Some(e) = e else {
                failed += 1;
                continue;
            };
            let largest = a.iter().cloned().fold(0.0, f64::max);
            for (j, (t, want)) in e.tensions_n.iter().zip(a).enumerate() {
                let err = (t - want).abs();
                if *want > 0.0 {
                    driven += 1;
                    if e.sd_n
                        .get(j)
                        .copied()
                        .flatten()
                        .is_some_and(|sd| err <= Z95 * sd)
                    {
                        covered += 1;
                    }
                }
                all.push(err);
                per[j].push(err);
                if *want > 0.0 {
                    relative.push(100.0 * err / want);
                } else if *t > 1e-3 && largest > 0.0 {
                    relative.push(100.0 * err / largest);
                }
            }
        }
        let (mean_n, p95_n, max_n) = summary(&all);
        let (relative_mean_pct, _, relative_max_pct) = summary(&relative);
        TensionErrors {
            rows: estimates.len() - failed,
            failed,
            mean_n,
            p95_n,
            max_n,
            per_cable: per
                .iter()
                .map(|v| {
                    let (mean_n, p95_n, max_n) = summary(v);
                    CableErrors {
                        mean_n,
                        p95_n,
                        max_n,
                    }
                })
                .collect(),
            relative_mean_pct,
            relative_max_pct,
            driven,
            covered,
            coverage_pct: if driven > 0 {
                100.0 * covered as f64 / driven as f64
            } else {
                f64::NAN
            },
        }
    }
}

/// One row left out of its fold's fit.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct HeldOutRow {
    /// Where the row came from: `runs.csv row 12`.
    pub origin: String,
    /// The fold it was left out of, 1-based.
    pub fold: usize,
    /// The tensions applied \[N\], one per actuating cable.
    pub applied_n: Vec<f64>,
    /// The estimator's tensions with the input profile (None: no fit).
    pub uncalibrated: Option<RowEstimate>,
    /// With the profile calibrated on the other folds.
    pub calibrated: Option<RowEstimate>,
}

/// The cross-validation result.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CrossValidation {
    /// Folds in all.
    pub folds: usize,
    /// Folds whose fit did not converge (their rows are not in `calibrated`).
    pub failed_folds: usize,
    /// The estimator's errors with the input profile on every held-out row.
    pub uncalibrated: TensionErrors,
    /// The estimator's errors with each fold's calibrated profile on its held-out rows.
    pub calibrated: TensionErrors,
    /// Every held-out row with both estimates.
    pub rows: Vec<HeldOutRow>,
}

/// The estimator's tensions and their sd for readings `readings_mm` as received, corrected
/// for `profile`'s gains and offsets (None when it finds no fit).
pub fn estimate_row(
    estimator: &Estimator,
    profile: &Profile,
    readings_mm: &[f64],
) -> Option<RowEstimate> {
    let corrected = profile.corrected_readings(readings_mm);
    estimator
        .estimate(&corrected, &SlackChoice::Auto, None)
        .ok()
        .filter(|e| e.converged())
        .map(|e| RowEstimate {
            tensions_n: e.tensions_n,
            sd_n: e.tensions_sd_n,
        })
}

/// [`estimate_row`]'s tensions alone.
pub fn estimate_tensions(
    estimator: &Estimator,
    profile: &Profile,
    readings_mm: &[f64],
) -> Option<Vec<f64>> {
    estimate_row(estimator, profile, readings_mm).map(|r| r.tensions_n)
}

/// The estimator a lab would run with `profile`: its sensing cables weighed by the instrument
/// noise `noise_mm` (every channel's; the other channels' noise is the profile's own) and the
/// profile's model error.
fn estimator_for(profile: &Profile, noise_mm: &[f64]) -> Option<Estimator> {
    let sensing = profile.sensing.len().min(noise_mm.len());
    let opts = EstimatorOptions {
        noise: Noise::PerChannel(noise_mm[..sensing].to_vec()),
        model_error: ModelError::Profile,
        ..EstimatorOptions::default()
    };
    Estimator::new(Robot::from_profile(profile), opts).ok()
}

/// k-fold cross-validation of the fit `full` of `rows` by `fitting` (row `i` is in fold
/// `i % k`). Each fold's fit starts from the full fit (a warm start: it converges to the
/// fold's own optimum) and finds its own model error. `progress(folds_done)` after each
/// fold; it returns false to stop (the folds not done are counted as failed).
pub fn cross_validate(
    fitting: &Fitting,
    rows: &[RunRow],
    full: &LmOutcome,
    k: usize,
    progress: &mut dyn FnMut(usize) -> bool,
) -> CrossValidation {
    let base = fitting.base;
    let uncalibrated = estimator_for(base, fitting.noise_mm);
    let free = full.basis.ncols();
    let n = fitting.noise_mm.len();
    let mut held: Vec<(usize, HeldOutRow)> = Vec::new();
    let mut failed_folds = 0;
    for fold in 0..k {
        let train: Vec<usize> = (0..rows.len()).filter(|i| i % k != fold).collect();
        let test: Vec<usize> = (0..rows.len()).filter(|i| i % k == fold).collect();
        let warm: Vec<_> = train.iter().map(|&i| full.equilibria[i].clone()).collect();
        let calibrated = (train.len() * n > free)
            .then(|| {
                let train_rows = train.iter().map(|&i| &rows[i]).collect();
                fitting
                    .run(train_rows, &full.values, Some(&warm), &mut |_| true)
                    .ok()
            })
            .flatten()
            .map(|f| with_model_error(fitting.set.apply(base, &f.outcome.values), &f.model_error));
        if calibrated.is_none() {
            failed_folds += 1;
        }
        let cal_estimator = calibrated
            .as_ref()
            .and_then(|p| estimator_for(p, fitting.noise_mm));
        for &i in &test {
            let row = &rows[i];
            held.push((
                i,
                HeldOutRow {
                    origin: row.origin.clone(),
                    fold: fold + 1,
                    applied_n: row.applied_n.clone(),
                    uncalibrated: uncalibrated
                        .as_ref()
                        .and_then(|e| estimate_row(e, base, &row.readings_mm)),
                    calibrated: cal_estimator
                        .as_ref()
                        .zip(calibrated.as_ref())
                        .and_then(|(e, p)| estimate_row(e, p, &row.readings_mm)),
                },
            ));
        }
        if !progress(fold + 1) {
            failed_folds += k - fold - 1;
            break;
        }
    }
    held.sort_by_key(|(i, _)| *i);
    let held: Vec<HeldOutRow> = held.into_iter().map(|(_, h)| h).collect();
    let applied: Vec<Vec<f64>> = held.iter().map(|h| h.applied_n.clone()).collect();
    let unc: Vec<Option<RowEstimate>> = held.iter().map(|h| h.uncalibrated.clone()).collect();
    let cal: Vec<Option<RowEstimate>> = held.iter().map(|h| h.calibrated.clone()).collect();
    CrossValidation {
        folds: k,
        failed_folds,
        uncalibrated: TensionErrors::with_sd(&applied, &unc),
        calibrated: TensionErrors::with_sd(&applied, &cal),
        rows: held,
    }
}
