//! Static equilibrium `Q(q, T) = 0` (MODEL.md, "Static equilibrium"), its exact Jacobian,
//! and the damped Newton solver.
//!
//! Generalized force of coordinate `k` of subsegment `m` (twist `xi_k = (omega_k, v_k)` in
//! the world frame, moving every point `P` beyond disk `m-1` by `omega_k x P + v_k`):
//!
//! ```text
//! Q_k = -K_k q_k + g . (omega_k x C_m + M_m v_k) - sum_j t_{j,m} dl_{j,m}/dq_k
//! ```
//!
//! with `M_m`, `C_m` the mass and first moment of disks `m..n`. Only piece `m` of a cable
//! changes length with `q_m`, so the cable term needs the local length gradient alone; the
//! capstan tensions `t_{j,m}` depend on the turning angles at holes `0..m-1`.

use super::kinematics::{Frames, PieceJet, SubsegmentJet, VecJet};
use super::robot::Robot;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Why an equilibrium could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error("expected {expected} tensions, got {got}")]
    TensionCount { expected: usize, got: usize },
    #[error("tension T{index} is {value}: tensions must be finite and >= 0")]
    BadTension { index: usize, value: f64 },
    #[error("the start configuration is not finite or has the wrong length")]
    BadStart,
    #[error("equilibrium did not converge after {iterations} iterations (residual {residual:.3e})")]
    NoConvergence { iterations: usize, residual: f64 },
}

impl SolveError {
    /// The residual norm reached, for a solve that ran but did not converge.
    pub fn residual(&self) -> Option<f64> {
        match self {
            SolveError::NoConvergence { residual, .. } => Some(*residual),
            _ => None,
        }
    }
}

/// Everything the model gives at one configuration `q` under tensions `T`.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// `Q(q, T)`, length `3 n`.
    pub residual: DVector<f64>,
    /// `dQ/dq`, `3n x 3n` (exact, including the friction angles).
    pub jacobian: DMatrix<f64>,
    /// `dQ/dT`, `3n x r`.
    pub d_residual_d_tension: DMatrix<f64>,
    /// Sensing cable displacements `delta` [m].
    pub sensing: DVector<f64>,
    /// `d delta_sensing / dq`, `eta x 3n`.
    pub d_sensing_dq: DMatrix<f64>,
    /// Actuating cable displacements [m].
    pub actuation: DVector<f64>,
    /// World frames of the disks.
    pub frames: Frames,
}

/// Turning angle `alpha = atan2(|a x b|, a . b)` between unit vectors and its gradients
/// through `da`, `db` (columns per coordinate). Zero gradient where the cable runs straight.
fn turn_angle(a: &VecJet, b: &VecJet) -> (f64, Vector3<f64>, Vector3<f64>) {
    let c = a.value.cross(&b.value);
    let s = c.norm();
    let cs = a.value.dot(&b.value);
    let alpha = s.atan2(cs);
    if s == 0.0 {
        return (alpha, Vector3::zeros(), Vector3::zeros());
    }
    let den = s * s + cs * cs;
    let dalpha = |dc: Vector3<f64>, dcos: f64| (cs * c.dot(&dc) / s - s * dcos) / den;
    let ga = Vector3::from_fn(|k, _| {
        let da = a.grad.column(k).into_owned();
        dalpha(da.cross(&b.value), da.dot(&b.value))
    });
    let gb = Vector3::from_fn(|k, _| {
        let db = b.grad.column(k).into_owned();
        dalpha(a.value.cross(&db), a.value.dot(&db))
    });
    (alpha, ga, gb)
}

