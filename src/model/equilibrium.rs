//! Static equilibrium `Q(q, T) = 0` (docs/model.md, "Static equilibrium"), its exact Jacobian,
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

use super::kinematics::{Frames, PieceJet, PieceNeeds, SubsegmentJet, VecJet};
use super::robot::Robot;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Why an equilibrium could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The tensions do not match the robot's actuating cables in number.
    #[error("expected {expected} tensions, got {got}")]
    TensionCount {
        /// The number of actuating cables.
        expected: usize,
        /// The number of tensions given.
        got: usize,
    },
    /// A tension is not finite, or negative where it must not be.
    #[error("tension T{index} is {value}: tensions must be finite and >= 0")]
    BadTension {
        /// The cable, 1-based (as in `T1`).
        index: usize,
        /// The tension given \[N\].
        value: f64,
    },
    /// The start configuration is not finite or is not `3 n` long.
    #[error("the start configuration is not finite or has the wrong length")]
    BadStart,
    /// Newton's method stopped without reaching the tolerance.
    #[error("equilibrium did not converge after {iterations} iterations (residual {residual:.3e})")]
    NoConvergence {
        /// Newton iterations taken, all continuation stages.
        iterations: usize,
        /// The smallest `max |Q_k|` reached.
        residual: f64,
    },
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
    /// The tensions `T` that `residual` and `jacobian` are for \[N\].
    pub tensions: Vec<f64>,
    /// The tension-free part of `Q` (core and gravity).
    pub residual_base: DVector<f64>,
    /// The tension-free part of `dQ/dq`.
    pub jacobian_base: DMatrix<f64>,
    /// `d2Q/(dq dT_j)`: `dQ/dq = jacobian_base + sum_j T_j jacobian_per_tension[j]`. Block lower
    /// triangular (row block `m` depends on subsegments `0..=m` only), which
    /// [`Evaluation::set_tensions`] relies on: it adds the lower block triangle only. Holds
    /// meaning only where `per_tension_known[j]` (see [`evaluate_pulling_into`]).
    pub jacobian_per_tension: Vec<DMatrix<f64>>,
    /// Whether `jacobian_per_tension[j]` was computed at this evaluation.
    pub per_tension_known: Vec<bool>,
    /// `Q(q, T)`, length `3 n`.
    pub residual: DVector<f64>,
    /// `dQ/dq`, `3n x 3n` (exact, including the friction angles).
    pub jacobian: DMatrix<f64>,
    /// `dQ/dT`, `3n x r`.
    pub d_residual_d_tension: DMatrix<f64>,
    /// Sensing cable displacements `delta` \[m\].
    pub sensing: DVector<f64>,
    /// `d delta_sensing / dq`, `eta x 3n`.
    pub d_sensing_dq: DMatrix<f64>,
    /// Actuating cable displacements \[m\].
    pub actuation: DVector<f64>,
    /// `d lambda / dq`, `r x 3n`: how the actuating cables' displacements move.
    pub d_actuation_dq: DMatrix<f64>,
    /// Every reading of a sample as the model gives it, in [`Robot::channels`] order and the
    /// readings' units (mm; N for a load cell): sensing displacements, encoder displacements
    /// with the cable stretch `lambda + c T`, load-cell tensions, the tracker's tip `R p + t`.
    pub readings: DVector<f64>,
    /// `d readings / dq`, `M x 3n` [reading units per unit of `q`].
    pub d_readings_dq: DMatrix<f64>,
    /// `d readings / dT` at fixed `q`, `M x r`: the encoders' stretch `c`, the load cells' 1
    /// (a constant of the robot).
    pub d_readings_dt: DMatrix<f64>,
    /// World frames of the disks.
    pub frames: Frames,
    /// The twist of each coordinate `k` in the world frame: moving `q_k` moves every point `P`
    /// beyond its subsegment's proximal disk by `omega[k] x P + v[k]` per unit of `q_k`.
    pub twist_omega: Vec<Vector3<f64>>,
    /// See [`Evaluation::twist_omega`].
    pub twist_v: Vec<Vector3<f64>>,
    /// Working storage reused by the next [`evaluate_into`].
    pub scratch: EvalScratch,
}

