//! The tension fit for one slack choice: least squares of the sensing displacements over the
//! free tensions, subject to equilibrium, by argmin's Gauss-Newton with a backtracking line
//! search; sensitivities by the implicit function theorem. Non-negativity by an active set:
//! a free tension that comes out negative is fixed at zero and the fit is run again.

use super::bound::SearchBound;
use super::uncertainty::Readings;
use crate::model::equilibrium::solve_equilibrium_signed;
use crate::model::{Equilibrium, Robot, SolveError, SolverOptions};
use argmin::core::{Error as ArgminError, Executor, Jacobian, Operator, State};
use argmin::solver::gaussnewton::GaussNewton;
use nalgebra as na;
use std::cell::{Cell, RefCell};

/// A converged fit for one set of free cables.
#[derive(Debug, Clone)]
pub struct Fit {
    /// All actuating tensions \[N\]; zero outside the free set.
    pub tensions: Vec<f64>,
    /// The equilibrium at those tensions.
    pub equilibrium: Equilibrium,
    /// The model's value of every reading [mm; N for a load cell].
    pub model_mm: Vec<f64>,
    /// Root mean square of measured minus model over the sensing cables \[mm\].
    pub rms_mm: f64,
    /// Gauss-Newton iterations over all active-set rounds.
    pub iterations: usize,
    /// Free cables whose tension the active set had to pin at zero.
    pub pinned: Vec<usize>,
    /// The cables left free at the end: neither slack nor pinned.
    pub free: Vec<usize>,
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The equilibrium at some tensions of the fit did not solve.
    #[error("equilibrium: {0}")]
    Equilibrium(#[from] SolveError),
    /// Gauss-Newton failed; argmin's message says why.
    #[error("least squares: {0}")]
    LeastSquares(String),
    /// Stopped early: far worse than another slack choice already is.
    #[error("{ABANDONED}")]
    Abandoned,
}

/// Sensitivities of every reading to the tensions `d h / dT` [reading units per N] at an
/// equilibrium, by the implicit function theorem: `dq/dT = -(dQ/dq)^-1 dQ/dT`, `dh/dT =
/// (dh/dq)(dq/dT) + dh/dT|q` (the last the encoders' stretch and the load cells).
pub fn sensitivities(eq: &Equilibrium) -> Option<nalgebra::DMatrix<f64>> {
    let lu = eq.eval.jacobian.clone().lu();
    let dq_dt = lu.solve(&(-&eq.eval.d_residual_d_tension))?;
    Some(&eq.eval.d_readings_dq * dq_dt + &eq.eval.d_readings_dt)
}

/// The least-squares problem argmin sees: parameters are the free tensions.
struct TensionProblem<'a> {
    ctx: &'a FitContext<'a>,
    free: &'a [usize],
    /// The most recent equilibrium: the warm start of the next solve, and a cache.
    last: RefCell<Equilibrium>,
    /// Residual evaluations so far.
    applied: Cell<usize>,
    /// Set when the fit is stopped as hopeless (argmin's error only carries a message).
    abandoned: &'a Cell<bool>,
}

/// The message a fit abandoned as hopeless stops argmin with.
const ABANDONED: &str = "abandoned: far worse than another slack choice";

impl TensionProblem<'_> {
    fn tensions(&self, p: &na::DVector<f64>) -> Vec<f64> {
        let mut t = vec![0.0; self.ctx.robot.actuating.len()];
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
            *last = solve_equilibrium_signed(self.ctx.robot, &t, Some(&last), self.ctx.solver)
                .map_err(|e| ArgminError::msg(e.to_string()))?;
        }
        Ok(f(&last))
    }
}

impl Operator for TensionProblem<'_> {
    type Param = na::DVector<f64>;
    type Output = na::DVector<f64>;

    /// Model minus measured sensing displacement, in units of each reading's sigma.
    fn apply(&self, p: &Self::Param) -> Result<Self::Output, ArgminError> {
        let measured = self.ctx.readings.values;
        let sigma = self.ctx.readings.sigma_mm;
        let r = self.at(p, |eq| {
            na::DVector::from_fn(measured.len(), |i, _| {
                (eq.eval.readings[i] - measured[i]) / sigma[i]
            })
        })?;
        self.applied.set(self.applied.get() + 1);
        if let Some(bound) = self.ctx.bound {
            // From the residual after the first Gauss-Newton step on (the first is at the
            // linearized guess): a hopeless choice costs two model evaluations, not five.
            if self.applied.get() > 1 && bound.far_worse(r.norm_squared(), r.len()) {
                self.abandoned.set(true);
                return Err(ArgminError::msg(ABANDONED));
            }
        }
        Ok(r)
    }
}

impl Jacobian for TensionProblem<'_> {
    type Param = na::DVector<f64>;
    type Jacobian = na::DMatrix<f64>;

    /// `W^(1/2) d delta / dT_free` [1/N].
    fn jacobian(&self, p: &Self::Param) -> Result<Self::Jacobian, ArgminError> {
        let s = self
            .at(p, sensitivities)?
            .ok_or_else(|| ArgminError::msg("singular equilibrium Jacobian"))?;
        let sigma = self.ctx.readings.sigma_mm;
        Ok(na::DMatrix::from_fn(s.nrows(), self.free.len(), |i, k| {
            s[(i, self.free[k])] / sigma[i]
        }))
    }
}

