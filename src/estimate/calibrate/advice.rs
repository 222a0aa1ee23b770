//! Which parameters the rows do not determine, and which run would: each candidate run (a
//! cable alone at three loads, two neighbouring cables together, the unloaded robot) is added
//! to the fit's information matrix as if it had been recorded, and the one that shrinks the
//! parameter's sd (or the pair's correlation) most is named.

use super::Warning;
use super::lm::{LmOutcome, Problem, RunRow, pseudo_inverse};
use nalgebra::DMatrix;

/// A run the lab could record.
struct Candidate {
    /// `pulling cable 4 alone (3 loads up to 5 N)`.
    label: String,
    rows: Vec<RunRow>,
}

/// The candidate runs for this robot at loads up to `load` [N].
fn candidates(problem: &Problem, load: f64) -> Vec<Candidate> {
    let r = problem.base.actuating.len();
    let n = problem.sigma_mm.len();
    let row = |t: Vec<f64>| RunRow {
        readings_mm: vec![0.0; n],
        applied_n: t,
        origin: "candidate run".into(),
    };
    let loads = [load / 3.0, 2.0 * load / 3.0, load];
    let mut out = Vec::new();
    for j in 0..r {
        out.push(Candidate {
            label: format!("pulling cable {} alone (3 loads up to {load:.0} N)", j + 1),
            rows: loads
                .iter()
                .map(|&l| {
                    let mut t = vec![0.0; r];
                    t[j] = l;
                    row(t)
                })
                .collect(),
        });
    }
    for cables in &problem.set.segments {
        let mut by_angle = cables.clone();
        by_angle.sort_by(|&a, &b| {
            problem.base.actuating[a]
                .angle_deg
                .rem_euclid(360.0)
                .total_cmp(&problem.base.actuating[b].angle_deg.rem_euclid(360.0))
        });
        if by_angle.len() < 2 {
            continue;
        }
        for k in 0..by_angle.len() {
            let (a, b) = (by_angle[k], by_angle[(k + 1) % by_angle.len()]);
            if by_angle.len() == 2 && k == 1 {
                break;
            }
            out.push(Candidate {
                label: format!(
                    "pulling cables {} and {} together (3 loads up to {load:.0} N each)",
                    a.min(b) + 1,
                    a.max(b) + 1
                ),
                rows: loads
                    .iter()
                    .map(|&l| {
                        let mut t = vec![0.0; r];
                        t[a] = l;
                        t[b] = l;
                        row(t)
                    })
                    .collect(),
            });
        }
    }
    out.push(Candidate {
        label: "of the unloaded robot (3 readings)".into(),
        rows: vec![row(vec![0.0; r]); 3],
    });
    out
}

/// The parameter covariance with `extra` information (free coordinates) added.
fn covariance_with(outcome: &LmOutcome, extra: &DMatrix<f64>) -> DMatrix<f64> {
    let cz = pseudo_inverse(&(&outcome.normal + extra), 1e30);
    &outcome.basis * cz * outcome.basis.transpose()
}

/// What a fit of `problem` ending in `outcome` with covariance `cov` does not determine.
pub fn warnings(
    problem: &Problem,
    outcome: &LmOutcome,
    cov: &DMatrix<f64>,
    rows: &[RunRow],
) -> Vec<Warning> {
    let set = problem.set;
    let fitted = set.fitted_indices();
    let sd = |c: &DMatrix<f64>, k: usize| c[(k, k)].max(0.0).sqrt();
    let corr = |c: &DMatrix<f64>, k: usize, l: usize| {
        let d = sd(c, k) * sd(c, l);
        if d > 0.0 { c[(k, l)] / d } else { 0.0 }
    };
    let undetermined: Vec<usize> = fitted
        .iter()
        .copied()
        .filter(|&k| set.params[k].undetermined(outcome.values[k], sd(cov, k)))
        .collect();
    let mut pairs = Vec::new();
    for (a, &k) in fitted.iter().enumerate() {
        for &l in &fitted[a + 1..] {
            let r = corr(cov, k, l);
            if r.abs() > 0.99 {
                pairs.push((k, l, r));
            }
        }
    }
    if undetermined.is_empty() && pairs.is_empty() {
        return Vec::new();
    }

    // The information each candidate run would add, in the free coordinates.
    let load = rows
        .iter()
        .flat_map(|r| r.applied_n.iter().copied())
        .fold(0.0, f64::max)
        .clamp(1.0, 20.0)
        .round();
    let infos: Vec<(String, DMatrix<f64>)> = candidates(problem, load)
        .into_iter()
        .filter_map(|c| {
            let cp = Problem {
                base: problem.base,
                set: problem.set,
                rows: c.rows.iter().collect(),
                sigma_mm: problem.sigma_mm,
                solver: problem.solver,
            };
            let eqs = cp.solve(&outcome.values, None).ok()?;
            let jz = cp.jacobian(&outcome.values, &eqs) * &outcome.basis;
            Some((c.label, jz.transpose() * jz))
        })
        .collect();
    let with: Vec<(String, DMatrix<f64>)> = infos
        .into_iter()
        .map(|(label, info)| (label, covariance_with(outcome, &info)))
        .collect();

    let mut out = Vec::new();
    for &k in &undetermined {
        let param = set.params[k];
        let x = outcome.values[k];
        let now = sd(cov, k);
        let best = with
            .iter()
            .min_by(|a, b| sd(&a.1, k).total_cmp(&sd(&b.1, k)));
        let shown = |s: f64| {
            if s > 1e10 {
                "unbounded".to_string()
            } else {
                format!("{:.3}", param.shown_sd(x, s))
            }
        };
        let advice = match best {
            Some((label, c)) if !param.undetermined(x, sd(c, k)) => {
                format!(
                    "add a run {label} (its sd would fall to {})",
                    shown(sd(c, k))
                )
            }
            Some((label, c)) if sd(c, k) < 0.5 * now => format!(
                "the most helpful run would be one {label} (sd {}); record it and more rows of \
                 varied tensions, or leave it out of --fit",
                shown(sd(c, k))
            ),
            _ => "no single run of the usual kinds determines it: leave it out of --fit".into(),
        };
        out.push(Warning {
            parameters: vec![param.key()],
            message: format!(
                "{} is not determined by these rows ({:.4} +- {}): {advice}",
                param.label(),
                param.shown(x),
                shown(now),
            ),
        });
    }
    for (k, l, r) in pairs {
        let best = with
            .iter()
            .min_by(|a, b| corr(&a.1, k, l).abs().total_cmp(&corr(&b.1, k, l).abs()));
        let advice = match best {
            Some((label, c)) if corr(c, k, l).abs() <= 0.99 => format!(
                "add a run {label} (the correlation would fall to {:.3})",
                corr(c, k, l)
            ),
            _ => "no single run of the usual kinds separates them: fit only one of them".into(),
        };
        out.push(Warning {
            parameters: vec![set.params[k].key(), set.params[l].key()],
            message: format!(
                "{} and {} are correlated ({r:.4}): these rows cannot tell them apart; {advice}",
                set.params[k].label(),
                set.params[l].label(),
            ),
        });
    }
    out
}
