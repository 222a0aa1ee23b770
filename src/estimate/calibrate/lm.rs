//! The least-squares fit of `theta` to rows with known tensions: Levenberg-Marquardt on
//!
//! ```text
//! r_ij = (m_ij - h_j(q(T_i; theta), T_i; theta)) / sigma_j
//! ```
//!
//! over every channel of the profile (docs/model.md, "More sensors in the same fit"): a
//! sensing cable `h = a delta + o`, a motor encoder `h = a (lambda + c T) + o`, a load cell
//! `h = a T + o`, the tracker `h = R p_tip + t`.
//!
//! with `d delta / d theta` by the implicit function theorem: `dq/dtheta = -(dQ/dq)^-1
//! dQ/dtheta`, `dQ/dtheta` by central differences in `theta` at the solved `q`. Every row's
//! equilibrium is warm-started from its solution at the previous `theta`.

use super::params::{Param, ParamSet};
use crate::model::equilibrium::evaluate;
use crate::model::{ChannelKind, Equilibrium, Profile, Robot, SolverOptions, solve_equilibrium};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// A row's equilibrium as the fit keeps it: the shape `q`, the sensing and actuating cables'
/// displacements \[m\] and the tip \[m\] there (a few hundred bytes; the model's full evaluation,
/// tens of kB, is made again where it is needed, so that a calibration's memory does not grow
/// with its rows' evaluations).
#[derive(Debug, Clone, PartialEq)]
pub struct RowSolution {
    /// The shape `q` at the row's tensions.
    pub q: DVector<f64>,
    /// Every sensing cable's displacement `delta` \[m\].
    pub sensing: DVector<f64>,
    /// Every actuating cable's displacement `lambda` \[m\].
    pub actuation: DVector<f64>,
    /// The tip's position in the base frame \[m\].
    pub tip: Vector3<f64>,
}

impl RowSolution {
    fn of(eq: &Equilibrium) -> RowSolution {
        RowSolution {
            q: eq.q.clone(),
            sensing: eq.eval.sensing.clone(),
            actuation: eq.eval.actuation.clone(),
            tip: eq.eval.frames.tip(),
        }
    }
}

/// Central-difference step of a physical parameter (internal units).
const STEP: f64 = 1e-6;

/// One row of a run with known tensions.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Every reading as received, in the profile's channel order (mm, N for a load cell;
    /// counts already converted, not corrected).
    pub readings_mm: Vec<f64>,
    /// The tensions applied \[N\], one per actuating cable.
    pub applied_n: Vec<f64>,
    /// Where the row came from, for messages: `runs.csv row 12`.
    pub origin: String,
}

/// Why the fit stopped without a result.
#[derive(Debug, Clone, PartialEq)]
pub enum LmError {
    /// A row's equilibrium cannot be solved at the start values.
    Row {
        /// Where the row came from: `runs.csv row 12`.
        origin: String,
        /// The solver's message.
        reason: String,
    },
    /// No convergence within the iteration limit.
    NoConvergence {
        /// Levenberg-Marquardt iterations taken.
        iterations: usize,
        /// `sum r^2` where the fit stopped.
        chi2: f64,
    },
    /// The caller asked the fit to stop.
    Cancelled,
}

/// The problem: a base profile, the parameters, the rows and the sigma of every channel [mm,
/// N for a load cell].
pub struct Problem<'a> {
    /// The profile the parameters change.
    pub base: &'a Profile,
    /// The parameters, their start values and which are fitted.
    pub set: &'a ParamSet,
    /// The rows with known tensions.
    pub rows: Vec<&'a RunRow>,
    /// The sigma of every channel, in the profile's channel order [mm, N for a load cell].
    pub sigma_mm: &'a [f64],
    /// Settings of the equilibrium solver of every row.
    pub solver: SolverOptions,
}

/// The fit's result.
#[derive(Debug, Clone)]
pub struct LmOutcome {
    /// Internal values of every parameter.
    pub values: Vec<f64>,
    /// Every row's equilibrium at `values`.
    pub equilibria: Vec<RowSolution>,
    /// `sum r^2` at `values`.
    pub chi2: f64,
    /// Levenberg-Marquardt iterations taken.
    pub iterations: usize,
    /// `Jz^T Jz` at `values`, in the free coordinates of `basis`.
    pub normal: DMatrix<f64>,
    /// The free coordinates: `values = start + basis * z` ([`ParamSet::basis`]).
    pub basis: DMatrix<f64>,
}

