//! The tracking fit: one Gauss-Newton in the shape and the tensions together.
//!
//! The nested fit solves the equilibrium `Q(q, T) = 0` to convergence at every tension
//! iterate. Here the equilibrium is a constraint linearized at each iterate instead:
//! `dq = -Qq^-1 (Q + QT dT)`, so the predicted displacements are
//! `delta + Dq dq = delta - Dq Qq^-1 Q + S dT` with `S = -Dq Qq^-1 QT` the sensitivities, and
//! the tension step is the weighted least-squares solution of `S_F dT = measured - delta +
//! Dq Qq^-1 Q`. Each iteration costs one model evaluation and one LU factorization, and the
//! first starts from the previous estimate's evaluation and factorization (none at all).
//!
//! It stops when the last tension step was under [`TENSION_STEP_N`] and the equilibrium
//! residual meets the solver's tolerance (the result is an equilibrium, like the nested fit's),
//! at the same point as the nested fit: there `Q = 0` and `S_F^T W r = 0`. Non-negative
//! tensions as in the nested fit: once converged, the most negative free tension is pinned at
//! zero and the iteration continues. The analysis at the result (uncertainty, tracking test)
//! is computed there from the previous iterate's `dq/dT` and factorization, refined once
//! against the result's own Jacobian (the step between them is under 1e-4 N: the refinement
//! leaves about 1e-10 of `dq/dT` at most, or else the Jacobian is factored). The model is
//! evaluated for the pulling cables only (`evaluate_pulling_into`).

use super::bound::SearchBound;
use super::dense::{DenseLu, max_abs};
use super::nonnegative;
use super::uncertainty::{Analysis, Readings};
use crate::model::equilibrium::evaluate_pulling_into;
use crate::model::{Equilibrium, Evaluation, Robot, SolverOptions};

/// Converged when the last tension step was below this [N] (and the equilibrium holds).
pub const TENSION_STEP_N: f64 = 1e-4;

/// Iterations at most, all active-set rounds together; past them the nested fit takes over.
const MAX_ITERATIONS: usize = 30;

/// Everything one joint fit needs, allocated once per robot shape.
#[derive(Debug, Clone)]
pub struct JointWork {
    /// The iterate; on success the result (an equilibrium at its tensions).
    pub eq: Equilibrium,
    /// The factorization of `eq.eval.jacobian`, or on success possibly of the iterate's before
    /// it (one step under [`TENSION_STEP_N`] away, which the analysis was refined against):
    /// near enough to start the next fit from.
    pub lu: DenseLu,
    /// The linearization at the iterate: on success, the result's.
    pub analysis: Analysis,
    /// The free cables of the current active-set round.
    pub free: Vec<usize>,
    /// Whether `analysis` is the linearization at the warm state the next fit starts from
    /// (the tracker sets it after keeping a fit): the first step then reuses it and only
    /// weighs the new readings. Cleared by every fit.
    pub analysis_at_warm: bool,
    step_q: Vec<f64>,
    rhs: Vec<f64>,
    dt: Vec<f64>,
    tmp: Vec<f64>,
}

impl JointWork {
    /// Storage shaped for `robot`.
    pub fn new(robot: &Robot) -> JointWork {
        let eval = Evaluation::zeros(robot);
        JointWork {
            eq: Equilibrium {
                tensions: vec![0.0; robot.actuating.len()],
                q: nalgebra::DVector::zeros(robot.coordinate_count()),
                eval,
                iterations: 0,
                residual: f64::INFINITY,
            },
            lu: DenseLu::default(),
            analysis: Analysis::default(),
            free: Vec::with_capacity(robot.actuating.len()),
            analysis_at_warm: false,
            step_q: Vec::with_capacity(robot.coordinate_count()),
            rhs: Vec::with_capacity(robot.sensing.len()),
            dt: Vec::with_capacity(robot.actuating.len()),
            tmp: Vec::with_capacity(robot.coordinate_count()),
        }
    }

    /// Whether this storage has `robot`'s shape.
    pub fn fits(&self, robot: &Robot) -> bool {
        self.eq.eval.fits(robot) && self.eq.q.len() == robot.coordinate_count()
    }
}

/// What a joint fit shares with the estimator.
pub struct JointContext<'a> {
    pub robot: &'a Robot,
    pub readings: Readings<'a>,
    pub solver: &'a SolverOptions,
    /// In a search, the best score any slack choice has reached so far: a fit whose `chi2`,
    /// or the `chi2` its linearization promises with every tension `>= 0`, is far worse
    /// ([`SearchBound::far_worse`]) after the second iteration of its first active-set round or
    /// the first of a later one is abandoned as hopeless.
    pub bound: Option<&'a SearchBound>,
}

/// Why a joint fit gave no result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointFailure {
    /// Far worse than another slack choice already is.
    Abandoned,
    /// No convergence (or a singular or non-finite linearization): use the nested fit.
    NotConverged,
}

