//! The JSON object of one estimate: what `estimate --json` prints and the live feed
//! (`--emit`) sends for every estimated row, in operator units (mm, N, degrees).

use crate::estimate::Estimator;
use crate::model::DiskReport;
use serde::Serialize;

/// The result of `cablescope estimate` for one set of displacements.
#[derive(Debug, Clone, Serialize)]
pub struct EstimateReport {
    /// The profile's name.
    pub profile: String,
    /// The readings fitted, in the robot's channel order [mm; N for a load cell].
    pub measured_mm: Vec<f64>,
    /// The actuating tensions \[N\].
    pub tensions_n: Vec<f64>,
    /// The 1-sigma of each tension \[N\]; null for slack and pinned cables.
    pub tensions_sd_n: Vec<Option<f64>>,
    /// Slack cables, 1-based.
    pub slack: Vec<usize>,
    /// The other cables held at zero, 1-based: pinned by `T >= 0`, by the rule of parsimony
    /// (they do not earn their place) or not driven (`--driven`).
    pub pinned: Vec<usize>,
    /// The model's value of every reading [mm; N for a load cell].
    pub model_mm: Vec<f64>,
    /// Measured minus model.
    pub residual_mm: Vec<f64>,
    /// RMS of the sensing cables' residuals \[mm\].
    pub rms_mm: f64,
    /// The instrument noise of each reading \[mm\].
    pub noise_mm: Vec<f64>,
    /// The model error of each reading \[mm\].
    pub model_error_mm: Vec<f64>,
    /// The standard deviation of each reading the fit assumed, `sqrt(noise^2 +
    /// model_error^2)` \[mm\].
    pub sigma_mm: Vec<f64>,
    /// The fit test: `chi2 = r^T W r`, `dof = N - |F|`, `p_value = P(chi2_dof > chi2)` (null
    /// when `dof = 0`).
    pub chi2: f64,
    /// Degrees of freedom: readings minus free tensions.
    pub dof: usize,
    /// `P(chi2_dof > chi2)`; null when `dof = 0`.
    pub p_value: Option<f64>,
    /// Condition number and smallest singular value of `W^(1/2) S`.
    pub condition: f64,
    /// Smallest singular value of `W^(1/2) S` [1/N].
    pub min_singular_value: f64,
    /// Whether a fit was found (a poor fit counts).
    pub converged: bool,
    /// `converged`, `poor fit` or `failed`.
    pub status: String,
    /// Why the result is poor or failed, or that no fit test was possible.
    pub reason: Option<String>,
    /// Gauss-Newton iterations, all slack choices together.
    pub iterations: usize,
    /// The tip position in the base frame, x, y, z \[mm\].
    pub tip_mm: [f64; 3],
    /// The 1-sigma of the tip x, y, z \[mm\].
    pub tip_sd_mm: [f64; 3],
    /// Each disk's bend, bending plane, twist and origin.
    pub disks: Vec<DiskReport>,
    /// The 1-sigma of each disk's bend angle \[deg\].
    pub bend_sd_deg: Vec<f64>,
    /// Wall time of the estimate \[us\].
    pub solve_us: u128,
}

impl EstimateReport {
    /// The report of estimate `e` made by `estimator`.
    pub fn new(estimator: &Estimator, e: &crate::estimate::Estimate) -> Self {
        EstimateReport {
            profile: estimator.robot().name.clone(),
            measured_mm: e.measured_mm.clone(),
            tensions_n: e.tensions_n.clone(),
            tensions_sd_n: e.tensions_sd_n.clone(),
            slack: e.slack_numbers(),
            pinned: e.pinned_numbers(),
            model_mm: e.model_mm.clone(),
            residual_mm: e.residual_mm.clone(),
            rms_mm: e.rms_mm,
            noise_mm: estimator.noise_mm().to_vec(),
            model_error_mm: estimator.model_error_mm().to_vec(),
            sigma_mm: e.sigma_mm.clone(),
            chi2: e.chi2,
            dof: e.dof,
            p_value: e.p_value,
            condition: e.condition,
            min_singular_value: e.min_singular_value,
            converged: e.converged(),
            status: e.quality.label().to_string(),
            reason: e.reason().map(str::to_string),
            iterations: e.iterations,
            tip_mm: e.tip_mm,
            tip_sd_mm: e.tip_sd_mm,
            disks: e.disks.clone(),
            bend_sd_deg: e.bend_sd_deg.clone(),
            solve_us: e.elapsed.as_micros(),
        }
    }
}
