//! Small dense linear algebra on storage allocated once: an LU factorization with partial
//! pivoting (the `3n x 3n` equilibrium Jacobian) and a one-sided Jacobi singular value
//! decomposition (the `N x |F|` weighted sensitivities). Refactoring or decomposing a matrix of
//! the same shape again allocates nothing, which nalgebra's decompositions cannot promise.

use nalgebra::DMatrix;

/// `A = P^-1 L U` with unit lower `L`, stored in one matrix, and the row permutation.
#[derive(Debug, Clone, Default)]
pub struct DenseLu {
    lu: DMatrix<f64>,
    /// Row `i` of `L U` is row `perm[i]` of `A`.
    perm: Vec<usize>,
    /// Whether the last factorization found no zero (or non-finite) pivot.
    ok: bool,
}

impl DenseLu {
    /// The last factorization's `L` (below the diagonal, unit diagonal) and `U` (on and
    /// above it) in one matrix.
    pub fn factors(&self) -> &DMatrix<f64> {
        &self.lu
    }

    /// The last factorization's row permutation: row `i` of `L U` is row `perm[i]` of `A`.
    pub fn perm(&self) -> &[usize] {
        &self.perm
    }

    /// Factors square `a` in place of the previous factorization. Returns false when `a` is
    /// singular (a zero pivot) or not finite; solving is then refused.
    pub fn factor(&mut self, a: &DMatrix<f64>) -> bool {
        let n = a.nrows();
        debug_assert_eq!(a.ncols(), n, "LU of a non-square matrix");
        if self.lu.shape() != (n, n) {
            self.lu = DMatrix::zeros(n, n);
        }
        self.lu.as_mut_slice().copy_from_slice(a.as_slice());
        self.perm.clear();
        self.perm.extend(0..n);
        self.ok = false;
        // Two pivots per pass over the trailing columns (a rank-2 update): each entry is loaded
        // and stored once for both, and computed as `(x - l_k u_k) - l_k1 u_k1`, the same
        // operations in the same order as two rank-1 passes.
        let data = self.lu.as_mut_slice();
        let mut k = 0;
        while k < n {
            if !pivot_column(data, n, k, &mut self.perm) {
                return false;
            }
            let (left, right) = data.split_at_mut((k + 1) * n);
            let l_k = &left[k * n + k + 1..];
            if k + 1 == n {
                break;
            }
            // Column k + 1 by pivot k, then its own pivot.
            let next = &mut right[..n];
            let u = next[k];
            for (x, l) in next[k + 1..].iter_mut().zip(l_k) {
                *x -= l * u;
            }
            if !pivot_column(data, n, k + 1, &mut self.perm) {
                return false;
            }
            let (left, right) = data.split_at_mut((k + 2) * n);
            let l_k = &left[k * n + k + 2..(k + 1) * n];
            let l_k1 = &left[(k + 1) * n + k + 2..];
            let l_k1_k = left[k * n + k + 1];
            for col in right.chunks_exact_mut(n) {
                let u0 = col[k];
                let u1 = col[k + 1] - l_k1_k * u0;
                col[k + 1] = u1;
                for ((x, a), b) in col[k + 2..].iter_mut().zip(l_k).zip(l_k1) {
                    *x = *x - a * u0 - b * u1;
                }
            }
            k += 2;
        }
        self.ok = true;
        true
    }

    /// Whether a factorization is held that [`DenseLu::solve_in_place`] can use.
    pub fn is_ok(&self) -> bool {
        self.ok
    }

    /// Solves `A x = b`, overwriting `b` with `x`, using `tmp` (any length) as scratch. False
    /// when no factorization is held or `b` has the wrong length.
    pub fn solve_in_place(&self, b: &mut [f64], tmp: &mut Vec<f64>) -> bool {
        let n = self.perm.len();
        if !self.ok || b.len() != n {
            return false;
        }
        tmp.clear();
        tmp.extend(self.perm.iter().map(|&p| b[p]));
        let lu = self.lu.as_slice();
        // Forward: L y = P b (columns, so that the column-major storage is read in order).
        for j in 0..n {
            let y = tmp[j];
            if y != 0.0 {
                let col = &lu[j * n + j + 1..(j + 1) * n];
                for (t, l) in tmp[j + 1..].iter_mut().zip(col) {
                    *t -= l * y;
                }
            }
        }
        // Backward: U x = y.
        for j in (0..n).rev() {
            tmp[j] /= lu[j * n + j];
            let x = tmp[j];
            if x != 0.0 {
                let col = &lu[j * n..j * n + j];
                for (t, u) in tmp[..j].iter_mut().zip(col) {
                    *t -= u * x;
                }
            }
        }
        b.copy_from_slice(tmp);
        true
    }

