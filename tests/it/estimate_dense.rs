//! The dense linear algebra of the estimator: the LU with partial pivoting (two pivots a pass,
//! block solves, one refinement step from a nearby factorization) and the one-sided Jacobi SVD,
//! against textbook factors and nalgebra.

use cablescope::estimate::dense::*;
use nalgebra::DMatrix;

#[test]
fn lu_solves_a_system_that_needs_pivoting() {
    let a = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 4.0]);
    let x = [1.0, -2.0, 0.5];
    let b = &a * nalgebra::DVector::from_column_slice(&x);
    let mut lu = DenseLu::default();
    assert!(lu.factor(&a));
    let mut sol = b.as_slice().to_vec();
    let mut tmp = Vec::new();
    assert!(lu.solve_in_place(&mut sol, &mut tmp));
    for (s, e) in sol.iter().zip(x) {
        assert!((s - e).abs() < 1e-14, "{sol:?}");
    }
    let singular = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
    assert!(!lu.factor(&singular));
    assert!(!lu.solve_in_place(&mut [1.0, 1.0], &mut tmp));
}

/// From the solution of a system 1e-6 away and a factorization of a matrix 1e-6 away, one
/// refinement step solves the system to about the product of the two (1e-7 without it),
/// and says so; from a matrix 5 % away it is refused.
#[test]
fn refined_solve_with_a_nearby_factorization() {
    let n = 24;
    // Diagonally dominant, non-symmetric, deterministic entries.
    let a = DMatrix::from_fn(n, n, |i, j| {
        let x = ((i * 31 + j * 17) % 13) as f64 / 13.0 - 0.5;
        if i == j { 10.0 + x } else { x }
    });
    let near = DMatrix::from_fn(n, n, |i, j| {
        a[(i, j)] * (1.0 + 2e-7 * ((i + 2 * j) % 5) as f64)
    });
    let x: Vec<f64> = (0..3 * n).map(|i| (i as f64 * 0.37).sin()).collect();
    let b: Vec<f64> = (0..3)
        .flat_map(|c| {
            let xc = nalgebra::DVector::from_column_slice(&x[c * n..(c + 1) * n]);
            (&near * xc).as_slice().to_vec()
        })
        .collect();
    let mut lu = DenseLu::default();
    assert!(lu.factor(&a));
    let (mut tmp, mut scratch) = (Vec::new(), Vec::new());
    let max_err = |sol: &[f64]| {
        sol.iter()
            .zip(&x)
            .map(|(s, e)| (s - e).abs())
            .fold(0.0, f64::max)
    };
    // The solution of the factored matrix's own system, as the previous iterate's.
    let mut start = b.clone();
    assert!(lu.solve_block_in_place(&mut start, 3, &mut tmp));
    assert!(max_err(&start) > 1e-8, "{:e}", max_err(&start));
    // A start 1e-6 away from it as well.
    let offset: Vec<f64> = (0..3 * n).map(|i| 1e-6 * (i as f64 * 1.3).cos()).collect();
    for start in [
        start.clone(),
        start.iter().zip(&offset).map(|(s, o)| s + o).collect(),
    ] {
        let mut sol = start;
        assert!(lu.refine_block(&near, &b, &mut sol, 3, 1e-5, &mut tmp, &mut scratch));
        assert!(max_err(&sol) < 1e-11, "{:e}", max_err(&sol));
    }
    // A matrix 5 % away needs more than one step: refused.
    let far = &a * 1.05;
    let mut sol = start.clone();
    assert!(!lu.refine_block(&far, &b, &mut sol, 3, 1e-5, &mut tmp, &mut scratch));
    // So is a start far from the solution.
    let mut sol = vec![0.0; 3 * n];
    assert!(!lu.refine_block(&near, &b, &mut sol, 3, 1e-5, &mut tmp, &mut scratch));
}

/// The textbook right-looking LU with partial pivoting, one pivot per pass.
fn rank_one_lu(a: &DMatrix<f64>) -> (DMatrix<f64>, Vec<usize>) {
    let n = a.nrows();
    let (mut lu, mut perm) = (a.clone(), (0..n).collect::<Vec<_>>());
    for k in 0..n {
        let mut p = k;
        for i in k + 1..n {
            if lu[(i, k)].abs() > lu[(p, k)].abs() {
                p = i;
            }
        }
        lu.swap_rows(p, k);
        perm.swap(p, k);
        for i in k + 1..n {
            lu[(i, k)] /= lu[(k, k)];
        }
        for j in k + 1..n {
            for i in k + 1..n {
                lu[(i, j)] -= lu[(i, k)] * lu[(k, j)];
            }
        }
    }
    (lu, perm)
}