/// Turning angle `alpha = atan2(|a x b|, a . b)` between unit vectors (as [`turn_angle`]
/// computes it, bit for bit).
fn turn_angle_value(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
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
    // d alpha = (cs d|c| - s d cos) / (s^2 + cs^2) with d|c| = c . dc / s. For a change `da` of
    // `a`: c . (da x b) = da . (b x c) and d cos = da . b, so the gradient through `a` is
    // `da^T u_a` with one vector `u_a` for all three coordinates; likewise through `b`.
    let den = s * s + cs * cs;
    let k = cs / s;
    let u_a = (b.value.cross(&c) * k - b.value * s) / den;
    let u_b = (c.cross(&a.value) * k - a.value * s) / den;
    (alpha, a.grad.tr_mul(&u_a), b.grad.tr_mul(&u_b))
}

/// Working storage of one model evaluation (subsegment jets, cable pieces, twists, suffix
/// sums), kept with the [`Evaluation`] so that evaluating again at another `q` allocates
/// nothing. Its contents mean nothing between evaluations: a clone is empty.
#[derive(Debug, Default)]
pub struct EvalScratch {
    jets: Vec<SubsegmentJet>,
    /// `pieces[m][c]` is piece `m+1` of cable `c` (actuating first).
    pieces: Vec<Vec<PieceJet>>,
    holes: Vec<(Vector3<f64>, PieceNeeds)>,
    mass_beyond: Vec<f64>,
    moment_beyond: Vec<Vector3<f64>>,
    upstream: Vec<Vector3<f64>>,
    moved: Vec<Vector3<f64>>,
    /// `g x omega_k` per coordinate.
    g_omega: Vec<Vector3<f64>>,
    d_angle: Vec<f64>,
}

impl Clone for EvalScratch {
    fn clone(&self) -> Self {
        EvalScratch::default()
    }
}

impl Evaluation {
    /// Storage for the evaluations of `robot` (all zero: call [`evaluate_into`] before use).
    pub fn zeros(robot: &Robot) -> Evaluation {
        let n_q = robot.coordinate_count();
        let n_act = robot.actuating.len();
        let n_sens = robot.sensing.len();
        Evaluation {
            tensions: vec![0.0; n_act],
            residual_base: DVector::zeros(n_q),
            jacobian_base: DMatrix::zeros(n_q, n_q),
            jacobian_per_tension: vec![DMatrix::zeros(n_q, n_q); n_act],
            per_tension_known: vec![true; n_act],
            residual: DVector::zeros(n_q),
            jacobian: DMatrix::zeros(n_q, n_q),
            d_residual_d_tension: DMatrix::zeros(n_q, n_act),
            sensing: DVector::zeros(n_sens),
            d_sensing_dq: DMatrix::zeros(n_sens, n_q),
            actuation: DVector::zeros(n_act),
            d_actuation_dq: DMatrix::zeros(n_act, n_q),
            readings: DVector::zeros(robot.reading_count()),
            d_readings_dq: DMatrix::zeros(robot.reading_count(), n_q),
            d_readings_dt: readings_dt(robot),
            frames: Frames {
                p: vec![Vector3::zeros(); robot.n + 1],
                r: vec![Matrix3::identity(); robot.n + 1],
            },
            twist_omega: vec![Vector3::zeros(); n_q],
            twist_v: vec![Vector3::zeros(); n_q],
            scratch: EvalScratch::default(),
        }
    }

    /// Whether this storage has the shape of `robot`'s evaluations.
    pub fn fits(&self, robot: &Robot) -> bool {
        let n_q = robot.coordinate_count();
        self.residual.len() == n_q
            && self.jacobian.shape() == (n_q, n_q)
            && self.jacobian_per_tension.len() == robot.actuating.len()
            && self.per_tension_known.len() == robot.actuating.len()
            && self.d_residual_d_tension.shape() == (n_q, robot.actuating.len())
            && self.sensing.len() == robot.sensing.len()
            && self.readings.len() == robot.reading_count()
            && self.d_readings_dt.shape() == (robot.reading_count(), robot.actuating.len())
            && self.tensions.len() == robot.actuating.len()
            && self.frames.p.len() == robot.n + 1
            && self.twist_omega.len() == n_q
            && self.twist_v.len() == n_q
    }
}

