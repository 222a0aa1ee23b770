//! Tracking a stream (docs/model.md, "Tracking a stream") without allocation: a [`Tracker`] owns the
//! last converged estimate, the factorization of its equilibrium Jacobian and the working
//! storage of the joint fit (`estimate::joint`), and updates the estimate in place.
//!
//! Each sample is first fitted with the previous slack choice (and the cables it held at zero)
//! by the joint Gauss-Newton from the previous state; the tracking rules
//! ([`super::slack::verdict`]) then decide, exactly as for [`Estimator::estimate`] with a warm
//! start, whether the fit is kept, a weak cable pinned and the choice fitted again, or every
//! choice fitted again. The full search, a cold start and a joint fit that does not converge
//! go through [`Estimator`]'s nested fit (and allocate); so does the first pin of a stream.

use super::dense::DenseLu;
use super::joint::{self, JointContext, JointWork};
use super::slack::Verdict;
use super::{Estimate, EstimateError, Estimator, SlackChoice, slack};
use crate::model::Equilibrium;
use std::time::Instant;

/// A stream's estimator state: the last estimate that found a fit and what the next sample
/// reuses of it.
#[derive(Debug, Clone, Default)]
pub struct Tracker {
    /// The last estimate that converged: the warm start.
    warm: Option<Estimate>,
    /// The factorization of `warm`'s equilibrium Jacobian (when `warm_lu.is_ok()`).
    warm_lu: DenseLu,
    /// The last estimate returned, when it did not converge (`warm` is then older).
    failed: Option<Estimate>,
    work: Option<JointWork>,
    /// The slack cables of the tracked choice, in segment order (scratch).
    choice: Vec<usize>,
    /// The cables the tracked fit holds at zero (scratch).
    held: Vec<usize>,
    /// Where a fit starts after a cable was pinned (scratch, shaped on first use).
    pinned_from: Option<Equilibrium>,
    stats: TrackerStats,
}

/// How a tracker's samples were estimated.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TrackerStats {
    /// Kept by the joint fit, updated in place.
    pub joint: usize,
    /// The joint fit rejected by the tracking rule: every choice fitted again.
    pub searched: usize,
    /// Cables pinned by the rule of parsimony while tracking (no search).
    pub pinned: usize,
    /// The joint fit did not converge: the nested fit took over.
    pub nested: usize,
    /// No previous estimate: searched cold.
    pub cold: usize,
}

impl Tracker {
    /// A tracker with no previous estimate: the first sample is searched cold.
    pub fn new() -> Tracker {
        Tracker::default()
    }

    /// The last estimate that found a fit (the warm start of the next sample).
    pub fn warm(&self) -> Option<&Estimate> {
        self.warm.as_ref()
    }

    /// How the samples so far were estimated.
    pub fn stats(&self) -> TrackerStats {
        self.stats
    }

    /// Forgets the previous estimate: the next sample is searched cold.
    pub fn reset(&mut self) {
        self.warm = None;
        self.failed = None;
        self.forget_analysis();
    }

    /// The joint work's analysis no longer belongs to the warm state.
    fn forget_analysis(&mut self) {
        if let Some(w) = self.work.as_mut() {
            w.analysis_at_warm = false;
        }
    }

    /// Keeps `e` as the warm start when it converged, else as the last failure.
    fn store(&mut self, e: Estimate) {
        self.forget_analysis();
        if e.converged() {
            let lu_ok = e
                .equilibrium
                .as_ref()
                .is_some_and(|eq| self.warm_lu.factor(&eq.eval.jacobian));
            if !lu_ok {
                self.warm_lu = DenseLu::default();
            }
            self.warm = Some(e);
            self.failed = None;
        } else {
            self.failed = Some(e);
        }
    }

    /// The estimate [`Tracker::store`] kept last.
    fn last_stored(&self) -> &Estimate {
        match (&self.failed, &self.warm) {
            (Some(e), _) | (None, Some(e)) => e,
            (None, None) => unreachable!("store keeps the estimate it is given"),
        }
    }

    /// Estimates `measured_mm` (one per sensing cable) with slack cables `slack`, warm-started
    /// from the previous estimate, and returns it. The same estimate as
    /// `est.estimate(measured_mm, slack, tracker.warm())` (tensions within 1e-6 N, the same
    /// slack choices and searches); a tracked sample allocates nothing.
    pub fn estimate(
        &mut self,
        est: &Estimator,
        measured_mm: &[f64],
        slack: &SlackChoice,
    ) -> Result<&Estimate, EstimateError> {
        let started = Instant::now();
        est.check_input(measured_mm)?;
        let tracked = match &self.warm {
            Some(w) if w.equilibrium.is_some() => {
                tracked_choice_into(est, slack, w, &mut self.choice, &mut self.held)?;
                true
            }
            _ => false,
        };
        if !tracked {
            self.stats.cold += 1;
            let e = est.estimate(measured_mm, slack, None)?;
            self.store(e);
            return Ok(self.last_stored());
        }
        if let Some(e) = self.track(est, measured_mm, slack, started)? {
            self.store(e);
        }
        Ok(self.last_stored())
    }

