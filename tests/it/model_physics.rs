//! Physics checks and derivative checks of the static model.

use crate::support::Rng;
use cablescope::model::equilibrium::evaluate_pulling_into;
use cablescope::model::kinematics::{Frames, displacement};
use cablescope::model::{Profile, Robot, SolveError, SolverOptions, evaluate, solve_equilibrium};
use nalgebra::{DMatrix, DVector};

fn robot(name: &str) -> Robot {
    Robot::from_profile(&Profile::builtin(name).unwrap())
}

fn variant(name: &str, friction: bool, gravity: bool) -> Robot {
    let mut p = Profile::builtin(name).unwrap();
    if !friction {
        p.environment.friction_coefficient = 0.0;
    }
    if !gravity {
        p.environment.gravity_mps2 = [0.0; 3];
    }
    Robot::from_profile(&p)
}

fn random_q(rng: &mut Rng, n_q: usize) -> Vec<f64> {
    (0..n_q)
        .map(|k| {
            if k % 3 == 2 {
                rng.range(-0.2, 0.2)
            } else {
                rng.range(-6.0, 6.0)
            }
        })
        .collect()
}

/// Largest elementwise difference, relative to the largest entry of `exact`.
fn rel_diff(exact: &DMatrix<f64>, approx: &DMatrix<f64>) -> f64 {
    let scale = exact.amax().max(1e-300);
    (exact - approx).amax() / scale
}

#[test]
fn jacobians_match_central_differences() {
    let mut rng = Rng::xorshift(0x9E37_79B9_7F4A_7C15);
    for name in ["single-3", "single-4", "two-6"] {
        for (friction, gravity) in [(true, true), (false, true), (true, false), (false, false)] {
            let robot = variant(name, friction, gravity);
            let n_q = robot.coordinate_count();
            for trial in 0..4 {
                let mut q = random_q(&mut rng, n_q);
                if trial == 3 {
                    // Tight bends (theta > 1 rad per subsegment) take the closed-form branch.
                    q.iter_mut().for_each(|x| *x *= 8.0);
                }
                let t: Vec<f64> = (0..robot.actuating.len())
                    .map(|_| rng.range(0.0, 8.0))
                    .collect();
                let ev = evaluate(&robot, &q, &t);
                let h = 1e-6;
                let mut fd_q = DMatrix::zeros(n_q, n_q);
                let mut fd_s = DMatrix::zeros(robot.sensing.len(), n_q);
                for l in 0..n_q {
                    let (mut qp, mut qm) = (q.clone(), q.clone());
                    qp[l] += h;
                    qm[l] -= h;
                    let (ep, em) = (evaluate(&robot, &qp, &t), evaluate(&robot, &qm, &t));
                    fd_q.set_column(l, &((&ep.residual - &em.residual) / (2.0 * h)));
                    fd_s.set_column(l, &((&ep.sensing - &em.sensing) / (2.0 * h)));
                }
                let mut fd_t = DMatrix::zeros(n_q, t.len());
                for j in 0..t.len() {
                    let (mut tp, mut tm) = (t.clone(), t.clone());
                    tp[j] += 1e-4;
                    tm[j] -= 1e-4;
                    let d = (evaluate(&robot, &q, &tp).residual
                        - evaluate(&robot, &q, &tm).residual)
                        / 2e-4;
                    fd_t.set_column(j, &d);
                }
                let label = format!("{name} friction={friction} gravity={gravity}");
                let e = rel_diff(&ev.jacobian, &fd_q);
                assert!(e < 1e-6, "{label}: dQ/dq differs by {e:e}");
                let e = rel_diff(&ev.d_sensing_dq, &fd_s);
                assert!(e < 1e-6, "{label}: d delta/dq differs by {e:e}");
                let e = rel_diff(&ev.d_residual_d_tension, &fd_t);
                assert!(e < 1e-6, "{label}: dQ/dT differs by {e:e}");
            }
        }
    }
}

#[test]
fn friction_makes_the_jacobian_unsymmetric_and_gravity_keeps_it_symmetric() {
    let mut rng = Rng::xorshift(42);
    let q = random_q(&mut rng, 24);
    let no_friction = evaluate(&variant("single-3", false, true), &q, &[3.0, 1.0, 0.0]);
    let j = &no_friction.jacobian;
    assert!(
        rel_diff(j, &j.transpose()) < 1e-9,
        "frictionless statics is conservative"
    );
    let with = evaluate(&robot("single-3"), &q, &[3.0, 1.0, 0.0]);
    assert!(rel_diff(&with.jacobian, &with.jacobian.transpose()) > 1e-4);
}

