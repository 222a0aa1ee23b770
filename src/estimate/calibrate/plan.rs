//! A plan before the runs (docs/model.md, "A plan before the runs"): from the model's
//! sensitivities at candidate loads (each actuating cable alone at 2, 4 and 6 N, each pair of
//! neighbouring cables of a segment together at 2, 4 and 6 N each), the loads are chosen
//! greedily, one row at a time, until every requested parameter is determined: its sd under
//! 5 % of its value (an offset under 0.01 mm, the gravity roll under 1 degree) and no pair
//! correlated above 0.99, at the declared noise and model error.
//!
//! Each row adds its information `J^T W J` (the calibration's own Jacobian at the profile's
//! values) to the plan's; the row chosen is the one that lowers `sum_k (sd_k / limit_k)^2`
//! most, with a weak prior (100 limits) keeping the first rows' information invertible. The
//! model error counts as noise that varies from row to row: a systematic error does not
//! average out, so rows planned at a large model error buy nothing against it.

use super::lm::{Problem, RunRow, pseudo_inverse};
use super::params::{FitItem, Param, ParamSet};
use super::{CalibrateError, Correlation};
use crate::model::{Profile, SolverOptions};
use nalgebra::DMatrix;
use serde::Serialize;

/// The most rows a plan proposes; past them it says the parameters cannot be determined so.
pub const MAX_PLAN_ROWS: usize = 5000;

/// One load of the plan and how many rows of it to record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedLoad {
    /// `cable 1 alone at 4 N`, `cables 1 and 2 at 6 N each`.
    pub label: String,
    /// The tensions to apply \[N\], one per actuating cable.
    pub tensions_n: Vec<f64>,
    /// Rows to record at this load.
    pub rows: usize,
}

/// What a parameter's sd will be after the planned rows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedParameter {
    /// A short key for JSON and tables ([`Param::key`]).
    pub key: String,
    /// What a person calls it ([`Param::label`]).
    pub name: String,
    /// Its value now (the profile's), in the unit people read.
    pub value: f64,
    /// Its predicted 1-sigma after the planned rows, in the same unit.
    pub sd: f64,
    /// The sd it must stay under to count as determined.
    pub limit: f64,
    /// Whether `sd < limit` after the planned rows.
    pub determined: bool,
}

/// The plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// The profile's name.
    pub profile_name: String,
    /// The parameters to determine (`--fit`).
    pub fit: Vec<FitItem>,
    /// The instrument noise and the model error the plan assumes \[mm\].
    pub noise_mm: Vec<f64>,
    /// The model error the plan assumes \[mm\].
    pub model_error_mm: f64,
    /// The loads in the order first chosen, with their row counts.
    pub loads: Vec<PlannedLoad>,
    /// Rows in all.
    pub rows: usize,
    /// The parameters to fit, with their predicted sd.
    pub parameters: Vec<PlannedParameter>,
    /// Pairs of parameters correlated above 0.9 after the planned rows.
    pub correlations: Vec<Correlation>,
    /// Whether every parameter is determined within [`MAX_PLAN_ROWS`].
    pub determined: bool,
    /// Remarks: what the model error costs, and why a plan does not determine every parameter.
    pub notes: Vec<String>,
}

/// The candidate loads: `(label, tensions)`.
fn candidates(profile: &Profile, segments: &[Vec<usize>]) -> Vec<(String, Vec<f64>)> {
    let r = profile.actuating.len();
    let mut out = Vec::new();
    for load in [2.0, 4.0, 6.0] {
        for j in 0..r {
            let mut t = vec![0.0; r];
            t[j] = load;
            out.push((format!("cable {} alone at {load} N", j + 1), t));
        }
        for cables in segments {
            let mut by_angle = cables.clone();
            by_angle.sort_by(|&a, &b| {
                let angle = |c: usize| profile.actuating[c].angle_deg.rem_euclid(360.0);
                angle(a).total_cmp(&angle(b))
            });
            let pairs = if by_angle.len() == 2 {
                1
            } else {
                by_angle.len()
            };
            for k in 0..pairs {
                let (a, b) = (by_angle[k], by_angle[(k + 1) % by_angle.len()]);
                let mut t = vec![0.0; r];
                t[a] = load;
                t[b] = load;
                out.push((
                    format!(
                        "cables {} and {} at {load} N each",
                        a.min(b) + 1,
                        a.max(b) + 1
                    ),
                    t,
                ));
            }
        }
    }
    out
}

/// The sd (internal coordinates) a determined parameter must stay under at value `x`.
fn limit(param: Param, x: f64) -> f64 {
    match param {
        Param::Offset(_) => 0.01,
        Param::GravityRoll => 1f64.to_radians(),
        // The sd of ln a is the relative sd of a.
        Param::Gain(_) => 0.05,
        Param::Stretch(_) => (0.05 * x.abs()).max(1e-3),
        Param::TrackerShift(_) => 0.1,
        _ => 0.05 * x.abs().max(1e-6),
    }
}

