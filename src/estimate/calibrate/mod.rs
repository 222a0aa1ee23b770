//! Calibration from runs with known tensions (docs/model.md, "Calibration from runs with known
//! tensions"): fit friction, stiffness, gravity roll and the reading gains and offsets to rows
//! whose applied tensions are known, say which parameters the rows do not determine and what
//! run would, and judge the result on rows the fit did not see (k-fold cross-validation of the
//! estimator's tension errors, uncalibrated against calibrated).
//!
//! [`calibrate`] works on rows in memory (the app's session rows, or rows read from CSV files
//! by the command line); nothing here reads files.

pub mod advice;
pub mod lm;
pub mod model_error;
pub mod params;
pub mod plan;
pub mod validate;

pub use lm::RunRow;
pub use model_error::ModelErrorEstimate;
pub use params::{FitItem, FitListError, Param, ParamSet};
pub use validate::{CableErrors, CrossValidation, TensionErrors};

use crate::model::profile::combined_sigma_mm;
use crate::model::{Profile, SolverOptions};
use lm::{LmError, LmOutcome, Problem, pseudo_inverse};
use serde::Serialize;

/// The instrument noise of every channel, in the profile's channel order (docs/model.md,
/// "Measurement noise"): a sensing cable's `[measurement] noise_mm` or its own `noise_mm`, then
/// the encoders', load cells' \[N\] and tracker's own. A calibration fits with it alone and
/// finds the model error (of the sensing cables) from what is left.
pub fn channel_noise_mm(profile: &Profile) -> Vec<f64> {
    crate::model::Robot::from_profile(profile).reading_noise()
}

/// `noise` of every channel with the model error `model_error_mm` (one per sensing cable)
/// on the sensing cables, which come first: `sqrt(noise^2 + m^2)` there, the noise elsewhere.
pub(crate) fn with_sensing_model_error(noise: &[f64], model_error_mm: &[f64]) -> Vec<f64> {
    let n = model_error_mm.len().min(noise.len());
    let mut sigma = combined_sigma_mm(&noise[..n], &model_error_mm[..n]);
    sigma.extend_from_slice(&noise[n..]);
    sigma
}

/// Settings of a calibration.
#[derive(Debug, Clone)]
pub struct CalibrateOptions {
    /// What to fit.
    pub fit: Vec<FitItem>,
    /// Folds of the cross-validation: `None` for 5, or leave-one-out under 10 rows.
    pub folds: Option<usize>,
    /// The instrument noise of each sensing channel \[mm\] (`--noise-mm`); `None`: the
    /// profile's. The other channels keep their own ([`channel_noise_mm`]).
    pub sigma_mm: Option<Vec<f64>>,
    /// Levenberg-Marquardt iterations at most, per fit.
    pub max_iterations: usize,
    /// Settings of the equilibrium solver of every row.
    pub solver: SolverOptions,
}

impl Default for CalibrateOptions {
    fn default() -> Self {
        CalibrateOptions {
            fit: vec![FitItem::Mu, FitItem::Stiffness, FitItem::Offsets],
            folds: None,
            sigma_mm: None,
            max_iterations: 100,
            solver: SolverOptions::default(),
        }
    }
}

