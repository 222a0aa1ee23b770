//! How far an estimate can be trusted (docs/model.md, "Measurement noise, uncertainty and the fit
//! test"): the covariance of the free tensions and of what follows from them (tip, per-disk
//! bend), the observability of the tensions, and the chi-square test of the fit.
//!
//! Everything comes from one linearization at the estimate: `dq/dT = -(dQ/dq)^-1 dQ/dT` (the LU
//! factorization of the equilibrium Jacobian the fit already has) and the singular value
//! decomposition of the small weighted sensitivity matrix `A = W^(1/2) S` (`N x |F|`):
//! `A = U diag(s) V^T`, so `C = (S^T W S)^-1 = V diag(1/s^2) V^T`, the condition number is
//! `s_max / s_min`, and `U U^T` projects onto what the free cables can produce (the tracking
//! test of [`super::slack`] uses it).

use super::dense::{DenseLu, JacobiSvd};
use crate::model::{Equilibrium, Evaluation, Robot};
use nalgebra::{DMatrix, DVector};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// The p-value below which a fit is poor: `P(chi2_dof > chi2) < 1e-3`.
pub const FIT_TEST_ALPHA: f64 = 1e-3;

/// `chi2 = r^T W r` of residuals `residual_mm` (measured minus model) with standard deviations
/// `sigma_mm`.
pub fn chi2(residual_mm: &[f64], sigma_mm: &[f64]) -> f64 {
    residual_mm
        .iter()
        .zip(sigma_mm)
        .map(|(r, s)| (r / s).powi(2))
        .sum()
}

/// `P(chi2_dof > chi2)`, the chi-square distribution's upper tail; None when `dof = 0` (no
/// test is possible) or `chi2` is not a number.
pub fn p_value(chi2: f64, dof: usize) -> Option<f64> {
    if dof == 0 || chi2.is_nan() {
        return None;
    }
    let dist = ChiSquared::new(dof as f64).ok()?;
    Some(dist.sf(chi2.max(0.0)))
}

/// Why a fit with no degree of freedom left is not tested.
pub const NO_TEST_REASON: &str = "no fit test was possible: 0 degrees of freedom (as many free \
     tensions as readings, so any reading fits)";

/// The outcome of the fit test, in words for the operator.
#[derive(Debug, Clone, PartialEq)]
pub enum FitTest {
    /// The readings agree with the model within their noise.
    Pass,
    /// `dof >= 1` and `p < 1e-3`: the reason says so in words.
    Fail(String),
    /// `dof = 0`: as many free tensions as readings, so every reading fits; the reason says so.
    NotPossible(String),
}

/// The fit test of `chi2` with `dof` degrees of freedom.
pub fn fit_test(chi2: f64, dof: usize) -> FitTest {
    match p_value(chi2, dof) {
        None if dof == 0 => FitTest::NotPossible(NO_TEST_REASON.to_string()),
        Some(p) if p >= FIT_TEST_ALPHA => FitTest::Pass,
        _ => FitTest::Fail(format!(
            "chi2 = {chi2:.1} for {dof} degree{} of freedom: the readings do not fit this \
             robot; check the profile, the zero and the cable order",
            if dof == 1 { "" } else { "s" }
        )),
    }
}

/// The linearization of a fit at its estimate, and the decomposition of its weighted
/// sensitivities. [`Analysis::update`] recomputes it in place (no allocation once its storage
/// has the robot's shape) from a factorization of the equilibrium Jacobian the caller already
/// has.
#[derive(Debug, Clone, Default)]
pub struct Analysis {
    /// The free cables (0-based): not slack, not pinned at zero.
    pub free: Vec<usize>,
    /// `dq/dT` for every actuating cable (`3n x r`) [1/(m N), rad/N].
    pub dq_dt: DMatrix<f64>,
    /// `d h / dT` of every reading for every actuating cable (`N x r`) [reading units per N].
    pub sensitivities: DMatrix<f64>,
    /// `W^(1/2) d h / dT` for every actuating cable (`N x r`) [1/N].
    pub weighted_s: DMatrix<f64>,
    /// `W^(1/2) r`, the residuals (measured minus model) in units of their sigma.
    pub weighted_r: DVector<f64>,
    /// The decomposition of `A = W^(1/2) S_F` (`N x |F|`).
    svd: JacobiSvd,
    /// How many singular values are non-zero (above `1e-12` of the largest).
    seen: usize,
    /// Singular values of `A`, largest first.
    pub singular_values: Vec<f64>,
    /// `C = (S^T W S)^-1` over the free cables, column-major `|F| x |F|` [N^2] (infinite where
    /// a direction is unseen).
    covariance: Vec<f64>,
    /// Scratch: one row of a propagated Jacobian, one projected column, LU solves.
    row: Vec<f64>,
    column: Vec<f64>,
    tmp: Vec<f64>,
    /// Scratch: the right-hand sides of one block solve, and its refinement's residuals.
    block: Vec<f64>,
    refine: Vec<f64>,
    /// The readings' standard deviations the sensitivities were weighed with [mm].
    sigma_mm: Vec<f64>,
    tip_jac: DMatrix<f64>,
}

