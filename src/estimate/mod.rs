//! Estimation: from measured sensing-cable displacements to the actuating tensions, the slack
//! cables, the equilibrium shape and the quality of the fit (MODEL.md, "Estimation"). Uses
//! only `model`.
//!
//! One cable per segment is held slack (at zero): equal extra tension on a segment's cables
//! only compresses the core. Which one is either given or found by trying every choice and
//! keeping the best fit ([`slack`]). Each choice is a non-negative least-squares fit ([`fit`]).

pub mod calibrate;
pub mod dense;
pub mod fit;
mod joint;
mod nonnegative;
pub mod slack;
pub mod tracker;
pub mod uncertainty;

use crate::model::DiskReport;
use crate::model::kinematics::disk_angle;
use crate::model::{Equilibrium, Robot, SolveError, SolverOptions, rest_equilibrium};
use fit::{Fit, FitContext, FitOptions, fit_tensions, sensitivities};
use std::sync::atomic::AtomicU64;
use std::time::{Duration, Instant};
use uncertainty::{Analysis, FitTest, NO_TEST_REASON, fit_test};

pub use tracker::Tracker;

use dense::DenseLu;
use joint::{JointContext, JointFailure, JointWork};

/// Which cables are slack.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum SlackChoice {
    /// Try every choice and keep the best fit (warm-started tracking tries the previous
    /// choice first and searches again only when [`slack::keeps_tracking`] says so).
    #[default]
    Auto,
    /// The operator knows: one actuating cable (0-based) per segment, proximal segment first.
    Fixed(Vec<usize>),
}

/// How far the result can be trusted.
#[derive(Debug, Clone, PartialEq)]
pub enum Quality {
    /// Fits within the measurement noise (or, with no degree of freedom left, could not be
    /// tested: [`Estimate::reason`] says so).
    Good,
    /// A fit was found but it does not explain the displacements well; the reason says why.
    Poor(String),
    /// No fit: the reason says why. The numbers of a failed estimate are NaN.
    Failed(String),
}

impl Quality {
    /// `converged`, `poor fit` or `failed`, for the status line and the logs.
    pub fn label(&self) -> &'static str {
        match self {
            Quality::Good => "converged",
            Quality::Poor(_) => "poor fit",
            Quality::Failed(_) => "failed",
        }
    }

    /// The reason of a poor or failed result.
    pub fn reason(&self) -> Option<&str> {
        match self {
            Quality::Good => None,
            Quality::Poor(r) | Quality::Failed(r) => Some(r),
        }
    }
}

/// The standard deviation `sigma_j` of each sensing channel's reading (MODEL.md, "Measurement
/// noise"): `W = diag(1 / sigma_j^2)` weighs the fit, and the fit test and every uncertainty
/// are in units of it.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Noise {
    /// The profile's: each cable's `noise_mm`, else `[measurement] noise_mm` (0.02 mm).
    #[default]
    Profile,
    /// One value for every channel (`--noise-mm`) [mm].
    Uniform(f64),
    /// One value per sensing channel, in cable order [mm].
    PerChannel(Vec<f64>),
}

/// Settings of the estimator.
#[derive(Debug, Clone, Default)]
pub struct EstimatorOptions {
    pub solver: SolverOptions,
    pub fit: FitOptions,
    /// The noise of the readings.
    pub noise: Noise,
}

impl EstimatorOptions {
    /// The default options with the noise of every channel set to `noise_mm` when given
    /// (`--noise-mm`), else the profile's.
    pub fn with_noise_mm(noise_mm: Option<f64>) -> EstimatorOptions {
        EstimatorOptions {
            noise: noise_mm.map_or(Noise::Profile, Noise::Uniform),
            ..EstimatorOptions::default()
        }
    }
}

/// The largest gain in `chi2` that a cable held at zero may promise while tracking keeps the
/// previous slack choice: the 0.999 quantile of chi-square with one degree of freedom.
pub const TRACKING_GAIN_LIMIT: f64 = 10.828;

