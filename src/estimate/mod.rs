//! Estimation: from measured sensing-cable displacements to the actuating tensions, the slack
//! cables, the equilibrium shape and the quality of the fit (docs/model.md, "Estimation"). Uses
//! only `model`.
//!
//! One cable per segment is held slack (at zero): equal extra tension on a segment's cables
//! only compresses the core. Which one is either given or found by trying every choice and
//! keeping the best fit ([`slack`]). Each choice is a non-negative least-squares fit ([`fit`]).

pub mod bound;
pub mod calibrate;
pub mod dense;
pub mod filter;
pub mod fit;
mod joint;
pub mod nonnegative;
mod screen;
pub mod slack;
pub mod tracker;
pub mod uncertainty;

use crate::model::DiskReport;
use crate::model::kinematics::disk_angle;
use crate::model::profile::{
    MODEL_ERROR_MM_RANGE, NOISE_MM_RANGE, OutOfRange, PULL_THRESHOLD_RANGE, check_range,
    combined_sigma_mm,
};
use crate::model::robot::ChannelKind;
use crate::model::{Equilibrium, Robot, SolveError, SolverOptions, rest_equilibrium};
use bound::SearchBound;
use fit::{Fit, FitContext, FitOptions, fit_tensions, sensitivities};
use slack::{Choice, Verdict};
use std::time::{Duration, Instant};
pub use uncertainty::Readings;
use uncertainty::{Analysis, FitTest, NO_TEST_REASON, fit_test};

pub use filter::{FilterSettings, Filtered, TensionFilter};
pub use tracker::Tracker;

use dense::DenseLu;
use joint::{JointContext, JointFailure, JointWork};

/// Which cables are slack.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum SlackChoice {
    /// Try every choice and keep the best fit (warm-started tracking tries the previous
    /// choice first and searches again only when the tracking rules of [`slack`] say so).
    #[default]
    Auto,
    /// The operator knows: one actuating cable (0-based) per segment, proximal segment first.
    Fixed(Vec<usize>),
    /// The operator names the driven cables (0-based, `--driven`): every other cable is held
    /// at zero and only these are fitted (one cable of every segment must be held).
    Driven(Vec<usize>),
}

/// How far the result can be trusted.
#[derive(Debug, Clone, PartialEq)]
pub enum Quality {
    /// Fits within the measurement noise.
    Good,
    /// Fits, but with no degree of freedom left (`dof = 0`) no fit test was possible: the
    /// reason says so. Counted as converged.
    Untested,
    /// A fit was found but it does not explain the displacements well; the reason says why.
    Poor(String),
    /// No fit: the reason says why. The numbers of a failed estimate are NaN.
    Failed(String),
}

impl Quality {
    /// `converged`, `poor fit` or `failed`, for the status line and the logs.
    pub fn label(&self) -> &'static str {
        match self {
            Quality::Good | Quality::Untested => "converged",
            Quality::Poor(_) => "poor fit",
            Quality::Failed(_) => "failed",
        }
    }

    /// The reason of a poor or failed result.
    pub fn reason(&self) -> Option<&str> {
        match self {
            Quality::Good => None,
            Quality::Untested => Some(NO_TEST_REASON),
            Quality::Poor(r) | Quality::Failed(r) => Some(r),
        }
    }
}

/// A value for every sensing channel \[mm\]: the instrument noise or the model error of each
/// reading (docs/model.md, "Measurement noise"). `W = diag(1 / sigma_j^2)` with `sigma_j^2 =
/// noise_j^2 + model_error_j^2` weighs the fit, and the fit test and every uncertainty are in
/// units of it.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum ChannelValues {
    /// The profile's: each cable's own value, else the `[measurement]` one.
    #[default]
    Profile,
    /// One value for every channel (`--noise-mm`, `--model-error-mm`) \[mm\].
    Uniform(f64),
    /// One value per sensing channel, in cable order \[mm\].
    PerChannel(Vec<f64>),
}

/// The instrument noise of the readings.
pub type Noise = ChannelValues;
/// The model error of the readings.
pub type ModelError = ChannelValues;

impl ChannelValues {
    /// One value per channel: `profile`'s when [`ChannelValues::Profile`]. `what` names the
    /// values in the message of a wrong count.
    fn resolve(&self, profile: &[f64], what: &'static str) -> Result<Vec<f64>, ChannelValuesError> {
        let n = profile.len();
        match self {
            ChannelValues::Profile => Ok(profile.to_vec()),
            ChannelValues::Uniform(s) => Ok(vec![*s; n]),
            ChannelValues::PerChannel(v) if v.len() == n => Ok(v.clone()),
            ChannelValues::PerChannel(v) => Err(ChannelValuesError::Count {
                what,
                given: v.len(),
                channels: n,
            }),
        }
    }
}

/// A noise or a model error the estimator cannot use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChannelValuesError {
    /// Values given for another number of channels than the robot's.
    #[error("{given} {what} values for {channels} sensing cables")]
    Count {
        /// `noise` or `model error`.
        what: &'static str,
        /// The number of values given.
        given: usize,
        /// The robot's sensing cables.
        channels: usize,
    },
    /// One channel's value is outside its range.
    #[error("the {what} of sensing cable {cable} {range}")]
    Range {
        /// `noise` or `model error`.
        what: &'static str,
        /// The sensing cable, 1-based.
        cable: usize,
        /// The value and the range it must be in.
        range: OutOfRange,
    },
}

/// Settings of the estimator.
#[derive(Debug, Clone, Default)]
pub struct EstimatorOptions {
    /// Settings of the equilibrium solver.
    pub solver: SolverOptions,
    /// Settings of the tension fit for one slack choice.
    pub fit: FitOptions,
    /// The instrument noise of the readings.
    pub noise: Noise,
    /// The model error of the readings.
    pub model_error: ModelError,
    /// `tau` of the rule of parsimony (docs/model.md, "Which cables pull"); None: the profile's
    /// `[estimation] pull_threshold_chi2`.
    pub pull_threshold_chi2: Option<f64>,
}

