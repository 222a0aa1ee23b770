//! Speed of the equilibrium solver (issue targets: single-3 cold <= 1 ms, warm step <= 100 us,
//! two-6 cold <= 2 ms).

use cablescope::estimate::dense::DenseLu;
use cablescope::model::equilibrium::{Evaluation, evaluate_into};
use cablescope::model::{Profile, Robot, SolverOptions, rest_equilibrium, solve_equilibrium};
use criterion::{Criterion, criterion_group};
use std::hint::black_box;

fn robot(name: &str) -> Robot {
    Robot::from_profile(&Profile::builtin(name).unwrap())
}

fn equilibrium(c: &mut Criterion) {
    let opts = SolverOptions::default();
    let single = robot("single-3");
    let rest = rest_equilibrium(&single, &opts).unwrap();
    c.bench_function("single-3 rest -> T=(5,0,0)", |b| {
        b.iter(|| {
            solve_equilibrium(&single, black_box(&[5.0, 0.0, 0.0]), Some(&rest), &opts).unwrap()
        })
    });
    let at5 = solve_equilibrium(&single, &[5.0, 0.0, 0.0], Some(&rest), &opts).unwrap();
    c.bench_function("single-3 warm T=(5,0,0) -> (5.05,0,0)", |b| {
        b.iter(|| {
            solve_equilibrium(&single, black_box(&[5.05, 0.0, 0.0]), Some(&at5), &opts).unwrap()
        })
    });
    let two = robot("two-6");
    let rest2 = rest_equilibrium(&two, &opts).unwrap();
    let t = [0.0, 5.0, 0.0, 0.0, 0.0, 5.0];
    c.bench_function("two-6 rest -> T=(0,5,0,0,0,5)", |b| {
        b.iter(|| solve_equilibrium(&two, black_box(&t), Some(&rest2), &opts).unwrap())
    });
    // The two kernels of every Gauss-Newton iteration: one model evaluation (values, exact
    // Jacobians, cable displacements) and the LU factorization of its 24 x 24 Jacobian.
    // Out of plane (two cables pulling): a bend in one plane leaves many entries exactly zero.
    let t = [4.0, 1.0, 0.0];
    let bent = solve_equilibrium(&single, &t, Some(&rest), &opts).unwrap();
    let mut eval = Evaluation::zeros(&single);
    c.bench_function("single-3 model evaluation at T=(4,1,0)", |b| {
        b.iter(|| evaluate_into(&single, black_box(bent.q.as_slice()), &t, &mut eval))
    });
    let mut lu = DenseLu::default();
    c.bench_function("single-3 LU of the equilibrium Jacobian", |b| {
        b.iter(|| lu.factor(black_box(&bent.eval.jacobian)))
    });
}

// No HTML plots (criterion's PDF plots need a font this machine may not have).
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = equilibrium
}