/// Why there is no calibration. Each message is one line for the user.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrateError {
    /// Fewer readings than fitted parameters plus the model error.
    #[error(
        "{readings} readings ({rows} rows with known tensions) cannot determine {params} parameters and the model error: record more rows (a calibration needs more readings than parameters; 30 rows or more is better), or fit fewer parameters"
    )]
    TooFewReadings {
        /// Readings in all (rows times channels).
        readings: usize,
        /// Rows with known tensions.
        rows: usize,
        /// Parameters fitted (free coordinates).
        params: usize,
    },
    /// A row has the wrong number of readings or of applied tensions.
    #[error("{origin}: {got} {what}, but the profile has {expected}")]
    CableCount {
        /// Where the row came from: `runs.csv row 12`.
        origin: String,
        /// What is miscounted: `readings` or `applied tensions`.
        what: &'static str,
        /// How many the row has.
        got: usize,
        /// How many the profile needs.
        expected: usize,
    },
    /// A row has a reading that is not finite, or an applied tension that is negative, not
    /// finite or beyond [`APPLIED_LIMIT_FACTOR`] times the profile's largest.
    #[error("{origin}: {message}")]
    BadRow {
        /// Where the row came from: `runs.csv row 12`.
        origin: String,
        /// What is wrong with it.
        message: String,
    },
    /// A row's equilibrium cannot be solved at the applied tensions.
    #[error("{origin}: the model cannot be solved at the applied tensions: {reason}")]
    Row {
        /// Where the row came from: `runs.csv row 12`.
        origin: String,
        /// The solver's message.
        reason: String,
    },
    /// Levenberg-Marquardt did not converge within the iteration limit.
    #[error(
        "the fit did not converge after {iterations} iterations (chi2 {chi2:.4e}): nothing written; check that the applied tensions belong to the readings, or fit fewer parameters"
    )]
    NoConvergence {
        /// Levenberg-Marquardt iterations taken.
        iterations: usize,
        /// `chi2` where the fit stopped.
        chi2: f64,
    },
    /// The `--noise-mm` values are not one positive number per sensing cable, or a plan has
    /// no parameter to determine.
    #[error("sigma: {0}")]
    Sigma(String),
    /// A `--fit` item the profile has nothing for.
    #[error("{0}")]
    Fit(#[from] FitListError),
    /// The observer stopped the calibration.
    #[error("the calibration was cancelled: nothing fitted")]
    Cancelled,
}

impl From<LmError> for CalibrateError {
    fn from(e: LmError) -> Self {
        match e {
            LmError::Row { origin, reason } => CalibrateError::Row { origin, reason },
            LmError::NoConvergence { iterations, chi2 } => {
                CalibrateError::NoConvergence { iterations, chi2 }
            }
            LmError::Cancelled => CalibrateError::Cancelled,
        }
    }
}

/// One fitted parameter, in the unit people read (gains as factors, roll in degrees).
#[derive(Debug, Clone, Serialize)]
pub struct ParameterReport {
    /// `mu`, `mu_segment_1`, `stiffness_scale`, `gravity_roll_deg`, `gain_2`, `offset_mm_3`.
    pub key: String,
    /// What a person calls it: `the friction coefficient of segment 2`.
    pub name: String,
    /// The value in the input profile, in the unit people read.
    pub before: f64,
    /// The fitted value, in the same unit.
    pub after: f64,
    /// 1-sigma of `after` ((J^T W J)^-1); very large when the data does not determine it.
    pub sd: f64,
    /// False when the sd is above the limit (10 % of the value, 0.01 mm for an offset, 1
    /// degree for the roll) or the parameter is correlated above 0.99 with another.
    pub determined: bool,
}

/// How well a model explains the rows.
#[derive(Debug, Clone, Serialize)]
pub struct FitQuality {
    /// `chi2` of the rows, every reading weighed by its sigma.
    pub chi2: f64,
    /// Readings minus fitted parameters.
    pub dof: usize,
    /// `chi2 / dof` (NaN when `dof = 0`).
    pub chi2_per_dof: f64,
    /// RMS of reading minus model, per channel [mm, N for a load cell].
    pub rms_mm: Vec<f64>,
}

/// A pair of fitted parameters correlated above 0.9.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Correlation {
    /// The key of one parameter.
    pub a: String,
    /// The key of the other.
    pub b: String,
    /// Their correlation coefficient.
    pub r: f64,
}

/// A parameter (or pair) the rows do not determine, and what would.
#[derive(Debug, Clone, Serialize)]
pub struct Warning {
    /// The keys of the parameters concerned.
    pub parameters: Vec<String>,
    /// The warning, one line for the user (often what run would determine the parameters).
    pub message: String,
}