impl EstimatorOptions {
    /// The default options with the noise of every channel set to `noise_mm` when given
    /// (`--noise-mm`), else the profile's.
    pub fn with_noise_mm(noise_mm: Option<f64>) -> EstimatorOptions {
        EstimatorOptions::with_readings(noise_mm, None)
    }

    /// The default options with the noise and the model error of every channel set when
    /// given (`--noise-mm`, `--model-error-mm`), else the profile's.
    pub fn with_readings(noise_mm: Option<f64>, model_error_mm: Option<f64>) -> EstimatorOptions {
        EstimatorOptions {
            noise: noise_mm.map_or(Noise::Profile, Noise::Uniform),
            model_error: model_error_mm.map_or(ModelError::Profile, ModelError::Uniform),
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
    /// The number of readings is not the robot's.
    #[error("expected {expected} readings ({names}), got {got}")]
    Count {
        /// The robot's number of readings.
        expected: usize,
        /// The number of readings given.
        got: usize,
        /// The readings' names in order: `d1..d3`, `d1..d3, a1, a2`.
        names: String,
    },
    /// A reading of an encoder, a load cell or the tracker is not finite or out of reason.
    #[error("reading {name} is {value}: {must}")]
    Reading {
        /// The reading's name: `a1`, `f2`, `px`.
        name: String,
        /// The reading given [mm; N for a load cell].
        value: f64,
        /// What the reading must be, for the message.
        must: String,
    },
    /// A sensing cable's displacement is not finite.
    #[error("displacement d{cable} is {value}: displacements must be finite numbers")]
    NotFinite {
        /// The sensing cable, 1-based (as in `d1`).
        cable: usize,
        /// The displacement given \[mm\].
        value: f64,
    },
    /// A sensing cable's displacement is more than its length in the robot allows:
    /// `|d| > tau L0`.
    #[error(
        "displacement d{cable} = {value_mm} mm is impossible for this robot (|d| <= {limit_mm} mm)"
    )]
    OutOfRange {
        /// The sensing cable, 1-based (as in `d1`).
        cable: usize,
        /// The displacement given \[mm\].
        value_mm: f64,
        /// The geometric limit `tau L0` of this cable \[mm\].
        limit_mm: f64,
    },
    /// The operator's slack cables do not fit the robot (`--slack`); the message says why.
    #[error("slack cables: {0}")]
    Slack(String),
    /// The operator's driven cables do not fit the robot (`--driven`); the message says why.
    #[error("driven cables: {0}")]
    Driven(String),
    /// The zero-tension equilibrium does not solve.
    #[error("the zero-tension equilibrium cannot be solved: {0}")]
    Rest(SolveError),
    /// A noise is out of range or given for the wrong number of channels.
    #[error("noise: {0}")]
    Noise(ChannelValuesError),
    /// A model error is out of range or given for the wrong number of channels.
    #[error("model error: {0}")]
    ModelError(ChannelValuesError),
    /// The pull threshold `tau` is out of range.
    #[error("pull threshold: {0}")]
    PullThreshold(OutOfRange),
}

/// Why an estimate has no fit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
enum Failure {
    /// The slack or driven cables given do not fit the robot.
    #[error("{0}")]
    Refused(EstimateError),
    /// Every slack choice failed or was abandoned; the last failure, if any, says why.
    #[error("no slack choice gave a fit ({})", .0.as_ref().map_or("nothing tried".to_string(), |e| e.to_string()))]
    NoChoice(Option<fit::FitError>),
    /// The fit's equilibrium has a singular Jacobian: no sensitivities.
    #[error("the equilibrium Jacobian at the fit is singular")]
    SingularJacobian,
}

/// One estimate.
#[derive(Debug, Clone)]
pub struct Estimate {
    /// The displacements it was fitted to \[mm\].
    pub measured_mm: Vec<f64>,
    /// Actuating tensions \[N\], all >= 0 (NaN when failed).
    pub tensions_n: Vec<f64>,
    /// The slack cable of each segment (0-based), proximal segment first.
    pub slack: Vec<usize>,
    /// The other cables at zero (0-based, ascending): pinned by the bound `T >= 0`, by the
    /// rule of parsimony (they do not earn their place), or not driven (`--driven`). Like a
    /// slack cable, a pinned one has no sd.
    pub pinned: Vec<usize>,
    /// The cables a tracked fit of the next sample holds at zero (0-based): the slack ones,
    /// those pinned by parsimony and those not driven (a cable pinned by the bound is fitted
    /// again).
    pub held: Vec<usize>,
    /// The model's value of every reading at the estimate, in the robot's channel order and
    /// the readings' units [mm; N for a load cell].
    pub model_mm: Vec<f64>,
    /// Measured minus model, every reading [mm; N for a load cell].
    pub residual_mm: Vec<f64>,
    /// RMS of the sensing cables' residuals \[mm\] (the other sensors' are in
    /// `residual_mm`, weighed into `chi2`).
    pub rms_mm: f64,
    /// The standard deviation of each reading the fit weighed it with \[mm\]:
    /// `sqrt(noise^2 + model_error^2)`.
    pub sigma_mm: Vec<f64>,
    /// The 1-sigma of each actuating tension \[N\]: None for a slack cable, a cable pinned at
    /// zero, and every cable of a failed estimate.
    pub tensions_sd_n: Vec<Option<f64>>,
    /// The 1-sigma of the tip position x, y, z \[mm\] (NaN when failed).
    pub tip_sd_mm: [f64; 3],
    /// The 1-sigma of each disk's bend angle \[deg\] (empty when failed).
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
    /// `d h / dT` of every reading at the equilibrium [reading units per N] (None when failed):
    /// the linearization the next sample of a stream starts from.
    pub sensitivities: Option<nalgebra::DMatrix<f64>>,
    /// Gauss-Newton iterations, all slack choices together.
    pub iterations: usize,
    /// Good, poor fit or failed, with the reason.
    pub quality: Quality,
    /// Wall time of the estimate.
    pub elapsed: Duration,
    /// Whether every slack choice was tried (false when tracking kept the previous one).
    pub searched: bool,
    /// When the last full search found this choice a poor fit, its `chi2`: a stream that no
    /// choice explains is then tracked, not searched on every sample, until its `chi2` rises
    /// by more than [`TRACKING_GAIN_LIMIT`] above it (docs/model.md, "Tracking a stream").
    pub unexplained_chi2: Option<f64>,
    /// The equilibrium shape (None when failed).
    pub equilibrium: Option<Equilibrium>,
    /// Tip position \[mm\] (NaN when failed).
    pub tip_mm: [f64; 3],
    /// Per-disk angles and origins (empty when failed).
    pub disks: Vec<DiskReport>,
}