    /// Solves `A X = B` for the `k` columns of `b` (column-major `n x k`) in place, all in one
    /// pass over the factors: the right-hand sides are held row by row in `tmp`, so that each
    /// entry of `L` and `U` is read once and applied to all `k` of them. False when no
    /// factorization is held or `b` has the wrong length.
    pub fn solve_block_in_place(&self, b: &mut [f64], k: usize, tmp: &mut Vec<f64>) -> bool {
        let n = self.perm.len();
        if !self.ok || b.len() != n * k {
            return false;
        }
        tmp.clear();
        tmp.resize(n * k, 0.0);
        for (c, col) in b.chunks_exact(n).enumerate() {
            for (i, &p) in self.perm.iter().enumerate() {
                tmp[i * k + c] = col[p];
            }
        }
        // One monomorphized kernel per common width: the row updates become fixed-length.
        match k {
            0 => {}
            1 => self.substitute::<1>(tmp),
            2 => self.substitute::<2>(tmp),
            3 => self.substitute::<3>(tmp),
            4 => self.substitute::<4>(tmp),
            5 => self.substitute::<5>(tmp),
            6 => self.substitute::<6>(tmp),
            7 => self.substitute::<7>(tmp),
            8 => self.substitute::<8>(tmp),
            _ => {
                // Wider: in blocks of at most 8 columns, each contiguous in `b` (three-9's nine
                // cables were solved one column at a time, a quarter of a tracked row).
                return b
                    .chunks_mut(8 * n)
                    .all(|block| self.solve_block_in_place(block, block.len() / n, tmp));
            }
        }
        for (c, col) in b.chunks_exact_mut(n).enumerate() {
            for (i, x) in col.iter_mut().enumerate() {
                *x = tmp[i * k + c];
            }
        }
        true
    }

    /// Refines `x`, an approximate solution of `a X = B` for the `k` columns of `b`
    /// (column-major `n x k`), by one step of iterative refinement with this factorization of
    /// a matrix near `a`: `X = X0 + LU^-1 (B - a X0)`. The step shrinks the error of `X0` by
    /// `|LU^-1 (a - LU)|`, so from the solution of a nearby system (the previous iterate's)
    /// it leaves about the product of the two distances, without factoring `a`. False (and
    /// `x` unusable) when the correction exceeds `tol` times the largest entry of `X`: `X0`
    /// or the factored matrix is too far for one step to be exact. `scratch` holds the
    /// residual.
    #[allow(clippy::too_many_arguments)]
    pub fn refine_block(
        &self,
        a: &DMatrix<f64>,
        b: &[f64],
        x: &mut [f64],
        k: usize,
        tol: f64,
        tmp: &mut Vec<f64>,
        scratch: &mut Vec<f64>,
    ) -> bool {
        let n = self.perm.len();
        if a.shape() != (n, n) || b.len() != n * k || x.len() != n * k {
            return false;
        }
        scratch.clear();
        scratch.extend_from_slice(b);
        // The residual B - a X0, column by column of `a` (its storage in order).
        for (rhs, x) in scratch.chunks_exact_mut(n).zip(x.chunks_exact(n)) {
            for (col, &xl) in a.as_slice().chunks_exact(n).zip(x) {
                for (r, &al) in rhs.iter_mut().zip(col) {
                    *r -= al * xl;
                }
            }
        }
        if !self.solve_block_in_place(scratch, k, tmp) {
            return false;
        }
        let correction = max_abs(scratch);
        for (x, d) in x.iter_mut().zip(scratch.iter()) {
            *x += d;
        }
        correction <= tol * max_abs(x)
    }

    /// Forward and back substitution on `K` right-hand sides stored row by row in `x`
    /// (`n x K`, row-major), already permuted.
    fn substitute<const K: usize>(&self, x: &mut [f64]) {
        let n = self.perm.len();
        let lu = self.lu.as_slice();
        // Forward: L y = P b, column j of L applied to the rows below j.
        for j in 0..n {
            let (head, tail) = x.split_at_mut((j + 1) * K);
            let y: [f64; K] = head[j * K..].try_into().expect("row of K");
            let col = &lu[j * n + j + 1..(j + 1) * n];
            for (row, &l) in tail.chunks_exact_mut(K).zip(col) {
                for c in 0..K {
                    row[c] -= l * y[c];
                }
            }
        }
        // Backward: U x = y, column j of U applied to the rows above j.
        for j in (0..n).rev() {
            let (head, tail) = x.split_at_mut(j * K);
            let d = lu[j * n + j];
            let row_j = &mut tail[..K];
            for v in row_j.iter_mut() {
                *v /= d;
            }
            let y: [f64; K] = (&*row_j).try_into().expect("row of K");
            let col = &lu[j * n..j * n + j];
            for (row, &u) in head.chunks_exact_mut(K).zip(col) {
                for c in 0..K {
                    row[c] -= u * y[c];
                }
            }
        }
    }
}

/// The largest absolute entry (NaN when any entry is NaN).
pub(crate) fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(
        0.0,
        |m, x| if x.is_nan() { f64::NAN } else { m.max(x.abs()) },
    )
}

