//! Kinematics of the disk chain (MODEL.md, "Kinematics" and "Cable pieces").
//!
//! Each subsegment's transform depends on its own `(beta, gamma, eps)` only, and so does the
//! length of every cable piece inside it. [`SubsegmentJet`] evaluates one subsegment with
//! second-order dual numbers, giving values, gradients and Hessians in closed form without
//! finite differences; [`Frames`] chains the subsegments into world frames.

use nalgebra::{Matrix3, RealField, U1, U3, Vector3, convert};
use num_dual::Dual2SVec64;

type D2 = Dual2SVec64<3>;

/// Taylor coefficients of `sin(t)/t` and `(1 - cos t)/t^2` in powers of `x = t^2`.
const SINC_SERIES: [f64; 10] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362880.0,
    -1.0 / 39916800.0,
    1.0 / 6227020800.0,
    -1.0 / 1307674368000.0,
    1.0 / 355687428096000.0,
    -1.0 / 121645100408832000.0,
];
const COSC_SERIES: [f64; 10] = [
    1.0 / 2.0,
    -1.0 / 24.0,
    1.0 / 720.0,
    -1.0 / 40320.0,
    1.0 / 3628800.0,
    -1.0 / 479001600.0,
    1.0 / 87178291200.0,
    -1.0 / 20922789888000.0,
    1.0 / 6402373705728000.0,
    -1.0 / 2432902008176640000.0,
];

fn horner<D: RealField + Copy>(coeffs: &[f64], x: D) -> D {
    coeffs
        .iter()
        .rev()
        .fold(D::zero(), |acc, &c| acc * x + convert::<f64, D>(c))
}

/// `(sin t / t, (1 - cos t) / t^2)` as functions of `x = t^2`, smooth through `x = 0`.
///
/// Below `x = 1` the series is used (its tail is under 1e-17, and it has no cancellation in
/// the derivatives); above, the closed forms.
pub fn sinc_terms<D: RealField + Copy>(x: D) -> (D, D) {
    if x < convert(1.0) {
        (horner(&SINC_SERIES, x), horner(&COSC_SERIES, x))
    } else {
        let t = x.sqrt();
        (t.sin() / t, (D::one() - t.cos()) / x)
    }
}

/// Position `p_lcl` and rotation `R_lcl = R_bend Rz(eps)` of disk `i` in the frame of disk `i-1`.
pub fn local_frame<D: RealField + Copy>(
    beta: D,
    gamma: D,
    eps: D,
    l0: f64,
) -> (Vector3<D>, Matrix3<D>) {
    let l: D = convert(l0);
    let x = (beta * beta + gamma * gamma) * l * l;
    let (s0, c1) = sinc_terms(x);
    let p = Vector3::new(beta * l * l * c1, gamma * l * l * c1, l * s0);
    let w = Vector3::new(-gamma * l, beta * l, D::zero());
    let wx = w.cross_matrix();
    let r_bend = Matrix3::identity() + wx * s0 + wx * wx * c1;
    let (se, ce) = eps.sin_cos();
    let z = D::zero();
    let rz = Matrix3::new(ce, -se, z, se, ce, z, z, z, D::one());
    (p, r_bend * rz)
}

/// A value with its gradient with respect to the subsegment's `(beta, gamma, eps)`.
#[derive(Debug, Clone, Copy)]
pub struct VecJet {
    pub value: Vector3<f64>,
    /// Column `a` is the derivative with respect to local coordinate `a`.
    pub grad: Matrix3<f64>,
}

/// One cable piece inside a subsegment, in the frame of the subsegment's proximal disk.
#[derive(Debug, Clone, Copy)]
pub struct PieceJet {
    /// Length `l` [m].
    pub len: f64,
    /// `dl/dq` over the local coordinates.
    pub grad: Vector3<f64>,
    /// `d2l/dq2` over the local coordinates.
    pub hess: Matrix3<f64>,
    /// Unit direction, proximal to distal, in the proximal disk's frame.
    pub dir: VecJet,
    /// The same direction in the distal disk's frame.
    pub dir_distal: VecJet,
}

