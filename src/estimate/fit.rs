//! The tension fit for one slack choice: least squares of the sensing displacements over the
//! free tensions, subject to equilibrium, by argmin's Gauss-Newton with a backtracking line
//! search; sensitivities by the implicit function theorem. Non-negativity by an active set:
//! a free tension that comes out negative is fixed at zero and the fit is run again.

use crate::model::equilibrium::solve_equilibrium_signed;
use crate::model::{Equilibrium, Robot, SolveError, SolverOptions};
use argmin::core::{Error as ArgminError, Executor, Jacobian, Operator, State};
use argmin::solver::gaussnewton::GaussNewton;
use nalgebra034 as na;
use std::cell::RefCell;

/// A converged fit for one set of free cables.
#[derive(Debug, Clone)]
pub struct Fit {
    /// All actuating tensions [N]; zero outside the free set.
    pub tensions: Vec<f64>,
    /// The equilibrium at those tensions.
    pub equilibrium: Equilibrium,
    /// Model sensing displacements [mm].
    pub model_mm: Vec<f64>,
    /// Root mean square of measured minus model [mm].
    pub rms_mm: f64,
    /// Gauss-Newton iterations over all active-set rounds.
    pub iterations: usize,
    /// Free cables whose tension the active set had to pin at zero.
    pub pinned: Vec<usize>,
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("equilibrium: {0}")]
    Equilibrium(#[from] SolveError),
    #[error("least squares: {0}")]
    LeastSquares(String),
}

/// Sensitivities `d delta / dT` [m/N] at an equilibrium, by the implicit function theorem:
/// `dq/dT = -(dQ/dq)^-1 dQ/dT`, `d delta/dT = (d delta/dq)(dq/dT)`.
pub fn sensitivities(eq: &Equilibrium) -> Option<nalgebra::DMatrix<f64>> {
    let lu = eq.eval.jacobian.clone().lu();
    let dq_dt = lu.solve(&(-&eq.eval.d_residual_d_tension))?;
    Some(&eq.eval.d_sensing_dq * dq_dt)
}

/// The least-squares problem argmin sees: parameters are the free tensions.
struct TensionProblem<'a> {
    robot: &'a Robot,
    free: &'a [usize],
    measured_mm: &'a [f64],
    opts: &'a SolverOptions,
    /// The most recent equilibrium: the warm start of the next solve, and a cache.
    last: RefCell<Equilibrium>,
}

impl TensionProblem<'_> {
    fn tensions(&self, p: &na::DVector<f64>) -> Vec<f64> {
        let mut t = vec![0.0; self.robot.actuating.len()];
        for (k, &j) in self.free.iter().enumerate() {
            t[j] = p[k];
        }
        t
    }

    /// Calls `f` with the equilibrium at parameters `p`, solving it (warm-started from the
    /// last one) unless the last one is already there.
    fn at<R>(
        &self,
        p: &na::DVector<f64>,
        f: impl FnOnce(&Equilibrium) -> R,
    ) -> Result<R, ArgminError> {
        let t = self.tensions(p);
        let mut last = self.last.borrow_mut();
        if last.tensions != t {
            *last = solve_equilibrium_signed(self.robot, &t, Some(&last), self.opts)
                .map_err(|e| ArgminError::msg(e.to_string()))?;
        }
        Ok(f(&last))
    }
}

impl Operator for TensionProblem<'_> {
    type Param = na::DVector<f64>;
    type Output = na::DVector<f64>;

    /// Model minus measured sensing displacement [mm].
    fn apply(&self, p: &Self::Param) -> Result<Self::Output, ArgminError> {
        self.at(p, |eq| {
            na::DVector::from_iterator(
                self.measured_mm.len(),
                eq.eval
                    .sensing
                    .iter()
                    .zip(self.measured_mm)
                    .map(|(d, m)| d * 1e3 - m),
            )
        })
    }
}

impl Jacobian for TensionProblem<'_> {
    type Param = na::DVector<f64>;
    type Jacobian = na::DMatrix<f64>;

    /// `d delta / dT_free` [mm/N].
    fn jacobian(&self, p: &Self::Param) -> Result<Self::Jacobian, ArgminError> {
        let s = self
            .at(p, sensitivities)?
            .ok_or_else(|| ArgminError::msg("singular equilibrium Jacobian"))?;
        Ok(na::DMatrix::from_fn(s.nrows(), self.free.len(), |i, k| {
            s[(i, self.free[k])] * 1e3
        }))
    }
}

/// Settings of the fit.
#[derive(Debug, Clone, Copy)]
pub struct FitOptions {
    /// Gauss-Newton iterations at most per active-set round.
    pub max_iterations: u64,
    /// Stop when the residual norm changes by less than this [mm].
    pub tolerance_mm: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            max_iterations: 40,
            tolerance_mm: 1e-8,
        }
    }
}