/// Pivots column `k` of the column-major `n x n` matrix in `data`: the largest entry on or
/// below the diagonal (the first of equals) is swapped into row `k` (whole rows, recorded in
/// `perm`), and the entries below it are divided by it. False for a zero or non-finite pivot.
fn pivot_column(data: &mut [f64], n: usize, k: usize, perm: &mut [usize]) -> bool {
    let col = &data[k * n + k..(k + 1) * n];
    let (mut p, mut best) = (0, col[0].abs());
    for (i, x) in col.iter().enumerate().skip(1) {
        if x.abs() > best {
            (p, best) = (i, x.abs());
        }
    }
    if best == 0.0 || !best.is_finite() {
        return false;
    }
    let p = p + k;
    if p != k {
        for c in data.chunks_exact_mut(n) {
            c.swap(p, k);
        }
        perm.swap(p, k);
    }
    let pivot = data[k * n + k];
    for x in &mut data[k * n + k + 1..(k + 1) * n] {
        *x /= pivot;
    }
    true
}

/// `A = U diag(s) V^T` of an `m x k` matrix by one-sided Jacobi rotations (Hestenes): the
/// columns of `A V` are made orthogonal; their norms are the singular values. Accurate to
/// rounding in every singular value, however small. Storage is kept between decompositions of
/// any shape up to the largest seen, so that a changing column count allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct JacobiSvd {
    m: usize,
    k: usize,
    /// `A V`, column-major `m x k`: on return column `c` holds `s_c u_c`.
    w: Vec<f64>,
    /// `V`, column-major `k x k`.
    v: Vec<f64>,
    /// Singular values in column order (not sorted).
    pub s: Vec<f64>,
    /// Column indices ordered by singular value, largest first.
    pub order: Vec<usize>,
}

impl JacobiSvd {
    /// Decomposes the `m x k` matrix with entries `a(i, c)`. Returns false when it is not
    /// finite.
    pub fn decompose(&mut self, m: usize, k: usize, a: impl Fn(usize, usize) -> f64) -> bool {
        (self.m, self.k) = (m, k);
        self.w.clear();
        self.w.extend((0..m * k).map(|x| a(x % m, x / m)));
        self.v.clear();
        self.v
            .extend((0..k * k).map(|x| if x % k == x / k { 1.0 } else { 0.0 }));
        self.s.clear();
        self.order.clear();
        if !self.w.iter().all(|x| x.is_finite()) {
            return false;
        }
        let (w, v) = (&mut self.w, &mut self.v);
        for _sweep in 0..60 {
            let mut rotated = false;
            for p in 0..k {
                for q in p + 1..k {
                    let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                    for i in 0..m {
                        let (x, y) = (w[p * m + i], w[q * m + i]);
                        alpha += x * x;
                        beta += y * y;
                        gamma += x * y;
                    }
                    if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
                        continue;
                    }
                    rotated = true;
                    let zeta = (beta - alpha) / (2.0 * gamma);
                    let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                    let c = 1.0 / (1.0 + t * t).sqrt();
                    let s = c * t;
                    for i in 0..m {
                        let (x, y) = (w[p * m + i], w[q * m + i]);
                        w[p * m + i] = c * x - s * y;
                        w[q * m + i] = s * x + c * y;
                    }
                    for i in 0..k {
                        let (x, y) = (v[p * k + i], v[q * k + i]);
                        v[p * k + i] = c * x - s * y;
                        v[q * k + i] = s * x + c * y;
                    }
                }
            }
            if !rotated {
                break;
            }
        }
        self.s.extend((0..k).map(|c| {
            w[c * m..(c + 1) * m]
                .iter()
                .map(|x| x * x)
                .sum::<f64>()
                .sqrt()
        }));
        self.order.extend(0..k);
        let s = &self.s;
        self.order
            .sort_unstable_by(|&x, &y| s[y].total_cmp(&s[x]).then(x.cmp(&y)));
        true
    }

    /// Entry `i` of left singular vector `c` (0 for a zero singular value).
    pub fn u(&self, i: usize, c: usize) -> f64 {
        if self.s[c] > 0.0 {
            self.w[c * self.m + i] / self.s[c]
        } else {
            0.0
        }
    }

    /// Entry `(r, c)` of `V`.
    pub fn v(&self, r: usize, c: usize) -> f64 {
        self.v[c * self.k + r]
    }

    /// The least-squares solution `x = V diag(1/s) U^T b` over the singular values above
    /// `rel` times the largest, written into `x` (length `k`).
    pub fn solve(&self, b: &[f64], rel: f64, x: &mut [f64]) {
        let (m, k) = (self.m, self.k);
        x.iter_mut().for_each(|v| *v = 0.0);
        let smax = self.order.first().map_or(0.0, |&c| self.s[c]);
        for c in 0..k {
            let s = self.s[c];
            if !(s > smax * rel && s > 0.0) {
                continue;
            }
            // u_c . b / s_c = (w_c . b) / s_c^2
            let wb: f64 = (0..m).map(|i| self.w[c * m + i] * b[i]).sum();
            let f = wb / (s * s);
            for (r, xr) in x.iter_mut().enumerate() {
                *xr += self.v[c * k + r] * f;
            }
        }
    }
}