/// `chi2` of measured minus model sensing displacements, weighed by their sigma.
fn chi2_at(ctx: &JointContext, eval: &Evaluation) -> f64 {
    ctx.readings
        .values
        .iter()
        .zip(eval.readings.iter())
        .zip(ctx.readings.sigma_mm)
        .map(|((m, d), s)| ((m - d) / s).powi(2))
        .sum()
}

/// Computes at `eval` (factored in `lu`) the analysis over `free`, and the joint step: the
/// tension step into `w.dt` (one per free cable) and the shape step into `w.step_q`. With
/// `reuse`, `analysis` already is the linearization at `eval` over `free` and only the
/// readings are weighed again. False when the linearization is unusable.
fn linearize(
    ctx: &JointContext,
    eval: &Evaluation,
    lu: &DenseLu,
    free: &[usize],
    analysis: &mut Analysis,
    w: &mut StepBuffers,
    reuse: bool,
) -> bool {
    // Shape step at unchanged tensions, -Qq^-1 Q, solved with the analysis' dq/dT.
    w.step_q.clear();
    w.step_q.extend(eval.residual.iter().map(|r| -r));
    // Reused only with the same free cables and the same noise (the app can change the
    // noise between samples).
    if reuse && analysis.free == free && analysis.weigh_readings(eval, ctx.readings) {
        if !lu.solve_in_place(w.step_q, w.tmp) {
            return false;
        }
    } else if !analysis.update_solving(eval, lu, free, ctx.readings, w.step_q) {
        return false;
    }
    // Residuals the tension step is fitted to: W^(1/2) (measured - delta - Dq step_q).
    let n = ctx.readings.values.len();
    w.rhs.clear();
    w.rhs.extend((0..n).map(|i| {
        let moved: f64 = (0..w.step_q.len())
            .map(|l| eval.d_readings_dq[(i, l)] * w.step_q[l])
            .sum();
        analysis.weighted_r[i] - moved / ctx.readings.sigma_mm[i]
    }));
    w.dt.clear();
    w.dt.resize(free.len(), 0.0);
    analysis.solve_tension_step(w.rhs, w.dt);
    if !w.dt.iter().all(|x| x.is_finite()) {
        return false;
    }
    // Shape step of the tension step: dq/dT_F dT.
    for (c, &j) in free.iter().enumerate() {
        let d = w.dt[c];
        for (l, s) in w.step_q.iter_mut().enumerate() {
            *s += analysis.dq_dt[(l, j)] * d;
        }
    }
    true
}

/// The `chi2` the linearization in `analysis` promises for the tensions over `free` kept
/// `>= 0`, from the weighted residuals `rhs` of the step (see [`super::nonnegative`]).
fn promised_chi2(
    ctx: &JointContext,
    analysis: &Analysis,
    free: &[usize],
    tensions: &[f64],
    rhs: &[f64],
) -> Option<f64> {
    let n = ctx.readings.values.len();
    let mut t = [0.0; nonnegative::MAX_FREE];
    if free.len() > t.len() {
        return None;
    }
    for (x, &j) in t.iter_mut().zip(free) {
        *x = tensions[j];
    }
    let ws = analysis.weighted_s.as_slice();
    nonnegative::nonnegative_chi2(&nonnegative::Linearized {
        b: rhs,
        column: |c: usize| &ws[free[c] * n..(free[c] + 1) * n],
        t: &t[..free.len()],
    })
}

/// Borrowed step buffers of a [`JointWork`] (split from its other fields for the borrow
/// checker).
struct StepBuffers<'a> {
    step_q: &'a mut Vec<f64>,
    rhs: &'a mut Vec<f64>,
    dt: &'a mut Vec<f64>,
    tmp: &'a mut Vec<f64>,
}

/// Fits the tensions of the cables not in `slack` from the previous equilibrium `warm`, whose
/// Jacobian is factored in `warm_lu`. On success `work.eq` is the equilibrium of the fit,
/// `work.lu` its factorization, `work.analysis` its linearization over `work.free`; returns the
/// iterations.
pub fn fit(
    ctx: &JointContext,
    slack: &[usize],
    warm: &Equilibrium,
    warm_lu: &DenseLu,
    work: &mut JointWork,
) -> Result<usize, JointFailure> {
    fit_inner(ctx, slack, warm, warm_lu, work).ok_or(JointFailure::NotConverged)?
}

