//! Kinematics of the disk chain (docs/model.md, "Kinematics" and "Cable pieces").
//!
//! Each subsegment's transform depends on its own `(beta, gamma, eps)` only, and so does the
//! length of every cable piece inside it. [`SubsegmentJet`] evaluates one subsegment with
//! second-order derivatives carried alongside the values, giving values, gradients and Hessians in closed form without
//! finite differences; [`Frames`] chains the subsegments into world frames.

use nalgebra::{Const, Matrix3, RealField, U1, U2, Vector3};
use num_dual::{Derivative, Dual2SVec64};
use std::ops::{Add, Mul};

/// Second-order dual number over the two curvatures `(beta, gamma)`.
type D2 = Dual2SVec64<2>;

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

/// The scalars the kinematics run on: `f64`, and dual numbers for exact derivatives.
pub trait Scalar: RealField + Copy + Mul<f64, Output = Self> + Add<f64, Output = Self> {
    /// `(sin t / t, (1 - cos t) / t^2)` of `x = t^2`; see [`sinc_terms`].
    fn sinc_terms(self) -> (Self, Self) {
        sinc_terms_generic(self)
    }
}
impl Scalar for f64 {}
impl<const N: usize> Scalar for Dual2SVec64<N> {
    /// Below `x = 1` the series and its first two derivatives are summed in `f64` and
    /// applied by the chain rule: much cheaper than the series on dual numbers.
    fn sinc_terms(self) -> (Self, Self) {
        if self.re >= 1.0 {
            return sinc_terms_generic(self);
        }
        let g = self.v1.unwrap_generic(U1, Const::<N>);
        let h = self.v2.unwrap_generic(Const::<N>, Const::<N>);
        let gg = g.transpose() * g;
        let lift = |coeffs: &[f64]| {
            let (f0, f1, f2) = series_with_derivatives(coeffs, self.re);
            Dual2SVec64::<N>::new(
                f0,
                Derivative::some(g * f1),
                Derivative::some(h * f1 + gg * f2),
            )
        };
        (lift(&SINC_SERIES), lift(&COSC_SERIES))
    }
}

/// `f(x) = sum c_k x^k` with `f'` and `f''`, by Horner's rule.
fn series_with_derivatives(coeffs: &[f64], x: f64) -> (f64, f64, f64) {
    let (mut f0, mut f1, mut f2) = (0.0, 0.0, 0.0);
    for &c in coeffs.iter().rev() {
        f2 = f2 * x + 2.0 * f1;
        f1 = f1 * x + f0;
        f0 = f0 * x + c;
    }
    (f0, f1, f2)
}

fn horner<D: Scalar>(coeffs: &[f64], x: D) -> D {
    coeffs.iter().rev().fold(D::zero(), |acc, &c| acc * x + c)
}

/// `(sin t / t, (1 - cos t) / t^2)` as functions of `x = t^2`, smooth through `x = 0`.
///
/// Below `x = 1` the series is used (its tail is under 1e-17, and it has no cancellation in
/// the derivatives); above, the closed forms.
pub fn sinc_terms<D: Scalar>(x: D) -> (D, D) {
    x.sinc_terms()
}

fn sinc_terms_generic<D: Scalar>(x: D) -> (D, D) {
    if x < D::one() {
        (horner(&SINC_SERIES, x), horner(&COSC_SERIES, x))
    } else {
        let t = x.sqrt();
        (t.sin() / t, (D::one() - t.cos()) / x)
    }
}

/// Position `p_lcl` and bending rotation `R_bend` of disk `i` in the frame of disk `i-1`.
///
/// Written out entry by entry (`R_bend = I + s0 [w]x + c1 [w]x^2` with `w = L0 (-gamma, beta, 0)`)
/// so that it stays cheap when evaluated on dual numbers.
pub fn bend_frame<D: Scalar>(beta: D, gamma: D, l0: f64) -> (Vector3<D>, Matrix3<D>) {
    let wx = gamma * (-l0);
    let wy = beta * l0;
    let x = wx * wx + wy * wy;
    let (s0, c1) = x.sinc_terms();
    let p = Vector3::new(wy * c1 * l0, -(wx * c1 * l0), s0 * l0);
    let one = D::one();
    let cxy = c1 * wx * wy;
    #[rustfmt::skip]
    let r = Matrix3::new(
        one - c1 * wy * wy, cxy,                s0 * wy,
        cxy,                one - c1 * wx * wx, -(s0 * wx),
        -(s0 * wy),         s0 * wx,            one - c1 * x,
    );
    (p, r)
}