/// One sample's readings as the fit weighs them: every value, in [`Robot::channels`] order
/// [mm; N for a load cell], and the standard deviation of each (`W = diag(1 / sigma^2)`).
///
/// [`Robot::channels`]: crate::model::Robot::channels
#[derive(Debug, Clone, Copy)]
pub struct Readings<'a> {
    /// The readings [mm; N for a load cell].
    pub values: &'a [f64],
    /// The standard deviation of each [mm; N for a load cell].
    pub sigma_mm: &'a [f64],
}

impl Analysis {
    /// The analysis at equilibrium `eq` with free cables `free` and `readings`. None when the
    /// equilibrium Jacobian is singular.
    pub fn new(eq: &Equilibrium, free: &[usize], readings: Readings) -> Option<Analysis> {
        let mut lu = DenseLu::default();
        if !lu.factor(&eq.eval.jacobian) {
            return None;
        }
        let mut a = Analysis::default();
        a.update(&eq.eval, &lu, free, readings).then_some(a)
    }

    /// Recomputes the analysis in place at the model evaluation `eval` (an equilibrium's),
    /// whose Jacobian `dQ/dq` is factored in `lu`. False when the factorization is unusable or
    /// the result not finite.
    pub fn update(
        &mut self,
        eval: &Evaluation,
        lu: &DenseLu,
        free: &[usize],
        readings: Readings,
    ) -> bool {
        self.update_solving(eval, lu, free, readings, &mut [])
    }

    /// [`Analysis::update`] that also solves `(dQ/dq) x = extra` in place (`extra` of length
    /// `3n`, or empty), in the same pass over the factors as `dq/dT`.
    pub fn update_solving(
        &mut self,
        eval: &Evaluation,
        lu: &DenseLu,
        free: &[usize],
        readings: Readings,
        extra: &mut [f64],
    ) -> bool {
        self.update_with(eval, lu, false, free, readings, extra)
    }

    /// [`Analysis::update`] at `eval` from this analysis' own `dq/dT` at a nearby point (the
    /// previous iterate's, one small step away) and the factorization `lu_near` of the
    /// Jacobian there, refined once against `eval`'s own: `dq/dT` to within about `1e-10` of
    /// its size, without a new factorization or a new solve. False when the points are too
    /// far apart for that (or the factorization unusable): the analysis must then be updated
    /// from a factorization of `eval`'s Jacobian.
    pub fn update_near(
        &mut self,
        eval: &Evaluation,
        lu_near: &DenseLu,
        free: &[usize],
        readings: Readings,
    ) -> bool {
        self.update_with(eval, lu_near, true, free, readings, &mut [])
    }