impl Estimate {
    /// Whether a fit was found (a poor fit counts as converged): the quality is not
    /// [`Quality::Failed`].
    pub fn converged(&self) -> bool {
        !matches!(self.quality, Quality::Failed(_))
    }

    /// Why the result is poor or failed, or that no fit test was possible (`dof = 0`).
    pub fn reason(&self) -> Option<&str> {
        self.quality.reason()
    }

    /// The slack cables as 1-based cable numbers, for people.
    pub fn slack_numbers(&self) -> Vec<usize> {
        self.slack.iter().map(|j| j + 1).collect()
    }

    /// The pinned cables as 1-based cable numbers, for people.
    pub fn pinned_numbers(&self) -> Vec<usize> {
        self.pinned.iter().map(|j| j + 1).collect()
    }

    /// The cables that pull: neither slack nor pinned, tension above 0.
    pub fn pulling(&self) -> usize {
        (0..self.tensions_n.len())
            .filter(|j| {
                !self.slack.contains(j) && !self.pinned.contains(j) && self.tensions_n[*j] > 0.0
            })
            .count()
    }

    /// The score a search ranks this fit by (docs/model.md, "Which cables pull"): `chi2 + tau *`
    /// [`Estimate::pulling`] (NaN when failed).
    pub fn score(&self, tau: f64) -> f64 {
        self.chi2 + tau * self.pulling() as f64
    }
}

/// The fit of one choice with its score (docs/model.md, "Which cables pull"): `chi2 + tau *
/// pulling`.
struct Candidate {
    choice: Choice,
    fit: Fit,
    chi2: f64,
    pulling: usize,
    score: f64,
}

impl Candidate {
    fn new(choice: Choice, fit: Fit, readings: Readings, tau: f64) -> Self {
        let residual: Vec<f64> = readings
            .values
            .iter()
            .zip(&fit.model_mm)
            .map(|(m, d)| m - d)
            .collect();
        let chi2 = uncertainty::chi2(&residual, readings.sigma_mm);
        let pulling = fit.free.iter().filter(|&&j| fit.tensions[j] > 0.0).count();
        Candidate {
            choice,
            fit,
            chi2,
            pulling,
            score: chi2 + tau * pulling as f64,
        }
    }

    /// Whether this fit is better than `other`: a smaller score; on a tie fewer pulling
    /// cables, then a smaller `chi2`.
    fn beats(&self, other: &Candidate) -> bool {
        self.score
            .total_cmp(&other.score)
            .then(self.pulling.cmp(&other.pulling))
            .then(self.chi2.total_cmp(&other.chi2))
            .is_lt()
    }
}

/// The estimator for one robot: holds the model and its zero-tension equilibrium.
#[derive(Debug, Clone)]
pub struct Estimator {
    robot: Robot,
    rest: Equilibrium,
    /// `d h / dT` at `rest` [reading units per N], the linearization a cold estimate starts
    /// from.
    rest_sensitivities: Option<nalgebra::DMatrix<f64>>,
    /// The factorization of `rest`'s equilibrium Jacobian, where every cold joint fit starts.
    rest_lu: DenseLu,
    opts: EstimatorOptions,
    /// The instrument noise of each sensing channel [mm].
    noise_mm: Vec<f64>,
    /// The model error of each sensing channel [mm].
    model_error_mm: Vec<f64>,
    /// The standard deviation `sqrt(noise^2 + model_error^2)` of each sensing channel [mm].
    sigma_mm: Vec<f64>,
    /// `tau` of the rule of parsimony (0: off).
    pull_threshold_chi2: f64,
}

/// Refuses the first value of `values` outside `range`, naming its channel.
fn check_channels(
    values: &[f64],
    range: (f64, f64),
    what: &'static str,
) -> Result<(), ChannelValuesError> {
    values.iter().enumerate().try_for_each(|(j, &v)| {
        check_range(v, range, " mm").map_err(|range| ChannelValuesError::Range {
            what,
            cable: j + 1,
            range,
        })
    })
}