/// Input the estimator refuses outright (no fit is attempted).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EstimateError {
    #[error("expected {expected} displacements (one per sensing cable), got {got}")]
    Count { expected: usize, got: usize },
    #[error("displacement d{cable} is {value}: displacements must be finite numbers")]
    NotFinite { cable: usize, value: f64 },
    #[error(
        "displacement d{cable} = {value_mm} mm is impossible for this robot (|d| <= {limit_mm} mm)"
    )]
    OutOfRange {
        cable: usize,
        value_mm: f64,
        limit_mm: f64,
    },
    #[error("slack cables: {0}")]
    Slack(String),
    #[error("the zero-tension equilibrium cannot be solved: {0}")]
    Rest(SolveError),
    #[error("noise: {0}")]
    Noise(String),
}

/// One estimate.
#[derive(Debug, Clone)]
pub struct Estimate {
    /// The displacements it was fitted to [mm].
    pub measured_mm: Vec<f64>,
    /// Actuating tensions [N], all >= 0 (NaN when failed).
    pub tensions_n: Vec<f64>,
    /// The slack cable of each segment (0-based), proximal segment first.
    pub slack: Vec<usize>,
    /// Model sensing displacements at the estimate [mm].
    pub model_mm: Vec<f64>,
    /// Measured minus model [mm].
    pub residual_mm: Vec<f64>,
    /// RMS of `residual_mm`.
    pub rms_mm: f64,
    /// The standard deviation of each reading the fit weighed it with [mm].
    pub sigma_mm: Vec<f64>,
    /// The 1-sigma of each actuating tension [N]: None for a slack cable, a cable pinned at
    /// zero, and every cable of a failed estimate.
    pub tensions_sd_n: Vec<Option<f64>>,
    /// The 1-sigma of the tip position x, y, z [mm] (NaN when failed).
    pub tip_sd_mm: [f64; 3],
    /// The 1-sigma of each disk's bend angle [deg] (empty when failed).
    pub bend_sd_deg: Vec<f64>,
    /// `chi2 = r^T W r`, the residuals weighed by their noise (NaN when failed).
    pub chi2: f64,
    /// Degrees of freedom of the fit test: readings minus free tensions.
    pub dof: usize,
    /// `P(chi2_dof > chi2)`: None when `dof = 0` (no test possible) or failed.
    pub p_value: Option<f64>,
    /// Condition number of `W^(1/2) S` over the free cables (NaN when failed).
    pub condition: f64,
    /// Smallest singular value of `W^(1/2) S` [1/N]: how many sigma of the readings the
    /// worst-seen combination of one newton moves (NaN when failed).
    pub min_singular_value: f64,
    /// Why a result is poor or failed, or that no fit test was possible (`dof = 0`).
    pub reason: Option<String>,
    /// `d delta / dT` at the equilibrium [m/N] (None when failed): the linearization the next
    /// sample of a stream starts from.
    pub sensitivities: Option<nalgebra::DMatrix<f64>>,
    /// Gauss-Newton iterations, all slack choices together.
    pub iterations: usize,
    /// Whether a fit was found (a poor fit counts as converged).
    pub converged: bool,
    pub quality: Quality,
    /// Wall time of the estimate.
    pub elapsed: Duration,
    /// Whether every slack choice was tried (false when tracking kept the previous one).
    pub searched: bool,
    /// The equilibrium shape (None when failed).
    pub equilibrium: Option<Equilibrium>,
    /// Tip position [mm] (NaN when failed).
    pub tip_mm: [f64; 3],
    /// Per-disk angles and origins (empty when failed).
    pub disks: Vec<DiskReport>,
}

impl Estimate {
    /// The slack cables as 1-based cable numbers, for people.
    pub fn slack_numbers(&self) -> Vec<usize> {
        self.slack.iter().map(|j| j + 1).collect()
    }

    /// Why a result is poor or failed, or that no fit test was possible.
    pub fn reason(&self) -> Option<&str> {
        self.reason.as_deref()
    }
}

/// The estimator for one robot: holds the model and its zero-tension equilibrium.
#[derive(Debug, Clone)]
pub struct Estimator {
    robot: Robot,
    rest: Equilibrium,
    /// `d delta / dT` at `rest` [m/N], the linearization a cold estimate starts from.
    rest_sensitivities: Option<nalgebra::DMatrix<f64>>,
    /// The factorization of `rest`'s equilibrium Jacobian, where every cold joint fit starts.
    rest_lu: DenseLu,
    opts: EstimatorOptions,
    /// The standard deviation of each sensing channel [mm].
    sigma_mm: Vec<f64>,
}