    #[allow(clippy::too_many_arguments)]
    fn update_with(
        &mut self,
        eval: &Evaluation,
        lu: &DenseLu,
        near: bool,
        free: &[usize],
        readings: Readings,
        extra: &mut [f64],
    ) -> bool {
        let (n_q, r) = eval.d_residual_d_tension.shape();
        let Readings {
            values: measured_mm,
            sigma_mm,
        } = readings;
        let n = measured_mm.len();
        if self.dq_dt.shape() != (n_q, r) {
            self.dq_dt = DMatrix::zeros(n_q, r);
        }
        if self.sensitivities.shape() != (n, r) {
            self.sensitivities = DMatrix::zeros(n, r);
            self.weighted_s = DMatrix::zeros(n, r);
        }
        if self.weighted_r.len() != n {
            self.weighted_r = DVector::zeros(n);
        }
        // The block [-dQ/dT | extra], solved at once.
        let with_extra = !extra.is_empty();
        if with_extra && extra.len() != n_q {
            return false;
        }
        let qt = eval.d_residual_d_tension.as_slice();
        self.block.clear();
        self.block.extend(qt.iter().map(|x| -x));
        self.block.extend_from_slice(extra);
        let k = r + usize::from(with_extra);
        if near {
            // From the previous iterate's dq/dT (solved with `lu`), a correction below 1e-5
            // of the solution leaves an error of about its square (the last step of a tracked
            // sample gives 1e-9 to 2e-6).
            if with_extra
                || !lu.refine_block(
                    &eval.jacobian,
                    &self.block,
                    self.dq_dt.as_mut_slice(),
                    r,
                    1e-5,
                    &mut self.tmp,
                    &mut self.refine,
                )
            {
                return false;
            }
        } else {
            if !lu.solve_block_in_place(&mut self.block, k, &mut self.tmp) {
                return false;
            }
            self.dq_dt
                .as_mut_slice()
                .copy_from_slice(&self.block[..n_q * r]);
            extra.copy_from_slice(&self.block[n_q * r..]);
        }
        // S = (dh/dq) (dq/dT) + dh/dT by hand: the matrix product's packing buffers allocate.
        for c in 0..r {
            for i in 0..n {
                self.sensitivities[(i, c)] = (0..n_q)
                    .map(|l| eval.d_readings_dq[(i, l)] * self.dq_dt[(l, c)])
                    .sum::<f64>()
                    + eval.d_readings_dt[(i, c)];
            }
        }
        for c in 0..r {
            for (i, s) in sigma_mm.iter().enumerate().take(n) {
                self.weighted_s[(i, c)] = self.sensitivities[(i, c)] / s;
            }
        }
        for (i, s) in sigma_mm.iter().enumerate().take(n) {
            self.weighted_r[i] = (measured_mm[i] - eval.readings[i]) / s;
        }
        self.sigma_mm.clear();
        self.sigma_mm.extend_from_slice(sigma_mm);
        self.free.clear();
        self.free.extend_from_slice(free);
        self.decompose()
    }

    /// The decomposition of `W^(1/2) S_F` over `self.free` and what follows from it (the
    /// covariance), from the weighted sensitivities already computed.
    fn decompose(&mut self) -> bool {
        let n = self.weighted_r.len();
        let k = self.free.len();
        let (ws, free) = (&self.weighted_s, &self.free);
        if !self.svd.decompose(n, k, |i, c| ws[(i, free[c])]) {
            return false;
        }
        let svd = &self.svd;
        self.singular_values.clear();
        self.singular_values
            .extend(svd.order.iter().map(|&c| svd.s[c]));
        let smax = self.singular_values.first().copied().unwrap_or(0.0);
        self.seen = self
            .singular_values
            .iter()
            .filter(|&&s| s > smax * 1e-12 && smax > 0.0)
            .count();
        self.covariance.clear();
        if self.seen == k {
            self.covariance.extend((0..k * k).map(|xy| {
                let (x, y) = (xy % k, xy / k);
                (0..k)
                    .map(|i| svd.v(x, i) * svd.v(y, i) / svd.s[i].powi(2))
                    .sum::<f64>()
            }));
        } else {
            self.covariance.resize(k * k, f64::INFINITY);
        }
        self.row.clear();
        self.row.resize(k, 0.0);
        self.column.clear();
        self.column.resize(n, 0.0);
        true
    }

    /// Widens the analysis to the free cables and `extra` (cables held at zero whose columns
    /// still count in the covariance): the tension, tip and bend sd then include them. The fit
    /// test (`dof`) and the tracking gains are no longer those of the fit: take them first.
    /// False (the analysis unusable) when the widened decomposition fails.
    pub fn widen(&mut self, extra: &[usize]) -> bool {
        for &c in extra {
            if !self.free.contains(&c) && c < self.weighted_s.ncols() {
                self.free.push(c);
            }
        }
        self.decompose()
    }

    /// Weighs new `readings` against the same evaluation: `W^(1/2) r` again, the
    /// linearization unchanged. False (nothing changed) when their sigma is not the one the
    /// sensitivities were weighed with: the whole analysis must then be updated.
    pub fn weigh_readings(&mut self, eval: &Evaluation, readings: Readings) -> bool {
        if self.sigma_mm != readings.sigma_mm || self.weighted_r.len() != readings.values.len() {
            return false;
        }
        for (i, w) in self.weighted_r.iter_mut().enumerate() {
            *w = (readings.values[i] - eval.readings[i]) / readings.sigma_mm[i];
        }
        true
    }

    /// The weighted least-squares tension step `dT_F = A^+ b` of residuals `b` (in units of
    /// sigma), over the singular values above `1e-12` of the largest, into `dt`.
    pub fn solve_tension_step(&self, b: &[f64], dt: &mut [f64]) {
        self.svd.solve(b, 1e-12, dt);
    }