/// A value with its gradient and Hessian over the two curvatures `(beta, gamma)`, for the
/// bend of one subsegment: plain fields on the stack (the Hessian's three distinct entries
/// `h00, h01, h11`), cheaper than a general dual number.
#[derive(Debug, Clone, Copy)]
struct J2 {
    v: f64,
    g: [f64; 2],
    h: [f64; 3],
}

impl J2 {
    fn constant(v: f64) -> J2 {
        J2 {
            v,
            g: [0.0; 2],
            h: [0.0; 3],
        }
    }

    fn scale(self, k: f64) -> J2 {
        J2 {
            v: self.v * k,
            g: [self.g[0] * k, self.g[1] * k],
            h: [self.h[0] * k, self.h[1] * k, self.h[2] * k],
        }
    }

    fn mul(self, b: J2) -> J2 {
        let a = self;
        J2 {
            v: a.v * b.v,
            g: [a.v * b.g[0] + a.g[0] * b.v, a.v * b.g[1] + a.g[1] * b.v],
            h: [
                a.v * b.h[0] + a.h[0] * b.v + 2.0 * a.g[0] * b.g[0],
                a.v * b.h[1] + a.h[1] * b.v + a.g[0] * b.g[1] + a.g[1] * b.g[0],
                a.v * b.h[2] + a.h[2] * b.v + 2.0 * a.g[1] * b.g[1],
            ],
        }
    }

    fn add(self, b: J2) -> J2 {
        J2 {
            v: self.v + b.v,
            g: [self.g[0] + b.g[0], self.g[1] + b.g[1]],
            h: [self.h[0] + b.h[0], self.h[1] + b.h[1], self.h[2] + b.h[2]],
        }
    }

    /// `f(self)` for `f` with value and derivatives `(f0, f1, f2)` at `self.v` (chain rule).
    fn apply(self, (f0, f1, f2): (f64, f64, f64)) -> J2 {
        let g = self.g;
        J2 {
            v: f0,
            g: [f1 * g[0], f1 * g[1]],
            h: [
                f1 * self.h[0] + f2 * g[0] * g[0],
                f1 * self.h[1] + f2 * g[0] * g[1],
                f1 * self.h[2] + f2 * g[1] * g[1],
            ],
        }
    }
}

/// The bend `p_lcl`, `R_bend` of one subsegment with its derivatives over `(beta, gamma)`:
/// `dp[a]`, `dr[a]`, and the second ones `ddp[i]`, `ddr[i]` for `i` in `(00, 01, 11)`.
#[derive(Debug, Clone, Copy)]
pub struct BendJet {
    /// `p_lcl`: the disk's position in the previous disk's frame \[m\].
    pub p: Vector3<f64>,
    /// `R_bend`: the bend's rotation, without the twist.
    pub r: Matrix3<f64>,
    /// `dp/dbeta`, `dp/dgamma`.
    pub dp: [Vector3<f64>; 2],
    /// `dR/dbeta`, `dR/dgamma`.
    pub dr: [Matrix3<f64>; 2],
    /// Second derivatives of `p` over `(beta, beta)`, `(beta, gamma)`, `(gamma, gamma)`.
    pub ddp: [Vector3<f64>; 3],
    /// Second derivatives of `R` over `(beta, beta)`, `(beta, gamma)`, `(gamma, gamma)`.
    pub ddr: [Matrix3<f64>; 3],
}

impl BendJet {
    fn from_parts(p: [J2; 3], r: [J2; 9]) -> BendJet {
        let vec = |f: &dyn Fn(&J2) -> f64| Vector3::new(f(&p[0]), f(&p[1]), f(&p[2]));
        // `r` is row-major, as written in `bend_frame`.
        let mat = |f: &dyn Fn(&J2) -> f64| Matrix3::from_fn(|i, j| f(&r[3 * i + j]));
        BendJet {
            p: vec(&|x| x.v),
            r: mat(&|x| x.v),
            dp: [vec(&|x| x.g[0]), vec(&|x| x.g[1])],
            dr: [mat(&|x| x.g[0]), mat(&|x| x.g[1])],
            ddp: [vec(&|x| x.h[0]), vec(&|x| x.h[1]), vec(&|x| x.h[2])],
            ddr: [mat(&|x| x.h[0]), mat(&|x| x.h[1]), mat(&|x| x.h[2])],
        }
    }