/// One subsegment's transform with first and second derivatives, its coordinate twists, and
/// the cable pieces it holds.
#[derive(Debug, Clone)]
pub struct SubsegmentJet {
    pub p: Vector3<f64>,
    pub r: Matrix3<f64>,
    /// Twist of local coordinate `a` in the proximal frame: a point `x` of the distal part
    /// moves by `omega[a] x x + v[a]`.
    pub omega: [Vector3<f64>; 3],
    pub v: [Vector3<f64>; 3],
    /// `d omega[a] / dq_b`, `d v[a] / dq_b`, indexed `[a][b]`.
    pub domega: [[Vector3<f64>; 3]; 3],
    pub dv: [[Vector3<f64>; 3]; 3],
}

fn grad_of(x: &D2) -> Vector3<f64> {
    x.v1.unwrap_generic(U1, U3).transpose()
}

fn hess_of(x: &D2) -> Matrix3<f64> {
    x.v2.unwrap_generic(U3, U3)
}

fn vec_jet(v: &Vector3<D2>) -> VecJet {
    let mut grad = Matrix3::zeros();
    for i in 0..3 {
        grad.set_row(i, &grad_of(&v[i]).transpose());
    }
    VecJet {
        value: v.map(|x| x.re),
        grad,
    }
}

/// Axial vector of the skew-symmetric part of `s`.
fn vee(s: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (s[(2, 1)] - s[(1, 2)]),
        0.5 * (s[(0, 2)] - s[(2, 0)]),
        0.5 * (s[(1, 0)] - s[(0, 1)]),
    )
}

impl SubsegmentJet {
    /// Evaluates subsegment `(beta, gamma, eps)` and the pieces of the cables with hole
    /// vectors `holes`, appending them to `pieces` in the same order.
    pub fn new(q: [f64; 3], l0: f64, holes: &[Vector3<f64>], pieces: &mut Vec<PieceJet>) -> Self {
        let vars = [
            D2::from_re(q[0]).derivative(0),
            D2::from_re(q[1]).derivative(1),
            D2::from_re(q[2]).derivative(2),
        ];
        let (p, r) = local_frame(vars[0], vars[1], vars[2], l0);

        for h in holes {
            let hd = h.map(D2::from_re);
            let d = p + r * hd - hd;
            let len = d.norm();
            let dir = d / len;
            let dir_distal = r.transpose() * dir;
            pieces.push(PieceJet {
                len: len.re,
                grad: grad_of(&len),
                hess: hess_of(&len),
                dir: vec_jet(&dir),
                dir_distal: vec_jet(&dir_distal),
            });
        }

        let pv = p.map(|x| x.re);
        let rv = r.map(|x| x.re);
        let dp: [Vector3<f64>; 3] = std::array::from_fn(|a| p.map(|x| grad_of(&x)[a]));
        let dr: [Matrix3<f64>; 3] = std::array::from_fn(|a| r.map(|x| grad_of(&x)[a]));
        let ddp = |a: usize, b: usize| p.map(|x| hess_of(&x)[(a, b)]);
        let ddr = |a: usize, b: usize| r.map(|x| hess_of(&x)[(a, b)]);
        let omega: [Vector3<f64>; 3] = std::array::from_fn(|a| vee(&(dr[a] * rv.transpose())));
        let v: [Vector3<f64>; 3] = std::array::from_fn(|a| dp[a] - omega[a].cross(&pv));
        let domega: [[Vector3<f64>; 3]; 3] = std::array::from_fn(|a| {
            std::array::from_fn(|b| vee(&(ddr(a, b) * rv.transpose() + dr[a] * dr[b].transpose())))
        });
        let dv: [[Vector3<f64>; 3]; 3] = std::array::from_fn(|a| {
            std::array::from_fn(|b| ddp(a, b) - domega[a][b].cross(&pv) - omega[a].cross(&dp[b]))
        });
        SubsegmentJet {
            p: pv,
            r: rv,
            omega,
            v,
            domega,
            dv,
        }
    }
}