#[test]
fn local_displacements_match_the_world_frame_chain() {
    let mut rng = Rng::xorshift(7);
    let robot = robot("two-6");
    let q = random_q(&mut rng, robot.coordinate_count());
    let ev = evaluate(&robot, &q, &[0.0; 6]);
    let frames = Frames::new(&q, robot.l0);
    for (j, c) in robot.sensing.iter().enumerate() {
        let d = displacement(&frames, &c.h, c.tau, robot.l0);
        assert!((d - ev.sensing[j]).abs() < 1e-15);
    }
    for i in 0..=robot.n {
        assert!((frames.p[i] - ev.frames.p[i]).norm() < 1e-15);
    }
}

#[test]
fn zero_tension_without_gravity_is_straight() {
    for name in ["single-3", "single-4", "two-6"] {
        let robot = variant(name, true, false);
        let eq = solve_equilibrium(
            &robot,
            &vec![0.0; robot.actuating.len()],
            None,
            &SolverOptions::default(),
        )
        .unwrap();
        assert!(eq.q.amax() == 0.0, "{name}: {:?}", eq.q);
        assert!(eq.eval.sensing.amax() == 0.0);
        assert!(eq.eval.actuation.amax() == 0.0);
        assert!((eq.eval.frames.tip()[2] - 0.24).abs() < 1e-15);
    }
}

#[test]
fn frictionless_weightless_segment_bends_with_uniform_curvature() {
    let robot = variant("single-3", false, false);
    for t in [[5.0, 0.0, 0.0], [0.0, 2.0, 7.0], [1.0, 0.0, 3.0]] {
        let eq = solve_equilibrium(&robot, &t, None, &SolverOptions::default()).unwrap();
        for i in 1..robot.n {
            for a in 0..3 {
                let (first, this) = (eq.q[a], eq.q[3 * i + a]);
                assert!(
                    (first - this).abs() < 1e-9 * (1.0 + first.abs()),
                    "T={t:?} subsegment {i}: {first} vs {this}"
                );
            }
        }
        assert!(eq.q[0].hypot(eq.q[1]) > 1.0, "it bends");
    }
}

#[test]
fn single_3_under_side_gravity_is_mirror_symmetric() {
    let robot = robot("single-3");
    let eq = solve_equilibrium(&robot, &[5.0, 0.0, 0.0], None, &SolverOptions::default()).unwrap();
    let d = &eq.eval.sensing;
    assert!((d[1] - d[2]).abs() < 1e-12, "delta_2 = delta_3: {d:?}");
    for i in 0..robot.n {
        assert!(
            eq.q[3 * i + 1].abs() < 1e-12,
            "gamma_{} = {}",
            i + 1,
            eq.q[3 * i + 1]
        );
        assert!(
            eq.q[3 * i + 2].abs() < 1e-12,
            "eps_{} = {}",
            i + 1,
            eq.q[3 * i + 2]
        );
    }
    assert!(eq.eval.frames.tip()[1].abs() < 1e-12);
}

#[test]
fn warm_start_reaches_the_same_solution_in_few_iterations() {
    let robot = robot("single-3");
    let opts = SolverOptions::default();
    let a = solve_equilibrium(&robot, &[5.0, 0.0, 0.0], None, &opts).unwrap();
    let warm = solve_equilibrium(&robot, &[5.05, 0.0, 0.0], Some(&a), &opts).unwrap();
    let cold = solve_equilibrium(&robot, &[5.05, 0.0, 0.0], None, &opts).unwrap();
    assert!((warm.q.clone() - cold.q).amax() < 1e-9);
    assert!(warm.iterations <= 3, "{} iterations", warm.iterations);
    assert!(warm.residual <= opts.residual_tol);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let robot = robot("single-3");
    let opts = SolverOptions::default();
    assert!(matches!(
        solve_equilibrium(&robot, &[1.0, 2.0], None, &opts),
        Err(SolveError::TensionCount {
            expected: 3,
            got: 2
        })
    ));
    for bad in [f64::NAN, f64::INFINITY, -1.0] {
        let err = solve_equilibrium(&robot, &[bad, 0.0, 0.0], None, &opts).unwrap_err();
        assert!(
            matches!(err, SolveError::BadTension { index: 1, .. }),
            "{err}"
        );
    }
    let mut start = solve_equilibrium(&robot, &[0.0; 3], None, &opts).unwrap();
    start.q[4] = f64::NAN;
    let err = solve_equilibrium(&robot, &[1.0, 0.0, 0.0], Some(&start), &opts).unwrap_err();
    assert_eq!(err, SolveError::BadStart);
    start.q = DVector::zeros(5);
    let err = solve_equilibrium(&robot, &[1.0, 0.0, 0.0], Some(&start), &opts).unwrap_err();
    assert_eq!(err, SolveError::BadStart);
}

