//! Tracking a stream (MODEL.md, "Tracking a stream") without allocation: a [`Tracker`] owns the
//! last converged estimate, the factorization of its equilibrium Jacobian and the working
//! storage of the joint fit ([`super::joint`]), and updates the estimate in place.
//!
//! Each sample is first fitted with the previous slack choice by the joint Gauss-Newton from
//! the previous state; the tracking rule ([`super::slack::keeps_tracking`]) then decides,
//! exactly as for [`Estimator::estimate`] with a warm start, whether every choice is fitted
//! again. The full search, a cold start and a joint fit that does not converge go through
//! [`Estimator`]'s nested fit (and allocate).

use super::dense::DenseLu;
use super::joint::{self, JointContext, JointWork};
use super::{Estimate, EstimateError, Estimator, SlackChoice, slack};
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
    /// The operator's slack cables, in segment order (scratch for a fixed choice).
    choice: Vec<usize>,
    stats: TrackerStats,
}

/// How a tracker's samples were estimated.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TrackerStats {
    /// Kept by the joint fit, updated in place.
    pub joint: usize,
    /// The joint fit rejected by the tracking rule: every choice fitted again.
    pub searched: usize,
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
        if e.converged {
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
        let robot = est.robot();
        let tracked = match (&self.warm, slack) {
            (Some(w), SlackChoice::Auto) if w.equilibrium.is_some() => {
                self.choice.clear();
                self.choice.extend_from_slice(&w.slack);
                true
            }
            (Some(w), SlackChoice::Fixed(v)) if w.equilibrium.is_some() => {
                slack::order_fixed_into(robot, v, &mut self.choice)?;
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

    /// The tracked fit of a sample with the choice in `self.choice`: None when it was kept
    /// (the warm estimate updated in place), else the estimate of the fallback (the full
    /// search, or the nested fit when the joint one did not converge).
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
        let (Some(warm), Some(work)) = (self.warm.as_mut(), self.work.as_mut()) else {
            return est.estimate(measured_mm, slack, None).map(Some);
        };
        let ctx = JointContext {
            robot,
            measured_mm,
            sigma_mm: est.sigma_mm(),
            solver: &est.options().solver,
            best_rms: None,
        };
        let outcome = warm
            .equilibrium
            .as_ref()
            .filter(|eq| eq.eval.fits(robot))
            .and_then(|eq| joint::fit(&ctx, &self.choice, eq, &self.warm_lu, work).ok());
        let Some(iterations) = outcome else {
            // The joint fit did not converge: the nested fit from the same warm start.
            self.stats.nested += 1;
            return est.estimate(measured_mm, slack, Some(warm)).map(Some);
        };
        let auto = matches!(slack, SlackChoice::Auto);
        if auto && !slack::keeps_tracking(&mut work.analysis, robot.actuating.len()) {
            self.stats.searched += 1;
            let e = est.search_from(measured_mm, slack, Some(warm), iterations, started);
            return Ok(Some(e));
        }
        // Kept: the fit becomes the warm estimate, its storage swapped in, nothing copied.
        if let Some(eq) = warm.equilibrium.as_mut() {
            std::mem::swap(eq, &mut work.eq);
        }
        std::mem::swap(&mut self.warm_lu, &mut work.lu);
        est.fill(
            warm,
            measured_mm,
            &self.choice,
            &mut work.analysis,
            iterations,
            started,
            false,
        );
        // The analysis just used is the linearization at the new warm state.
        work.analysis_at_warm = true;
        self.failed = None;
        self.stats.joint += 1;
        Ok(None)
    }
}
