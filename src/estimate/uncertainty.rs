//! How far an estimate can be trusted (MODEL.md, "Measurement noise, uncertainty and the fit
//! test"): the covariance of the free tensions and of what follows from them (tip, per-disk
//! bend), the observability of the tensions, and the chi-square test of the fit.
//!
//! Everything comes from one linearization at the estimate: `dq/dT = -(dQ/dq)^-1 dQ/dT` (one LU
//! factorization of the equilibrium Jacobian the fit already evaluated) and the singular value
//! decomposition of the small weighted sensitivity matrix `A = W^(1/2) S` (`N x |F|`):
//! `A = U diag(s) V^T`, so `C = (S^T W S)^-1 = V diag(1/s^2) V^T`, the condition number is
//! `s_max / s_min`, and `U U^T` projects onto what the free cables can produce (the tracking
//! test of [`super::slack`] uses it).

use crate::model::kinematics::bend_frame;
use crate::model::{Equilibrium, Robot};
use nalgebra::{DMatrix, DVector, Matrix3, U1, U2, Vector3};
use num_dual::Dual2SVec64;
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
        None if dof == 0 => FitTest::NotPossible(
            "no fit test was possible: 0 degrees of freedom (as many free tensions as \
             readings, so any reading fits)"
                .to_string(),
        ),
        Some(p) if p >= FIT_TEST_ALPHA => FitTest::Pass,
        _ => FitTest::Fail(format!(
            "chi2 = {chi2:.1} for {dof} degree{} of freedom: the readings do not fit this \
             robot; check the profile, the zero and the cable order",
            if dof == 1 { "" } else { "s" }
        )),
    }
}

/// The linearization of a fit at its estimate, and the decomposition of its weighted
/// sensitivities.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The free cables (0-based): not slack, not pinned at zero.
    pub free: Vec<usize>,
    /// `dq/dT` for every actuating cable (`3n x r`) [1/(m N), rad/N].
    pub dq_dt: DMatrix<f64>,
    /// `d delta / dT` for every actuating cable (`N x r`) [m/N].
    pub sensitivities: DMatrix<f64>,
    /// `W^(1/2) d delta / dT` for every actuating cable (`N x r`) [1/N].
    pub weighted_s: DMatrix<f64>,
    /// `W^(1/2) r`, the residuals (measured minus model) in units of their sigma.
    pub weighted_r: DVector<f64>,
    /// Left singular vectors of `A = W^(1/2) S_F` with non-zero singular value (`N x k`).
    u: DMatrix<f64>,
    /// Singular values of `A`, largest first.
    pub singular_values: Vec<f64>,
    /// `C = (S^T W S)^-1` over the free cables [N^2] (infinite where a direction is unseen).
    pub covariance: DMatrix<f64>,
}