impl Estimator {
    /// Builds the estimator, solving the zero-tension equilibrium once. Refuses a noise that is
    /// not a positive finite number, or one per channel of the wrong count.
    pub fn new(robot: Robot, opts: EstimatorOptions) -> Result<Estimator, EstimateError> {
        let n = robot.sensing.len();
        let sigma_mm = match &opts.noise {
            Noise::Profile => robot.sensing_sigma_mm().to_vec(),
            Noise::Uniform(s) => vec![*s; n],
            Noise::PerChannel(v) if v.len() == n => v.clone(),
            Noise::PerChannel(v) => {
                return Err(EstimateError::Noise(format!(
                    "{} values for {n} sensing cables",
                    v.len()
                )));
            }
        };
        if sigma_mm.len() != n {
            return Err(EstimateError::Noise(format!(
                "{} values for {n} sensing cables",
                sigma_mm.len()
            )));
        }
        if let Some((j, s)) = sigma_mm
            .iter()
            .enumerate()
            .find(|(_, s)| !(s.is_finite() && **s > 0.0))
        {
            return Err(EstimateError::Noise(format!(
                "the noise of sensing cable {} must be a positive finite number of mm (got {s})",
                j + 1
            )));
        }
        let rest = rest_equilibrium(&robot, &opts.solver).map_err(EstimateError::Rest)?;
        let rest_sensitivities = sensitivities(&rest);
        let mut rest_lu = DenseLu::default();
        rest_lu.factor(&rest.eval.jacobian);
        Ok(Estimator {
            robot,
            rest,
            rest_sensitivities,
            rest_lu,
            opts,
            sigma_mm,
        })
    }