/// Evaluates `Q`, `dQ/dq`, `dQ/dT` and the cable displacements at `q` (length `3 n`).
pub fn evaluate(robot: &Robot, q: &[f64], tensions: &[f64]) -> Evaluation {
    let n = robot.n;
    let dof = 3 * n;
    let holes: Vec<Vector3<f64>> = robot
        .actuating
        .iter()
        .chain(robot.sensing.iter())
        .map(|c| c.h)
        .collect();
    let n_act = robot.actuating.len();
    let n_sens = robot.sensing.len();

    // Local subsegment jets; pieces[m][c] is piece m+1 of cable c (actuating first).
    let mut jets = Vec::with_capacity(n);
    let mut pieces: Vec<Vec<PieceJet>> = Vec::with_capacity(n);
    for m in 0..n {
        let mut ps = Vec::with_capacity(holes.len());
        jets.push(SubsegmentJet::new(
            [q[3 * m], q[3 * m + 1], q[3 * m + 2]],
            robot.l0,
            &holes,
            &mut ps,
        ));
        pieces.push(ps);
    }

    // World chain and coordinate twists.
    let mut p = vec![Vector3::zeros(); n + 1];
    let mut r = vec![Matrix3::identity(); n + 1];
    for m in 0..n {
        p[m + 1] = p[m] + r[m] * jets[m].p;
        r[m + 1] = r[m] * jets[m].r;
    }
    let omega: Vec<Vector3<f64>> = (0..dof)
        .map(|k| r[k / 3] * jets[k / 3].omega[k % 3])
        .collect();
    let v: Vec<Vector3<f64>> = (0..dof)
        .map(|k| r[k / 3] * jets[k / 3].v[k % 3] - omega[k].cross(&p[k / 3]))
        .collect();

    // Suffix sums over disks m+1..n (subsegment index m, 0-based): mass and first moment.
    let g = robot.gravity;
    let mut mass_beyond = vec![0.0; n + 1];
    let mut moment_beyond = vec![Vector3::zeros(); n + 1];
    for m in (0..n).rev() {
        mass_beyond[m] = mass_beyond[m + 1] + robot.mass;
        moment_beyond[m] = moment_beyond[m + 1] + p[m + 1] * robot.mass;
    }

    let mut residual = DVector::zeros(dof);
    let mut jacobian = DMatrix::zeros(dof, dof);
    let stiffness = [robot.k_bend, robot.k_bend, robot.k_twist];

    // Elastic core and gravity.
    for k in 0..dof {
        let m = k / 3;
        let (mm, cm) = (mass_beyond[m], moment_beyond[m]);
        residual[k] = -stiffness[k % 3] * q[k] + g.dot(&(omega[k].cross(&cm) + v[k] * mm));
        jacobian[(k, k)] -= stiffness[k % 3];
        for l in 0..dof {
            let rr = l / 3;
            let d = if rr < m {
                omega[l].cross(&omega[k]).cross(&cm)
                    + omega[k].cross(&omega[l].cross(&cm))
                    + omega[l].cross(&v[k]) * mm
            } else if rr == m {
                let (a, b) = (k % 3, l % 3);
                let dw = r[m] * jets[m].domega[a][b];
                let dv = r[m] * jets[m].dv[a][b] - dw.cross(&p[m]);
                dw.cross(&cm) + dv * mm + omega[k].cross(&(omega[l].cross(&cm) + v[l] * mm))
            } else {
                omega[k].cross(&(omega[l].cross(&moment_beyond[rr]) + v[l] * mass_beyond[rr]))
            };
            jacobian[(k, l)] += g.dot(&d);
        }
    }

    // Actuating cables with capstan friction.
    let mut d_residual_d_tension = DMatrix::zeros(dof, n_act);
    let mut actuation = DVector::zeros(n_act);
    let straight_in = VecJet {
        value: Vector3::z(),
        grad: Matrix3::zeros(),
    };
    let mut d_angle = DVector::zeros(dof);
    for (j, cable) in robot.actuating.iter().enumerate() {
        let mut angle_sum = 0.0;
        d_angle.fill(0.0);
        let mut path = 0.0;
        for m in 0..cable.tau {
            let piece = &pieces[m][j];
            path += piece.len;
            let incoming = if m == 0 {
                &straight_in
            } else {
                &pieces[m - 1][j].dir_distal
            };
            let (alpha, g_prev, g_cur) = turn_angle(incoming, &piece.dir);
            angle_sum += alpha;
            for b in 0..3 {
                if m > 0 {
                    d_angle[3 * (m - 1) + b] += g_prev[b];
                }
                d_angle[3 * m + b] += g_cur[b];
            }
            let e = (-robot.mu * angle_sum).exp();
            let t = tensions[j] * e;
            for a in 0..3 {
                let k = 3 * m + a;
                residual[k] -= t * piece.grad[a];
                d_residual_d_tension[(k, j)] = -e * piece.grad[a];
                for b in 0..3 {
                    jacobian[(k, 3 * m + b)] -= t * piece.hess[(a, b)];
                }
                let scale = robot.mu * t * piece.grad[a];
                if scale != 0.0 {
                    for l in 0..3 * (m + 1) {
                        jacobian[(k, l)] += scale * d_angle[l];
                    }
                }
            }
        }
        actuation[j] = cable.tau as f64 * robot.l0 - path;
    }

    // Sensing cables.
    let mut sensing = DVector::zeros(n_sens);
    let mut d_sensing_dq = DMatrix::zeros(n_sens, dof);
    for (j, cable) in robot.sensing.iter().enumerate() {
        let mut path = 0.0;
        for (m, ps) in pieces.iter().enumerate().take(cable.tau) {
            let piece = &ps[n_act + j];
            path += piece.len;
            for a in 0..3 {
                d_sensing_dq[(j, 3 * m + a)] = -piece.grad[a];
            }
        }
        sensing[j] = cable.tau as f64 * robot.l0 - path;
    }

    Evaluation {
        residual,
        jacobian,
        d_residual_d_tension,
        sensing,
        d_sensing_dq,
        actuation,
        frames: Frames { p, r },
    }
}

/// Newton's method settings.
#[derive(Debug, Clone, Copy)]
pub struct SolverOptions {
    /// Converged when `max |Q_k|` is below this [N m^2 for curvatures, N m for twists].
    pub residual_tol: f64,
    /// Newton iterations at most, per continuation stage.
    pub max_iterations: usize,
    /// Step halvings at most when a full step does not reduce the residual.
    pub max_halvings: usize,
    /// Continuation stages tried at most when a direct solve fails (tension split into
    /// 2, 4, 8, ... steps from the start).
    pub max_continuation: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            residual_tol: 1e-12,
            max_iterations: 50,
            max_halvings: 30,
            max_continuation: 5,
        }
    }
}

