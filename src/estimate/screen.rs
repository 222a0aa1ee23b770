//! The screening of a search's remaining slack choices by the linearization at the best fit
//! found so far (issue 27): what each choice's fit can reach with its tensions `>= 0`, by the
//! sensitivities there. Near the best fit that promise is close to the exact fit's, so the
//! choices are fitted most promising first, and a choice the promise already puts far worse
//! than the best score ([`super::bound::SearchBound::far_worse`], the judgement a fit is
//! otherwise abandoned by after its second step) is not fitted at all.

use super::nonnegative::{Linearized, MAX_FREE, nonnegative_chi2};
use super::uncertainty::Readings;
use crate::model::Equilibrium;
use nalgebra::DMatrix;

/// Readings at most that the promise is computed for (more: every choice is fitted).
const MAX_READINGS: usize = 16;

/// The least `chi2` the linearization at `eq` (its sensitivities `s`, readings x actuating
/// cables) promises for a fit whose free cables are `free`, every tension `>= 0` and every
/// other cable let go to zero; None when
/// it cannot say (too many free cables or readings, or no support solvable).
pub fn promised_chi2(
    eq: &Equilibrium,
    s: &DMatrix<f64>,
    free: &[usize],
    readings: Readings,
) -> Option<f64> {
    let n = readings.values.len();
    let k = free.len();
    if n > MAX_READINGS || k > MAX_FREE || s.nrows() != n {
        return None;
    }
    let mut b = [0.0; MAX_READINGS];
    for (i, x) in b[..n].iter_mut().enumerate() {
        *x = (readings.values[i] - eq.eval.readings[i]) / readings.sigma_mm[i];
    }
    // A cable the choice holds at zero lets go of its tension at `eq`.
    for (j, &t) in eq.tensions.iter().enumerate() {
        if t != 0.0 && !free.contains(&j) {
            for (i, x) in b[..n].iter_mut().enumerate() {
                *x += s[(i, j)] / readings.sigma_mm[i] * t;
            }
        }
    }
    let mut columns = [0.0; MAX_READINGS * MAX_FREE];
    let mut t = [0.0; MAX_FREE];
    for (c, &j) in free.iter().enumerate() {
        t[c] = eq.tensions[j];
        for i in 0..n {
            columns[c * n + i] = s[(i, j)] / readings.sigma_mm[i];
        }
    }
    if k == 0 {
        return Some(b[..n].iter().map(|x| x * x).sum());
    }
    let columns = &columns;
    nonnegative_chi2(&Linearized {
        b: &b[..n],
        column: |c| &columns[c * n..(c + 1) * n],
        t: &t[..k],
    })
}