/// Settings of the fit.
#[derive(Debug, Clone, Copy)]
pub struct FitOptions {
    /// Gauss-Newton iterations at most per active-set round.
    pub max_iterations: u64,
    /// Stop when the residual norm changes by less than this \[mm\] (the fit runs on residuals
    /// in units of sigma: the tolerance is divided by the mean sigma).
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

/// What every fit of one estimate shares.
#[derive(Clone, Copy)]
pub struct FitContext<'a> {
    /// The robot.
    pub robot: &'a Robot,
    /// Every reading of the sample and its sigma: the fit minimises
    /// `sum ((measured - model) / sigma)^2`.
    pub readings: Readings<'a>,
    /// Settings of the equilibrium solver.
    pub solver: &'a SolverOptions,
    /// Settings of the fit.
    pub opts: &'a FitOptions,
    /// The best score any slack choice of this estimate has reached so far: a fit still far
    /// worse ([`SearchBound::far_worse`]) after its first Gauss-Newton step is abandoned as
    /// hopeless.
    pub bound: Option<&'a SearchBound>,
}

/// Fits the tensions of cables `free` (all others held at zero), starting from `start` (an
/// equilibrium, e.g. the previous estimate) and the guess `guess` for the free tensions.
pub fn fit_tensions(
    ctx: &FitContext,
    free: &[usize],
    guess: &[f64],
    start: &Equilibrium,
) -> Result<Fit, FitError> {
    let robot = ctx.robot;
    let mut free: Vec<usize> = free.to_vec();
    let mut guess: Vec<f64> = guess.iter().map(|t| t.max(0.0)).collect();
    let mut pinned = Vec::new();
    let mut iterations = 0;
    let mut start = start.clone();
    loop {
        let (tensions, eq, iters) = if free.is_empty() {
            let t = vec![0.0; robot.actuating.len()];
            let eq = solve_equilibrium_signed(robot, &t, Some(&start), ctx.solver)?;
            (t, eq, 0)
        } else {
            run_gauss_newton(ctx, &free, &guess, &start)?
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
                start = solve_equilibrium_signed(robot, &t, Some(&eq), ctx.solver)?;
            }
            None => {
                let model_mm = eq.eval.readings.as_slice().to_vec();
                let rms_mm = rms(model_mm
                    .iter()
                    .zip(ctx.readings.values)
                    .take(robot.sensing.len())
                    .map(|(a, b)| b - a));
                return Ok(Fit {
                    tensions,
                    equilibrium: eq,
                    model_mm,
                    rms_mm,
                    iterations,
                    pinned,
                    free,
                });
            }
        }
    }
}

/// The mean of the readings' sigma [mm] (1 with none).
fn mean_sigma(sigma_mm: &[f64]) -> f64 {
    if sigma_mm.is_empty() {
        1.0
    } else {
        sigma_mm.iter().sum::<f64>() / sigma_mm.len() as f64
    }
}

/// Root mean square of a sequence.
pub fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
}

/// Gauss-Newton with full steps, and again with half steps if full steps fail.
fn run_gauss_newton(
    ctx: &FitContext,
    free: &[usize],
    guess: &[f64],
    start: &Equilibrium,
) -> Result<(Vec<f64>, Equilibrium, usize), FitError> {
    match gauss_newton(ctx, free, guess, start, 1.0) {
        Err(FitError::LeastSquares(_)) => gauss_newton(ctx, free, guess, start, 0.5),
        other => other,
    }
}

fn gauss_newton(
    ctx: &FitContext,
    free: &[usize],
    guess: &[f64],
    start: &Equilibrium,
    gamma: f64,
) -> Result<(Vec<f64>, Equilibrium, usize), FitError> {
    let abandoned = Cell::new(false);
    let problem = TensionProblem {
        ctx,
        free,
        last: RefCell::new(start.clone()),
        applied: Cell::new(0),
        abandoned: &abandoned,
    };
    let ls_error = |e: ArgminError| FitError::LeastSquares(e.to_string());
    // Plain Gauss-Newton steps: every iteration costs one equilibrium solve and the count is
    // bounded. (argmin's backtracking line search has no iteration bound of its own and can
    // spin where rounding hides the last decrease.) The linearized start makes full steps safe.
    let gn = GaussNewton::new()
        .with_gamma(gamma)
        .map_err(ls_error)?
        .with_tolerance(ctx.opts.tolerance_mm / mean_sigma(ctx.readings.sigma_mm))
        .map_err(ls_error)?;
    let init = na::DVector::from_column_slice(guess);
    let result = Executor::new(problem, gn)
        .configure(|c| c.param(init).max_iters(ctx.opts.max_iterations))
        .ctrlc(false)
        .timer(false)
        .run();
    let result = match result {
        Ok(r) => r,
        Err(_) if abandoned.get() => return Err(FitError::Abandoned),
        Err(e) => return Err(ls_error(e)),
    };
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