impl Estimator {
    /// Builds the estimator, solving the zero-tension equilibrium once. Refuses a noise, a
    /// model error or a pull threshold outside its range (`NOISE_MM_RANGE`, ...), or values per
    /// channel of the wrong count.
    pub fn new(robot: Robot, opts: EstimatorOptions) -> Result<Estimator, EstimateError> {
        let noise_mm = opts
            .noise
            .resolve(&robot.sensing_noise_mm, "noise")
            .map_err(EstimateError::Noise)?;
        let model_error_mm = opts
            .model_error
            .resolve(&robot.sensing_model_error_mm, "model error")
            .map_err(EstimateError::ModelError)?;
        check_channels(&noise_mm, NOISE_MM_RANGE, "noise").map_err(EstimateError::Noise)?;
        check_channels(&model_error_mm, MODEL_ERROR_MM_RANGE, "model error")
            .map_err(EstimateError::ModelError)?;
        let pull_threshold_chi2 = opts
            .pull_threshold_chi2
            .unwrap_or(robot.pull_threshold_chi2);
        check_range(pull_threshold_chi2, PULL_THRESHOLD_RANGE, "")
            .map_err(EstimateError::PullThreshold)?;
        // The sensing cables' sigma, then the other channels' own noise (docs/model.md, "More
        // sensors in the same fit").
        let mut sigma_mm = combined_sigma_mm(&noise_mm, &model_error_mm);
        sigma_mm.extend_from_slice(&robot.reading_noise()[noise_mm.len()..]);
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
            noise_mm,
            model_error_mm,
            sigma_mm,
            pull_threshold_chi2,
        })
    }

    /// The standard deviation `sqrt(noise^2 + model_error^2)` of each sensing channel's
    /// reading that the fit uses \[mm\].
    pub fn sigma_mm(&self) -> &[f64] {
        &self.sigma_mm
    }

    /// `values` (one sample, every channel) with the sigma the fit weighs them by.
    pub fn readings<'a>(&'a self, values: &'a [f64]) -> Readings<'a> {
        Readings {
            values,
            sigma_mm: &self.sigma_mm,
        }
    }

    /// The instrument noise of each sensing channel \[mm\].
    pub fn noise_mm(&self) -> &[f64] {
        &self.noise_mm
    }

    /// The model error of each sensing channel \[mm\].
    pub fn model_error_mm(&self) -> &[f64] {
        &self.model_error_mm
    }

    /// `tau` of the rule of parsimony (0: the lowest chi2 wins).
    pub fn pull_threshold_chi2(&self) -> f64 {
        self.pull_threshold_chi2
    }

    /// The robot the estimator was built for.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The settings the estimator was built with.
    pub fn options(&self) -> &EstimatorOptions {
        &self.opts
    }

    /// The zero-tension equilibrium (the robot unloaded, hanging under gravity).
    pub fn rest(&self) -> &Equilibrium {
        &self.rest
    }

    /// Checks the readings of a sample (every channel, in [`Robot::channels`] order): count,
    /// finiteness, the geometric limit of a displacement `|d| <= tau L0` (a cable cannot
    /// shorten by more than its length in the robot), and a load cell's tension and a tracked
    /// tip within reason (1e5 N, 1e4 mm).
    pub fn check_input(&self, measured_mm: &[f64]) -> Result<(), EstimateError> {
        let sensing = &self.robot.sensing;
        let expected = self.robot.reading_count();
        if measured_mm.len() != expected {
            return Err(EstimateError::Count {
                expected,
                got: measured_mm.len(),
                names: reading_names(&self.robot),
            });
        }
        // The other channels (the sensing ones below): encoders, load cells, the tracker.
        let robot = &self.robot;
        let others = measured_mm[sensing.len()..].iter();
        let kinds = robot
            .encoders
            .iter()
            .map(|e| ChannelKind::Encoder(e.cable))
            .chain(
                robot
                    .load_cells
                    .iter()
                    .map(|l| ChannelKind::LoadCell(l.cable)),
            )
            .chain(
                (0..3)
                    .filter(|_| robot.tracker.is_some())
                    .map(ChannelKind::Tracker),
            );
        for (&v, kind) in others.zip(kinds) {
            let (limit, unit) = match kind {
                ChannelKind::LoadCell(_) => (1e5, "N"),
                ChannelKind::Encoder(j) => {
                    (robot.actuating[j].tau as f64 * robot.l0 * 1e3 + 1e3, "mm")
                }
                _ => (1e4, "mm"),
            };
            if !v.is_finite() || v.abs() > limit {
                return Err(EstimateError::Reading {
                    name: kind.name(),
                    value: v,
                    must: format!("readings must be finite numbers within +-{limit} {unit}"),
                });
            }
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

    /// Checks an operator's slack cables or driven cables against the robot (one slack
    /// cable per segment; driven cables that exist, once each, one cable of each segment
    /// left at zero), so that a stream or a batch can refuse them before its first row.
    pub fn check_slack(&self, slack: &SlackChoice) -> Result<(), EstimateError> {
        self.fixed_choice(slack).map(|_| ())
    }

    /// The one choice an operator's `slack` fixes (None for [`SlackChoice::Auto`]).
    pub(crate) fn fixed_choice(
        &self,
        slack: &SlackChoice,
    ) -> Result<Option<Choice>, EstimateError> {
        Ok(match slack {
            SlackChoice::Auto => None,
            SlackChoice::Fixed(v) => Some(Choice::fixed(slack::check_fixed(&self.robot, v)?)),
            SlackChoice::Driven(v) => Some(slack::check_driven(&self.robot, v)?),
        })
    }

    /// Whether the rule of parsimony applies to fits asked for with `slack` (not with
    /// `--driven`: the operator named the cables that pull).
    fn parsimony(&self, slack: &SlackChoice) -> bool {
        self.pull_threshold_chi2 > 0.0 && !matches!(slack, SlackChoice::Driven(_))
    }

    /// Estimates tensions and shape from `measured_mm`, warm-started from `warm` (the previous
    /// estimate of a stream) when given: then tracked by the rules of [`slack`].
    pub fn estimate(
        &self,
        measured_mm: &[f64],
        slack: &SlackChoice,
        warm: Option<&Estimate>,
    ) -> Result<Estimate, EstimateError> {
        let started = Instant::now();
        self.check_input(measured_mm)?;
        let fixed = self.fixed_choice(slack)?;
        let warm = warm.filter(|w| w.equilibrium.is_some());
        let mut iterations = 0;
        if let Some(w) = warm
            && let Some(e) = self.track_nested(measured_mm, slack, w, &mut iterations, started)
        {
            return Ok(e);
        }
        let choices = match fixed {
            Some(c) => vec![c],
            None => slack::choices(&self.robot),
        };
        let lin = self.start(warm);
        Ok(self.search(measured_mm, slack, choices, &lin, iterations, started))
    }

    /// Where the fits of a sample start: the warm estimate's equilibrium and linearization, or
    /// the zero-tension state's.
    fn start<'a>(&'a self, warm: Option<&'a Estimate>) -> Start<'a> {
        match warm.and_then(|w| w.equilibrium.as_ref().map(|eq| (w, eq))) {
            Some((w, eq)) => Start {
                eq,
                s: w.sensitivities.as_ref(),
            },
            None => Start {
                eq: &self.rest,
                s: self.rest_sensitivities.as_ref(),
            },
        }
    }

    /// The cables a tracked fit of `slack` holds at zero after the warm estimate `w`.
    pub(crate) fn tracked_choice(
        &self,
        slack: &SlackChoice,
        w: &Estimate,
    ) -> Result<Choice, EstimateError> {
        Ok(match self.fixed_choice(slack)? {
            None => Choice {
                slack: w.slack.clone(),
                held: w.held.clone(),
                base: w.slack.len(),
            },
            Some(c) if matches!(slack, SlackChoice::Fixed(_)) && c.slack == w.slack => Choice {
                base: c.slack.len(),
                slack: c.slack,
                held: w.held.clone(),
            },
            Some(c) => c,
        })
    }

    /// The tracked estimate of a warm-started sample by the nested fit: the previous choice
    /// (with the cables it held at zero) fitted from `w`, a weak cable pinned, and kept by the
    /// tracking rules; None when they ask for a search.
    fn track_nested(
        &self,
        measured_mm: &[f64],
        slack: &SlackChoice,
        w: &Estimate,
        iterations: &mut usize,
        started: Instant,
    ) -> Option<Estimate> {
        let mut choice = self.tracked_choice(slack, w).ok()?;
        let mut pinned_from: Option<Equilibrium> = None;
        loop {
            let start = match &pinned_from {
                Some(eq) => Start { eq, s: None },
                None => self.start(Some(w)),
            };
            let fit = self
                .fit_choice(&choice.held, measured_mm, &start, None)
                .ok()?;
            *iterations += fit.iterations;
            let mut analysis =
                Analysis::new(&fit.equilibrium, &fit.free, self.readings(measured_mm))?;
            let unexplained = w.unexplained_chi2;
            match self.verdict(
                &mut analysis,
                &fit.tensions,
                &choice.slack,
                slack,
                unexplained,
            ) {
                Verdict::Search => return None,
                Verdict::Pin(c) => {
                    choice.held.push(c);
                    pinned_from = Some(fit.equilibrium);
                }
                Verdict::Keep { unexplained_chi2 } => {
                    let mut e = self.finish(
                        measured_mm,
                        Ok((choice, fit)),
                        *iterations,
                        started,
                        false,
                        Some(analysis),
                    );
                    e.unexplained_chi2 = unexplained_chi2;
                    return Some(e);
                }
            }
        }
    }

    /// The tracking rules' verdict on a tracked fit (its `analysis`, its `tensions`) with the
    /// slack cables `slack_cables`, asked for with `slack`, after an estimate whose
    /// [`Estimate::unexplained_chi2`] was `unexplained_chi2`.
    pub(crate) fn verdict(
        &self,
        analysis: &mut Analysis,
        tensions: &[f64],
        slack_cables: &[usize],
        slack: &SlackChoice,
        unexplained_chi2: Option<f64>,
    ) -> Verdict {
        let rules = slack::Rules {
            may_search: !matches!(slack, SlackChoice::Driven(_)),
            fixed_slack: match slack {
                SlackChoice::Fixed(_) => slack_cables,
                _ => &[],
            },
            tau: if self.parsimony(slack) {
                self.pull_threshold_chi2
            } else {
                0.0
            },
            unexplained_chi2,
            segments: &self.robot.segments,
        };
        slack::verdict(analysis, tensions, &rules)
    }

    /// One slack choice (0-based, one cable per segment) fitted alone from `warm`'s state (or
    /// cold), exactly as a search fits it, with the rule of parsimony: what the search
    /// compares its choices by ([`Estimate::score`]). No tracking rule is applied.
    pub fn fit_slack_choice(
        &self,
        measured_mm: &[f64],
        slack_cables: &[usize],
        warm: Option<&Estimate>,
    ) -> Result<Estimate, EstimateError> {
        let started = Instant::now();
        self.check_input(measured_mm)?;
        let fixed = SlackChoice::Fixed(slack_cables.to_vec());
        let choice = Choice::fixed(slack::check_fixed(&self.robot, slack_cables)?);
        let lin = self.start(warm.filter(|w| w.equilibrium.is_some()));
        Ok(self.search(measured_mm, &fixed, vec![choice], &lin, 0, started))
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
        let choices = match self.fixed_choice(slack) {
            Ok(Some(c)) => vec![c],
            Ok(None) => slack::choices(&self.robot),
            Err(e) => {
                return self.finish(
                    measured_mm,
                    Err(Failure::Refused(e)),
                    0,
                    started,
                    false,
                    None,
                );
            }
        };
        let lin = self.start(warm);
        self.search(measured_mm, slack, choices, &lin, iterations, started)
    }

    /// Fits every choice of `choices` from `lin` (each with the rule of parsimony) and keeps
    /// the one of least score.
    fn search(
        &self,
        measured_mm: &[f64],
        slack: &SlackChoice,
        choices: Vec<Choice>,
        lin: &Start,
        mut iterations: usize,
        started: Instant,
    ) -> Estimate {
        // Most promising choices first (by their linearized fit), so that hopeless ones can be
        // abandoned early against the best fit found so far.
        let mut ranked: Vec<(f64, Choice)> = choices
            .into_iter()
            .map(|c| {
                let rank = linear_rms(lin, &self.free_cables(&c.held), self.readings(measured_mm));
                (rank, c)
            })
            .collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
        let bound = SearchBound::default();
        let mut best: Option<Candidate> = None;
        let mut last_error = None;
        // In sequence, most promising first: each fit sees the best score of those before it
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
        let parsimony = self.parsimony(slack);
        // Fitted from the back: the most promising choice last in the vector.
        ranked.reverse();
        let readings = self.readings(measured_mm);
        while let Some((_, choice)) = ranked.pop() {
            let fits = Fits {
                measured_mm,
                start_lu,
                bound: &bound,
            };
            match self.fit_candidate(choice, lin, &fits, &mut work, parsimony) {
                Ok(candidate) => {
                    iterations += candidate.fit.iterations;
                    bound.offer(candidate.score);
                    if best.as_ref().is_none_or(|b| candidate.beats(b)) {
                        self.screen(&candidate, &mut ranked, &bound, readings);
                        best = Some(candidate);
                    }
                }
                Err(fit::FitError::Abandoned) => {}
                Err(e) => last_error = Some(e),
            }
        }
        let outcome = best
            .map(|c| (c.choice, c.fit))
            .ok_or(Failure::NoChoice(last_error));
        let searched = matches!(slack, SlackChoice::Auto);
        let mut e = self.finish(measured_mm, outcome, iterations, started, searched, None);
        // A reading no choice explains is tracked from here, not searched again on every
        // sample (docs/model.md, "Tracking a stream").
        if matches!(e.quality, Quality::Poor(_)) && !matches!(slack, SlackChoice::Driven(_)) {
            e.unexplained_chi2 = Some(e.chi2);
        }
        e
    }

    /// The choices of a search still to fit (`pending`, fitted from the back) judged by the
    /// linearization at the new best fit `best` (module `screen`): a choice is dropped when
    /// its promised `chi2` exceeds the best score by more than that score and by more than
    /// 10.83 (the promise would have to be wrong by half and by more than the 0.999 quantile
    /// of one degree of freedom: over 8 500 fits of random rows and sweeps the exact `chi2`
    /// was never under 0.975 times the promise), or is far worse by the bound's rule; the
    /// rest are ordered most promising last. Left as they are when the linearization cannot
    /// say.
    fn screen(
        &self,
        best: &Candidate,
        pending: &mut Vec<(f64, Choice)>,
        bound: &SearchBound,
        readings: Readings,
    ) {
        if pending.is_empty() {
            return;
        }
        let eq = &best.fit.equilibrium;
        let Some(s) = sensitivities(eq) else {
            return;
        };
        let n = readings.values.len();
        for (rank, choice) in pending.iter_mut() {
            let free = self.free_cables(&choice.held);
            *rank = screen::promised_chi2(eq, &s, &free, readings).unwrap_or(f64::NEG_INFINITY);
        }
        let best_score = bound.best();
        let hopeless =
            |p: f64| bound.far_worse(p, n) || p - best_score > best_score.max(TRACKING_GAIN_LIMIT);
        pending.retain(|(p, _)| !hopeless(*p));
        pending.sort_by(|a, b| b.0.total_cmp(&a.0));
    }

    /// The fit of one choice of a search and, with `parsimony`, its backward elimination:
    /// while the pulling cable of least `z^2 = T^2 / C_ii` has `z^2 < tau`, it is pinned at
    /// zero and the choice fitted again from there, kept when the score is smaller
    /// (docs/model.md, "Which cables pull"). The iterations of every fit are in the result's.
    fn fit_candidate(
        &self,
        choice: Choice,
        lin: &Start,
        fits: &Fits,
        work: &mut JointWork,
        parsimony: bool,
    ) -> Result<Candidate, fit::FitError> {
        let tau = self.pull_threshold_chi2;
        let measured_mm = fits.measured_mm;
        let fit = self.fit_choice_joint(&choice.held, lin, fits, work)?;
        let mut iterations = fit.iterations;
        let mut best = Candidate::new(choice, fit, self.readings(measured_mm), tau);
        while parsimony && best.pulling > 0 {
            // The joint fit leaves its analysis in `work`; the nested one does not.
            let own;
            let analysis = if work.analysis.free == best.fit.free {
                &work.analysis
            } else {
                match Analysis::new(
                    &best.fit.equilibrium,
                    &best.fit.free,
                    self.readings(measured_mm),
                ) {
                    Some(a) => {
                        own = a;
                        &own
                    }
                    None => break,
                }
            };
            let Some((c, z2)) = analysis.weakest_pulling(&best.fit.tensions) else {
                break;
            };
            if z2 >= tau {
                break;
            }
            let mut held = best.choice.held.clone();
            held.push(c);
            let from = Start {
                eq: &best.fit.equilibrium,
                s: None,
            };
            let Ok(fit) = self.fit_choice_joint(&held, &from, fits, work) else {
                break;
            };
            iterations += fit.iterations;
            let choice = Choice {
                slack: best.choice.slack.clone(),
                held,
                base: best.choice.base,
            };
            let next = Candidate::new(choice, fit, self.readings(measured_mm), tau);
            if !next.beats(&best) {
                break;
            }
            best = next;
        }
        best.fit.iterations = iterations;
        Ok(best)
    }

    /// The actuating cables that are not held at zero.
    fn free_cables(&self, held: &[usize]) -> Vec<usize> {
        (0..self.robot.actuating.len())
            .filter(|j| !held.contains(j))
            .collect()
    }

    /// The fit with the cables `held` at zero by the joint Gauss-Newton from `start` (when
    /// `start` is where the search started, its Jacobian is factored in `fits.start_lu`; else
    /// the first step factors afresh), or by the nested fit when the joint one does not
    /// converge. Both reach the same point (docs/model.md's least squares subject to equilibrium);
    /// the joint one in a few model evaluations.
    fn fit_choice_joint(
        &self,
        held: &[usize],
        start: &Start,
        fits: &Fits,
        work: &mut JointWork,
    ) -> Result<Fit, fit::FitError> {
        let measured_mm = fits.measured_mm;
        let ctx = JointContext {
            robot: &self.robot,
            readings: self.readings(measured_mm),
            solver: &self.opts.solver,
            bound: Some(fits.bound),
        };
        match joint::fit(&ctx, held, start.eq, fits.start_lu, work) {
            Ok(iterations) => {
                let eq = work.eq.clone();
                let model_mm = eq.eval.readings.as_slice().to_vec();
                let rms_mm = fit::rms(
                    model_mm
                        .iter()
                        .zip(measured_mm)
                        .take(self.robot.sensing.len())
                        .map(|(a, b)| b - a),
                );
                let pinned = (0..self.robot.actuating.len())
                    .filter(|j| !held.contains(j) && !work.free.contains(j))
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
                // The nested fit leaves no analysis in `work`.
                work.analysis.free.clear();
                self.fit_choice(held, measured_mm, start, Some(fits.bound))
            }
        }
    }

    /// The fit with the cables `held` at zero, from equilibrium `start` (the nested fit).
    fn fit_choice(
        &self,
        held: &[usize],
        measured_mm: &[f64],
        start: &Start,
        bound: Option<&SearchBound>,
    ) -> Result<Fit, fit::FitError> {
        let free = self.free_cables(held);
        let guess = linear_guess(start, &free, self.readings(measured_mm));
        let start = start.eq;
        let ctx = FitContext {
            robot: &self.robot,
            readings: self.readings(measured_mm),
            solver: &self.opts.solver,
            opts: &self.opts.fit,
            bound,
        };
        fit_tensions(&ctx, &free, &guess, start)
    }

    /// The estimate of the chosen fit (or the failure), with its uncertainty and fit test from
    /// `analysis` (the tracking test's, when it has one) or a new analysis of the fit.
    fn finish(
        &self,
        measured_mm: &[f64],
        outcome: Result<(Choice, Fit), Failure>,
        iterations: usize,
        started: Instant,
        searched: bool,
        analysis: Option<Analysis>,
    ) -> Estimate {
        let n_act = self.robot.actuating.len();
        let fitted = outcome.and_then(|(choice, fit): (Choice, Fit)| {
            analysis
                .or_else(|| Analysis::new(&fit.equilibrium, &fit.free, self.readings(measured_mm)))
                .map(|a| (choice, fit, a))
                .ok_or(Failure::SingularJacobian)
        });
        match fitted {
            Ok((choice, fit, mut analysis)) => {
                let mut e = Estimate::blank(measured_mm.len(), n_act);
                e.equilibrium = Some(fit.equilibrium);
                self.fill(
                    &mut e,
                    measured_mm,
                    (&choice.slack, &choice.held, choice.base),
                    &mut analysis,
                    iterations,
                    started,
                    searched,
                );
                e
            }
            Err(failure) => Estimate {
                measured_mm: measured_mm.to_vec(),
                sigma_mm: self.sigma_mm.clone(),
                iterations,
                quality: Quality::Failed(failure.to_string()),
                elapsed: started.elapsed(),
                searched,
                ..Estimate::blank(measured_mm.len(), n_act)
            },
        }
    }
}

impl Estimator {
    /// Why a fit is poor, in the operator's terms: the residuals against the sigma the readings
    /// were declared with, and what to do (docs/model.md, "Measurement noise": most often the model
    /// error is larger than declared).
    fn poor_fit_reason(&self, rms_mm: f64, chi2: f64, dof: usize) -> String {
        format!(
            "the readings do not fit: RMS residual {rms_mm:.3} mm against {} (chi2 = {chi2:.1} \
             for {dof} degree{} of freedom); declare the model error (n in the app, --model-error-mm) or \
             measure it with calibrate, then check the zero and the cable order",
            readings_label(&self.noise_mm, &self.model_error_mm),
            if dof == 1 { "" } else { "s" }
        )
    }
}

/// `d1..d3`, or `d1..d3, a1, f2, px..pz`: the readings of one sample by name.
pub fn reading_names(robot: &Robot) -> String {
    let names: Vec<String> = robot.channels().into_iter().map(|c| c.name()).collect();
    let n = robot.sensing.len();
    let mut parts = Vec::new();
    if n > 0 {
        parts.push(if n == 1 {
            "d1".to_string()
        } else {
            format!("d1..d{n}")
        });
    }
    parts.extend(names[n..].iter().cloned());
    parts.join(", ")
}

/// `noise 0.02 + model 0.23 mm`: the two parts of the readings' sigma (a range `0.02-0.05`
/// where the channels differ).
pub fn readings_label(noise_mm: &[f64], model_error_mm: &[f64]) -> String {
    format!(
        "noise {} + model {} mm",
        value_or_range(noise_mm),
        value_or_range(model_error_mm)
    )
}

/// `0.02`, or `0.02-0.05` for values that differ (to the micrometre, trailing zeros dropped).
pub fn value_or_range(values: &[f64]) -> String {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        "-".to_string()
    } else if short_mm(lo) == short_mm(hi) {
        short_mm(lo)
    } else {
        format!("{}-{}", short_mm(lo), short_mm(hi))
    }
}