/// The result of [`calibrate`].
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// The input profile with the fitted values and the model error found.
    #[serde(skip)]
    pub profile: Profile,
    /// The profile's name.
    pub profile_name: String,
    /// Rows fitted.
    pub rows: usize,
    /// Readings fitted (rows times channels): what the parameters are counted against.
    pub readings: usize,
    /// What was fitted (`--fit`).
    pub fit: Vec<FitItem>,
    /// The readings of a row, in order (the channels of `noise_mm`, `sigma_mm` and the RMS).
    #[serde(skip)]
    pub channels: Vec<crate::model::ChannelKind>,
    /// The instrument noise of each channel [mm, N for a load cell].
    pub noise_mm: Vec<f64>,
    /// What the model leaves with the best parameters (docs/model.md, "The model error"), written
    /// to the calibrated profile as `model_error_mm`.
    pub model_error: ModelErrorEstimate,
    /// The sigma of each channel the final fit weighed it with, `sqrt(noise^2 +
    /// model_error^2)` \[mm\].
    pub sigma_mm: Vec<f64>,
    /// The fitted parameters, before and after.
    pub parameters: Vec<ParameterReport>,
    /// Pairs of fitted parameters correlated above 0.9.
    pub correlations: Vec<Correlation>,
    /// What the user should hear of: parameters the rows do not determine (and what would),
    /// parameters on a bound, a model error too large.
    pub warnings: Vec<Warning>,
    /// Remarks that are not warnings (why the gains are relative).
    pub notes: Vec<String>,
    /// How well the input profile explains the rows.
    pub before: FitQuality,
    /// How well the calibrated profile explains the rows.
    pub after: FitQuality,
    /// Levenberg-Marquardt iterations of the full fit.
    pub iterations: usize,
    /// None when the rows are too few to leave any out.
    pub cross_validation: Option<CrossValidation>,
}

/// Checks the rows against the profile: counts, finite numbers, applied tensions within
/// [`APPLIED_LIMIT_FACTOR`] times the profile's largest.
fn check_rows(profile: &Profile, rows: &[RunRow]) -> Result<(), CalibrateError> {
    let largest = profile.max_tension_n.unwrap_or(10.0);
    let limit = APPLIED_LIMIT_FACTOR * largest;
    let channels = profile.channels().len();
    for row in rows {
        if row.readings_mm.len() != channels {
            return Err(CalibrateError::CableCount {
                origin: row.origin.clone(),
                what: "readings",
                got: row.readings_mm.len(),
                expected: channels,
            });
        }
        if row.applied_n.len() != profile.actuating.len() {
            return Err(CalibrateError::CableCount {
                origin: row.origin.clone(),
                what: "applied tensions",
                got: row.applied_n.len(),
                expected: profile.actuating.len(),
            });
        }
        if let Some(v) = row.readings_mm.iter().find(|v| !v.is_finite()) {
            return Err(CalibrateError::BadRow {
                origin: row.origin.clone(),
                message: format!("reading {v} is not a finite number"),
            });
        }
        if let Some(t) = row.applied_n.iter().find(|t| !t.is_finite() || **t < 0.0) {
            return Err(CalibrateError::BadRow {
                origin: row.origin.clone(),
                message: format!("applied tension {t} must be a finite number >= 0"),
            });
        }
        if let Some(t) = row.applied_n.iter().find(|t| **t > limit) {
            return Err(CalibrateError::BadRow {
                origin: row.origin.clone(),
                message: format!(
                    "applied tension {} N is beyond {APPLIED_LIMIT_FACTOR} times the profile's \
                     largest ({} N, max_tension_n): a load of another unit, or another column",
                    crate::model::profile::short_number(*t),
                    crate::model::profile::short_number(largest)
                ),
            });
        }
    }
    Ok(())
}

/// An applied tension may be at most this many times the profile's `max_tension_n` (10 N when
/// it gives none): beyond, it is a load in another unit or another column's number (1e6 N
/// rows calibrated a profile pulled to its bounds, issue 22).
pub const APPLIED_LIMIT_FACTOR: f64 = 10.0;

