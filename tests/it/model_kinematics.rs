//! The closed-form kinematics of one constant-curvature disk segment: the series and closed forms
//! of the sinc terms, the bend jet against dual numbers, the local frame, a straight robot.

use cablescope::model::kinematics::*;
use nalgebra::{Matrix3, Vector3};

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
fn bend_jet_matches_the_dual_number_bend() {
    // The stack jet (series below x = 1) against the general dual numbers, on both sides
    // of the switch: values, gradients and Hessians of p and R_bend.
    for (beta, gamma) in [
        (3.0, -2.0),
        (0.0, 0.0),
        (-20.0, 11.0),
        (25.0, 21.0),
        (40.0, 0.5),
    ] {
        let fast = BendJet::new(beta, gamma, 0.03);
        let dual = BendJet::from_dual(beta, gamma, 0.03);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * (1.0 + b.abs());
        let same_v =
            |a: &Vector3<f64>, b: &Vector3<f64>| a.iter().zip(b).all(|(x, y)| close(*x, *y));
        let same_m =
            |a: &Matrix3<f64>, b: &Matrix3<f64>| a.iter().zip(b).all(|(x, y)| close(*x, *y));
        assert!(
            same_v(&fast.p, &dual.p) && same_m(&fast.r, &dual.r),
            "{beta} {gamma}"
        );
        for a in 0..2 {
            assert!(same_v(&fast.dp[a], &dual.dp[a]), "dp {a} at {beta} {gamma}");
            assert!(same_m(&fast.dr[a], &dual.dr[a]), "dr {a} at {beta} {gamma}");
        }
        for i in 0..3 {
            assert!(
                same_v(&fast.ddp[i], &dual.ddp[i]),
                "ddp {i} at {beta} {gamma}"
            );
            assert!(
                same_m(&fast.ddr[i], &dual.ddr[i]),
                "ddr {i} at {beta} {gamma}"
            );
        }
        assert!(fast.dp[0].norm() > 0.0 && fast.ddr[0].norm() > 0.0);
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