/// World frames of the disks: `frames[0]` is the base.
#[derive(Debug, Clone, PartialEq)]
pub struct Frames {
    pub p: Vec<Vector3<f64>>,
    pub r: Vec<Matrix3<f64>>,
}

impl Frames {
    /// Chains the local transforms of `q` (length `3 n`) from the base.
    pub fn new(q: &[f64], l0: f64) -> Frames {
        let n = q.len() / 3;
        let mut p = Vec::with_capacity(n + 1);
        let mut r = Vec::with_capacity(n + 1);
        p.push(Vector3::zeros());
        r.push(Matrix3::identity());
        for i in 0..n {
            let (pl, rl) = local_frame(q[3 * i], q[3 * i + 1], q[3 * i + 2], l0);
            let (pp, rp) = (p[i], r[i]);
            p.push(pp + rp * pl);
            r.push(rp * rl);
        }
        Frames { p, r }
    }

    /// Hole of a cable with hole vector `h` on disk `i`: `P = p_i + R_i h`.
    pub fn hole(&self, i: usize, h: &Vector3<f64>) -> Vector3<f64> {
        self.p[i] + self.r[i] * h
    }

    /// The tip: the origin of the last disk.
    pub fn tip(&self) -> Vector3<f64> {
        *self.p.last().expect("frames hold the base")
    }
}

/// Displacement `delta = tau L0 - sum_s l_s` of a cable through the straight pieces between
/// its holes, computed from world frames (used to cross-check the local computation).
pub fn displacement(frames: &Frames, h: &Vector3<f64>, tau: usize, l0: f64) -> f64 {
    let path: f64 = (1..=tau)
        .map(|s| (frames.hole(s, h) - frames.hole(s - 1, h)).norm())
        .sum();
    tau as f64 * l0 - path
}

/// Per-disk angles shown to the operator: bend `theta`, bending plane `phi`, twist `eps` [rad].
pub fn disk_angles(q: &[f64], l0: f64) -> Vec<[f64; 3]> {
    q.chunks_exact(3)
        .map(|c| {
            let (beta, gamma, eps) = (c[0], c[1], c[2]);
            [beta.hypot(gamma) * l0, gamma.atan2(beta), eps]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_closed_forms_agree_at_the_switch() {
        for x in [0.999_999, 1.000_001] {
            let (s, c) = sinc_terms(x);
            let t: f64 = f64::sqrt(x);
            assert!((s - t.sin() / t).abs() < 1e-15);
            assert!((c - (1.0 - t.cos()) / x).abs() < 1e-15);
        }
    }

    #[test]
    fn local_frame_is_a_rotation_and_arc() {
        let (p, r) = local_frame(3.0, -2.0, 0.4, 0.03);
        assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-14);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
        // A circular arc of length L0 and curvature k has chord 2 sin(kL/2)/k.
        let k = f64::hypot(3.0, -2.0);
        assert!((p.norm() - 2.0 * (k * 0.03 / 2.0).sin() / k).abs() < 1e-15);
        // The distal z axis is the arc's tangent: R_bend e_z is tilted by theta in plane phi.
        let z = r.column(2);
        assert!((z[2] - (k * 0.03).cos()).abs() < 1e-15);
        assert!((z[1].atan2(z[0]) - (-2.0f64).atan2(3.0)).abs() < 1e-12);
    }

    #[test]
    fn straight_robot_has_zero_displacement() {
        let frames = Frames::new(&[0.0; 24], 0.03);
        let h = Vector3::new(0.0085, 0.0, 0.0);
        assert_eq!(displacement(&frames, &h, 8, 0.03), 0.0);
        assert!((frames.tip() - Vector3::new(0.0, 0.0, 0.24)).norm() < 1e-15);
    }
}