/// The fit quality of `values` on the problem's rows, `free` parameters fitted.
fn quality(problem: &Problem, values: &[f64], chi2: f64, free: usize) -> FitQuality {
    let n = problem.sigma_mm.len();
    let eqs = problem.solve(values, None).ok();
    let rms_mm = match eqs {
        Some(eqs) => {
            let model = problem.model_readings(values, &eqs);
            (0..n)
                .map(|j| {
                    let ss: f64 = problem
                        .rows
                        .iter()
                        .zip(&model)
                        .map(|(r, m)| (r.readings_mm[j] - m[j]).powi(2))
                        .sum();
                    (ss / problem.rows.len() as f64).sqrt()
                })
                .collect()
        }
        None => vec![f64::NAN; n],
    };
    let dof = (problem.rows.len() * n).saturating_sub(free);
    FitQuality {
        chi2,
        dof,
        chi2_per_dof: if dof > 0 { chi2 / dof as f64 } else { f64::NAN },
        rms_mm,
    }
}

/// What a running calibration tells its caller, and how the caller stops it (the app runs
/// one on a thread and shows its progress).
pub trait Observer {
    /// After each fit: `done` of `total` (the full fit, then one per fold).
    fn fit_done(&mut self, done: usize, total: usize);
    /// The full fit's chi2 at its start (iteration 0) and after each accepted
    /// Levenberg-Marquardt step.
    fn step(&mut self, _iteration: usize, _chi2: f64) {}
    /// Whether to stop: the calibration then ends with [`CalibrateError::Cancelled`].
    fn cancelled(&self) -> bool {
        false
    }
}

/// A `progress(done, total)` closure as an [`Observer`].
struct FitsDone<'a>(&'a mut dyn FnMut(usize, usize));

impl Observer for FitsDone<'_> {
    fn fit_done(&mut self, done: usize, total: usize) {
        (self.0)(done, total)
    }
}

