//! The screened search's bound: nothing is far worse before the first fit, and far worse is a rule
//! in sigma.

use cablescope::estimate::bound::*;

#[test]
fn nothing_is_far_worse_before_the_first_fit_and_the_rule_is_in_sigma() {
    let bound = SearchBound::default();
    assert!(!bound.far_worse(1e12, 3));
    // Best chi2 3 on 3 readings: RMS 1 sigma; far worse beyond 8 sigma RMS (chi2 192).
    bound.offer(3.0);
    bound.offer(7.0);
    assert_eq!(bound.best(), 3.0);
    assert!(!bound.far_worse(191.0, 3));
    assert!(bound.far_worse(193.0, 3));
}