    /// `C = (S^T W S)^-1` over the free cables [N^2].
    pub fn covariance(&self) -> DMatrix<f64> {
        let k = self.free.len();
        DMatrix::from_column_slice(k, k, &self.covariance)
    }

    /// `chi2 = r^T W r`.
    pub fn chi2(&self) -> f64 {
        self.weighted_r.norm_squared()
    }

    /// `dof = N - |F|`.
    pub fn dof(&self) -> usize {
        self.weighted_r.len().saturating_sub(self.free.len())
    }

    /// Condition number of `W^(1/2) S_F` (largest over smallest singular value; infinite when
    /// a combination of tensions is not seen at all, 1 with no free cable).
    pub fn condition(&self) -> f64 {
        match (self.singular_values.first(), self.singular_values.last()) {
            (Some(&max), Some(&min)) if min > 0.0 => max / min,
            (Some(_), Some(_)) => f64::INFINITY,
            _ => 1.0,
        }
    }

    /// Smallest singular value of `W^(1/2) S_F` [1/N]: how many sigma of the readings the
    /// worst-seen combination of one newton of tension moves (0 with no free cable).
    pub fn min_singular_value(&self) -> f64 {
        self.singular_values.last().copied().unwrap_or(0.0)
    }

    /// The 1-sigma of every actuating tension \[N\]: None for cables not free.
    pub fn tensions_sd(&self, r: usize) -> Vec<Option<f64>> {
        let mut out = Vec::with_capacity(r);
        self.tensions_sd_into(r, &mut out);
        out
    }

    /// [`Analysis::tensions_sd`] into `out` (replacing its contents).
    pub fn tensions_sd_into(&self, r: usize, out: &mut Vec<Option<f64>>) {
        let k = self.free.len();
        out.clear();
        out.extend((0..r).map(|j| {
            self.free
                .iter()
                .position(|&f| f == j)
                .map(|c| self.covariance[c * k + c].sqrt())
        }));
    }