/// Fits the profile's parameters named in `options.fit` to `rows` (readings as received, in
/// mm, with their applied tensions), reports them with their 1-sigma and warnings, and
/// cross-validates the estimator on rows left out of the fit. `progress(done, total)` is
/// called after each fit (the full one, then one per fold).
pub fn calibrate(
    profile: &Profile,
    rows: &[RunRow],
    options: &CalibrateOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Calibration, CalibrateError> {
    calibrate_observed(profile, rows, options, &mut FitsDone(progress))
}

/// [`calibrate`], reporting every step of the fit to `observer` and stopping when it asks.
pub fn calibrate_observed(
    profile: &Profile,
    rows: &[RunRow],
    options: &CalibrateOptions,
    observer: &mut dyn Observer,
) -> Result<Calibration, CalibrateError> {
    check_rows(profile, rows)?;
    FitItem::check_profile(&options.fit, profile).map_err(CalibrateError::Fit)?;
    let mut noise_mm = channel_noise_mm(profile);
    if let Some(sensing) = &options.sigma_mm {
        if sensing.len() != profile.sensing.len()
            || sensing.iter().any(|s| !s.is_finite() || *s <= 0.0)
        {
            return Err(CalibrateError::Sigma(format!(
                "need one positive sigma per sensing cable ({}), got {sensing:?}",
                profile.sensing.len()
            )));
        }
        noise_mm[..sensing.len()].copy_from_slice(sensing);
    }
    let set = ParamSet::new(profile, &options.fit);
    let free = set.basis().ncols();
    let readings = rows.len() * noise_mm.len();
    if readings < free + 1 {
        return Err(CalibrateError::TooFewReadings {
            readings,
            rows: rows.len(),
            params: free,
        });
    }
    let folds = validate::fold_count(rows.len(), options.folds);
    let total = 1 + folds.unwrap_or(0);

    // Before: the input profile exactly as it is, weighed as the estimator would with it.
    let untouched = ParamSet::new(profile, &[]);
    let profile_sigma = with_sensing_model_error(&noise_mm, &profile.sensing_model_error_mm());
    let before_problem = Problem {
        base: profile,
        set: &untouched,
        rows: rows.iter().collect(),
        sigma_mm: &profile_sigma,
        solver: options.solver,
    };
    let before_eqs = before_problem.solve(&untouched.values, None)?;
    let before_chi2 = before_problem
        .residuals(&untouched.values, &before_eqs)
        .norm_squared();
    let before = quality(&before_problem, &untouched.values, before_chi2, 0);

    let fitting = Fitting {
        base: profile,
        set: &set,
        noise_mm: &noise_mm,
        solver: options.solver,
        max_iterations: options.max_iterations,
    };
    let fit_result = {
        let mut step = |progress: Progress| {
            if let Progress::Step { iteration, chi2 } = progress {
                observer.step(iteration, chi2);
            }
            !observer.cancelled()
        };
        fitting.run(rows.iter().collect(), &set.values, None, &mut step)?
    };
    observer.fit_done(1, total);
    let sigma_mm = fit_result.sigma_mm.clone();
    let problem = Problem {
        base: profile,
        set: &set,
        rows: rows.iter().collect(),
        sigma_mm: &sigma_mm,
        solver: options.solver,
    };
    let outcome = fit_result.outcome;
    let after = quality(&problem, &outcome.values, outcome.chi2, free);

    // Covariance of every parameter: B (Jz^T Jz)^-1 B^T.
    let cz = pseudo_inverse(&outcome.normal, 1e30);
    let cov = &outcome.basis * cz * outcome.basis.transpose();
    let fitted = set.fitted_indices();
    let sd = |k: usize| cov[(k, k)].max(0.0).sqrt();
    let corr = |k: usize, l: usize| {
        let d = sd(k) * sd(l);
        if d > 0.0 { cov[(k, l)] / d } else { 0.0 }
    };
    let mut correlations = Vec::new();
    let mut correlated = vec![false; set.params.len()];
    for (a, &k) in fitted.iter().enumerate() {
        for &l in &fitted[a + 1..] {
            let r = corr(k, l);
            if r.abs() > 0.9 {
                correlations.push(Correlation {
                    a: set.params[k].key(),
                    b: set.params[l].key(),
                    r,
                });
            }
            if r.abs() > 0.99 {
                correlated[k] = true;
                correlated[l] = true;
            }
        }
    }
    let parameters: Vec<ParameterReport> = fitted
        .iter()
        .map(|&k| {
            let param = set.params[k];
            let x = outcome.values[k];
            ParameterReport {
                key: param.key(),
                name: param.label(),
                before: param.shown(match param {
                    Param::Gain(crate::model::ChannelKind::Sensing(j)) => {
                        profile.sensing[j].gain.ln()
                    }
                    _ => set.values[k],
                }),
                after: param.shown(x),
                sd: param.shown_sd(x, sd(k)),
                determined: !param.undetermined(x, sd(k)) && !correlated[k],
            }
        })
        .collect();
    let mut warnings = advice::warnings(&problem, &outcome, &cov, rows);
    for k in problem.on_bounds(&outcome.values) {
        let param = set.params[k];
        warnings.push(Warning {
            parameters: vec![param.key()],
            message: format!(
                "{} ended on its bound ({}): the rows pull it further than it can go, so the \
                 model misses something else (check the applied tensions and the geometry)",
                param.label(),
                param.shown(outcome.values[k])
            ),
        });
    }
    let model_error = fit_result.model_error;
    let mut notes = Vec::new();
    if model_error.model_error_mm > 0.0 {
        notes.push(format!(
            "the model leaves {} mm per reading that no fitted parameter explains (95 %: {}-{} \
             mm; chi2 {:.1} with the instrument noise alone, limit {:.1} at {} dof): it is \
             written as model_error_mm, so that the estimator weighs every reading by it",
            short(model_error.model_error_mm),
            short(model_error.low_mm),
            short(model_error.high_mm),
            model_error.chi2_noise_only,
            model_error.limit,
            model_error.dof
        ));
    }
    if model_error.model_error_mm > crate::model::profile::MODEL_ERROR_MM_RANGE.1 {
        warnings.push(Warning {
            parameters: Vec::new(),
            message: format!(
                "the model leaves {} mm per reading, more than any robot of this kind should: \
                 check that the applied tensions belong to the readings, the cable order and \
                 the zero",
                short(model_error.model_error_mm)
            ),
        });
    }
    if set.relative_gains {
        notes.push(
            "the gains are relative (their geometric mean is held at 1): a gain common to all \
             cables scales every displacement as the stiffness does, so the two cannot be told \
             apart and the stiffness takes the common part"
                .to_string(),
        );
    }
    let calibrated = with_model_error(set.apply(profile, &outcome.values), &model_error);

    let cross_validation = folds.map(|k| {
        validate::cross_validate(&fitting, rows, &outcome, k, &mut |done| {
            observer.fit_done(1 + done, total);
            !observer.cancelled()
        })
    });
    if observer.cancelled() {
        return Err(CalibrateError::Cancelled);
    }

    Ok(Calibration {
        profile: calibrated,
        profile_name: profile.name.clone(),
        rows: rows.len(),
        readings,
        fit: options.fit.clone(),
        channels: profile.channels(),
        noise_mm,
        model_error,
        sigma_mm,
        parameters,
        correlations,
        warnings,
        notes,
        before,
        after,
        iterations: outcome.iterations,
        cross_validation,
    })
}

/// A length in mm for messages: `0.23`, `0.445`.
fn short(x: f64) -> String {
    crate::estimate::short_mm(x)
}

/// `profile` with the model error found: one `[measurement] model_error_mm` for every channel
/// (a cable's own value is dropped), rounded to three significant digits (its interval is
/// far wider than that).
pub fn with_model_error(mut profile: Profile, estimate: &ModelErrorEstimate) -> Profile {
    profile.measurement.model_error_mm = round3(
        estimate
            .model_error_mm
            .min(crate::model::profile::MODEL_ERROR_MM_RANGE.1),
    );
    for c in &mut profile.sensing {
        c.model_error_mm = None;
    }
    profile
}

/// `x` to three significant digits.
fn round3(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(2 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

/// How a calibration fits one set of rows: the parameters of `set` with the instrument noise
/// `noise_mm`, then with the model error the residuals need (docs/model.md, "The model error").
pub struct Fitting<'a> {
    /// The profile the parameters change.
    pub base: &'a Profile,
    /// The parameters, their start values and which are fitted.
    pub set: &'a ParamSet,
    /// The instrument noise of every channel [mm, N for a load cell].
    pub noise_mm: &'a [f64],
    /// Settings of the equilibrium solver of every row.
    pub solver: SolverOptions,
    /// Levenberg-Marquardt iterations at most, per fit.
    pub max_iterations: usize,
}

/// What a [`Fitting`] reports while it runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// The first fit's start (iteration 0) or an accepted Levenberg-Marquardt step.
    Step {
        /// The iteration: 0 at the start.
        iteration: usize,
        /// `chi2` after it.
        chi2: f64,
    },
    /// A step of a fit again with the model error found (its chi2 is weighed otherwise).
    Refit,
}

/// A fit with its model error.
pub struct Fitted {
    /// The fit, weighed with `sigma_mm`.
    pub outcome: LmOutcome,
    /// The model error the residuals need.
    pub model_error: ModelErrorEstimate,
    /// `sqrt(noise^2 + model_error^2)` per channel, the weights of `outcome` \[mm\].
    pub sigma_mm: Vec<f64>,
}

impl<'a> Fitting<'a> {
    fn problem<'s>(&self, rows: &[&'s RunRow], sigma_mm: &'s [f64]) -> Problem<'s>
    where
        'a: 's,
    {
        Problem {
            base: self.base,
            set: self.set,
            rows: rows.to_vec(),
            sigma_mm,
            solver: self.solver,
        }
    }

    /// Fits `rows` from `start` (internal values; `warm`: the rows' equilibria there): with
    /// the instrument noise alone, and while the residuals need a model error, again with the
    /// one they need until it changes by less than 1 %. `progress` hears of every step (false
    /// stops the fit): the first fit's as for [`Problem::fit_observed`], the refits' as
    /// [`Progress::Refit`].
    pub fn run(
        &self,
        rows: Vec<&RunRow>,
        start: &[f64],
        warm: Option<&[lm::RowSolution]>,
        progress: &mut dyn FnMut(Progress) -> bool,
    ) -> Result<Fitted, LmError> {
        // The model error is the sensing cables' (they come first): the other channels are
        // weighed by their own noise, and the model error is judged on the sensing residuals.
        let n = self.noise_mm.len();
        let ns = self.base.sensing.len().min(n);
        let free = self.set.basis().ncols();
        let dof = (rows.len() * ns).saturating_sub(free);
        let sensing_noise = &self.noise_mm[..ns];
        let mut sigma = self.noise_mm.to_vec();
        let mut outcome = self.problem(&rows, &sigma).fit_observed(
            start,
            warm,
            self.max_iterations,
            &mut |iteration, chi2| progress(Progress::Step { iteration, chi2 }),
        )?;
        let residual = |sigma: &[f64], o: &LmOutcome| -> Vec<f64> {
            let w = self
                .problem(&rows, sigma)
                .residuals(&o.values, &o.equilibria);
            w.iter()
                .enumerate()
                .filter(|(k, _)| k % n < ns)
                .map(|(k, r)| r * sigma[k % n])
                .collect()
        };
        let first = model_error::estimate(&residual(&sigma, &outcome), sensing_noise, dof);
        let mut estimate = first;
        for _ in 0..30 {
            let m = estimate.model_error_mm;
            if m <= 0.0 {
                break;
            }
            sigma = with_sensing_model_error(self.noise_mm, &vec![m; ns]);
            outcome = self.problem(&rows, &sigma).fit_observed(
                &outcome.values,
                Some(&outcome.equilibria),
                self.max_iterations,
                &mut |_, _| progress(Progress::Refit),
            )?;
            estimate = model_error::estimate(&residual(&sigma, &outcome), sensing_noise, dof);
            if (estimate.model_error_mm - m).abs() <= 0.01 * m {
                break;
            }
        }
        // What the instrument noise alone left is what the model error was judged on.
        estimate.chi2_noise_only = first.chi2_noise_only;
        if estimate.model_error_mm <= 0.0 {
            estimate.model_error_mm = 0.0;
            estimate.low_mm = 0.0;
        }
        Ok(Fitted {
            outcome,
            model_error: estimate,
            sigma_mm: sigma,
        })
    }
}