/// Evaluates `Q`, `dQ/dq`, `dQ/dT` and the cable displacements at `q` (length `3 n`).
pub fn evaluate(robot: &Robot, q: &[f64], tensions: &[f64]) -> Evaluation {
    let mut eval = Evaluation::zeros(robot);
    evaluate_into(robot, q, tensions, &mut eval);
    eval
}

/// [`evaluate`] into existing storage (made by [`Evaluation::zeros`] or an earlier evaluation
/// of the same robot): after the first call it allocates nothing.
pub fn evaluate_into(robot: &Robot, q: &[f64], tensions: &[f64], eval: &mut Evaluation) {
    evaluate_with(robot, q, tensions, eval, true);
}

/// [`evaluate_into`] for the given tensions only: the per-tension Jacobians of the cables at
/// zero tension, and their turning angles' derivatives, are not computed (they weigh nothing
/// in `dQ/dq` there; `dQ/dT` is complete). [`Evaluation::set_tensions`] then cannot make
/// those cables pull. Every other quantity is the same, bit for bit.
pub fn evaluate_pulling_into(robot: &Robot, q: &[f64], tensions: &[f64], eval: &mut Evaluation) {
    evaluate_with(robot, q, tensions, eval, false);
}

/// `d readings / dT` at fixed `q` (`M x r`): an encoder's stretch, a load cell's 1.
fn readings_dt(robot: &Robot) -> DMatrix<f64> {
    let m = robot.reading_count();
    let mut d = DMatrix::zeros(m, robot.actuating.len());
    let first_encoder = robot.sensing.len();
    for (k, e) in robot.encoders.iter().enumerate() {
        d[(first_encoder + k, e.cable)] = e.stretch_mm_per_n;
    }
    let first_load_cell = first_encoder + robot.encoders.len();
    for (k, l) in robot.load_cells.iter().enumerate() {
        d[(first_load_cell + k, l.cable)] = 1.0;
    }
    d
}

/// The readings' model values and their `q` derivatives at `eval` (its displacements, frames
/// and twists computed), with the tension terms of `eval.tensions`: the tensions the
/// evaluation held before, which [`Evaluation::set_tensions`] then moves to the new ones.
fn fill_readings(robot: &Robot, eval: &mut Evaluation) {
    let n_q = eval.residual.len();
    let n_sens = robot.sensing.len();
    let Evaluation {
        readings,
        d_readings_dq,
        d_readings_dt,
        tensions,
        sensing,
        d_sensing_dq,
        actuation,
        d_actuation_dq,
        frames,
        twist_omega,
        twist_v,
        ..
    } = eval;
    for j in 0..n_sens {
        readings[j] = sensing[j] * 1e3;
    }
    for l in 0..n_q {
        for j in 0..n_sens {
            d_readings_dq[(j, l)] = d_sensing_dq[(j, l)] * 1e3;
        }
    }
    let mut row = n_sens;
    for e in &robot.encoders {
        readings[row] = actuation[e.cable] * 1e3;
        for l in 0..n_q {
            d_readings_dq[(row, l)] = d_actuation_dq[(e.cable, l)] * 1e3;
        }
        row += 1;
    }
    for _ in &robot.load_cells {
        readings[row] = 0.0;
        for l in 0..n_q {
            d_readings_dq[(row, l)] = 0.0;
        }
        row += 1;
    }
    if let Some(t) = &robot.tracker {
        let tip = frames.tip();
        let p = t.rotation * tip * 1e3 + t.translation_mm;
        for a in 0..3 {
            readings[row + a] = p[a];
        }
        for l in 0..n_q {
            let d = t.rotation * (twist_omega[l].cross(&tip) + twist_v[l]) * 1e3;
            for a in 0..3 {
                d_readings_dq[(row + a, l)] = d[a];
            }
        }
    }
    for (c, t) in tensions.iter().enumerate() {
        if *t != 0.0 {
            for (row, d) in d_readings_dt.column(c).iter().enumerate() {
                readings[row] += d * t;
            }
        }
    }
}