/// Fits the tensions of cables `free` (all others held at zero) to `measured_mm`, starting
/// from `start` (an equilibrium, e.g. the previous estimate) and the guess `guess` for the free
/// tensions.
pub fn fit_tensions(
    robot: &Robot,
    free: &[usize],
    measured_mm: &[f64],
    guess: &[f64],
    start: &Equilibrium,
    solver: &SolverOptions,
    opts: &FitOptions,
) -> Result<Fit, FitError> {
    let mut free: Vec<usize> = free.to_vec();
    let mut guess: Vec<f64> = guess.iter().map(|t| t.max(0.0)).collect();
    let mut pinned = Vec::new();
    let mut iterations = 0;
    let mut start = start.clone();
    loop {
        let (tensions, eq, iters) = if free.is_empty() {
            let t = vec![0.0; robot.actuating.len()];
            let eq = solve_equilibrium_signed(robot, &t, Some(&start), solver)?;
            (t, eq, 0)
        } else {
            run_gauss_newton(robot, &free, measured_mm, &guess, &start, solver, opts)?
        };
        iterations += iters;
        // Active set: pin the most negative free tension at zero and fit the rest again.
        let most_negative = free
            .iter()
            .enumerate()
            .filter(|(_, j)| tensions[**j] < 0.0)
            .min_by(|a, b| tensions[*a.1].total_cmp(&tensions[*b.1]));
        match most_negative {
            Some((k, &j)) => {
                free.remove(k);
                pinned.push(j);
                guess = free.iter().map(|&j| tensions[j].max(0.0)).collect();
                let t: Vec<f64> = (0..robot.actuating.len())
                    .map(|j| {
                        if free.contains(&j) {
                            tensions[j].max(0.0)
                        } else {
                            0.0
                        }
                    })
                    .collect();
                start = solve_equilibrium_signed(robot, &t, Some(&eq), solver)?;
            }
            None => {
                let model_mm: Vec<f64> = eq.eval.sensing.iter().map(|d| d * 1e3).collect();
                let rms_mm = rms(model_mm.iter().zip(measured_mm).map(|(a, b)| b - a));
                return Ok(Fit {
                    tensions,
                    equilibrium: eq,
                    model_mm,
                    rms_mm,
                    iterations,
                    pinned,
                });
            }
        }
    }
}

/// Root mean square of a sequence.
pub fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
}

/// Gauss-Newton with full steps, and again with half steps if full steps fail.
fn run_gauss_newton(
    robot: &Robot,
    free: &[usize],
    measured_mm: &[f64],
    guess: &[f64],
    start: &Equilibrium,
    solver: &SolverOptions,
    opts: &FitOptions,
) -> Result<(Vec<f64>, Equilibrium, usize), FitError> {
    match gauss_newton(robot, free, measured_mm, guess, start, solver, opts, 1.0) {
        Ok(r) => Ok(r),
        Err(_) => gauss_newton(robot, free, measured_mm, guess, start, solver, opts, 0.5),
    }
}

#[allow(clippy::too_many_arguments)]
fn gauss_newton(
    robot: &Robot,
    free: &[usize],
    measured_mm: &[f64],
    guess: &[f64],
    start: &Equilibrium,
    solver: &SolverOptions,
    opts: &FitOptions,
    gamma: f64,
) -> Result<(Vec<f64>, Equilibrium, usize), FitError> {
    let problem = TensionProblem {
        robot,
        free,
        measured_mm,
        opts: solver,
        last: RefCell::new(start.clone()),
    };
    let ls_error = |e: ArgminError| FitError::LeastSquares(e.to_string());
    // Plain Gauss-Newton steps: every iteration costs one equilibrium solve and the count is
    // bounded. (argmin's backtracking line search has no iteration bound of its own and can
    // spin where rounding hides the last decrease.) The linearized start makes full steps safe.
    let gn = GaussNewton::new()
        .with_gamma(gamma)
        .map_err(ls_error)?
        .with_tolerance(opts.tolerance_mm)
        .map_err(ls_error)?;
    let init = na::DVector::from_column_slice(guess);
    let result = Executor::new(problem, gn)
        .configure(|c| c.param(init).max_iters(opts.max_iterations))
        .ctrlc(false)
        .timer(false)
        .run();
    let result = result.map_err(ls_error)?;
    let iterations = result.state.get_iter() as usize;
    let best = result
        .state
        .get_param()
        .cloned()
        .ok_or_else(|| FitError::LeastSquares("no parameters".into()))?;
    let problem = result
        .problem
        .problem
        .as_ref()
        .ok_or_else(|| FitError::LeastSquares("problem lost".into()))?;
    let eq = problem
        .at(&best, Equilibrium::clone)
        .map_err(|e| FitError::LeastSquares(e.to_string()))?;
    Ok((problem.tensions(&best), eq, iterations))
}