/// A length in mm to the micrometre with trailing zeros dropped: `0.02`, `0.445`, `0`.
pub fn short_mm(x: f64) -> String {
    let text = format!("{x:.3}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text.is_empty() || text == "-" {
        "0".to_string()
    } else {
        text.to_string()
    }
}

/// What every fit of one search shares: the readings, the factorization at the search's
/// start and the bound hopeless choices are abandoned against.
struct Fits<'a> {
    measured_mm: &'a [f64],
    start_lu: &'a DenseLu,
    bound: &'a SearchBound,
}

impl Estimator {
    /// Fills `e` in place with the fit at `e.equilibrium` (which must be set) for the choice of
    /// slack cables and cables held at zero `(slack, held, base)` (`held[base..]` pinned by the
    /// rule of parsimony), its uncertainty and fit test from `analysis` (made at that equilibrium with the fit's
    /// free cables): everything a converged estimate reports. Reuses the storage of `e`, so
    /// refilling an estimate of the same robot allocates nothing (unless the fit test fails
    /// and its reason is composed). Leaves [`Estimate::unexplained_chi2`] to the caller.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn fill(
        &self,
        e: &mut Estimate,
        measured_mm: &[f64],
        (slack, held, base): (&[usize], &[usize], usize),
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
        e.held.clear();
        e.held.extend_from_slice(held);
        e.pinned.clear();
        e.pinned
            .extend((0..n_act).filter(|j| !slack.contains(j) && !analysis.free.contains(j)));
        e.model_mm.clear();
        e.model_mm.extend(eq.eval.readings.iter());
        e.residual_mm.clear();
        e.residual_mm
            .extend(measured_mm.iter().zip(&e.model_mm).map(|(m, d)| m - d));
        e.rms_mm = fit::rms(e.residual_mm.iter().take(self.robot.sensing.len()).copied());
        e.sigma_mm.clear();
        e.sigma_mm.extend_from_slice(&self.sigma_mm);
        let chi2 = analysis.chi2();
        let dof = analysis.dof();
        match p_value_test(chi2, dof) {
            FitTest::Pass => e.quality = Quality::Good,
            FitTest::NotPossible(_) => e.quality = Quality::Untested,
            FitTest::Fail(_) => {
                e.quality = Quality::Poor(self.poor_fit_reason(e.rms_mm, chi2, dof))
            }
        }
        e.condition = analysis.condition();
        e.min_singular_value = analysis.min_singular_value();
        // The uncertainty keeps the cables pinned by parsimony in the covariance: that they do
        // not pull is itself a judgement of these readings (docs/model.md's F leaves out only the
        // slack cables and those the bound pins). Their own sd stays empty.
        let pins = &held[base.min(held.len())..];
        let widened = !pins.is_empty() && analysis.widen(pins);
        analysis.tensions_sd_into(n_act, &mut e.tensions_sd_n);
        if widened {
            for (j, sd) in e.tensions_sd_n.iter_mut().enumerate() {
                if pins.contains(&j) {
                    *sd = None;
                }
            }
        }
        e.tip_sd_mm = analysis.tip_sd_mm(&self.robot, &eq);
        analysis.bend_sd_deg_into(&self.robot, &eq, &mut e.bend_sd_deg);
        e.chi2 = chi2;
        e.dof = dof;
        e.p_value = uncertainty::p_value(chi2, dof);
        match &mut e.sensitivities {
            Some(s) if s.shape() == analysis.sensitivities.shape() => {
                s.copy_from(&analysis.sensitivities)
            }
            other => *other = Some(analysis.sensitivities.clone()),
        }
        e.iterations = iterations;
        e.searched = searched;
        e.unexplained_chi2 = None;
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
            pinned: Vec::new(),
            held: Vec::new(),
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
            sensitivities: None,
            iterations: 0,
            quality: Quality::Failed(String::new()),
            elapsed: Duration::ZERO,
            searched: false,
            unexplained_chi2: None,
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
    readings: Readings,
) -> Option<(nalgebra::DVector<f64>, f64)> {
    let Readings {
        values: measured_mm,
        sigma_mm,
    } = readings;
    let computed;
    let s = match start.s {
        Some(s) => s,
        None => {
            computed = sensitivities(start.eq)?;
            &computed
        }
    };
    let start = start.eq;
    // Rows in units of sigma.
    let w = |i: usize| 1.0 / sigma_mm[i];
    let sf = nalgebra::DMatrix::from_fn(s.nrows(), free.len(), |i, k| s[(i, free[k])] * w(i));
    let rhs = nalgebra::DVector::from_iterator(
        measured_mm.len(),
        measured_mm
            .iter()
            .zip(start.eval.readings.iter())
            .enumerate()
            .map(|(i, (m, d))| (m - d) * w(i)),
    );
    if free.is_empty() {
        // Nothing to fit: the residuals stay as they are.
        let rms = rhs.norm() / (measured_mm.len().max(1) as f64).sqrt();
        return Some((nalgebra::DVector::zeros(0), rms));
    }
    let dt = sf.clone().svd(true, true).solve(&rhs, 1e-12).ok()?;
    if !dt.iter().all(|x| x.is_finite()) {
        return None;
    }
    let misfit = &sf * &dt - rhs;
    let rms = misfit.norm() / (measured_mm.len().max(1) as f64).sqrt();
    Some((dt, rms))
}

/// Where the fits of one estimate start: an equilibrium and, when known, its sensitivities
/// `d h / dT` [reading units per N] (None: computed when needed).
struct Start<'a> {
    eq: &'a Equilibrium,
    s: Option<&'a nalgebra::DMatrix<f64>>,
}

/// The weighted RMS the linearized fit predicts for a slack choice (infinite when it has none).
fn linear_rms(start: &Start, free: &[usize], readings: Readings) -> f64 {
    linear_fit(start, free, readings).map_or(f64::INFINITY, |(_, r)| r)
}

/// Initial free tensions from the linearization at `start`: weighted least squares of
/// `S_free dT = measured - delta(start)`, added to the start's tensions, clamped at zero.
fn linear_guess(start: &Start, free: &[usize], readings: Readings) -> Vec<f64> {
    match linear_fit(start, free, readings) {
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