/// The evaluation, with every cable's per-tension Jacobian when `all_per_tension`, else the
/// pulling cables' only.
fn evaluate_with(
    robot: &Robot,
    q: &[f64],
    tensions: &[f64],
    eval: &mut Evaluation,
    all_per_tension: bool,
) {
    if !eval.fits(robot) {
        *eval = Evaluation::zeros(robot);
    }
    let n = robot.n;
    let n_q = 3 * n;
    let n_act = robot.actuating.len();
    let n_sens = robot.sensing.len();
    // The storage is moved out into locals for the computation and back at the end: the
    // optimizer keeps owned locals apart (through `&mut` fields the loops ran ~1.5x slower).
    let empty = || DMatrix::zeros(0, 0);
    let mut residual = std::mem::replace(&mut eval.residual_base, DVector::zeros(0));
    let mut jacobian = std::mem::replace(&mut eval.jacobian_base, empty());
    let mut jacobian_per_tension = std::mem::take(&mut eval.jacobian_per_tension);
    let mut per_tension_known = std::mem::take(&mut eval.per_tension_known);
    per_tension_known.clear();
    per_tension_known
        .extend((0..n_act).map(|j| all_per_tension || tensions.get(j).is_some_and(|t| *t != 0.0)));
    let mut d_residual_d_tension = std::mem::replace(&mut eval.d_residual_d_tension, empty());
    let mut sensing = std::mem::replace(&mut eval.sensing, DVector::zeros(0));
    let mut d_sensing_dq = std::mem::replace(&mut eval.d_sensing_dq, empty());
    let mut actuation = std::mem::replace(&mut eval.actuation, DVector::zeros(0));
    let mut d_actuation_dq = std::mem::replace(&mut eval.d_actuation_dq, empty());
    let mut p = std::mem::take(&mut eval.frames.p);
    let mut r = std::mem::take(&mut eval.frames.r);
    let mut omega = std::mem::take(&mut eval.twist_omega);
    let mut v = std::mem::take(&mut eval.twist_v);
    let EvalScratch {
        mut jets,
        mut pieces,
        mut holes,
        mut mass_beyond,
        mut moment_beyond,
        mut upstream,
        mut moved,
        g_omega: mut g_omega_all,
        mut d_angle,
    } = std::mem::take(&mut eval.scratch);

    // Local subsegment jets; pieces[m][c] is piece m+1 of cable c (actuating first).
    jets.clear();
    pieces.resize_with(n, Vec::new);
    for (m, ps) in pieces.iter_mut().enumerate() {
        holes.clear();
        let reach = |tau: usize, needs| if tau > m { needs } else { PieceNeeds::Nothing };
        holes.extend(
            robot
                .actuating
                .iter()
                .zip(&per_tension_known)
                .map(|(c, &known)| {
                    let needs = if known {
                        PieceNeeds::Full
                    } else {
                        PieceNeeds::Direction
                    };
                    (c.h, reach(c.tau, needs))
                }),
        );
        holes.extend(
            robot
                .sensing
                .iter()
                .map(|c| (c.h, reach(c.tau, PieceNeeds::Gradient))),
        );
        ps.clear();
        jets.push(SubsegmentJet::new(
            [q[3 * m], q[3 * m + 1], q[3 * m + 2]],
            robot.l0,
            &holes,
            ps,
        ));
    }

    // World chain and coordinate twists.
    p[0] = Vector3::zeros();
    r[0] = Matrix3::identity();
    for m in 0..n {
        p[m + 1] = p[m] + r[m] * jets[m].p;
        r[m + 1] = r[m] * jets[m].r;
    }
    omega.clear();
    omega.extend((0..n_q).map(|k| r[k / 3] * jets[k / 3].omega[k % 3]));
    v.clear();
    v.extend((0..n_q).map(|k| r[k / 3] * jets[k / 3].v[k % 3] - omega[k].cross(&p[k / 3])));

    // Suffix sums over disks m+1..n (subsegment index m, 0-based): mass and first moment.
    let g = robot.gravity;
    mass_beyond.clear();
    mass_beyond.resize(n + 1, 0.0);
    moment_beyond.clear();
    moment_beyond.resize(n + 1, Vector3::zeros());
    for m in (0..n).rev() {
        mass_beyond[m] = mass_beyond[m + 1] + robot.mass;
        moment_beyond[m] = moment_beyond[m + 1] + p[m + 1] * robot.mass;
    }

    // Zeroed as slices: nalgebra's `fill` walks the matrix by an element iterator, about ten
    // times slower than the memset of a slice (a third of a cold search's evaluations).
    residual.as_mut_slice().fill(0.0);
    jacobian.as_mut_slice().fill(0.0);
    let stiffness = [robot.k_bend, robot.k_bend, robot.k_twist];

    // Elastic core and gravity. The gravity Hessian g . d2(sum m_i p_i)/dq_k dq_l is, for
    // coordinate l upstream of k, omega_l . upstream[k]; downstream, (g x omega_k) . moved[l],
    // where moved[l] is how the first moment of the disks beyond l moves.
    upstream.clear();
    upstream.extend((0..n_q).map(|k| {
        let (mm, cm) = (mass_beyond[k / 3], moment_beyond[k / 3]);
        omega[k].cross(&cm.cross(&g)) + cm.cross(&g.cross(&omega[k])) + v[k].cross(&g) * mm
    }));
    moved.clear();
    moved.extend(
        (0..n_q).map(|l| omega[l].cross(&moment_beyond[l / 3]) + v[l] * mass_beyond[l / 3]),
    );
    g_omega_all.clear();
    // Within a subsegment the twists' derivatives are taken in its proximal frame: with
    // `dw = R dom`, `dv = R dv_l - dw x p`, the term `g . (dw x C + dv M)` is
    // `dom . (b x g_l) + M g_l . dv_l` for `g_l = R^T g`, `b = R^T (C - M p)` (two dot products
    // per entry instead of two rotations and two cross products).
    let mut local = (Vector3::zeros(), Vector3::zeros());
    for k in 0..n_q {
        let m = k / 3;
        let (mm, cm) = (mass_beyond[m], moment_beyond[m]);
        if k % 3 == 0 {
            let g_l = r[m].tr_mul(&g);
            let b_l = r[m].tr_mul(&(cm - p[m] * mm));
            local = (b_l.cross(&g_l), g_l * mm);
        }
        let (bg, gm) = local;
        residual[k] = -stiffness[k % 3] * q[k] + g.dot(&(omega[k].cross(&cm) + v[k] * mm));
        jacobian[(k, k)] -= stiffness[k % 3];
        let g_omega = g.cross(&omega[k]);
        let jet = &jets[m];
        for b in 0..3 {
            let l = 3 * m + b;
            jacobian[(k, l)] +=
                jet.domega[k % 3][b].dot(&bg) + jet.dv[k % 3][b].dot(&gm) + g_omega.dot(&moved[l]);
        }
        g_omega_all.push(g_omega);
    }
    // Off the diagonal blocks, column by column (the column-major storage in order): rows k
    // of later subsegments see column l upstream, rows of earlier ones see it downstream.
    for (l, col) in jacobian.as_mut_slice().chunks_exact_mut(n_q).enumerate() {
        let ml = l / 3;
        for (x, up) in col[3 * (ml + 1)..]
            .iter_mut()
            .zip(&upstream[3 * (ml + 1)..])
        {
            *x += omega[l].dot(up);
        }
        for (x, go) in col[..3 * ml].iter_mut().zip(&g_omega_all[..3 * ml]) {
            *x += go.dot(&moved[l]);
        }
    }

    // Actuating cables with capstan friction.
    d_residual_d_tension.as_mut_slice().fill(0.0);
    let straight_in = VecJet {
        value: Vector3::z(),
        grad: Matrix3::zeros(),
    };
    d_angle.clear();
    d_angle.resize(n_q, 0.0);
    d_actuation_dq.as_mut_slice().fill(0.0);
    for (j, cable) in robot.actuating.iter().enumerate() {
        let mu = robot.friction[j];
        if !per_tension_known[j] {
            // At zero tension: the piece tensions per unit tension alone, for dQ/dT.
            let mut angle_sum = 0.0;
            let mut path = 0.0;
            for m in 0..cable.tau {
                let piece = &pieces[m][j];
                path += piece.len;
                let incoming = if m == 0 {
                    &straight_in.value
                } else {
                    &pieces[m - 1][j].dir_distal.value
                };
                angle_sum += turn_angle_value(incoming, &piece.dir.value);
                let e = (-mu * angle_sum).exp();
                for a in 0..3 {
                    d_residual_d_tension[(3 * m + a, j)] = -e * piece.grad[a];
                    d_actuation_dq[(j, 3 * m + a)] = -piece.grad[a];
                }
            }
            actuation[j] = cable.tau as f64 * robot.l0 - path;
            continue;
        }
        let mut angle_sum = 0.0;
        d_angle.fill(0.0);
        let mut path = 0.0;
        let unit = &mut jacobian_per_tension[j];
        unit.as_mut_slice().fill(0.0);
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
            // Piece tension per unit applied tension: Q and dQ/dq are linear in T.
            let e = (-mu * angle_sum).exp();
            for a in 0..3 {
                let k = 3 * m + a;
                d_residual_d_tension[(k, j)] = -e * piece.grad[a];
                d_actuation_dq[(j, k)] = -piece.grad[a];
                for b in 0..3 {
                    unit[(k, 3 * m + b)] -= e * piece.hess[(a, b)];
                }
            }
            // The friction term on rows 3m..3m+3, column by column (the column-major
            // storage in order); each entry gets the same single product as before.
            let scale: [f64; 3] = std::array::from_fn(|a| mu * e * piece.grad[a]);
            if scale.iter().any(|s| *s != 0.0) {
                let cols = unit.as_mut_slice().chunks_exact_mut(n_q);
                for (col, da) in cols.zip(&d_angle[..3 * (m + 1)]) {
                    let rows: &mut [f64; 3] =
                        (&mut col[3 * m..3 * m + 3]).try_into().expect("three rows");
                    for (x, s) in rows.iter_mut().zip(&scale) {
                        *x += s * da;
                    }
                }
            }
        }
        actuation[j] = cable.tau as f64 * robot.l0 - path;
    }

    // Sensing cables.
    d_sensing_dq.as_mut_slice().fill(0.0);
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
    debug_assert_eq!(sensing.len(), n_sens);
    eval.residual_base = residual;
    eval.jacobian_base = jacobian;
    eval.jacobian_per_tension = jacobian_per_tension;
    eval.per_tension_known = per_tension_known;
    eval.d_residual_d_tension = d_residual_d_tension;
    eval.sensing = sensing;
    eval.d_sensing_dq = d_sensing_dq;
    eval.actuation = actuation;
    eval.d_actuation_dq = d_actuation_dq;
    eval.frames.p = p;
    eval.frames.r = r;
    eval.twist_omega = omega;
    eval.twist_v = v;
    eval.scratch = EvalScratch {
        jets,
        pieces,
        holes,
        mass_beyond,
        moment_beyond,
        upstream,
        moved,
        g_omega: g_omega_all,
        d_angle,
    };
    fill_readings(robot, eval);
    if !eval.set_tensions(tensions) {
        // Not one tension per cable: no model values at all rather than stale ones.
        eval.residual.fill(f64::NAN);
    }
}