impl Analysis {
    /// The analysis at equilibrium `eq` with free cables `free`, readings `measured_mm` and
    /// their standard deviations `sigma_mm`. None when the equilibrium Jacobian is singular.
    pub fn new(
        eq: &Equilibrium,
        free: &[usize],
        measured_mm: &[f64],
        sigma_mm: &[f64],
    ) -> Option<Analysis> {
        let lu = eq.eval.jacobian.clone().lu();
        let dq_dt = lu.solve(&(-&eq.eval.d_residual_d_tension))?;
        let s = &eq.eval.d_sensing_dq * &dq_dt;
        let n = measured_mm.len();
        let weighted_s = DMatrix::from_fn(n, s.ncols(), |i, c| s[(i, c)] * 1e3 / sigma_mm[i]);
        let weighted_r = DVector::from_fn(n, |i, _| {
            (measured_mm[i] - eq.eval.sensing[i] * 1e3) / sigma_mm[i]
        });
        let k = free.len();
        let a = DMatrix::from_fn(n, k, |i, c| weighted_s[(i, free[c])]);
        let (u, singular_values, covariance) = if k == 0 {
            (DMatrix::zeros(n, 0), Vec::new(), DMatrix::zeros(0, 0))
        } else {
            let svd = a.svd(true, true);
            let (u_full, vt) = (svd.u?, svd.v_t?);
            let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
            order.sort_by(|&x, &y| svd.singular_values[y].total_cmp(&svd.singular_values[x]));
            let sv: Vec<f64> = order.iter().map(|&i| svd.singular_values[i]).collect();
            let smax = sv.first().copied().unwrap_or(0.0);
            let seen: Vec<usize> = order
                .iter()
                .copied()
                .filter(|&i| svd.singular_values[i] > smax * 1e-12 && smax > 0.0)
                .collect();
            let u = DMatrix::from_fn(n, seen.len(), |i, c| u_full[(i, seen[c])]);
            let covariance = if seen.len() == k {
                DMatrix::from_fn(k, k, |x, y| {
                    (0..k)
                        .map(|i| vt[(i, x)] * vt[(i, y)] / svd.singular_values[i].powi(2))
                        .sum()
                })
            } else {
                DMatrix::from_element(k, k, f64::INFINITY)
            };
            (u, sv, covariance)
        };
        Some(Analysis {
            free: free.to_vec(),
            dq_dt,
            sensitivities: s,
            weighted_s,
            weighted_r,
            u,
            singular_values,
            covariance,
        })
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

    /// The 1-sigma of every actuating tension [N]: None for cables not free.
    pub fn tensions_sd(&self, r: usize) -> Vec<Option<f64>> {
        (0..r)
            .map(|j| {
                self.free
                    .iter()
                    .position(|&f| f == j)
                    .map(|k| self.covariance[(k, k)].sqrt())
            })
            .collect()
    }

    /// The 1-sigma of quantities with Jacobian `dx_dq` (`m x 3n`) with respect to `q`:
    /// `sqrt(diag(J C J^T))` with `J = dx_dq (dq/dT_F)`.
    pub fn propagate(&self, dx_dq: &DMatrix<f64>) -> Vec<f64> {
        let k = self.free.len();
        let dq_dtf = DMatrix::from_fn(self.dq_dt.nrows(), k, |i, c| self.dq_dt[(i, self.free[c])]);
        let j = dx_dq * dq_dtf;
        let jc = &j * &self.covariance;
        (0..j.nrows())
            .map(|row| {
                (0..k)
                    .map(|c| jc[(row, c)] * j[(row, c)])
                    .sum::<f64>()
                    .max(0.0)
                    .sqrt()
            })
            .collect()
    }

    /// The 1-sigma of the tip position x, y, z [mm].
    pub fn tip_sd_mm(&self, robot: &Robot, eq: &Equilibrium) -> [f64; 3] {
        let sd = self.propagate(&(tip_jacobian(robot, eq) * 1e3));
        [sd[0], sd[1], sd[2]]
    }

    /// The 1-sigma of each disk's bend angle `theta_i = L0 sqrt(beta_i^2 + gamma_i^2)` [deg].
    /// At a disk exactly straight (where `theta` has no derivative) the sd of `L0 |(beta,
    /// gamma)|` is taken along both curvatures together.
    pub fn bend_sd_deg(&self, robot: &Robot, eq: &Equilibrium) -> Vec<f64> {
        let n = robot.n;
        let mut jac = DMatrix::zeros(n, 3 * n);
        let mut straight = Vec::new();
        for i in 0..n {
            let (b, g) = (eq.q[3 * i], eq.q[3 * i + 1]);
            let k = b.hypot(g);
            if k > 0.0 {
                jac[(i, 3 * i)] = robot.l0 * b / k;
                jac[(i, 3 * i + 1)] = robot.l0 * g / k;
            } else {
                straight.push(i);
            }
        }
        let mut sd = self.propagate(&jac);
        for i in straight {
            let mut two = DMatrix::zeros(2, 3 * n);
            two[(0, 3 * i)] = robot.l0;
            two[(1, 3 * i + 1)] = robot.l0;
            let s = self.propagate(&two);
            sd[i] = s[0].hypot(s[1]);
        }
        sd.iter().map(|s| s.to_degrees()).collect()
    }

    /// The projected gain of raising each zero-tension cable `c` (MODEL.md, "Tracking a
    /// stream"): with `a_c = W^(1/2) s_c` and its part `a~_c = (I - U U^T) a_c` that the free
    /// cables cannot produce, `g_c = (a~_c . W^(1/2) r)^2 / (a~_c . a~_c)` when
    /// `a~_c . W^(1/2) r > 0`. Columns the free cables produce almost entirely
    /// (`a~.a~ < 1e-9 a.a`) carry no new information and give no gain. Returns the largest
    /// gain (0 when no cable would pull).
    pub fn max_gain(&self, zero_cables: &[usize]) -> f64 {
        zero_cables
            .iter()
            .map(|&c| {
                let a = self.weighted_s.column(c).into_owned();
                let aa = a.norm_squared();
                let proj = &self.u * (self.u.transpose() * &a);
                let at = a - proj;
                let tt = at.norm_squared();
                let tr = at.dot(&self.weighted_r);
                if tt < 1e-9 * aa || tr <= 0.0 {
                    0.0
                } else {
                    tr * tr / tt
                }
            })
            .fold(0.0, f64::max)
    }
}

/// `d tip / dq` at equilibrium `eq` (`3 x 3n`) [m per unit of `q`], exact: moving coordinate
/// `a` of subsegment `m` moves the tip by `R_{m-1} (dp_lcl/dq_a + dR_lcl/dq_a y_m)`, where
/// `y_m = R_m^T (tip - p_m)` is the tip in disk `m`'s frame.
pub fn tip_jacobian(robot: &Robot, eq: &Equilibrium) -> DMatrix<f64> {
    type D2 = Dual2SVec64<2>;
    let frames = &eq.eval.frames;
    let n = robot.n;
    let tip = frames.tip();
    let mut jac = DMatrix::zeros(3, 3 * n);
    for m in 1..=n {
        let (beta, gamma, eps) = (eq.q[3 * m - 3], eq.q[3 * m - 2], eq.q[3 * m - 1]);
        let (p, rb) = bend_frame(
            D2::from_re(beta).derivative(0),
            D2::from_re(gamma).derivative(1),
            robot.l0,
        );
        let d = |x: &D2, a: usize| x.v1.unwrap_generic(U1, U2)[a];
        let rbv: Matrix3<f64> = rb.map(|x| x.re);
        let (s, c) = eps.sin_cos();
        let rz = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
        let drz = Matrix3::new(-s, -c, 0.0, c, -s, 0.0, 0.0, 0.0, 0.0);
        let y = frames.r[m].transpose() * (tip - frames.p[m]);
        let r_prev = frames.r[m - 1];
        for a in 0..3 {
            let (dp, dr): (Vector3<f64>, Matrix3<f64>) = if a < 2 {
                (p.map(|x| d(&x, a)), rb.map(|x| d(&x, a)) * rz)
            } else {
                (Vector3::zeros(), rbv * drz)
            };
            let col = r_prev * (dp + dr * y);
            for i in 0..3 {
                jac[(i, 3 * (m - 1) + a)] = col[i];
            }
        }
    }
    jac
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::kinematics::Frames;
    use crate::model::{Profile, SolverOptions, solve_equilibrium};

    #[test]
    fn p_values_are_the_chi_square_tail() {
        // Quantiles of chi-square: 0.999 with 1 dof is 10.828, 0.5 with 2 dof is 2 ln 2.
        assert!((p_value(10.828, 1).unwrap() - 1e-3).abs() < 1e-6);
        assert!((p_value(2.0 * 2f64.ln(), 2).unwrap() - 0.5).abs() < 1e-12);
        assert_eq!(p_value(3.0, 0), None);
        assert_eq!(fit_test(10.0, 1), FitTest::Pass);
        let FitTest::Fail(reason) = fit_test(41.23, 2) else {
            panic!("chi2 41.2 on 2 dof must fail");
        };
        assert_eq!(
            reason,
            "chi2 = 41.2 for 2 degrees of freedom: the readings do not fit this robot; check \
             the profile, the zero and the cable order"
        );
        assert!(matches!(fit_test(1e6, 0), FitTest::NotPossible(r) if r.contains("no fit test")));
    }

    #[test]
    fn tip_jacobian_matches_central_differences() {
        let robot = Robot::from_profile(&Profile::builtin("two-6").unwrap());
        let eq = solve_equilibrium(
            &robot,
            &[2.0, 0.5, 0.0, 0.0, 1.0, 3.0],
            None,
            &SolverOptions::default(),
        )
        .unwrap();
        let jac = tip_jacobian(&robot, &eq);
        let h = 1e-6;
        for k in 0..robot.dof() {
            let mut plus = eq.q.as_slice().to_vec();
            let mut minus = plus.clone();
            plus[k] += h;
            minus[k] -= h;
            let fd = (Frames::new(&plus, robot.l0).tip() - Frames::new(&minus, robot.l0).tip())
                / (2.0 * h);
            for i in 0..3 {
                assert!(
                    (fd[i] - jac[(i, k)]).abs() < 1e-8,
                    "coordinate {k}, axis {i}: {} vs {}",
                    jac[(i, k)],
                    fd[i]
                );
            }
        }
    }
}
