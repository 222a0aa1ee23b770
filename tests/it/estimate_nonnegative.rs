//! The promise of the nonnegative least-squares step: the chi2 of the best step with every tension
//! at or above zero, from the linearized readings.

use cablescope::estimate::nonnegative::*;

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