    /// The standard deviation of each sensing channel's reading that the fit uses [mm].
    pub fn sigma_mm(&self) -> &[f64] {
        &self.sigma_mm
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    pub fn options(&self) -> &EstimatorOptions {
        &self.opts
    }

    /// The zero-tension equilibrium (the robot unloaded, hanging under gravity).
    pub fn rest(&self) -> &Equilibrium {
        &self.rest
    }

    /// Checks measured displacements: count, finiteness, and the geometric limit
    /// `|d| <= tau L0` (a cable cannot shorten by more than its length in the robot).
    pub fn check_input(&self, measured_mm: &[f64]) -> Result<(), EstimateError> {
        let sensing = &self.robot.sensing;
        if measured_mm.len() != sensing.len() {
            return Err(EstimateError::Count {
                expected: sensing.len(),
                got: measured_mm.len(),
            });
        }
        for (j, (&d, cable)) in measured_mm.iter().zip(sensing).enumerate() {
            if !d.is_finite() {
                return Err(EstimateError::NotFinite {
                    cable: j + 1,
                    value: d,
                });
            }
            let limit_mm = cable.tau as f64 * self.robot.l0 * 1e3;
            if d.abs() > limit_mm {
                return Err(EstimateError::OutOfRange {
                    cable: j + 1,
                    value_mm: d,
                    limit_mm,
                });
            }
        }
        Ok(())
    }

    /// Estimates tensions and shape from `measured_mm`, warm-started from `warm` (the previous
    /// estimate of a stream) when given.
    pub fn estimate(
        &self,
        measured_mm: &[f64],
        slack: &SlackChoice,
        warm: Option<&Estimate>,
    ) -> Result<Estimate, EstimateError> {
        let started = Instant::now();
        self.check_input(measured_mm)?;
        let warm_eq = warm.and_then(|w| w.equilibrium.as_ref().map(|eq| (w, eq)));
        let start = warm_eq.map_or(&self.rest, |(_, eq)| eq);
        // The linearization at the start: the previous estimate's, computed for its
        // uncertainty, or the zero-tension state's.
        let lin = Start {
            eq: start,
            s: warm_eq.map_or(self.rest_sensitivities.as_ref(), |(w, _)| {
                w.sensitivities.as_ref()
            }),
        };
        let mut iterations = 0;

        let choices = match slack {
            SlackChoice::Fixed(v) => vec![slack::check_fixed(&self.robot, v)?],
            SlackChoice::Auto => {
                // Tracking: the previous choice first, from the previous estimate.
                if let Some((w, _)) = warm_eq
                    && let Ok(tracked) = self.fit_choice(&w.slack, measured_mm, &lin, None)
                {
                    iterations += tracked.iterations;
                    let analysis = Analysis::new(
                        &tracked.equilibrium,
                        &tracked.free,
                        measured_mm,
                        &self.sigma_mm,
                    );
                    if let Some(mut analysis) = analysis
                        && slack::keeps_tracking(&mut analysis, self.robot.actuating.len())
                    {
                        return Ok(self.finish(
                            measured_mm,
                            Ok((w.slack.clone(), tracked)),
                            iterations,
                            started,
                            false,
                            Some(analysis),
                        ));
                    }
                }
                slack::all_choices(&self.robot)
            }
        };
        Ok(self.search(measured_mm, slack, choices, &lin, iterations, started))
    }

    /// The full search from a warm estimate (after tracking rejected its choice) or cold.
    pub(crate) fn search_from(
        &self,
        measured_mm: &[f64],
        slack: &SlackChoice,
        warm: Option<&Estimate>,
        iterations: usize,
        started: Instant,
    ) -> Estimate {
        let warm_eq = warm.and_then(|w| w.equilibrium.as_ref().map(|eq| (w, eq)));
        let lin = Start {
            eq: warm_eq.map_or(&self.rest, |(_, eq)| eq),
            s: warm_eq.map_or(self.rest_sensitivities.as_ref(), |(w, _)| {
                w.sensitivities.as_ref()
            }),
        };
        let choices = match slack {
            SlackChoice::Fixed(v) => match slack::check_fixed(&self.robot, v) {
                Ok(c) => vec![c],
                Err(e) => {
                    return self.finish(measured_mm, Err(e.to_string()), 0, started, false, None);
                }
            },
            SlackChoice::Auto => slack::all_choices(&self.robot),
        };
        self.search(measured_mm, slack, choices, &lin, iterations, started)
    }

    /// Fits every choice of `choices` from `lin` and keeps the best.
    fn search(
        &self,
        measured_mm: &[f64],
        slack: &SlackChoice,
        choices: Vec<Vec<usize>>,
        lin: &Start,
        mut iterations: usize,
        started: Instant,
    ) -> Estimate {
        // Most promising choices first (by their linearized fit), so that hopeless ones can be
        // abandoned early against the best fit found so far.
        let mut ranked: Vec<(f64, Vec<usize>)> = choices
            .into_iter()
            .map(|c| {
                let rank = linear_rms(lin, &self.free_cables(&c), measured_mm, &self.sigma_mm);
                (rank, c)
            })
            .collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
        let choices: Vec<Vec<usize>> = ranked.into_iter().map(|(_, c)| c).collect();
        let best_rms = AtomicU64::new(f64::INFINITY.to_bits());
        let mut best: Option<(Vec<usize>, Fit, f64)> = None;
        let mut last_error = None;
        // In sequence, most promising first: each fit sees the best RMS of those before it
        // and a hopeless one stops early. (Threads spawned per search cost 30-166 us each and
        // on this shared 2-core machine the parallel search was no faster: issue 13.)
        // The joint fit of each choice starts from the factorization at the start.
        let warm_lu;
        let start_lu = if std::ptr::eq(lin.eq, &self.rest) {
            &self.rest_lu
        } else {
            let mut lu = DenseLu::default();
            lu.factor(&lin.eq.eval.jacobian);
            warm_lu = lu;
            &warm_lu
        };
        let mut work = JointWork::new(&self.robot);
        for choice in choices {
            let result =
                self.fit_choice_joint(&choice, measured_mm, lin, start_lu, &mut work, &best_rms);
            match result {
                Ok(fit) => {
                    iterations += fit.iterations;
                    // The best fit is the one of least chi2 (the residuals weighed by noise).
                    let residual: Vec<f64> = measured_mm
                        .iter()
                        .zip(&fit.model_mm)
                        .map(|(m, d)| m - d)
                        .collect();
                    let chi2 = uncertainty::chi2(&residual, &self.sigma_mm);
                    if best.as_ref().is_none_or(|(_, _, b)| chi2 < *b) {
                        best = Some((choice, fit, chi2));
                    }
                }
                Err(fit::FitError::Abandoned) => {}
                Err(e) => last_error = Some(e.to_string()),
            }
        }
        let outcome = best.map(|(c, f, _)| (c, f)).ok_or_else(|| {
            format!(
                "no slack choice gave a fit ({})",
                last_error.unwrap_or_else(|| "nothing tried".into())
            )
        });
        let searched = matches!(slack, SlackChoice::Auto);
        self.finish(measured_mm, outcome, iterations, started, searched, None)
    }

    /// The actuating cables that are not slack.
    fn free_cables(&self, slack: &[usize]) -> Vec<usize> {
        (0..self.robot.actuating.len())
            .filter(|j| !slack.contains(j))
            .collect()
    }

    /// The fit for one slack choice of a search by the joint Gauss-Newton from `start` (its
    /// Jacobian factored in `start_lu`), or by the nested fit when the joint one does not
    /// converge. Both reach the same point (MODEL.md's least squares subject to equilibrium);
    /// the joint one in a few model evaluations.
    fn fit_choice_joint(
        &self,
        slack: &[usize],
        measured_mm: &[f64],
        start: &Start,
        start_lu: &DenseLu,
        work: &mut JointWork,
        best_rms: &AtomicU64,
    ) -> Result<Fit, fit::FitError> {
        let ctx = JointContext {
            robot: &self.robot,
            measured_mm,
            sigma_mm: &self.sigma_mm,
            solver: &self.opts.solver,
            best_rms: Some(best_rms),
        };
        match joint::fit(&ctx, slack, start.eq, start_lu, work) {
            Ok(iterations) => {
                let eq = work.eq.clone();
                let model_mm = eq.eval.sensing_mm();
                let rms_mm = fit::rms(model_mm.iter().zip(measured_mm).map(|(a, b)| b - a));
                let pinned = (0..self.robot.actuating.len())
                    .filter(|j| !slack.contains(j) && !work.free.contains(j))
                    .collect();
                Ok(Fit {
                    tensions: eq.tensions.clone(),
                    equilibrium: eq,
                    model_mm,
                    rms_mm,
                    iterations,
                    pinned,
                    free: work.free.clone(),
                })
            }
            Err(JointFailure::Abandoned) => Err(fit::FitError::Abandoned),
            Err(JointFailure::NotConverged) => {
                self.fit_choice(slack, measured_mm, start, Some(best_rms))
            }
        }
    }

    /// The fit for one slack choice, from equilibrium `start`.
    fn fit_choice(
        &self,
        slack: &[usize],
        measured_mm: &[f64],
        start: &Start,
        best_rms: Option<&AtomicU64>,
    ) -> Result<Fit, fit::FitError> {
        let free = self.free_cables(slack);
        let guess = linear_guess(start, &free, measured_mm, &self.sigma_mm);
        let start = start.eq;
        let ctx = FitContext {
            robot: &self.robot,
            measured_mm,
            sigma_mm: &self.sigma_mm,
            solver: &self.opts.solver,
            opts: &self.opts.fit,
            best_rms,
        };
        fit_tensions(&ctx, &free, &guess, start)
    }

    /// The estimate of the chosen fit (or the failure), with its uncertainty and fit test from
    /// `analysis` (the tracking test's, when it has one) or a new analysis of the fit.
    fn finish(
        &self,
        measured_mm: &[f64],
        outcome: Result<(Vec<usize>, Fit), String>,
        iterations: usize,
        started: Instant,
        searched: bool,
        analysis: Option<Analysis>,
    ) -> Estimate {
        let n_act = self.robot.actuating.len();
        let fitted = outcome.and_then(|(slack, fit): (Vec<usize>, Fit)| {
            analysis
                .or_else(|| Analysis::new(&fit.equilibrium, &fit.free, measured_mm, &self.sigma_mm))
                .map(|a| (slack, fit, a))
                .ok_or_else(|| "the equilibrium Jacobian at the fit is singular".to_string())
        });
        match fitted {
            Ok((slack, fit, mut analysis)) => {
                let mut e = Estimate::blank(measured_mm.len(), n_act);
                e.equilibrium = Some(fit.equilibrium);
                self.fill(
                    &mut e,
                    measured_mm,
                    &slack,
                    &mut analysis,
                    iterations,
                    started,
                    searched,
                );
                e
            }
            Err(reason) => Estimate {
                measured_mm: measured_mm.to_vec(),
                sigma_mm: self.sigma_mm.clone(),
                reason: Some(reason.clone()),
                iterations,
                quality: Quality::Failed(reason),
                elapsed: started.elapsed(),
                searched,
                ..Estimate::blank(measured_mm.len(), n_act)
            },
        }
    }
}

impl Estimator {
    /// Fills `e` in place with the fit at `e.equilibrium` (which must be set) for slack choice
    /// `slack`, its uncertainty and fit test from `analysis` (made at that equilibrium with
    /// the fit's free cables): everything a converged estimate reports. Reuses the storage of
    /// `e`, so refilling an estimate of the same robot allocates nothing (unless the fit test
    /// fails and its reason is composed).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn fill(
        &self,
        e: &mut Estimate,
        measured_mm: &[f64],
        slack: &[usize],
        analysis: &mut Analysis,
        iterations: usize,
        started: Instant,
        searched: bool,
    ) {
        let Some(eq) = e.equilibrium.take() else {
            return;
        };
        let n_act = self.robot.actuating.len();
        e.measured_mm.clear();
        e.measured_mm.extend_from_slice(measured_mm);
        e.tensions_n.clear();
        e.tensions_n.extend_from_slice(&eq.tensions);
        e.slack.clear();
        e.slack.extend_from_slice(slack);
        e.model_mm.clear();
        e.model_mm.extend(eq.eval.sensing.iter().map(|d| d * 1e3));
        e.residual_mm.clear();
        e.residual_mm
            .extend(measured_mm.iter().zip(&e.model_mm).map(|(m, d)| m - d));
        e.rms_mm = fit::rms(e.residual_mm.iter().copied());
        e.sigma_mm.clear();
        e.sigma_mm.extend_from_slice(&self.sigma_mm);
        let chi2 = analysis.chi2();
        let dof = analysis.dof();
        match p_value_test(chi2, dof) {
            FitTest::Pass => {
                e.quality = Quality::Good;
                e.reason = None;
            }
            FitTest::NotPossible(_) => {
                e.quality = Quality::Good;
                if e.reason.as_deref() != Some(NO_TEST_REASON) {
                    e.reason = Some(NO_TEST_REASON.to_string());
                }
            }
            FitTest::Fail(r) => {
                e.quality = Quality::Poor(r.clone());
                e.reason = Some(r);
            }
        }
        analysis.tensions_sd_into(n_act, &mut e.tensions_sd_n);
        e.tip_sd_mm = analysis.tip_sd_mm(&self.robot, &eq);
        analysis.bend_sd_deg_into(&self.robot, &eq, &mut e.bend_sd_deg);
        e.chi2 = chi2;
        e.dof = dof;
        e.p_value = uncertainty::p_value(chi2, dof);
        e.condition = analysis.condition();
        e.min_singular_value = analysis.min_singular_value();
        match &mut e.sensitivities {
            Some(s) if s.shape() == analysis.sensitivities.shape() => {
                s.copy_from(&analysis.sensitivities)
            }
            other => *other = Some(analysis.sensitivities.clone()),
        }
        e.iterations = iterations;
        e.converged = true;
        e.searched = searched;
        let l0 = self.robot.l0;
        e.disks.clear();
        e.disks.extend((0..self.robot.n).map(|i| {
            let a = disk_angle(eq.q[3 * i], eq.q[3 * i + 1], eq.q[3 * i + 2], l0);
            let p = eq.eval.frames.p[i + 1] * 1e3;
            DiskReport {
                bend_deg: a[0].to_degrees(),
                plane_deg: a[1].to_degrees(),
                twist_deg: a[2].to_degrees(),
                origin_mm: [p[0], p[1], p[2]],
            }
        }));
        let tip = eq.eval.frames.tip() * 1e3;
        e.tip_mm = [tip[0], tip[1], tip[2]];
        e.equilibrium = Some(eq);
        e.elapsed = started.elapsed();
    }
}