impl Evaluation {
    /// Sensing cable displacements in mm, as the operator reads them.
    pub fn sensing_mm(&self) -> Vec<f64> {
        self.sensing.iter().map(|d| d * 1e3).collect()
    }

    /// Re-evaluates `Q` and `dQ/dq` at the same `q` under other tensions, exactly, in place and
    /// without recomputing the kinematics (both are affine in `T`). False, and nothing
    /// changed, when `tensions` is not one per cable or makes a cable pull whose per-tension
    /// Jacobian this evaluation does not hold (see [`evaluate_pulling_into`]).
    pub fn set_tensions(&mut self, tensions: &[f64]) -> bool {
        if tensions.len() != self.per_tension_known.len()
            || tensions
                .iter()
                .zip(&self.per_tension_known)
                .any(|(t, known)| *t != 0.0 && !known)
        {
            return false;
        }
        // The readings' tension terms (an encoder's stretch, a load cell) move by the change.
        for (c, (new, old)) in tensions.iter().zip(&self.tensions).enumerate() {
            let dt = new - old;
            if dt != 0.0 {
                for (row, d) in self.d_readings_dt.column(c).iter().enumerate() {
                    if *d != 0.0 {
                        self.readings[row] += d * dt;
                    }
                }
            }
        }
        self.tensions.clear();
        self.tensions.extend_from_slice(tensions);
        self.residual
            .as_mut_slice()
            .copy_from_slice(self.residual_base.as_slice());
        let t = nalgebra::DVectorView::from_slice(tensions, tensions.len());
        self.residual.gemv(1.0, &self.d_residual_d_tension, &t, 1.0);
        self.jacobian
            .as_mut_slice()
            .copy_from_slice(self.jacobian_base.as_slice());
        // A cable's part of dQ/dq is block lower triangular (row block m sees the coordinates of
        // subsegments 0..=m only: its own piece and the turning angles upstream), so column l
        // adds rows from its own block down only.
        let n_q = self.jacobian.nrows();
        for (t, unit) in tensions.iter().zip(&self.jacobian_per_tension) {
            if *t != 0.0 {
                let cols = self.jacobian.as_mut_slice().chunks_exact_mut(n_q);
                for (l, (col, ucol)) in cols.zip(unit.as_slice().chunks_exact(n_q)).enumerate() {
                    let top = 3 * (l / 3);
                    for (a, u) in col[top..].iter_mut().zip(&ucol[top..]) {
                        *a += u * *t;
                    }
                }
            }
        }
        true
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
    /// Newton iterations at most over all stages: bounds the time of a hopeless solve.
    pub max_total_iterations: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            residual_tol: 1e-12,
            max_iterations: 50,
            max_halvings: 30,
            max_continuation: 5,
            max_total_iterations: 200,
        }
    }
}