    /// The tracked fit of a sample with the choice in `self.choice` and `self.held`: None when
    /// it was kept (the warm estimate updated in place), else the estimate of the fallback
    /// (the full search, or the nested fit when the joint one did not converge).
    fn track(
        &mut self,
        est: &Estimator,
        measured_mm: &[f64],
        slack: &SlackChoice,
        started: Instant,
    ) -> Result<Option<Estimate>, EstimateError> {
        let robot = est.robot();
        if !self.work.as_ref().is_some_and(|w| w.fits(robot)) {
            self.work = Some(JointWork::new(robot));
        }
        let Tracker {
            warm,
            warm_lu,
            work,
            choice,
            held,
            pinned_from,
            stats,
            failed,
        } = self;
        let (Some(warm), Some(work)) = (warm.as_mut(), work.as_mut()) else {
            return est.estimate(measured_mm, slack, None).map(Some);
        };
        let ctx = JointContext {
            robot,
            readings: est.readings(measured_mm),
            solver: &est.options().solver,
            bound: None,
        };
        let mut iterations = 0;
        let mut pinned = false;
        // With --driven every cable the choice holds is the operator's.
        let base_driven = held.len();
        loop {
            let from = if pinned {
                pinned_from.as_ref()
            } else {
                warm.equilibrium.as_ref()
            };
            let outcome = from
                .filter(|eq| eq.eval.fits(robot))
                .and_then(|eq| joint::fit(&ctx, held, eq, warm_lu, work).ok());
            let Some(its) = outcome else {
                // The joint fit did not converge: the nested fit from the same warm start.
                stats.nested += 1;
                return est.estimate(measured_mm, slack, Some(warm)).map(Some);
            };
            iterations += its;
            let unexplained = warm.unexplained_chi2;
            match est.verdict(
                &mut work.analysis,
                &work.eq.tensions,
                choice,
                slack,
                unexplained,
            ) {
                Verdict::Search => {
                    stats.searched += 1;
                    let e = est.search_from(measured_mm, slack, Some(warm), iterations, started);
                    return Ok(Some(e));
                }
                Verdict::Pin(c) => {
                    // Fit again from here with the cable at zero (its first step factors
                    // afresh: the cable pulls in the start).
                    stats.pinned += 1;
                    held.push(c);
                    match pinned_from.as_mut() {
                        Some(eq) if eq.q.len() == work.eq.q.len() => {
                            std::mem::swap(eq, &mut work.eq)
                        }
                        _ => *pinned_from = Some(work.eq.clone()),
                    }
                    pinned = true;
                }
                Verdict::Keep { unexplained_chi2 } => {
                    // Kept: the fit becomes the warm estimate, its storage swapped in, nothing
                    // copied.
                    if let Some(eq) = warm.equilibrium.as_mut() {
                        std::mem::swap(eq, &mut work.eq);
                    }
                    std::mem::swap(warm_lu, &mut work.lu);
                    let base = match slack {
                        SlackChoice::Driven(_) => base_driven,
                        _ => choice.len(),
                    };
                    est.fill(
                        warm,
                        measured_mm,
                        (choice, held, base),
                        &mut work.analysis,
                        iterations,
                        started,
                        false,
                    );
                    warm.unexplained_chi2 = unexplained_chi2;
                    // The analysis just used is the linearization at the new warm state.
                    work.analysis_at_warm = true;
                    *failed = None;
                    stats.joint += 1;
                    return Ok(None);
                }
            }
        }
    }
}

/// The slack cables and the cables held at zero of a tracked fit of `slack` after the warm
/// estimate `w` ([`Estimator::tracked_choice`]), into `choice` and `held` without allocating.
fn tracked_choice_into(
    est: &Estimator,
    slack: &SlackChoice,
    w: &Estimate,
    choice: &mut Vec<usize>,
    held: &mut Vec<usize>,
) -> Result<(), EstimateError> {
    let robot = est.robot();
    match slack {
        SlackChoice::Auto => {
            choice.clear();
            choice.extend_from_slice(&w.slack);
            held.clear();
            held.extend_from_slice(&w.held);
        }
        SlackChoice::Fixed(v) => {
            slack::order_fixed_into(robot, v, choice)?;
            held.clear();
            if *choice == w.slack {
                held.extend_from_slice(&w.held);
            } else {
                held.extend_from_slice(choice);
            }
        }
        SlackChoice::Driven(v) => slack::driven_into(robot, v, choice, held)?,
    }
    Ok(())
}