/// The fit test, composing a message only when it is needed (a failed test).
fn p_value_test(chi2: f64, dof: usize) -> FitTest {
    match uncertainty::p_value(chi2, dof) {
        None if dof == 0 => FitTest::NotPossible(String::new()),
        Some(p) if p >= uncertainty::FIT_TEST_ALPHA => FitTest::Pass,
        _ => fit_test(chi2, dof),
    }
}

impl Estimate {
    /// A failed estimate's shape for `n_sensing` readings and `n_act` actuating cables: every
    /// number NaN, nothing fitted.
    fn blank(n_sensing: usize, n_act: usize) -> Estimate {
        Estimate {
            measured_mm: Vec::with_capacity(n_sensing),
            tensions_n: vec![f64::NAN; n_act],
            slack: Vec::new(),
            model_mm: vec![f64::NAN; n_sensing],
            residual_mm: vec![f64::NAN; n_sensing],
            rms_mm: f64::NAN,
            sigma_mm: Vec::with_capacity(n_sensing),
            tensions_sd_n: vec![None; n_act],
            tip_sd_mm: [f64::NAN; 3],
            bend_sd_deg: Vec::new(),
            chi2: f64::NAN,
            dof: 0,
            p_value: None,
            condition: f64::NAN,
            min_singular_value: f64::NAN,
            reason: None,
            sensitivities: None,
            iterations: 0,
            converged: false,
            quality: Quality::Failed(String::new()),
            elapsed: Duration::ZERO,
            searched: false,
            equilibrium: None,
            tip_mm: [f64::NAN; 3],
            disks: Vec::new(),
        }
    }
}