fn fit_inner(
    ctx: &JointContext,
    slack: &[usize],
    warm: &Equilibrium,
    warm_lu: &DenseLu,
    work: &mut JointWork,
) -> Option<Result<usize, JointFailure>> {
    let robot = ctx.robot;
    let r = robot.actuating.len();
    let tol = ctx.solver.residual_tol;
    let JointWork {
        eq,
        lu,
        analysis,
        free,
        analysis_at_warm,
        step_q,
        rhs,
        dt,
        tmp,
    } = work;
    let reuse = std::mem::replace(analysis_at_warm, false);
    free.clear();
    free.extend((0..r).filter(|j| !slack.contains(j)));
    if !warm_lu.is_ok() || warm.tensions.len() != r || warm.q.len() != robot.coordinate_count() {
        return None;
    }
    // The first step from the warm state itself, unless its slack cables pull (another
    // choice was tracked): then from its shape with those cables at zero.
    let from_warm = slack.iter().all(|&j| warm.tensions[j] == 0.0);
    eq.tensions.clear();
    eq.tensions.extend_from_slice(&warm.tensions);
    for &j in slack {
        eq.tensions[j] = 0.0;
    }
    eq.q.as_mut_slice().copy_from_slice(warm.q.as_slice());
    let mut buffers = StepBuffers {
        step_q,
        rhs,
        dt,
        tmp,
    };
    if from_warm {
        if !linearize(
            ctx,
            &warm.eval,
            warm_lu,
            free,
            analysis,
            &mut buffers,
            reuse,
        ) {
            return None;
        }
    } else {
        evaluate_pulling_into(robot, eq.q.as_slice(), &eq.tensions, &mut eq.eval);
        if !lu.factor(&eq.eval.jacobian)
            || !linearize(ctx, &eq.eval, lu, free, analysis, &mut buffers, false)
        {
            return None;
        }
    }
    // Whether `lu` holds the factorization at the previous iterate (else `warm_lu` does).
    let mut lu_at_previous = !from_warm;
    let mut iterations = 0;
    // Iterations of the current active-set round (since the start or the last pin).
    let mut round_iterations = 0;
    loop {
        if iterations >= MAX_ITERATIONS {
            return None;
        }
        iterations += 1;
        // Take the step.
        let step_t = max_abs(buffers.dt);
        for (c, &j) in free.iter().enumerate() {
            eq.tensions[j] += buffers.dt[c];
        }
        for (q, s) in eq.q.iter_mut().zip(buffers.step_q.iter()) {
            *q += s;
        }
        if !eq.q.iter().all(|x| x.is_finite()) {
            return None;
        }
        evaluate_pulling_into(robot, eq.q.as_slice(), &eq.tensions, &mut eq.eval);
        eq.residual = max_abs(eq.eval.residual.as_slice());
        if eq.residual.is_nan() {
            return None;
        }
        // A hopeless choice stops before its factorization, in whichever active-set round it
        // shows: pinning a cable only removes freedom, so a round's RMS is about the least the
        // rounds after it can reach. The first round is judged after its second step (its
        // first starts from the start's linearization, far away), a later one after its first
        // (from the converged point of the round before, where that step lands near the
        // round's value).
        round_iterations += 1;
        let judged_at = if round_iterations == iterations { 2 } else { 1 };
        let judged = round_iterations == judged_at;
        if judged
            && let Some(bound) = ctx.bound
            && bound.far_worse(chi2_at(ctx, &eq.eval), ctx.readings.values.len())
        {
            return Some(Err(JointFailure::Abandoned));
        }
        // At a converged point only the analysis is needed, not another step: the previous
        // iterate's dq/dT (one step under TENSION_STEP_N away, solved with `lu`) refined
        // against this Jacobian, or a new factorization when that is not exact enough.
        let converged = step_t < TENSION_STEP_N && eq.residual <= tol;
        let near =
            converged && lu_at_previous && analysis.update_near(&eq.eval, lu, free, ctx.readings);
        if !near {
            if !lu.factor(&eq.eval.jacobian) {
                return None;
            }
            lu_at_previous = true;
            let linearized = if converged {
                analysis.update(&eq.eval, lu, free, ctx.readings)
            } else {
                linearize(ctx, &eq.eval, lu, free, analysis, &mut buffers, false)
            };
            if !linearized {
                return None;
            }
        }
        if !converged {
            // The same judgement by what the linearization promises once the tensions are
            // kept >= 0: the first round's fit with negative tensions may look good where
            // every later round is far off.
            if judged
                && let Some(bound) = ctx.bound
                && promised_chi2(ctx, analysis, free, &eq.tensions, buffers.rhs)
                    .is_some_and(|p| bound.far_worse(p, ctx.readings.values.len()))
            {
                return Some(Err(JointFailure::Abandoned));
            }
            continue;
        }
        // Converged over this free set: pin the most negative tension, or finish.
        let most_negative = free
            .iter()
            .enumerate()
            .filter(|(_, j)| eq.tensions[**j] < 0.0)
            .min_by(|a, b| eq.tensions[*a.1].total_cmp(&eq.tensions[*b.1]));
        match most_negative {
            Some((k, &j)) => {
                free.remove(k);
                round_iterations = 0;
                eq.tensions[j] = 0.0;
                // Pinning only stops a cable: the evaluation holds what that needs.
                if !eq.eval.set_tensions(&eq.tensions) {
                    return None;
                }
                eq.residual = max_abs(eq.eval.residual.as_slice());
                if !lu.factor(&eq.eval.jacobian)
                    || !linearize(ctx, &eq.eval, lu, free, analysis, &mut buffers, false)
                {
                    return None;
                }
            }
            None => {
                eq.iterations = iterations;
                return Some(Ok(iterations));
            }
        }
    }
}