/// A solved equilibrium.
#[derive(Debug, Clone)]
pub struct Equilibrium {
    /// Tensions it was solved for [N].
    pub tensions: Vec<f64>,
    /// `q = (beta_1, gamma_1, eps_1, ...)`.
    pub q: DVector<f64>,
    /// Model quantities at the solution.
    pub eval: Evaluation,
    /// Newton iterations taken (all continuation stages).
    pub iterations: usize,
    /// `max |Q_k|` at the solution.
    pub residual: f64,
}

fn max_abs(v: &DVector<f64>) -> f64 {
    v.iter().fold(
        0.0,
        |m, x| if x.is_nan() { f64::NAN } else { m.max(x.abs()) },
    )
}

fn check_tensions(robot: &Robot, tensions: &[f64]) -> Result<(), SolveError> {
    if tensions.len() != robot.actuating.len() {
        return Err(SolveError::TensionCount {
            expected: robot.actuating.len(),
            got: tensions.len(),
        });
    }
    match tensions
        .iter()
        .enumerate()
        .find(|(_, t)| !t.is_finite() || **t < 0.0)
    {
        Some((i, &value)) => Err(SolveError::BadTension {
            index: i + 1,
            value,
        }),
        None => Ok(()),
    }
}

/// Damped Newton from `q` at fixed tensions. Returns the solution or the residual reached.
fn newton(
    robot: &Robot,
    tensions: &[f64],
    mut q: DVector<f64>,
    opts: &SolverOptions,
    iterations: &mut usize,
) -> Result<(DVector<f64>, Evaluation, f64), f64> {
    let mut eval = evaluate(robot, q.as_slice(), tensions);
    let mut res = max_abs(&eval.residual);
    for _ in 0..opts.max_iterations {
        if res.is_nan() {
            return Err(res);
        }
        if res <= opts.residual_tol {
            return Ok((q, eval, res));
        }
        *iterations += 1;
        let Some(step) = eval.jacobian.clone().lu().solve(&(-&eval.residual)) else {
            return Err(res);
        };
        if step.iter().any(|x| !x.is_finite()) {
            return Err(res);
        }
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..=opts.max_halvings {
            let trial = &q + &step * lambda;
            let trial_eval = evaluate(robot, trial.as_slice(), tensions);
            let trial_res = max_abs(&trial_eval.residual);
            if trial_res < res {
                q = trial;
                eval = trial_eval;
                res = trial_res;
                accepted = true;
                break;
            }
            lambda *= 0.5;
        }
        if !accepted {
            // Rounding floor: no step can reduce the residual further.
            return if res <= opts.residual_tol * 1e3 {
                Ok((q, eval, res))
            } else {
                Err(res)
            };
        }
    }
    if res <= opts.residual_tol {
        Ok((q, eval, res))
    } else {
        Err(res)
    }
}

/// Solves `Q(q, T) = 0` by damped Newton with the exact Jacobian, starting from `start`
/// (a previous solution, with its tensions) or from `q = 0`.
///
/// When the direct solve fails, the tension is raised from the start's in 2, 4, 8, ...
/// stages, each solved from the last. Never panics; bad input and failure are errors.
pub fn solve_equilibrium(
    robot: &Robot,
    tensions: &[f64],
    start: Option<(&DVector<f64>, &[f64])>,
    opts: &SolverOptions,
) -> Result<Equilibrium, SolveError> {
    check_tensions(robot, tensions)?;
    let zero_t = vec![0.0; tensions.len()];
    let (q0, t0) = match start {
        Some((q, t)) => {
            if q.len() != robot.dof() || q.iter().any(|x| !x.is_finite()) {
                return Err(SolveError::BadStart);
            }
            check_tensions(robot, t).map_err(|_| SolveError::BadStart)?;
            (q.clone(), t.to_vec())
        }
        None => (DVector::zeros(robot.dof()), zero_t),
    };
    let mut iterations = 0;
    let mut best = f64::INFINITY;
    for stage in 0..=opts.max_continuation {
        let steps = 1usize << stage;
        let mut q = q0.clone();
        let mut outcome = None;
        for s in 1..=steps {
            let f = s as f64 / steps as f64;
            let t: Vec<f64> = t0
                .iter()
                .zip(tensions)
                .map(|(a, b)| a + (b - a) * f)
                .collect();
            match newton(robot, &t, q, opts, &mut iterations) {
                Ok((qs, eval, res)) => {
                    q = qs.clone();
                    if s == steps {
                        outcome = Some((qs, eval, res));
                    }
                }
                Err(res) => {
                    best = best.min(if res.is_nan() { f64::INFINITY } else { res });
                    break;
                }
            }
        }
        if let Some((q, eval, residual)) = outcome {
            return Ok(Equilibrium {
                tensions: tensions.to_vec(),
                q,
                eval,
                iterations,
                residual,
            });
        }
    }
    Err(SolveError::NoConvergence {
        iterations,
        residual: best,
    })
}