#[test]
fn large_tensions_converge_or_report_the_residual() {
    let robot = robot("single-3");
    let opts = SolverOptions::default();
    for t in [50.0, 500.0, 1e4, 1e8] {
        match solve_equilibrium(&robot, &[t, 0.0, 0.0], None, &opts) {
            Ok(eq) => {
                assert!(eq.residual <= opts.residual_tol * 1e3);
                assert!(eq.q.iter().all(|x| x.is_finite()));
            }
            Err(e) => {
                let r = e.residual().expect("a failed solve carries its residual");
                assert!(r > 0.0, "{t}: {e}");
            }
        }
    }
    // A realistic heavy load converges.
    let eq = solve_equilibrium(&robot, &[50.0, 0.0, 0.0], None, &opts).unwrap();
    assert!(eq.eval.sensing[0] > 0.0);
}

#[test]
fn retensioning_an_evaluation_is_exact() {
    let robot = robot("two-6");
    let mut rng = Rng::xorshift(11);
    let q = random_q(&mut rng, robot.coordinate_count());
    let mut ev = evaluate(&robot, &q, &[0.0; 6]);
    let t = [1.0, 0.0, 2.5, 0.3, 0.0, 4.0];
    ev.set_tensions(&t);
    let direct = evaluate(&robot, &q, &t);
    assert!((&ev.residual - &direct.residual).amax() < 1e-15);
    assert!((&ev.jacobian - &direct.jacobian).amax() < 1e-15);
}

/// The evaluation for the pulling cables only is the full one, bit for bit, in everything but
/// the per-tension Jacobians of the cables at zero; it can stop a cable but refuses to make a
/// stopped one pull.
#[test]
fn an_evaluation_for_the_pulling_cables_is_exact() {
    let robot = robot("two-6");
    let mut rng = Rng::xorshift(5);
    let q = random_q(&mut rng, robot.coordinate_count());
    let t = [1.0, 0.0, 2.5, 0.0, 0.0, 4.0];
    let full = evaluate(&robot, &q, &t);
    let mut pulling = evaluate(&robot, &[0.0; 36], &[1.0; 6]);
    evaluate_pulling_into(&robot, &q, &t, &mut pulling);
    assert_eq!(
        pulling.per_tension_known,
        [true, false, true, false, false, true]
    );
    assert!(full.per_tension_known.iter().all(|k| *k));
    for (a, b) in [
        (&full.residual, &pulling.residual),
        (&full.sensing, &pulling.sensing),
        (&full.actuation, &pulling.actuation),
    ] {
        assert_eq!(a.as_slice(), b.as_slice());
    }
    for (a, b) in [
        (&full.jacobian, &pulling.jacobian),
        (&full.d_residual_d_tension, &pulling.d_residual_d_tension),
        (&full.d_sensing_dq, &pulling.d_sensing_dq),
    ] {
        assert_eq!(a.as_slice(), b.as_slice());
    }
    for j in [0, 2, 5] {
        assert_eq!(
            full.jacobian_per_tension[j].as_slice(),
            pulling.jacobian_per_tension[j].as_slice()
        );
    }
    // Stopping cable 2 is exact; raising cable 1 is refused and changes nothing.
    let stopped = [1.0, 0.0, 0.0, 0.0, 0.0, 4.0];
    assert!(pulling.set_tensions(&stopped));
    let direct = evaluate(&robot, &q, &stopped);
    assert!((&pulling.residual - &direct.residual).amax() < 1e-15);
    assert!((&pulling.jacobian - &direct.jacobian).amax() < 1e-15);
    let before = pulling.jacobian.clone();
    assert!(!pulling.set_tensions(&[1.0, 0.5, 0.0, 0.0, 0.0, 4.0]));
    assert!(!pulling.set_tensions(&[1.0, 0.0]));
    assert_eq!(pulling.jacobian, before);
    assert_eq!(pulling.tensions, stopped);
}

#[test]
fn q_zero_start_with_tension_is_fine() {
    // At q = 0 every cable runs straight: the capstan kink's derivative is taken as 0.
    let robot = variant("single-3", true, false);
    let ev = evaluate(&robot, &[0.0; 24], &[5.0, 0.0, 0.0]);
    assert!(ev.jacobian.iter().all(|x| x.is_finite()));
    assert!(ev.residual.iter().all(|x| x.is_finite()));
}
