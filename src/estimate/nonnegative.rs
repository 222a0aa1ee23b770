//! The least residual a linearization promises with every tension `>= 0`: the non-negative
//! least squares of a tension step, solved by trying every support of the free cables (at
//! most `2^|F|` tiny solves; `|F| <= 4` in a two-6 search). A search uses it to see early that
//! a slack choice cannot compete: its first active-set round fits with negative tensions, and
//! only the rounds that pin them show how far off it is.

/// Free cables at most for which the supports are tried (64 solves of up to 6 unknowns).
pub const MAX_FREE: usize = 6;

/// The linearized problem: the weighted residuals `b = W^(1/2) r` (`n` readings) change by
/// `-A dT` for a step `dT` of the free tensions `t` (`A = W^(1/2) S_F`, column `c` given by
/// `column(c)` of length `n`).
pub struct Linearized<'a, F: Fn(usize) -> &'a [f64]> {
    /// The weighted residuals, one per reading (at most 16).
    pub b: &'a [f64],
    /// Column `c` of `A`: how the residuals change per newton of free tension `c`.
    pub column: F,
    /// The free tensions the step starts from \[N\].
    pub t: &'a [f64],
}

/// The least `chi2` (the weighted residuals' squared norm) of a step keeping every free
/// tension `>= 0`, or None with more than [`MAX_FREE`] free cables (or none usable).
pub fn nonnegative_chi2<'a, F: Fn(usize) -> &'a [f64]>(lin: &Linearized<'a, F>) -> Option<f64> {
    let k = lin.t.len();
    let n = lin.b.len();
    if k > MAX_FREE {
        return None;
    }
    let mut best: Option<f64> = None;
    let mut base = [0.0; 16];
    let mut res = [0.0; 16];
    if n > base.len() {
        return None;
    }
    for support in 0..(1u32 << k) {
        let mut kept_at = [0usize; MAX_FREE];
        let mut m = 0;
        for c in (0..k).filter(|c| support & (1 << c) != 0) {
            kept_at[m] = c;
            m += 1;
        }
        let kept = &kept_at[..m];
        // The residuals with every cable outside the support released to zero tension.
        base[..n].copy_from_slice(lin.b);
        for c in (0..k).filter(|c| support & (1 << c) == 0) {
            let col = (lin.column)(c);
            for (x, a) in base[..n].iter_mut().zip(col) {
                *x += a * lin.t[c];
            }
        }
        // Least squares over the support by its normal equations (Cholesky).
        let mut g = [0.0; MAX_FREE * MAX_FREE];
        let mut rhs = [0.0; MAX_FREE];
        for (x, &cx) in kept.iter().enumerate() {
            let ax = (lin.column)(cx);
            rhs[x] = ax.iter().zip(&base[..n]).map(|(a, b)| a * b).sum();
            for (y, &cy) in kept.iter().enumerate().take(x + 1) {
                let ay = (lin.column)(cy);
                g[x * MAX_FREE + y] = ax.iter().zip(ay).map(|(a, b)| a * b).sum();
            }
        }
        if !cholesky_solve(&mut g, &mut rhs, m) {
            continue;
        }
        if kept
            .iter()
            .enumerate()
            .any(|(x, &c)| lin.t[c] + rhs[x] < 0.0)
        {
            continue;
        }
        res[..n].copy_from_slice(&base[..n]);
        for (x, &c) in kept.iter().enumerate() {
            for (r, a) in res[..n].iter_mut().zip((lin.column)(c)) {
                *r -= a * rhs[x];
            }
        }
        let chi2: f64 = res[..n].iter().map(|r| r * r).sum();
        if best.is_none_or(|b| chi2 < b) {
            best = Some(chi2);
        }
    }
    best
}

/// Solves `G x = rhs` in place (`G` symmetric positive definite, its lower triangle in rows of
/// stride [`MAX_FREE`]). False when `G` is not positive definite.
fn cholesky_solve(g: &mut [f64; MAX_FREE * MAX_FREE], rhs: &mut [f64; MAX_FREE], m: usize) -> bool {
    let scale = (0..m).map(|i| g[i * MAX_FREE + i]).fold(0.0, f64::max);
    for i in 0..m {
        for j in 0..=i {
            let mut sum = g[i * MAX_FREE + j];
            for l in 0..j {
                sum -= g[i * MAX_FREE + l] * g[j * MAX_FREE + l];
            }
            if i == j {
                // Not positive (or NaN): the support is singular.
                if sum.is_nan() || sum <= 1e-12 * scale {
                    return false;
                }
                g[i * MAX_FREE + i] = sum.sqrt();
            } else {
                g[i * MAX_FREE + j] = sum / g[j * MAX_FREE + j];
            }
        }
    }
    for i in 0..m {
        let mut sum = rhs[i];
        for l in 0..i {
            sum -= g[i * MAX_FREE + l] * rhs[l];
        }
        rhs[i] = sum / g[i * MAX_FREE + i];
    }
    for i in (0..m).rev() {
        let mut sum = rhs[i];
        for l in i + 1..m {
            sum -= g[l * MAX_FREE + i] * rhs[l];
        }
        rhs[i] = sum / g[i * MAX_FREE + i];
    }
    true
}