/// The linearized fit at `start` over cables `free`, each reading weighed by `1 / sigma`:
/// tension steps and the predicted RMS of the residuals in units of their sigma.
fn linear_fit(
    start: &Start,
    free: &[usize],
    measured_mm: &[f64],
    sigma_mm: &[f64],
) -> Option<(nalgebra::DVector<f64>, f64)> {
    let computed;
    let s = match start.s {
        Some(s) => s,
        None => {
            computed = sensitivities(start.eq)?;
            &computed
        }
    };
    let start = start.eq;
    // Rows in units of sigma: displacements [m] times 1e3 / sigma [mm].
    let w = |i: usize| 1e3 / sigma_mm[i];
    let sf = nalgebra::DMatrix::from_fn(s.nrows(), free.len(), |i, k| s[(i, free[k])] * w(i));
    let rhs = nalgebra::DVector::from_iterator(
        measured_mm.len(),
        measured_mm
            .iter()
            .zip(start.eval.sensing.iter())
            .enumerate()
            .map(|(i, (m, d))| (m * 1e-3 - d) * w(i)),
    );
    let dt = sf.clone().svd(true, true).solve(&rhs, 1e-12).ok()?;
    if !dt.iter().all(|x| x.is_finite()) {
        return None;
    }
    let misfit = &sf * &dt - rhs;
    let rms = misfit.norm() / (measured_mm.len().max(1) as f64).sqrt();
    Some((dt, rms))
}