    /// The same formula as [`bend_frame`], on `J2` below `x = t^2 = 1` (the series) and on
    /// general dual numbers above (the closed forms, for bends over a radian per subsegment).
    pub fn new(beta: f64, gamma: f64, l0: f64) -> BendJet {
        let wx = J2 {
            v: -gamma * l0,
            g: [0.0, -l0],
            h: [0.0; 3],
        };
        let wy = J2 {
            v: beta * l0,
            g: [l0, 0.0],
            h: [0.0; 3],
        };
        let x = wx.mul(wx).add(wy.mul(wy));
        if x.v >= 1.0 {
            return BendJet::from_dual(beta, gamma, l0);
        }
        let s0 = x.apply(series_with_derivatives(&SINC_SERIES, x.v));
        let c1 = x.apply(series_with_derivatives(&COSC_SERIES, x.v));
        let one = J2::constant(1.0);
        let cxy = c1.mul(wx).mul(wy);
        let p = [wy.mul(c1).scale(l0), wx.mul(c1).scale(-l0), s0.scale(l0)];
        let r = [
            one.add(c1.mul(wy).mul(wy).scale(-1.0)),
            cxy,
            s0.mul(wy),
            cxy,
            one.add(c1.mul(wx).mul(wx).scale(-1.0)),
            s0.mul(wx).scale(-1.0),
            s0.mul(wy).scale(-1.0),
            s0.mul(wx),
            one.add(c1.mul(x).scale(-1.0)),
        ];
        BendJet::from_parts(p, r)
    }

    /// The same jet from general second-order dual numbers (the closed forms at every `x`):
    /// what [`BendJet::new`] uses from `x = 1` on, and the reference for its series below.
    pub fn from_dual(beta: f64, gamma: f64, l0: f64) -> BendJet {
        let (p, r) = bend_frame(
            D2::from_re(beta).derivative(0),
            D2::from_re(gamma).derivative(1),
            l0,
        );
        let lift = |d: &D2| {
            let g = d.v1.unwrap_generic(U1, U2);
            let h = d.v2.unwrap_generic(U2, U2);
            J2 {
                v: d.re,
                g: [g[0], g[1]],
                h: [h[(0, 0)], h[(0, 1)], h[(1, 1)]],
            }
        };
        BendJet::from_parts(
            [lift(&p[0]), lift(&p[1]), lift(&p[2])],
            std::array::from_fn(|k| lift(&r[(k / 3, k % 3)])),
        )
    }
}

/// `Rz(eps)`.
fn twist_rotation(eps: f64) -> Matrix3<f64> {
    let (s, c) = eps.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Products `M Rz(eps)` and their derivatives in `eps` from one `sin_cos`, by columns:
/// `M Rz = [c m0 + s m1, c m1 - s m0, m2]`, `d/deps (M Rz) = [(M Rz)_1, -(M Rz)_0, 0]`,
/// `d2/deps2 (M Rz) = [-(M Rz)_0, -(M Rz)_1, 0]` (no full 3x3 products).
#[derive(Debug, Clone, Copy)]
struct TwistProducts {
    s: f64,
    c: f64,
}

impl TwistProducts {
    fn new(eps: f64) -> TwistProducts {
        let (s, c) = eps.sin_cos();
        TwistProducts { s, c }
    }

    /// `(M Rz, M dRz/deps)`.
    fn times(&self, m: &Matrix3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
        let (m0, m1, m2) = (m.column(0), m.column(1), m.column(2));
        let c0 = m0 * self.c + m1 * self.s;
        let c1 = m1 * self.c - m0 * self.s;
        let z = Vector3::zeros();
        (
            Matrix3::from_columns(&[c0, c1, m2.into_owned()]),
            Matrix3::from_columns(&[c1, -c0, z]),
        )
    }

    /// `M d2Rz/deps2` from `M Rz`.
    fn second(m_rz: &Matrix3<f64>) -> Matrix3<f64> {
        Matrix3::from_columns(&[-m_rz.column(0), -m_rz.column(1), Vector3::zeros()])
    }
}

/// Position `p_lcl` and rotation `R_lcl = R_bend Rz(eps)` of disk `i` in the frame of disk `i-1`.
pub fn local_frame(beta: f64, gamma: f64, eps: f64, l0: f64) -> (Vector3<f64>, Matrix3<f64>) {
    let (p, r_bend) = bend_frame(beta, gamma, l0);
    (p, r_bend * twist_rotation(eps))
}

/// A value with its gradient with respect to the subsegment's `(beta, gamma, eps)`.
#[derive(Debug, Clone, Copy, Default)]
pub struct VecJet {
    /// The value.
    pub value: Vector3<f64>,
    /// Column `a` is the derivative with respect to local coordinate `a`.
    pub grad: Matrix3<f64>,
}

/// How much of a cable piece a caller needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PieceNeeds {
    /// The cable does not reach this subsegment.
    Nothing,
    /// Length and its gradient (sensing cables).
    Gradient,
    /// Also the unit directions' values, not their derivatives (an actuating cable at zero
    /// tension: its turning angles weigh `dQ/dT`, their derivatives only `T dQ/dq`).
    Direction,
    /// Also the Hessian and the direction jets (actuating cables).
    Full,
}

