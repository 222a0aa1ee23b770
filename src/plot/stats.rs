//! The numbers a figure states: status counts, the time span, and the errors of the estimates
//! against the applied tensions. Always over every row in range, never over the decimated
//! points that are drawn.

use super::data::{SessionData, Status};

/// How many rows had each status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StatusCounts {
    /// Rows `converged`: the fit passed the fit test, or could not be tested.
    pub converged: usize,
    /// Rows with a poor fit.
    pub poor: usize,
    /// Rows that failed.
    pub failed: usize,
    /// Rows not estimated.
    pub not_estimated: usize,
}

impl StatusCounts {
    /// The counts over the rows of `data`.
    pub fn of(data: &SessionData) -> StatusCounts {
        let mut c = StatusCounts::default();
        for s in &data.status {
            match s {
                Status::Converged => c.converged += 1,
                Status::Poor => c.poor += 1,
                Status::Failed => c.failed += 1,
                Status::NotEstimated => c.not_estimated += 1,
            }
        }
        c
    }

    /// `converged 590 · poor fit 8 · failed 2` (zero counts of the last two left out).
    pub fn text(&self) -> String {
        let mut parts = vec![
            format!("converged {}", self.converged),
            format!("poor fit {}", self.poor),
            format!("failed {}", self.failed),
        ];
        if self.not_estimated > 0 {
            parts.push(format!("not estimated {}", self.not_estimated));
        }
        parts.join(" · ")
    }
}

/// The smallest and largest finite value of the iterator.
pub fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Errors of one cable's estimates against its applied tension \[N\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableErrors {
    /// Rows with a fit and an applied tension for this cable.
    pub rows: usize,
    /// Mean of |estimated - applied|.
    pub mean_abs: f64,
    /// 95th percentile of |estimated - applied| (nearest rank).
    pub p95_abs: f64,
    /// Largest |estimated - applied|.
    pub max_abs: f64,
}

/// The errors of cable `j`, over the rows with a fit; None without such rows.
pub fn cable_errors(data: &SessionData, j: usize) -> Option<CableErrors> {
    let applied = data.applied.as_ref()?.get(j)?;
    let mut errs: Vec<f64> = (0..data.rows())
        .filter(|&i| data.status[i].has_fit())
        .map(|i| (data.tension[j][i] - applied[i]).abs())
        .filter(|e| e.is_finite())
        .collect();
    if errs.is_empty() {
        return None;
    }
    let n = errs.len();
    let mean_abs = errs.iter().sum::<f64>() / n as f64;
    let max_abs = errs.iter().copied().fold(0.0, f64::max);
    // Nearest rank: the smallest value with at least 95 % of the values at or below it.
    let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n) - 1;
    let (_, p95, _) = errs.select_nth_unstable_by(rank, f64::total_cmp);
    Some(CableErrors {
        rows: n,
        mean_abs,
        p95_abs: *p95,
        max_abs,
    })
}