/// Where the fits of one estimate start: an equilibrium and, when known, its sensitivities
/// `d delta / dT` [m/N] (None: computed when needed).
struct Start<'a> {
    eq: &'a Equilibrium,
    s: Option<&'a nalgebra::DMatrix<f64>>,
}

/// The weighted RMS the linearized fit predicts for a slack choice (infinite when it has none).
fn linear_rms(start: &Start, free: &[usize], measured_mm: &[f64], sigma_mm: &[f64]) -> f64 {
    linear_fit(start, free, measured_mm, sigma_mm).map_or(f64::INFINITY, |(_, r)| r)
}

/// Initial free tensions from the linearization at `start`: weighted least squares of
/// `S_free dT = measured - delta(start)`, added to the start's tensions, clamped at zero.
fn linear_guess(start: &Start, free: &[usize], measured_mm: &[f64], sigma_mm: &[f64]) -> Vec<f64> {
    match linear_fit(start, free, measured_mm, sigma_mm) {
        Some((dt, _)) => free
            .iter()
            .enumerate()
            .map(|(k, &j)| (start.eq.tensions[j] + dt[k]).max(0.0))
            .collect(),
        None => free
            .iter()
            .map(|&j| start.eq.tensions[j].max(0.0))
            .collect(),
    }
}
