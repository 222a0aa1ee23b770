//! k-fold cross-validation: every fold is fitted on the other rows, and the estimator, with
//! the fold's calibrated profile and with the uncalibrated one, estimates the tensions of the
//! rows left out. The errors against the applied tensions are what a calibration is judged by.

use super::lm::{LmOutcome, Problem};
use crate::estimate::{Estimator, EstimatorOptions, Noise, SlackChoice};
use crate::model::{Profile, Robot};
use serde::Serialize;

/// The folds for `rows` rows: `folds`, or 5, or leave-one-out under 10 rows; `None` when
/// fewer than 2.
pub fn fold_count(rows: usize, folds: Option<usize>) -> Option<usize> {
    let k = folds.unwrap_or(if rows < 10 { rows } else { 5 }).min(rows);
    (k >= 2).then_some(k)
}

/// Tension errors of one cable [N].
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CableErrors {
    pub mean_n: f64,
    pub p95_n: f64,
    pub max_n: f64,
}

/// The estimator's tension errors (estimate minus applied) over a set of rows.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TensionErrors {
    /// Rows estimated (a row the estimator could not fit is counted in `failed`).
    pub rows: usize,
    pub failed: usize,
    /// Over every cable of every row: mean, 95th percentile and largest of |error| [N].
    pub mean_n: f64,
    pub p95_n: f64,
    pub max_n: f64,
    pub per_cable: Vec<CableErrors>,
    /// The paper's measure (its Tables II and III): over the cables applied or estimated above
    /// 1 mN, |error| relative to the applied tension (to the row's largest applied tension for
    /// a cable not applied); mean and largest [%].
    pub relative_mean_pct: f64,
    pub relative_max_pct: f64,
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
        let cables = applied.first().map_or(0, Vec::len);
        let mut all = Vec::new();
        let mut per: Vec<Vec<f64>> = vec![Vec::new(); cables];
        let mut relative = Vec::new();
        let mut failed = 0;
        for (a, e) in applied.iter().zip(estimates) {
            let Some(e) = e else {
                failed += 1;
                continue;
            };
            let largest = a.iter().cloned().fold(0.0, f64::max);
            for (j, (t, want)) in e.iter().zip(a).enumerate() {
                let err = (t - want).abs();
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
        }
    }
}

/// One row left out of its fold's fit.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct HeldOutRow {
    pub origin: String,
    pub fold: usize,
    pub applied_n: Vec<f64>,
    /// The estimator's tensions with the input profile (None: no fit).
    pub uncalibrated_n: Option<Vec<f64>>,
    /// With the profile calibrated on the other folds.
    pub calibrated_n: Option<Vec<f64>>,
}

/// The cross-validation result.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CrossValidation {
    pub folds: usize,
    /// Folds whose fit did not converge (their rows are not in `calibrated`).
    pub failed_folds: usize,
    pub uncalibrated: TensionErrors,
    pub calibrated: TensionErrors,
    pub rows: Vec<HeldOutRow>,
}

/// The estimator's tensions for readings `readings_mm` as received, corrected for `profile`'s
/// gains and offsets (None when it finds no fit).
pub fn estimate_tensions(
    estimator: &Estimator,
    profile: &Profile,
    readings_mm: &[f64],
) -> Option<Vec<f64>> {
    let corrected: Vec<f64> = readings_mm
        .iter()
        .zip(&profile.sensing)
        .map(|(m, c)| (m - c.offset_mm) / c.gain)
        .collect();
    estimator
        .estimate(&corrected, &SlackChoice::Auto, None)
        .ok()
        .filter(|e| e.converged)
        .map(|e| e.tensions_n)
}

/// The estimator a lab would run with `profile`, its channels weighed by `sigma_mm`.
fn estimator_for(profile: &Profile, sigma_mm: &[f64]) -> Option<Estimator> {
    let opts = EstimatorOptions {
        noise: Noise::PerChannel(sigma_mm.to_vec()),
        ..EstimatorOptions::default()
    };
    Estimator::new(Robot::from_profile(profile), opts).ok()
}

/// k-fold cross-validation of the fit `full` of `problem` (row `i` is in fold `i % k`). Each
/// fold's fit starts from the full fit (a warm start: it converges to the fold's own optimum).
/// `progress(folds_done)` after each fold; it returns false to stop (the folds not done are
/// counted as failed).
pub fn cross_validate(
    problem: &Problem,
    full: &LmOutcome,
    k: usize,
    max_iterations: usize,
    progress: &mut dyn FnMut(usize) -> bool,
) -> CrossValidation {
    let rows = &problem.rows;
    let uncalibrated = estimator_for(problem.base, problem.sigma_mm);
    let free = full.basis.ncols();
    let mut held: Vec<(usize, HeldOutRow)> = Vec::new();
    let mut failed_folds = 0;
    for fold in 0..k {
        let train: Vec<usize> = (0..rows.len()).filter(|i| i % k != fold).collect();
        let test: Vec<usize> = (0..rows.len()).filter(|i| i % k == fold).collect();
        let fold_problem = Problem {
            base: problem.base,
            set: problem.set,
            rows: train.iter().map(|&i| rows[i]).collect(),
            sigma_mm: problem.sigma_mm,
            solver: problem.solver,
        };
        let warm: Vec<_> = train.iter().map(|&i| full.equilibria[i].clone()).collect();
        let calibrated = (train.len() >= free)
            .then(|| {
                fold_problem
                    .fit(&full.values, Some(&warm), max_iterations)
                    .ok()
            })
            .flatten()
            .map(|o| problem.set.apply(problem.base, &o.values));
        if calibrated.is_none() {
            failed_folds += 1;
        }
        let cal_estimator = calibrated
            .as_ref()
            .and_then(|p| estimator_for(p, problem.sigma_mm));
        for &i in &test {
            let row = rows[i];
            held.push((
                i,
                HeldOutRow {
                    origin: row.origin.clone(),
                    fold: fold + 1,
                    applied_n: row.applied_n.clone(),
                    uncalibrated_n: uncalibrated
                        .as_ref()
                        .and_then(|e| estimate_tensions(e, problem.base, &row.readings_mm)),
                    calibrated_n: cal_estimator
                        .as_ref()
                        .zip(calibrated.as_ref())
                        .and_then(|(e, p)| estimate_tensions(e, p, &row.readings_mm)),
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
    let unc: Vec<Option<Vec<f64>>> = held.iter().map(|h| h.uncalibrated_n.clone()).collect();
    let cal: Vec<Option<Vec<f64>>> = held.iter().map(|h| h.calibrated_n.clone()).collect();
    CrossValidation {
        folds: k,
        failed_folds,
        uncalibrated: TensionErrors::new(&applied, &unc),
        calibrated: TensionErrors::new(&applied, &cal),
        rows: held,
    }
}
