//! The bound a search holds its slack choices to: the best score any choice has reached so
//! far (docs/model.md, "Which cables pull": `chi2 + tau * pulling cables`), against which a
//! hopeless choice is abandoned early.
//!
//! A choice is far worse when its weighted residuals' RMS `sqrt(chi2 / N)` exceeds three times
//! the best's plus five sigma: pinning a cable only removes freedom, so a round's `chi2` is
//! about the least the rounds after it reach, and its score is at least its `chi2` (every
//! cable it still pulls can at most be pinned). With one noise on every reading and the rule
//! of parsimony off this is the RMS rule of before (`3 best + 0.1 mm` at 0.02 mm).

use std::cell::Cell;

/// The best score of a search so far (infinite before the first choice is fitted).
#[derive(Debug)]
pub struct SearchBound {
    best_score: Cell<f64>,
}

impl Default for SearchBound {
    fn default() -> Self {
        SearchBound {
            best_score: Cell::new(f64::INFINITY),
        }
    }
}

impl SearchBound {
    /// The best score so far.
    pub fn best(&self) -> f64 {
        self.best_score.get()
    }

    /// Records `score` if it is the best so far.
    pub fn offer(&self, score: f64) {
        if score < self.best_score.get() {
            self.best_score.set(score);
        }
    }

    /// Whether a fit with `chi2` over `readings` readings is far worse than the best score.
    pub fn far_worse(&self, chi2: f64, readings: usize) -> bool {
        let n = readings.max(1) as f64;
        (chi2 / n).sqrt() > 3.0 * (self.best_score.get() / n).sqrt() + 5.0
    }
}
