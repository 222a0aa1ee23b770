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
    pub b: &'a [f64],
    pub column: F,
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

#[cfg(test)]
mod tests {
    use super::*;

    fn chi2_of(b: &[f64], cols: &[[f64; 3]], t: &[f64]) -> Option<f64> {
        nonnegative_chi2(&Linearized {
            b,
            column: |c| &cols[c][..],
            t,
        })
    }

    #[test]
    fn feasible_step_is_the_least_squares_step() {
        // b lies in the span of the columns with a positive step: nothing is left.
        let cols = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let chi2 = chi2_of(&[2.0, 3.0, 0.0], &cols, &[1.0, 1.0]).unwrap();
        assert!(chi2 < 1e-28, "{chi2}");
        // A residual outside the span stays: 0.5 sigma on one of three readings.
        let chi2 = chi2_of(&[2.0, 3.0, 0.5], &cols, &[1.0, 1.0]).unwrap();
        assert!((chi2 - 0.25).abs() < 1e-15, "{chi2}");
    }

    #[test]
    fn a_tension_that_would_go_negative_stops_at_zero() {
        // Unconstrained, cable 0 would step by -3 from 1 (to -2); held at zero its column
        // leaves 2 sigma of the first reading, and cable 1 still takes its full step.
        let cols = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let chi2 = chi2_of(&[-3.0, 1.0, 0.0], &cols, &[1.0, 0.5]).unwrap();
        assert!((chi2 - 4.0).abs() < 1e-15, "{chi2}");
        // Correlated columns: releasing cable 0 lets cable 1 take part of its share.
        let cols = [[1.0, 1.0, 0.0], [0.0, 1.0, 1.0]];
        let chi2 = chi2_of(&[-1.0, 0.0, 1.0], &cols, &[0.0, 0.0]).unwrap();
        // Only cable 1 may pull: b . c1 / |c1|^2 = 0.5, residual (-1, -0.5, 0.5).
        assert!((chi2 - 1.5).abs() < 1e-15, "{chi2}");
    }

    #[test]
    fn too_many_cables_or_a_singular_support_give_no_promise() {
        let cols = [[1.0, 0.0, 0.0]; 7];
        assert!(chi2_of(&[1.0; 3], &cols, &[0.0; 7]).is_none());
        // Two equal columns: the supports with both are singular, the others still solve.
        let cols = [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
        let chi2 = chi2_of(&[1.0, 0.0, 3.0], &cols, &[0.0, 0.0]).unwrap();
        assert!((chi2 - 9.0).abs() < 1e-15, "{chi2}");
    }
}