impl Problem<'_> {
    fn robot(&self, values: &[f64]) -> Robot {
        Robot::from_profile(&self.set.apply(self.base, values))
    }

    /// Solves every row at `values`, warm-started from `warm` (same rows) when given.
    pub fn solve(
        &self,
        values: &[f64],
        warm: Option<&[RowSolution]>,
    ) -> Result<Vec<RowSolution>, LmError> {
        let robot = self.robot(values);
        self.rows
            .iter()
            .enumerate()
            .map(|(i, row)| {
                // A warm start's evaluation belongs to the robot it was solved for: evaluate
                // its q again with this one (Newton starts from the start's residual).
                let start = warm.map(|w| {
                    let eval = evaluate(&robot, w[i].q.as_slice(), &row.applied_n);
                    Equilibrium {
                        tensions: row.applied_n.clone(),
                        q: w[i].q.clone(),
                        residual: f64::NAN,
                        iterations: 0,
                        eval,
                    }
                });
                let start = start.as_ref();
                solve_equilibrium(&robot, &row.applied_n, start, &self.solver)
                    .or_else(|e| match start {
                        // A warm start far from the answer: try from the straight robot.
                        Some(_) => solve_equilibrium(&robot, &row.applied_n, None, &self.solver),
                        None => Err(e),
                    })
                    .map(|eq| RowSolution::of(&eq))
                    .map_err(|e| LmError::Row {
                        origin: row.origin.clone(),
                        reason: e.to_string(),
                    })
            })
            .collect()
    }

    /// The base frame to the tracker's (identity without a tracker).
    fn tracker_rotation(&self) -> Matrix3<f64> {
        self.base
            .tracker
            .as_ref()
            .map_or_else(Matrix3::identity, |t| t.rotation())
    }

    /// Channel `kind`'s model reading at `values` for a row solved as `eq` at `applied_n`:
    /// `(h, g)` with `g` the reading before its gain and offset (`h = a g + o`; the tracker
    /// has `a = 1`, its translation in place of `o`).
    fn channel_model(
        &self,
        kind: ChannelKind,
        values: &[f64],
        eq: &RowSolution,
        applied_n: &[f64],
        rotation: &Matrix3<f64>,
    ) -> (f64, f64) {
        let value =
            |param: Param, default: f64| self.set.index_of(param).map_or(default, |k| values[k]);
        let a = value(Param::Gain(kind), 0.0).exp();
        let o = value(Param::Offset(kind), 0.0);
        let g = match kind {
            ChannelKind::Sensing(j) => eq.sensing[j] * 1e3,
            ChannelKind::Encoder(j) => {
                eq.actuation[j] * 1e3 + value(Param::Stretch(j), 0.0) * applied_n[j]
            }
            ChannelKind::LoadCell(j) => applied_n[j],
            ChannelKind::Tracker(axis) => {
                let p = rotation * eq.tip * 1e3;
                return (p[axis] + value(Param::TrackerShift(axis), 0.0), p[axis]);
            }
        };
        (a * g + o, g)
    }

    /// Model readings of every channel of every row, row-major.
    pub fn model_readings(&self, values: &[f64], eqs: &[RowSolution]) -> Vec<Vec<f64>> {
        let kinds = &self.set.channels;
        let rotation = self.tracker_rotation();
        eqs.iter()
            .zip(&self.rows)
            .map(|(eq, row)| {
                kinds
                    .iter()
                    .map(|&kind| {
                        self.channel_model(kind, values, eq, &row.applied_n, &rotation)
                            .0
                    })
                    .collect()
            })
            .collect()
    }

    /// Weighted residuals `(m - model) / sigma`, row-major.
    pub fn residuals(&self, values: &[f64], eqs: &[RowSolution]) -> DVector<f64> {
        let n = self.sigma_mm.len();
        let model = self.model_readings(values, eqs);
        DVector::from_iterator(
            self.rows.len() * n,
            self.rows.iter().zip(&model).flat_map(|(row, m)| {
                (0..n).map(move |j| (row.readings_mm[j] - m[j]) / self.sigma_mm[j])
            }),
        )
    }

    /// `d r / d values` (rows*N x P), zero in the columns of parameters not fitted.
    pub fn jacobian(&self, values: &[f64], eqs: &[RowSolution]) -> DMatrix<f64> {
        let n = self.sigma_mm.len();
        let p = values.len();
        let physical = self.set.physical_indices();
        // The robots at values -/+ STEP in each physical parameter.
        let shifted: Vec<(Robot, Robot)> = physical
            .iter()
            .map(|&k| {
                let mut lo = values.to_vec();
                let mut hi = values.to_vec();
                lo[k] -= STEP;
                hi[k] += STEP;
                (self.robot(&lo), self.robot(&hi))
            })
            .collect();
        let mut jac = DMatrix::zeros(self.rows.len() * n, p);
        let robot = self.robot(values);
        let rotation = self.tracker_rotation();
        for (i, (row, sol)) in self.rows.iter().zip(eqs).enumerate() {
            // The row's full evaluation at its solution, for this row only.
            let eq = Equilibrium {
                tensions: row.applied_n.clone(),
                q: sol.q.clone(),
                residual: f64::NAN,
                iterations: 0,
                eval: evaluate(&robot, sol.q.as_slice(), &row.applied_n),
            };
            // d delta / d theta_physical [mm per unit], by the implicit function theorem.
            let ddelta = if physical.is_empty() {
                None
            } else {
                let dof = eq.q.len();
                let mut dq_dtheta = DMatrix::zeros(dof, physical.len());
                for (c, (lo, hi)) in shifted.iter().enumerate() {
                    let q_lo = evaluate(lo, eq.q.as_slice(), &row.applied_n).residual;
                    let q_hi = evaluate(hi, eq.q.as_slice(), &row.applied_n).residual;
                    dq_dtheta.set_column(c, &((q_hi - q_lo) / (2.0 * STEP)));
                }
                // Every channel's reading moves with q as d_readings_dq says [mm per unit].
                eq.eval
                    .jacobian
                    .clone()
                    .lu()
                    .solve(&(-dq_dtheta))
                    .map(|dq| &eq.eval.d_readings_dq * dq)
            };
            for (j, &kind) in self.set.channels.iter().enumerate() {
                let r = i * n + j;
                let s = self.sigma_mm[j];
                let (_, g) = self.channel_model(kind, values, sol, &row.applied_n, &rotation);
                let gain = self.set.index_of(Param::Gain(kind));
                let a = gain.map_or(1.0, |k| values[k].exp());
                if let Some(d) = &ddelta {
                    for (c, &k) in physical.iter().enumerate() {
                        jac[(r, k)] = -a * d[(j, c)] / s;
                    }
                }
                let fitted =
                    |param: Param| self.set.index_of(param).filter(|&k| self.set.fitted[k]);
                if let Some(k) = fitted(Param::Gain(kind)) {
                    jac[(r, k)] = -a * g / s;
                }
                if let Some(k) = fitted(Param::Offset(kind)) {
                    jac[(r, k)] = -1.0 / s;
                }
                match kind {
                    ChannelKind::Encoder(c) => {
                        if let Some(k) = fitted(Param::Stretch(c)) {
                            jac[(r, k)] = -a * row.applied_n[c] / s;
                        }
                    }
                    ChannelKind::Tracker(axis) => {
                        if let Some(k) = fitted(Param::TrackerShift(axis)) {
                            jac[(r, k)] = -1.0 / s;
                        }
                    }
                    _ => {}
                }
            }
        }
        jac
    }

    /// Keeps a trial point inside the parameters' bounds.
    fn clamp(&self, values: &mut [f64]) {
        for (k, param) in self.set.params.iter().enumerate() {
            if matches!(param, Param::Gain(_)) {
                continue;
            }
            let (lo, hi) = param.bounds();
            values[k] = values[k].clamp(lo, hi);
        }
    }

    /// The normal equations with the coordinates that sit on a bound and are pushed beyond it
    /// taken out (their row and column zeroed, a unit diagonal): they stay where they are.
    fn at_bounds(
        &self,
        values: &[f64],
        basis: &DMatrix<f64>,
        normal: &DMatrix<f64>,
        gradient: &DVector<f64>,
    ) -> (DMatrix<f64>, DVector<f64>) {
        let (mut a, mut g) = (normal.clone(), gradient.clone());
        for c in 0..basis.ncols() {
            let col = basis.column(c);
            let Some(k) = (0..col.len()).find(|&k| col[k] == 1.0) else {
                continue;
            };
            let (lo, hi) = self.set.params[k].bounds();
            // The descent direction of coordinate c is -g[c].
            let pushed_out = (values[k] <= lo && g[c] > 0.0) || (values[k] >= hi && g[c] < 0.0);
            if pushed_out && !matches!(self.set.params[k], Param::Gain(_)) {
                a.row_mut(c).fill(0.0);
                a.column_mut(c).fill(0.0);
                a[(c, c)] = 1.0;
                g[c] = 0.0;
            }
        }
        (a, g)
    }

    /// Which fitted parameters sit on one of their bounds at `values`.
    pub fn on_bounds(&self, values: &[f64]) -> Vec<usize> {
        self.set
            .fitted_indices()
            .into_iter()
            .filter(|&k| {
                let (lo, hi) = self.set.params[k].bounds();
                !matches!(self.set.params[k], Param::Gain(_))
                    && (values[k] <= lo || values[k] >= hi)
            })
            .collect()
    }

    /// Levenberg-Marquardt from `start` (internal values), warm-started from `warm`.
    pub fn fit(
        &self,
        start: &[f64],
        warm: Option<&[RowSolution]>,
        max_iterations: usize,
    ) -> Result<LmOutcome, LmError> {
        self.fit_observed(start, warm, max_iterations, &mut |_, _| true)
    }

    /// [`Problem::fit`], calling `step(iteration, chi2)` with the start's chi2 (iteration 0)
    /// and after each accepted step; the fit stops with [`LmError::Cancelled`] when `step`
    /// returns false.
    pub fn fit_observed(
        &self,
        start: &[f64],
        warm: Option<&[RowSolution]>,
        max_iterations: usize,
        step: &mut dyn FnMut(usize, f64) -> bool,
    ) -> Result<LmOutcome, LmError> {
        let basis = self.set.basis();
        let mut values = start.to_vec();
        let mut eqs = self.solve(&values, warm)?;
        let mut r = self.residuals(&values, &eqs);
        let mut chi2 = r.norm_squared();
        if !step(0, chi2) {
            return Err(LmError::Cancelled);
        }
        let mut lambda = 1e-3;
        let mut iterations = 0;
        loop {
            let jz = self.jacobian(&values, &eqs) * &basis;
            let normal = jz.transpose() * &jz;
            let gradient = jz.transpose() * &r;
            let (free_normal, free_gradient) = self.at_bounds(&values, &basis, &normal, &gradient);
            if basis.ncols() == 0
                || predicted_decrease(&free_normal, &free_gradient) <= 1e-9 * (1.0 + chi2)
            {
                return Ok(LmOutcome {
                    values,
                    equilibria: eqs,
                    chi2,
                    iterations,
                    normal,
                    basis,
                });
            }
            if iterations >= max_iterations {
                return Err(LmError::NoConvergence { iterations, chi2 });
            }
            iterations += 1;
            let diag_floor = free_normal.diagonal().max() * 1e-12 + f64::MIN_POSITIVE;
            let mut accepted = false;
            while lambda < 1e12 {
                let mut damped = free_normal.clone();
                for k in 0..damped.nrows() {
                    damped[(k, k)] += lambda * free_normal[(k, k)].max(diag_floor);
                }
                let Some(dz) = damped.cholesky().map(|c| c.solve(&(-&free_gradient))) else {
                    lambda *= 10.0;
                    continue;
                };
                let mut trial = values.clone();
                let dx = &basis * dz;
                for (t, d) in trial.iter_mut().zip(dx.iter()) {
                    *t += d;
                }
                self.clamp(&mut trial);
                let outcome = self.solve(&trial, Some(&eqs)).ok().and_then(|te| {
                    let tr = self.residuals(&trial, &te);
                    let c = tr.norm_squared();
                    c.is_finite().then_some((te, tr, c))
                });
                match outcome {
                    Some((te, tr, c)) if c < chi2 => {
                        (values, eqs, r, chi2) = (trial, te, tr, c);
                        lambda = (lambda / 3.0).max(1e-9);
                        accepted = true;
                        if !step(iterations, chi2) {
                            return Err(LmError::Cancelled);
                        }
                        break;
                    }
                    _ => lambda *= 4.0,
                }
            }
            if !accepted {
                // No step lowers chi2 any more: the rounding floor, if the gradient is small.
                let jz = self.jacobian(&values, &eqs) * &basis;
                let normal = jz.transpose() * &jz;
                let gradient = jz.transpose() * &r;
                let (fnorm, fgrad) = self.at_bounds(&values, &basis, &normal, &gradient);
                if predicted_decrease(&fnorm, &fgrad) <= 1e-6 * (1.0 + chi2) {
                    return Ok(LmOutcome {
                        values,
                        equilibria: eqs,
                        chi2,
                        iterations,
                        normal,
                        basis,
                    });
                }
                return Err(LmError::NoConvergence { iterations, chi2 });
            }
        }
    }
}

/// The chi2 decrease a full Gauss-Newton step predicts: `g^T A^+ g`.
fn predicted_decrease(normal: &DMatrix<f64>, gradient: &DVector<f64>) -> f64 {
    let inv = pseudo_inverse(normal, 0.0);
    (gradient.transpose() * inv * gradient)[(0, 0)].max(0.0)
}

/// The inverse of a symmetric positive semi-definite matrix; directions it does not determine
/// (eigenvalue below 1e-13 of the largest) get `null_value` (0: the pseudo-inverse; 1e30: a
/// covariance that says "unknown").
pub fn pseudo_inverse(a: &DMatrix<f64>, null_value: f64) -> DMatrix<f64> {
    if a.nrows() == 0 {
        return a.clone();
    }
    let eig = a.clone().symmetric_eigen();
    let top = eig.eigenvalues.iter().cloned().fold(0.0, f64::max);
    let inv_values = eig.eigenvalues.map(|l| {
        if top > 0.0 && l > 1e-13 * top {
            1.0 / l
        } else {
            null_value
        }
    });
    &eig.eigenvectors * DMatrix::from_diagonal(&inv_values) * eig.eigenvectors.transpose()
}