/// A solved equilibrium.
#[derive(Debug, Clone)]
pub struct Equilibrium {
    /// Tensions it was solved for \[N\].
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

fn check_tensions(robot: &Robot, tensions: &[f64], signed: bool) -> Result<(), SolveError> {
    if tensions.len() != robot.actuating.len() {
        return Err(SolveError::TensionCount {
            expected: robot.actuating.len(),
            got: tensions.len(),
        });
    }
    match tensions
        .iter()
        .enumerate()
        .find(|(_, t)| !t.is_finite() || (!signed && **t < 0.0))
    {
        Some((i, &value)) => Err(SolveError::BadTension {
            index: i + 1,
            value,
        }),
        None => Ok(()),
    }
}

/// Damped Newton at fixed tensions from `q`, whose evaluation (under any tensions) is `eval`.
/// Returns the solution or the residual reached.
fn newton(
    robot: &Robot,
    tensions: &[f64],
    mut q: DVector<f64>,
    mut eval: Evaluation,
    opts: &SolverOptions,
    iterations: &mut usize,
) -> Result<(DVector<f64>, Evaluation, f64), f64> {
    if !eval.set_tensions(tensions) {
        // The start's evaluation lacks a per-tension Jacobian these tensions need.
        evaluate_into(robot, q.as_slice(), tensions, &mut eval);
    }
    let mut res = max_abs(&eval.residual);
    let mut trial = q.clone();
    let mut spare: Option<Evaluation> = None;
    for _ in 0..opts.max_iterations {
        if res <= opts.residual_tol {
            return Ok((q, eval, res));
        }
        if res.is_nan() || *iterations >= opts.max_total_iterations {
            return Err(res);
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
            trial.as_mut_slice().copy_from_slice(q.as_slice());
            trial.axpy(lambda, &step, 1.0);
            // The trial's evaluation reuses the storage of the last rejected or replaced one.
            let trial_eval = spare.get_or_insert_with(|| Evaluation::zeros(robot));
            evaluate_into(robot, trial.as_slice(), tensions, trial_eval);
            let trial_res = max_abs(&trial_eval.residual);
            if trial_res < res {
                std::mem::swap(&mut q, &mut trial);
                std::mem::swap(&mut eval, trial_eval);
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
/// (a previous solution: a warm start, or the zero-tension equilibrium of
/// [`rest_equilibrium`]) or, without one, from the straight robot `q = 0`.
///
/// When the direct solve fails, the tension is raised from the start's in 2, 4, 8, ...
/// stages, each solved from the last. Never panics; bad input and failure are errors.
pub fn solve_equilibrium(
    robot: &Robot,
    tensions: &[f64],
    start: Option<&Equilibrium>,
    opts: &SolverOptions,
) -> Result<Equilibrium, SolveError> {
    check_tensions(robot, tensions, false)?;
    solve_checked(robot, tensions, start, opts)
}

/// [`solve_equilibrium`] that also accepts negative tensions (cables that push): the
/// least-squares fit passes through such points on its way to a non-negative answer.
pub fn solve_equilibrium_signed(
    robot: &Robot,
    tensions: &[f64],
    start: Option<&Equilibrium>,
    opts: &SolverOptions,
) -> Result<Equilibrium, SolveError> {
    check_tensions(robot, tensions, true)?;
    solve_checked(robot, tensions, start, opts)
}

fn solve_checked(
    robot: &Robot,
    tensions: &[f64],
    start: Option<&Equilibrium>,
    opts: &SolverOptions,
) -> Result<Equilibrium, SolveError> {
    let (q0, t0, eval0) = match start {
        Some(eq) => {
            if eq.q.len() != robot.coordinate_count()
                || eq.q.iter().any(|x| !x.is_finite())
                || eq.eval.residual.len() != robot.coordinate_count()
            {
                return Err(SolveError::BadStart);
            }
            check_tensions(robot, &eq.tensions, true).map_err(|_| SolveError::BadStart)?;
            (eq.q.clone(), eq.tensions.clone(), eq.eval.clone())
        }
        None => {
            let q = DVector::zeros(robot.coordinate_count());
            let t = vec![0.0; tensions.len()];
            let eval = evaluate(robot, q.as_slice(), &t);
            (q, t, eval)
        }
    };
    let mut iterations = 0;
    let mut best = f64::INFINITY;
    // Stage 0 is the direct solve; later stages raise the tension in 2, 4, 8, ... steps.
    let direct = newton(
        robot,
        tensions,
        q0.clone(),
        eval0.clone(),
        opts,
        &mut iterations,
    );
    let mut outcome = match direct {
        Ok(found) => Some(found),
        Err(res) => {
            best = best.min(if res.is_nan() { f64::INFINITY } else { res });
            None
        }
    };
    for stage in 1..=opts.max_continuation {
        if outcome.is_some() {
            break;
        }
        let steps = 1usize << stage;
        let (mut q, mut eval) = (q0.clone(), eval0.clone());
        for s in 1..=steps {
            let f = s as f64 / steps as f64;
            let t: Vec<f64> = t0
                .iter()
                .zip(tensions)
                .map(|(a, b)| a + (b - a) * f)
                .collect();
            match newton(robot, &t, q, eval, opts, &mut iterations) {
                Ok((qs, es, res)) => {
                    if s == steps {
                        outcome = Some((qs, es, res));
                        break;
                    }
                    (q, eval) = (qs, es);
                }
                Err(res) => {
                    best = best.min(if res.is_nan() { f64::INFINITY } else { res });
                    break;
                }
            }
        }
    }
    match outcome {
        Some((q, eval, residual)) => Ok(Equilibrium {
            tensions: tensions.to_vec(),
            q,
            eval,
            iterations,
            residual,
        }),
        None => Err(SolveError::NoConvergence {
            iterations,
            residual: best,
        }),
    }
}

/// The zero-tension equilibrium (the robot hanging under gravity), solved from `q = 0`.
pub fn rest_equilibrium(robot: &Robot, opts: &SolverOptions) -> Result<Equilibrium, SolveError> {
    solve_equilibrium(robot, &vec![0.0; robot.actuating.len()], None, opts)
}