    /// The pulling free cable (tension above 0 in `tensions`) that earns its place least, with
    /// its `z^2 = T^2 / C_ii` (docs/model.md, "Which cables pull"): None when no free cable pulls.
    /// A cable whose tension is not seen at all has `z^2 = 0`.
    pub fn weakest_pulling(&self, tensions: &[f64]) -> Option<(usize, f64)> {
        let k = self.free.len();
        self.free
            .iter()
            .enumerate()
            .filter(|&(_, &j)| tensions.get(j).is_some_and(|t| *t > 0.0))
            .map(|(c, &j)| (j, tensions[j].powi(2) / self.covariance[c * k + c]))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The 1-sigma of one quantity whose row of `d x / dq` has entries `dx_dq(l)`, nonzero
    /// only for `l` in `coords`: `sqrt(j C j^T)` with `j = dx_dq (dq/dT_F)`.
    fn propagate_row(
        &mut self,
        coords: std::ops::Range<usize>,
        dx_dq: impl Fn(usize) -> f64,
    ) -> f64 {
        let k = self.free.len();
        for c in 0..k {
            let col = self.free[c];
            self.row[c] = coords
                .clone()
                .map(|l| dx_dq(l) * self.dq_dt[(l, col)])
                .sum();
        }
        let mut q = 0.0;
        for y in 0..k {
            let jc: f64 = (0..k)
                .map(|x| self.row[x] * self.covariance[y * k + x])
                .sum();
            q += jc * self.row[y];
        }
        q.max(0.0).sqrt()
    }

    /// The 1-sigma of quantities with Jacobian `dx_dq` (`m x 3n`) with respect to `q`:
    /// `sqrt(diag(J C J^T))` with `J = dx_dq (dq/dT_F)`.
    pub fn propagate(&mut self, dx_dq: &DMatrix<f64>) -> Vec<f64> {
        (0..dx_dq.nrows())
            .map(|i| self.propagate_row(0..dx_dq.ncols(), |l| dx_dq[(i, l)]))
            .collect()
    }

    /// The 1-sigma of the tip position x, y, z \[mm\].
    pub fn tip_sd_mm(&mut self, robot: &Robot, eq: &Equilibrium) -> [f64; 3] {
        let mut jac = std::mem::take(&mut self.tip_jac);
        tip_jacobian_into(robot, eq, &mut jac);
        let dof = jac.ncols();
        let sd = std::array::from_fn(|i| self.propagate_row(0..dof, |l| jac[(i, l)] * 1e3));
        self.tip_jac = jac;
        sd
    }

    /// The 1-sigma of each disk's bend angle `theta_i = L0 sqrt(beta_i^2 + gamma_i^2)` \[deg\].
    /// At a disk exactly straight (where `theta` has no derivative) the sd of `L0 |(beta,
    /// gamma)|` is taken along both curvatures together.
    pub fn bend_sd_deg(&mut self, robot: &Robot, eq: &Equilibrium) -> Vec<f64> {
        let mut out = Vec::with_capacity(robot.n);
        self.bend_sd_deg_into(robot, eq, &mut out);
        out
    }

    /// [`Analysis::bend_sd_deg`] into `out` (replacing its contents).
    pub fn bend_sd_deg_into(&mut self, robot: &Robot, eq: &Equilibrium, out: &mut Vec<f64>) {
        out.clear();
        let l0 = robot.l0;
        for i in 0..robot.n {
            let (b, g) = (eq.q[3 * i], eq.q[3 * i + 1]);
            let k = b.hypot(g);
            let (bi, gi) = (3 * i, 3 * i + 1);
            let sd = if k > 0.0 {
                let d = |l: usize| {
                    if l == bi { l0 * b / k } else { l0 * g / k }
                };
                self.propagate_row(bi..gi + 1, d)
            } else {
                let sb = self.propagate_row(bi..bi + 1, |_| l0);
                let sg = self.propagate_row(gi..gi + 1, |_| l0);
                sb.hypot(sg)
            };
            out.push(sd.to_degrees());
        }
    }

    /// The projected gain of raising each zero-tension cable `c` (docs/model.md, "Tracking a
    /// stream"): with `a_c = W^(1/2) s_c` and its part `a~_c = (I - U U^T) a_c` that the free
    /// cables cannot produce, `g_c = (a~_c . W^(1/2) r)^2 / (a~_c . a~_c)` when
    /// `a~_c . W^(1/2) r > 0`. Columns the free cables produce almost entirely
    /// (`a~.a~ < 1e-9 a.a`) carry no new information and give no gain. Returns the largest
    /// gain (0 when no cable would pull).
    pub fn max_gain(&mut self, zero_cables: impl IntoIterator<Item = usize>) -> f64 {
        let n = self.weighted_r.len();
        let mut best: f64 = 0.0;
        for c in zero_cables {
            let a = self.weighted_s.column(c);
            let aa = a.norm_squared();
            self.column.clear();
            self.column.extend(a.iter());
            for &u in &self.svd.order[..self.seen] {
                let ua: f64 = (0..n).map(|i| self.svd.u(i, u) * a[i]).sum();
                for i in 0..n {
                    self.column[i] -= self.svd.u(i, u) * ua;
                }
            }
            let tt: f64 = self.column.iter().map(|x| x * x).sum();
            let tr: f64 = self
                .column
                .iter()
                .zip(self.weighted_r.iter())
                .map(|(x, r)| x * r)
                .sum();
            let gain = if tt < 1e-9 * aa || tr <= 0.0 {
                0.0
            } else {
                tr * tr / tt
            };
            best = best.max(gain);
        }
        best
    }
}

/// `d tip / dq` at equilibrium `eq` (`3 x 3n`) [m per unit of `q`], exact: moving coordinate
/// `k` moves the tip, like every point beyond its subsegment, by `omega_k x tip + v_k` (the
/// coordinate's world twist, from the evaluation).
pub fn tip_jacobian(robot: &Robot, eq: &Equilibrium) -> DMatrix<f64> {
    let mut jac = DMatrix::zeros(3, 3 * robot.n);
    tip_jacobian_into(robot, eq, &mut jac);
    jac
}

/// [`tip_jacobian`] into `jac` (reshaped to `3 x 3n` only when it has another shape).
pub fn tip_jacobian_into(robot: &Robot, eq: &Equilibrium, jac: &mut DMatrix<f64>) {
    let dof = 3 * robot.n;
    if jac.shape() != (3, dof) {
        *jac = DMatrix::zeros(3, dof);
    }
    let tip = eq.eval.frames.tip();
    let twists = eq.eval.twist_omega.iter().zip(&eq.eval.twist_v);
    for (col, (omega, v)) in jac.as_mut_slice().chunks_exact_mut(3).zip(twists) {
        let d = omega.cross(&tip) + v;
        col.copy_from_slice(d.as_slice());
    }
}