/// The most rows a calibration fits: a session log of an hour at 1 kHz has 3.6 million, and
/// the fit holds every row's solution and Jacobian. More rows are decimated evenly.
pub const MAX_FIT_ROWS: usize = 1000;

/// Rows with known tensions gathered in bounded memory: every row up to `max`, then every
/// second, fourth, ... (the stride doubles each time the rows kept would pass `max`, so that
/// between `max / 2` and `max` rows spread evenly over all of them are kept).
#[derive(Debug, Clone)]
pub struct RowSample {
    rows: Vec<RunRow>,
    max: usize,
    stride: usize,
    seen: usize,
}

impl RowSample {
    /// A sample of at most `max` rows (at least 2).
    pub fn new(max: usize) -> RowSample {
        RowSample {
            rows: Vec::new(),
            max: max.max(2),
            stride: 1,
            seen: 0,
        }
    }

    /// Offers the next row.
    pub fn push(&mut self, row: RunRow) {
        if self.seen.is_multiple_of(self.stride) {
            self.rows.push(row);
            if self.rows.len() > self.max {
                let mut k = 0;
                self.rows.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                self.stride *= 2;
            }
        }
        self.seen += 1;
    }

    /// Rows offered so far.
    pub fn seen(&self) -> usize {
        self.seen
    }

    /// One row kept of this many offered.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// The rows kept.
    pub fn into_rows(self) -> Vec<RunRow> {
        self.rows
    }
}