#[test]
fn two_pivots_per_pass_give_the_textbook_factors_exactly() {
    // Odd and even sizes (the last pivot alone), with pivoting on every column.
    for n in [1, 2, 5, 24, 25] {
        let a = DMatrix::from_fn(n, n, |i, j| {
            let x = ((i * 7 + j * 13 + 3) % 17) as f64 - 8.0;
            if i == j {
                0.01 * x + 1e-3
            } else {
                x / (1.0 + (i + j) as f64)
            }
        });
        let mut lu = DenseLu::default();
        assert!(lu.factor(&a), "n {n}");
        let (reference, perm) = rank_one_lu(&a);
        assert_eq!(lu.perm(), perm, "n {n}");
        assert_eq!(
            lu.factors().as_slice(),
            reference.as_slice(),
            "n {n}: not bit-identical"
        );
    }
}

#[test]
fn block_solve_matches_one_column_at_a_time() {
    // A 24 x 24 matrix that needs pivoting (small diagonal), solved for 1..=10 columns at
    // once: every width (the fixed-width kernels and the fallback) gives the column solves.
    let n = 24;
    let a = DMatrix::from_fn(n, n, |i, j| {
        let x = ((i * 7 + j * 13) % 17) as f64 - 8.0;
        if i == j {
            0.01 * x
        } else {
            x / (1.0 + (i + j) as f64)
        }
    });
    let mut lu = DenseLu::default();
    assert!(lu.factor(&a));
    let mut tmp = Vec::new();
    for k in 1..=10 {
        let b: Vec<f64> = (0..n * k).map(|x| ((x * 31) % 11) as f64 - 5.0).collect();
        let mut block = b.clone();
        assert!(lu.solve_block_in_place(&mut block, k, &mut tmp));
        for c in 0..k {
            let mut col = b[c * n..(c + 1) * n].to_vec();
            assert!(lu.solve_in_place(&mut col, &mut tmp));
            for i in 0..n {
                let x = block[c * n + i];
                assert!((x - col[i]).abs() <= 1e-12 * (1.0 + col[i].abs()), "k {k}");
            }
            // And it solves the system.
            let x = nalgebra::DVector::from_column_slice(&block[c * n..(c + 1) * n]);
            let back = &a * x;
            for i in 0..n {
                assert!((back[i] - b[c * n + i]).abs() < 1e-9, "k {k} column {c}");
            }
        }
    }
    assert!(!lu.solve_block_in_place(&mut [0.0; 5], 2, &mut tmp));
}

#[test]
fn jacobi_svd_agrees_with_nalgebra() {
    let a = DMatrix::from_row_slice(
        4,
        3,
        &[
            1.0, 2.0, 0.5, -1.0, 0.3, 2.0, 0.7, -0.2, 1.1, 3.0, 1.0, -0.4,
        ],
    );
    let mut svd = JacobiSvd::default();
    assert!(svd.decompose(4, 3, |i, c| a[(i, c)]));
    let mut reference: Vec<f64> = a
        .clone()
        .svd(false, false)
        .singular_values
        .as_slice()
        .to_vec();
    reference.sort_by(|x, y| y.total_cmp(x));
    let ours: Vec<f64> = svd.order.iter().map(|&c| svd.s[c]).collect();
    for (o, r) in ours.iter().zip(&reference) {
        assert!(
            (o - r).abs() < 1e-13 * reference[0],
            "{ours:?} vs {reference:?}"
        );
    }
    // The least-squares solution agrees with nalgebra's.
    let b = [1.0, 0.0, -2.0, 0.5];
    let mut x = [0.0; 3];
    svd.solve(&b, 1e-12, &mut x);
    let expect = a
        .clone()
        .svd(true, true)
        .solve(&nalgebra::DVector::from_column_slice(&b), 1e-12)
        .unwrap();
    for (o, e) in x.iter().zip(expect.iter()) {
        assert!((o - e).abs() < 1e-12, "{x:?} vs {expect}");
    }
}