/// One cable piece inside a subsegment, in the frame of the subsegment's proximal disk.
#[derive(Debug, Clone, Copy, Default)]
pub struct PieceJet {
    /// Length `l` \[m\].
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
    /// `p_lcl`: the distal disk's position in the proximal disk's frame \[m\].
    pub p: Vector3<f64>,
    /// `R_lcl = R_bend Rz(eps)`: the distal disk's rotation in the proximal disk's frame.
    pub r: Matrix3<f64>,
    /// Twist of local coordinate `a` in the proximal frame: a point `x` of the distal part
    /// moves by `omega[a] x x + v[a]`.
    pub omega: [Vector3<f64>; 3],
    /// Translation part of the twist of local coordinate `a` (see `omega`).
    pub v: [Vector3<f64>; 3],
    /// `d omega[a] / dq_b`, `d v[a] / dq_b`, indexed `[a][b]`.
    pub domega: [[Vector3<f64>; 3]; 3],
    /// Second derivatives of the translation twists, indexed `[a][b]` as `domega`.
    pub dv: [[Vector3<f64>; 3]; 3],
}

/// Axial vector of the skew-symmetric part of `a b^T`, from the three off-diagonal pairs of
/// the product only (six dot products instead of the full 3x3 product).
fn vee_of_product(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Vector3<f64> {
    let e =
        |i: usize, j: usize| a[(i, 0)] * b[(j, 0)] + a[(i, 1)] * b[(j, 1)] + a[(i, 2)] * b[(j, 2)];
    Vector3::new(
        0.5 * (e(2, 1) - e(1, 2)),
        0.5 * (e(0, 2) - e(2, 0)),
        0.5 * (e(1, 0) - e(0, 1)),
    )
}

impl SubsegmentJet {
    /// Evaluates subsegment `(beta, gamma, eps)` and the pieces of the cables with hole
    /// vectors `holes`, appending them to `pieces` in the same order.
    ///
    /// The bend is evaluated once with its first and second derivatives ([`BendJet`], fixed-size
    /// on the stack), the twist by column shuffles; the pieces are then differentiated by the
    /// chain rule in plain `f64`.
    pub fn new(
        q: [f64; 3],
        l0: f64,
        holes: &[(Vector3<f64>, PieceNeeds)],
        pieces: &mut Vec<PieceJet>,
    ) -> Self {
        // R = R_bend(beta, gamma) Rz(eps): the bend on dual numbers, the twist by hand. The
        // twist's sine and cosine are taken once; its derivatives only permute and negate the
        // columns of `M Rz` (see [`TwistProducts`]).
        let bend = BendJet::new(q[0], q[1], l0);
        let twist = TwistProducts::new(q[2]);
        let pv = bend.p;
        let z = Vector3::zeros();
        let dp: [Vector3<f64>; 3] = [bend.dp[0], bend.dp[1], z];
        let (rv, rv_e) = twist.times(&bend.r);
        let (drb0, drb0_e) = twist.times(&bend.dr[0]);
        let (drb1, drb1_e) = twist.times(&bend.dr[1]);
        let dr: [Matrix3<f64>; 3] = [drb0, drb1, rv_e];
        let [p00, p01, p11] = bend.ddp;
        let ddp: [[Vector3<f64>; 3]; 3] = [[p00, p01, z], [p01, p11, z], [z, z, z]];
        // Second derivatives, symmetric in (a, b): the six distinct ones.
        let h00 = twist.times(&bend.ddr[0]).0;
        let h01 = twist.times(&bend.ddr[1]).0;
        let h11 = twist.times(&bend.ddr[2]).0;
        let h22 = TwistProducts::second(&rv);
        let ddr: [[Matrix3<f64>; 3]; 3] = [
            [h00, h01, drb0_e],
            [h01, h11, drb1_e],
            [drb0_e, drb1_e, h22],
        ];

        for (h, needs) in holes {
            if *needs == PieceNeeds::Nothing {
                pieces.push(PieceJet::default());
                continue;
            }
            // Chord d = p + R h - h and its derivatives.
            let d = pv + rv * h - h;
            let d1: [Vector3<f64>; 3] = std::array::from_fn(|a| dp[a] + dr[a] * h);
            let len = d.norm();
            let dir = d / len;
            let grad = Vector3::from_fn(|a, _| dir.dot(&d1[a]));
            match needs {
                PieceNeeds::Gradient => {
                    pieces.push(PieceJet {
                        len,
                        grad,
                        ..PieceJet::default()
                    });
                    continue;
                }
                PieceNeeds::Direction => {
                    pieces.push(PieceJet {
                        len,
                        grad,
                        dir: VecJet {
                            value: dir,
                            grad: Matrix3::zeros(),
                        },
                        dir_distal: VecJet {
                            value: rv.transpose() * dir,
                            grad: Matrix3::zeros(),
                        },
                        ..PieceJet::default()
                    });
                    continue;
                }
                PieceNeeds::Nothing | PieceNeeds::Full => {}
            }
            let mut hess = Matrix3::zeros();
            for a in 0..3 {
                for b in a..3 {
                    let d2 = ddp[a][b] + ddr[a][b] * h;
                    let hab = (d1[a].dot(&d1[b]) + d.dot(&d2) - grad[a] * grad[b]) / len;
                    hess[(a, b)] = hab;
                    hess[(b, a)] = hab;
                }
            }
            let ddir: [Vector3<f64>; 3] = std::array::from_fn(|a| (d1[a] - dir * grad[a]) / len);
            let distal = rv.transpose() * dir;
            let ddistal: [Vector3<f64>; 3] =
                std::array::from_fn(|a| dr[a].transpose() * dir + rv.transpose() * ddir[a]);
            pieces.push(PieceJet {
                len,
                grad,
                hess,
                dir: VecJet {
                    value: dir,
                    grad: Matrix3::from_columns(&ddir),
                },
                dir_distal: VecJet {
                    value: distal,
                    grad: Matrix3::from_columns(&ddistal),
                },
            });
        }

        let omega: [Vector3<f64>; 3] = std::array::from_fn(|a| vee_of_product(&dr[a], &rv));
        let v: [Vector3<f64>; 3] = std::array::from_fn(|a| dp[a] - omega[a].cross(&pv));
        // d omega[a] / dq_b = vee(ddR_ab R^T) + vee(dR_a dR_b^T): the first term is symmetric in
        // (a, b); the second antisymmetric (zero on the diagonal), so six plus three products.
        let sym: [[Vector3<f64>; 3]; 3] = {
            let v = |a: usize, b: usize| vee_of_product(&ddr[a][b], &rv);
            let (s00, s01, s02, s11, s12, s22) =
                (v(0, 0), v(0, 1), v(0, 2), v(1, 1), v(1, 2), v(2, 2));
            [[s00, s01, s02], [s01, s11, s12], [s02, s12, s22]]
        };
        let anti = {
            let (a01, a02, a12) = (
                vee_of_product(&dr[0], &dr[1]),
                vee_of_product(&dr[0], &dr[2]),
                vee_of_product(&dr[1], &dr[2]),
            );
            [[z, a01, a02], [-a01, z, a12], [-a02, -a12, z]]
        };
        let domega: [[Vector3<f64>; 3]; 3] =
            std::array::from_fn(|a| std::array::from_fn(|b| sym[a][b] + anti[a][b]));
        let dv: [[Vector3<f64>; 3]; 3] = std::array::from_fn(|a| {
            std::array::from_fn(|b| ddp[a][b] - domega[a][b].cross(&pv) - omega[a].cross(&dp[b]))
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
    /// Origin of every disk in the world frame, `p[0]` the base's \[m\].
    pub p: Vec<Vector3<f64>>,
    /// Orientation `R_i` of every disk in the world frame, `r[0]` the identity.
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

/// Per-disk angles shown to the operator: bend `theta`, bending plane `phi`, twist `eps` \[rad\].
pub fn disk_angles(q: &[f64], l0: f64) -> Vec<[f64; 3]> {
    q.chunks_exact(3)
        .map(|c| disk_angle(c[0], c[1], c[2], l0))
        .collect()
}

/// Bend `theta`, bending plane `phi` and twist `eps` \[rad\] of one subsegment.
pub fn disk_angle(beta: f64, gamma: f64, eps: f64, l0: f64) -> [f64; 3] {
    [beta.hypot(gamma) * l0, gamma.atan2(beta), eps]
}