/// Plans the loads that determine the parameters `fit` of `profile` at the instrument noise
/// `noise_mm` (one per sensing cable; the other channels keep their own) and the model error
/// `model_error_mm` (one for every sensing cable).
pub fn plan(
    profile: &Profile,
    fit: &[FitItem],
    noise_mm: &[f64],
    model_error_mm: f64,
    solver: SolverOptions,
) -> Result<Plan, CalibrateError> {
    let set = ParamSet::new(profile, fit);
    let basis = set.basis();
    let fitted = set.fitted_indices();
    if fitted.is_empty() {
        return Err(CalibrateError::Sigma(
            "a plan needs parameters to determine: give --fit (mu, stiffness, ...)".into(),
        ));
    }
    let n = profile.sensing.len();
    let mut noise = super::channel_noise_mm(profile);
    for (k, s) in noise_mm.iter().take(n).enumerate() {
        noise[k] = *s;
    }
    let sigma = super::with_sensing_model_error(&noise, &vec![model_error_mm; n]);
    let n = sigma.len();
    let loads = candidates(profile, &set.segments);
    let rows: Vec<RunRow> = loads
        .iter()
        .map(|(label, t)| RunRow {
            readings_mm: vec![0.0; n],
            applied_n: t.clone(),
            origin: label.clone(),
        })
        .collect();
    let problem = Problem {
        base: profile,
        set: &set,
        rows: rows.iter().collect(),
        sigma_mm: &sigma,
        solver,
    };
    let eqs = problem.solve(&set.values, None)?;
    // Each candidate's information in the free coordinates.
    let jz = problem.jacobian(&set.values, &eqs) * &basis;
    let z = basis.ncols();
    let info: Vec<DMatrix<f64>> = (0..loads.len())
        .map(|c| {
            let block = jz.rows(c * n, n);
            block.transpose() * block
        })
        .collect();
    let limits: Vec<f64> = fitted
        .iter()
        .map(|&k| limit(set.params[k], set.values[k]))
        .collect();
    // A weak prior in the free coordinates: 100 limits of each fitted parameter.
    let mut prior = DMatrix::zeros(z, z);
    for c in 0..z {
        let col = basis.column(c);
        let var: f64 = fitted
            .iter()
            .zip(&limits)
            .map(|(&k, l)| (col[k] * 100.0 * l).powi(2))
            .sum();
        if var > 0.0 {
            prior[(c, c)] = 1.0 / var;
        }
    }
    let covariance = |information: &DMatrix<f64>| {
        let cz = pseudo_inverse(information, 1e30);
        &basis * cz * basis.transpose()
    };
    let badness = |cov: &DMatrix<f64>| -> f64 {
        fitted
            .iter()
            .zip(&limits)
            .map(|(&k, l)| cov[(k, k)].max(0.0) / (l * l))
            .sum()
    };
    let determined = |cov: &DMatrix<f64>| -> bool {
        let ok_sd = fitted
            .iter()
            .zip(&limits)
            .all(|(&k, l)| cov[(k, k)].max(0.0).sqrt() < *l);
        let ok_corr = fitted.iter().enumerate().all(|(a, &k)| {
            fitted[a + 1..].iter().all(|&l| {
                let d = (cov[(k, k)] * cov[(l, l)]).max(0.0).sqrt();
                d == 0.0 || (cov[(k, l)] / d).abs() <= 0.99
            })
        });
        ok_sd && ok_corr
    };
    let mut total = DMatrix::zeros(z, z);
    let mut counts = vec![0usize; loads.len()];
    let mut order: Vec<usize> = Vec::new();
    let mut planned = 0;
    while planned < MAX_PLAN_ROWS {
        let best = (0..loads.len())
            .map(|c| (c, badness(&covariance(&(&total + &info[c] + &prior)))))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let Some((c, _)) = best else { break };
        total += &info[c];
        if counts[c] == 0 {
            order.push(c);
        }
        counts[c] += 1;
        planned += 1;
        if determined(&covariance(&total)) {
            break;
        }
    }
    let cov = covariance(&total);
    let all_determined = determined(&cov);
    let sd = |k: usize| cov[(k, k)].max(0.0).sqrt();
    let parameters = fitted
        .iter()
        .zip(&limits)
        .map(|(&k, &l)| {
            let param = set.params[k];
            let x = set.values[k];
            PlannedParameter {
                key: param.key(),
                name: param.label(),
                value: param.shown(x),
                sd: param.shown_sd(x, sd(k)),
                limit: param.shown_sd(x, l),
                determined: sd(k) < l,
            }
        })
        .collect();
    let mut correlations = Vec::new();
    for (a, &k) in fitted.iter().enumerate() {
        for &l in &fitted[a + 1..] {
            let d = sd(k) * sd(l);
            let r = if d > 0.0 { cov[(k, l)] / d } else { 0.0 };
            if r.abs() > 0.9 {
                correlations.push(Correlation {
                    a: set.params[k].key(),
                    b: set.params[l].key(),
                    r,
                });
            }
        }
    }
    let mut notes = Vec::new();
    if model_error_mm > 0.0 {
        notes.push(format!(
            "the plan counts the model error ({} mm) as noise that varies from row to row; a \
             systematic error does not average out, and then no number of rows determines the \
             parameters better than the error itself allows",
            crate::estimate::short_mm(model_error_mm)
        ));
    }
    if !all_determined {
        notes.push(format!(
            "{MAX_PLAN_ROWS} rows of these loads do not determine every parameter: fit fewer \
             parameters, or lower the noise"
        ));
    }
    Ok(Plan {
        profile_name: profile.name.clone(),
        fit: fit.to_vec(),
        noise_mm: noise_mm.to_vec(),
        model_error_mm,
        loads: order
            .iter()
            .map(|&c| PlannedLoad {
                label: loads[c].0.clone(),
                tensions_n: loads[c].1.clone(),
                rows: counts[c],
            })
            .collect(),
        rows: planned,
        parameters,
        correlations,
        determined: all_determined,
        notes,
    })
}
